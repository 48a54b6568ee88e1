/*
 * fixel illumination: the Phong model of SCENE-FORMAT.md (see fixel/shade.h)
 * in 32-bit integer arithmetic, division-free, for a per-pixel call.
 *
 * CONVENTIONS (value = raw / 2^F for a format with F fractional bits)
 *   Q16.16  inputs (p, n, eye, light positions), the products I * rho of
 *           fx_shade_mat_t (clamped to [0, 1]), per-light terms, the result.
 *   Q2.30   unit vectors m (normal), v (viewer), s (to the light), h, the
 *           light and spot directions. shade_unit() makes them: the direction
 *           of the input is kept to 1 LSB per component (2^-30), the length
 *           is 1 within 2^-13.5 (a 15-bit sum of squares and a 16-bit rsqrt).
 *           refine_unit() brings a length to 2^-25 where it matters.
 *   Q2.15   those vectors rounded, for the diffuse dot s.m (32-bit MULS).
 *   Q2.29   w = a - b or a + b of two unit vectors (|w| <= 2 + 2^-12.5).
 *   UQ0.32  u = |a - b|^2 / 2, which for unit a, b is exactly 1 - a.b: the
 *           "1 - x" form of every value raised to a power (h.m, r.v,
 *           (-s).dir). UINT32_MAX stands for u >= 1, i.e. a.b <= 0.
 *   UQ8.24  y = a * -log2(x) inside pow1m().
 *   F       attenuation * spot factor as fm * 2^-fs, fm <= 2^16 a 15..16-bit
 *           mantissa, fs any integer: 1/(kc + kl d + kq d^2) ranges over
 *           2^-20..2^16 in scenes.
 *   No 64-bit multiply per point: the wide products are 2 or 3 MULS on
 *   16- and 15-bit halves (umul16, smul16, mul30).
 *
 * ERROR BUDGET (target: round(255 c) within 1 LSB of a double evaluation of
 * the same formula on the same inputs; 1 LSB = 1/255 = 3.9e-3)
 *   - Why 1 - x: (1 - u)^A with A <= 1024 turns an error e of u into A e, so
 *     u needs ~2^-22 absolute near u = 0. u = |a - b|^2 / 2 is insensitive to
 *     the length errors of a and b to first order: with a = a0 (1 + ea),
 *     b = b0 (1 + eb), |a - b|^2 / 2 = u0 (1 + ea + eb) + (ea - eb)^2 / 2, so a
 *     2^-13.5 length error costs 2^-12.5 relative (<= 2^-12.5 / e absolute after
 *     the power: A u (1 - u)^A <= 1/e) and 2^-28 absolute. A direction error t
 *     (radians) of a or b changes u by <= |a0 - b0| t, and cos^A is steepest at
 *     sqrt(A) e^-1/2 <= 19.4 per radian (A = 1024): t ~ 2^-29 from the Q2.30
 *     rounding gives ~4e-8.
 *   - Blinn's h = norm(s + v): a length error e of s or v turns h by up to
 *     e tan(angle(s, v) / 2), unbounded at grazing mirror angles; s and v are
 *     refined (2^-25) first. Phong's r = 2 (s.m) m - s: a length error e of m
 *     turns r by ~4 e (s.m); m is refined.
 *   - u itself is summed from 15-bit components (relative 2^-14), stored in
 *     UQ0.32 (absolute 2^-32): <= 2.2e-5 after the power.
 *   - pow1m(): <= 1.2e-5 (measured 5.7e-6). Specular: < 1e-4 = 0.03 LSB.
 *   - Diffuse: s.m from Q2.15 components, |error| <= 2 * 0.87 * 2^-15
 *     (rounding) + 2 * 2^-13.5 |s.m| (lengths) = 2.3e-4 = 0.06 LSB worst case.
 *   - Attenuation: d, d^2 and the sum with 16-bit mantissas, fx_recip_norm:
 *     relative 2^-13; on a term that is <= 1 (else the clamp hides it):
 *     <= 1.2e-4 = 0.03 LSB.
 *   - Products I * rho rounded to Q16.16 (2^-17 each), terms rounded to Q16.16.
 *   - An attenuation factor F >= 2 multiplies every absolute error behind it:
 *     that rare ("fine") path refines all vectors, takes u to 2^-27 relative
 *     and s.m in Q2.30, and multiplies I and rho unrounded for terms above 1.
 *   - Discontinuities: where s.m is within the Q2.15 error of 0 (the specular
 *     term starts or stops) it is redone in Q2.30; where u is within its error
 *     of the spot cone's edge, (-s).dir is redone in Q2.30 with refined s.
 *   The sum stays well below 1 LSB (0.3 LSB with every bound aligned, eight
 *   lights), so results differ from the double ones by 1 only where round()
 *   sits near a half: tests/test_shade.c measures it (max 0.04 LSB seen).
 *
 * COST per point (Cortex-M0, counted in QEMU at -O2, tests/ not included):
 * ~620 instructions for a directional light without specular, ~970 for a
 * point light without specular, ~2230 for a point light with Blinn
 * specular, ~1950 with Phong specular. Each shade_unit() (m, v, s for point
 * and spot lights, h for Blinn) is one fx_clz32, a table rsqrt and 9 MULS;
 * refine_unit() 9 MULS; pow1m() ~12 MULS and one fx_clz32; the attenuation
 * 2 MULS and fx_recip_norm. No division, no 64-bit multiply (__aeabi_lmul
 * appears in the setup functions only).
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "fixel/shade.h"

#define U32_MAX 0xFFFFFFFFu

/* Internal, exposed for tests/test_shade.c only (not part of the API). */
uint32_t fx_shade_pow1m(uint32_t u, q16_16_t a);

/* A 3-vector of raw int32 components; the format is stated where used. */
typedef struct shade_v3 {
    int32_t c[3];
} shade_v3_t;

/* The length that shade_unit() found: |a| = sqrt(qn) * 2^e in a's units. */
typedef struct shade_len {
    uint32_t qn;    /* reduced sum of squares in [2^30, 2^32) */
    uint32_t r16;   /* rsqrt16(qn), in (2^15, 2^16] */
    int e;
} shade_len_t;

/* ------------------------------------------------------------------------ */
/* Wide products from 32x32->32 MULS.                                        */

/* uint32 -> int32 by two's complement, without the implementation-defined
 * conversion of values above INT32_MAX (compiles to nothing). */
static inline int32_t s32(uint32_t r)
{
    return r <= (uint32_t)INT32_MAX ? (int32_t)r : (int32_t)(r - 0x80000000u) - INT32_MAX - 1;
}

/* floor(v / 2^s), s in 0..31: fx_asr32 (one ASRS with GCC and Clang; the
 * sign-mask form this file had cost four instructions and, on the host,
 * ~15 % of a frame spent in the general evaluator). */
static inline int32_t asr(int32_t v, unsigned s)
{
    return fx_asr32(v, s);
}

/* floor(x * y / 2^16) for y <= 2^16, exact, in two MULS:
 * (x >> 16) y <= (2^16 - 1) 2^16 < 2^32 and (x & 0xFFFF) y < 2^32; result <= x. */
static inline uint32_t umul16(uint32_t x, uint32_t y)
{
    return (x >> 16) * y + (((x & 0xFFFFu) * y) >> 16);
}

/* floor(x * y / 2^16) for signed x and y <= 2^16, exact, in two MULS:
 * |asr(x, 16) y| <= 2^15 2^16 = 2^31 (INT32_MIN at worst, reached only with
 * a zero low part), the low part adds < 2^16. */
static inline int32_t smul16(int32_t x, uint32_t y)
{
    int32_t hi = asr(x, 16);
    uint32_t lo = (uint32_t)x & 0xFFFFu;
    return hi * (int32_t)y + (int32_t)((lo * y) >> 16);
}

static inline uint32_t abs_u32(int32_t v)
{
    return v < 0 ? 0u - (uint32_t)v : (uint32_t)v;
}

/* x * 2^-s: for s > 0 rounded half up (0 once s > 32), for s <= 0 exact or
 * saturated at UINT32_MAX. */
static inline uint32_t shift_round_sat(uint32_t x, int s)
{
    if (s > 0) {
        if (s > 32)
            return 0;
        if (s == 32)
            return x >> 31;
        return (x >> s) + ((x >> (s - 1)) & 1u);
    }
    if (s == 0 || x == 0)
        return x;
    if (s <= -32 || x > (U32_MAX >> -s))
        return U32_MAX;
    return x << -s;
}

/* ------------------------------------------------------------------------ */
/* 2^31 / sqrt(q) to 16 bits (shade_unit needs no more: its sum of squares is
 * from 15-bit components). fx_rsqrt_norm gives 32 bits for ~90 Cortex-M0
 * instructions; this is a table lookup and one MULS.
 * Table: y(q) = 2^31 / sqrt(q) - 2^15 at the edges of 64 bins on [2^30, 2^31)
 * (step 2^24) and 64 on [2^31, 2^32) (step 2^25), each lowered by half the
 * largest chord error of linear interpolation on its bin (3/64 (step/q)^2),
 * rounded. Interpolated and rounded: |relative error| <= 3.2e-5 = 2^-14.9 over
 * the whole range (checked with double on a 4096-step grid when generated). */
static const uint16_t rsqrt_tab[130] = {
    32767, 32261, 31767, 31283, 30811, 30348, 29896, 29453, 29019, 28595,
    28179, 27771, 27371, 26980, 26595, 26219, 25849, 25486, 25130, 24780,
    24436, 24099, 23767, 23441, 23121, 22806, 22496, 22192, 21892, 21598,
    21308, 21023, 20742, 20465, 20193, 19925, 19661, 19400, 19144, 18891,
    18642, 18397, 18155, 17917, 17681, 17449, 17221, 16995, 16772, 16553,
    16336, 16122, 15911, 15702, 15496, 15293, 15093, 14894, 14699, 14505,
    14314, 14126, 13939, 13755, 13573, 13572, 13215, 12865, 12523, 12189,
    11862, 11542, 11229, 10922, 10622, 10328, 10040, 9757, 9480, 9208,
    8942, 8680, 8424, 8172, 7924, 7681, 7443, 7208, 6978, 6751,
    6529, 6310, 6095, 5883, 5674, 5469, 5268, 5069, 4873, 4681,
    4491, 4305, 4121, 3939, 3761, 3585, 3411, 3240, 3071, 2905,
    2741, 2579, 2420, 2262, 2107, 1954, 1802, 1653, 1506, 1360,
    1216, 1075, 934, 796, 659, 524, 391, 259, 129, 0
};

/* qn in [2^30, 2^32) -> ~2^31 / sqrt(qn) in (2^15, 2^16]. */
static inline uint32_t rsqrt16(uint32_t qn)
{
    unsigned k;
    uint32_t f;
    int32_t a, d;
    if (qn < 0x80000000u) {
        k = (qn >> 24) - 64u;         /* 0..63 */
        f = (qn >> 8) & 0xFFFFu;
    } else {
        k = 65u + (qn >> 25) - 64u;   /* 65..128 */
        f = (qn >> 9) & 0xFFFFu;
    }
    a = rsqrt_tab[k];
    d = (int32_t)rsqrt_tab[k + 1] - a; /* -507..0: |d f| < 2^25 */
    return (uint32_t)(32768 + a + asr(d * (int32_t)f + 32768, 16));
}

/* ------------------------------------------------------------------------ */
/* Vectors.                                                                  */

/* out = (a - b) / 2^e, the returned e in {0, 1}: a difference of two Q16.16
 * values needs 33 bits (|a - b| < 2^32); halved, it fits int32. */
static int shade_sub(fx_vec3_t a, fx_vec3_t b, shade_v3_t *out)
{
    /* wrapping 32-bit differences; a signed overflow shows as an operand sign
     * that differs from both the other operand's and the result's */
    /* component by component, without arrays (Cortex-M0 -Os kept them on
     * the stack) */
    const uint32_t dx = (uint32_t)a.x - (uint32_t)b.x, dy = (uint32_t)a.y - (uint32_t)b.y,
                   dz = (uint32_t)a.z - (uint32_t)b.z;
    const uint32_t ov = (((uint32_t)a.x ^ (uint32_t)b.x) & ((uint32_t)a.x ^ dx)) |
                        (((uint32_t)a.y ^ (uint32_t)b.y) & ((uint32_t)a.y ^ dy)) |
                        (((uint32_t)a.z ^ (uint32_t)b.z) & ((uint32_t)a.z ^ dz));
    out->c[0] = s32(dx);
    out->c[1] = s32(dy);
    out->c[2] = s32(dz);
    if (!(ov >> 31))
        return 0;
    out->c[0] = (int32_t)fx_asr64((int64_t)a.x - b.x, 1); /* rare: beyond +-16384 */
    out->c[1] = (int32_t)fx_asr64((int64_t)a.y - b.y, 1);
    out->c[2] = (int32_t)fx_asr64((int64_t)a.z - b.z, 1);
    return 1;
}

/* u = a / |a| in Q2.30 for int32 components of any scale; returns 0 (and a
 * zero u) for the zero vector.
 *   a' = a 2^s1 puts the largest component in [2^29, 2^30) (exact for s1 >= 0,
 *   floor for s1 = -1, -2: relative 2^-29); a'' = round(a' / 2^15) has
 *   |a''_i| <= 2^15, so q = sum a''^2 <= 3 * 2^30 < 2^32, and q >= 2^28.
 *   qn = q 4^j in [2^30, 2^32) goes to rsqrt16: r16 ~ 2^31 / sqrt(qn).
 *   u_i = a'_i 2^15 / sqrt(q) = a'_i 2^j r16 / 2^16 (smul16,
 *   |a'_i 2^j| < 2^31). The direction is exact (all components get the same
 *   factor, each rounded to 1 LSB); |u| = 1 within 2^-13.5 (rounding a''
 *   moves |a''| by <= 0.87 of >= 2^14: 2^-14.2; rsqrt16: 2^-14.9). */
static int shade_unit(const shade_v3_t *a, shade_v3_t *u, shade_len_t *len)
{
    uint32_t mx = abs_u32(a->c[0]) | abs_u32(a->c[1]) | abs_u32(a->c[2]);
    int32_t ap[3];
    uint32_t q = 0, qn, r16;
    int s1, j;

    if (mx == 0) {
        u->c[0] = u->c[1] = u->c[2] = 0;
        return 0;
    }
    s1 = fx_clz32(mx) - 2; /* 30 - bit length, -2..29 */
    FX_UNROLL /* the components in registers, not a stack array (Cortex-M0 -Os) */
    for (int i = 0; i < 3; i++) {
        int32_t r;
        ap[i] = s1 >= 0 ? a->c[i] * ((int32_t)1 << s1) : asr(a->c[i], (unsigned)-s1);
        r = asr(ap[i] + (1 << 14), 15);
        q += (uint32_t)(r * r);
    }
    j = q < (1u << 30);
    qn = q << (2 * j);
    r16 = rsqrt16(qn);
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        u->c[i] = smul16(ap[i] * (1 + j), r16);
    if (len) {
        len->qn = qn;
        len->r16 = r16;
        len->e = 15 - j - s1;
    }
    return 1;
}

/* Q2.30 -> Q2.15, rounded: |x| <= 2^30 (1 + 2^-13.5) gives |result| <= 2^15 + 3. */
static inline int32_t q30_to_q15(int32_t x)
{
    return asr(x + (1 << 14), 15);
}

/* Bound of |dot15 - a.b| in Q2.30 near a.b = 0, where only the component
 * rounding counts (the length errors scale a.b): <= 1/2 of 2^-15 per
 * component, |e| <= 0.87 2^-15 per vector: 2 * 0.87 * 2^-15 = 5.3e-5, with
 * margin 2^-12 = 2^18 in Q2.30 (the lengths add 2^-12.5 |a.b| < 2^-24 there). */
#define DOT15_ERR (1 << 18)

/* a.b in Q2.30 from Q2.15 copies, 3 MULS. No int32 overflow: by
 * Cauchy-Schwarz every partial sum is <= |a15| |b15|, and
 * |a15| <= 2^15 (1 + 2^-13.5) + 0.87 < 32772. */
_Static_assert((int64_t)32772 * 32772 < INT32_MAX, "dot of two Q2.15 unit vectors fits int32");
static inline int32_t dot15(const int32_t a[3], const int32_t b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* a * b / 2^30 for |a|, |b| <= 2^30 + 2^17 (Q2.30 unit-vector components and
 * dots), 3 MULS instead of a 64-bit product: a = ah 2^15 + al, al in [0, 2^15):
 * a b / 2^30 = ah bh + (ah bl + al bh) / 2^15 + al bl / 2^30; |ah|, |bh| <= 2^15 + 4,
 * so |ah bh| and |ah bl| stay below 2^30 + 2^18. Dropping al bl (< 1) and the two
 * floors: result within 3 LSB of a b / 2^30. */
static inline int32_t mul30(int32_t a, int32_t b)
{
    int32_t ah = asr(a, 15), bh = asr(b, 15);
    int32_t al = (int32_t)((uint32_t)a & 0x7FFFu), bl = (int32_t)((uint32_t)b & 0x7FFFu);
    return ah * bh + asr(ah * bl, 15) + asr(al * bh, 15);
}

/* a.b in Q2.30 from Q2.30 vectors, to 9 LSB (9 MULS). |a.b| <= |a| |b| <= 1 + 2^-12.5. */
static int32_t dot30(const shade_v3_t *a, const shade_v3_t *b)
{
    return mul30(a->c[0], b->c[0]) + mul30(a->c[1], b->c[1]) + mul30(a->c[2], b->c[2]);
}

/* One Newton step u (3 - |u|^2) / 2 on a shade_unit() result: length error
 * e = 2^-13.5 -> 1.5 e^2 + 2^-27 < 2^-25.5, direction unchanged, 9 MULS.
 * |u|^2 = sum uh^2 + uh ul / 2^14 (+ ul^2 / 2^30 < 1 dropped), u_i = uh 2^15 + ul:
 * within 6 LSB of Q2.30. dl = (1 - |u|^2) / 2 has |dl| <= 2^16.5 and
 * |u_i >> 16| <= 2^14 + 1, so the correction product (< 2^30.6) fits int32. */
static void refine_unit(shade_v3_t *u)
{
    uint32_t uu = 0;
    int32_t cross = 0, dl;
    FX_UNROLL
    for (int i = 0; i < 3; i++) {
        int32_t uh = asr(u->c[i], 15), ul = (int32_t)((uint32_t)u->c[i] & 0x7FFFu);
        uu += (uint32_t)(uh * uh);
        cross += asr(uh * ul, 14);
    }
    /* uu + cross = |u|^2 in Q2.30 <= 2^30 (1 + 2^-12.5) */
    dl = asr((int32_t)(1u << 30) - ((int32_t)uu + cross), 1);
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        u->c[i] += asr(asr(u->c[i], 16) * dl, 14);
}

/* u = |2 w|^2 / 2 in UQ0.32 for w = (a -+ b) / 2 in Q2.29 (|w_i| <= 2^30 + 2^17):
 * u = 2 |w|^2 = |a -+ b|^2 / 2.
 * The components are rounded to <= 15 bits (w_i / 2^sh), so the sum of squares
 * S <= 3 * 2^30 fits; |w|^2 = S 2^(2 sh) / 2^58, u = S 2^(2 sh - 59), which is
 * S 2^(2 sh - 27) in UQ0.32.
 * Relative error <= 2^-14 (rounding of 15-bit components), absolute 2^-33 from
 * the final rounding. u >= 1 saturates to UINT32_MAX. */
static uint32_t half_sq29(const int32_t w[3])
{
    uint32_t mx = abs_u32(w[0]) | abs_u32(w[1]) | abs_u32(w[2]);
    uint32_t s = 0;
    int sh;

    if (mx == 0)
        return 0;
    sh = 17 - fx_clz32(mx); /* bit length - 15 */
    if (sh < 0)
        sh = 0;
    FX_UNROLL
    for (int i = 0; i < 3; i++) {
        int32_t r = sh ? asr(w[i] + (1 << (sh - 1)), (unsigned)sh) : w[i];
        s += (uint32_t)(r * r);
    }
    return shift_round_sat(s, 27 - 2 * sh);
}

/* half_sq29 to a relative 2^-27 for the amplified ("fine") path: components
 * scaled to [2^28, 2^29) (left shifts exact; right shifts of 1, 2 bits rounded),
 * squared in two parts, ws = wh 2^14 + wl: ws^2 / 2^28 = wh^2 + wh wl / 2^13
 * (+ wl^2 / 2^28 < 1 dropped); |wh| <= 2^15, |wh wl| < 2^29, S <= 3 * 2^30 + 2^17.
 * u = S 2^(2 sh - 31) (S 2^(2 sh + 1) in UQ0.32) with ws = w / 2^sh. 6 MULS. */
static uint32_t half_sq29_fine(const int32_t w[3])
{
    uint32_t mx = abs_u32(w[0]) | abs_u32(w[1]) | abs_u32(w[2]);
    uint32_t s = 0;
    int sh;

    if (mx == 0)
        return 0;
    sh = 3 - fx_clz32(mx); /* bit length - 29 */
    FX_UNROLL
    for (int i = 0; i < 3; i++) {
        int32_t ws = sh > 0 ? asr(w[i] + (1 << (sh - 1)), (unsigned)sh)
                            : w[i] * ((int32_t)1 << -sh);
        int32_t wh = asr(ws, 14), wl = (int32_t)((uint32_t)ws & 0x3FFFu);
        int32_t t = wh * wh + asr(wh * wl, 13);
        s += t > 0 ? (uint32_t)t : 0u;
    }
    return shift_round_sat(s, -(2 * sh + 1));
}

/* ------------------------------------------------------------------------ */
/* (1 - u)^a without a divide.                                               */

/* Segments of t in [0, 1/2] by 64ths (33 entries, the last for t = 1/2):
 * R15 ~ 1 / (1 - t) at the segment centre in Q1.15 (exactly 1 for the first
 * segment, so that t -> 0 keeps its relative precision; exactly 2 for t = 1/2),
 * LNR = ln(R15 / 2^15) in Q1.31, computed from the rounded R15.
 * Then d = (1 - t) R - 1 has |d| <= 1/64 and -ln(1 - t) = LNR - ln(1 + d).
 * Generated with double-precision log() (tables are data, not computed here). */
static const uint32_t pow_r15[33] = {
    32768, 33554, 34100, 34664, 35246, 35849, 36472, 37118,
    37787, 38480, 39199, 39946, 40721, 41528, 42367, 43240,
    44151, 45100, 46091, 47127, 48210, 49345, 50534, 51782,
    53092, 54471, 55924, 57456, 59075, 60787, 62602, 64528,
    65536,
};
static const int32_t pow_lnr[33] = {
    0, 50903205, 85566389, 120794355, 156550738, 192979845,
    229979207, 267682973, 306043690, 345070979, 384826507, 425365213,
    466629944, 508772096, 551725761, 595526343, 640300484, 685970309,
    732646847, 780381934, 829173585, 879145476, 930276919, 982667406,
    1036319405, 1091385594, 1147918479, 1205955967, 1265631071, 1326980657,
    1390162366, 1455235441, 1488522236,
};
/* 2^(-i/32) in Q2.30, i = 0..31. */
static const uint32_t pow_exp2[32] = {
    1073741824, 1050733751, 1028218693, 1006186087, 984625594, 963527098,
    942880699, 922676710, 902905651, 883558244, 864625413, 846098274,
    827968132, 810226483, 792865000, 775875538, 759250125, 742980960,
    727060411, 711481005, 696235434, 681316545, 666717336, 652430958,
    638450708, 624770026, 611382493, 598281827, 585461881, 572916640,
    560640218, 548626854,
};
#define POW_LN2_Q16 45426u             /* round(ln 2 * 2^16) */
#define POW_INV_LN2_Q30 1549082005u    /* round(2^30 / ln 2) */
#define POW_Y_LIMIT (30u << 24)        /* 2^-30 and below is 0 in Q2.30 */

/* a (Q16.16) -> a / ln 2 = m 2^-sh with m in [2^15, 2^16) rounded; m = 0 for a <= 0.
 * Once per material or light; a 64-bit product (a < 2^31, 1/ln 2 < 2^30.53). */
static void pow_setup(q16_16_t a, uint16_t *m, int8_t *sh)
{
    uint64_t p, top;
    int z;
    if (a <= 0) {
        *m = 0;
        *sh = 0;
        return;
    }
    p = (uint64_t)(uint32_t)a * POW_INV_LN2_Q30; /* a / ln 2 in Q46 */
    z = fx_clz64(p);
    top = ((p << z) >> 47) + 1; /* 17 bits, + half */
    top >>= 1;
    if (top >> 16) {
        top >>= 1;
        z--;
    }
    *m = (uint16_t)top;
    /* a / ln 2 = p / 2^46 = m 2^(48 - z) / 2^46 */
    *sh = (int8_t)(z - 2);
}

/* -ln(f) in Q1.31 for f in [2^31, 2^32) (f = raw / 2^32 in [1/2, 1)),
 * t = 1 - f in UQ0.32 (passed to keep the precision of tiny t).
 * Series ln(1 + d) = d - d^2/2 + d^3/3 - d^4/4, |d| <= 1/64: truncation
 * (1/64)^5 / 5 = 2e-10; the products of 15-bit rounded d: <= 2^-28. */
static uint32_t pow_neg_ln(uint32_t f, uint32_t t)
{
    unsigned i = t >> 26;                                   /* 0..32 */
    int32_t d = (int32_t)((int64_t)umul16(f, pow_r15[i]) - ((int64_t)1 << 31)); /* Q1.31 */
    int32_t dh = asr(d + (1 << 9), 10);                /* Q21, |dh| <= 2^15 + 1 */
    int32_t d2 = asr(dh * dh, 11);                     /* d^2 Q31 <= 2^19 */
    int32_t d2h = asr(d2, 4);                          /* Q27 <= 2^15 */
    int32_t d3 = asr(d2h * dh, 17);                    /* d^3 Q31 */
    int32_t d4 = asr(d2h * d2h, 23);                   /* d^4 Q31 */
    int32_t g = pow_lnr[i] - d + asr(d2, 1) - asr(d3 * 21845, 16) + asr(d4, 2);
    return g > 0 ? (uint32_t)g : 0u;
}

/* 2^(-y / 2^24) in Q2.30 for y < 30 * 2^24.
 * 2^-y = 2^-n 2^(-i/32) 2^-x with x < 1/32: 2^-x = 1 - q, q = z - z^2/2 + z^3/6,
 * z = x ln 2 < 0.0217 (truncation z^4/24 < 1e-8); products <= 2^-28. */
static uint32_t pow_exp2_neg(uint32_t y)
{
    unsigned n = y >> 24, i = (y >> 19) & 31u;
    uint32_t x = y & 0x7FFFFu;                              /* Q24 */
    uint32_t z = ((x >> 3) * POW_LN2_Q16) >> 7;             /* Q30, < 2^24.5 */
    uint32_t zh = z >> 9;                                   /* Q21, < 2^15.5 */
    uint32_t z2 = (zh * zh) >> 12;                          /* Q30 */
    uint32_t z3 = ((z2 >> 9) * zh) >> 12;                   /* Q30 */
    uint32_t q = z - (z2 >> 1) + ((z3 * 10923u) >> 16);     /* Q30, 1 - 2^-x */
    uint32_t e = pow_exp2[i];
    uint32_t r = e - (((e >> 14) * (q >> 9)) >> 7);
    return n ? (r + (1u << (n - 1))) >> n : r;
}

/* x^a for x = 1 - u, u in UQ0.32 (UINT32_MAX: x <= 0), a in Q16.16 with
 * (am, ash) from pow_setup(a). Result Q2.30 in [0, 2^30].
 * x = 2^-k f, f in [1/2, 1): y = a k + (a / ln 2) (-ln f) in UQ8.24, result 2^-y.
 * Error: -ln f <= 2^-28 -> y <= A 2^-28 / ln 2; a / ln 2 relative 2^-16 and y
 * rounding 2^-24 -> <= 2^-16 y; the result moves by ln 2 2^-y dy: <= 1.2e-5
 * for a <= 1024 (checked in tests/test_shade.c). */
static uint32_t pow1m(uint32_t u, q16_16_t a, uint32_t am, int ash)
{
    uint32_t x, f, t, y = 0, y2;
    int k;

    if (a <= 0 || u == 0)
        return 1u << 30; /* x^0 = 1 (the callers never pass x <= 0 with a = 0), 1^a = 1 */
    if (u == U32_MAX)
        return 0;
    x = 0u - u; /* 2^32 - u */
    k = fx_clz32(x);
    f = x << k;
    t = k ? 0u - f : u;
    if (k) {
        if ((uint32_t)a >= (30u << 16))
            return 0;
        y = (uint32_t)a * (uint32_t)k; /* < 30 * 2^16 * 32 */
        if (y >= (30u << 16))
            return 0;
        y <<= 8;
    }
    /* (a / ln 2) (-ln f): umul16(Q1.31, am) = value 2^(15 + ash) -> Q24: shift ash - 9 */
    y2 = shift_round_sat(umul16(pow_neg_ln(f, t), am), ash - 9);
    if (y2 >= POW_Y_LIMIT)
        return 0;
    y += y2;
    if (y >= POW_Y_LIMIT)
        return 0;
    return pow_exp2_neg(y);
}

uint32_t fx_shade_pow1m(uint32_t u, q16_16_t a)
{
    uint16_t am;
    int8_t ash;
    pow_setup(a, &am, &ash);
    return pow1m(u, a, am, ash);
}

/* ------------------------------------------------------------------------ */
/* Attenuation.                                                              */

/* k (Q16.16) = m 2^e with m in [2^15, 2^16) (floor: relative 2^-15), m = 0 for k <= 0. */
static void mant_setup(q16_16_t k, uint16_t *m, int8_t *e)
{
    int z;
    if (k <= 0) {
        *m = 0;
        *e = 0;
        return;
    }
    z = fx_clz32((uint32_t)k);
    *m = (uint16_t)(((uint32_t)k << z) >> 16);
    *e = (int8_t)-z;
}

/* F = 1 / (kc + kl d + kq d^2) as fm 2^-fs, d = sqrt(qn) 2^ed.
 * Terms as 30-bit mantissas with exponents: kc m 2^14; kl d with
 * sqrt(qn) ~ (qn >> 16) r16 / 2^15 (relative 2^-13); kq d^2 from qn >> 16.
 * Aligned to the largest (floor, 2^-29), summed (< 3 * 2^30), normalised and
 * inverted by fx_recip_norm: r ~ 2^63 / Sn in [2^31, 2^32]. */
static void shade_atten(const fx_shade_light_t *L, const shade_len_t *len, int ed,
                        uint32_t *fm, int *fs)
{
    uint32_t m[3], s = 0, sn, r;
    int e[3], emax = INT32_MIN, z;
    /* d16 ~ the root of qn, < 2^16 (1 + 2^-14.9) */
    uint32_t d16 = (((len->qn >> 16) * len->r16) >> 15);

    if (d16 > (1u << 16))
        d16 = 1u << 16; /* so that kl_m d16 <= (2^16 - 1) 2^16 */

    m[0] = (uint32_t)L->kc_m << 14;
    e[0] = L->kc_e - 14;
    m[1] = ((uint32_t)L->kl_m * d16) >> 2;
    e[1] = L->kl_e + ed + 2;
    m[2] = ((uint32_t)L->kq_m * (len->qn >> 16)) >> 2;
    e[2] = L->kq_e + 16 + 2 * ed + 2;
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        if (m[i] && e[i] > emax)
            emax = e[i];
    FX_UNROLL
    for (int i = 0; i < 3; i++) {
        if (!m[i] || emax - e[i] >= 32)
            continue;
        s += m[i] >> (emax - e[i]);
    }
    if (s == 0) { /* all three zero: not a valid scene; no attenuation */
        *fm = 1u << 16;
        *fs = 16;
        return;
    }
    z = fx_clz32(s);
    sn = s << z;
    r = fx_recip_norm(sn);
    /* D = sn 2^(emax - z); 1/D = r 2^(z - emax - 63) = (r >> 16) 2^-(47 + emax - z) */
    *fm = r >> 16;
    *fs = 47 + emax - z;
}

/* ------------------------------------------------------------------------ */
/* Setup.                                                                    */

static q16_16_t clamp_unit(q16_16_t v)
{
    return v < 0 ? 0 : v > Q16_ONE ? Q16_ONE : v;
}

/* Each channel clamped to [0, 1]. */
static FX_OUTLINE fx_rgb_t clamp_rgb(fx_rgb_t c)
{
    c.r = clamp_unit(c.r);
    c.g = clamp_unit(c.g);
    c.b = clamp_unit(c.b);
    return c;
}

static FX_OUTLINE fx_rgb_t rgb_product(fx_rgb_t a, fx_rgb_t b)
{
    fx_rgb_t r;
    r.r = clamp_unit(fx_mul(a.r, b.r));
    r.g = clamp_unit(fx_mul(a.g, b.g));
    r.b = clamp_unit(fx_mul(a.b, b.b));
    return r;
}

/* The light's unit direction from a (any scale): Q2.30 in dir30 (refined:
 * length within 2^-27), Q16.16 in dir. Returns 0 for a zero vector. */
static int light_dir(fx_shade_light_t *out, const shade_v3_t *a)
{
    shade_v3_t u;
    if (!shade_unit(a, &u, NULL))
        return 0;
    refine_unit(&u);
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        out->dir30[i] = u.c[i];
    out->dir.x = asr(u.c[0] + (1 << 13), 14);
    out->dir.y = asr(u.c[1] + (1 << 13), 14);
    out->dir.z = asr(u.c[2] + (1 << 13), 14);
    return 1;
}

static void span_frame_init(fx_shade_frame_t *frame);

void fx_shade_frame_init(fx_shade_frame_t *frame, const fx_scene_t *scene)
{
    fx_vec3_t zero = { 0, 0, 0 };
    int n;

    FX_ASSERT(frame != NULL && scene != NULL);
    n = scene->nlights < 0 ? 0 : scene->nlights > FX_MAX_LIGHTS ? FX_MAX_LIGHTS : scene->nlights;
    frame->eye = scene->camera.eye;
    frame->ambient = scene->ambient;
    frame->specular_model = scene->specular_model;
    frame->nlights = n;
    frame->scene = scene;
    for (int i = 0; i < FX_MAX_LIGHTS; i++) {
        const fx_light_t *sl = &scene->lights[i];
        fx_shade_light_t *L = &frame->lights[i];
        shade_v3_t a;

        memset(L, 0, sizeof *L); /* inactive (a zero const copied in was 108 bytes of flash) */
        if (i >= n)
            continue;
        L->type = sl->type;
        L->pos = sl->pos;
        L->kc = sl->kc;
        L->kl = sl->kl;
        L->kq = sl->kq;
        L->id = clamp_rgb(sl->diffuse);
        L->is = clamp_rgb(sl->specular);
        if (sl->type == FX_LIGHT_DIRECTIONAL) {
            (void)shade_sub(zero, sl->dir, &a); /* s = -dir (maybe halved) */
            L->active = (uint8_t)light_dir(L, &a);
            continue;
        }
        L->active = 1;
        if (FX_ENABLE_SPOT && sl->type == FX_LIGHT_SPOT) {
            q2_30_t c = fx_cos_deg(sl->cutoff_deg);
            (void)shade_sub(sl->dir, zero, &a);
            L->active = (uint8_t)light_dir(L, &a);
            if (c > Q30_ONE)
                c = Q30_ONE;
            L->cos_cutoff = c;
            /* inside: 1 - (-s).dir <= 1 - cos_cutoff; UINT32_MAX (x <= 0) never is.
             * (2^30 - c) 4 < 2^32 for c >= 1. */
            L->u_cut = c <= 0 ? U32_MAX - 1u : (uint32_t)(Q30_ONE - c) << 2;
            L->exponent = sl->exponent;
            pow_setup(sl->exponent, &L->exp_m, &L->exp_sh);
        }
        /* kc kl kq = 1 0 0 is the fast path; all zero (invalid) is taken as
         * no attenuation rather than a division by zero */
        if (!(sl->kc == Q16_ONE && sl->kl == 0 && sl->kq == 0) &&
            (sl->kc > 0 || sl->kl > 0 || sl->kq > 0)) {
            L->attenuate = 1;
            mant_setup(sl->kc, &L->kc_m, &L->kc_e);
            mant_setup(sl->kl, &L->kl_m, &L->kl_e);
            mant_setup(sl->kq, &L->kq_m, &L->kq_e);
        }
    }
    span_frame_init(frame);
}

/* The span evaluator covers point and directional lights whose
 * attenuation never exceeds 1 (its terms are then products of values <= 1). */
static int span_light_ok(const fx_shade_light_t *L)
{
    if (!L->active)
        return 1;
    if (L->type == FX_LIGHT_SPOT)
        return 0;
    return !L->attenuate || L->kc >= Q16_ONE;
}

static void span_frame_init(fx_shade_frame_t *frame)
{
    frame->span_lights = FX_SHADE_SPAN != 0 && frame->nlights > 0;
    for (int i = 0; i < frame->nlights; i++)
        if (!span_light_ok(&frame->lights[i]))
            frame->span_lights = 0;
}

/* The material's specular power table (fx_shade_mat_t) and the closeness
 * bounds of half vectors (fx_shade_samples_close). An error d of the half
 * vector moves u = |m - h|^2 / 2 by |m - h| d = sqrt(2u) d, A u by
 * sqrt(2 A t) d with t = A u, and the power e^-t by at most
 * e^-1/2 sqrt(A) d = 0.6 sqrt(A) d: d <= 1.67e-3 / sqrt(A) keeps it below
 * 1e-3. Runs: two unit vectors theta apart interpolated linearly leave
 * the true direction by ~theta (theta / 8 + rho / 4), rho the relative
 * change of the distance, ~3 theta^2 / 8: theta^2 <= 4.4e-3 / sqrt(A)
 * (Q2.30: 4.77e6 / sqrt(A)). Triangles: the quadratic's deviation at each
 * of its seven check points within 2e-3 (0.5 LSB there; between them the
 * third-order error is not bounded by this): d <= 3.33e-3 / sqrt(A),
 * |d|^2 <= 1.11e-5 / A (Q2.30: 11930 / A). */
void fx_shade_material_span_init(fx_shade_mat_t *mat)
{
    const int bits = FX_POW_TABLE_BITS;
    uint32_t a = (uint32_t)(mat->shininess > Q16_ONE ? mat->shininess : Q16_ONE);
    uint32_t umax20 = a <= (16u << 16) ? 1u << 20 : (uint32_t)(((uint64_t)1 << 40) / a);
    q16_16_t ra = fx_rsqrt((q16_16_t)a); /* A^(-1/2), A >= 1: <= 2^16 */
    q16_16_t ia = fx_recip((q16_16_t)a);  /* 1 / A: <= 2^16 */

    mat->pow_umax20 = umax20;
    mat->pow_m = (uint32_t)(((uint64_t)1 << (bits + 20)) / umax20);
    mat->h_close30[FX_SHADE_CLOSE_RUN] = (uint32_t)(((uint64_t)4770000u * (uint32_t)ra) >> 16);
    mat->h_close30[FX_SHADE_CLOSE_TRI] = (uint32_t)(((uint64_t)11930u * (uint32_t)ia) >> 16);
    mat->peak_d24 = (uint32_t)(((uint64_t)1 << 39) / a); /* 1 / (2 A), A >= 1: <= 2^23 */
    for (int i = 0; i <= (1 << bits); i++) {
        /* u_i in UQ0.32: i umax20 2^(12 - bits); 2^32 (u = 1) saturates */
        uint64_t u = ((uint64_t)i * umax20) << (12 - bits);
        uint32_t p = pow1m(u >= ((uint64_t)1 << 32) ? U32_MAX : (uint32_t)u, mat->shininess,
                           mat->shin_m, mat->shin_sh);
        mat->pow_tab[i] = (uint16_t)((p + (1u << 14)) >> 15);
    }
    mat->pow_ready = 1;
}

void fx_shade_material_init(fx_shade_mat_t *mat, const fx_shade_frame_t *frame,
                            const fx_material_t *material)
{
    fx_rgb_t zero = { 0, 0, 0 };
    FX_ASSERT(mat != NULL && frame != NULL && material != NULL && frame->scene != NULL);
    mat->ambient = rgb_product(frame->ambient, material->ambient);
    mat->has_specular = 0;
    for (int i = 0; i < FX_MAX_LIGHTS; i++) {
        if (i < frame->nlights) {
            const fx_light_t *sl = &frame->scene->lights[i];
            mat->diffuse[i] = rgb_product(sl->diffuse, material->diffuse);
            /* FX_ENABLE_SPECULAR=0: no specular term on any path */
            mat->specular[i] = FX_ENABLE_SPECULAR ? rgb_product(sl->specular, material->specular) : zero;
        } else {
            mat->diffuse[i] = zero;
            mat->specular[i] = zero;
        }
        if (FX_ENABLE_SPECULAR && (mat->specular[i].r | mat->specular[i].g | mat->specular[i].b))
            mat->has_specular = 1;
    }
    mat->rho_d = clamp_rgb(material->diffuse);
    mat->rho_s = clamp_rgb(material->specular);
    mat->shininess = material->shininess;
    mat->shin_m = 0;
    mat->shin_sh = 0;
    if (FX_ENABLE_SPECULAR)
        pow_setup(material->shininess, &mat->shin_m, &mat->shin_sh);
    mat->pow_ready = 0; /* fx_shade_material_span_init, for phong objects */
}

#define SPAN_CLZ(x) fx_clz32(x) /* inline; no library call on Cortex-M0 */

/* a / |a| in Q1.15 for int32 components of any scale, for the span
 * evaluator's samples (which need ~2^-14, not shade_unit's 2^-29 direction):
 * b = round(a / 2^s) with |b_i| < 2^15 (s < 0: exact left shift), q = |b|^2 <
 * 3 * 2^30 normalised to qn = q 4^j in [2^30, 2^32), u_i = b_i 2^j / sqrt(qn)
 * = b_i r16 / 2^(16 - j) rounded (|b_i r16| < 2^15 2^16). Each component
 * within 1.5 units of Q1.15 (rounding: 2^-15 relative; rsqrt16: 2^-14.9). len
 * (may be NULL) as shade_unit's: |a| = sqrt(qn) 2^e. Returns 0 for the zero
 * vector. */
static int unit15_fast(const int32_t a[3], int32_t u[3], shade_len_t *len)
{
    uint32_t mx = abs_u32(a[0]) | abs_u32(a[1]) | abs_u32(a[2]), q = 0, qn, r16;
    int32_t b[3];
    int sh, j;

    if (mx == 0) {
        u[0] = u[1] = u[2] = 0;
        return 0;
    }
    sh = 17 - SPAN_CLZ(mx); /* bit length - 15 */
    FX_UNROLL
    for (int i = 0; i < 3; i++) {
        int32_t t = sh > 0 ? fx_asr32(a[i], (unsigned)sh) : a[i] * ((int32_t)1 << -sh);
        if (sh > 0 && t < (1 << 15) - 1 && ((uint32_t)a[i] >> (sh - 1) & 1u))
            t++; /* rounded, kept below 2^15 so that b r16 < 2^31 */
        b[i] = t;
        q += (uint32_t)(b[i] * b[i]);
    }
    j = q < (1u << 30);
    qn = q << (2 * j);
    r16 = rsqrt16(qn);
    FX_UNROLL
    for (int i = 0; i < 3; i++) /* |b r16| <= (2^15 - 1) 2^16, + half: rounded */
        u[i] = fx_asr32(b[i] * (int32_t)r16 + (1 << (15 - j)), (unsigned)(16 - j));
    if (len) {
        len->qn = qn;
        len->r16 = r16;
        len->e = sh - j;
    }
    return 1;
}

/* A Q2.30 unit vector rounded to Q1.15. */
static void unit15(const shade_v3_t *u, int32_t *out)
{
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        out[i] = q30_to_q15(u->c[i]);
}

int fx_shade_unit15(const int32_t a[3], int32_t u[3])
{
    return unit15_fast(a, u, NULL);
}

/* (s + v) / 2 in Q2.29 from s and v in Q2.30 (shade_unit, refine_unit),
 * for the half vector near a grazing mirror angle; e: eye - p (any scale). */
static void span_half30(const fx_shade_light_t *L, fx_vec3_t p, const int32_t e[3], shade_v3_t *w)
{
    shade_v3_t ev, v30, s30;
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        ev.c[i] = e[i];
    (void)shade_unit(&ev, &v30, NULL);
    refine_unit(&v30);
    if (L->type == FX_LIGHT_DIRECTIONAL) {
        FX_UNROLL
        for (int i = 0; i < 3; i++)
            s30.c[i] = L->dir30[i];
    } else {
        shade_v3_t a;
        (void)shade_sub(L->pos, p, &a);
        (void)shade_unit(&a, &s30, NULL);
        refine_unit(&s30);
    }
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        w->c[i] = asr(s30.c[i], 1) + asr(v30.c[i], 1);
}

void fx_shade_sample(const fx_shade_frame_t *frame, fx_vec3_t p, int32_t *sample)
{
    shade_v3_t e;
    int32_t v[3];
    int have_v;

    (void)shade_sub(frame->eye, p, &e); /* the scale does not matter for a direction */
    have_v = unit15_fast(e.c, v, NULL);
    for (int li = 0; li < frame->nlights; li++, sample += FX_SHADE_SAMPLE_N) {
        const fx_shade_light_t *L = &frame->lights[li];
        uint32_t att = 1u << 15;
        int32_t w[3];

        /* stores, not a loop: Cortex-M0 -Os turns the loop into a memset call */
        _Static_assert(FX_SHADE_SAMPLE_N == 7, "a sample is seven values");
        sample[0] = sample[1] = sample[2] = sample[3] = sample[4] = sample[5] = sample[6] = 0;
        if (!L->active)
            continue;
        if (L->type == FX_LIGHT_DIRECTIONAL) {
            FX_UNROLL
            for (int i = 0; i < 3; i++)
                sample[i] = q30_to_q15(L->dir30[i]);
        } else {
            shade_v3_t a;
            shade_len_t sl;
            int e2 = shade_sub(L->pos, p, &a);
            if (!unit15_fast(a.c, sample, &sl))
                continue; /* p at the light: no direction, no terms */
            if (L->attenuate) {
                uint32_t fm;
                int fs;
                shade_atten(L, &sl, sl.e + e2 - 16, &fm, &fs);
                /* F = fm 2^-fs <= 1 (kc >= 1): Q0.15 */
                att = shift_round_sat(fm, fs - 15);
                if (att > (1u << 15))
                    att = 1u << 15;
            }
        }
        sample[6] = (int32_t)att;
        /* h = norm(s + v), normalised and refined in Q2.30: near a grazing
         * mirror angle s + v is short and a length error turns h (see
         * shade_sum). No view direction, or v = -s: h = -s, which makes
         * u = |m - h|^2 / 2 > 1 wherever s.m > 0, i.e. no specular term. */
        FX_UNROLL
        for (int i = 0; i < 3; i++)
            w[i] = sample[i] + v[i];
        if (have_v) {
            shade_v3_t w30, h30;
            uint32_t ww = 0;
            FX_UNROLL
            for (int i = 0; i < 3; i++) {
                int32_t t = fx_asr32(w[i], 1); /* |w| <= 2^16 + 4 */
                ww += (uint32_t)(t * t);
            }
            if (ww < (1u << 26)) {
                /* |s + v| < 1/2: the Q1.15 roundings of s and v would turn h
                 * by up to 2^-15 / |s + v|; take both in Q2.30, refined */
                span_half30(L, p, e.c, &w30);
            } else {
                FX_UNROLL
                for (int i = 0; i < 3; i++)
                    w30.c[i] = w[i] * (1 << 14); /* Q2.29 */
            }
            if (shade_unit(&w30, &h30, NULL)) {
                refine_unit(&h30);
                unit15(&h30, sample + 3);
                continue;
            }
        }
        FX_UNROLL
        for (int i = 0; i < 3; i++)
            sample[3 + i] = -sample[i];
    }
}

/* |a - b|^2 of two Q1.15 unit vectors in Q2.30, saturated for a difference
 * of more than 2^14 per component (far beyond any closeness bound). */
static uint32_t dist2_15(const int32_t *a, const int32_t *b)
{
    uint32_t s = 0;
    FX_UNROLL
    for (int i = 0; i < 3; i++) {
        int32_t d = a[i] - b[i];
        if (d > (1 << 14) || d < -(1 << 14))
            return U32_MAX;
        s += (uint32_t)(d * d);
    }
    return s;
}

/* The bounds on the unit vectors to a light (Q2.30 squared distance: the
 * diffuse term moves by the direction's error; runs theta^2 <= 2.7e-3,
 * triangles |d|^2 <= 4e-6 at each check point, as for the half vectors
 * above) and on the attenuation (Q0.15: a run's ends within 1/128 of each
 * other, a triangle's check points within 2e-3). */
static const uint32_t span_l_close30[2] = {2900000u, 4295u};
static const int32_t span_att_close[2] = {256, 66};

int fx_shade_samples_close(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat,
                           const int32_t *a, const int32_t *b, int how)
{
    for (int li = 0; li < frame->nlights; li++, a += FX_SHADE_SAMPLE_N, b += FX_SHADE_SAMPLE_N) {
        int32_t da = a[6] - b[6];
        if (dist2_15(a, b) > span_l_close30[how])
            return 0;
        if ((mat->specular[li].r | mat->specular[li].g | mat->specular[li].b) &&
            dist2_15(a + 3, b + 3) > mat->h_close30[how])
            return 0;
        if (da > span_att_close[how] || da < -span_att_close[how])
            return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------------ */
/* Per point.                                                                */

/* k * a in Q16.16, rounded, for k in [0, 2^16] and a in [0, 2^16):
 * k a + 2^15 <= 2^16 (2^16 - 1) + 2^15 < 2^32. One MULS. */
static inline uint32_t term_mul(uint32_t k, uint32_t a)
{
    return (k * a + (1u << 15)) >> 16;
}

/* i * rho * a in Q16.16 for i, rho in [0, 2^16] and any a: two floors
 * (<= 2 LSB), capped at 2^17 (a term of 2 or more saturates the channel
 * anyway, and 16 such terms cannot overflow the sum). */
static inline uint32_t term_mul2(q16_16_t i, q16_16_t rho, uint32_t a)
{
    uint32_t t = umul16(umul16(a, (uint32_t)i), (uint32_t)rho);
    return t > (1u << 17) ? 1u << 17 : t;
}

/* X (Q2.30, >= 0) * F -> Q16.16: umul16(X, fm) 2^(16 - fs) / 2^14. */
static inline uint32_t scale_f(uint32_t x, uint32_t fm, int fs)
{
    return shift_round_sat(umul16(x, fm), fs - 2);
}

/* The model's sum. acc gets the ambient term and every light's terms,
 * light li's scaled by lit[li] / 2^16 when lit is given; the lights whose
 * bit is set in `split` go to parts[j] instead (j counting those lights in
 * order, unscaled, unclamped). */
static void shade_sum(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat, fx_vec3_t p,
                      fx_vec3_t n, const uint32_t *lit, unsigned split, unsigned lights, uint32_t acc[3],
                      uint32_t parts[][3])
{
    shade_v3_t m, v, nn;
    int32_t m15[3];
    int spec = FX_ENABLE_SPECULAR && mat->has_specular; /* 0: the specular code is compiled out */
    int phong = frame->specular_model == FX_SPECULAR_PHONG;
    int m_fine = 0, v_fine = 0;
    int npart = 0;

    for (int li = 0; li < frame->nlights; li++)
        if (split >> li & 1u) {
            parts[npart][0] = parts[npart][1] = parts[npart][2] = 0;
            npart++;
        }
    acc[0] = (uint32_t)mat->ambient.r;
    acc[1] = (uint32_t)mat->ambient.g;
    acc[2] = (uint32_t)mat->ambient.b;
    nn.c[0] = n.x;
    nn.c[1] = n.y;
    nn.c[2] = n.z;
    if (frame->nlights == 0 || !shade_unit(&nn, &m, NULL))
        goto done;
    if (spec) {
        shade_v3_t e;
        (void)shade_sub(frame->eye, p, &e);
        if (!shade_unit(&e, &v, NULL)) {
            spec = 0; /* eye at p: no view direction */
        } else if (!phong) {
            /* h = norm(s + v): a length error e of s or v turns h by up to
             * e tan(angle(s, v) / 2), unbounded at grazing mirror angles */
            refine_unit(&v);
            v_fine = 1;
        } else {
            /* r = 2 (s.m) m - s: a length error e of m turns r by ~4 e (s.m) */
            refine_unit(&m);
            m_fine = 1;
        }
    }
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        m15[i] = q30_to_q15(m.c[i]);

    for (int li = 0, part = -1; li < frame->nlights; li++) {
        const fx_shade_light_t *L = &frame->lights[li];
        uint32_t t[3], *dst = acc;
        if (split >> li & 1u)
            dst = parts[++part];
        const fx_rgb_t *kd = &mat->diffuse[li], *ks = &mat->specular[li];
        shade_v3_t s;
        shade_len_t sl;
        int ed = 0, f_one = 1, fs = 16, fine = 0;
        int s_fine = L->type == FX_LIGHT_DIRECTIONAL; /* dir30 is refined */
        uint32_t fm = 1u << 16, spec30 = 0, a16, b16;
        int32_t sm;
        int lspec = spec && (ks->r | ks->g | ks->b);

        if (!L->active || !(kd->r | kd->g | kd->b | lspec) || !(lights >> li & 1u))
            continue;
        if (L->type == FX_LIGHT_DIRECTIONAL) {
            s.c[0] = L->dir30[0];
            s.c[1] = L->dir30[1];
            s.c[2] = L->dir30[2];
        } else {
            shade_v3_t a;
            int e = shade_sub(L->pos, p, &a);
            if (!shade_unit(&a, &s, &sl))
                continue; /* p at the light */
            ed = sl.e + e - 16; /* d = qn^(1/2) 2^ed, Q16.16 raw -> real */
        }

        /* s.m: Q2.15 dot (3 MULS); Q2.30 (9 MULS) where its sign is in doubt,
         * since it decides whether the specular term exists, and for Phong's r */
        if (lspec && phong) {
            sm = dot30(&s, &m);
        } else {
            int32_t s15[3];
            FX_UNROLL
            for (int i = 0; i < 3; i++)
                s15[i] = q30_to_q15(s.c[i]);
            sm = dot15(s15, m15);
            if (sm < DOT15_ERR && sm > -DOT15_ERR)
                sm = dot30(&s, &m);
        }
        if (sm <= 0)
            continue; /* no diffuse, and no specular where s.m <= 0 */

        if (L->attenuate) {
            shade_atten(L, &sl, ed, &fm, &fs);
            f_one = 0;
            /* An attenuation factor >= 2 (fm in [2^15, 2^16], fs <= 14) amplifies
             * every absolute error after it: the 2^-13.5 lengths, the 15-bit u.
             * Refine the vectors (2^-25.5) and take u to 2^-27 ("fine", rare). */
            if (fs <= 14) {
                fine = 1;
                if (!m_fine) {
                    refine_unit(&m);
                    m_fine = 1;
                }
                if (spec && !v_fine) {
                    refine_unit(&v);
                    v_fine = 1;
                }
                if (!s_fine) {
                    refine_unit(&s);
                    s_fine = 1;
                }
                sm = dot30(&s, &m);
                if (sm <= 0)
                    continue;
            }
        }

        if (FX_ENABLE_SPOT && L->type == FX_LIGHT_SPOT) {
            /* x = (-s).dir, 1 - x = |s + dir|^2 / 2 */
            int32_t w[3];
            uint32_t u, sp;
            shade_v3_t spot_dir;
            int z;
            /* three stores: the copy in the loop was a memcpy call on Cortex-M0 -Os */
            spot_dir.c[0] = L->dir30[0];
            spot_dir.c[1] = L->dir30[1];
            spot_dir.c[2] = L->dir30[2];
            FX_UNROLL
            for (int i = 0; i < 3; i++)
                w[i] = asr(s.c[i], 1) + asr(L->dir30[i], 1);
            u = fine ? half_sq29_fine(w) : half_sq29(w);
            if ((u > L->u_cut ? u - L->u_cut : L->u_cut - u) <= (L->u_cut >> 11) + 64u) {
                /* within twice the error of u (relative 2^-13.5 from |s|, 2^-14
                 * rounding) of the edge: decide with x = (-s).dir to ~2^-27 (rare) */
                shade_v3_t sr = s;
                int32_t x;
                if (!s_fine)
                    refine_unit(&sr);
                x = -dot30(&sr, &spot_dir);
                if (x < L->cos_cutoff || x <= 0)
                    continue;
            } else if (u > L->u_cut) {
                continue; /* outside the cone */
            }
            sp = pow1m(u, L->exponent, L->exp_m, L->exp_sh);
            if (sp == 0)
                continue;
            /* spot = sp 2^-30 = (sp << z >> 16) 2^-(14 + z), mantissa in [2^15, 2^16) */
            z = fx_clz32(sp);
            sp = (sp << z) >> 16;
            if (f_one) {
                fm = sp;
                fs = 14 + z;
            } else {
                fm = umul16(fm, sp); /* [2^14, 2^16) */
                fs = fs + 14 + z - 16;
            }
            f_one = 0;
        }

        if (lspec) {
            int32_t w[3];
            uint32_t u = U32_MAX;
            if (phong) {
                /* r - v = 2 (s.m) m - s - v, in Q2.29: (s.m) m_i - (s_i + v_i) / 2 */
                FX_UNROLL
                for (int i = 0; i < 3; i++)
                    w[i] = mul30(sm, m.c[i]) - (asr(s.c[i], 1) + asr(v.c[i], 1));
                u = fine ? half_sq29_fine(w) : half_sq29(w);
            } else {
                shade_v3_t g, h;
                if (!s_fine) {
                    refine_unit(&s);
                    s_fine = 1;
                }
                FX_UNROLL
                for (int i = 0; i < 3; i++)
                    g.c[i] = asr(s.c[i], 1) + asr(v.c[i], 1);
                if (shade_unit(&g, &h, NULL)) {
                    if (fine)
                        refine_unit(&h);
                    FX_UNROLL
                    for (int i = 0; i < 3; i++)
                        w[i] = asr(h.c[i], 1) - asr(m.c[i], 1);
                    u = fine ? half_sq29_fine(w) : half_sq29(w);
                }
            }
            spec30 = pow1m(u, mat->shininess, mat->shin_m, mat->shin_sh);
        }

        if (f_one) {
            a16 = ((uint32_t)sm + (1u << 13)) >> 14;
            b16 = (spec30 + (1u << 13)) >> 14;
        } else {
            a16 = scale_f((uint32_t)sm, fm, fs);
            b16 = scale_f(spec30, fm, fs);
        }
        if (a16 < (1u << 16) && b16 < (1u << 16)) {
            /* the rounding of I * rho (2^-17) times a term below 1 */
            t[0] = term_mul((uint32_t)kd->r, a16) + term_mul((uint32_t)ks->r, b16);
            t[1] = term_mul((uint32_t)kd->g, a16) + term_mul((uint32_t)ks->g, b16);
            t[2] = term_mul((uint32_t)kd->b, a16) + term_mul((uint32_t)ks->b, b16);
        } else {
            /* F (s.m) or F spec above 1 (F up to 2^16) would amplify the
             * rounding of I * rho: multiply by I and rho separately */
            t[0] = term_mul2(L->id.r, mat->rho_d.r, a16) + term_mul2(L->is.r, mat->rho_s.r, b16);
            t[1] = term_mul2(L->id.g, mat->rho_d.g, a16) + term_mul2(L->is.g, mat->rho_s.g, b16);
            t[2] = term_mul2(L->id.b, mat->rho_d.b, a16) + term_mul2(L->is.b, mat->rho_s.b, b16);
        }
        if (lit && dst == acc && lit[li] < (1u << 16)) {
            /* a term < 2^18 times a fraction <= 2^16 */
            FX_UNROLL
            for (int i = 0; i < 3; i++)
                t[i] = (uint32_t)((fx_umul64(t[i], lit[li]) + (1u << 15)) >> 16);
        }
        dst[0] += t[0];
        dst[1] += t[1];
        dst[2] += t[2];
    }
done:;
}

fx_rgb_t fx_shade_point_in(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat, fx_vec3_t p,
                           fx_vec3_t n, const uint32_t *lit, unsigned lights)
{
    uint32_t acc[3];
    fx_rgb_t out;

    shade_sum(frame, mat, p, n, lit, 0, lights, acc, NULL);
    /* ambient <= 2^16 plus <= 8 lights of two terms <= 2^17 each: < 2^21 */
    out.r = acc[0] > (uint32_t)Q16_ONE ? Q16_ONE : (q16_16_t)acc[0];
    out.g = acc[1] > (uint32_t)Q16_ONE ? Q16_ONE : (q16_16_t)acc[1];
    out.b = acc[2] > (uint32_t)Q16_ONE ? Q16_ONE : (q16_16_t)acc[2];
    return out;
}

fx_rgb_t fx_shade_point_lit(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat, fx_vec3_t p,
                            fx_vec3_t n, const uint32_t *lit)
{
    return fx_shade_point_in(frame, mat, p, n, lit, FX_SHADE_ALL_LIGHTS);
}

fx_rgb_t fx_shade_point(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat, fx_vec3_t p,
                        fx_vec3_t n)
{
    return fx_shade_point_in(frame, mat, p, n, NULL, FX_SHADE_ALL_LIGHTS);
}

void fx_shade_point_parts_in(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat, fx_vec3_t p,
                             fx_vec3_t n, unsigned split, unsigned lights, uint32_t rest[3],
                             uint32_t parts[][3])
{
    shade_sum(frame, mat, p, n, NULL, split, lights, rest, parts);
}

void fx_shade_point_parts(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat, fx_vec3_t p,
                          fx_vec3_t n, unsigned split, uint32_t rest[3], uint32_t parts[][3])
{
    shade_sum(frame, mat, p, n, NULL, split, FX_SHADE_ALL_LIGHTS, rest, parts);
}

/* Which lights can reach a ball: see fixel/shade.h. All in Q16.16 raw
 * world units, the centre and each light tested within 2^29 (the world's
 * FX_WORLD_MAX = 2^13) in each coordinate: |w| < 2^30, so the dot products
 * of w with w and with a Q2.30 unit vector stay below 2^62. t and the
 * radial distance q are rounded toward the cone (q down, t up),
 * sin(cutoff) up or down as the sign of t needs, so the test errs only
 * toward keeping the light. */
#if FX_ENABLE_SPOT
static int in_world(int64_t x, int64_t y, int64_t z)
{
    const int64_t lim = (int64_t)1 << 29;
    return x <= lim && x >= -lim && y <= lim && y >= -lim && z <= lim && z >= -lim;
}
#endif

unsigned fx_shade_lights_reaching(const fx_shade_frame_t *frame, const int64_t centre[3], int64_t radius)
{
    unsigned out = FX_SHADE_ALL_LIGHTS;
#if FX_ENABLE_SPOT
    if (radius < 0 || radius >= ((int64_t)1 << 30) || !in_world(centre[0], centre[1], centre[2]))
        return out; /* outside the precondition: every light kept */
    for (int li = 0; li < frame->nlights; li++) {
        const fx_shade_light_t *L = &frame->lights[li];
        const int64_t cos30 = L->cos_cutoff;
        int64_t w[3], t, d2, q2, sin_lo, sin_hi, dist, q, d;

        /* a cutoff of 90 degrees or more, or an attenuation that can pass
         * 1 (the evaluator then refines the vectors the other lights share:
         * skipping the light would change their bits) */
        if (L->type != FX_LIGHT_SPOT || !L->active || cos30 <= 0 || (L->attenuate && L->kc < Q16_ONE))
            continue;
        if (!in_world(L->pos.x, L->pos.y, L->pos.z))
            continue; /* |w| could pass 2^30: kept */
        w[0] = centre[0] - L->pos.x;
        w[1] = centre[1] - L->pos.y;
        w[2] = centre[2] - L->pos.z;
        /* 32 x 32-bit products (fx_smul64, fx_umul64; no 64 x 64 library
         * product): |w_i| < 2^30, so |w| < 2^30.8 and |t|, q and d stay
         * below 2^31; cos30 and sin are at most 2^30 + 1 */
        t = fx_asr64(fx_smul64((int32_t)w[0], L->dir30[0]) + fx_smul64((int32_t)w[1], L->dir30[1]) +
                         fx_smul64((int32_t)w[2], L->dir30[2]),
                     30) +
            1; /* >= t */
        d2 = fx_smul64((int32_t)w[0], (int32_t)w[0]) + fx_smul64((int32_t)w[1], (int32_t)w[1]) +
             fx_smul64((int32_t)w[2], (int32_t)w[2]);
        {
            const uint32_t ta = (uint32_t)(t < 0 ? -t : t) + 1u;
            q2 = d2 - (int64_t)fx_umul64(ta, ta);
        }
        q = q2 > 0 ? (int64_t)fx_isqrt64((uint64_t)q2) : 0;              /* <= q */
        d = (int64_t)fx_isqrt64((uint64_t)d2);
        sin_lo = (int64_t)fx_isqrt64(
            (uint64_t)(((int64_t)1 << 60) - fx_smul64(L->cos_cutoff, L->cos_cutoff)));
        sin_hi = sin_lo + 1;
        /* distance of the centre from the cone, a lower bound: q cos - t sin */
        dist = fx_asr64(fx_smul64((int32_t)q, L->cos_cutoff) -
                            fx_smul64((int32_t)t, (int32_t)(t > 0 ? sin_hi : sin_lo)),
                        30) -
               1;
        /* margin: 1/64 of a world unit and 1/1024 of the distance, far above
         * the evaluator's own decision (x to ~2^-27) and the positions'
         * rounding inside the box */
        if (dist > radius + 1024 + (d >> 10))
            out &= ~(1u << li);
    }
#else
    (void)frame;
    (void)centre;
    (void)radius;
#endif
    return out;
}
