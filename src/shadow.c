/*
 * fixel shadow maps: fitting, an integer depth rasterizer, the per-point
 * test (include/fixel/shadow.h has the conventions and the method).
 *
 * OVERFLOW BUDGET (each bound is restated next to its arithmetic)
 *   view:      |p - eye| saturated to int32 (Q16.16), rot entries <= 2^30:
 *              each product < 2^61, a row sum < 1.5 * 2^62.
 *   tangents:  x / z = x * r * 2^(k - 33) with r = fx_recip_norm(z 2^k) < 2^32
 *              and |x| <= 2^31: |x r| < 2^63.
 *   scales:    m < 2^24 times |x| < 2^39 (clamped where not evident) < 2^63.
 *   raster:    sub-texel coordinates clamped to [-N, 2N] * 2^4, |X| <= 2^14;
 *              depth Q4 <= 2^20; plane numerators nx, ny < 2^36; the depth
 *              numerator nx dx + ny dy < 2^52 (32 bits for small triangles).
 *   lookup:    normal in light space |n| < 2^16, G <= 2^27, t <= 2^14:
 *              numerators < 2^57; gradients clamped to 2^24 (Q8).
 *
 * PRODUCTS: every wide product of the lookup and of the per-vertex and
 * per-triangle work is an exact 32 x 32 -> 64 (umul64, smul64, sumul64) or
 * 64 x 32 (mul64x32, mul64s32). ARMv6-M has no long multiply: the
 * compiler's int64 multiply calls a 64 x 64 routine (~46 instructions and
 * the call on a Cortex-M0), these take 24..31 (measured in QEMU). Results
 * are identical on every target.
 * DIVISIONS: none per lookup (table reciprocals); 9 per caster triangle
 * (32-bit when the operands fit), none per texel or row.
 */
#include <errno.h>
#include <string.h>

#include "fixel/shadow.h"

#define SUB_BITS 4                      /* rasterizer sub-texel bits */
#define ZQ 4                            /* rasterizer depth fraction bits */
#define SUB_ONE ((int64_t)1 << SUB_BITS)
#define SUB_HALF ((int64_t)1 << (SUB_BITS - 1))
#define Q30 ((int64_t)1 << 30)
#define GRAD_MAX ((int64_t)1 << 24)     /* |g| clamp, LSB Q8 per texel (65536 LSB) */
#define G_MAX ((int64_t)1 << 27)        /* G clamp, LSB Q8 per texel */
#define MIN_SPAN_ORTHO ((int64_t)1 << 10)   /* 2^-6 world units */
#define MIN_SPAN_PERSP ((int64_t)1 << 10)   /* 2^-20 in tangent */
#define MIN_ZN ((int64_t)1 << 8)        /* perspective near plane >= 2^-8 world */
#define NEAR_RATIO 256                  /* fallback near plane zf / 256 */
#define SAT39 ((int64_t)1 << 38)        /* clamp for scale_apply inputs */

_Static_assert(FX_SHADOW_MAX_SIZE * 3 * (1 << SUB_BITS) <= (1 << 15),
               "raster coordinate budget: |X| <= 2^14 after clamping to [-N, 2N]");

/* ------------------------------------------------------------------ */
/* Integer helpers                                                     */

static inline int32_t sat32(int64_t v) { return fx_sat32(v); }

/* round(v / 2^s) half up for any int64 v, s >= 1 (no overflow near the ends) */
static inline int64_t rsh_round(int64_t v, unsigned s)
{
    return fx_asr64(fx_asr64(v, s - 1) + 1, 1);
}

static inline int bitlen64(uint64_t x) { return 64 - fx_clz64(x); }

static inline int64_t clamp64(int64_t v, int64_t lo, int64_t hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

static inline uint64_t abs64(int64_t v) { return v < 0 ? 0u - (uint64_t)v : (uint64_t)v; }
static inline uint32_t abs32(int32_t v) { return v < 0 ? 0u - (uint32_t)v : (uint32_t)v; }

/* 1: products from 16-bit halves (targets without a 32 x 32 -> 64
 * multiply: ARMv6-M, ARMv8-M Baseline); FX_SHADOW_MUL_HALVES=1 forces it
 * elsewhere (the tests run both ways: the results are identical). */
#ifdef FX_SHADOW_MUL_HALVES
#define MUL_HALVES FX_SHADOW_MUL_HALVES
#elif FX_ARMV6M
#define MUL_HALVES 1
#else
#define MUL_HALVES 0
#endif

/* The int64 of a two's-complement bit pattern. C leaves the conversion of
 * an out-of-range unsigned value implementation-defined; GCC and Clang
 * define it modulo 2^64 (the one place this file relies on it). */
#if MUL_HALVES
static inline int64_t u2s64(uint64_t u) { return (int64_t)u; }
#endif

/* a * b exactly. ARMv6-M: four 16 x 16 MULS on 32-bit words with the
 * carries by hand (~20 instructions; the library's 64 x 64 multiply is
 * ~46 plus the call, and 64-bit C arithmetic on the halves ~40). */
static inline uint64_t umul64(uint32_t a, uint32_t b)
{
#if MUL_HALVES
    uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
    uint32_t lo = al * bl, m1 = ah * bl, m2 = al * bh, hi = ah * bh;
    uint32_t mid = m1 + m2, lo2;
    if (mid < m1)
        hi += 0x10000u; /* the middle sum's carry, worth 2^48 */
    lo2 = lo + (mid << 16);
    hi += (mid >> 16) + (lo2 < lo);
    return (uint64_t)hi << 32 | lo2;
#else
    return (uint64_t)a * b;
#endif
}

/* a * b exactly: the unsigned product of the bit patterns, whose high word
 * is corrected by b for a < 0 and by a for b < 0 (mod 2^32). */
static inline int64_t smul64(int32_t a, int32_t b)
{
#if MUL_HALVES
    uint64_t p = umul64((uint32_t)a, (uint32_t)b);
    uint32_t hi = (uint32_t)(p >> 32) - (a < 0 ? (uint32_t)b : 0u) - (b < 0 ? (uint32_t)a : 0u);
    return u2s64((uint64_t)hi << 32 | (uint32_t)p);
#else
    return (int64_t)a * b;
#endif
}

/* a * b for a signed a and an unsigned b < 2^32, exactly (|a b| < 2^63) */
static inline int64_t sumul64(int32_t a, uint32_t b)
{
#if MUL_HALVES
    uint64_t p = umul64((uint32_t)a, b);
    uint32_t hi = (uint32_t)(p >> 32) - (a < 0 ? b : 0u);
    return u2s64((uint64_t)hi << 32 | (uint32_t)p);
#else
    return (int64_t)a * (int64_t)b;
#endif
}

/* x * y exactly for |x y| < 2^63 */
static inline int64_t mul64s32(int64_t x, int32_t y);

/* x * m exactly for |x m| < 2^63, m < 2^32: x = xh 2^32 + xl with xl
 * unsigned, so x m = xl m + xh m 2^32, the second term's word mod 2^32. */
static inline int64_t mul64x32(int64_t x, uint32_t m)
{
#if MUL_HALVES
    uint64_t p = umul64((uint32_t)(uint64_t)x, m);
    uint32_t hi = (uint32_t)(p >> 32) + (uint32_t)((uint64_t)x >> 32) * m;
    return u2s64((uint64_t)hi << 32 | (uint32_t)p);
#else
    return x * (int64_t)m;
#endif
}

static inline int64_t mul64s32(int64_t x, int32_t y)
{
    int64_t p = mul64x32(x, abs32(y));
    return y < 0 ? -p : p;
}

static int64_t floor_div(int64_t n, int64_t d) { return fx_floor_divmod(n, d, NULL); }

/* num / den as m * 2^-s, m in [2^23, 2^24) (floor), s >= 0; num, den > 0.
 * Values >= 2^24 saturate to 2^24 - 1 (the fit's minimum spans keep every
 * scale below that). Binary long division: build time only. */
static fx_shadow_scale_t scale_make(uint64_t num, uint64_t den)
{
    fx_shadow_scale_t sc = {0, 0};
    uint64_t q = num / den, r = num % den;
    if (num == 0)
        return sc;
    if (q >= ((uint64_t)1 << 24)) {
        sc.m = (1u << 24) - 1;
        return sc;
    }
    while (q < ((uint64_t)1 << 23) && sc.s < 62) {
        /* r < den < 2^63: 2r fits */
        r <<= 1;
        q <<= 1;
        if (r >= den) {
            r -= den;
            q |= 1;
        }
        sc.s++;
    }
    sc.m = (uint32_t)q;
    return sc;
}

/* round(x * value), |x| < 2^39: |x m| < 2^63 */
static inline int64_t scale_apply(int64_t x, fx_shadow_scale_t sc)
{
    int64_t p = mul64x32(x, sc.m);
    return sc.s ? rsh_round(p, sc.s) : p;
}

/* 256 * a / b for two scales (LSB Q8 per texel from depth and texel scales),
 * clamped to [0, G_MAX]. */
static int32_t scale_ratio_q8(fx_shadow_scale_t a, fx_shadow_scale_t b)
{
    /* a/b = (ma / mb) 2^(sb - sa); (ma << 32) / mb < 2^34 */
    int64_t q, e;
    if (b.m == 0)
        return (int32_t)G_MAX;
    q = (int64_t)(((uint64_t)a.m << 32) / b.m);
    e = 8 + (int64_t)b.s - (int64_t)a.s - 32;
    if (e >= 0) {
        if (e > 30 || q > (G_MAX >> e))
            return (int32_t)G_MAX;
        return (int32_t)(q << e);
    }
    if (e < -62)
        return 0;
    q = rsh_round(q, (unsigned)-e);
    return (int32_t)(q > G_MAX ? G_MAX : q);
}

/* 1 / z for z > 0 as r * 2^(k - 63), r = fx_recip_norm(z 2^k) ~ 2^63 / (z 2^k) */
static inline uint32_t recip_of(int32_t z, unsigned *k)
{
    unsigned s = (unsigned)fx_clz32((uint32_t)z);
    *k = s;
    return fx_recip_norm((uint32_t)z << s);
}

/* x / z in Q2.30 from recip_of(z): x 2^30 / z = x r 2^(k - 33); k <= 31. */
static inline int64_t ratio30(int32_t x, uint32_t r, unsigned k)
{
    return rsh_round(sumul64(x, r), 33u - k);
}

/* Unit vector in Q2.30 of a non-zero int64 vector: scaled so that its
 * largest component is in [2^29, 2^30), S = sum of squares < 3 * 2^60 is
 * shifted by an even 2j into [2^62, 2^64), r = fx_rsqrt_norm(top word)
 * ~ 2^63 / (sqrt(S) 2^j), so w 2^30 / sqrt(S) = w r 2^(j - 33). */
static void unit30(const int64_t v[3], int32_t out[3])
{
    uint64_t mx = 0, S = 0;
    int64_t w[3];
    int b;
    unsigned j;
    uint32_t r;

    for (int i = 0; i < 3; i++)
        if (abs64(v[i]) > mx)
            mx = abs64(v[i]);
    b = bitlen64(mx);
    for (int i = 0; i < 3; i++)
        w[i] = b > 30 ? fx_asr64(v[i], (unsigned)(b - 30)) : v[i] * ((int64_t)1 << (30 - b));
    for (int i = 0; i < 3; i++)
        S += (uint64_t)(w[i] * w[i]);
    j = (unsigned)fx_clz64(S) >> 1;
    r = fx_rsqrt_norm((uint32_t)((S << (2 * j)) >> 32));
    for (int i = 0; i < 3; i++)
        out[i] = (int32_t)rsh_round(w[i] * (int64_t)r, 33u - j);
}

/* ------------------------------------------------------------------ */
/* Light space                                                         */

/* rot = rows (right, up, forward) for a unit forward f (Q2.30). The helper
 * axis is world y, or world z when f is within ~25 degrees of y. */
static void basis(const int32_t f[3], q2_30_t rot[3][3])
{
    int64_t s[3];
    int32_t r[3];
    if (abs64(f[1]) < (uint64_t)(Q30 * 9 / 10)) {
        s[0] = -(int64_t)f[2]; /* f x (0, 1, 0) */
        s[1] = 0;
        s[2] = f[0];
    } else {
        s[0] = f[1]; /* f x (0, 0, 1) */
        s[1] = -(int64_t)f[0];
        s[2] = 0;
    }
    unit30(s, r);
    for (int i = 0; i < 3; i++) {
        rot[0][i] = r[i];
        rot[2][i] = f[i];
    }
    /* up = right x forward: unit, as right is orthogonal to forward */
    rot[1][0] = (int32_t)rsh_round(fx_smul64(r[1], f[2]) - fx_smul64(r[2], f[1]), 30);
    rot[1][1] = (int32_t)rsh_round(fx_smul64(r[2], f[0]) - fx_smul64(r[0], f[2]), 30);
    rot[1][2] = (int32_t)rsh_round(fx_smul64(r[0], f[1]) - fx_smul64(r[1], f[0]), 30);
}

/* v = rot (p - eye), Q16.16, saturated; exactly round(sum / 2^30) of the
 * exact sum. Written for 32-bit MULS: with r = rh 2^16 + rl and
 * d = dh 2^16 + dl (rl, dl the unsigned low halves; |rh| <= 2^14,
 * |dh| <= 2^15), sum + 2^29 = HH 2^32 + MID 2^16 + LL + 2^29 where
 * HH = sum rh dh (|.| < 2^31), MID = sum rh dl + rl dh (each < 2^31, summed
 * in 64 bits) and LL = sum rl dl (exact as a sum of high and low halves),
 * so the result is 4 HH + floor((MID + floor(LL / 2^16) + 2^13) / 2^14). */
#if MUL_HALVES
static inline int32_t view_row(const q2_30_t r[3], const int32_t dh[3], const uint32_t dl[3])
{
    int32_t h0 = fx_asr32(r[0], 16), h1 = fx_asr32(r[1], 16), h2 = fx_asr32(r[2], 16);
    uint32_t l0 = (uint32_t)r[0] & 0xFFFFu, l1 = (uint32_t)r[1] & 0xFFFFu, l2 = (uint32_t)r[2] & 0xFFFFu;
    uint32_t x0 = l0 * dl[0], x1 = l1 * dl[1], x2 = l2 * dl[2];
    int32_t hh = h0 * dh[0] + h1 * dh[1] + h2 * dh[2];
    int64_t mid = (int64_t)(h0 * (int32_t)dl[0]) + (int32_t)l0 * dh[0];
    mid += (int64_t)(h1 * (int32_t)dl[1]) + (int32_t)l1 * dh[1];
    mid += (int64_t)(h2 * (int32_t)dl[2]) + (int32_t)l2 * dh[2];
    mid += 8192 + (x0 >> 16) + (x1 >> 16) + (x2 >> 16) +
           (((x0 & 0xFFFFu) + (x1 & 0xFFFFu) + (x2 & 0xFFFFu)) >> 16);
    return sat32((int64_t)hh * 4 + fx_asr64(mid, 14));
}

static void to_view(const fx_shadow_map_t *sm, fx_vec3_t p, int32_t v[3])
{
    int32_t d0 = sat32((int64_t)p.x - sm->eye.x), d1 = sat32((int64_t)p.y - sm->eye.y);
    int32_t d2 = sat32((int64_t)p.z - sm->eye.z);
    const int32_t dh[3] = {fx_asr32(d0, 16), fx_asr32(d1, 16), fx_asr32(d2, 16)};
    const uint32_t dl[3] = {(uint32_t)d0 & 0xFFFFu, (uint32_t)d1 & 0xFFFFu, (uint32_t)d2 & 0xFFFFu};
    v[0] = view_row(sm->rot[0], dh, dl);
    v[1] = view_row(sm->rot[1], dh, dl);
    v[2] = view_row(sm->rot[2], dh, dl);
}
#else
/* With a long multiply: the same exact sum, rounded once (identical). */
static void to_view(const fx_shadow_map_t *sm, fx_vec3_t p, int32_t v[3])
{
    const int32_t d[3] = {sat32((int64_t)p.x - sm->eye.x), sat32((int64_t)p.y - sm->eye.y),
                          sat32((int64_t)p.z - sm->eye.z)};
    for (int j = 0; j < 3; j++) /* each product < 2^61, the sum < 1.5 * 2^62 */
        v[j] = sat32(rsh_round(smul64(sm->rot[j][0], d[0]) + smul64(sm->rot[j][1], d[1]) +
                                   smul64(sm->rot[j][2], d[2]),
                               30));
}
#endif

/* A view point in map space. */
typedef struct mpt {
    int64_t a[2];   /* lateral coordinate */
    int64_t t[2];   /* texel coordinates, Q16.16 texels */
    int64_t d;      /* depth, LSB Q16 */
    int32_t t30;    /* perspective zn / v.z in Q2.30 (v.z >= zn: <= 2^30) */
} mpt_t;

/* Map space of a view point; perspective needs v.z > 0. Results for points
 * far outside the map are clamped (never overflow), not meaningful. */
static void to_map(const fx_shadow_map_t *sm, const int32_t v[3], mpt_t *o)
{
    if (sm->ortho) {
        o->a[0] = v[0];
        o->a[1] = v[1];
        o->t30 = (int32_t)Q30;
        o->d = scale_apply((int64_t)v[2] - sm->zn, sm->kz); /* |.| < 2^33 */
    } else {
        unsigned k;
        uint32_t r = recip_of(v[2], &k);
        int64_t t30 = ratio30(sm->zn, r, k);
        o->a[0] = ratio30(v[0], r, k);
        o->a[1] = ratio30(v[1], r, k);
        o->t30 = (int32_t)(t30 > Q30 ? Q30 : t30);
        o->d = scale_apply(clamp64(Q30 - t30, -SAT39, SAT39), sm->kz);
    }
    o->t[0] = scale_apply(clamp64(o->a[0] - sm->a0[0], -SAT39, SAT39), sm->k[0]);
    o->t[1] = scale_apply(clamp64(sm->a1[1] - o->a[1], -SAT39, SAT39), sm->k[1]);
}

/* ------------------------------------------------------------------ */
/* Rasterizer                                                          */

typedef struct rvert {
    int32_t x, y;   /* sub-texel units, 2^-SUB_BITS texel */
    int32_t z;      /* depth, LSB Q4 (ZQ), [0, 0xFFFE * 16] */
} rvert_t;

/* floor(m / d) kept as quotient f and remainder r in [0, d), stepped by
 * a constant numerator increment. */
typedef struct walk {
    int64_t f, r, d, dq, dr;
} walk_t;

static void walk_init(walk_t *w, int64_t m, int64_t d, int64_t step)
{
    w->d = d;
    w->f = fx_floor_divmod(m, d, &w->r);
    w->dq = fx_floor_divmod(step, d, &w->dr);
}

static inline void walk_step(walk_t *w)
{
    w->f += w->dq;
    w->r += w->dr;
    if (w->r >= w->d) {
        w->f++;
        w->r -= w->d;
    }
}

/*
 * Depth of one triangle into the map, nearest wins. Either winding.
 * Texel (i, j) is sampled at X = i S + S/2, Y = j S + S/2 (S = 2^SUB_BITS).
 * With the vertices ordered so that the doubled area
 * (X1 - X0)(Y2 - Y0) - (X2 - X0)(Y1 - Y0) is positive, the edge function of
 * the edge from a to b, E = A X + B Y + C with A = a.y - b.y, B = b.x - a.x,
 * is positive inside; a sample with E == 0 is inside only on a left edge
 * (A > 0) or a top edge (A == 0, B > 0). The depth at a sample is the exact
 * plane value z0 + (nx dx + ny dy) / area (+ 1/2 LSB, then floor: rounded),
 * its fraction kept as quotient + remainder and stepped texel by texel and
 * row by row (no rounding drift, inside the vertices' range by convexity).
 * Divisions: two per edge and three for the depth, per triangle; 32-bit
 * ones for triangles of a few texels.
 */
static void raster_tri(uint16_t *tex, int n, const rvert_t *p0, const rvert_t *p1,
                       const rvert_t *p2)
{
    const rvert_t *v[3] = {p0, p1, p2};
    int64_t area, nx, ny, ymin, ymax, r0, r1, xs = -1;
    walk_t ew[3], zrow, zx;
    int kind[3], started = 0;
    int64_t hk[3], hstep[3];

    /* |dX|, |dY| < 2^15: products < 2^30 */
    area = smul64(v[1]->x - v[0]->x, v[2]->y - v[0]->y) - smul64(v[2]->x - v[0]->x, v[1]->y - v[0]->y);
    if (area == 0)
        return;
    if (area < 0) {
        const rvert_t *t = v[1];
        v[1] = v[2];
        v[2] = t;
        area = -area;
    }
    ymin = v[0]->y < v[1]->y ? v[0]->y : v[1]->y;
    ymin = v[2]->y < ymin ? v[2]->y : ymin;
    ymax = v[0]->y > v[1]->y ? v[0]->y : v[1]->y;
    ymax = v[2]->y > ymax ? v[2]->y : ymax;
    r0 = -floor_div(-(ymin - SUB_HALF), SUB_ONE); /* first row with Yc >= ymin */
    r1 = floor_div(ymax - SUB_HALF, SUB_ONE);
    if (r0 < 0)
        r0 = 0;
    if (r1 > n - 1)
        r1 = n - 1;
    if (r0 > r1)
        return;

    {
        /* |dz| < 2^20, |dx|, |dy| < 2^15: each product < 2^35 */
        int32_t dz1 = v[1]->z - v[0]->z, dz2 = v[2]->z - v[0]->z;
        int32_t dx1 = v[1]->x - v[0]->x, dy1 = v[1]->y - v[0]->y;
        int32_t dx2 = v[2]->x - v[0]->x, dy2 = v[2]->y - v[0]->y;
        nx = smul64(dz1, dy2) - smul64(dz2, dy1);
        ny = smul64(dz2, dx1) - smul64(dz1, dx2);
    }

    for (int k = 0; k < 3; k++) {
        static const uint8_t next[3] = {1, 2, 0}, prev[3] = {2, 0, 1};
        const rvert_t *a = v[next[k]], *b = v[prev[k]];
        int32_t A = a->y - b->y, B = b->x - a->x; /* |.| < 2^15 */
        int64_t bias = (A > 0 || (A == 0 && B > 0)) ? 0 : 1;
        int32_t yc = (int32_t)r0 * (int32_t)SUB_ONE + (int32_t)SUB_HALF;
        /* inside: A S i >= R, R = bias - A S/2 - B Yc - C = bias + A (a.x - S/2)
         * + B (a.y - Yc) (< 2^31); per row R -= B S */
        int64_t R = bias + smul64(A, a->x - (int32_t)SUB_HALF) + smul64(B, a->y - yc);
        if (A > 0) {
            kind[k] = 1; /* i >= ceil(R / (A S)) */
            walk_init(&ew[k], R + (int64_t)A * SUB_ONE - 1, (int64_t)A * SUB_ONE, -(int64_t)B * SUB_ONE);
        } else if (A < 0) {
            kind[k] = -1; /* i <= floor(-R / (-A S)) */
            walk_init(&ew[k], -R, -(int64_t)A * SUB_ONE, (int64_t)B * SUB_ONE);
        } else {
            kind[k] = 0; /* the row is inside when R <= 0 */
            hk[k] = R;
            hstep[k] = -(int64_t)B * SUB_ONE;
        }
    }

    for (int64_t j = r0; j <= r1; j++) {
        int64_t xl = 0, xr = n - 1;
        int ok = 1;
        for (int k = 0; k < 3; k++) {
            if (kind[k] > 0) {
                if (ew[k].f > xl)
                    xl = ew[k].f;
            } else if (kind[k] < 0) {
                if (ew[k].f < xr)
                    xr = ew[k].f;
            } else if (hk[k] > 0) {
                ok = 0;
            }
        }
        if (ok && xl <= xr) {
            uint16_t *row = tex + (size_t)j * (size_t)n;
            if (!started) {
                /* nx dx + ny dy at (xl, j): nx, ny < 2^36, dx, dy < 2^15 */
                int32_t dx = (int32_t)xl * (int32_t)SUB_ONE + (int32_t)SUB_HALF - v[0]->x;
                int32_t dy = (int32_t)j * (int32_t)SUB_ONE + (int32_t)SUB_HALF - v[0]->y;
                int64_t m = mul64s32(nx, dx) + mul64s32(ny, dy);
                walk_init(&zrow, m, area, ny * SUB_ONE);
                zrow.f += v[0]->z + (1 << (ZQ - 1)); /* z0 + 1/2 LSB */
                walk_init(&zx, 0, area, nx * SUB_ONE); /* the x step */
                xs = xl;
                started = 1;
            } else {
                walk_step(&zrow); /* next row, same column xs */
            }
            /* move the row start from column xs to xl */
            for (; xs < xl; xs++) {
                zrow.f += zx.dq, zrow.r += zx.dr;
                if (zrow.r >= area)
                    zrow.f++, zrow.r -= area;
            }
            for (; xs > xl; xs--) {
                zrow.f -= zx.dq, zrow.r -= zx.dr;
                if (zrow.r < 0)
                    zrow.f--, zrow.r += area;
            }
            zx.f = zrow.f, zx.r = zrow.r;
            for (int64_t i = xl;; i++) {
                uint16_t d = (uint16_t)(zx.f >> ZQ); /* in [0, 0xFFFE] by convexity */
                if (d < row[i])
                    row[i] = d;
                if (i == xr)
                    break;
                walk_step(&zx);
            }
        } else if (started) {
            walk_step(&zrow); /* keep the row walker on its row */
        }
        for (int k = 0; k < 3; k++) {
            if (kind[k])
                walk_step(&ew[k]);
            else
                hk[k] += hstep[k];
        }
    }
}

/* View point -> rasterizer vertex (perspective: v.z > 0). */
static rvert_t raster_vert(const fx_shadow_map_t *sm, const int32_t v[3])
{
    mpt_t m;
    rvert_t o;
    const int64_t lo = -(int64_t)sm->size * SUB_ONE, hi = 2 * (int64_t)sm->size * SUB_ONE;
    to_map(sm, v, &m);
    o.x = (int32_t)clamp64(rsh_round(m.t[0], 16 - SUB_BITS), lo, hi);
    o.y = (int32_t)clamp64(rsh_round(m.t[1], 16 - SUB_BITS), lo, hi);
    o.z = (int32_t)clamp64(rsh_round(m.d, 16 - ZQ), 0, (int64_t)0xFFFE << ZQ);
    return o;
}

/* ------------------------------------------------------------------ */
/* Perspective clipping (fallback frustum only), in view space          */

#define NPLANES 5
#define CLIP_MAX (3 + NPLANES)

/* Signed distance to plane q (>= 0 inside), scale 2^28 per Q16.16 unit:
 * z >= zn, a0 <= x/z < a1 for x and y. |a| <= 4.2 * 2^30, so a/4 * z < 2^61. */
static int64_t plane_dist(const fx_shadow_map_t *sm, const int32_t v[3], int q)
{
    switch (q) {
    case 0:
        return ((int64_t)v[2] - sm->zn) * ((int64_t)1 << 28);
    case 1:
        return (int64_t)v[0] * ((int64_t)1 << 28) - fx_asr64(sm->a0[0], 2) * v[2];
    case 2:
        return fx_asr64(sm->a1[0], 2) * v[2] - (int64_t)v[0] * ((int64_t)1 << 28);
    case 3:
        return (int64_t)v[1] * ((int64_t)1 << 28) - fx_asr64(sm->a0[1], 2) * v[2];
    default:
        return fx_asr64(sm->a1[1], 2) * v[2] - (int64_t)v[1] * ((int64_t)1 << 28);
    }
}

/* Sutherland-Hodgman against the five planes; returns the vertex count. */
static int clip_poly(const fx_shadow_map_t *sm, int32_t poly[CLIP_MAX][3], int cnt)
{
    int32_t tmp[CLIP_MAX][3];
    for (int q = 0; q < NPLANES && cnt >= 3; q++) {
        int m = 0;
        for (int i = 0; i < cnt; i++) {
            const int32_t *a = poly[i], *b = poly[i + 1 < cnt ? i + 1 : 0];
            int64_t da = plane_dist(sm, a, q), db = plane_dist(sm, b, q);
            if (da >= 0 && m < CLIP_MAX)
                memcpy(tmp[m++], a, sizeof tmp[0]);
            if ((da >= 0) != (db >= 0) && m < CLIP_MAX) {
                /* a + (b - a) da / (da - db), da and da - db scaled to
                 * < 2^31 (|da| <= |da - db|): each product < 2^63 */
                int64_t den = da - db;
                int sh = bitlen64(abs64(den)) - 31;
                if (sh > 0) {
                    da = fx_asr64(da, (unsigned)sh);
                    den = fx_asr64(den, (unsigned)sh);
                }
                if (den == 0)
                    den = da < 0 ? -1 : 1;
                for (int c = 0; c < 3; c++)
                    tmp[m][c] = sat32(a[c] + ((int64_t)b[c] - a[c]) * da / den);
                m++;
            }
        }
        cnt = m;
        memcpy(poly, tmp, (size_t)m * sizeof tmp[0]);
    }
    return cnt;
}

/* Draw one caster triangle given its three view-space vertices. */
static void draw_view_tri(const fx_shadow_map_t *sm, int32_t t[3][3])
{
    if (sm->clipped) {
        int out_all[NPLANES] = {0}, any_out = 0;
        for (int q = 0; q < NPLANES; q++) {
            int outs = 0;
            for (int i = 0; i < 3; i++)
                outs += plane_dist(sm, t[i], q) < 0;
            out_all[q] = outs == 3;
            any_out |= outs > 0;
            if (out_all[q])
                return;
        }
        if (any_out) {
            int32_t poly[CLIP_MAX][3];
            rvert_t rv[CLIP_MAX];
            int cnt;
            memcpy(poly, t, 3 * sizeof poly[0]);
            cnt = clip_poly(sm, poly, 3);
            for (int i = 0; i < cnt; i++) {
                if (poly[i][2] < 1)
                    poly[i][2] = 1; /* rounding at the near plane (zn >= 2^8) */
                rv[i] = raster_vert(sm, poly[i]);
            }
            for (int i = 1; i + 1 < cnt; i++)
                raster_tri(sm->texels, sm->size, &rv[0], &rv[i], &rv[i + 1]);
            return;
        }
    }
    {
        rvert_t a = raster_vert(sm, t[0]), b = raster_vert(sm, t[1]), c = raster_vert(sm, t[2]);
        raster_tri(sm->texels, sm->size, &a, &b, &c);
    }
}

/* ------------------------------------------------------------------ */
/* Build                                                               */

size_t fx_shadow_texel_bytes(int n)
{
    if (n < FX_SHADOW_MIN_SIZE || n > FX_SHADOW_MAX_SIZE)
        return 0;
    return (size_t)n * (size_t)n * sizeof(uint16_t);
}

/* Object space -> light view space for one object, v = C p + T with
 * C = rot (R S) and T = rot (t - eye), composed once per object (9 exact
 * products per vertex instead of 12 + 9). Rows in block floating point:
 * C_jk exact in Q46 (|rot| <= 2^30, |M| < 2^31: sums < 1.5 * 2^62), rounded
 * to mantissas |c| <= 2^30 with F_j <= 30 fraction bits; T_j in
 * Q(F_j + 16) from |t - eye| saturated to 2^31. A vertex is then
 * round(sum c p / 2^F + T / 2^F), both halved first (each < 1.5 * 2^62),
 * within 1 LSB of the Q16.16 world vertex rotated exactly. */
typedef struct oview {
    int32_t c[3][3];
    int64_t t[3];
    unsigned f[3];
} oview_t;

static void oview_init(oview_t *ov, const q2_30_t rot[3][3], fx_vec3_t eye, const fx_object_t *o)
{
    fx_mat4_t M;
    const int32_t e[3] = {eye.x, eye.y, eye.z};
    fx_mat4_object(&M, o->scale, o->rotate_deg, o->translate);
    for (int j = 0; j < 3; j++) {
        int64_t C[3], T = 0;
        uint64_t mx = 1;
        unsigned sh;
        for (int k = 0; k < 3; k++) {
            C[k] = smul64(rot[j][0], M.m[0][k]) + smul64(rot[j][1], M.m[1][k]) + smul64(rot[j][2], M.m[2][k]);
            mx = abs64(C[k]) > mx ? abs64(C[k]) : mx;
        }
        sh = (unsigned)bitlen64(mx);
        sh = sh > 46 ? sh - 30 : 16;
        for (int k = 0; k < 3; k++)
            ov->c[j][k] = (int32_t)rsh_round(C[k], sh);
        for (int i = 0; i < 3; i++)
            T += smul64(rot[j][i], sat32((int64_t)M.m[i][3] - e[i]));
        ov->t[j] = sh > 16 ? rsh_round(T, sh - 16) : T;
        ov->f[j] = 46 - sh;
    }
}

static void oview_apply(const oview_t *ov, fx_vec3_t p, int32_t v[3])
{
    for (int j = 0; j < 3; j++) {
        int64_t acc = smul64(ov->c[j][0], p.x) + smul64(ov->c[j][1], p.y) + smul64(ov->c[j][2], p.z);
        v[j] = sat32(rsh_round(fx_asr64(acc, 1) + fx_asr64(ov->t[j], 1), ov->f[j] - 1));
    }
}

/* Pad [lo, hi] to at least `min` and by one texel of n on each side. */
static FX_OUTLINE void fit_span(int64_t lo, int64_t hi, int64_t min, int n, int64_t *a0, int64_t *a1)
{
    int64_t span = hi - lo, pad;
    if (span < min) {
        lo -= (min - span) / 2;
        hi = lo + min;
        span = min;
    }
    pad = (span + n - 3) / (n - 2); /* ceil(span / (n - 2)) */
    *a0 = lo - pad;
    *a1 = hi + pad;
}

int fx_shadow_build(fx_shadow_map_t *sm, const fx_scene_t *scene, int light, uint16_t *texels,
                    int n)
{
    const fx_light_t *L;
    oview_t ov;
    int64_t bmin[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, bmax[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    int64_t vmin[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, vmax[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    int64_t umin[2] = {INT64_MAX, INT64_MAX}, umax[2] = {INT64_MIN, INT64_MIN};
    int64_t fwd[3];
    int32_t f30[3];
    int casters = 0, behind = 0;

    if (!sm)
        return -EINVAL;
    memset(sm, 0, sizeof *sm);
    if (!scene || !texels || n < FX_SHADOW_MIN_SIZE || n > FX_SHADOW_MAX_SIZE)
        return -EINVAL;
    if (fx_scene_validate(scene) < 0 || light < 0 || light >= scene->nlights)
        return -EINVAL;
    L = &scene->lights[light];
    if (!L->shadow)
        return -EINVAL;

    /* Pass 1: world bounds of the casters' vertices. */
    for (int o = 0; o < scene->nobjects; o++) {
        const fx_object_t *obj = &scene->objects[o];
        const fx_mesh_t *mesh = &scene->meshes[obj->mesh];
        static const q2_30_t ident[3][3] = {{1 << 30, 0, 0}, {0, 1 << 30, 0}, {0, 0, 1 << 30}};
        if (!obj->cast)
            continue;
        casters++;
        oview_init(&ov, ident, fx_vec3(0, 0, 0), obj);
        for (uint32_t i = 0; i < mesh->nverts; i++) {
            int32_t c[3];
            oview_apply(&ov, mesh->pos[i], c);
            for (int a = 0; a < 3; a++) {
                bmin[a] = c[a] < bmin[a] ? c[a] : bmin[a];
                bmax[a] = c[a] > bmax[a] ? c[a] : bmax[a];
            }
        }
    }
    if (!casters)
        return 1;

    /* Light basis. */
    sm->ortho = L->type == FX_LIGHT_DIRECTIONAL;
    if (sm->ortho) {
        sm->eye = fx_vec3((int32_t)((bmin[0] + bmax[0]) / 2), (int32_t)((bmin[1] + bmax[1]) / 2),
                          (int32_t)((bmin[2] + bmax[2]) / 2));
        fwd[0] = L->dir.x, fwd[1] = L->dir.y, fwd[2] = L->dir.z;
    } else {
        sm->eye = L->pos;
        if (L->type == FX_LIGHT_SPOT) {
            fwd[0] = L->dir.x, fwd[1] = L->dir.y, fwd[2] = L->dir.z;
        } else {
            const int32_t lp[3] = {L->pos.x, L->pos.y, L->pos.z};
            for (int a = 0; a < 3; a++)
                fwd[a] = (bmin[a] + bmax[a]) / 2 - lp[a];
            if (!fwd[0] && !fwd[1] && !fwd[2])
                fwd[1] = -1; /* light at the casters' centre: look down */
        }
    }
    unit30(fwd, f30);
    basis(f30, sm->rot);

    /* Pass 2: the casters in light view space. */
    for (int o = 0; o < scene->nobjects; o++) {
        const fx_object_t *obj = &scene->objects[o];
        const fx_mesh_t *mesh = &scene->meshes[obj->mesh];
        if (!obj->cast)
            continue;
        oview_init(&ov, sm->rot, sm->eye, obj);
        for (uint32_t i = 0; i < mesh->nverts; i++) {
            int32_t v[3];
            oview_apply(&ov, mesh->pos[i], v);
            for (int a = 0; a < 3; a++) {
                vmin[a] = v[a] < vmin[a] ? v[a] : vmin[a];
                vmax[a] = v[a] > vmax[a] ? v[a] : vmax[a];
            }
            if (!sm->ortho) {
                if (v[2] > 0) {
                    unsigned k;
                    uint32_t r = recip_of(v[2], &k);
                    for (int a = 0; a < 2; a++) {
                        int64_t u = ratio30(v[a], r, k);
                        umin[a] = u < umin[a] ? u : umin[a];
                        umax[a] = u > umax[a] ? u : umax[a];
                    }
                } else {
                    behind = 1;
                }
            }
        }
    }

    if (sm->ortho) {
        int64_t lat, range, zmin = vmin[2], zmax = vmax[2], pad;
        fit_span(vmin[0], vmax[0], MIN_SPAN_ORTHO, n, &sm->a0[0], &sm->a1[0]);
        fit_span(vmin[1], vmax[1], MIN_SPAN_ORTHO, n, &sm->a0[1], &sm->a1[1]);
        lat = sm->a1[0] - sm->a0[0] > sm->a1[1] - sm->a0[1] ? sm->a1[0] - sm->a0[0]
                                                           : sm->a1[1] - sm->a0[1];
        range = zmax - zmin;
        if (range < lat / 64 || range < MIN_SPAN_ORTHO) {
            int64_t want = lat / 64 > MIN_SPAN_ORTHO ? lat / 64 : MIN_SPAN_ORTHO;
            zmin -= (want - range) / 2;
            zmax = zmin + want;
            range = want;
        }
        pad = range / 256 + 1;
        sm->zn = sat32(zmin - pad);
        sm->zf = sat32(zmax + pad);
        sm->kz = scale_make((uint64_t)FX_SHADOW_DEPTH_MAX << 16, (uint64_t)((int64_t)sm->zf - sm->zn));
    } else {
        int64_t zmax = vmax[2], zmin = vmin[2], pad, zf, zn, floor_zn, T, minr, span;
        q2_30_t s30, c30;
        q16_16_t half = Q16_INT(FX_SHADOW_MAX_HALF_FOV);
        if (zmax <= 0) {
            sm->size = 0; /* every caster behind the light: nothing to shadow */
            return 0;
        }
        if (L->type == FX_LIGHT_SPOT && L->cutoff_deg < half)
            half = L->cutoff_deg;
        fx_sincos_deg(half, &s30, &c30);
        T = (int64_t)s30 * Q30 / c30; /* tan(half) in Q2.30, <= 4 * 2^30 */
        pad = (zmax - (zmin > 0 ? zmin : 0)) / 256 + 1;
        zf = zmax + pad;
        floor_zn = zf / NEAR_RATIO > MIN_ZN ? zf / NEAR_RATIO : MIN_ZN;
        if (!behind && zmin - pad >= floor_zn) {
            zn = zmin - pad;
            for (int a = 0; a < 2; a++) {
                int64_t lo = umin[a] > -T ? umin[a] : -T, hi = umax[a] < T ? umax[a] : T;
                if (umin[a] < -T || umax[a] > T)
                    sm->clipped = 1;
                if (lo > hi) /* no caster inside the cone: an empty map */
                    lo = -T, hi = T;
                fit_span(lo, hi, MIN_SPAN_PERSP, n, &sm->a0[a], &sm->a1[a]);
            }
        } else {
            zn = floor_zn;
            sm->clipped = 1;
            for (int a = 0; a < 2; a++)
                fit_span(-T, T, MIN_SPAN_PERSP, n, &sm->a0[a], &sm->a1[a]);
        }
        /* depth range >= zf * (lateral tangent span) / 64 and zf / 4096 */
        span = sm->a1[0] - sm->a0[0] > sm->a1[1] - sm->a0[1] ? sm->a1[0] - sm->a0[0]
                                                            : sm->a1[1] - sm->a0[1];
        minr = ((span >> 6) * zf) >> 30; /* zf span / 64, span < 2^33.2: < 2^58.2 */
        if (minr < zf / 4096)
            minr = zf / 4096;
        if (minr < MIN_ZN)
            minr = MIN_ZN;
        if (zf - zn < minr)
            zn = zf - minr;
        if (zn < MIN_ZN) {
            zn = MIN_ZN;
            if (zf - zn < minr)
                zf = zn + minr;
        }
        sm->zn = sat32(zn);
        sm->zf = sat32(zf);
        /* d16 = (2^30 - t30) * 65279 zf / ((zf - zn) 2^14) */
        sm->kz = scale_make((uint64_t)FX_SHADOW_DEPTH_MAX * (uint64_t)sm->zf,
                            (uint64_t)((int64_t)sm->zf - sm->zn) << 14);
    }
    for (int a = 0; a < 2; a++) {
        sm->k[a] = scale_make((uint64_t)n << 16, (uint64_t)(sm->a1[a] - sm->a0[a]));
        sm->g[a] = scale_ratio_q8(sm->kz, sm->k[a]);
    }

    /* Bias. */
    sm->slope_q8 = FX_SHADOW_SLOPE_BIAS;
    sm->normal_q8 = FX_SHADOW_NORMAL_TOL;
    sm->bias_q16 = (int64_t)FX_SHADOW_BIAS_LSB << 16;
    if (scene->shadow_bias_set) {
        int64_t b = scene->shadow_bias > 0 ? scene->shadow_bias : 0;
        if (sm->ortho) {
            sm->bias_q16 = scale_apply(b, sm->kz);
        } else {
            /* d'(z) b = 65279 zf zn / ((zf - zn) z^2) b = kz 2^30 (b / zn) t^2 */
            int64_t x = (b << 30) / sm->zn;
            sm->bias_q16 = clamp64(scale_apply(x < SAT39 ? x : SAT39, sm->kz), 0, ((int64_t)1 << 46) - 1);
            sm->bias_per_t2 = 1;
        }
    }

    /* Draw. */
    sm->size = n;
    sm->texels = texels;
    sm->light = (uint8_t)light;
    for (size_t i = 0; i < (size_t)n * (size_t)n; i++)
        texels[i] = FX_SHADOW_EMPTY;
    for (int o = 0; o < scene->nobjects; o++) {
        const fx_object_t *obj = &scene->objects[o];
        const fx_mesh_t *mesh = &scene->meshes[obj->mesh];
        if (!obj->cast)
            continue;
        oview_init(&ov, sm->rot, sm->eye, obj);
        for (uint32_t t = 0; t < mesh->ntris; t++) {
            int32_t tv[3][3];
            int front = 1;
            for (int c = 0; c < 3; c++) {
                oview_apply(&ov, mesh->pos[mesh->tris[3 * (size_t)t + c]], tv[c]);
                front &= tv[c][2] > 0;
            }
            if (!sm->clipped && !sm->ortho && !front)
                continue; /* cannot happen with a tight fit; kept as a guard */
            draw_view_tri(sm, tv);
        }
    }
    return 0;
}

/* ------------------------------------------------------------------ */
/* Lookup                                                              */

/* 1 / den for 0 < den < 2^37, to divide several numerators by: den is
 * normalised into [2^31, 2^32) by a shift sh (applied to each numerator
 * too), r = fx_recip_norm(den 2^sh) ~ 2^63 / (den 2^sh). */
typedef struct rdiv {
    uint64_t d;     /* den */
    uint32_t r;
    int sh;         /* left shift (negative: right) */
} rdiv_t;

static rdiv_t rdiv_init(int64_t den)
{
    rdiv_t q;
    q.d = (uint64_t)den;
    q.sh = 32 - bitlen64(q.d);
    q.r = fx_recip_norm((uint32_t)(q.sh >= 0 ? q.d << q.sh : q.d >> -q.sh));
    return q;
}

/* num / den in LSB Q8 per texel, clamped to +-GRAD_MAX. Past the clamp
 * test |num| < den 2^24, so < 2^56 after the shift, (num >> 25) r < 2^63,
 * and num / den = (num >> 25) r 2^-38 (truncation < 2^-6 of a unit). */
static int64_t rdiv_apply(const rdiv_t *q, int64_t num)
{
    uint64_t un = abs64(num), g;
    if (un >= q->d << 24)
        return num < 0 ? -GRAD_MAX : GRAD_MAX;
    un = q->sh >= 0 ? un << q->sh : un >> -q->sh;
    g = umul64((uint32_t)(un >> 25), q->r) >> 38;
    return num < 0 ? -(int64_t)g : (int64_t)g;
}

/* A caller-tunable Q8 factor, clamped to 0..2^16 (256 texels / slope). */
static inline uint32_t tune(int32_t v) { return v < 0 ? 0u : v > 65536 ? 65536u : (uint32_t)v; }

/* The texel (i, j), FX_SHADOW_EMPTY outside the map. */
static inline uint16_t texel_at(const fx_shadow_map_t *sm, int64_t i, int64_t j)
{
    if (i < 0 || j < 0 || i >= sm->size || j >= sm->size)
        return FX_SHADOW_EMPTY;
    return sm->texels[(size_t)j * (size_t)sm->size + (size_t)i];
}

/* 1 when texel value t does not shadow a receiver whose depth extrapolated
 * to the texel's centre is `recv` (LSB Q16), with bias B (LSB Q16). */
static inline int texel_lit(uint16_t t, int64_t recv, int64_t B)
{
    return t == FX_SHADOW_EMPTY || ((int64_t)t << 16) + B >= recv;
}

q16_16_t fx_shadow_lit(const fx_shadow_map_t *sm, fx_vec3_t p, fx_vec3_t n, int pcf)
{
    int32_t v[3], nv[3] = {0, 0, 0};
    mpt_t m;
    int64_t gx = 0, gy = 0, B, den = 0, s, i0, j0, wx = 0, wy = 0, lim;
    uint16_t tex[2][2];
    int nt = 1, any = 0;

    FX_ASSERT(sm != NULL);
    if (!sm || sm->size <= 0 || !sm->texels)
        return Q16_ONE;
    lim = (int64_t)sm->size << 16;
    to_view(sm, p, v);
    if (v[2] < sm->zn)
        return Q16_ONE; /* nearer than every caster, or behind a perspective light */
    to_map(sm, v, &m);
    if (m.a[0] < sm->a0[0] || m.a[0] >= sm->a1[0] || m.a[1] <= sm->a0[1] || m.a[1] > sm->a1[1])
        return Q16_ONE;
    if (m.t[0] < 0 || m.t[1] < 0 || m.t[0] >= lim || m.t[1] >= lim)
        return Q16_ONE;
    s = sm->ortho ? 65536 : fx_asr32(m.t30, 14); /* 1 or zn / v.z, Q16 */

    if (n.x || n.y || n.z) {
        /* n scaled by a power of two to |largest| in [2^14, 2^15), turned into
         * light space with 14-bit rotation entries (32-bit products < 2^29,
         * |nv| < 2^16) */
        uint32_t mx = 0;
        int32_t ns[3] = {n.x, n.y, n.z};
        int b;
        for (int i = 0; i < 3; i++) {
            uint32_t u = ns[i] < 0 ? 0u - (uint32_t)ns[i] : (uint32_t)ns[i];
            mx = u > mx ? u : mx;
        }
        b = 32 - fx_clz32(mx);
        for (int i = 0; i < 3; i++)
            ns[i] = b > 15 ? fx_asr32(ns[i], (unsigned)(b - 15)) : ns[i] * (1 << (15 - b));
        for (int j = 0; j < 3; j++)
            nv[j] = fx_asr32(fx_asr32(sm->rot[j][0], 16) * ns[0] + fx_asr32(sm->rot[j][1], 16) * ns[1] +
                                 fx_asr32(sm->rot[j][2], 16) * ns[2],
                             14);
        if (sm->ortho)
            den = -(int64_t)nv[2];
        else /* -e / z = -(n_x u + n_y w + n_z), in n * 2^14; |u|, |w| < 4.3:
              * Q2.28 fits 32 bits, products < 2^47 */
            den = -(fx_asr64(smul64(nv[0], (int32_t)fx_asr64(m.a[0], 2)) +
                                 smul64(nv[1], (int32_t)fx_asr64(m.a[1], 2)),
                             14) +
                    (int64_t)nv[2] * 16384);
        if (den <= 0)
            return 0; /* the surface faces away from the light */
    }

#if FX_SHADOW_PCF
    if (pcf) {
        /* the 2 x 2 texels whose centres surround t; weights from t - 1/2 */
        int64_t sx = m.t[0] - 32768, sy = m.t[1] - 32768;
        i0 = fx_asr64(sx, 16), j0 = fx_asr64(sy, 16);
        wx = sx - i0 * 65536, wy = sy - j0 * 65536; /* [0, 65536) */
        nt = 2;
    } else
#else
    (void)pcf;
#endif
    {
        i0 = m.t[0] >> 16, j0 = m.t[1] >> 16; /* t >= 0 */
    }
    for (int dj = 0; dj < nt; dj++)
        for (int di = 0; di < nt; di++) {
            tex[dj][di] = texel_at(sm, i0 + di, j0 + dj);
            any |= tex[dj][di] != FX_SHADOW_EMPTY;
        }
    if (!any)
        return Q16_ONE; /* no caster there: no need for the receiver plane */

    if (den > 0) {
        /* G <= 2^27, |nv| < 2^16, zn / v.z in Q14 (<= 2^14, den in n 2^14
         * too): |nv t| < 2^30, numerators < 2^57 */
        rdiv_t q = rdiv_init(den);
        int32_t t14 = fx_asr32(m.t30, 16);
        gx = rdiv_apply(&q, smul64(sm->g[0], sm->ortho ? nv[0] : nv[0] * t14));
        gy = rdiv_apply(&q, -smul64(sm->g[1], sm->ortho ? nv[1] : nv[1] * t14));
    }
    B = clamp64(sm->bias_q16, 0, ((int64_t)1 << 46) - 1); /* a caller may tune it */
    if (sm->bias_per_t2) {
        uint32_t t15 = (uint32_t)m.t30 >> 15; /* <= 2^15 */
        /* (B >> 15) t^2 < 2^61 */
        B = (int64_t)(umul64((uint32_t)(B >> 15), t15 * t15) >> 15);
    }
    /* slope (clamped to 0..2^16) times |g| <= 2^25: < 2^41 */
    B += (int64_t)umul64(tune(sm->slope_q8), (uint32_t)(abs64(gx) + abs64(gy)));
    /* normal tolerance: tan(error) * (G_x + G_y) * s, the depth a plane
     * tilted by that error gains over one texel; tol < 2^16 * 2^28, then
     * (tol >> 16) * s < 2^44 */
    {
        uint64_t tol = umul64(tune(sm->normal_q8), (uint32_t)sm->g[0] + (uint32_t)sm->g[1]);
        B += sm->ortho ? (int64_t)tol : (int64_t)(umul64((uint32_t)(tol >> 16), (uint32_t)s));
    }

    {
        uint32_t lit[2][2] = {{0, 0}, {0, 0}};
        for (int dj = 0; dj < nt; dj++)
            for (int di = 0; di < nt; di++) {
                /* texel centre - t, Q16 texels -> Q8: in [-256, 256];
                 * |g| <= 2^24: the extrapolation is < 2^33 */
                int64_t ex = fx_asr64((i0 + di) * 65536 + 32768 - m.t[0], 8);
                int64_t ey = fx_asr64((j0 + dj) * 65536 + 32768 - m.t[1], 8);
                lit[dj][di] = texel_lit(tex[dj][di],
                                        m.d + smul64((int32_t)gx, (int32_t)ex) + smul64((int32_t)gy, (int32_t)ey), B);
            }
        if (nt == 1)
            return lit[0][0] ? Q16_ONE : 0;
        {
            /* lit in {0, 1}, weights <= 2^16: top, bot <= 2^16, the sum <= 2^32 */
            uint32_t top = lit[0][0] * (uint32_t)(65536 - wx) + lit[0][1] * (uint32_t)wx;
            uint32_t bot = lit[1][0] * (uint32_t)(65536 - wx) + lit[1][1] * (uint32_t)wx;
            return (q16_16_t)((umul64(top, (uint32_t)(65536 - wy)) + umul64(bot, (uint32_t)wy)) >> 16);
        }
    }
}
