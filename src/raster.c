/*
 * fixel rasterizer: exact edge walking, perspective-correct barycentrics,
 * depth band test, and one span loop per shading mode (chosen per triangle,
 * specialised at compile time: no per-pixel function pointer).
 */
#include <string.h>

#include "fixel/clip.h"
#include "fixel/pixel.h"
#include "fixel/raster.h"

#define SUB_BITS FX_SUBPIXEL_BITS
#define SUB_ONE ((int64_t)1 << SUB_BITS)
#define SUB_HALF ((int64_t)1 << (SUB_BITS - 1))

#if defined(__GNUC__)
#define FX_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define FX_ALWAYS_INLINE inline
#endif

/* floor(n / d), d > 0. */
static int64_t floor_div(int64_t n, int64_t d)
{
    int64_t q = n / d;
    if (n % d != 0 && n < 0)
        q--;
    return q;
}

/* Exact walk of one edge's span bound from row to row:
 * bound = floor(m / d) kept as quotient f and remainder r in [0, d). */
typedef struct edge_walk {
    int64_t f, r, d, dq, dr;
} edge_walk_t;

static void walk_init(edge_walk_t *w, int64_t m, int64_t d, int64_t step)
{
    w->d = d;
    w->f = floor_div(m, d);
    w->r = m - w->f * d;
    w->dq = floor_div(step, d);
    w->dr = step - w->dq * d;
}

static inline void walk_step(edge_walk_t *w)
{
    w->f += w->dq;
    w->r += w->dr;
    if (w->r >= w->d) {
        w->f++;
        w->r -= w->d;
    }
}

/* E * 2^-s (s > 0: rounded down; s <= 0: exact). */
static inline int64_t scale_e(int64_t e, int s)
{
    return s > 0 ? fx_asr64(e, (unsigned)s) : e * ((int64_t)1 << -s);
}

static inline int32_t pos0(int32_t v) { return v < 0 ? 0 : v; }

static inline int32_t clamp_unit(int32_t c) { return c < 0 ? 0 : c > Q16_ONE ? Q16_ONE : c; }

/* Everything a span loop needs about its triangle. */
typedef struct setup {
    int32_t total;              /* doubled area scaled into [2^29, 2^30) */
    int s;                      /* that scale: e = E * 2^-s */
    uint32_t qq[3];             /* q_i * 2^-tq, the largest in [2^14, 2^15) */
    int tq;
    uint32_t kd;                /* 2^45 / total, in (2^15, 2^16] */
    /* interpolation: a = a0 + (b1 d1 + b2 d2) * 2^(ds - 14) */
    int32_t a0[FX_MAX_ATTR], d1[FX_MAX_ATTR], d2[FX_MAX_ATTR];
    int ds[2];                  /* per group: colour or position (0), normal (1) */
    const uint8_t *rgb;
    const fx_shade_mat_t *mat;
    const fx_plan_t *plan;
} setup_t;

static inline fx_depth_t pixel_depth(const setup_t *st, uint32_t sum)
{
#if FX_DEPTH_BITS == 16
    /* depth = q * 2^16 = sum * 2^(tq + 1) / total (see the derivation in
     * raster.h's conventions: sum ~ total * q / 2^(tq + 15) * 2^15). */
    uint32_t d = ((sum >> 15) * st->kd) >> (29 - st->tq);
    return (fx_depth_t)(d > 0xFFFFu ? 0xFFFFu : d == 0 ? 1u : d);
#else
    uint64_t d = ((uint64_t)sum * st->kd) >> (30 - st->tq);
    return (fx_depth_t)(d > 0xFFFFFFFFu ? 0xFFFFFFFFu : d == 0 ? 1u : d);
#endif
}

/* Perspective-correct (or affine) barycentrics of vertices 1 and 2 in Q14. */
static FX_ALWAYS_INLINE void bary(const setup_t *st, int32_t e1, int32_t e2, uint32_t w1,
                                  uint32_t w2, uint32_t sum, int32_t *b1, int32_t *b2)
{
#if FX_PERSPECTIVE
    /* b = w / sum: sum << k in [2^31, 2^32), r ~ 2^63 / (sum << k);
     * ((w << k) >> 16) * (r >> 16) < 2^32 since w <= sum. */
    int k = fx_clz32(sum);
    uint32_t rh = fx_recip_norm(sum << k) >> 16;
    (void)st;
    (void)e1;
    (void)e2;
    *b1 = (int32_t)((((w1 << k) >> 16) * rh) >> 17);
    *b2 = (int32_t)((((w2 << k) >> 16) * rh) >> 17);
#else
    /* b = e / total = (e >> 15) * (2^45 / total) >> 16. */
    (void)w1;
    (void)w2;
    (void)sum;
    *b1 = (int32_t)(((uint32_t)pos0(e1) >> 15) * st->kd >> 16);
    *b2 = (int32_t)(((uint32_t)pos0(e2) >> 15) * st->kd >> 16);
#endif
}

static inline int32_t interp(const setup_t *st, int i, int group, int32_t b1, int32_t b2)
{
    /* |b1 d1 + b2 d2| <= (b1 + b2) * 2^16 <= 2^30. */
    int32_t v = b1 * st->d1[i] + b2 * st->d2[i];
    int ds = st->ds[group];
    if (ds <= 14)
        return st->a0[i] + fx_asr32(v, (unsigned)(14 - ds));
    return fx_sat32((int64_t)st->a0[i] + (int64_t)v * ((int64_t)1 << (ds - 14)));
}

static FX_ALWAYS_INLINE void span(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                  fx_format_t fmt, int32_t e1, int32_t e2, int32_t de1,
                                  int32_t de2, const int mode)
{
    const int bpp = fx_format_bpp(fmt);

    for (;;) {
        int32_t e0 = st->total - e1 - e2;
        uint32_t w0 = ((uint32_t)pos0(e0) >> 15) * st->qq[0];
        uint32_t w1 = ((uint32_t)pos0(e1) >> 15) * st->qq[1];
        uint32_t w2 = ((uint32_t)pos0(e2) >> 15) * st->qq[2];
        uint32_t sum = (w0 + w1 + w2) | 1u;
        fx_depth_t z = pixel_depth(st, sum);

        if (z > *zb) {
            *zb = z;
            if (mode == FX_SHADE_FLAT) {
                fx_pixel_put(px, fmt, st->rgb[0], st->rgb[1], st->rgb[2]);
            } else {
                int32_t b1, b2;
                bary(st, e1, e2, w1, w2, sum, &b1, &b2);
                if (mode == FX_SHADE_GOURAUD) {
                    fx_pixel_put(px, fmt, fx_channel8(clamp_unit(interp(st, 0, 0, b1, b2))),
                                 fx_channel8(clamp_unit(interp(st, 1, 0, b1, b2))),
                                 fx_channel8(clamp_unit(interp(st, 2, 0, b1, b2))));
                } else {
                    fx_vec3_t p = fx_vec3(interp(st, 0, 0, b1, b2), interp(st, 1, 0, b1, b2),
                                          interp(st, 2, 0, b1, b2));
                    fx_vec3_t nrm = fx_vec3(interp(st, 3, 1, b1, b2), interp(st, 4, 1, b1, b2),
                                            interp(st, 5, 1, b1, b2));
                    fx_rgb_t c = fx_shade_point(&st->plan->shade, st->mat, p, nrm);
                    fx_pixel_put(px, fmt, fx_channel8(c.r), fx_channel8(c.g), fx_channel8(c.b));
                }
            }
        }
        if (--n == 0)
            break;
        /* Only reached when the span has another pixel, so |de| <= total. */
        e1 += de1;
        e2 += de2;
        px += bpp;
        zb++;
    }
}

static int bitlen64(uint64_t x) { return 64 - fx_clz64(x); }

/* Deltas of one attribute group, shifted so they stay below 2^16. */
static void setup_group(setup_t *st, const fx_vert_t *v[3], int first, int count, int group)
{
    int64_t d1[3], d2[3];
    uint64_t m = 0;
    int ds = 0;

    for (int i = 0; i < count; i++) {
        int j = first + i;
        st->a0[j] = v[0]->attr[j];
        d1[i] = (int64_t)v[1]->attr[j] - v[0]->attr[j];
        d2[i] = (int64_t)v[2]->attr[j] - v[0]->attr[j];
        uint64_t a1 = d1[i] < 0 ? (uint64_t)-d1[i] : (uint64_t)d1[i];
        uint64_t a2 = d2[i] < 0 ? (uint64_t)-d2[i] : (uint64_t)d2[i];
        m |= a1 | a2;
    }
    if (m >= ((uint64_t)1 << 16))
        ds = bitlen64(m) - 16;
    for (int i = 0; i < count; i++) {
        st->d1[first + i] = (int32_t)fx_asr64(d1[i], (unsigned)ds);
        st->d2[first + i] = (int32_t)fx_asr64(d2[i], (unsigned)ds);
    }
    st->ds[group] = ds;
}

void fx_raster_vertices(const fx_plan_t *plan, const fx_band_t *band, const fx_vert_t *v0,
                        const fx_vert_t *v1, const fx_vert_t *v2, fx_shading_t shading,
                        const uint8_t rgb[3], const fx_shade_mat_t *mat)
{
    const fx_vert_t *v[3] = {v0, v1, v2};
    int64_t A[3], B[3], C[3];
    edge_walk_t walk[3];
    int kind[3]; /* 1 lower bound, -1 upper bound, 0 horizontal */
    int64_t area2;
    setup_t st;
    int32_t ymin, ymax;
    int64_t r0, r1;
    int bpp = fx_format_bpp(band->format);

    area2 = ((int64_t)v[1]->sx - v[0]->sx) * ((int64_t)v[2]->sy - v[0]->sy) -
            ((int64_t)v[2]->sx - v[0]->sx) * ((int64_t)v[1]->sy - v[0]->sy);
    if (area2 == 0)
        return;
    if (area2 < 0) {
        const fx_vert_t *t = v[1];
        v[1] = v[2];
        v[2] = t;
        area2 = -area2;
    }

    ymin = v[0]->sy < v[1]->sy ? v[0]->sy : v[1]->sy;
    ymin = v[2]->sy < ymin ? v[2]->sy : ymin;
    ymax = v[0]->sy > v[1]->sy ? v[0]->sy : v[1]->sy;
    ymax = v[2]->sy > ymax ? v[2]->sy : ymax;
    r0 = -floor_div(-((int64_t)ymin - SUB_HALF), SUB_ONE);
    r1 = floor_div((int64_t)ymax - SUB_HALF, SUB_ONE);
    if (r0 < band->y0)
        r0 = band->y0;
    if (r1 > band->y0 + band->lines - 1)
        r1 = band->y0 + band->lines - 1;
    if (r0 > r1)
        return;

    memset(&st, 0, sizeof st);
    st.plan = plan;
    st.rgb = rgb;
    st.mat = mat;
    st.s = bitlen64((uint64_t)area2) - 30;
    st.total = (int32_t)scale_e(area2, st.s);
    {
        uint32_t qmax = v[0]->q > v[1]->q ? v[0]->q : v[1]->q;
        qmax = v[2]->q > qmax ? v[2]->q : qmax;
        st.tq = qmax >= (1u << 15) ? 32 - fx_clz32(qmax) - 15 : 0;
        for (int i = 0; i < 3; i++)
            st.qq[i] = v[i]->q >> st.tq;
        st.kd = (uint32_t)(((uint64_t)1 << 45) / (uint64_t)st.total);
    }
    if (shading == FX_SHADE_GOURAUD) {
        setup_group(&st, v, 0, 3, 0);
    } else if (shading == FX_SHADE_PHONG) {
        setup_group(&st, v, 0, 3, 0);
        setup_group(&st, v, 3, 3, 1);
    }

    /* Edge k is opposite vertex k, from v[k+1] to v[k+2]:
     * E(P) = A Px + B Py + C, positive inside, E(v[k]) = area2. */
    for (int k = 0; k < 3; k++) {
        const fx_vert_t *a = v[(k + 1) % 3], *b = v[(k + 2) % 3];
        int64_t yc = r0 * SUB_ONE + SUB_HALF;
        int64_t bias, K;
        A[k] = (int64_t)a->sy - b->sy;
        B[k] = (int64_t)b->sx - a->sx;
        C[k] = -(A[k] * a->sx + B[k] * a->sy);
        /* Top-left rule: samples on a top or left edge are inside. */
        bias = (A[k] > 0 || (A[k] == 0 && B[k] > 0)) ? 0 : 1;
        K = B[k] * yc + C[k] - bias; /* inside when A Xc + K >= 0 */
        if (A[k] > 0) {
            /* px >= ceil((-K - A h) / (A 2^S)) */
            int64_t d = A[k] * SUB_ONE;
            kind[k] = 1;
            walk_init(&walk[k], -K - A[k] * SUB_HALF + d - 1, d, -B[k] * SUB_ONE);
        } else if (A[k] < 0) {
            /* px <= floor((K + A h) / (-A 2^S)) */
            int64_t d = -A[k] * SUB_ONE;
            kind[k] = -1;
            walk_init(&walk[k], K + A[k] * SUB_HALF, d, B[k] * SUB_ONE);
        } else {
            kind[k] = 0;
            walk[k].f = K;              /* horizontal: inside when K >= 0 */
            walk[k].dq = B[k] * SUB_ONE;
        }
    }

    for (int64_t py = r0; py <= r1; py++) {
        int64_t xl = 0, xr = band->width - 1;
        int row_ok = 1;
        for (int k = 0; k < 3; k++) {
            if (kind[k] > 0) {
                if (walk[k].f > xl)
                    xl = walk[k].f;
            } else if (kind[k] < 0) {
                if (walk[k].f < xr)
                    xr = walk[k].f;
            } else if (walk[k].f < 0) {
                row_ok = 0;
            }
        }
        if (row_ok && xl <= xr) {
            int64_t xc = xl * SUB_ONE + SUB_HALF, yc = py * SUB_ONE + SUB_HALF;
            int32_t e1 = (int32_t)scale_e(A[1] * xc + B[1] * yc + C[1], st.s);
            int32_t e2 = (int32_t)scale_e(A[2] * xc + B[2] * yc + C[2], st.s);
            int32_t de1 = fx_sat32(scale_e(A[1] * SUB_ONE, st.s));
            int32_t de2 = fx_sat32(scale_e(A[2] * SUB_ONE, st.s));
            size_t off = (size_t)(py - band->y0) * (size_t)band->width + (size_t)xl;
            uint8_t *px = band->pixels + off * (size_t)bpp;
            fx_depth_t *zb = band->depth + off;
            int n = (int)(xr - xl + 1);

            switch (shading) {
#if FX_ENABLE_FLAT
            case FX_SHADE_FLAT:
                span(&st, px, zb, n, band->format, e1, e2, de1, de2, FX_SHADE_FLAT);
                break;
#endif
#if FX_ENABLE_GOURAUD
            case FX_SHADE_GOURAUD:
                span(&st, px, zb, n, band->format, e1, e2, de1, de2, FX_SHADE_GOURAUD);
                break;
#endif
#if FX_ENABLE_PHONG
            case FX_SHADE_PHONG:
                span(&st, px, zb, n, band->format, e1, e2, de1, de2, FX_SHADE_PHONG);
                break;
#endif
            default:
                break;
            }
        }
        for (int k = 0; k < 3; k++) {
            if (kind[k])
                walk_step(&walk[k]);
            else
                walk[k].f += walk[k].dq;
        }
    }
}

void fx_raster_triangle(const fx_frame_t *f, const fx_band_t *band, const fx_tri_t *tri)
{
    const fx_vert_t *a = &f->verts[tri->v[0]], *b = &f->verts[tri->v[1]], *c = &f->verts[tri->v[2]];
    const fx_object_t *obj = &f->scene->objects[tri->object];
    const fx_shade_mat_t *mat = &f->mats[obj->material];
    fx_shading_t shading = (fx_shading_t)tri->shading;

    if (tri->row_max < band->y0 || tri->row_min >= band->y0 + band->lines)
        return;
    if (tri->flags & FX_TRI_CLIP) {
        fx_vert_t poly[FX_CLIP_MAX_VERTS];
        int n = fx_clip_triangle(f->plan, a, b, c, fx_attr_count(shading), poly);
        for (int i = 1; i + 1 < n; i++)
            fx_raster_vertices(f->plan, band, &poly[0], &poly[i], &poly[i + 1], shading,
                               tri->flat_rgb, mat);
        return;
    }
    fx_raster_vertices(f->plan, band, a, b, c, shading, tri->flat_rgb, mat);
}
