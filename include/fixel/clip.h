/*
 * fixel clipping in homogeneous clip space.
 *
 * Planes (all linear in cx, cy, cw, so clipping before the perspective
 * divide neither drops nor warps a triangle):
 *   near  cw >= near        far   cw <= far
 *   guard |cx| <= FX_GUARD * cw, |cy| <= FX_GUARD * cw
 * The screen planes |cx| <= cw, |cy| <= cw are only used to reject
 * triangles wholly outside the view; inside the guard band the rasterizer's
 * own row and column limits do the screen clipping.
 */
#ifndef FIXEL_CLIP_H
#define FIXEL_CLIP_H

#include "fixel/geometry.h"

enum {
    FX_OUT_NEAR = 1 << 0,
    FX_OUT_FAR = 1 << 1,
    FX_OUT_GUARD = 1 << 2,      /* outside any of the four guard planes */
    FX_OUT_LEFT = 1 << 3,       /* screen planes, for rejection only */
    FX_OUT_RIGHT = 1 << 4,
    FX_OUT_BOTTOM = 1 << 5,
    FX_OUT_TOP = 1 << 6,
};
#define FX_OUT_NEEDS_CLIP (FX_OUT_NEAR | FX_OUT_FAR | FX_OUT_GUARD)
#define FX_OUT_REJECT (FX_OUT_NEAR | FX_OUT_FAR | FX_OUT_LEFT | FX_OUT_RIGHT | FX_OUT_BOTTOM | FX_OUT_TOP)

/* A triangle clipped by 6 planes has at most 3 + 6 vertices. */
#define FX_CLIP_MAX_VERTS 9

unsigned fx_clip_outcode(const fx_plan_t *plan, const fx_vert_t *v);

/* Clip triangle (a, b, c) against near, far and the guard band; writes the
 * convex polygon (same winding) into out and returns its vertex count
 * (0 when nothing is left, else 3..9). Output vertices are projected
 * (sx, sy, q valid). nattr attributes are interpolated. */
int fx_clip_triangle(const fx_plan_t *plan, const fx_vert_t *a, const fx_vert_t *b,
                     const fx_vert_t *c, int nattr, fx_vert_t out[FX_CLIP_MAX_VERTS]);

#endif /* FIXEL_CLIP_H */
