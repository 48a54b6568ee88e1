/*
 * fixel renderer: draws a scene band by band into a caller's line buffer.
 *
 * Data flows one way: scene -> plan -> geometry (transform, light, cull,
 * clip, project, set up) -> triangles sorted by first row -> for each band
 * of B scanlines: clear, rasterize with the depth band, shade, convert the
 * pixel format -> flush(y0, lines, pixels).
 *
 * Nothing in the render path allocates. The caller provides:
 *   - the line buffer: B * width * fx_format_bpp(format) bytes,
 *   - the depth band:  B * width * sizeof(fx_depth_t) bytes,
 *   - the geometry workspace: fx_render_work_size(scene) bytes
 *     (transformed vertices and set-up triangles of the frame).
 */
#ifndef FIXEL_RENDER_H
#define FIXEL_RENDER_H

#include <stddef.h>
#include <stdint.h>
#include "fixel/scene.h"

#if FX_DEPTH_BITS == 16
typedef uint16_t fx_depth_t;
#else
typedef uint32_t fx_depth_t;
#endif

typedef enum fx_format {
    FX_FORMAT_RGB888 = 0,   /* 3 bytes per pixel: R, G, B */
    FX_FORMAT_RGB565 = 1    /* 2 bytes per pixel, big-endian (high byte first), as SPI panels take it */
} fx_format_t;

/* With one format compiled in (FX_ENABLE_RGB888 / FX_ENABLE_RGB565) the
 * answer is a constant. */
static inline int fx_format_bpp(fx_format_t f)
{
#if !FX_ENABLE_RGB888
    (void)f;
    return 2;
#elif !FX_ENABLE_RGB565
    (void)f;
    return 3;
#else
    return f == FX_FORMAT_RGB565 ? 2 : 3;
#endif
}

/* Called after each band: rows y0 .. y0 + lines - 1, `lines` rows of
 * width pixels, tightly packed. Return 0 to go on, negative to stop the
 * frame (fx_render returns that value). */
typedef int (*fx_flush_fn)(void *ctx, int y0, int lines, const uint8_t *pixels);

/* Optional: called before the renderer draws into a buffer it has passed
 * to flush, and, before fx_render returns, once for every buffer still
 * handed out. Returns when the transfer that reads `pixels` is complete
 * (0), or negative to stop the frame. A flush that sends asynchronously
 * (DMA, a transfer thread) starts the transfer and returns; this hook is
 * its completion. */
typedef int (*fx_wait_fn)(void *ctx, const uint8_t *pixels);

typedef struct fx_target {
    uint8_t *line_buf;      /* band_lines * width * bpp bytes */
    fx_depth_t *depth_buf;  /* band_lines * width entries */
    int band_lines;         /* B: 1 .. height */
    fx_format_t format;
    fx_flush_fn flush;
    void *flush_ctx;
#if FX_TRACK_IDS
    uint32_t *id_buf;       /* band_lines * width: triangle IDs of the band being flushed */
#endif
    /* Double buffering (optional; NULL / NULL for one buffer). With
     * line_buf2, bands alternate between line_buf and line_buf2, so band
     * n + 1 is drawn while band n is still being sent; `wait` (called with
     * flush_ctx) says when a buffer is free again. Without `wait`, a buffer
     * is free when flush returns. */
    uint8_t *line_buf2;     /* NULL, or a second buffer of line_buf's size */
    fx_wait_fn wait;        /* NULL: flush is synchronous */
} fx_target_t;

/* An id band value: the triangle ID (FX_ID_MASK; 0 = background) and, on
 * pixels tested against shadow buffers, FX_ID_SHADOW_TESTED, plus
 * FX_ID_SHADOWED when some shadow light reaches the point by less than half. */
#define FX_ID_MASK 0x3FFFFFFFu
#define FX_ID_SHADOW_TESTED 0x40000000u
#define FX_ID_SHADOWED 0x80000000u

/* What fx_render skipped in a frame (fx_render_opts_t.stats). */
typedef struct fx_render_stats {
    int bands;              /* bands of the frame */
    int bands_empty;        /* no triangle: filled with the background only */
    int bands_no_depth;     /* drawn without the depth test (fx_bins_depth_needed), empty ones included */
    int bands_unchanged;    /* equal to the previous frame's (opts.state): neither drawn nor flushed */
    uint32_t bytes_flushed; /* line-buffer bytes passed to flush */
    uint32_t bytes_skipped; /* bytes of the unchanged bands, not sent */
} fx_render_stats_t;

struct fx_framestate;

typedef struct fx_render_opts {
    int shading_override;   /* -1: each object's own; else an fx_shading_t for all */
    int shadow_pcf;         /* 1: 2 x 2 percentage-closer filter on shadow buffers (default 0) */
    int shade_span;         /* 1: per-pixel Phong by the span evaluator where it applies (default;
                             * FX_SHADE_SPAN); 0: the general evaluator at every pixel */
    int depth_skip;         /* 1 (default): no depth test (nor depth clear) in bands where no
                             * pixel can be covered twice; 0: every band takes the test */
    int light_skip;         /* 1 (default): a spot light is skipped for an object its cone
                             * misses (fx_shade_lights_reaching); 0: every light for every object */
    struct fx_framestate *state; /* NULL (default), or the previous frame's state
                             * (fixel/framestate.h): unchanged bands are skipped */
    fx_render_stats_t *stats; /* NULL (default), or filled with what was skipped */
} fx_render_opts_t;

void fx_render_opts_default(fx_render_opts_t *opts);

/* Bytes of geometry workspace the scene needs (0 when the scene is invalid,
 * or needs a feature compiled out: an object's shading mode too, which a
 * shading override may replace: fx_render_work_size_opts then), for any
 * band height. */
size_t fx_render_work_size(const fx_scene_t *scene);

/* The same for bands of at most band_lines lines: smaller when the scene
 * has ground-plane shadows (whose mask is one bit per pixel of a band). */
size_t fx_render_work_size_band(const fx_scene_t *scene, int band_lines);

/* The bytes fx_render needs for these options (0 when the scene or the
 * options are invalid) and bands of at most band_lines lines: at most
 * fx_render_work_size_band's (where that is not 0), which holds for any
 * options; less when no object is drawn Phong (the set-up cache then keeps
 * smaller set-ups). */
size_t fx_render_work_size_opts(const fx_scene_t *scene, const fx_render_opts_t *opts, int band_lines);

/* Render one frame. With opts->state, bands whose content equals the
 * previous frame's are neither drawn nor flushed, and the state is updated.
 * Returns 0, -EINVAL for a bad scene/target/options (or a state made for
 * another height or band height),
 * -ENOMEM when work_size is too small, -ENOTSUP for a scene with more lights
 * flagged `shadow` than FX_MAX_SHADOW_LIGHTS (or shadow buffers compiled
 * out), or the flush (or wait) callback's negative value. When it returns,
 * every buffer handed to a successful flush has been waited for. */
int fx_render(const fx_scene_t *scene, const fx_render_opts_t *opts, void *work, size_t work_size,
              const fx_target_t *target);

#endif /* FIXEL_RENDER_H */
