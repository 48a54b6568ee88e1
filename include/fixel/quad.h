/*
 * fixel quadratic interpolation over a screen triangle: the six-node
 * quadratic triangle, for values that change smoothly across a triangle
 * (perspective-correct colours, the span evaluator's light samples, the
 * Phong colour where it is smooth). A value given at the corners and the
 * edges' screen midpoints becomes a quadratic of the pixel position,
 * stepped along a row by forward differences (value += d, d += dd): two
 * additions per pixel, whatever the value's cost at a point.
 *
 * CONVENTIONS
 *   Nodes (fx_quad_node): screen barycentrics in sixths. 0..2 the corners,
 *   3..5 the edges' middles (01, 12, 02), 6 the centroid, 7..12 the six
 *   points of weights 3, 2, 1 in every order. The fit takes nodes 0..5;
 *   6..12 check it (of the cubic error terms that vanish at the six fit
 *   nodes, the bubble shows at 6, the three l_i l_j (l_i - l_j) at 7..12,
 *   with both signs whatever the corners' order).
 *   Pixels: X, Y integer offsets from the reference pixel (the one holding
 *   corner 0); the barycentrics l1 = u, l2 = v are u = u0 + ux X + uy Y
 *   (likewise v) in Q28 (fx_quad_frame_t, set up by the rasterizer).
 *   Coefficients c0..c5 of 1, X, Y, X^2, XY, Y^2 in units of value 2^-sc.
 */
#ifndef FIXEL_QUAD_H
#define FIXEL_QUAD_H

#include <stdint.h>
#include "fixel/geometry.h"

enum { FX_QUAD_FIT = 6, FX_QUAD_CENTRE = 6, FX_QUAD_NODES = 13 };
extern const uint8_t fx_quad_node[FX_QUAD_NODES][3];

typedef struct fx_quad_frame {
    int32_t qx, qy;                 /* the reference pixel */
    int64_t ux, uy, vx, vy, u0, v0; /* Q28, each |.| <= 2^28 (fx_quad_frame_ok) */
} fx_quad_frame_t;

/* 1 when every gradient is at most 1 per pixel (slivers fail: their
 * coefficients could pass 2^63). */
int fx_quad_frame_ok(const fx_quad_frame_t *g);

/* Attributes 0 .. na-1 (na <= 6) at the screen point with barycentrics b
 * (sixths), perspective-correct: corner i weighted by b_i q_i (q = near/w),
 * x = sum b_i q_i x_i / sum b_i q_i (FX_PERSPECTIVE 0: the rasterizer's
 * affine weights b_i). Within 1 LSB of the exact mean. */
void fx_quad_persp(const fx_vert_t *const v[3], const uint8_t b[3], int na, int32_t *out);

/* 36 times the quadratic's value at node k (k >= FX_QUAD_FIT) from the
 * values f at the fit nodes: Q = sum s_i l_i (2 l_i - 1) + 4 sum m_ij l_i l_j. */
int64_t fx_quad_at36(const int64_t f[FX_QUAD_FIT], int k);

/* The same in 32-bit arithmetic for |f| < 2^24 (the result below 2^30):
 * no 64-bit product, which Cortex-M0 makes a library call. */
int32_t fx_quad_at36_32(const int32_t f[FX_QUAD_FIT], int k);

/* fx_quad_at36's weights at node k: 36 Q(k) = sum w_i f_i, |w| summing to
 * at most 60 (for several values at one node without copying them). */
static inline void fx_quad_w36(int k, int32_t w[FX_QUAD_FIT])
{
    const uint8_t *b = fx_quad_node[k];
    w[0] = b[0] * (2 * b[0] - 6);
    w[1] = b[1] * (2 * b[1] - 6);
    w[2] = b[2] * (2 * b[2] - 6);
    w[3] = 4 * b[0] * b[1];
    w[4] = 4 * b[1] * b[2];
    w[5] = 4 * b[0] * b[2];
}

/* n / 36 as C divides (toward zero) for every int32 n, by the reciprocal
 * M = ceil(2^37 / 36) (36 M = 2^37 + 16: floor(|n| M / 2^37) =
 * floor(|n| / 36) while |n| 16 < 2^37 / 36 * 36, i.e. |n| < 2^33): one
 * 32 x 32 product, where Cortex-M0 has no divide instruction nor the 64-bit
 * product a compiler turns a division by a constant into. */
static inline int32_t fx_quad_div36(int32_t n)
{
    const uint32_t a = n < 0 ? 0u - (uint32_t)n : (uint32_t)n;
    const uint32_t q = (uint32_t)(fx_umul64(a, 3817748708u) >> 37);
    return n < 0 ? -(int32_t)q : (int32_t)q;
}

/* c0..c5 of the quadratic through f, units value 2^-sc, for |f| < 2^24 and
 * |f| 2^sc < 2^56 (colours: 255 c in Q16 with sc = 24; samples: Q1.15 with
 * sc = 40). */
void fx_quad_coeffs(const int64_t f[FX_QUAD_FIT], const fx_quad_frame_t *g, int sc, int64_t c[6]);

/* The value and its forward differences along a row at pixel (X, Y)
 * (wrapping arithmetic: exact wherever the value fits, i.e. inside the
 * triangle). */
static inline void fx_quad_row(const int64_t c[6], int32_t X, int32_t Y, uint64_t *val, uint64_t *d,
                               uint64_t *dd)
{
    /* |X|, |Y| < 2^15 (pixel offsets inside the guard band are below 2^13):
     * the squares and the product fit int32 */
    *val = (uint64_t)c[0] + fx_mul64_32((uint64_t)c[1], X) + fx_mul64_32((uint64_t)c[2], Y) +
           fx_mul64_32((uint64_t)c[3], X * X) + fx_mul64_32((uint64_t)c[4], X * Y) +
           fx_mul64_32((uint64_t)c[5], Y * Y);
    *d = (uint64_t)c[1] + fx_mul64_32((uint64_t)c[3], 2 * X + 1) + fx_mul64_32((uint64_t)c[4], Y);
    *dd = (uint64_t)c[3] * 2u;
}

#endif /* FIXEL_QUAD_H */
