/*
 * fixel quadratic interpolation over a screen triangle (see fixel/quad.h).
 */
#include "fixel/quad.h"

const uint8_t fx_quad_node[FX_QUAD_NODES][3] = {
    {6, 0, 0}, {0, 6, 0}, {0, 0, 6}, {3, 3, 0}, {0, 3, 3}, {3, 0, 3},
    {2, 2, 2}, {3, 2, 1}, {1, 3, 2}, {2, 1, 3}, {3, 1, 2}, {2, 3, 1}, {1, 2, 3},
};

int fx_quad_frame_ok(const fx_quad_frame_t *g)
{
    const int64_t lim = (int64_t)1 << 28;
    const int64_t t[4] = {g->ux, g->uy, g->vx, g->vy};
    for (int i = 0; i < 4; i++)
        if (t[i] > lim || t[i] < -lim)
            return 0;
    return 1;
}

void fx_quad_persp(const fx_vert_t *const v[3], const uint8_t b[3], int na, int32_t *out)
{
    uint32_t qw[3], qs = 0, rq, qmax = 0;
    int64_t d[6] = {0, 0, 0, 0, 0, 0};
    int c, up;

    /* the weights q_i scaled so that the largest is in [2^26, 2^27)
     * (relative weights kept; a q below 2^-27 of the largest weighs nothing),
     * so that sum b_i q_i < 2^30 */
    for (int i = 0; i < 3; i++)
        qmax = v[i]->q > qmax ? v[i]->q : qmax;
    up = fx_clz32(qmax | 1u) - 5; /* bit length 27 */
    for (int i = 0; i < 3; i++) {
        qw[i] = up >= 0 ? v[i]->q << up : v[i]->q >> -up;
        if (!FX_PERSPECTIVE)
            qw[i] = 1u << 26; /* affine: the rasterizer's weights are the screen's */
        qs += b[i] * qw[i];
    }
    if (qs == 0) { /* no weight at all: not a projected triangle */
        for (int j = 0; j < na; j++)
            out[j] = v[0]->attr[j];
        return;
    }
    /* w_i = b_i q_i / qs in Q30: 1 / qs = rq 2^(c - 63) */
    c = fx_clz32(qs);
    rq = fx_recip_norm(qs << c);
    for (int i = 1; i < 3; i++) {
        /* b_i q_i < 2^30: 32 x 32 products (fx_smul64, fx_umul64: no 64 x 64
         * library call on Cortex-M0) */
        int32_t w = (int32_t)(fx_umul64(b[i] * qw[i], rq) >> (33 - c)); /* Q30, <= 2^30 */
        for (int j = 0; j < na; j++) {
            int64_t a = (int64_t)v[i]->attr[j] - v[0]->attr[j]; /* < 2^32: w a < 2^62 */
            d[j] += a >= INT32_MIN && a <= INT32_MAX ? fx_smul64(w, (int32_t)a) : w * a;
        }
    }
    /* a convex combination of int32 values: fits int32 */
    for (int j = 0; j < na; j++)
        out[j] = (int32_t)((int64_t)v[0]->attr[j] + fx_asr64(d[j], 30));
}

int32_t fx_quad_at36_32(const int32_t f[FX_QUAD_FIT], int k)
{
    const uint8_t *b = fx_quad_node[k];
    /* the weights' magnitudes sum to at most 60 (the centroid): < 2^30 */
    return f[0] * (b[0] * (2 * b[0] - 6)) + f[1] * (b[1] * (2 * b[1] - 6)) + f[2] * (b[2] * (2 * b[2] - 6)) +
           4 * (f[3] * (b[0] * b[1]) + f[4] * (b[1] * b[2]) + f[5] * (b[0] * b[2]));
}

int64_t fx_quad_at36(const int64_t f[FX_QUAD_FIT], int k)
{
    const uint8_t *b = fx_quad_node[k];
    return f[0] * b[0] * (2 * b[0] - 6) + f[1] * b[1] * (2 * b[1] - 6) + f[2] * b[2] * (2 * b[2] - 6) +
           4 * (f[3] * b[0] * b[1] + f[4] * b[1] * b[2] + f[5] * b[0] * b[2]);
}

/*
 *   Q = s0 + a1 u + a2 v + b11 u^2 + b12 u v + b22 v^2 in u = l1, v = l2 with
 *   a1 = 4 m01 - 3 s0 - s1, a2 = 4 m02 - 3 s0 - s2,
 *   b11 = 2 s0 + 2 s1 - 4 m01, b22 = 2 s0 + 2 s2 - 4 m02, b12 = 4 (s0 - m01 + m12 - m02),
 * and u = u0 + ux X + uy Y (likewise v). |f| < 2^24: |a| < 2^27, |b| < 2^29;
 * the barycentric terms Q28 (<= 2^28) and their 16-bit copies: each
 * second-order product below 2^61 and each first-order one below 2^55, and
 * with |f| 2^sc < 2^56 the results fit.
 */
void fx_quad_coeffs(const int64_t f[FX_QUAD_FIT], const fx_quad_frame_t *g, int sc, int64_t c[6])
{
    const int64_t a1 = 4 * f[3] - 3 * f[0] - f[1], a2 = 4 * f[5] - 3 * f[0] - f[2];
    const int64_t b11 = 2 * f[0] + 2 * f[1] - 4 * f[3], b22 = 2 * f[0] + 2 * f[2] - 4 * f[5];
    const int64_t b12 = 4 * (f[0] - f[3] + f[4] - f[5]);
    /* copies of the barycentric terms with at most 16 significant bits,
     * Q(28 - r) for the largest of them: the second-order parts' precision
     * follows the triangle's own scale (relative 2^-16) */
    uint64_t mx = 0;
    int r;
    const int64_t *gt[6] = {&g->ux, &g->uy, &g->vx, &g->vy, &g->u0, &g->v0};
    for (int k = 0; k < 6; k++)
        mx |= *gt[k] < 0 ? (uint64_t)-*gt[k] : (uint64_t)*gt[k];
    r = 64 - fx_clz64(mx | 1u) - 16; /* bit length - 16, <= 13 (each <= 2^28) */
    if (r < 0)
        r = 0;
    const int64_t uxs = fx_asr64(g->ux, (unsigned)r), uys = fx_asr64(g->uy, (unsigned)r),
                  vxs = fx_asr64(g->vx, (unsigned)r);
    const int64_t vys = fx_asr64(g->vy, (unsigned)r), u0s = fx_asr64(g->u0, (unsigned)r),
                  v0s = fx_asr64(g->v0, (unsigned)r);
    const int q2 = 56 - 2 * r; /* the second-order parts' format */
    int64_t t1[3], t2[6];

    /* first-order parts (Q28) and second-order parts (Q(56 - 2r)) */
    t1[0] = a1 * g->u0 + a2 * g->v0;
    t1[1] = a1 * g->ux + a2 * g->vx;
    t1[2] = a1 * g->uy + a2 * g->vy;
    t2[0] = b11 * u0s * u0s + b12 * u0s * v0s + b22 * v0s * v0s;
    t2[1] = 2 * b11 * u0s * uxs + b12 * (u0s * vxs + v0s * uxs) + 2 * b22 * v0s * vxs;
    t2[2] = 2 * b11 * u0s * uys + b12 * (u0s * vys + v0s * uys) + 2 * b22 * v0s * vys;
    t2[3] = b11 * uxs * uxs + b12 * uxs * vxs + b22 * vxs * vxs;
    t2[4] = 2 * b11 * uxs * uys + b12 * (uxs * vys + uys * vxs) + 2 * b22 * vxs * vys;
    t2[5] = b11 * uys * uys + b12 * uys * vys + b22 * vys * vys;
    for (int k = 0; k < 6; k++) {
        int64_t v = sc >= q2 ? t2[k] * ((int64_t)1 << (sc - q2)) : fx_asr64(t2[k], (unsigned)(q2 - sc));
        if (k < 3)
            v += sc >= 28 ? t1[k] * ((int64_t)1 << (sc - 28)) : fx_asr64(t1[k], (unsigned)(28 - sc));
        c[k] = v;
    }
    c[0] += f[0] * ((int64_t)1 << sc);
}
