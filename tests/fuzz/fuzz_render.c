/* libFuzzer harness: a fuzzed scene that parses is rendered at a small size
 * (at most 24 x 24, the band height and pixel format from the input) with
 * fx_render, which must succeed (-ENOTSUP only for more shadow lights than
 * compiled in) and flush every row once, in order. */
#include <errno.h>

#include "fixel/render.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct rows { int next, h; } rows_t;

static int flush(void *ctx, int y0, int lines, const uint8_t *px)
{
    rows_t *r = ctx;
    (void)px;
    if (y0 != r->next || lines < 1 || y0 + lines > r->h)
        abort();
    r->next = y0 + lines;
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fx_scene_t scene;
    fuzz_input_t in;
    uint32_t hash = 2166136261u;

    if (fuzz_parse(data, size, &scene, &in) != 0)
        return 0;
    for (size_t i = 0; i < size; i++)
        hash = (hash ^ data[i]) * 16777619u;
    if (scene.width > 24)
        scene.width = 24;
    if (scene.height > 24)
        scene.height = 24;
    /* a smaller image can only narrow what the ranges allow: m00 = f H / W
     * grows when W shrinks more than H; such a scene is refused, not drawn */
    size_t ws = fx_render_work_size(&scene);
    if (ws == 0) {
        if (fx_scene_validate(&scene) == 0)
            abort();
        return 0;
    }
    fx_format_t fmt = (hash & 1) ? FX_FORMAT_RGB565 : FX_FORMAT_RGB888;
    int band = 1 + (int)((hash >> 1) % (uint32_t)scene.height);
    size_t px = (size_t)band * (size_t)scene.width;
    uint8_t *line = malloc(px * 3);
    fx_depth_t *depth = malloc(px * sizeof *depth);
    void *work = malloc(ws);
    rows_t rows = { 0, scene.height };
    fx_target_t t = { .line_buf = line, .depth_buf = depth, .band_lines = band, .format = fmt,
                      .flush = flush, .flush_ctx = &rows };
    fx_render_opts_t opts;
    fx_render_opts_default(&opts);
    if (line && depth && work) {
        int rc = fx_render(&scene, &opts, work, ws, &t);
        if (rc == -ENOTSUP)
            rc = 0;
        if (rc != 0 || (rows.next != scene.height && rc == 0))
            abort();
    }
    free(line);
    free(depth);
    free(work);
    return 0;
}
