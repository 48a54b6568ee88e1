/*
 * fixel rasterizer: one triangle into one band.
 *
 * CONVENTIONS (the exact coverage rule)
 *   Vertices are snapped to 1/2^FX_SUBPIXEL_BITS pixel. Pixel (x, y) is
 *   sampled at (x + 0.5, y + 0.5). For a triangle wound so that its doubled
 *   area (X1-X0)(Y2-Y0) - (X2-X0)(Y1-Y0) is positive (y down), each edge
 *   function E(P) is positive inside; a sample with E == 0 belongs to the
 *   triangle only on a top edge (horizontal, interior below) or a left edge
 *   (interior to its right). Triangles sharing an edge thus cover every
 *   pixel centre exactly once. Spans come from exact integer edge walking
 *   (quotient + remainder per row), never from rounded slopes.
 *
 *   Interpolation: perspective-correct barycentrics b_i = l_i q_i / sum l_j q_j
 *   (l_i screen barycentrics, q_i = near / w_i), evaluated per pixel with a
 *   table+Newton reciprocal (FX_PERSPECTIVE 1) or affine l_i (0).
 *   Depth: q = near / w at the pixel, larger is nearer; the test is strict,
 *   so of two equal depths the first drawn stays ("less" on z).
 */
#ifndef FIXEL_RASTER_H
#define FIXEL_RASTER_H

#include "fixel/geometry.h"

typedef struct fx_band {
    int y0;                 /* first row of the band */
    int lines;              /* rows in this band */
    int width;
    fx_format_t format;
    uint8_t *pixels;        /* lines * width * bpp */
    fx_depth_t *depth;      /* lines * width */
    int ztest;              /* 1: depth test; 0: no two triangles of the band overlap
                             * (fx_bins_depth_needed): every pixel is written,
                             * the depth band neither read nor written */
#if FX_TRACK_IDS
    uint32_t *ids;          /* lines * width */
#endif
} fx_band_t;

/* What a triangle receiving shadows needs (fixel/shadow.h maps). */
typedef struct fx_raster_shadow {
    const struct fx_shadow_map *maps;   /* plan->nshadow */
    int pcf;
    /* plan->shadow_plane: the band's mask when the triangle lies on the
     * plane, else NULL (lit, not a receiver); pbase: the band's depth start
     * (a pixel's index in the mask is its offset from it) */
    const struct fx_pshadow *plane;
    const fx_depth_t *pbase;
    uint32_t rest[3];                   /* flat: the centroid's colour without the shadow lights */
    uint32_t parts[FX_MAX_SHADOW_LIGHTS][3]; /* flat: each shadow light's terms */
} fx_raster_shadow_t;

/* Triangle set-ups kept from one band to the next (FX_SETUP_CACHE slots,
 * config.h): frame->rcache, in the render workspace; NULL = none. The slots
 * are as large as the plan's shading modes need (Gouraud and flat set-ups
 * hold no quadratics); plan NULL: as large as any plan needs. Initialise
 * with the plan of the frame. */
size_t fx_raster_cache_size(const fx_plan_t *plan);
void fx_raster_cache_init(fx_raster_cache_t *cache, const fx_plan_t *plan);

/* Draw the part of a recorded triangle that falls in the band. */
void fx_raster_triangle(const fx_frame_t *frame, const fx_band_t *band, const fx_tri_t *tri);

/* Lower-level entry used by the above and by the tests: rasterize three
 * projected vertices (sx, sy, q, attrs) with the given shading. `rgb` is the
 * flat colour, `mat` the shading data for phong; `count` (may be NULL)
 * gets +1 per pixel written, for coverage tests. A shading mode or a
 * band pixel format compiled out (FX_ENABLE_*) draws nothing (fx_plan_init
 * refuses scenes that use the one, fx_render targets in the other). */
void fx_raster_vertices(const fx_plan_t *plan, const fx_band_t *band, const fx_vert_t *v0,
                        const fx_vert_t *v1, const fx_vert_t *v2, fx_shading_t shading,
                        const uint8_t rgb[3], const fx_shade_mat_t *mat);

#endif /* FIXEL_RASTER_H */
