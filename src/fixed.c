/*
 * fixel fixed-point helpers: see include/fixel/fixed.h for formats and
 * error bounds; tests/test_fixed.c checks every bound against libm.
 *
 * Per-pixel helpers (fx_recip_norm, fx_rsqrt_norm, fx_recip, fx_rsqrt,
 * fx_pow_unit) use no division and, for the first four, no 64-bit
 * arithmetic: Cortex-M0 has MULS (32x32 -> low 32) and nothing wider.
 *
 * The reciprocal and reciprocal square root share one method:
 *   1. y0 from a 256-entry table (Q15, |relative error| <= 2^-9);
 *   2. the residual e = 1 - d*y0 (or 1 - d*y0^2) computed EXACTLY from the
 *      full 32-bit input with 16x16 partial products, in Q39 (Q38);
 *      |e| <= 2^-9 (2^-8) by the table's construction;
 *   3. one correction with the truncated series 1/(1-e) = 1+e+e^2+e^3
 *      (1/sqrt(1-e) = 1 + e/2 + 3e^2/8 + 5e^3/16 + 35e^4/128).
 * Because e is exact, step 3 lands within e^4 (resp. 63/256 e^5), i.e.
 * < 2^-35 relative, of the true value: one "Newton step" of order 4 instead
 * of two quadratic ones, and no 32x32->64 product.
 */
#include "fixel/fixed.h"

/* ------------------------------------------------------------------ */
/* Private helpers                                                     */

/* -Os would otherwise keep some of these out of line in the per-pixel
 * functions. */
#if defined(__GNUC__)
#define FX_INLINE inline __attribute__((always_inline))
#else
#define FX_INLINE inline
#endif

/* floor(v / 2^s), s in 0..31: fx_asr32, forced inline */
static FX_INLINE int32_t asr32(int32_t v, unsigned s)
{
    return fx_asr32(v, s);
}

static FX_INLINE uint32_t abs32(int32_t v)
{
    return v < 0 ? 0u - (uint32_t)v : (uint32_t)v;
}

/* Exact 32x32 -> 64 unsigned product. ARMv6-M has no UMULL and GCC calls
 * the generic 64x64 __aeabi_lmul; four 16x16 MULS are cheaper.
 * FX_MUL64_SPLIT: 1 = four partial products, 0 = let the compiler do it. */
#ifndef FX_MUL64_SPLIT
#if FX_ARMV6M
#define FX_MUL64_SPLIT 1
#else
#define FX_MUL64_SPLIT 0
#endif
#endif

static FX_INLINE uint64_t umul64(uint32_t a, uint32_t b)
{
#if FX_MUL64_SPLIT
    uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
    uint32_t ll = al * bl, lh = al * bh, hl = ah * bl, hh = ah * bh;
    uint32_t mid = (ll >> 16) + (lh & 0xFFFFu) + (hl & 0xFFFFu); /* < 3 * 2^16 */
    uint32_t lo = (mid << 16) | (ll & 0xFFFFu);
    uint32_t hi = hh + (lh >> 16) + (hl >> 16) + (mid >> 16);
    return ((uint64_t)hi << 32) | lo;
#else
    return (uint64_t)a * b;
#endif
}

/* round(a * b / 2^32) half up; exact for all inputs (< 2^32 result). */
static FX_INLINE uint32_t mulhi_round(uint32_t a, uint32_t b)
{
    return (uint32_t)((umul64(a, b) + 0x80000000u) >> 32);
}

/* The same, left to the compiler's judgement: used where size matters
 * more than speed (sin/cos evaluate a dozen of them). */
static uint32_t mulhi_round_sz(uint32_t a, uint32_t b)
{
    return mulhi_round(a, b);
}

/* fx_clz32's nibble table (fixel/fixed.h) */
const uint8_t fx_clz_nib[16] = {4, 3, 2, 2, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0};

/* fx_clz32 always inlined here (plain inline is a hint -Os may decline:
 * the reciprocals and square roots below call it on hot paths) */
static FX_INLINE int clz32(uint32_t x) { return fx_clz32(x); }

#if defined(__ARM_ARCH_6M__)
/* fx_smul64 and fx_umul64 in Thumb-1 (fixel/fixed.h). With a = ah 2^16 +
 * al and b = bh 2^16 + bl (al, bl the unsigned low halves; ah, bh the high
 * ones, signed for fx_smul64): a b = ah bh 2^32 + (ah bl + al bh) 2^16 +
 * al bl, where al bl is below 2^32 and each cross product c fits 32 bits
 * (signed: |ah| <= 2^15, bl < 2^16; unsigned: below 2^32); c is added as
 * (c mod 2^16) 2^16 to the low word and c / 2^16 (rounded down) plus the
 * carry to the high word. FX_MUL64_ASM(NAME, SH): SH the shift that takes
 * a high half, asrs or lsrs. AAPCS: a in r0, b in r1, the result in r0
 * (low) and r1 (high); r4 saved. */
#define FX_MUL64_ASM(name, sh)                                                  \
    ".balign 2\n"                                                               \
    ".global " name "\n"                                                        \
    ".type " name ", %function\n"                                               \
    ".thumb_func\n" name ":\n"                                                  \
    "    push {r4}\n"                                                           \
    "    uxth r2, r0\n"                  /* al */                               \
    "    " sh " r0, r0, #16\n"           /* ah */                               \
    "    uxth r3, r1\n"                  /* bl */                               \
    "    " sh " r1, r1, #16\n"           /* bh */                               \
    "    movs r4, r2\n"                                                         \
    "    muls r4, r3, r4\n"              /* al bl: the low word */              \
    "    muls r2, r1, r2\n"              /* al bh */                            \
    "    muls r3, r0, r3\n"              /* ah bl */                            \
    "    muls r1, r0, r1\n"              /* ah bh: the high word; r0 free */    \
    "    lsls r0, r3, #16\n"                                                    \
    "    " sh " r3, r3, #16\n"                                                  \
    "    adds r4, r4, r0\n"                                                     \
    "    adcs r1, r1, r3\n"                                                     \
    "    lsls r0, r2, #16\n"                                                    \
    "    " sh " r2, r2, #16\n"                                                  \
    "    adds r0, r4, r0\n"                                                     \
    "    adcs r1, r1, r2\n"                                                     \
    "    pop {r4}\n"                                                            \
    "    bx lr\n"                                                               \
    ".size " name ", . - " name "\n"

__asm__(".pushsection .text\n"
        ".syntax unified\n"
        ".code 16\n" FX_MUL64_ASM("fx_smul64", "asrs") FX_MUL64_ASM("fx_umul64", "lsrs") ".popsection\n");
#endif

int fx_clz64(uint64_t x)
{
    uint32_t hi = (uint32_t)(x >> 32);
    return hi ? clz32(hi) : 32 + clz32((uint32_t)x);
}

/* ------------------------------------------------------------------ */
/* Division and integer square roots                                   */

q16_16_t fx_div(q16_16_t a, q16_16_t b)
{
    if (b == 0)
        return a > 0 ? Q16_MAX : a < 0 ? Q16_MIN : 0;
    /* |a| * 2^16 <= 2^47 and |b| <= 2^31: (n + d/2) / d is round-to-nearest
     * with ties away from zero (for odd d there are no ties). */
    uint64_t n = (uint64_t)abs32(a) << 16, d = abs32(b);
    uint64_t q = (n + (d >> 1)) / d;
    if ((a < 0) == (b < 0))
        return q > (uint64_t)INT32_MAX ? INT32_MAX : (int32_t)q;
    return q >= 0x80000000u ? INT32_MIN : -(int32_t)q;
}

#if FX_ARMV6M && defined(__OPTIMIZE_SIZE__)
int64_t fx_floor_divmod(int64_t n, int64_t d, int64_t *rem)
{
    return fx_floor_divmod_inline(n, d, rem);
}
#endif

/* Digit-by-digit (restoring) square root: exact floor. */
uint32_t fx_isqrt32(uint32_t x)
{
    uint32_t res = 0, bit = 1u << 30;
    while (bit > x)
        bit >>= 2;
    while (bit) {
        if (x >= res + bit) {
            x -= res + bit;
            res = (res >> 1) + bit;
        } else {
            res >>= 1;
        }
        bit >>= 2;
    }
    return res;
}

uint32_t fx_isqrt64(uint64_t x)
{
    if (x <= 0xFFFFFFFFu)
        return fx_isqrt32((uint32_t)x);
    uint64_t res = 0, bit = (uint64_t)1 << 62;
    while (bit > x)
        bit >>= 2;
    while (bit) {
        if (x >= res + bit) {
            x -= res + bit;
            res = (res >> 1) + bit;
        } else {
            res >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)res;
}

q16_16_t fx_sqrt(q16_16_t x)
{
    /* sqrt(x / 2^16) * 2^16 = sqrt(x * 2^16); x * 2^16 < 2^47. */
    return x <= 0 ? 0 : (q16_16_t)fx_isqrt64((uint64_t)x << 16);
}

/* ------------------------------------------------------------------ */
/* Reciprocal and reciprocal square root                               */

/* fx_recip_tab[i] = round(2^25 / (513 + 2i)): 1/d at the midpoint of
 * d in [(256+i)/512, (257+i)/512), Q15. Max |1 - d*y0| = 2^-9 (1 - 2^-9). */
const uint16_t fx_recip_tab[256] = {
    65408, 65154, 64902, 64652, 64404, 64158, 63913, 63671, 63430, 63191,
    62954, 62719, 62485, 62253, 62023, 61795, 61568, 61343, 61119, 60897,
    60677, 60458, 60241, 60026, 59812, 59599, 59388, 59179, 58971, 58764,
    58559, 58356, 58153, 57952, 57753, 57555, 57358, 57163, 56968, 56776,
    56584, 56394, 56205, 56017, 55831, 55646, 55462, 55279, 55098, 54917,
    54738, 54560, 54383, 54207, 54033, 53859, 53687, 53516, 53346, 53177,
    53009, 52842, 52676, 52511, 52347, 52184, 52022, 51862, 51702, 51543,
    51385, 51228, 51072, 50917, 50763, 50610, 50458, 50306, 50156, 50007,
    49858, 49710, 49563, 49417, 49272, 49128, 48985, 48842, 48700, 48559,
    48419, 48280, 48141, 48003, 47867, 47730, 47595, 47460, 47326, 47193,
    47061, 46929, 46798, 46668, 46539, 46410, 46282, 46155, 46028, 45902,
    45777, 45652, 45528, 45405, 45283, 45161, 45040, 44919, 44799, 44680,
    44561, 44443, 44326, 44209, 44093, 43977, 43862, 43748, 43634, 43521,
    43408, 43296, 43185, 43074, 42963, 42854, 42744, 42636, 42528, 42420,
    42313, 42207, 42101, 41996, 41891, 41786, 41683, 41579, 41476, 41374,
    41272, 41171, 41070, 40970, 40870, 40771, 40672, 40574, 40476, 40378,
    40281, 40185, 40089, 39993, 39898, 39804, 39709, 39616, 39522, 39429,
    39337, 39245, 39153, 39062, 38971, 38881, 38791, 38702, 38613, 38524,
    38436, 38348, 38260, 38173, 38087, 38000, 37915, 37829, 37744, 37659,
    37575, 37491, 37407, 37324, 37241, 37159, 37077, 36995, 36914, 36833,
    36752, 36672, 36592, 36512, 36433, 36354, 36275, 36197, 36119, 36041,
    35964, 35887, 35810, 35734, 35658, 35583, 35507, 35432, 35358, 35283,
    35209, 35136, 35062, 34989, 34916, 34844, 34771, 34700, 34628, 34557,
    34486, 34415, 34344, 34274, 34204, 34135, 34065, 33996, 33928, 33859,
    33791, 33723, 33655, 33588, 33521, 33454, 33387, 33321, 33255, 33189,
    33124, 33059, 32994, 32929, 32864, 32800,
};

/* rsqrt_tab: 1/sqrt(d) in Q15 at the point of each interval where
 * 1 - d*y0^2 has equal and opposite values at both ends, two octaves:
 *   i <  128: d in [(128+i)/512, (129+i)/512), round(sqrt(2^40 / (257 + 2i)))
 *   i >= 128: d in [i/256, (i+1)/256),         round(sqrt(2^39 / (2i + 1)))
 * Max |1 - d*y0^2| <= 2^-8 + 2^-15. */
static const uint16_t rsqrt_tab[256] = {
    65408, 65155, 64905, 64658, 64414, 64172, 63933, 63696, 63463, 63232,
    63003, 62777, 62553, 62331, 62112, 61895, 61681, 61469, 61258, 61050,
    60845, 60641, 60439, 60239, 60041, 59845, 59651, 59459, 59269, 59081,
    58894, 58709, 58526, 58344, 58165, 57986, 57810, 57635, 57462, 57290,
    57120, 56951, 56784, 56618, 56453, 56291, 56129, 55969, 55810, 55653,
    55497, 55342, 55188, 55036, 54885, 54735, 54587, 54439, 54293, 54148,
    54004, 53862, 53720, 53580, 53440, 53302, 53165, 53029, 52894, 52760,
    52627, 52494, 52363, 52233, 52104, 51976, 51849, 51722, 51597, 51473,
    51349, 51226, 51104, 50984, 50863, 50744, 50626, 50508, 50391, 50275,
    50160, 50046, 49932, 49819, 49707, 49596, 49485, 49376, 49266, 49158,
    49050, 48943, 48837, 48731, 48627, 48522, 48419, 48316, 48214, 48112,
    48011, 47911, 47811, 47712, 47613, 47516, 47418, 47322, 47225, 47130,
    47035, 46941, 46847, 46754, 46661, 46569, 46477, 46386, 46251, 46072,
    45895, 45720, 45547, 45376, 45207, 45040, 44875, 44711, 44550, 44390,
    44232, 44075, 43920, 43767, 43615, 43465, 43316, 43169, 43024, 42879,
    42737, 42595, 42456, 42317, 42180, 42044, 41910, 41776, 41644, 41514,
    41384, 41256, 41129, 41003, 40878, 40754, 40631, 40510, 40390, 40270,
    40152, 40035, 39919, 39803, 39689, 39576, 39464, 39352, 39242, 39133,
    39024, 38916, 38810, 38704, 38599, 38494, 38391, 38289, 38187, 38086,
    37986, 37887, 37788, 37690, 37593, 37497, 37401, 37307, 37213, 37119,
    37027, 36935, 36843, 36753, 36663, 36573, 36485, 36397, 36309, 36222,
    36136, 36051, 35966, 35882, 35798, 35715, 35632, 35550, 35469, 35388,
    35307, 35228, 35148, 35070, 34991, 34914, 34837, 34760, 34684, 34608,
    34533, 34458, 34384, 34310, 34237, 34164, 34092, 34020, 33949, 33878,
    33807, 33737, 33668, 33599, 33530, 33461, 33393, 33326, 33259, 33192,
    33126, 33060, 32994, 32929, 32864, 32800,
};

/* y0 * (1 + q) in Q31, rounded half up, clamped to 2^32 - 1; shared tail
 * of recip/rsqrt. y0 is Q15 (< 2^16), q is Q(32 + qs) with |q| < 2^30.1.
 * c = y0 * q / 2^16 (Q(31 + qs)) from q = qh * 2^16 + ql: |y0 * qh| < 2^30.1
 * and y0 * ql < 2^32; the floor of the low part costs < 2^-(31+qs). */
static FX_INLINE uint32_t apply_correction(uint32_t y0, int32_t q, unsigned qs)
{
    int32_t c = (int32_t)y0 * asr32(q, 16) + (int32_t)((y0 * ((uint32_t)q & 0xFFFFu)) >> 16);
    int32_t cr = asr32(c + (1 << (qs - 1)), qs); /* Q31 */
    uint32_t base = y0 << 16;
    if (cr >= 0)
        return (uint32_t)cr > 0xFFFFFFFFu - base ? 0xFFFFFFFFu : base + (uint32_t)cr;
    return base - (0u - (uint32_t)cr);
}

uint32_t fx_recip_norm(uint32_t m)
{
    FX_ASSERT(m >= 0x80000000u);
    m |= 0x80000000u; /* out-of-range input stays defined with asserts off */
    uint32_t y0 = fx_recip_tab[(m >> 23) - 256u];
    /* d = m / 2^32. Exact residual e = 1 - d*y0 = (2^47 - m*y0) / 2^47 with
     * m*y0 = A*2^16 + B; |2^31 - A| <= 2^22 + 2^16 so *256 fits. Q39,
     * floor of B/256 makes e at most 2^-39 too large. */
    uint32_t A = (m >> 16) * y0, B = (m & 0xFFFFu) * y0;
    int32_t e = fx_s32(0x80000000u - A) * 256 - (int32_t)(B >> 8);
    /* e^2 from 15-bit halves of |e| (|e| < 2^30.01, so uh^2 < 2^31), Q39. */
    uint32_t u = abs32(e), uh = u >> 15, ul = u & 0x7FFFu;
    int32_t e2 = (int32_t)(((uh * uh) >> 9) + ((uh * ul) >> 23));
    /* e^3 needs only 9 good bits: Q33 * Q24 = Q57 -> Q39. */
    int32_t e3 = asr32((e2 >> 6) * asr32(e, 15), 18);
    /* 1/d = y0 / (1 - e) = y0 (1 + e + e^2 + e^3) + y0 e^4 / (1 - e):
     * truncation < 2^-35 relative. q is Q39; y0 * q / 2^16 is Q38. */
    return apply_correction(y0, e + e2 + e3, 7);
}

uint32_t fx_udiv30(uint32_t d)
{
    FX_ASSERT(d >= (1u << 14) && d < (1u << 16));
    d &= 0xFFFFu; /* out-of-range input stays defined with asserts off */
    d |= ((d >> 15) ^ 1u) << 14;
    return fx_udiv30_in(d);
}

uint32_t fx_rsqrt_norm(uint32_t m)
{
    FX_ASSERT(m >= 0x40000000u);
    m |= (~m >> 1) & 0x40000000u; /* sets bit 30 only when bit 31 is clear */
    uint32_t i = m >= 0x80000000u ? m >> 24 : (m >> 23) - 128u;
    uint32_t y0 = rsqrt_tab[i];
    uint32_t Y = y0 * y0; /* y0^2, Q30, < 2^32 */
    /* e = 1 - d*y0^2 = (2^62 - m*Y) / 2^62 in Q38, from four 16x16
     * products (3 floors: e at most 3 * 2^-38 too large). */
    uint32_t mh = m >> 16, ml = m & 0xFFFFu, Yh = Y >> 16, Yl = Y & 0xFFFFu;
    int32_t e = fx_s32(0x40000000u - mh * Yh) * 256 - (int32_t)((mh * Yl) >> 8) -
                (int32_t)((ml * Yh) >> 8) - (int32_t)((ml * Yl) >> 24);
    uint32_t u = abs32(e), uh = u >> 15, ul = u & 0x7FFFu;
    int32_t e2 = (int32_t)(((uh * uh) >> 8) + ((uh * ul) >> 22));   /* Q38 */
    int32_t e3 = asr32((e2 >> 7) * asr32(e, 15), 16);         /* Q31*Q23 -> Q38 */
    int32_t e4 = (int32_t)(((uint32_t)(e2 >> 7) * (uint32_t)(e2 >> 7)) >> 24);
    /* (1 - e)^-1/2 = 1 + e/2 + 3e^2/8 + 5e^3/16 + 35e^4/128 + O(63/256 e^5) */
    int32_t q = asr32(e, 1) + ((3 * e2) >> 3) + asr32(5 * e3, 4) + ((35 * e4) >> 7);
    return apply_correction(y0, q, 6); /* Q15 * Q38 / 2^16 = Q37 */
}

q16_16_t fx_recip(q16_16_t x)
{
    if (x == 0)
        return Q16_MAX;
    uint32_t ux = abs32(x);
    int s = clz32(ux);
    /* r ~ 2^63 / (ux * 2^s); 2^32 / ux = r / 2^k, k = 31 - s */
    uint32_t r = fx_recip_norm(ux << s);
    unsigned k = 31u - (unsigned)s;
    uint32_t q = k ? (r >> k) + ((r >> (k - 1)) & 1u) : r; /* half up, no overflow */
    if (x > 0)
        return q > (uint32_t)INT32_MAX ? INT32_MAX : (int32_t)q;
    return q >= 0x80000000u ? INT32_MIN : -(int32_t)q;
}

q16_16_t fx_rsqrt(q16_16_t x)
{
    if (x <= 0)
        return Q16_MAX;
    uint32_t ux = (uint32_t)x;
    unsigned t = (unsigned)clz32(ux) >> 1; /* 0..15; ux << 2t in [2^30, 2^32) */
    /* r ~ 2^(47-t) / sqrt(x); 2^24 / sqrt(x) = r / 2^(23-t), shift 8..23 */
    uint32_t r = fx_rsqrt_norm(ux << (2 * t));
    unsigned k = 23u - t;
    return (q16_16_t)((r >> k) + ((r >> (k - 1)) & 1u));
}

/* ------------------------------------------------------------------ */
/* sin / cos                                                           */

/* Angles inside are in Q17 degrees (2^-17 degree units) so half angles of
 * Q16.16 inputs are exact. */
#define DEG17_45 5898240u
#define DEG17_90 11796480u
#define DEG17_360 47185920
#define DEG16_360 23592960
/* round(pi / 180 * 2^-17 * 2^32 * 2^30): Q17 degrees -> Q32 radians, <<30 */
#define RAD_Q17 614083138197ull

/* Taylor coefficients 1/n! in Q32 (their rounding errors times the powers
 * of z <= 0.617 they multiply are < 2^-33). */
#define SIN_C3 715827883u
#define SIN_C5 35791394u
#define SIN_C7 852176u
#define SIN_C9 11836u
#define SIN_C11 108u
#define COS_C2 2147483648u
#define COS_C4 178956971u
#define COS_C6 5965232u
#define COS_C8 106522u
#define COS_C10 1184u
#define COS_C12 9u

/* sin and cos of a in [0, 45] degrees (Q17), rounded to Q30.
 * x = a in radians, Q32 (x <= pi/4 < 1), z = x^2. Truncating the series
 * after x^11 (sin) and x^12 (cos) leaves < 1e-11. Each Horner value is
 * positive, so the evaluation is unsigned Q32 with rounded products. */
static void sincos_octant(uint32_t a, int32_t *s, int32_t *c)
{
    uint32_t x = (uint32_t)(((uint64_t)a * RAD_Q17 + (1u << 29)) >> 30);
    uint32_t z = mulhi_round_sz(x, x);
    uint32_t p = SIN_C9 - mulhi_round_sz(z, SIN_C11);
    p = SIN_C7 - mulhi_round_sz(z, p);
    p = SIN_C5 - mulhi_round_sz(z, p);
    p = SIN_C3 - mulhi_round_sz(z, p);
    uint32_t sv = x - mulhi_round_sz(mulhi_round_sz(x, z), p);
    uint32_t q = COS_C10 - mulhi_round_sz(z, COS_C12);
    q = COS_C8 - mulhi_round_sz(z, q);
    q = COS_C6 - mulhi_round_sz(z, q);
    q = COS_C4 - mulhi_round_sz(z, q);
    q = COS_C2 - mulhi_round_sz(z, q);
    uint64_t cv = ((uint64_t)1 << 32) - mulhi_round_sz(z, q);
    *s = (int32_t)((sv + 2u) >> 2);
    *c = (int32_t)((cv + 2u) >> 2);
}

/* a in [0, 360) degrees, Q17 */
static void sincos_q17(uint32_t a, q2_30_t *s_out, q2_30_t *c_out)
{
    uint32_t quad = 0;
    int32_t s, c;
    while (a >= DEG17_90) { /* at most 3 steps */
        a -= DEG17_90;
        quad++;
    }
    if (a <= DEG17_45) {
        sincos_octant(a, &s, &c);
    } else {
        sincos_octant(DEG17_90 - a, &c, &s);
    }
    switch (quad) {
    case 0: *s_out = s; *c_out = c; break;
    case 1: *s_out = c; *c_out = -s; break;
    case 2: *s_out = -s; *c_out = -c; break;
    default: *s_out = -c; *c_out = s; break;
    }
}

/* v mod m in [0, m) for m > 0, by an unsigned division (the signed one is
 * 192 more bytes of library code on Cortex-M0): for v < 0, -v - 1 =
 * k m + r gives v = -(k + 1) m + (m - 1 - r). */
static FX_OUTLINE uint32_t mod_pos(int32_t v, uint32_t m)
{
    return v >= 0 ? (uint32_t)v % m : m - 1u - (uint32_t)(-(v + 1)) % m;
}

void fx_sincos_deg(q16_16_t deg, q2_30_t *sin_out, q2_30_t *cos_out)
{
    sincos_q17(mod_pos(deg, DEG16_360) * 2u, sin_out, cos_out);
}

void fx_sincos_half_deg(q16_16_t deg, q2_30_t *sin_out, q2_30_t *cos_out)
{
    sincos_q17(mod_pos(deg, DEG17_360), sin_out, cos_out);
}

q2_30_t fx_sin_deg(q16_16_t deg)
{
    q2_30_t s, c;
    fx_sincos_deg(deg, &s, &c);
    return s;
}

q2_30_t fx_cos_deg(q16_16_t deg)
{
    q2_30_t s, c;
    fx_sincos_deg(deg, &s, &c);
    return c;
}

/* ------------------------------------------------------------------ */
/* x^a = 2^-(a * L), L = -log2(x)                                      */

/* log2 stage. x/2^16 = w * 2^-s with w = W/2^16 in [1/2, 1); i = top 6
 * bits of w. log_r_tab[i] = round(2^31 / W_mid) ~ 1/w (Q15), so that
 * z = w*R - 1 is exact and |z| <= 2^-7; the last entry is exactly 1 so
 * that -log2(w) keeps its relative precision as w -> 1.
 * log_lambda_tab[i] = round(2^32 * log2(R / 2^15)), Q32; the last is 0. */
static const uint16_t log_r_tab[64] = {
    65028, 64035, 63072, 62138, 61231, 60350, 59494, 58662, 57852, 57065,
    56299, 55554, 54828, 54120, 53431, 52759, 52103, 51464, 50840, 50231,
    49637, 49056, 48489, 47935, 47393, 46864, 46346, 45839, 45344, 44859,
    44384, 43919, 43464, 43019, 42582, 42154, 41734, 41323, 40920, 40525,
    40137, 39756, 39383, 39017, 38657, 38304, 37958, 37617, 37283, 36954,
    36631, 36314, 36003, 35696, 35395, 35099, 34808, 34521, 34239, 33962,
    33689, 33421, 33157, 32768,
};
static const uint32_t log_lambda_tab[64] = {
    4246749556u, 4151399608u, 4057507406u, 3965063069u, 3873951513u, 3784150302u,
    3695632780u, 3608367975u, 3522213409u, 3437341956u, 3353603565u, 3271060716u,
    3189551067u, 3109016096u, 3029624396u, 2951199158u, 2873671660u, 2797209006u,
    2721619457u, 2646947010u, 2573236467u, 2500280773u, 2428245147u, 2357042884u,
    2286582034u, 2217029811u, 2148158854u, 2080000911u, 2012724938u, 1946091943u,
    1880130834u, 1814871009u, 1750342332u, 1686575110u, 1623309053u, 1560713440u,
    1498666913u, 1437342483u, 1376616581u, 1316512983u, 1256901424u, 1197801906u,
    1139392084u, 1081538193u, 1024100851u, 967258576u, 911032823u, 855115861u,
    799853184u, 744931641u, 690533957u, 636678358u, 583383285u, 530320220u,
    477849278u, 425812967u, 374226091u, 322924145u, 272098831u, 221765484u,
    171755677u, 122266041u, 73125509u, 0u,
};
/* exp2_tab[j] = round(2^31 * 2^(-j/64)), Q31 */
static const uint32_t exp2_tab[64] = {
    2147483648u, 2124350982u, 2101467502u, 2078830522u, 2056437387u, 2034285470u,
    2012372174u, 1990694927u, 1969251188u, 1948038440u, 1927054196u, 1906295993u,
    1885761398u, 1865448001u, 1845353420u, 1825475297u, 1805811301u, 1786359126u,
    1767116489u, 1748081133u, 1729250827u, 1710623359u, 1692196547u, 1673968228u,
    1655936265u, 1638098541u, 1620452965u, 1602997467u, 1585730000u, 1568648537u,
    1551751076u, 1535035634u, 1518500250u, 1502142985u, 1485961921u, 1469955159u,
    1454120821u, 1438457051u, 1422962010u, 1407633882u, 1392470869u, 1377471191u,
    1362633090u, 1347954824u, 1333434672u, 1319070932u, 1304861917u, 1290805962u,
    1276901417u, 1263146652u, 1249540052u, 1236080024u, 1222764986u, 1209593378u,
    1196563654u, 1183674286u, 1170923762u, 1158310587u, 1145833280u, 1133490379u,
    1121280436u, 1109202018u, 1097253708u, 1085434106u,
};
#define INV_LN2_Q30 1549082005 /* round(2^30 / ln 2) */
#define INV_LN2_Q15 47274      /* round(2^15 / ln 2) */
#define LN2_Q16 45426u         /* round(2^16 * ln 2) */

/* Error budget (result y = 2^-t, t = a*L): dy = y ln2 dt and
 * max_t (t 2^-t) = 1/(e ln2), so a relative error eps of L costs at most
 * eps/e of y whatever a is: L is kept to ~2^-22 relative, 2^-f to ~2^-20,
 * and the final rounding dominates. */
uint32_t fx_pow_unit(uint32_t x_q16, q16_16_t a)
{
    if (a <= 0 || x_q16 >= 65536u)
        return 65536u; /* x^0 = 1 (0^0 too), 1^a = 1; x > 1 taken as 1 */
    if (x_q16 == 0)
        return 0;
    unsigned s = (unsigned)clz32(x_q16) - 16u; /* 0..15 */
    uint32_t w = x_q16 << s;                   /* [2^15, 2^16) */
    uint32_t i = (w >> 9) - 64u;
    int32_t z = fx_s32(w * log_r_tab[i] - 0x80000000u); /* Q31, |z| <= 2^24 */
    /* -log2(1 + z) = -z g, g = (1 - z/2 + z^2/3) / ln2 (next term z^3/4:
     * < 2^-23 relative). g = 1/ln2 + du/ln2 with du = -z/2 + z^2/3 small. */
    int32_t zs = asr32(z, 9); /* Q22, |zs| <= 2^15 */
    uint32_t zz = (uint32_t)(zs * zs); /* Q44 */
    int32_t du = -asr32(z, 2) + (int32_t)(((zz >> 14) * 21845u) >> 16); /* Q30 */
    int32_t g = INV_LN2_Q30 + asr32(asr32(du, 7) * INV_LN2_Q15, 8); /* Q30 */
    uint64_t h = umul64(abs32(z), (uint32_t)g); /* |z| g, Q61 */
    uint64_t l = (uint64_t)log_lambda_tab[i] << 29;  /* -log2(w), Q61, > 2^-16 */
    l = z < 0 ? l + h : l - h;
    /* L = s + l, Q59, in [2^43, 2^63]; normalise to a 32-bit mantissa.
     * (Variable 64-bit shifts are library calls on M0: use 32-bit halves.) */
    uint64_t L = ((uint64_t)s << 59) + (l >> 2);
    uint32_t lh = (uint32_t)(L >> 32), ll = (uint32_t)L;
    unsigned e = (unsigned)clz32(lh); /* 0..20 */
    uint32_t lm = e ? (lh << e) | (ll >> (32u - e)) : lh;
    /* t = a/2^16 * L/2^59 = a * lm / 2^(43+e); Q32 as n.f */
    uint64_t p = umul64((uint32_t)a, lm);
    uint32_t ph = (uint32_t)(p >> 32), pl = (uint32_t)p;
    unsigned sh = 11u + e; /* 11..31 */
    uint32_t n = ph >> sh;
    if (n >= 17)
        return 0; /* y <= 2^-17 = half an LSB */
    uint32_t f = (pl >> sh) | (ph << (32u - sh));
    /* 2^-f = 2^(-j/64) * 2^-dl, dl < 1/64; 1 - 2^-dl = v - v^2/2 + v^3/6,
     * v = dl ln2 < 0.0109 (next term < 6e-10) */
    uint32_t v = ((f & 0x03FFFFFFu) >> 10) * LN2_Q16; /* Q38 */
    uint32_t vh = v >> 16;                             /* Q22 */
    uint32_t vs = v >> 22;                             /* Q16 */
    uint32_t q = v - ((vh * vh) >> 7) + ((((vs * vs * vs) >> 14) * 43691u) >> 14);
    uint32_t E = exp2_tab[f >> 26];
    uint32_t y = E - ((((E >> 15) * (q >> 17)) + 32u) >> 6); /* Q31 */
    sh = 15u + n; /* y / 2^(15+n) in Q16, rounded half up */
    return (y >> sh) + ((y >> (sh - 1)) & 1u);
}
