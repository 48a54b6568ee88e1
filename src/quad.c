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
    int32_t w[2];
    int c, up;

    /* the weights q_i scaled so that the largest is in [2^26, 2^27)
     * (relative weights kept; a q below 2^-27 of the largest weighs nothing),
     * so that sum b_i q_i < 2^30 */
    /* a corner (of a projected vertex): the vertex's own values exactly
     * (the weights below come within a few units of them: the rounded
     * reciprocal) and without the products */
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        if (b[i] == 6 && v[i]->q != 0) {
            for (int j = 0; j < na; j++)
                out[j] = v[i]->attr[j];
            return;
        }
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        qmax = v[i]->q > qmax ? v[i]->q : qmax;
    up = fx_clz32(qmax | 1u) - 5; /* bit length 27 */
    FX_UNROLL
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
    FX_UNROLL
    for (int i = 1; i < 3; i++) {
        /* b_i q_i < 2^30: 32 x 32 products (fx_smul64, fx_umul64: no 64 x 64
         * library call on Cortex-M0) */
        w[i - 1] = b[i] ? (int32_t)(fx_umul64(b[i] * qw[i], rq) >> (33 - c)) : 0; /* Q30, <= 2^30 */
    }
    for (int j = 0; j < na; j++) {
        const int32_t a0 = v[0]->attr[j];
        int64_t d = 0;
#if FX_ARMV6M
        /* both differences below 2^15 (a small triangle's positions and
         * normals): w = wh 2^15 + wl (0 <= w <= 2^30), the two products of
         * each half summed in 32 bits (each below 2^30), not fx_smul64
         * calls (Cortex-M0) */
        {
            int32_t e1, e2;
            if (!__builtin_sub_overflow(v[1]->attr[j], a0, &e1) && !__builtin_sub_overflow(v[2]->attr[j], a0, &e2) &&
                (fx_mag32(e1) | fx_mag32(e2)) < 32768u) {
                const int32_t hi = (w[0] >> 15) * e1 + (w[1] >> 15) * e2;
                const int32_t lo = (w[0] & 32767) * e1 + (w[1] & 32767) * e2;
                /* floor((2^15 hi + lo) / 2^30) = floor((hi + floor(lo / 2^15)) / 2^15),
                 * |hi| <= 2^30 (w_1 + w_2 <= 2^30) */
                out[j] = a0 + fx_asr32(hi + fx_asr32(lo, 15), 15);
                continue;
            }
        }
#endif
        FX_UNROLL
        for (int i = 0; i < 2; i++) {
            /* the difference (< 2^32: w a < 2^62); on 32-bit targets in
             * 32 bits where it fits (a 32 x 32 product instead of 64-bit
             * arithmetic throughout: with the rest of this rewrite, one
             * accumulator per attribute, Cortex-M0 -2.6 %, Cortex-M3
             * -2.3 % of the peer sphere's Phong frame); a zero weight (a node on the opposite edge) adds
             * nothing */
            int32_t a;
            if (w[i] == 0)
                continue;
            if (UINTPTR_MAX <= UINT32_MAX && !__builtin_sub_overflow(v[1 + i]->attr[j], a0, &a))
                d += fx_smul64(w[i], a);
            else
                d += w[i] * ((int64_t)v[1 + i]->attr[j] - a0);
        }
        /* a convex combination of int32 values: fits int32 */
        out[j] = (int32_t)((int64_t)a0 + fx_asr64(d, 30));
    }
}

int32_t fx_quad_at36_32(const int32_t f[FX_QUAD_FIT], int k)
{
    int32_t w[FX_QUAD_FIT], s = 0;
    fx_quad_w36(k, w);
    /* the weights' magnitudes sum to at most 60 (the centroid): < 2^30 */
    for (int i = 0; i < FX_QUAD_FIT; i++)
        s += w[i] * f[i];
    return s;
}

int64_t fx_quad_at36(const int64_t f[FX_QUAD_FIT], int k)
{
    int32_t w[FX_QUAD_FIT];
    int64_t s = 0;
    fx_quad_w36(k, w);
    /* the weights are small integers (|w| <= 60): 64 x 32 products */
    for (int i = 0; i < FX_QUAD_FIT; i++)
        s += fx_mul64x32(f[i], w[i]);
    return s;
}

/*
 *   Q = s0 + a1 u + a2 v + b11 u^2 + b12 u v + b22 v^2 in u = l1, v = l2 with
 *   a1 = 4 m01 - 3 s0 - s1, a2 = 4 m02 - 3 s0 - s2,
 *   b11 = 2 s0 + 2 s1 - 4 m01, b22 = 2 s0 + 2 s2 - 4 m02, b12 = 4 (s0 - m01 + m12 - m02),
 * and u = u0 + ux X + uy Y (likewise v). |f| < 2^24: |a|, |b11|, |b22| < 2^27, |b12| < 2^28;
 * the barycentric terms Q28 (<= 2^28) and their 16-bit copies: each
 * second-order product below 2^61 and each first-order one below 2^55, and
 * with |f| 2^sc < 2^56 the results fit.
 */
/* v 2^s for a product that fits int64: a shift, not a 64-bit library
 * product by a variable power of two (Cortex-M0). */
static int64_t shl64(int64_t v, unsigned s)
{
    return (int64_t)((uint64_t)v << s);
}

void fx_quad_coeffs(const int64_t f[FX_QUAD_FIT], const fx_quad_frame_t *g, int sc, int64_t c[6])
{
    for (int i = 0; i < FX_QUAD_FIT; i++) /* the 32-bit products below rely on it */
        FX_ASSERT(f[i] > -((int64_t)1 << 24) && f[i] < ((int64_t)1 << 24));
    /* |f| < 2^24: the combinations in 32 bits (|a|, |b11|, |b22| < 2^27,
     * |b12| < 2^28; Cortex-M0 pays for 64-bit ones in registers) */
    const int32_t f0 = (int32_t)f[0], f1 = (int32_t)f[1], f2 = (int32_t)f[2], f3 = (int32_t)f[3],
                  f4 = (int32_t)f[4], f5 = (int32_t)f[5];
    const int32_t a1 = 4 * f3 - 3 * f0 - f1, a2 = 4 * f5 - 3 * f0 - f2;
    const int32_t b11 = 2 * f0 + 2 * f1 - 4 * f3, b22 = 2 * f0 + 2 * f2 - 4 * f5;
    const int32_t b12 = 4 * (f0 - f3 + f4 - f5);
    /* copies of the barycentric terms with at most 16 significant bits,
     * Q(28 - r) for the largest of them: the second-order parts' precision
     * follows the triangle's own scale (relative 2^-16) */
    /* (each term at most 2^28 in magnitude: 32-bit values) */
    const int32_t gt[6] = {(int32_t)g->ux, (int32_t)g->uy, (int32_t)g->vx,
                           (int32_t)g->vy, (int32_t)g->u0, (int32_t)g->v0};
    uint32_t mx = 0;
    int r;
    for (int k = 0; k < 6; k++)
        mx |= gt[k] < 0 ? 0u - (uint32_t)gt[k] : (uint32_t)gt[k];
    r = 32 - fx_clz32(mx | 1u) - 16; /* bit length - 16, <= 13 */
    if (r < 0)
        r = 0;
    const int32_t uxs = fx_asr32(gt[0], (unsigned)r), uys = fx_asr32(gt[1], (unsigned)r),
                  vxs = fx_asr32(gt[2], (unsigned)r);
    const int32_t vys = fx_asr32(gt[3], (unsigned)r), u0s = fx_asr32(gt[4], (unsigned)r),
                  v0s = fx_asr32(gt[5], (unsigned)r);
    const int q2 = 56 - 2 * r; /* the second-order parts' format */
    int64_t t1[3], t2[6];

    /* first-order parts (Q28) and second-order parts (Q(56 - 2r)); with
     * w_i = (u_i, v_i) for i = 0, x, y and the symmetric form
     * B(p, q) = b11 p_u q_u + h (p_u q_v + p_v q_u) + b22 p_v q_v, h = b12 / 2
     * (b12 is a multiple of 4): t2 = B(0,0), 2B(0,x), 2B(0,y), B(x,x),
     * 2B(x,y), B(y,y), the same integers as the expanded sums. Products as
     * 32 x 32 ones (|a| < 2^27 and the frame's terms <= 2^28 fit int32),
     * and, |b| < 2^27 and |w| <= 2^16 so |M w| < 2^44, as fx_smul64_split
     * (S = 15) and fx_smul44x16 ones: on Cortex-M0 inline 32-bit products
     * instead of fx_smul64 / fx_umul64 calls (the peer sphere's Phong frame
     * 11,653,360 -> 11,574,840 instructions; -Os keeps the calls). */
    const int32_t h = b12 / 2;
    const int32_t wu[3] = {u0s, uxs, uys};
    const int32_t wv[3] = {v0s, vxs, vys};
    int64_t mu[3], mv[3]; /* M w_i */
    FX_UNROLL
    for (int i = 0; i < 3; i++) {
        mu[i] = fx_smul64_split(b11, wu[i], 15) + fx_smul64_split(h, wv[i], 15);
        mv[i] = fx_smul64_split(h, wu[i], 15) + fx_smul64_split(b22, wv[i], 15);
    }
#define QB(i, j) (fx_smul44x16(mu[j], wu[i]) + fx_smul44x16(mv[j], wv[i]))
    t1[0] = fx_smul64(a1, gt[4]) + fx_smul64(a2, gt[5]);
    t1[1] = fx_smul64(a1, gt[0]) + fx_smul64(a2, gt[2]);
    t1[2] = fx_smul64(a1, gt[1]) + fx_smul64(a2, gt[3]);
    t2[0] = QB(0, 0);
    t2[1] = 2 * QB(0, 1);
    t2[2] = 2 * QB(0, 2);
    t2[3] = QB(1, 1);
    t2[4] = 2 * QB(1, 2);
    t2[5] = QB(2, 2);
#undef QB
    for (int k = 0; k < 6; k++) {
        int64_t v = sc >= q2 ? shl64(t2[k], (unsigned)(sc - q2)) : fx_asr64(t2[k], (unsigned)(q2 - sc));
        if (k < 3)
            v += sc >= 28 ? shl64(t1[k], (unsigned)(sc - 28)) : fx_asr64(t1[k], (unsigned)(28 - sc));
        c[k] = v;
    }
    c[0] += shl64(f0, (unsigned)sc);
}
