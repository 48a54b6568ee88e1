/*
 * fixel geometry stage: transform, light (per vertex or per triangle),
 * cull, clip-test, project and record the triangles of one frame.
 *
 * CONVENTIONS
 *   Clip space as OpenGL (w = view depth, > 0 in front); only x, y, w are
 *   kept: depth is derived from q = near / w.
 *   Screen: sub-pixel units (1 pixel = 2^FX_SUBPIXEL_BITS), x right, y down,
 *   pixel (x, y) sampled at its centre ((x + 0.5), (y + 0.5)) pixels.
 *   Front facing = counter-clockwise with y up = negative doubled area in
 *   the y-down screen coordinates used here.
 *   Triangles that cross the near or far plane or leave the guard band are
 *   recorded once with FX_TRI_CLIP and clipped again by the rasterizer in
 *   each band they touch, so storage never depends on the camera.
 */
#ifndef FIXEL_GEOMETRY_H
#define FIXEL_GEOMETRY_H

#include "fixel/plan.h"

/* Attributes carried per vertex: attr[0..2] = world position (Q16.16)
 * after the transform; once lit,
 *   gouraud:          attr[0..2] = colour (Q16, [0, 1]);
 *   gouraud, shadows: attr[0..2] = colour of the ambient term and the lights
 *                     that cast no shadow, attr[3..5] = world position,
 *                     attr[6 + 3j ..] = terms of shadow light j (Q16, unclamped);
 *   phong:            attr[3..5] = world normal (Q16.16, unit at the mesh vertices);
 *   flat:             the world position only (the shadow test needs it). */
#if FX_ENABLE_SHADOWS
#define FX_MAX_ATTR (6 + 3 * FX_MAX_SHADOW_LIGHTS)
#else
#define FX_MAX_ATTR 6
#endif

typedef struct fx_vert {
    q16_16_t cx, cy, cw;        /* clip space */
    int32_t sx, sy;             /* screen, sub-pixel units (valid when projected) */
    uint32_t q;                 /* near / w in Q2.30 (valid when projected) */
    int32_t attr[FX_MAX_ATTR];
    uint8_t outcode;            /* fx_clip_outcode, computed once per vertex */
    uint8_t lit;                /* attributes final (vertices are lit only when a drawn triangle uses them) */
} fx_vert_t;

enum {
    FX_TRI_CLIP = 1,            /* must be clipped before rasterizing */
};

typedef struct fx_tri {
    uint32_t v[3];              /* indices into the frame's vertices, in draw order */
    int16_t row_min, row_max;   /* screen rows whose centres it may cover */
    uint16_t object;
    uint8_t shading;            /* fx_shading_t */
    uint8_t flags;              /* FX_TRI_* */
    uint8_t flat_rgb[3];        /* flat: the triangle's colour, 8-bit */
    uint8_t pad;
    uint32_t next;              /* band lists (fixel/bin.h) */
#if FX_TRACK_IDS
    uint32_t id;                /* 1 + global index: objects in scene order, then mesh order */
#endif
} fx_tri_t;

typedef struct fx_raster_cache fx_raster_cache_t;

typedef struct fx_frame {
    const fx_scene_t *scene;
    const fx_plan_t *plan;
    fx_vert_t *verts;
    uint32_t nverts;
    fx_tri_t *tris;
    uint32_t ntris;
    fx_shade_mat_t *mats;       /* one per scene material */
    uint8_t *lights;            /* per object: the lights that reach it (fx_plan_object_lights) */
    struct fx_raster_cache *rcache; /* set-ups kept between bands (fixel/raster.h), or NULL */
#if FX_ENABLE_SHADOWS
    const struct fx_shadow_map *maps; /* plan->nshadow maps, in light order */
    int shadow_pcf;             /* 2 x 2 percentage-closer filter */
    const struct fx_pshadow *pshadow; /* plan->shadow_plane: the ground-plane mask */
#endif
} fx_frame_t;

/* Bytes of workspace the geometry of this plan needs (vertices, triangles,
 * per-material shading data), 8-byte aligned pieces. */
size_t fx_geometry_work_size(const fx_scene_t *scene, const fx_plan_t *plan);

/* Run the geometry stage into `work` (at least fx_geometry_work_size bytes).
 * Returns 0, or -ENOMEM when work_size is too small. */
int fx_geometry_run(fx_frame_t *frame, const fx_scene_t *scene, const fx_plan_t *plan, void *work,
                    size_t work_size);

/* Number of attributes a shading mode interpolates with nshadow shadow maps. */
static inline int fx_attr_count(fx_shading_t s, int nshadow)
{
    if (s == FX_SHADE_PHONG)
        return 6;
    if (s == FX_SHADE_GOURAUD)
        return nshadow ? 6 + 3 * nshadow : 3;
    return nshadow ? 3 : 0;
}

/* Flat shading with shadows: the illumination at the triangle's centroid
 * with its geometric normal, split into the terms of the shadow lights
 * and the rest (fx_shade_point_parts). */
void fx_geometry_flat_parts(const fx_frame_t *f, const fx_object_t *obj, const fx_vec3_t w[3],
                            uint32_t rest[3], uint32_t parts[][3]);

/* Unit geometric normal of a world-space triangle (exact cross product of
 * its edges, normalised); zero for a degenerate one. */
fx_vec3_t fx_geometry_face_normal(fx_vec3_t a, fx_vec3_t b, fx_vec3_t c);

/* Its direction before the normalisation: the cross product scaled by a
 * power of two so that its largest component is in [2^29, 2^30) (not a
 * unit vector; the shading normalises it, direction exact: the flat
 * colour); zero for a degenerate triangle. */
fx_vec3_t fx_geometry_face_dir(fx_vec3_t a, fx_vec3_t b, fx_vec3_t c);

/* Doubled signed area of a projected triangle, (X1-X0)(Y2-Y0) - (X2-X0)(Y1-Y0)
 * in sub-pixel units (y down: negative for a front face); within the guard
 * band |X|, |Y| < 2^21, so |area2| < 2^44. */
static inline int64_t fx_geometry_area2(const fx_vert_t *v0, const fx_vert_t *v1, const fx_vert_t *v2)
{
    return ((int64_t)v1->sx - v0->sx) * ((int64_t)v2->sy - v0->sy) -
           ((int64_t)v2->sx - v0->sx) * ((int64_t)v1->sy - v0->sy);
}

/* Project a clip-space vertex with w >= near: fills sx, sy, q. */
void fx_geometry_project(const fx_plan_t *plan, fx_vert_t *v);

#endif /* FIXEL_GEOMETRY_H */
