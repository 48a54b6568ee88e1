/*
 * Code-size probe (tools/bench/configsize.sh): the smallest program that
 * renders a frame with libfixel, linked for Cortex-M0 with --gc-sections, so
 * that its size is the code a product of that configuration carries (the
 * library's render path, and the libgcc and libc routines it calls; no
 * parser, no start-up code, no port).
 */
#include "fixel/framestate.h"
#include "fixel/render.h"

const fx_scene_t *volatile probe_scene;     /* opaque to the compiler */
void *volatile probe_work;
fx_framestate_t *volatile probe_state;
static uint8_t line[240 * 16 * 3];
static fx_depth_t depth[240 * 16];

static int flush(void *ctx, int y0, int lines, const uint8_t *px)
{
    (void)ctx;
    (void)y0;
    (void)lines;
    (void)px;
    return 0;
}

void probe_main(void);
void probe_main(void)
{
    fx_render_opts_t o;
    fx_target_t t = {.line_buf = line, .depth_buf = depth, .band_lines = 16, .flush = flush,
                     .format = FX_ENABLE_RGB565 ? FX_FORMAT_RGB565 : FX_FORMAT_RGB888};
    fx_render_opts_default(&o);
#if FX_ENABLE_FRAMESTATE
    if (fx_framestate_init(probe_state, fx_framestate_size(240, 16), 240, 16) == 0)
        o.state = probe_state;
#endif
    fx_render(probe_scene, &o, probe_work, fx_render_work_size(probe_scene), &t);
}
