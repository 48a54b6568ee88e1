/*
 * Tests for src/fixed.c: every helper against an exact integer reference
 * or libm (double) over its whole input range, asserting the error bound
 * written in include/fixel/fixed.h.
 *
 * Sweeps are dense and structured (every table-relevant 16-bit prefix,
 * every boundary) plus fixed-seed random samples; FIXEL_TEST_EXHAUSTIVE=1
 * makes the loops over 32-bit domains exhaustive (minutes, not seconds).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fixel/fixed.h"
#include "harness.h"

/* ------------------------------------------------------------------ */
/* Test helpers                                                        */

static const double PI = 3.14159265358979323846;

/* xorshift64*, fixed seed per test */
static uint64_t rng_s;
static void rng_seed(uint64_t seed) { rng_s = seed ? seed : 0x9E3779B97F4A7C15ull; }
static uint64_t rng64(void)
{
    rng_s ^= rng_s >> 12;
    rng_s ^= rng_s << 25;
    rng_s ^= rng_s >> 27;
    return rng_s * 0x2545F4914F6CDD1Dull;
}
static uint32_t rng32(void) { return (uint32_t)(rng64() >> 32); }
/* random value with a random number of significant bits (all magnitudes) */
static uint32_t rng32_mag(void) { return rng32() >> (rng32() % 32); }

static int exhaustive(void)
{
    const char *e = getenv("FIXEL_TEST_EXHAUSTIVE");
    return e && *e && strcmp(e, "0") != 0;
}

/* Worst error tracker: one CHECK per sweep naming the worst input. */
typedef struct worst {
    double err;
    long long arg, arg2;
} worst_t;
static void worst_add(worst_t *w, double err, long long arg, long long arg2)
{
    if (err > w->err || (err != err)) { /* NaN counts as worst */
        w->err = err != err ? HUGE_VAL : err;
        w->arg = arg;
        w->arg2 = arg2;
    }
}

/* floor(n / 2^s) by integer division (reference for the shift helpers) */
static int64_t floor_div_pow2(int64_t n, unsigned s)
{
    if (s == 63)
        return n < 0 ? -1 : 0;
    int64_t d = (int64_t)1 << s, q = n / d;
    if (n % d != 0 && n < 0)
        q--;
    return q;
}

/* ------------------------------------------------------------------ */

FX_TEST(fixed_asr_and_rounding_helpers)
{
    static const int32_t v32[] = {0, 1, -1, 2, -2, 3, -3, 65535, -65536, -65537,
                                  INT32_MAX, INT32_MIN, INT32_MIN + 1, 0x40000000, -0x40000001};
    int bad = 0;
    for (unsigned s = 0; s < 32; s++)
        for (size_t i = 0; i < sizeof v32 / sizeof v32[0]; i++)
            if (fx_asr32(v32[i], s) != floor_div_pow2(v32[i], s))
                bad++;
    rng_seed(1);
    for (int k = 0; k < 200000; k++) {
        int32_t v = (int32_t)rng32();
        unsigned s = rng32() % 32;
        if (fx_asr32(v, s) != floor_div_pow2(v, s))
            bad++;
        int64_t w = (int64_t)rng64();
        unsigned t = rng32() % 64;
        if (fx_asr64(w, t) != floor_div_pow2(w, t))
            bad++;
        unsigned r = 1 + rng32() % 40;
        int64_t x = fx_asr64(w, 2); /* |x| < 2^62 */
        if (fx_rshift_round64(x, r) != floor_div_pow2(x + ((int64_t)1 << (r - 1)), r))
            bad++;
    }
    CHECK_EQ(bad, 0);
    CHECK_EQ(fx_asr64(INT64_MIN, 63), -1);
    CHECK_EQ(fx_asr64(INT64_MAX, 63), 0);
    CHECK_EQ(fx_sat32((int64_t)INT32_MAX + 1), INT32_MAX);
    CHECK_EQ(fx_sat32((int64_t)INT32_MIN - 1), INT32_MIN);
    CHECK_EQ(fx_sat32(-5), -5);
    CHECK_EQ(fx_from_int(3), 3 * 65536);
    CHECK_EQ(fx_from_int(40000), INT32_MAX);
    CHECK_EQ(fx_from_int(-40000), INT32_MIN);
    CHECK_EQ(fx_round_int(Q16_HALF), 1);      /* half up */
    CHECK_EQ(fx_round_int(-Q16_HALF), 0);     /* half up: -0.5 -> 0 */
    CHECK_EQ(fx_round_int(-Q16_HALF - 1), -1);
    CHECK_EQ(fx_round_int(INT32_MAX), 32768);
    CHECK_EQ(fx_round_int(INT32_MIN), -32768);
}

FX_TEST(fixed_mul_exact_rounding)
{
    static const int32_t e[] = {0, 1, -1, Q16_ONE, -Q16_ONE, Q16_HALF, 3, -3, 32767,
                                INT32_MAX, INT32_MIN, 0x10000 + 1, 0x7FFF0000, 46341};
    int bad = 0;
    for (size_t i = 0; i < sizeof e / sizeof e[0]; i++)
        for (size_t j = 0; j < sizeof e / sizeof e[0]; j++) {
            int64_t p = (int64_t)e[i] * e[j];
            int64_t r = floor_div_pow2(p + 32768, 16);
            int32_t want = r > INT32_MAX ? INT32_MAX : r < INT32_MIN ? INT32_MIN : (int32_t)r;
            if (fx_mul(e[i], e[j]) != want)
                bad++;
        }
    rng_seed(2);
    for (int k = 0; k < 300000; k++) {
        int32_t a = (int32_t)rng32_mag() * ((rng32() & 1) ? 1 : -1);
        int32_t b = (int32_t)rng32_mag() * ((rng32() & 1) ? 1 : -1);
        int64_t r = floor_div_pow2((int64_t)a * b + 32768, 16);
        int32_t want = r > INT32_MAX ? INT32_MAX : r < INT32_MIN ? INT32_MIN : (int32_t)r;
        if (fx_mul(a, b) != want)
            bad++;
    }
    CHECK_EQ(bad, 0);
    CHECK_EQ(fx_mul(Q16_ONE, 5), 5);
    CHECK_EQ(fx_mul(3, Q16_HALF), 2);   /* 1.5 -> 2 */
    CHECK_EQ(fx_mul(-3, Q16_HALF), -1); /* -1.5 -> -1 (half up) */
}

static int clz32_ref(uint32_t x)
{
    int n = 0;
    for (uint32_t bit = 0x80000000u; bit && !(x & bit); bit >>= 1)
        n++;
    return n;
}

FX_TEST(fixed_clz)
{
    int bad = 0;
    CHECK_EQ(fx_clz32(0), 32);
    CHECK_EQ(fx_clz64(0), 64);
    CHECK_EQ(fx_clz32(1), 31);
    CHECK_EQ(fx_clz32(0xFFFFFFFFu), 0);
    CHECK_EQ(fx_clz64(UINT64_MAX), 0);
    CHECK_EQ(fx_clz64(1), 63);
    for (int k = 0; k < 32; k++) {
        uint32_t p = 1u << k;
        if (fx_clz32(p) != 31 - k || fx_clz32(p - 1) != clz32_ref(p - 1) ||
            fx_clz32(p | (p - 1)) != 31 - k)
            bad++;
    }
    for (int k = 0; k < 64; k++) {
        uint64_t p = (uint64_t)1 << k;
        if (fx_clz64(p) != 63 - k || fx_clz64(p | (p - 1)) != 63 - k)
            bad++;
    }
    rng_seed(3);
    for (int k = 0; k < 200000; k++) {
        uint32_t x = rng32_mag();
        if (fx_clz32(x) != clz32_ref(x))
            bad++;
        uint64_t y = rng64() >> (rng32() % 64);
        int want = (y >> 32) ? clz32_ref((uint32_t)(y >> 32)) : 32 + clz32_ref((uint32_t)y);
        if (fx_clz64(y) != want)
            bad++;
    }
    CHECK_EQ(bad, 0);
}

/* exact reference: round(a * 2^16 / b), ties away from zero, saturated */
static int32_t div_ref(int32_t a, int32_t b)
{
    if (b == 0)
        return a > 0 ? INT32_MAX : a < 0 ? INT32_MIN : 0;
    int64_t n = (int64_t)a * 65536, q = n / b, r = n % b;
    if (2 * (r < 0 ? -r : r) >= (b < 0 ? -(int64_t)b : b))
        q += ((n < 0) != (b < 0)) ? -1 : 1;
    return q > INT32_MAX ? INT32_MAX : q < INT32_MIN ? INT32_MIN : (int32_t)q;
}

FX_TEST(fixed_div)
{
    static const int32_t e[] = {0, 1, -1, 2, -2, 3, -3, Q16_ONE, -Q16_ONE, Q16_HALF,
                                INT32_MAX, INT32_MIN, INT32_MIN + 1, 65535, 65537};
    int bad = 0;
    worst_t w = {0, 0, 0};
    for (size_t i = 0; i < sizeof e / sizeof e[0]; i++)
        for (size_t j = 0; j < sizeof e / sizeof e[0]; j++)
            if (fx_div(e[i], e[j]) != div_ref(e[i], e[j]))
                bad++;
    rng_seed(4);
    for (int k = 0; k < 300000; k++) {
        int32_t a = (int32_t)rng32_mag() * ((rng32() & 1) ? 1 : -1);
        int32_t b = (int32_t)rng32_mag() * ((rng32() & 1) ? 1 : -1);
        int32_t q = fx_div(a, b);
        if (q != div_ref(a, b))
            bad++;
        if (b != 0 && q != INT32_MAX && q != INT32_MIN)
            worst_add(&w, fabs(q - (double)a * 65536.0 / b), a, b);
    }
    CHECK_EQ(bad, 0);
    CHECK_MSG(w.err <= 0.5, "fx_div(%lld, %lld): error %.4f LSB > 0.5", w.arg, w.arg2, w.err);
    CHECK_EQ(fx_div(Q16_ONE, 3 * Q16_ONE), 21845);
    CHECK_EQ(fx_div(-Q16_ONE, 3 * Q16_ONE), -21845);
    CHECK_EQ(fx_div(1, 2 * 65536), 1);   /* 0.5 LSB tie -> away from zero */
    CHECK_EQ(fx_div(-1, 2 * 65536), -1);
    CHECK_EQ(fx_div(5, 0), Q16_MAX);
    CHECK_EQ(fx_div(-5, 0), Q16_MIN);
    CHECK_EQ(fx_div(0, 0), 0);
    CHECK_EQ(fx_div(INT32_MIN, Q16_ONE), INT32_MIN);
    CHECK_EQ(fx_div(INT32_MIN, -Q16_ONE), INT32_MAX);
}

static int isqrt_ok(uint64_t x, uint64_t r)
{
    /* r^2 <= x < (r+1)^2, computed without overflow */
    if (r > 0xFFFFFFFFu)
        return 0;
    unsigned __int128 r2 = (unsigned __int128)r * r, r12 = (unsigned __int128)(r + 1) * (r + 1);
    return r2 <= x && x < r12;
}

FX_TEST(fixed_isqrt32)
{
    int bad = 0;
    /* every boundary: i^2 - 1, i^2, i^2 + 1 for all i < 2^16 */
    for (uint32_t i = 0; i < 65536; i++) {
        uint32_t s = i * i;
        if (!isqrt_ok(s, fx_isqrt32(s)) || !isqrt_ok(s + 1, fx_isqrt32(s + 1)) ||
            (s && !isqrt_ok(s - 1, fx_isqrt32(s - 1))))
            bad++;
    }
    CHECK_EQ(fx_isqrt32(0xFFFFFFFFu), 65535);
    CHECK_EQ(fx_isqrt32(0), 0);
    CHECK_EQ(fx_isqrt32(0xFFFE0001u), 65535); /* 65535^2 */
    CHECK_EQ(fx_isqrt32(0xFFFE0000u), 65534);
    if (exhaustive()) {
        for (uint64_t x = 0; x <= 0xFFFFFFFFu; x++)
            if (!isqrt_ok(x, fx_isqrt32((uint32_t)x)))
                bad++;
    } else {
        rng_seed(5);
        for (int k = 0; k < 1000000; k++) {
            uint32_t x = rng32_mag();
            if (!isqrt_ok(x, fx_isqrt32(x)))
                bad++;
        }
    }
    CHECK_EQ(bad, 0);
}

FX_TEST(fixed_isqrt64)
{
    int bad = 0;
    CHECK_EQ(fx_isqrt64(UINT64_MAX), 0xFFFFFFFFu);
    CHECK_EQ(fx_isqrt64(0xFFFFFFFE00000001ull), 0xFFFFFFFFu); /* (2^32-1)^2 */
    CHECK_EQ(fx_isqrt64(0xFFFFFFFE00000000ull), 0xFFFFFFFEu);
    CHECK_EQ(fx_isqrt64((uint64_t)1 << 62), 1u << 31);
    CHECK_EQ(fx_isqrt64(((uint64_t)1 << 62) - 1), (1u << 31) - 1);
    CHECK_EQ(fx_isqrt64(0x100000000ull), 65536);
    CHECK_EQ(fx_isqrt64(0), 0);
    rng_seed(6);
    for (int k = 0; k < 300000; k++) {
        uint64_t x = rng64() >> (rng32() % 64);
        if (!isqrt_ok(x, fx_isqrt64(x)))
            bad++;
        /* around a random square */
        uint64_t r = rng32() >> (rng32() % 32);
        uint64_t s = r * r;
        if (!isqrt_ok(s, fx_isqrt64(s)) || !isqrt_ok(s + 1, fx_isqrt64(s + 1)) ||
            (s && !isqrt_ok(s - 1, fx_isqrt64(s - 1))))
            bad++;
    }
    CHECK_EQ(bad, 0);
}

FX_TEST(fixed_sqrt)
{
    int bad = 0;
    worst_t w = {0, 0, 0};
    rng_seed(7);
    for (int k = 0; k < 1500000; k++) {
        /* all of [0, 2^20) exhaustively, then random over the whole range */
        int32_t x = k < (1 << 20) ? k : (int32_t)(rng32_mag() >> 1);
        int32_t r = fx_sqrt(x);
        if (!isqrt_ok((uint64_t)x << 16, (uint64_t)r))
            bad++; /* exact floor of sqrt(x * 2^16) */
        worst_add(&w, sqrt(x / 65536.0) * 65536.0 - r, x, 0);
    }
    CHECK_EQ(bad, 0);
    CHECK_MSG(w.err < 1.0, "fx_sqrt(%lld): error %.4f LSB >= 1", w.arg, w.err);
    CHECK_EQ(fx_sqrt(Q16_ONE), Q16_ONE);
    CHECK_EQ(fx_sqrt(Q16_INT(4)), Q16_INT(2));
    CHECK_EQ(fx_sqrt(Q16_ONE / 4), Q16_HALF);
    CHECK_EQ(fx_sqrt(INT32_MAX), 11863283); /* floor(sqrt(2^47 - 2^16)) */
    CHECK_EQ(fx_sqrt(0), 0);
    CHECK_EQ(fx_sqrt(-1), 0);
    CHECK_EQ(fx_sqrt(INT32_MIN), 0);
}

/* The bounds of include/fixel/fixed.h */
#define RECIP_NORM_BOUND 0.6
#define RSQRT_NORM_BOUND 0.6

static double recip_norm_err(uint32_t m)
{
    double ref = ldexp(1.0, 63) / m;
    if (ref > 4294967295.0)
        ref = 4294967295.0;
    return fabs(fx_recip_norm(m) - ref);
}

FX_TEST(fixed_recip_norm)
{
    worst_t w = {0, 0, 0};
    if (exhaustive()) {
        for (uint64_t m = 0x80000000u; m <= 0xFFFFFFFFu; m++)
            worst_add(&w, recip_norm_err((uint32_t)m), (long long)m, 0);
    } else {
        /* every 16-bit prefix (the table index and the 16x16 split both
         * live in the top half), with extreme and random low halves */
        rng_seed(8);
        for (uint32_t hi = 0x8000; hi <= 0xFFFF; hi++) {
            uint32_t lows[5] = {0, 0xFFFF, 0x8000, rng32() & 0xFFFF, rng32() & 0xFFFF};
            for (int k = 0; k < 5; k++) {
                uint32_t m = hi << 16 | lows[k];
                worst_add(&w, recip_norm_err(m), m, 0);
            }
        }
        for (int k = 0; k < 1000000; k++) {
            uint32_t m = rng32() | 0x80000000u;
            worst_add(&w, recip_norm_err(m), m, 0);
        }
    }
    CHECK_MSG(w.err <= RECIP_NORM_BOUND, "fx_recip_norm(0x%08llx): error %.4f > %.2f", w.arg,
              w.err, RECIP_NORM_BOUND);
    CHECK_EQ(fx_recip_norm(0x80000000u), 0xFFFFFFFFu); /* 2^32 clamped */
    CHECK_NEAR(fx_recip_norm(0xFFFFFFFFu), 2147483648.5, RECIP_NORM_BOUND);
    CHECK_EQ(fx_recip_norm(0xC0000000u), 2863311531u); /* 2^33 / 3 */
    CHECK_EQ(fx_recip_norm(0x80000001u), 0xFFFFFFFEu);
}

/* fx_udiv30 and its inline arithmetic against the division over the whole
 * domain (48k inputs). */
FX_TEST(fixed_udiv30_exact)
{
    long bad = 0, bad_in = 0;
    uint32_t first = 0, first_in = 0;
    for (uint32_t d = 1u << 14; d < 1u << 16; d++) {
        if (fx_udiv30(d) != (1u << 30) / d && bad++ == 0)
            first = d;
        if (fx_udiv30_in(d) != (1u << 30) / d && bad_in++ == 0)
            first_in = d;
    }
    CHECK_MSG(bad == 0, "fx_udiv30: %ld of 49152 quotients wrong, first d = %u", bad, first);
    CHECK_MSG(bad_in == 0, "fx_udiv30_in: %ld of 49152 quotients wrong, first d = %u", bad_in, first_in);
    CHECK_EQ(fx_udiv30(1u << 14), 1u << 16);
    CHECK_EQ(fx_udiv30(0xFFFFu), 16384u);
    CHECK_EQ(fx_udiv30(3u << 14), 21845u);
}

__extension__ typedef __int128 i128; /* host tests: GCC and Clang */

/* fx_floor_divmod against its definition (n = q d + r, 0 <= r < d) for
 * 32- and 64-bit operands of every magnitude and sign, and fx_cross64 and
 * fx_mag32 against the wide products (their ARMv6-M path: tests/fw/arith.c
 * on QEMU). */
FX_TEST(fixed_floor_divmod_and_cross)
{
    long bad = 0, n = 0;
    rng_seed(31);
    for (int i = 0; i < 200000; i++, n++) {
        int64_t num = (int64_t)(rng64() >> (rng32() % 63 + 1)), d = (int64_t)(rng64() >> (rng32() % 63 + 1));
        if (rng32() & 1u)
            num = -num;
        if (d == 0)
            d = 1;
        int64_t r = -1, q = fx_floor_divmod(num, d, &r);
        /* q d + r in 128 bits (q d can pass 2^63 for a wrong q) */
        const i128 back = (i128)q * d + r;
        if ((back != num || r < 0 || r >= d || fx_floor_divmod(num, d, NULL) != q) && bad++ < 4)
            CHECK_MSG(0, "fx_floor_divmod(%lld, %lld) = %lld rem %lld", (long long)num, (long long)d, (long long)q,
                      (long long)r);
    }
    CHECK_MSG(bad == 0, "fx_floor_divmod: %ld of %ld wrong", bad, n);
    CHECK_EQ(fx_floor_divmod(-1, 3, NULL), -1);
    CHECK_EQ(fx_floor_divmod(INT32_MIN, 1, NULL), INT32_MIN);
    CHECK_EQ(fx_floor_divmod((int64_t)INT32_MIN - 1, 2, NULL), -1073741825LL);
    bad = 0;
    for (int i = 0; i < 200000; i++) {
        int32_t f[4];
        for (int k = 0; k < 4; k++)
            f[k] = (int32_t)(rng32_mag() * (rng32() & 1u ? 1 : -1));
        if (fx_cross64(f[0], f[1], f[2], f[3]) != (int64_t)f[0] * f[1] - (int64_t)f[2] * f[3])
            bad++;
        for (int k = 0; k < 4; k++)
            if (fx_mag32(f[k]) != (uint32_t)(f[k] < 0 ? -(int64_t)f[k] - 1 : f[k]))
                bad++;
    }
    CHECK_MSG(bad == 0, "fx_cross64 / fx_mag32: %ld wrong", bad);
    CHECK_EQ(fx_mag32(-32768), 32767u);
    CHECK_EQ(fx_mag32(32767), 32767u);
    CHECK_EQ(fx_mag32(INT32_MIN), 0x7FFFFFFFu);
}

/* fx_udiv3 (the centroid's division on ARMv6-M): every input in the
 * exhaustive run, else the ends of the range, every n below 2^20 and
 * random ones of every magnitude. */
FX_TEST(fixed_udiv3_exact)
{
    long bad = 0;
    uint32_t first = 0;
    const uint64_t top = exhaustive() ? 0xFFFFFFFFull : (1u << 20) - 1;
    for (uint64_t n = 0; n <= top; n++)
        if (fx_udiv3((uint32_t)n) != (uint32_t)n / 3u && bad++ == 0)
            first = (uint32_t)n;
    rng_seed(33);
    for (int i = 0; i < 1000000; i++) {
        uint32_t n = i < 64 ? 0xFFFFFFFFu - (uint32_t)i : rng32_mag();
        if (fx_udiv3(n) != n / 3u && bad++ == 0)
            first = n;
    }
    CHECK_MSG(bad == 0, "fx_udiv3: %ld wrong, first n = %u", bad, first);
    CHECK_EQ(fx_udiv3(0xFFFFFFFFu), 0x55555555u);
    CHECK_EQ(fx_udiv3(2), 0u);
}

/* fx_smul64_split and fx_smul44x16 within their preconditions against the
 * 64-bit product: the extremes of each range and random values of every
 * magnitude. Their partial products are the Cortex-M0 path (make test
 * runs this in the FX_ARMV6M=1 build under UBSan, where an int32 product
 * out of its range is reported); elsewhere they are the product itself. */
FX_TEST(fixed_split_products_exact)
{
    long bad = 0, n = 0;
    static const int32_t a_ends[] = {INT32_MIN, INT32_MIN + 1, -65537, -65536, -65535, -1, 0, 1,
                                     65535, 65536, 65537, INT32_MAX - 1, INT32_MAX};
    static const int32_t b15[] = {-32768, -32767, -1, 0, 1, 32767, 32768};
    static const int32_t b16[] = {-65536, -65535, -1, 0, 1, 65535, 65536};
    const int32_t a29 = (1 << 29) - 1;
    static const int64_t a44_ends[] = {-(((int64_t)1 << 44) - 1), -((int64_t)1 << 30), -1, 0, 1,
                                       ((int64_t)1 << 30) - 1, ((int64_t)1 << 44) - 1};
    for (size_t i = 0; i < sizeof a_ends / sizeof a_ends[0]; i++)
        for (size_t j = 0; j < 7; j++, n++) {
            bad += fx_smul64_split(a_ends[i], b15[j], 16) != (int64_t)a_ends[i] * b15[j];
            const int32_t a = a_ends[i] > a29 ? a29 : a_ends[i] < -a29 ? -a29 : a_ends[i];
            bad += fx_smul64_split(a, b16[j], 15) != (int64_t)a * b16[j];
        }
    for (size_t i = 0; i < sizeof a44_ends / sizeof a44_ends[0]; i++)
        for (size_t j = 0; j < 7; j++, n++)
            bad += fx_smul44x16(a44_ends[i], b16[j]) != a44_ends[i] * b16[j];
    rng_seed(44);
    for (int i = 0; i < 1000000; i++, n++) {
        const uint32_t r = rng32();
        const int32_t a = (int32_t)rng32_mag() * (r & 1u ? -1 : 1);
        int32_t b = (int32_t)(rng32() % 65537u) - (r & 2u ? 32768 : 0); /* [-2^15, 2^16] */
        if (b >= -32768 && b <= 32768)
            bad += fx_smul64_split(a, b, 16) != (int64_t)a * b;
        const int32_t a15 = fx_asr32(a, 3); /* |a15| <= 2^28 */
        b = (int32_t)(rng32() % 131073u) - 65536; /* [-2^16, 2^16] */
        bad += fx_smul64_split(a15, b, 15) != (int64_t)a15 * b;
        const int64_t a44 = (int64_t)((int64_t)(rng64() >> (20 + r % 44)) * (r & 4u ? -1 : 1));
        bad += fx_smul44x16(a44, b) != a44 * b;
    }
    CHECK_MSG(bad == 0, "%ld of %ld products wrong", bad, n);
    CHECK(n > 1000000);
}

static double rsqrt_norm_err(uint32_t m)
{
    double ref = ldexp(1.0, 47) / sqrt((double)m);
    if (ref > 4294967295.0)
        ref = 4294967295.0;
    return fabs(fx_rsqrt_norm(m) - ref);
}

FX_TEST(fixed_rsqrt_norm)
{
    worst_t w = {0, 0, 0};
    if (exhaustive()) {
        for (uint64_t m = 0x40000000u; m <= 0xFFFFFFFFu; m++)
            worst_add(&w, rsqrt_norm_err((uint32_t)m), (long long)m, 0);
    } else {
        rng_seed(9);
        for (uint32_t hi = 0x4000; hi <= 0xFFFF; hi++) {
            uint32_t lows[5] = {0, 0xFFFF, 0x8000, rng32() & 0xFFFF, rng32() & 0xFFFF};
            for (int k = 0; k < 5; k++) {
                uint32_t m = hi << 16 | lows[k];
                worst_add(&w, rsqrt_norm_err(m), m, 0);
            }
        }
        for (int k = 0; k < 1000000; k++) {
            uint32_t m = rng32();
            if (m < 0x40000000u)
                m |= 0x40000000u;
            worst_add(&w, rsqrt_norm_err(m), m, 0);
        }
    }
    CHECK_MSG(w.err <= RSQRT_NORM_BOUND, "fx_rsqrt_norm(0x%08llx): error %.4f > %.2f", w.arg,
              w.err, RSQRT_NORM_BOUND);
    CHECK_EQ(fx_rsqrt_norm(0x40000000u), 0xFFFFFFFFu); /* 2^32 clamped */
    CHECK_EQ(fx_rsqrt_norm(0x80000000u), 3037000500u); /* 2^31.5 */
    CHECK_EQ(fx_rsqrt_norm(0xFFFFFFFFu), 0x80000000u);
    CHECK_NEAR(fx_rsqrt_norm(0xC0000000u), 2479700524.5062, RSQRT_NORM_BOUND); /* 2^32/sqrt 3 */
}

/* fx_recip bound: 0.5 + 0.6 * 2^-k LSB, k = 31 - clz(|x|) */
static double recip_bound(int32_t x)
{
    uint32_t u = x < 0 ? 0u - (uint32_t)x : (uint32_t)x;
    return 0.5 + RECIP_NORM_BOUND * ldexp(1.0, -(31 - fx_clz32(u)));
}

static void recip_check(worst_t *w, int *sat_bad, int32_t x)
{
    double ref = 4294967296.0 / x;
    int32_t r = fx_recip(x);
    if (ref > INT32_MAX) {
        if (r != INT32_MAX)
            (*sat_bad)++;
    } else if (ref < INT32_MIN) {
        if (r != INT32_MIN)
            (*sat_bad)++;
    } else {
        /* error relative to the bound: <= 1 passes */
        worst_add(w, fabs(r - ref) / recip_bound(x), x, 0);
    }
}

FX_TEST(fixed_recip)
{
    worst_t w = {0, 0, 0}, w1 = {0, 0, 0};
    int sat_bad = 0;
    if (exhaustive()) {
        for (int64_t x = INT32_MIN; x <= INT32_MAX; x++)
            if (x)
                recip_check(&w, &sat_bad, (int32_t)x);
    } else {
        for (int32_t x = 1; x < (1 << 20); x++) {
            recip_check(&w, &sat_bad, x);
            recip_check(&w, &sat_bad, -x);
        }
        rng_seed(10);
        for (int k = 0; k < 1000000; k++) {
            int32_t x = (int32_t)rng32();
            if (x)
                recip_check(&w, &sat_bad, x);
        }
        for (int k = 0; k < 32; k++) { /* powers of two and neighbours */
            int64_t p = (int64_t)1 << k;
            for (int64_t d = -1; d <= 1; d++) {
                int64_t x = p + d;
                if (x > 0 && x <= INT32_MAX) {
                    recip_check(&w, &sat_bad, (int32_t)x);
                    recip_check(&w, &sat_bad, (int32_t)-x);
                }
            }
        }
    }
    /* for |x| >= 1.0 the result is within 0.5 + 2^-16 LSB */
    rng_seed(11);
    for (int k = 0; k < 300000; k++) {
        int32_t x = (int32_t)(rng32() | 0x10000u);
        double ref = 4294967296.0 / x;
        worst_add(&w1, fabs(fx_recip(x) - ref), x, 0);
    }
    CHECK_EQ(sat_bad, 0);
    CHECK_MSG(w.err <= 1.0, "fx_recip(%lld): error %.4f of its bound", w.arg, w.err);
    CHECK_MSG(w1.err <= 0.5 + 1.0 / 65536, "fx_recip(%lld): error %.6f", w1.arg, w1.err);
    CHECK_EQ(fx_recip(0), Q16_MAX);
    CHECK_EQ(fx_recip(1), INT32_MAX);
    CHECK_EQ(fx_recip(-1), INT32_MIN);
    CHECK_EQ(fx_recip(2), INT32_MAX);  /* 2^31 does not fit */
    CHECK_EQ(fx_recip(-2), INT32_MIN); /* -2^31 does */
    CHECK_EQ(fx_recip(Q16_ONE), Q16_ONE);
    CHECK_EQ(fx_recip(-Q16_ONE), -Q16_ONE);
    CHECK_EQ(fx_recip(Q16_INT(2)), Q16_HALF);
    CHECK_EQ(fx_recip(Q16_HALF), Q16_INT(2));
    CHECK_EQ(fx_recip(INT32_MIN), -2);
    CHECK_EQ(fx_recip(INT32_MAX), 2);
    CHECK_EQ(fx_recip(Q16_INT(3)), 21845);
}

#define RSQRT_BOUND 0.503

FX_TEST(fixed_rsqrt)
{
    worst_t w = {0, 0, 0};
    if (exhaustive()) {
        for (int64_t x = 1; x <= INT32_MAX; x++)
            worst_add(&w, fabs(fx_rsqrt((int32_t)x) - 16777216.0 / sqrt((double)x)), x, 0);
    } else {
        for (int32_t x = 1; x < (1 << 20); x++)
            worst_add(&w, fabs(fx_rsqrt(x) - 16777216.0 / sqrt((double)x)), x, 0);
        rng_seed(12);
        for (int k = 0; k < 1000000; k++) {
            int32_t x = (int32_t)(rng32_mag() >> 1);
            if (x > 0)
                worst_add(&w, fabs(fx_rsqrt(x) - 16777216.0 / sqrt((double)x)), x, 0);
        }
        worst_add(&w, fabs(fx_rsqrt(INT32_MAX) - 16777216.0 / sqrt((double)INT32_MAX)),
                  INT32_MAX, 0);
    }
    CHECK_MSG(w.err <= RSQRT_BOUND, "fx_rsqrt(%lld): error %.4f > %.3f", w.arg, w.err,
              RSQRT_BOUND);
    CHECK_EQ(fx_rsqrt(0), Q16_MAX);
    CHECK_EQ(fx_rsqrt(-1), Q16_MAX);
    CHECK_EQ(fx_rsqrt(INT32_MIN), Q16_MAX);
    CHECK_EQ(fx_rsqrt(1), 1 << 24);
    CHECK_EQ(fx_rsqrt(Q16_ONE), Q16_ONE);
    CHECK_EQ(fx_rsqrt(Q16_INT(4)), Q16_HALF);
    CHECK_EQ(fx_rsqrt(Q16_ONE / 4), Q16_INT(2));
    CHECK_EQ(fx_rsqrt(Q16_INT(2)), 46341); /* 65536 / sqrt 2 = 46340.95 */
}

/* ------------------------------------------------------------------ */
/* sin / cos                                                           */

#define SINCOS_BOUND 1.0 /* LSB of Q2.30 */

static void sincos_check(worst_t *w, int32_t deg)
{
    double d = fmod(deg / 65536.0, 360.0); /* exact */
    double rad = d * (PI / 180.0);
    worst_add(w, fabs(fx_sin_deg(deg) - ldexp(sin(rad), 30)), deg, 0);
    worst_add(w, fabs(fx_cos_deg(deg) - ldexp(cos(rad), 30)), deg, 1);
}

FX_TEST(fixed_sin_cos_deg)
{
    worst_t w = {0, 0, 0};
    if (exhaustive()) {
        for (int64_t d = INT32_MIN; d <= INT32_MAX; d++)
            sincos_check(&w, (int32_t)d);
    } else {
        /* [-720, 720] degrees, dense */
        for (int32_t d = -720 * 65536; d <= 720 * 65536; d += 97)
            sincos_check(&w, d);
        /* the first two degrees exhaustively (smallest angles) */
        for (int32_t d = 0; d <= 2 * 65536; d++)
            sincos_check(&w, d);
        /* around every multiple of 45 degrees in [-720, 720] */
        for (int32_t k = -16; k <= 16; k++)
            for (int32_t d = -300; d <= 300; d++)
                sincos_check(&w, k * 45 * 65536 + d);
        /* extremes of Q16.16 */
        for (int32_t d = 0; d < 65536; d++) {
            sincos_check(&w, INT32_MIN + d);
            sincos_check(&w, INT32_MAX - d);
        }
        rng_seed(13);
        for (int k = 0; k < 500000; k++)
            sincos_check(&w, (int32_t)rng32());
    }
    CHECK_MSG(w.err <= SINCOS_BOUND, "fx_%s_deg(%lld): error %.4f > %.1f", w.arg2 ? "cos" : "sin",
              w.arg, w.err, SINCOS_BOUND);

    /* exact values at the axes */
    CHECK_EQ(fx_sin_deg(0), 0);
    CHECK_EQ(fx_cos_deg(0), Q30_ONE);
    CHECK_EQ(fx_sin_deg(Q16_INT(90)), Q30_ONE);
    CHECK_EQ(fx_cos_deg(Q16_INT(90)), 0);
    CHECK_EQ(fx_sin_deg(Q16_INT(180)), 0);
    CHECK_EQ(fx_cos_deg(Q16_INT(180)), -Q30_ONE);
    CHECK_EQ(fx_sin_deg(Q16_INT(270)), -Q30_ONE);
    CHECK_EQ(fx_sin_deg(Q16_INT(-90)), -Q30_ONE);
    CHECK_EQ(fx_cos_deg(Q16_INT(360)), Q30_ONE);
    CHECK_EQ(fx_sin_deg(Q16_INT(-720)), 0);
    CHECK_NEAR(fx_sin_deg(Q16_INT(30)), Q30_ONE / 2, 1);
    CHECK_NEAR(fx_cos_deg(Q16_INT(60)), Q30_ONE / 2, 1);

    /* symmetry: exact, the reduction maps -x onto the same octant angle */
    int bad = 0, bad_pair = 0, bad_half = 0;
    worst_t wh = {0, 0, 0};
    rng_seed(14);
    for (int k = 0; k < 200000; k++) {
        int32_t d = (int32_t)(rng32() >> 1); /* -d does not overflow */
        if (fx_sin_deg(-d) != -fx_sin_deg(d) || fx_cos_deg(-d) != fx_cos_deg(d))
            bad++;
        q2_30_t s, c;
        fx_sincos_deg(d, &s, &c);
        if (s != fx_sin_deg(d) || c != fx_cos_deg(d))
            bad_pair++;
        /* half angle: sincos_half(2d) == sincos(d), and odd values vs libm */
        int32_t e = (int32_t)(rng32() >> 2);
        q2_30_t hs, hc;
        fx_sincos_half_deg(2 * e, &hs, &hc);
        fx_sincos_deg(e, &s, &c);
        if (hs != s || hc != c)
            bad_half++;
        int32_t o = (int32_t)rng32() | 1;
        fx_sincos_half_deg(o, &hs, &hc);
        double rad = fmod(o / 131072.0, 360.0) * (PI / 180.0);
        worst_add(&wh, fabs(hs - ldexp(sin(rad), 30)), o, 0);
        worst_add(&wh, fabs(hc - ldexp(cos(rad), 30)), o, 1);
    }
    CHECK_EQ(bad, 0);
    CHECK_EQ(bad_pair, 0);
    CHECK_EQ(bad_half, 0);
    CHECK_MSG(wh.err <= SINCOS_BOUND, "fx_sincos_half_deg(%lld): %s error %.4f", wh.arg,
              wh.arg2 ? "cos" : "sin", wh.err);
}

/* ------------------------------------------------------------------ */
/* pow                                                                 */

#define POW_BOUND 0.6 /* LSB of Q16 */

static double pow_err(uint32_t x, int32_t a)
{
    double ref = pow(x / 65536.0, a / 65536.0) * 65536.0;
    return fabs((double)fx_pow_unit(x, a) - ref);
}

FX_TEST(fixed_pow_unit)
{
    static const double exps[] = {1, 2, 3.5, 16, 100, 1024, 0, 0.5, 1.0 / 65536, 7.25, 255.5,
                                  1023.99998};
    worst_t w = {0, 0, 0};
    int mono_bad = 0;
    for (size_t k = 0; k < sizeof exps / sizeof exps[0]; k++) {
        int32_t a = (int32_t)lround(exps[k] * 65536);
        uint32_t prev = 0;
        for (uint32_t x = 0; x <= 65536; x++) {
            uint32_t y = fx_pow_unit(x, a);
            worst_add(&w, pow_err(x, a), x, a);
            if (y < prev)
                mono_bad++; /* non-decreasing in x */
            prev = y;
        }
    }
    rng_seed(15);
    int pairs = exhaustive() ? 200000000 : 1000000;
    for (int k = 0; k < pairs; k++) {
        uint32_t x = rng32() % 65537u;
        int32_t a = (int32_t)(rng32() % ((1024u << 16) + 1));
        worst_add(&w, pow_err(x, a), x, a);
    }
    /* x near 1 and small exponents: the hard corner for log2 precision */
    for (int k = 0; k < 200000; k++) {
        uint32_t x = 65536u - 1u - rng32() % 1024u;
        int32_t a = (int32_t)(rng32() >> (rng32() % 32)) & ((1 << 26) - 1);
        worst_add(&w, pow_err(x, a), x, a);
    }
    CHECK_MSG(w.err <= POW_BOUND, "fx_pow_unit(%lld, %lld): error %.4f > %.2f", w.arg, w.arg2,
              w.err, POW_BOUND);
    CHECK_EQ(mono_bad, 0);

    /* the bound also holds for exponents beyond 1024 */
    worst_t wb = {0, 0, 0};
    for (int k = 0; k < 200000; k++) {
        uint32_t x = rng32() % 65537u;
        int32_t a = (int32_t)(rng32() >> 1);
        worst_add(&wb, pow_err(x, a), x, a);
    }
    CHECK_MSG(wb.err <= POW_BOUND, "fx_pow_unit(%lld, %lld) (a > 1024): error %.4f", wb.arg,
              wb.arg2, wb.err);

    int bad = 0;
    for (uint32_t x = 0; x <= 65536; x++) {
        if (fx_pow_unit(x, Q16_ONE) != x) /* x^1 is exact */
            bad++;
        if (fx_pow_unit(x, 0) != 65536u) /* x^0 = 1, 0^0 = 1 */
            bad++;
    }
    CHECK_EQ(bad, 0);
    CHECK_EQ(fx_pow_unit(65536, Q16_INT(1024)), 65536);
    CHECK_EQ(fx_pow_unit(0, 1), 0);
    CHECK_EQ(fx_pow_unit(0, Q16_INT(1024)), 0);
    CHECK_EQ(fx_pow_unit(32768, Q16_INT(2)), 16384);
    CHECK_EQ(fx_pow_unit(32768, Q16_INT(16)), 1);  /* 2^-16 */
    CHECK_EQ(fx_pow_unit(32768, Q16_INT(18)), 0);
    CHECK_EQ(fx_pow_unit(16384, Q16_HALF), 32768); /* sqrt(1/4) */
    CHECK_EQ(fx_pow_unit(1, Q16_ONE), 1);
    CHECK_EQ(fx_pow_unit(1, INT32_MAX), 0);
    /* out of contract inputs are defined */
    CHECK_EQ(fx_pow_unit(70000, Q16_INT(3)), 65536);
    CHECK_EQ(fx_pow_unit(UINT32_MAX, Q16_INT(3)), 65536);
    CHECK_EQ(fx_pow_unit(1000, -Q16_ONE), 65536);
}

/* fx_asr32/fx_asr64 (the compiler's arithmetic shift where it defines one)
 * and the portable branch-free forms are both floor(v / 2^s). */
FX_TEST(fixed_asr_matches_portable_and_floor)
{
    static const int64_t vals[] = {0, 1, -1, 2, -2, 3, -3, 255, -255, 65536, -65537,
                                   INT32_MAX, INT32_MIN, INT32_MIN + 1};
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++)
        for (unsigned s = 0; s < 32; s++) {
            int32_t v = (int32_t)vals[i];
            int32_t want = (int32_t)floor((double)v / ldexp(1.0, (int)s));
            CHECK_EQ(fx_asr32(v, s), want);
            CHECK_EQ(fx_asr32_portable(v, s), want);
        }
    for (int i = 0; i < 2000; i++) {
        int64_t v = (int64_t)(((uint64_t)rand() << 42) ^ ((uint64_t)rand() << 21) ^ (uint64_t)rand());
        if (i & 1)
            v = -v;
        for (unsigned s = 0; s < 63; s += 7) {
            int64_t q = v / ((int64_t)1 << s);
            if (v % ((int64_t)1 << s) != 0 && v < 0)
                q--;
            CHECK_EQ(fx_asr64(v, s), q);
            CHECK_EQ(fx_asr64_portable(v, s), q);
        }
    }
    CHECK_EQ(fx_asr64(INT64_MIN, 63), -1);
    CHECK_EQ(fx_asr64_portable(INT64_MIN, 63), -1);
}
