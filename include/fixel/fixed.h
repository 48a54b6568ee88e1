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

/* floor(v / 2^s), s in 0..31. */
static inline int32_t fx_asr32(int32_t v, unsigned s)
{
    return v >= 0 ? (int32_t)((uint32_t)v >> s) : (int32_t)~(~(uint32_t)v >> s);
}

/* floor(v / 2^s), s in 0..63. */
static inline int64_t fx_asr64(int64_t v, unsigned s)
{
    return v >= 0 ? (int64_t)((uint64_t)v >> s) : (int64_t)~(~(uint64_t)v >> s);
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

/* a * b in Q16.16, rounded half up, saturated to the int32 range.
 * Error: <= 0.5 LSB (exact rounding of the true product) unless saturated. */
static inline q16_16_t fx_mul(q16_16_t a, q16_16_t b)
{
    return fx_sat32(fx_rshift_round64((int64_t)a * b, 16));
}

/* Convert between formats. */
static inline q16_16_t fx_from_int(int32_t n) { return fx_sat32((int64_t)n * 65536); }
/* round(x) half up, as an integer. */
static inline int32_t fx_round_int(q16_16_t x) { return (int32_t)fx_rshift_round64(x, 16); }

/* Count of leading zero bits of x; 32 for x == 0. */
int fx_clz32(uint32_t x);
int fx_clz64(uint64_t x);

/* a / b in Q16.16, rounded to nearest (ties away from zero), saturated.
 * b == 0 returns the saturated value with a's sign (0 for a == 0).
 * Error: <= 0.5 LSB unless saturated. Uses one 64-bit division. */
q16_16_t fx_div(q16_16_t a, q16_16_t b);

/* floor(sqrt(x)), exact over the whole range. */
uint32_t fx_isqrt32(uint32_t x);
uint32_t fx_isqrt64(uint64_t x);

/* sqrt(x) in Q16.16 for x >= 0 (negative x returns 0): floor of the exact
 * root, error < 1 LSB. */
q16_16_t fx_sqrt(q16_16_t x);

/* Normalised reciprocal, no divide instruction (table + Newton):
 * m in [2^31, 2^32) -> r ~ 2^63 / m, clamped to <= 2^32 - 1.
 * Error: |r - 2^63/m| <= 2 (stated and checked in the test). */
uint32_t fx_recip_norm(uint32_t m);

/* Normalised reciprocal square root, no divide (table + Newton):
 * m in [2^30, 2^32) -> r ~ 2^47 / sqrt(m), clamped to <= 2^32 - 1.
 * Error: |r - 2^47/sqrt(m)| <= 4. */
uint32_t fx_rsqrt_norm(uint32_t m);

/* 1/x in Q16.16 for x != 0, saturated (x == 0 gives Q16_MAX).
 * Error: <= 1 LSB + 2^-31 relative. Built on fx_recip_norm, no divide. */
q16_16_t fx_recip(q16_16_t x);

/* 1/sqrt(x) in Q16.16 for x > 0 (x <= 0 gives Q16_MAX).
 * Error: <= 1 LSB + 2^-30 relative. Built on fx_rsqrt_norm, no divide. */
q16_16_t fx_rsqrt(q16_16_t x);

/* sin and cos of an angle in degrees (Q16.16, any value), result in Q2.30.
 * Error: <= 4 LSB of Q2.30 (~4e-9). */
q2_30_t fx_sin_deg(q16_16_t deg);
q2_30_t fx_cos_deg(q16_16_t deg);
/* Both at once (one reduction); results identical to fx_sin_deg/fx_cos_deg. */
void fx_sincos_deg(q16_16_t deg, q2_30_t *sin_out, q2_30_t *cos_out);
/* sin and cos of deg/2 degrees, the half angle taken exactly (e.g.
 * cot(fov/2) for a perspective). Same error bound. */
void fx_sincos_half_deg(q16_16_t deg, q2_30_t *sin_out, q2_30_t *cos_out);

/* x^a for x in [0, 1] as Q16 (0..65536) and exponent a >= 0 in Q16.16,
 * result in Q16 (0..65536). Used by the specular term; a is typically
 * 1..1024. Error: <= 2 LSB of Q16 over the whole range of x and a in 0..1024. */
uint32_t fx_pow_unit(uint32_t x_q16, q16_16_t a);

#endif /* FIXEL_FIXED_H */
