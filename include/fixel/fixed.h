/*
 * fixel fixed-point arithmetic: the one module that owns the fixed-point
 * types and the multiply, divide, shift and rounding helpers.
 *
 * CONVENTIONS
 *   qI_F_t   a signed two's-complement value with F fractional bits
 *            (I integer bits including the sign): value = raw / 2^F.
 *   uqI_F_t  the unsigned counterpart.
 *   Rounding is stated per helper; "half up" means floor(x + 1/2).
 *   Right shifts of negative values go through fx_asr32/fx_asr64 only
 *   (a plain >> on a negative value is implementation-defined in C).
 *   Nothing here uses floating point; error bounds in the comments are
 *   checked against double in tests/test_fixed.c over the whole input range.
 *
 * RANGES these formats give a scene (README "Ranges"; enforced by
 * fx_scene_validate and the parser, fixel/scene.h, src/scene.c):
 *   Q16.16 values |x| < 32768, step 2^-16. World coordinates (eye, target,
 *   light positions, every transformed vertex) |x| <= 8192, so any two world
 *   points are < 28378 < 2^15 apart (view coordinates, light vectors and
 *   distances fit Q16.16). Projection cot(fov/2) max(1, H/W) < 32767; the
 *   view-projection's translation and every object's clip coordinates
 *   below 32000. Depth q = near / w down to 2^-16: far <= 65536 near; two
 *   surfaces at depth w are ordered when more than w^2 / (near 2^16) apart.
 *   Vertices snap to 2^-FX_SUBPIXEL_BITS pixel; images up to 2048 x 2048;
 *   attenuation coefficients 0..32767, kept as mantissa and exponent.
 */
#ifndef FIXEL_FIXED_H
#define FIXEL_FIXED_H

#include <stdint.h>
#include "fixel/config.h"

typedef int32_t q16_16_t;   /* geometry, scene values, intensities: 1.0 = 65536 */
typedef int32_t q2_30_t;    /* unit quantities at high precision: 1.0 = 2^30 */
typedef uint32_t uq16_16_t;
typedef int16_t q2_14_t;    /* unit vector components in shading: 1.0 = 16384 */

#define Q16_SHIFT 16
#define Q16_ONE ((q16_16_t)1 << 16)
#define Q16_HALF ((q16_16_t)1 << 15)
#define Q30_ONE ((q2_30_t)1 << 30)
#define Q14_ONE ((q2_14_t)(1 << 14))
#define Q16_MAX INT32_MAX
#define Q16_MIN INT32_MIN

/* Integer constant in Q16.16 (compile-time). */
#define Q16_INT(n) ((q16_16_t)((n) * 65536))

/* floor(v / 2^s), s in 0..31. GCC and Clang define >> of a negative value
 * as an arithmetic shift (sign extension), which is floor; elsewhere a
 * branch-free form: bias into the unsigned range, shift, unbias (exact since
 * 2^31 is a multiple of 2^s). tests/test_fixed.c checks both agree. */
static inline int32_t fx_asr32_portable(int32_t v, unsigned s)
{
    if (s == 0)
        return v;
    return (int32_t)(((uint32_t)v + 0x80000000u) >> s) - (int32_t)(0x80000000u >> s);
}

/* floor(v / 2^s), s in 0..63. */
static inline int64_t fx_asr64_portable(int64_t v, unsigned s)
{
    if (s == 0)
        return v;
    return (int64_t)(((uint64_t)v + ((uint64_t)1 << 63)) >> s) - (int64_t)(((uint64_t)1 << 63) >> s);
}

#if defined(__GNUC__)
static inline int32_t fx_asr32(int32_t v, unsigned s) { return v >> s; }
static inline int64_t fx_asr64(int64_t v, unsigned s) { return v >> s; }
#else
static inline int32_t fx_asr32(int32_t v, unsigned s) { return fx_asr32_portable(v, s); }
static inline int64_t fx_asr64(int64_t v, unsigned s) { return fx_asr64_portable(v, s); }
#endif

/* uint32 -> int32, the two's complement reinterpretation without relying
 * on the implementation-defined conversion (compiles to nothing). */
static inline int32_t fx_s32(uint32_t v)
{
    return v <= (uint32_t)INT32_MAX ? (int32_t)v : (int32_t)(v - 0x80000000u) - INT32_MAX - 1;
}

/* Clamp a 64-bit value into int32. */
static inline int32_t fx_sat32(int64_t v)
{
    return v > INT32_MAX ? INT32_MAX : v < INT32_MIN ? INT32_MIN : (int32_t)v;
}

/* round(v / 2^s) half up, s in 1..62, exact for |v| < 2^62. */
static inline int64_t fx_rshift_round64(int64_t v, unsigned s)
{
    return fx_asr64(v + ((int64_t)1 << (s - 1)), s);
}

/* Unroll a short loop of a constant count (GCC and Clang). */
#if defined(__GNUC__)
#define FX_PRAGMA(x) _Pragma(#x)
#define FX_UNROLL FX_PRAGMA(GCC unroll 16)
#else
#define FX_UNROLL
#endif

/* Keep a function out of line: for cold helpers that -Os would otherwise
 * inline at several call sites (code size on Cortex-M0). */
#if defined(__GNUC__)
#define FX_OUTLINE __attribute__((noinline))
#else
#define FX_OUTLINE
#endif

/* 1 on targets without a 32 x 32 -> 64 product (a 64-bit product is a
 * library call there) and, ARMv6-M, without a divide instruction: the
 * arithmetic paths chosen for them (32-bit products where the ranges allow,
 * no division). Only those; the hand-written Thumb-1 loops are
 * FX_THUMB1_ASM. On by default on ARMv8-M Baseline (Cortex-M23) too, which
 * has a divide instruction but no 64-bit product (those paths are exact
 * there; only compiled, not run, by the tests). A host build may set
 * -DFX_ARMV6M=1 to run the Cortex-M0 arithmetic under its sanitizers
 * (make test does: tests/run.sh, armv6m); the images are the same either
 * way. */
#if defined(__ARM_ARCH_6M__) || defined(__ARM_ARCH_8M_BASE__)
#define FX_THUMB1 1
#else
#define FX_THUMB1 0
#endif
#ifndef FX_ARMV6M
#define FX_ARMV6M FX_THUMB1
#endif
#if FX_ARMV6M != 0 && FX_ARMV6M != 1
#error "FX_ARMV6M must be 0 or 1 (1: the Cortex-M0 arithmetic paths)"
#endif
/* the Thumb-1 assembly loops (ARMv6-M, where FX_ARMV6M is on) */
#define FX_THUMB1_ASM (FX_THUMB1 && FX_ARMV6M)

/* a * b exactly (int32 x int32 -> int64). ARMv6-M (Cortex-M0, M0+, M1)
 * has no 32 x 32 -> 64 multiply: the compiler calls its 64 x 64 library
 * product there (~50 instructions); fx_smul64 is instead an out-of-line
 * routine of 20 from four 16 x 16 products (src/fixed.c). */
#if defined(__ARM_ARCH_6M__)
int64_t fx_smul64(int32_t a, int32_t b);
uint64_t fx_umul64(uint32_t a, uint32_t b); /* the same unsigned */
#else
static inline int64_t fx_smul64(int32_t a, int32_t b) { return (int64_t)a * b; }
static inline uint64_t fx_umul64(uint32_t a, uint32_t b) { return (uint64_t)a * b; }
#endif

/* floor(n / 3) for every uint32 n without a division (shifts, adds and
 * one correction; exact, checked exhaustively): ARMv6-M has no divide
 * instruction, its library call costs ~40 instructions. */
static inline uint32_t fx_udiv3(uint32_t n)
{
    uint32_t q = (n >> 2) + (n >> 4);
    q += q >> 4;
    q += q >> 8;
    q += q >> 16;
    return q + ((n - q * 3u) * 11u >> 5); /* the remainder estimate is below 32 */
}

/* x for x >= 0, -x - 1 for x < 0: below 2^k exactly when x is in
 * [-2^k, 2^k) (an OR of several tests them all at once). */
static inline uint32_t fx_mag32(int32_t x) { return (uint32_t)(x ^ fx_asr32(x, 31)); }

/* a b - c d exactly. On ARMv6-M from 32-bit products when every factor
 * is in [-2^15, 2^15) (each product at most 2^30 in magnitude, the
 * difference below 2^31), else from two fx_smul64. */
static inline int64_t fx_cross64(int32_t a, int32_t b, int32_t c, int32_t d)
{
#if FX_ARMV6M
    if ((fx_mag32(a) | fx_mag32(b) | fx_mag32(c) | fx_mag32(d)) < 32768u)
        return a * b - c * d;
#endif
    return fx_smul64(a, b) - fx_smul64(c, d);
}

/* c * x mod 2^64 for an int32 x (wrapping arithmetic, as the planes and
 * quadratics step): on ARMv6-M from one fx_umul64 and a 32-bit product
 * (c's low and high words times |x|), elsewhere the compiler's product. */
static inline uint64_t fx_mul64_32(uint64_t c, int32_t x)
{
#if FX_ARMV6M
    const uint32_t ax = x < 0 ? 0u - (uint32_t)x : (uint32_t)x;
    const uint64_t p = fx_umul64((uint32_t)c, ax) + ((uint64_t)((uint32_t)(c >> 32) * ax) << 32);
    return x < 0 ? 0u - p : p;
#else
    return c * (uint64_t)(int64_t)x;
#endif
}

/* a * b exactly for an int32 a and a uint32 b (|a b| < 2^63): on ARMv6-M
 * one fx_umul64 of |a| and b. */
static inline int64_t fx_smul64_u(int32_t a, uint32_t b)
{
#if FX_ARMV6M
    const uint32_t ua = a < 0 ? 0u - (uint32_t)a : (uint32_t)a;
    const uint64_t p = fx_umul64(ua, b);
    return a < 0 ? -(int64_t)p : (int64_t)p;
#else
    return (int64_t)a * (int64_t)b;
#endif
}

/* a * b for an int64 a and an int32 b whose product fits int64: on ARMv6-M
 * from fx_mul64_32 (one fx_umul64 and a 32-bit product) instead of the
 * library's 64 x 64 product. */
static inline int64_t fx_mul64x32(int64_t a, int32_t b)
{
#if FX_ARMV6M
    return (int64_t)fx_mul64_32((uint64_t)a, b);
#else
    return a * (int64_t)b;
#endif
}

/* a * b exactly from two 32-bit products, for a with its low S bits split
 * off (a = ah 2^S + al, 0 <= al < 2^S) where both partial products fit
 * int32: |ah b| < 2^31 and (2^S - 1) |b| < 2^31, e.g. S = 15 for
 * |a| < 2^29 and |b| <= 2^16 (fx_quad_coeffs), S = 16 for any int32 a and
 * |b| <= 2^15 (both checked by test_fixed). On ARMv6-M ~12 inline
 * instructions against fx_smul64's call of ~25; elsewhere the compiler's
 * product (the same value). */
static inline int64_t fx_smul64_split(int32_t a, int32_t b, unsigned S)
{
#if FX_ARMV6M && defined(__OPTIMIZE_SIZE__)
    (void)S; /* -Os: the call (code size first; 276 bytes in the full configuration) */
    return fx_smul64(a, b);
#elif FX_ARMV6M
    const int32_t ah = fx_asr32(a, S), al = (int32_t)((uint32_t)a & ((1u << S) - 1u));
    return (int64_t)((uint64_t)(int64_t)(ah * b) << S) + (int64_t)(al * b);
#else
    (void)S;
    return (int64_t)a * b;
#endif
}

/* a * b exactly for |a| < 2^44 and |b| <= 2^16, from three 32-bit
 * products of b with a's 15-bit pieces (a = a2 2^30 + a1 2^15 + a0, 0 <=
 * a0, a1 < 2^15, |a2| <= 2^14: each partial product below 2^31). On
 * ARMv6-M inline instead of fx_mul64x32's fx_umul64 call; elsewhere the
 * compiler's product (the same value). */
static inline int64_t fx_smul44x16(int64_t a, int32_t b)
{
#if FX_ARMV6M && defined(__OPTIMIZE_SIZE__)
    return fx_mul64x32(a, b); /* -Os: fx_smul64_split's reason */
#elif FX_ARMV6M
    const int32_t lo = (int32_t)(uint32_t)a, a2 = (int32_t)fx_asr64(a, 30);
    const int32_t a1 = (int32_t)(((uint32_t)lo >> 15) & 0x7FFFu), a0 = (int32_t)((uint32_t)lo & 0x7FFFu);
    return (int64_t)((uint64_t)(int64_t)(a2 * b) << 30) + (int64_t)((uint64_t)(int64_t)(a1 * b) << 15) +
           (int64_t)(a0 * b);
#else
    return a * b;
#endif
}

/* a * b in Q16.16, rounded half up, saturated to the int32 range.
 * Error: <= 0.5 LSB (exact rounding of the true product) unless saturated. */
static inline q16_16_t fx_mul(q16_16_t a, q16_16_t b)
{
    return fx_sat32(fx_rshift_round64(fx_smul64(a, b), 16));
}

/* Convert between formats. */
static inline q16_16_t fx_from_int(int32_t n) { return fx_sat32((int64_t)n * 65536); }
/* round(x) half up, as an integer. */
static inline int32_t fx_round_int(q16_16_t x) { return (int32_t)fx_rshift_round64(x, 16); }

/* Count of leading zero bits of x; 32 for x == 0. */
/* Inline: on Cortex-M0 (no CLZ instruction) a 5-step binary search,
 * three halving steps and a nibble table; FX_CLZ_PORTABLE forces it;
 * tests/fw/arith.c checks it on Cortex-M0 under QEMU. */
extern const uint8_t fx_clz_nib[16];
static inline int fx_clz32(uint32_t x)
{
#if defined(__GNUC__) && !defined(FX_CLZ_PORTABLE) &&                          \
    (defined(__ARM_FEATURE_CLZ) || defined(__x86_64__) || defined(__i386__) || \
     defined(__aarch64__))
    return x ? __builtin_clz(x) : 32;
#else
    int n = 0;
    if (x == 0)
        return 32;
    if (x >> 16 == 0) {
        n += 16;
        x <<= 16;
    }
    if (x >> 24 == 0) {
        n += 8;
        x <<= 8;
    }
    if (x >> 28 == 0) {
        n += 4;
        x <<= 4;
    }
    return n + fx_clz_nib[x >> 28];
#endif
}
int fx_clz64(uint64_t x);

/* a / b in Q16.16, rounded to nearest (ties away from zero), saturated.
 * b == 0 returns the saturated value with a's sign (0 for a == 0).
 * Error: <= 0.5 LSB unless saturated. Uses one 64-bit division. */
q16_16_t fx_div(q16_16_t a, q16_16_t b);

/* floor(n / d) for d > 0, and the remainder n - d floor(n / d) in [0, d)
 * in *rem (unless NULL). One 32-bit division when n and d fit in 32 bits
 * (the remainder from a product: on Cortex-M0 a division is a library
 * call of ~40 instructions, a 64-bit one a loop of hundreds). On ARMv6-M
 * the 32-bit one is unsigned, of |n|: the library's signed 32-bit division
 * is 192 bytes more code than the unsigned one, which nothing else then
 * needs; elsewhere the signed one (fewer instructions around it). */
static inline int64_t fx_floor_divmod_inline(int64_t n, int64_t d, int64_t *rem)
{
    int64_t q, r;
    FX_ASSERT(d > 0);
    if (n >= INT32_MIN && n <= INT32_MAX && d <= INT32_MAX) {
#if FX_ARMV6M
        const uint32_t d32 = (uint32_t)d;
        const uint32_t m = n >= 0 ? (uint32_t)n : 0u - (uint32_t)n; /* |n| <= 2^31 */
        uint32_t q32 = m / d32, r32 = m - q32 * d32;
        if (n < 0 && r32) { /* inexact: round down */
            q32++;
            r32 = d32 - r32;
        }
        q = n < 0 ? -(int64_t)q32 : q32, r = r32;
#else
        const int32_t n32 = (int32_t)n, d32 = (int32_t)d;
        int32_t q32 = n32 / d32, r32 = n32 - q32 * d32; /* |q d| <= |n| */
        if (r32 < 0) { /* n < 0 and inexact: round down */
            q32--;
            r32 += d32;
        }
        q = q32, r = r32;
#endif
    } else {
        q = n / d, r = n % d;
        if (r < 0) {
            q--;
            r += d;
        }
    }
    if (rem)
        *rem = r;
    return q;
}
#if FX_ARMV6M && defined(__OPTIMIZE_SIZE__)
/* -Os on ARMv6-M: one out-of-line copy for the library (src/fixed.c)
 * instead of one per object file that calls it */
int64_t fx_floor_divmod(int64_t n, int64_t d, int64_t *rem);
#else
static inline int64_t fx_floor_divmod(int64_t n, int64_t d, int64_t *rem)
{
    return fx_floor_divmod_inline(n, d, rem);
}
#endif

/* floor(sqrt(x)), exact over the whole range. */
uint32_t fx_isqrt32(uint32_t x);
uint32_t fx_isqrt64(uint64_t x);

/* sqrt(x) in Q16.16 for x >= 0 (negative x returns 0): floor of the exact
 * root, error < 1 LSB. */
q16_16_t fx_sqrt(q16_16_t x);

/* Normalised reciprocal, no divide instruction (table + Newton):
 * m in [2^31, 2^32) -> r ~ 2^63 / m, clamped to <= 2^32 - 1.
 * Error: |r - min(2^63/m, 2^32 - 1)| < 0.6 (max 0.581 over all 2^31
 * inputs; < 1 against the unclamped 2^63/m). Method: 256 x 16-bit table,
 * then one order-4 correction from the exactly computed residual; no
 * division and no 64-bit arithmetic (7 MULS). m < 2^31 is a caller error
 * (FX_ASSERT; with asserts off the result is that of m | 2^31). */
uint32_t fx_recip_norm(uint32_t m);

/* floor(2^30 / d) for d in [2^14, 2^16), exact, without a divide
 * instruction: fx_recip_norm's table, one Newton step from the exact
 * residual and a correction from the remainder (~25 Cortex-M0 instructions
 * against ~100 for the library division). d outside the range is a caller
 * error (FX_ASSERT; with asserts off d is brought into it). */
uint32_t fx_udiv30(uint32_t d);

/* fx_recip_norm's table (src/fixed.c): fx_recip_tab[i] ~ 2^25 / (513 + 2 i) */
extern const uint16_t fx_recip_tab[256];

/* fx_udiv30's arithmetic inline, for callers whose d is in [2^14, 2^16) by
 * construction (the rasterizer's spans: P scaled into [2^29, 2^31)): no
 * call, no check (on Cortex-M0 the check and the call cost more than the
 * quotient's own instructions: peer sphere Phong -1.1 %). Outside the
 * range the quotient is wrong, the table read stays inside it, and the
 * corrections end (d > 0). */
static inline uint32_t fx_udiv30_in(uint32_t d)
{
    /* fx_recip_tab's y0 ~ 2^31 / dn for dn = d 2^c in [2^15, 2^16): q0 =
     * y0 2^(c-1) is within 2^-9 (relative) of 2^30 / d */
    const unsigned c = d < (1u << 15);
    const uint32_t y0 = fx_recip_tab[(((d << c) >> 7) - 256u) & 255u];
    uint32_t q = c ? y0 : y0 >> 1;
    /* one Newton step from the exact residual (|e| < 2^22: q d within
     * 2^-9 of 2^30; |e >> 7| q < 2^31) leaves q within 2 of the quotient */
    int32_t e = fx_s32((1u << 30) - q * d);
    q = (uint32_t)((int32_t)q + fx_asr32(fx_asr32(e, 7) * (int32_t)q, 23));
    /* then the exact floor from the remainder */
    e = fx_s32((1u << 30) - q * d);
    while (e < 0) {
        q--;
        e += (int32_t)d;
    }
    while (e >= (int32_t)d) {
        q++;
        e -= (int32_t)d;
    }
    return q;
}

/* Normalised reciprocal square root, no divide (table + Newton):
 * m in [2^30, 2^32) -> r ~ 2^47 / sqrt(m), clamped to <= 2^32 - 1.
 * Error: |r - min(2^47/sqrt(m), 2^32 - 1)| < 0.6 (max 0.562 over all
 * 3 * 2^30 inputs). Same method as fx_recip_norm (two-octave 256 x 16-bit
 * table, order-5 correction, 11 MULS, no 64-bit arithmetic). m < 2^30 is a
 * caller error (FX_ASSERT; with asserts off, the result of m | 2^30). */
uint32_t fx_rsqrt_norm(uint32_t m);

/* 1/x in Q16.16 for x != 0, saturated (x == 0 gives Q16_MAX).
 * Error: < 0.5 + 0.6 * 2^-k LSB with k = 31 - clz(|x|) (k >= 1 wherever
 * the result is not saturated): < 0.8 LSB everywhere (exhaustive max 0.667,
 * at |x| = 3), < 0.5 + 2^-16 LSB for |x| >= 1.0. Built on fx_recip_norm,
 * no divide. */
q16_16_t fx_recip(q16_16_t x);

/* 1/sqrt(x) in Q16.16 for x > 0 (x <= 0 gives Q16_MAX); never saturates.
 * Error: < 0.503 LSB (0.5 + 0.6 * 2^-8; exhaustive max 0.500001).
 * Built on fx_rsqrt_norm, no divide. */
q16_16_t fx_rsqrt(q16_16_t x);

/* sin and cos of an angle in degrees (Q16.16, any value), result in Q2.30.
 * Error: < 1 LSB of Q2.30 (exhaustive over all 2^32 inputs: max 0.944).
 * Exact at multiples of 90 degrees; sin(-x) = -sin(x), cos(-x) = cos(x)
 * exactly. Uses one 32-bit division (the reduction modulo 360). */
q2_30_t fx_sin_deg(q16_16_t deg);
q2_30_t fx_cos_deg(q16_16_t deg);
/* Both at once (one reduction); results identical to fx_sin_deg/fx_cos_deg. */
void fx_sincos_deg(q16_16_t deg, q2_30_t *sin_out, q2_30_t *cos_out);
/* sin and cos of deg/2 degrees, the half angle taken exactly (e.g.
 * cot(fov/2) for a perspective). Same error bound. */
void fx_sincos_half_deg(q16_16_t deg, q2_30_t *sin_out, q2_30_t *cos_out);

/* x^a for x in [0, 1] as Q16 (0..65536) and exponent a >= 0 in Q16.16,
 * result in Q16 (0..65536). Used by the specular term; a is typically
 * 1..1024. Error: <= 0.6 LSB of Q16 over the whole range of x and any
 * a >= 0 (measured max 0.549: all x for every a in 0..1024 in steps of
 * 1009 raw, every a in [0, 70000] raw, a > 1024 in steps of 1000003 raw).
 * x^1 = x exactly; a <= 0 gives 65536 (x^0 = 1, also 0^0); x >= 65536
 * gives 65536; x = 0 with a > 0 gives 0. 2^-(a log2 x) with 64-entry log
 * and exp tables; no division, two 32x32->64 products. */
uint32_t fx_pow_unit(uint32_t x_q16, q16_16_t a);

#endif /* FIXEL_FIXED_H */
