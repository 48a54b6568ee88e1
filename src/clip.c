/*
 * fixel clipping: Sutherland-Hodgman in clip space, one plane at a time.
 */
#include <string.h>

#include "fixel/clip.h"

enum { PLANE_NEAR, PLANE_FAR, PLANE_LEFT, PLANE_RIGHT, PLANE_BOTTOM, PLANE_TOP, PLANE_COUNT };

unsigned fx_clip_outcode(const fx_plan_t *plan, const fx_vert_t *v)
{
    int64_t w = v->cw;
    unsigned oc = 0;

    if (v->cw < plan->near_z)
        oc |= FX_OUT_NEAR;
    if (v->cw > plan->far_z)
        oc |= FX_OUT_FAR;
    _Static_assert(FX_GUARD <= 4, "|FX_GUARD cw| < 2^31 for |cw| < 2^29");
    if (v->cw > -((int32_t)1 << 29) && v->cw < ((int32_t)1 << 29)) {
        /* the side tests in 32 bits (no 64-bit compares on Cortex-M0) */
        const int32_t w32 = v->cw, g32 = FX_GUARD * v->cw;
        if (v->cx < -g32 || v->cx > g32 || v->cy < -g32 || v->cy > g32)
            oc |= FX_OUT_GUARD;
        if (v->cx < -w32)
            oc |= FX_OUT_LEFT;
        if (v->cx > w32)
            oc |= FX_OUT_RIGHT;
        if (v->cy < -w32)
            oc |= FX_OUT_BOTTOM;
        if (v->cy > w32)
            oc |= FX_OUT_TOP;
        return oc;
    }

    /* |cw| >= 2^29: the guard FX_GUARD |cw| >= 2^31 holds every int32 cx
     * and cy for cw > 0 and none for cw < 0 (the guard band is then
     * empty: -gw > gw) */
    _Static_assert(FX_GUARD >= 4, "FX_GUARD 2^29 must reach beyond int32");
    if (v->cw < 0)
        oc |= FX_OUT_GUARD;
    if (v->cx < -w)
        oc |= FX_OUT_LEFT;
    if (v->cx > w)
        oc |= FX_OUT_RIGHT;
    if (v->cy < -w)
        oc |= FX_OUT_BOTTOM;
    if (v->cy > w)
        oc |= FX_OUT_TOP;
    return oc;
}

/* Signed distance to a plane, Q16.16 in int64 (inside >= 0).
 * |cx|, |cy|, |cw| < 2^31, so |d| < 2^34. */
static int64_t plane_dist(const fx_plan_t *plan, int plane, const fx_vert_t *v)
{
    int64_t gw = (int64_t)FX_GUARD * v->cw;
    switch (plane) {
    case PLANE_NEAR: return (int64_t)v->cw - plan->near_z;
    case PLANE_FAR: return (int64_t)plan->far_z - v->cw;
    case PLANE_LEFT: return gw + v->cx;
    case PLANE_RIGHT: return gw - v->cx;
    case PLANE_BOTTOM: return gw + v->cy;
    default: return gw - v->cy;
    }
}

static FX_OUTLINE int32_t lerp_q30(int32_t a, int32_t b, int64_t t)
{
    /* |b - a| < 2^32 and 0 <= t <= 2^30: the product fits in 2^62. */
    return fx_sat32((int64_t)a + fx_rshift_round64(((int64_t)b - a) * t, 30));
}

/* Point where edge a -> b crosses the plane (da >= 0 > db or the reverse). */
static void intersect(const fx_plan_t *plan, int plane, const fx_vert_t *a, int64_t da,
                      const fx_vert_t *b, int64_t db, int nattr, fx_vert_t *out)
{
    int64_t num = da, den = da - db;
    int64_t t;

    if (den < 0) {
        num = -num;
        den = -den;
    }
    /* 0 <= num <= den < 2^35: shrink both below 2^32 so num << 30 fits. */
    while (den >= ((int64_t)1 << 32)) {
        num = fx_asr64(num, 1);
        den = fx_asr64(den, 1);
    }
    t = den ? ((num << 30) + den / 2) / den : 0;
    if (t > Q30_ONE)
        t = Q30_ONE;

    out->cx = lerp_q30(a->cx, b->cx, t);
    out->cy = lerp_q30(a->cy, b->cy, t);
    out->cw = lerp_q30(a->cw, b->cw, t);
    for (int i = 0; i < nattr; i++)
        out->attr[i] = lerp_q30(a->attr[i], b->attr[i], t);

    /* Put the new vertex exactly on the plane, so rounding can never leave
     * it just outside (a vertex in front of the near plane is required by
     * the projection). */
    switch (plane) {
    case PLANE_NEAR: out->cw = plan->near_z; break;
    case PLANE_FAR: out->cw = plan->far_z; break;
    case PLANE_LEFT: out->cx = fx_sat32(-(int64_t)FX_GUARD * out->cw); break;
    case PLANE_RIGHT: out->cx = fx_sat32((int64_t)FX_GUARD * out->cw); break;
    case PLANE_BOTTOM: out->cy = fx_sat32(-(int64_t)FX_GUARD * out->cw); break;
    default: out->cy = fx_sat32((int64_t)FX_GUARD * out->cw); break;
    }
}

int fx_clip_triangle(const fx_plan_t *plan, const fx_vert_t *a, const fx_vert_t *b,
                     const fx_vert_t *c, int nattr, fx_vert_t out[FX_CLIP_MAX_VERTS])
{
    fx_vert_t buf[2][FX_CLIP_MAX_VERTS];
    fx_vert_t *src = buf[0], *dst = buf[1];
    int n = 3;

    src[0] = *a;
    src[1] = *b;
    src[2] = *c;
    for (int plane = 0; plane < PLANE_COUNT && n > 0; plane++) {
        int64_t d[FX_CLIP_MAX_VERTS];
        int inside = 0, m = 0;
        for (int i = 0; i < n; i++) {
            d[i] = plane_dist(plan, plane, &src[i]);
            inside += d[i] >= 0;
        }
        if (inside == n)
            continue;
        for (int i = 0; i < n; i++) {
            int j = i + 1 == n ? 0 : i + 1;
            if (d[i] >= 0)
                dst[m++] = src[i];
            if ((d[i] >= 0) != (d[j] >= 0))
                intersect(plan, plane, &src[i], d[i], &src[j], d[j], nattr, &dst[m++]);
        }
        fx_vert_t *tmp = src;
        src = dst;
        dst = tmp;
        n = m;
    }
    if (n < 3)
        return 0;
    for (int i = 0; i < n; i++) {
        out[i] = src[i];
        fx_geometry_project(plan, &out[i]);
    }
    return n;
}
