/*
 * fixel renderer: plan -> geometry -> bins -> per band: clear, rasterize,
 * flush. Every buffer is the caller's (see fixel/render.h).
 */
#include <errno.h>
#include <string.h>

#include "fixel/bin.h"
#include "fixel/framestate.h"
#include "fixel/pixel.h"
#include "fixel/plan.h"
#include "fixel/planeshadow.h"
#include "fixel/raster.h"
#include "fixel/shadow.h"

static size_t align8(size_t n) { return (n + 7u) & ~(size_t)7u; }

void fx_render_opts_default(fx_render_opts_t *opts)
{
    opts->shading_override = -1;
    opts->shadow_pcf = 0;
    opts->shade_span = 1;
    opts->depth_skip = 1;
    opts->light_skip = 1;
    opts->state = NULL;
    opts->stats = NULL;
}

/* Workspace: plan | geometry | band heads. Band heads are sized for
 * one-line bands, the most any band height needs. */
static size_t shadow_work_size(const fx_scene_t *scene, const fx_plan_t *plan, int band_lines)
{
#if FX_ENABLE_SHADOWS
    if (plan->shadow_plane)
        return align8(sizeof(fx_pshadow_t)) + align8(fx_pshadow_work_size(scene, band_lines));
    return (size_t)plan->nshadow *
           (align8(sizeof(fx_shadow_map_t)) + align8(fx_shadow_texel_bytes(plan->shadow_size)));
#else
    (void)scene;
    (void)plan;
    (void)band_lines;
    return 0;
#endif
}

/* The set-up cache (fixel/raster.h), for every band height; its slots as
 * large as the plan's shading needs (cplan NULL: any plan's). */
static size_t cache_work_size(const fx_plan_t *cplan) { return align8(fx_raster_cache_size(cplan)); }

/* Workspace: plan | geometry | band heads | set-up cache | shadow maps and
 * texels, or the ground-plane shadow (caster vertices, band mask). */
static size_t work_size(const fx_scene_t *scene, const fx_plan_t *plan, int band_lines,
                        const fx_plan_t *cplan)
{
    return align8(sizeof(fx_plan_t)) + align8(fx_geometry_work_size(scene, plan)) +
           align8(fx_bins_work_size(scene->height, 1)) + cache_work_size(cplan) +
           shadow_work_size(scene, plan, band_lines);
}

size_t fx_render_work_size(const fx_scene_t *scene)
{
    return scene ? fx_render_work_size_band(scene, scene->height) : 0;
}

/* The workspace for opts; any: its set-up cache for any shading override. */
static size_t opts_work_size(const fx_scene_t *scene, const fx_render_opts_t *opts, int band_lines, int any)
{
    fx_plan_t plan;

    if (!scene || !opts || band_lines < 1 || fx_plan_init(&plan, scene, opts) < 0)
        return 0;
    return work_size(scene, &plan, band_lines < scene->height ? band_lines : scene->height, any ? NULL : &plan);
}

size_t fx_render_work_size_band(const fx_scene_t *scene, int band_lines)
{
    fx_render_opts_t opts;

    fx_render_opts_default(&opts);
    return opts_work_size(scene, &opts, band_lines, 1);
}

size_t fx_render_work_size_opts(const fx_scene_t *scene, const fx_render_opts_t *opts, int band_lines)
{
    return opts_work_size(scene, opts, band_lines, 0);
}

/* Mark the state unusable and pass on the error. */
static int state_fail(fx_framestate_t *st, int rc)
{
    if (st)
        st->valid = 0;
    return rc;
}

/* Per band: the ground-plane mask (ps), then skip the band when it is
 * unchanged (opts->state); else clear, rasterize (without the depth test
 * where no pixel can be covered twice), flush. Band b is drawn into buffer
 * b % 2 when the target has a second line buffer, else into line_buf; a
 * buffer handed to flush is waited for (t->wait) before it is drawn into
 * again, and at the end. */
static int draw_bands(const fx_plan_t *plan, fx_frame_t *frame, fx_bins_t *bins, fx_band_t *band,
                      const fx_render_opts_t *opts, const fx_target_t *t, struct fx_pshadow *ps)
{
    fx_framestate_t *st = opts->state;
    fx_render_stats_t stats = {0};
    fx_hash_t base = {0, 0};
    const uint32_t bpp = (uint32_t)fx_format_bpp(band->format);
    uint8_t *bufs[2] = {t->line_buf, t->line_buf2 ? t->line_buf2 : t->line_buf};
    int busy[2] = {0, 0};
    int rc = 0;

#if FX_ENABLE_FRAMESTATE
    if (st) {
        if (st->height != plan->height || st->band_lines != t->band_lines ||
            st->nbands != bins->nbands)
            return -EINVAL;
        if (st->width != band->width || st->format != (int)band->format)
            st->valid = 0;
        st->width = band->width;
        st->format = (int)band->format;
        base = fx_framestate_frame_hash(frame, (int)band->format, opts->shadow_pcf);
    }
#else
    (void)base;
#endif
    stats.bands = bins->nbands;
    for (int b = 0; b < bins->nbands && rc == 0; b++) {
        int k = t->line_buf2 ? (b & 1) : 0;
        band->y0 = b * t->band_lines;
        band->lines = plan->height - band->y0 < t->band_lines ? plan->height - band->y0 : t->band_lines;
        uint32_t npx = (uint32_t)band->lines * (uint32_t)band->width;
#if FX_ENABLE_PLANE_SHADOWS && FX_ENABLE_SHADOWS
        if (ps)
            fx_pshadow_band(ps, band->y0, band->lines);
#else
        (void)ps;
#endif
        fx_bins_enter(bins, frame, b);
#if FX_ENABLE_FRAMESTATE
        if (st) {
            fx_hash_t h = fx_framestate_band_hash(frame, bins, base);
            if (st->valid && fx_hash_equal(h, st->band[b])) {
                stats.bands_unchanged++;
                stats.bytes_skipped += npx * bpp;
                continue;
            }
            st->band[b] = h;
        }
#endif
        if (busy[k] && t->wait) {
            busy[k] = 0;
            rc = t->wait(t->flush_ctx, bufs[k]);
            if (rc < 0)
                break;
            rc = 0;
        }
        band->pixels = bufs[k];
        band->ztest = !opts->depth_skip || fx_bins_depth_needed(bins, frame);
        stats.bands_empty += bins->active == 0;
        stats.bands_no_depth += !band->ztest;
        fx_pixel_fill(band->pixels, band->format, npx, plan->bg_rgb);
        if (band->ztest)
            memset(band->depth, 0, (size_t)npx * sizeof(fx_depth_t));
#if FX_TRACK_IDS
        memset(band->ids, 0, (size_t)npx * sizeof(uint32_t));
#endif
        for (uint32_t i = bins->active; i; i = frame->tris[i - 1].next)
            fx_raster_triangle(frame, band, &frame->tris[i - 1]);
        rc = t->flush(t->flush_ctx, band->y0, band->lines, band->pixels);
        busy[k] = rc >= 0;
        if (rc > 0)
            rc = 0;
        if (rc == 0)
            stats.bytes_flushed += npx * bpp;
    }
    for (int k = 0; k < 2; k++) {
        if (busy[k] && t->wait) {
            int wrc = t->wait(t->flush_ctx, bufs[k]);
            if (rc >= 0 && wrc < 0)
                rc = wrc;
        }
    }
    if (rc < 0)
        return state_fail(st, rc);
    if (st)
        st->valid = 1;
    if (opts->stats)
        *opts->stats = stats;
    return 0;
}

int fx_render(const fx_scene_t *scene, const fx_render_opts_t *opts, void *work, size_t work_size_,
              const fx_target_t *t)
{
    unsigned char *w = work;
    fx_plan_t *plan;
    fx_frame_t frame;
    fx_bins_t bins;
    fx_band_t band;
    uint32_t *heads;
    int rc;

    if (!scene || !opts || !t || !t->line_buf || !t->depth_buf || !t->flush)
        return -EINVAL;
#if FX_TRACK_IDS
    if (!t->id_buf)
        return -EINVAL;
    band.ids = t->id_buf;
#endif
    if (t->format != FX_FORMAT_RGB888 && t->format != FX_FORMAT_RGB565)
        return -EINVAL;
    if ((t->format == FX_FORMAT_RGB888 && !FX_ENABLE_RGB888) ||
        (t->format == FX_FORMAT_RGB565 && !FX_ENABLE_RGB565))
        return -ENOTSUP;
    if (opts->state && !FX_ENABLE_FRAMESTATE)
        return -ENOTSUP;
    if (!work || work_size_ < align8(sizeof(fx_plan_t)))
        return -ENOMEM;
    if (((uintptr_t)work & 7u) != 0)
        return -EINVAL;
    plan = (fx_plan_t *)(void *)w;
    rc = fx_plan_init(plan, scene, opts);
    if (rc < 0)
        return rc;
    if (t->band_lines < 1 || t->band_lines > scene->height)
        return -EINVAL;
    if (work_size_ < work_size(scene, plan, t->band_lines, plan))
        return -ENOMEM;
    w += align8(sizeof(fx_plan_t));
    rc = fx_geometry_run(&frame, scene, plan, w, fx_geometry_work_size(scene, plan));
    if (rc < 0)
        return rc;
    w += align8(fx_geometry_work_size(scene, plan));
    heads = (uint32_t *)(void *)w;
    w += align8(fx_bins_work_size(scene->height, 1));
    fx_bins_build(&bins, &frame, heads, scene->height, t->band_lines);
    if (cache_work_size(plan)) {
        frame.rcache = (fx_raster_cache_t *)(void *)w;
        fx_raster_cache_init(frame.rcache, plan);
        w += cache_work_size(plan);
    }
#if FX_ENABLE_SHADOWS
    fx_pshadow_t *ps = NULL;
    if (FX_ENABLE_PLANE_SHADOWS && plan->shadow_plane) {
        /* Ground-plane shadows: the casters' projections, drawn per band. */
        size_t bytes = fx_pshadow_work_size(scene, t->band_lines);
        ps = (fx_pshadow_t *)(void *)w;
        w += align8(sizeof(fx_pshadow_t));
        rc = fx_pshadow_build(ps, scene, plan, plan->shadow_light[0], t->band_lines, w, bytes);
        if (rc < 0)
            return rc;
        frame.pshadow = ps;
    } else if (plan->nshadow) {
        /* The shadow pass: one depth map per shadow light, before the bands. */
        fx_shadow_map_t *maps = (fx_shadow_map_t *)(void *)w;
        w += (size_t)plan->nshadow * align8(sizeof(fx_shadow_map_t));
        for (int i = 0; i < plan->nshadow; i++) {
            rc = fx_shadow_build(&maps[i], scene, plan->shadow_light[i], (uint16_t *)(void *)w,
                                 plan->shadow_size);
            if (rc < 0)
                return rc;
            w += align8(fx_shadow_texel_bytes(plan->shadow_size));
        }
        frame.maps = maps;
        frame.shadow_pcf = opts->shadow_pcf;
    }
#endif

    band.width = scene->width;
    band.format = t->format;
    band.depth = t->depth_buf;
#if FX_ENABLE_SHADOWS
    return draw_bands(plan, &frame, &bins, &band, opts, t, ps);
#else
    return draw_bands(plan, &frame, &bins, &band, opts, t, NULL);
#endif
}
