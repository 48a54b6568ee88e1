/*
 * fixel vectors and matrices: see include/fixel/vecmat.h.
 *
 * Sums of products are exact: each int32 x int32 product (|p| <= 2^62) is
 * split into p = 4 * floor(p / 4) + (p mod 4), so four of them add up in
 * int64 without overflow, and the sum is rounded once (half up) and
 * saturated. Rotations are composed from the Q2.30 sines and cosines and
 * rounded to Q16.16 once per entry.
 */
#include <errno.h>
#include <string.h>

#include "fixel/vecmat.h"

/* ------------------------------------------------------------------ */
/* Exact accumulation                                                  */

typedef struct acc {
    int64_t hi; /* sum of floor(p / 4): |hi| <= 4 * 2^60 */
    uint32_t lo; /* sum of p mod 4: <= 12 */
} acc_t;

static inline void acc_mac(acc_t *acc, int32_t a, int32_t b)
{
    int64_t p = fx_smul64(a, b);
    acc->hi += fx_asr64(p, 2);
    acc->lo += (uint32_t)((uint64_t)p & 3u);
}

/* acc -= a * b */
static inline void acc_msub(acc_t *acc, int32_t a, int32_t b)
{
    int64_t p = -fx_smul64(a, b); /* |a * b| <= 2^62: negation is safe */
    acc->hi += fx_asr64(p, 2);
    acc->lo += (uint32_t)((uint64_t)p & 3u);
}

/* round(sum / 2^s) half up, saturated to int32; 2 <= s <= 62.
 * floor((4 hi + lo + 2^(s-1)) / 2^s) = floor((hi + floor((lo + 2^(s-1)) / 4)) / 2^(s-2))
 * because 2^s is a multiple of 4. */
static inline int32_t acc_round(acc_t acc, unsigned s)
{
    uint64_t c = ((uint64_t)acc.lo + ((uint64_t)1 << (s - 1))) >> 2;
    return fx_sat32(fx_asr64(acc.hi + (int64_t)c, s - 2));
}

static inline acc_t acc_zero(void)
{
    acc_t a = {0, 0};
    return a;
}

/* round(v / 2^s) half up for any int64 v (no overflow near INT64_MAX), s >= 1 */
static inline int64_t round_shift(int64_t v, unsigned s)
{
    return fx_asr64(fx_asr64(v, s - 1) + 1, 1);
}

/* round(num / den) to nearest, ties away from zero; den != 0, |num| < 2^63,
 * |den| < 2^63. floor((|num| + floor(|den| / 2)) / |den|) is q + 1 exactly
 * when the remainder r of q = floor(|num| / |den|) is at least |den| -
 * floor(|den| / 2); one signed 64-bit division of the magnitudes (the
 * rasterizer links that one; the unsigned one would add 472 bytes of
 * library code to the minimal configurations), no sum that could pass
 * 2^63. */
static int64_t div_round(int64_t num, int64_t den)
{
    const int64_t un = num < 0 ? -num : num, ud = den < 0 ? -den : den;
    const int64_t q = un / ud, r = un % ud;
    const int64_t qr = q + (r >= ud - (ud >> 1));
    return (num < 0) != (den < 0) ? -qr : qr;
}

/* Q2.30 -> Q16.16, half up */
static inline q16_16_t q30_to_q16(int32_t v)
{
    return (q16_16_t)round_shift(v, 14);
}

/* ------------------------------------------------------------------ */
/* Vectors                                                             */

fx_vec3_t fx_vec3(q16_16_t x, q16_16_t y, q16_16_t z)
{
    fx_vec3_t v = {x, y, z};
    return v;
}

fx_vec3_t fx_vec3_add(fx_vec3_t a, fx_vec3_t b)
{
    return fx_vec3(fx_sat32((int64_t)a.x + b.x), fx_sat32((int64_t)a.y + b.y),
                   fx_sat32((int64_t)a.z + b.z));
}

fx_vec3_t fx_vec3_sub(fx_vec3_t a, fx_vec3_t b)
{
    return fx_vec3(fx_sat32((int64_t)a.x - b.x), fx_sat32((int64_t)a.y - b.y),
                   fx_sat32((int64_t)a.z - b.z));
}

fx_vec3_t fx_vec3_scale(fx_vec3_t a, q16_16_t s)
{
    return fx_vec3(fx_mul(a.x, s), fx_mul(a.y, s), fx_mul(a.z, s));
}

q16_16_t fx_vec3_dot(fx_vec3_t a, fx_vec3_t b)
{
    acc_t acc = acc_zero();
    acc_mac(&acc, a.x, b.x);
    acc_mac(&acc, a.y, b.y);
    acc_mac(&acc, a.z, b.z);
    return acc_round(acc, 16);
}

fx_vec3_t fx_vec3_cross(fx_vec3_t a, fx_vec3_t b)
{
    acc_t x = acc_zero(), y = acc_zero(), z = acc_zero();
    acc_mac(&x, a.y, b.z);
    acc_msub(&x, a.z, b.y);
    acc_mac(&y, a.z, b.x);
    acc_msub(&y, a.x, b.z);
    acc_mac(&z, a.x, b.y);
    acc_msub(&z, a.y, b.x);
    return fx_vec3(acc_round(x, 16), acc_round(y, 16), acc_round(z, 16));
}

static inline uint64_t sq64(int32_t v)
{
    uint32_t u = v < 0 ? 0u - (uint32_t)v : (uint32_t)v;
    return fx_umul64(u, u);
}

/* Sum of squares of three int32: <= 3 * 2^62 < 2^64. */
static inline uint64_t sumsq(int32_t x, int32_t y, int32_t z)
{
    return sq64(x) + sq64(y) + sq64(z);
}

q16_16_t fx_vec3_length(fx_vec3_t a)
{
    /* |a| * 2^16 = sqrt(sum of raw^2) */
    uint32_t r = fx_isqrt64(sumsq(a.x, a.y, a.z));
    return r > (uint32_t)INT32_MAX ? INT32_MAX : (q16_16_t)r;
}

/* v / |v| with `frac` fractional bits (16 or 30) for a non-zero int32
 * vector. S = sum of squares is shifted by an even 2j into [2^62, 2^64),
 * r = fx_rsqrt_norm(top 32 bits) ~ 2^63 / (sqrt(S) 2^j), so
 * v_i 2^frac / sqrt(S) = v_i r / 2^(63 - j - frac). The truncated low word
 * and r cost < 1.3 * 2^-31 relative; rounding adds 0.5 LSB. */
static void unit_vec(const int32_t v[3], unsigned frac, int32_t out[3])
{
    uint64_t S = sumsq(v[0], v[1], v[2]);
    unsigned j = (unsigned)fx_clz64(S) >> 1;
    uint32_t r = fx_rsqrt_norm((uint32_t)((S << (2 * j)) >> 32));
    unsigned sh = 63u - j - frac; /* frac 16: 16..47, frac 30: 2..33 */
    for (int i = 0; i < 3; i++)
        out[i] = (int32_t)round_shift(fx_smul64_u(v[i], r), sh);
}

fx_vec3_t fx_vec3_normalize(fx_vec3_t a)
{
    if (a.x == 0 && a.y == 0 && a.z == 0)
        return a;
    int32_t v[3] = {a.x, a.y, a.z}, u[3];
    unit_vec(v, 16, u);
    return fx_vec3(u[0], u[1], u[2]);
}

/* Unit vector in Q2.30 of an int64 vector (not zero): shifted right until
 * every component fits 31 bits, which keeps >= 30 significant bits. */
static void unit_vec64(const int64_t v[3], int32_t out[3])
{
    uint64_t mx = 0;
    for (int i = 0; i < 3; i++) {
        uint64_t u = v[i] < 0 ? 0u - (uint64_t)v[i] : (uint64_t)v[i];
        if (u > mx)
            mx = u;
    }
    unsigned bits = 64u - (unsigned)fx_clz64(mx), sh = bits > 31 ? bits - 31 : 0;
    int32_t w[3];
    for (int i = 0; i < 3; i++)
        w[i] = (int32_t)fx_asr64(v[i], sh);
    unit_vec(w, 30, out);
}

/* ------------------------------------------------------------------ */
/* Matrices                                                            */

void fx_mat4_identity(fx_mat4_t *out)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            out->m[i][j] = i == j ? Q16_ONE : 0;
}

void fx_mat4_mul(fx_mat4_t *out, const fx_mat4_t *a, const fx_mat4_t *b)
{
    fx_mat4_t t;
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++) {
            acc_t acc = acc_zero();
            for (int k = 0; k < 4; k++)
                acc_mac(&acc, a->m[i][k], b->m[k][j]);
            t.m[i][j] = acc_round(acc, 16);
        }
    }
    *out = t;
}

void fx_mat4_translate(fx_mat4_t *out, fx_vec3_t t)
{
    fx_mat4_identity(out);
    out->m[0][3] = t.x;
    out->m[1][3] = t.y;
    out->m[2][3] = t.z;
}

void fx_mat4_scale(fx_mat4_t *out, fx_vec3_t s)
{
    fx_mat4_identity(out);
    out->m[0][0] = s.x;
    out->m[1][1] = s.y;
    out->m[2][2] = s.z;
}

/* Rotation by deg about axis `axis` (0 x, 1 y, 2 z), right-handed. */
static void rotate_axis(fx_mat4_t *out, q16_16_t deg, int axis)
{
    q2_30_t s30, c30;
    fx_sincos_deg(deg, &s30, &c30);
    q16_16_t s = q30_to_q16(s30), c = q30_to_q16(c30);
    int a = (axis + 1) % 3, b = (axis + 2) % 3; /* x: (y, z), y: (z, x), z: (x, y) */
    fx_mat4_identity(out);
    out->m[a][a] = c;
    out->m[a][b] = -s;
    out->m[b][a] = s;
    out->m[b][b] = c;
}

void fx_mat4_rotate_x(fx_mat4_t *out, q16_16_t deg) { rotate_axis(out, deg, 0); }
void fx_mat4_rotate_y(fx_mat4_t *out, q16_16_t deg) { rotate_axis(out, deg, 1); }
void fx_mat4_rotate_z(fx_mat4_t *out, q16_16_t deg) { rotate_axis(out, deg, 2); }

/* round(a * b / 2^30) for Q2.30 factors (|a * b| <= 2^60) */
static inline int32_t mul30(int32_t a, int32_t b)
{
    return (int32_t)round_shift(fx_smul64(a, b), 30);
}

/* R = Rz(rz) * Ry(ry) * Rx(rx) in Q2.30, closed form:
 *   [ cz cy   cz sy sx - sz cx   cz sy cx + sz sx ]
 *   [ sz cy   sz sy sx + cz cx   sz sy cx - cz sx ]
 *   [ -sy     cy sx              cy cx            ]
 * sin/cos are within 1 LSB of Q2.30 and every product rounds once (the
 * inner cz sy / sz sy too): each entry is within 7 LSB of Q2.30 of the
 * exact rotation (3 factors of 1 LSB + 0.5 + 0.5, plus 2 + 0.5 for the
 * second term; measured 1.3). */
static void rotation_q30(fx_vec3_t deg, int32_t r[3][3])
{
    q2_30_t sx, cx, sy, cy, sz, cz;
    fx_sincos_deg(deg.x, &sx, &cx);
    fx_sincos_deg(deg.y, &sy, &cy);
    fx_sincos_deg(deg.z, &sz, &cz);
    int32_t czsy = mul30(cz, sy), szsy = mul30(sz, sy);
    r[0][0] = mul30(cz, cy);
    r[0][1] = (int32_t)round_shift(fx_smul64(czsy, sx) - fx_smul64(sz, cx), 30);
    r[0][2] = (int32_t)round_shift(fx_smul64(czsy, cx) + fx_smul64(sz, sx), 30);
    r[1][0] = mul30(sz, cy);
    r[1][1] = (int32_t)round_shift(fx_smul64(szsy, sx) + fx_smul64(cz, cx), 30);
    r[1][2] = (int32_t)round_shift(fx_smul64(szsy, cx) - fx_smul64(cz, sx), 30);
    r[2][0] = -sy;
    r[2][1] = mul30(cy, sx);
    r[2][2] = mul30(cy, cx);
}

void fx_mat4_object(fx_mat4_t *out, fx_vec3_t scale, fx_vec3_t rotate_deg, fx_vec3_t translate)
{
    int32_t r[3][3];
    const q16_16_t s[3] = {scale.x, scale.y, scale.z};
    const q16_16_t t[3] = {translate.x, translate.y, translate.z};
    rotation_q30(rotate_deg, r);
    fx_mat4_identity(out);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) /* (R S)_ij = R_ij s_j, Q30 * Q16 -> Q16 */
            out->m[i][j] = fx_sat32(round_shift(fx_smul64(r[i][j], s[j]), 30));
        out->m[i][3] = t[i];
    }
}

int fx_mat4_normal(fx_mat4_t *out, fx_vec3_t scale, fx_vec3_t rotate_deg)
{
    const q16_16_t s[3] = {scale.x, scale.y, scale.z};
    int32_t r[3][3];
    if (s[0] == 0 || s[1] == 0 || s[2] == 0)
        return -EINVAL;
    rotation_q30(rotate_deg, r);
    fx_mat4_identity(out);
    /* (R S^-1)_ij = R_ij / s_j: raw = R30 * 2^-30 * 2^16 / (s_raw 2^-16) = 4 R30 / s_raw */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out->m[i][j] = fx_sat32(div_round((int64_t)r[i][j] * 4, s[j]));
    return 0;
}

int fx_mat4_look_at(fx_mat4_t *out, fx_vec3_t eye, fx_vec3_t target, fx_vec3_t up)
{
    int64_t d[3] = {(int64_t)target.x - eye.x, (int64_t)target.y - eye.y,
                    (int64_t)target.z - eye.z};
    int32_t upv[3] = {up.x, up.y, up.z};
    int32_t f[3], u[3], s[3], v[3];
    if (d[0] == 0 && d[1] == 0 && d[2] == 0)
        return -EINVAL;
    if (up.x == 0 && up.y == 0 && up.z == 0)
        return -EINVAL;
    unit_vec64(d, f);
    unit_vec(upv, 30, u);
    /* s = f x up, Q60; |s| = sin(angle(f, up)). Parallel (within the
     * rounding of f and up) when every component is < 2^-16. */
    int64_t sv[3] = {fx_smul64(f[1], u[2]) - fx_smul64(f[2], u[1]),
                     fx_smul64(f[2], u[0]) - fx_smul64(f[0], u[2]),
                     fx_smul64(f[0], u[1]) - fx_smul64(f[1], u[0])};
    const int64_t tiny = (int64_t)1 << 44;
    if (sv[0] < tiny && sv[0] > -tiny && sv[1] < tiny && sv[1] > -tiny && sv[2] < tiny &&
        sv[2] > -tiny)
        return -EINVAL;
    unit_vec64(sv, s);
    /* v = s x f: unit because s is a unit vector orthogonal to f */
    v[0] = (int32_t)round_shift(fx_smul64(s[1], f[2]) - fx_smul64(s[2], f[1]), 30);
    v[1] = (int32_t)round_shift(fx_smul64(s[2], f[0]) - fx_smul64(s[0], f[2]), 30);
    v[2] = (int32_t)round_shift(fx_smul64(s[0], f[1]) - fx_smul64(s[1], f[0]), 30);
    const int32_t *rows[3] = {s, v, f};
    fx_mat4_identity(out);
    for (int i = 0; i < 3; i++) {
        int64_t t;
        for (int j = 0; j < 3; j++) {
            q16_16_t e = q30_to_q16(rows[i][j]);
            out->m[i][j] = i == 2 ? -e : e; /* third row is -f */
        }
        /* translation -R eye with the rounded rows R actually stored, so
         * that M eye is exactly the origin (one rounding, <= 0.5 LSB):
         * |R_ij| <= 2^16 + 1, so the sum is below 2^49, exact in int64 */
        t = fx_smul64(out->m[i][0], eye.x) + fx_smul64(out->m[i][1], eye.y) + fx_smul64(out->m[i][2], eye.z);
        out->m[i][3] = fx_sat32(fx_asr64((1 << 15) - t, 16));
    }
    return 0;
}

int fx_mat4_perspective(fx_mat4_t *out, q16_16_t fovy_deg, int width, int height,
                        q16_16_t near_z, q16_16_t far_z)
{
    if (fovy_deg <= 0 || fovy_deg >= Q16_INT(180) || width < 1 || height < 1 || near_z <= 0 ||
        far_z <= near_z)
        return -EINVAL;
    q2_30_t s, c;
    fx_sincos_half_deg(fovy_deg, &s, &c); /* s > 0, c > 0 */
    /* f = cot(fovy / 2) = c / s; m00 = f / aspect = f * height / width */
    int64_t f = div_round((int64_t)c * 65536, s);
    int64_t fx;
    if (height < (1 << 17)) /* c * 2^16 * height < 2^63, s * width < 2^61 */
        fx = div_round(fx_smul64(c, height) * 65536, fx_smul64(s, width));
    else
        fx = div_round((f > INT32_MAX ? INT32_MAX : f) * (int64_t)height, width);
    memset(out, 0, sizeof *out); /* no local matrix copied out: code size */
    out->m[0][0] = fx_sat32(fx);
    out->m[1][1] = fx_sat32(f);
    /* (far + near) / (near - far), and 2 far near / (near - far) whose raw
     * value is 2 far_raw near_raw / (near_raw - far_raw) (< 2^63). */
    out->m[2][2] = fx_sat32(div_round(((int64_t)far_z + near_z) * 65536, (int64_t)near_z - far_z));
    out->m[2][3] = fx_sat32(div_round(fx_smul64(far_z, near_z) * 2, (int64_t)near_z - far_z));
    out->m[3][2] = -Q16_ONE;
    return 0;
}

fx_vec4_t fx_mat4_apply(const fx_mat4_t *m, fx_vec3_t p)
{
    int32_t r[4];
    for (int i = 0; i < 4; i++) {
        acc_t acc = acc_zero();
        acc_mac(&acc, m->m[i][0], p.x);
        acc_mac(&acc, m->m[i][1], p.y);
        acc_mac(&acc, m->m[i][2], p.z);
        acc.hi += (int64_t)m->m[i][3] * (Q16_ONE / 4); /* acc_mac(m[i][3], 2^16): exact quarter, no rest */
        r[i] = acc_round(acc, 16);
    }
    fx_vec4_t v = {r[0], r[1], r[2], r[3]};
    return v;
}

/* One row of fx_mat4_apply_rows: round(m0 x + m1 y + m2 z + m3 2^16) at
 * 2^16, half up, saturated; |m_j| <= 2^31, |p_j| <= 2^29 (each product
 * below 2^60, the sum below 2^62: one exact int64 sum). */
#if defined(__ARM_ARCH_6M__)
/* In Thumb-1: the three products as in fx_smul64 (src/fixed.c: four
 * 16 x 16 products each, the cross ones added at 2^16; none for a zero
 * entry, as a camera along an axis plane gives four), accumulated in
 * r6 (low word) and r7 (high), then shifted and saturated. FX_ROW_MAC(OFF):
 * r0 the row, r1 the point, OFF the byte offset of both factors. */
#define FX_ROW_MAC(off)                                                          \
    "    ldr r4, [r0, #" off "]\n"                                              \
    "    cmp r4, #0\n"                  /* a zero entry (axis-aligned views) */ \
    "    beq 2f\n"                                                              \
    "    ldr r5, [r1, #" off "]\n"                                              \
    "    uxth r2, r4\n"                 /* al */                                \
    "    asrs r4, r4, #16\n"            /* ah */                                \
    "    uxth r3, r5\n"                 /* bl */                                \
    "    asrs r5, r5, #16\n"            /* bh */                                \
    "    mov ip, r2\n"                                                          \
    "    muls r2, r5, r2\n"             /* al bh */                             \
    "    muls r5, r4, r5\n"             /* ah bh */                             \
    "    adds r7, r7, r5\n"                                                     \
    "    muls r4, r3, r4\n"             /* ah bl */                             \
    "    mov r5, ip\n"                                                          \
    "    muls r5, r3, r5\n"             /* al bl, below 2^32 */                 \
    "    movs r3, #0\n"                                                         \
    "    adds r6, r6, r5\n"                                                     \
    "    adcs r7, r7, r3\n"                                                     \
    "    lsls r5, r4, #16\n"                                                    \
    "    asrs r4, r4, #16\n"                                                    \
    "    adds r6, r6, r5\n"                                                     \
    "    adcs r7, r7, r4\n"                                                     \
    "    lsls r5, r2, #16\n"                                                    \
    "    asrs r2, r2, #16\n"                                                    \
    "    adds r6, r6, r5\n"                                                     \
    "    adcs r7, r7, r2\n"                                                     \
    "2:\n"
int32_t fx_mat4_row_q16(const int32_t row[4], const int32_t p[3]);
__asm__(".pushsection .text.fx_mat4_row_q16,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".code 16\n"
        ".balign 2\n"
        ".global fx_mat4_row_q16\n"
        ".type fx_mat4_row_q16, %function\n"
        ".thumb_func\n"
        "fx_mat4_row_q16:\n"
        "    push {r4, r5, r6, r7, lr}\n"
        "    ldr r2, [r0, #12]\n"          /* m3 2^16 + 2^15 (the rounding) */
        "    lsls r6, r2, #16\n"
        "    asrs r7, r2, #16\n"
        "    movs r3, #1\n"
        "    lsls r3, r3, #15\n"
        "    adds r6, r6, r3\n"
        "    movs r3, #0\n"
        "    adcs r7, r7, r3\n"
        FX_ROW_MAC("0") FX_ROW_MAC("4") FX_ROW_MAC("8")
        "    lsrs r0, r6, #16\n"           /* the sum / 2^16: r1 high, r0 low */
        "    lsls r2, r7, #16\n"
        "    orrs r0, r0, r2\n"
        "    asrs r1, r7, #16\n"
        "    asrs r2, r0, #31\n"
        "    cmp r1, r2\n"
        "    bne 1f\n"
        "    pop {r4, r5, r6, r7, pc}\n"
        "1:  movs r0, #1\n"                /* saturated: INT32_MAX or, negative, INT32_MIN */
        "    lsls r0, r0, #31\n"
        "    subs r0, r0, #1\n"
        "    asrs r1, r1, #31\n"
        "    eors r0, r0, r1\n"
        "    pop {r4, r5, r6, r7, pc}\n"
        ".size fx_mat4_row_q16, . - fx_mat4_row_q16\n"
        ".popsection\n");
#undef FX_ROW_MAC
#else
static inline int32_t fx_mat4_row_q16(const int32_t row[4], const int32_t p[3])
{
    int64_t sum = fx_smul64(row[0], p[0]) + fx_smul64(row[1], p[1]) + fx_smul64(row[2], p[2]) +
                  (int64_t)row[3] * Q16_ONE;
    return fx_sat32(fx_asr64(sum + (1 << 15), 16));
}
#endif

fx_vec4_t fx_mat4_apply_rows(const fx_mat4_t *m, fx_vec3_t p, unsigned rows)
{
    const int32_t lim = (int32_t)1 << 29;
    int32_t r[4];
    r[0] = r[1] = r[2] = r[3] = 0; /* not an initialiser: Cortex-M0 -Os calls memset for it */
    if (p.x > lim || p.x < -lim || p.y > lim || p.y < -lim || p.z > lim || p.z < -lim) {
        fx_vec4_t all = fx_mat4_apply(m, p);
        fx_vec4_t out = {rows & 1u ? all.x : 0, rows & 2u ? all.y : 0, rows & 4u ? all.z : 0,
                         rows & 8u ? all.w : 0};
        return out;
    }
    /* |m_ij| <= 2^31, |p_j| <= 2^29: each product below 2^60, the sum with
     * the translation (below 2^47) below 2^62: one int64 sum, exact, then
     * fx_mat4_apply's rounding (half up, saturated) */
    const int32_t pv[3] = {p.x, p.y, p.z};
    for (int i = 0; i < 4; i++)
        if (rows >> i & 1u)
            r[i] = fx_mat4_row_q16(m->m[i], pv);
    fx_vec4_t v = {r[0], r[1], r[2], r[3]};
    return v;
}

fx_vec4_t fx_mat4_apply_world(const fx_mat4_t *m, fx_vec3_t p)
{
    return fx_mat4_apply_rows(m, p, 0xFu);
}

int fx_mat4_is_translation(const fx_mat4_t *m)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (m->m[i][j] != (i == j ? Q16_ONE : 0))
                return 0;
    return 1;
}

/* 2^16 p + 2^16 t rounded at 2^16 is p + t exactly; fx_mat4_apply
 * saturates it the same way */
/* a + b saturated to int32, from a 32-bit sum: it overflowed when a and b
 * have the same sign and the sum the other (no 64-bit sum on Cortex-M0) */
static int32_t add_sat32(int32_t a, int32_t b)
{
    const uint32_t s = (uint32_t)a + (uint32_t)b;
    if ((((uint32_t)a ^ s) & ((uint32_t)b ^ s)) >> 31)
        return a < 0 ? INT32_MIN : INT32_MAX;
    return (int32_t)s;
}

fx_vec3_t fx_mat4_move_point(const fx_mat4_t *m, fx_vec3_t p)
{
    return fx_vec3(add_sat32(p.x, m->m[0][3]), add_sat32(p.y, m->m[1][3]), add_sat32(p.z, m->m[2][3]));
}

fx_vec3_t fx_mat4_apply_dir(const fx_mat4_t *m, fx_vec3_t v)
{
    int32_t r[3];
    for (int i = 0; i < 3; i++) {
        acc_t acc = acc_zero();
        acc_mac(&acc, m->m[i][0], v.x);
        acc_mac(&acc, m->m[i][1], v.y);
        acc_mac(&acc, m->m[i][2], v.z);
        r[i] = acc_round(acc, 16);
    }
    return fx_vec3(r[0], r[1], r[2]);
}
