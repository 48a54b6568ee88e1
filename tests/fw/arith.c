/*
 * fixel's Cortex-M arithmetic routines against the compiler's own
 * (tests/qemu.sh runs it on QEMU, built for each CPU): fx_smul64 and
 * fx_umul64 (Thumb-1 routines on ARMv6-M) and fx_mul64_32 (built on
 * fx_umul64 there) must equal the 64-bit products
 * that libgcc's __aeabi_lmul computes, for the extremes of every sign and
 * half-word pattern and for pseudo-random operands of every magnitude.
 * fx_cross64 (32-bit products for small factors) the difference of the
 * compiler's products and fx_floor_divmod a floor division (n = q d + r,
 * 0 <= r < d), fx_mat4_apply_rows (a Thumb-1 row routine there)
 * fx_mat4_apply, fx_udiv30 and fx_udiv30_in (no division on ARMv6-M) must equal the division
 * for every input, and fx_pixel_fill (word and STMIA stores there) the pixel-by-pixel
 * fx_pixel_put for every format, start alignment and run length up to 160,
 * fx_clz32 (a portable search there) a bit-by-bit count, and fx_quad_persp
 * (32-bit products for small differences there) its value from 64-bit
 * products. Prints
 * "fx_smul64, fx_umul64, fx_mul64_32: N products each, M differ; fx_cross64,
 * fx_floor_divmod, fx_mat4_apply_rows: X cases, Y differ; fx_udiv30: Q quotients, D differ;
 * fx_clz32: C values, L differ; fx_pixel_fill: F runs, E differ; fx_quad_persp:
 * P nodes, B differ"; exit status 0 when M, Y, D, L, E and B are 0.
 */
#include <stdint.h>
#include <stdio.h>

#include "fixel/fixed.h"
#include "fixel/pixel.h"
#include "fixel/quad.h"
#include "fixel/vecmat.h"

static uint32_t lcg(uint32_t *x)
{
    *x = *x * 1664525u + 1013904223u;
    return *x;
}

/* The int32 with the bits of u (two's complement, without relying on
 * the conversion of out-of-range values). */
static int32_t s32(uint32_t u)
{
    return u < 0x80000000u ? (int32_t)u : (int32_t)(u - 0x80000000u) + INT32_MIN;
}

static unsigned n, bad;

static void check(int32_t a, int32_t b)
{
    /* volatile: the reference product must be the compiler's, not folded */
    volatile int32_t va = a, vb = b;
    int64_t want = (int64_t)va * (int64_t)vb, got = fx_smul64(a, b);
    volatile uint32_t ua = (uint32_t)a, ub = (uint32_t)b;
    uint64_t uwant = (uint64_t)ua * (uint64_t)ub, ugot = fx_umul64((uint32_t)a, (uint32_t)b);
    /* fx_mul64_32: a 64-bit c from both operands' bits times b, mod 2^64 */
    volatile uint64_t vc = ((uint64_t)(uint32_t)a << 32) | (uint32_t)b;
    uint64_t mwant = vc * (uint64_t)(int64_t)vb, mgot = fx_mul64_32(vc, b);
    n++;
    if (mgot != mwant) {
        if (bad < 5)
            printf("fx_mul64_32(%08lx%08lx, %ld): got %08lx%08lx, want %08lx%08lx\n",
                   (unsigned long)(vc >> 32), (unsigned long)(uint32_t)vc, (long)b,
                   (unsigned long)(mgot >> 32), (unsigned long)(uint32_t)mgot,
                   (unsigned long)(mwant >> 32), (unsigned long)(uint32_t)mwant);
        bad++;
    }
    if (ugot != uwant) {
        if (bad < 5)
            printf("fx_umul64(%lu, %lu): got %08lx%08lx, want %08lx%08lx\n", (unsigned long)ua,
                   (unsigned long)ub, (unsigned long)(ugot >> 32), (unsigned long)(uint32_t)ugot,
                   (unsigned long)(uwant >> 32), (unsigned long)(uint32_t)uwant);
        bad++;
    }
    if (got != want) {
        if (bad < 5)
            printf("fx_smul64(%ld, %ld): got %08lx%08lx, want %08lx%08lx\n", (long)a, (long)b,
                   (unsigned long)((uint64_t)got >> 32), (unsigned long)(uint32_t)got,
                   (unsigned long)((uint64_t)want >> 32), (unsigned long)(uint32_t)want);
        bad++;
    }
}

/* fx_quad_persp's value from its weights in 64-bit arithmetic (the
 * compiler's products): the reference for its 32-bit paths. */
static void persp_ref(const fx_vert_t *const v[3], const uint8_t b[3], int na, int32_t *out)
{
    uint32_t qw[3], qs = 0, qmax = 0;
    int64_t w[2];
    for (int i = 0; i < 3; i++)
        if (b[i] == 6 && v[i]->q != 0) {
            for (int j = 0; j < na; j++)
                out[j] = v[i]->attr[j];
            return;
        }
    for (int i = 0; i < 3; i++)
        qmax = v[i]->q > qmax ? v[i]->q : qmax;
    const int up = fx_clz32(qmax | 1u) - 5;
    for (int i = 0; i < 3; i++) {
        qw[i] = up >= 0 ? v[i]->q << up : v[i]->q >> -up;
        qs += b[i] * qw[i];
    }
    const int c = fx_clz32(qs);
    const uint32_t rq = fx_recip_norm(qs << c);
    for (int i = 1; i < 3; i++)
        w[i - 1] = (int64_t)(((uint64_t)(b[i] * qw[i]) * rq) >> (33 - c));
    for (int j = 0; j < na; j++) {
        const int64_t a0 = v[0]->attr[j];
        const int64_t d = w[0] * (v[1]->attr[j] - a0) + w[1] * (v[2]->attr[j] - a0);
        out[j] = (int32_t)(a0 + fx_asr64(d, 30));
    }
}

int main(void)
{
    static const uint32_t edge[] = {0u,          1u,          2u,          0x7fffu,     0x8000u,
                                    0xffffu,     0x10000u,    0x10001u,    0x7fffffffu, 0x80000000u,
                                    0x80000001u, 0xffff0000u, 0xffff8000u, 0xffff7fffu, 0xfffffffeu,
                                    0xffffffffu, 0x12345678u, 0xedcba988u, 0x0000ffffu, 0x00018000u};
    const unsigned ne = sizeof edge / sizeof edge[0];
    uint32_t x = 1;

    for (unsigned i = 0; i < ne; i++)
        for (unsigned j = 0; j < ne; j++)
            check(s32(edge[i]), s32(edge[j]));
    for (unsigned k = 0; k < 20000; k++) {
        uint32_t a = lcg(&x), b = lcg(&x);
        /* every magnitude: shift each operand right by 0..31 (arithmetically) */
        check(fx_asr32(s32(a), k % 32), fx_asr32(s32(b), (k / 32) % 32));
    }
    /* fx_cross64 (32-bit products on ARMv6-M for factors in [-2^15, 2^15))
     * around that range's ends and at random magnitudes; fx_floor_divmod
     * (one 32-bit division with the remainder from a product) must give
     * n = q d + r with 0 <= r < d */
    static const int32_t near[] = {-32769, -32768, -32767, -1, 0, 1, 32766, 32767, 32768, -65536, 65535};
    const unsigned nn = sizeof near / sizeof near[0];
    unsigned nx = 0, badx = 0;
    for (unsigned i = 0; i < nn * nn * nn * nn + 40000; i++, nx++) {
        int32_t f[4];
        for (unsigned k = 0; k < 4; k++)
            f[k] = i < nn * nn * nn * nn ? near[i / (k == 0 ? 1 : k == 1 ? nn : k == 2 ? nn * nn : nn * nn * nn) % nn]
                                         : fx_asr32(s32(lcg(&x)), 14 + lcg(&x) % 18);
        volatile int32_t va = f[0], vb = f[1], vc = f[2], vd = f[3];
        int64_t want = (int64_t)va * vb - (int64_t)vc * vd, got = fx_cross64(f[0], f[1], f[2], f[3]);
        if (got != want && badx++ < 8)
            printf("fx_cross64(%ld, %ld, %ld, %ld): got %08lx%08lx, want %08lx%08lx\n", (long)f[0], (long)f[1],
                   (long)f[2], (long)f[3], (unsigned long)((uint64_t)got >> 32), (unsigned long)(uint32_t)got,
                   (unsigned long)((uint64_t)want >> 32), (unsigned long)(uint32_t)want);
    }
    for (unsigned i = 0; i < 20000; i++, nx++) {
        const uint64_t un = ((uint64_t)lcg(&x) << 32) | lcg(&x), ud = ((uint64_t)lcg(&x) << 32) | lcg(&x);
        int64_t nv = (int64_t)(un >> (lcg(&x) % 40 + 1)), dv = (int64_t)(ud >> (lcg(&x) % 40 + 25));
        if (lcg(&x) & 0x100u)
            nv = -nv;
        if (dv <= 0)
            dv = 1;
        int64_t r, q = fx_floor_divmod(nv, dv, &r);
        /* q d + r == n, 0 <= r < d; |q d| <= |n| + d, far inside int64 */
        if ((q * dv + r != nv || r < 0 || r >= dv) && badx++ < 8)
            printf("fx_floor_divmod(%08lx%08lx, %08lx%08lx) wrong\n", (unsigned long)((uint64_t)nv >> 32),
                   (unsigned long)(uint32_t)nv, (unsigned long)((uint64_t)dv >> 32), (unsigned long)(uint32_t)dv);
    }
    /* fx_mat4_apply_rows (a Thumb-1 row routine on ARMv6-M) against
     * fx_mat4_apply (the exact accumulator): random matrices of every
     * magnitude (saturating rows included) and points up to 2^29 */
    for (unsigned i = 0; i < 4000; i++, nx++) {
        fx_mat4_t mat;
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++)
                mat.m[r][c] = i < 16 ? (i & 1u ? INT32_MAX : INT32_MIN)
                              : i % 4 == 1 && (lcg(&x) & 1u) ? 0 /* zero entries: skipped products */
                                                             : fx_asr32(s32(lcg(&x)), lcg(&x) % 32);
        const int32_t lim = (int32_t)1 << 29;
        int32_t pc[3];
        for (int c = 0; c < 3; c++) {
            pc[c] = fx_asr32(s32(lcg(&x)), 2 + lcg(&x) % 30);
            pc[c] = i < 16 ? (i & 2u ? lim : -lim) : pc[c];
        }
        const fx_vec3_t pv = fx_vec3(pc[0], pc[1], pc[2]);
        const fx_vec4_t a = fx_mat4_apply_rows(&mat, pv, 0xFu), b = fx_mat4_apply(&mat, pv);
        if ((a.x != b.x || a.y != b.y || a.z != b.z || a.w != b.w) && badx++ < 8)
            printf("fx_mat4_apply_rows: case %u differs from fx_mat4_apply\n", i);
    }
    unsigned nq = 0, badq = 0;
    for (uint32_t d = 1u << 14; d < 1u << 16; d++, nq++) {
        if (fx_udiv30(d) != (1u << 30) / d || fx_udiv30_in(d) != (1u << 30) / d) {
            if (badq++ < 8)
                printf("fx_udiv30(%lu): got %lu (inline %lu), want %lu\n", (unsigned long)d,
                       (unsigned long)fx_udiv30(d), (unsigned long)fx_udiv30_in(d),
                       (unsigned long)((1u << 30) / d));
        }
    }
    /* fx_clz32 (the portable search on ARMv6-M) for every bit length, with
     * random bits below the leading one */
    unsigned nc = 0, badc = 0;
    for (int k = -1; k < 32; k++) {
        for (int j = 0; j < 64; j++, nc++) {
            uint32_t xv = k < 0 ? 0u : (1u << k) | (k ? lcg(&x) >> (32 - k) : 0u);
            int want = 32;
            for (int b = 31; b >= 0; b--)
                if (xv >> b & 1u) {
                    want = 31 - b;
                    break;
                }
            if (fx_clz32(xv) != want && badc++ < 8)
                printf("fx_clz32(%08lx): got %d, want %d\n", (unsigned long)xv, fx_clz32(xv), want);
        }
    }
    /* runs at every offset 0..3 of a word, guard bytes around them */
    static uint8_t got[512 + 16], want[512 + 16];
    static const uint8_t rgb[3] = {0x12, 0xa5, 0xf0};
    unsigned nf = 0, badf = 0;
    for (int f = 0; f < 2; f++) {
        const fx_format_t fmt = f ? FX_FORMAT_RGB565 : FX_FORMAT_RGB888;
        const int bpp = fx_format_bpp(fmt);
        for (unsigned off = 0; off < 4; off++) {
            for (uint32_t len = 0; len <= 160; len++, nf++) {
                for (unsigned i = 0; i < sizeof got; i++)
                    got[i] = want[i] = (uint8_t)(i * 7u + 1u);
                fx_pixel_fill(got + 4 + off, fmt, len, rgb);
                for (uint32_t i = 0; i < len; i++)
                    fx_pixel_put(want + 4 + off + i * (uint32_t)bpp, fmt, rgb[0], rgb[1], rgb[2]);
                for (unsigned i = 0; i < sizeof got; i++) {
                    if (got[i] != want[i]) {
                        if (badf++ < 8)
                            printf("fx_pixel_fill(format %d, offset %u, %lu pixels): byte %u is %02x, want %02x\n",
                                   f, off, (unsigned long)len, i, got[i], want[i]);
                        break;
                    }
                }
            }
        }
    }
    /* fx_quad_persp at every node of random triangles: attribute
     * differences below 2^15 (its 32-bit products on ARMv6-M, the extremes
     * included) and up to the int32 range */
    unsigned np = 0, badp = 0;
    for (unsigned t = 0; t < 400; t++) {
        fx_vert_t tv[3];
        const fx_vert_t *pv[3] = {&tv[0], &tv[1], &tv[2]};
        const int small = t % 4 != 3;
        for (int i = 0; i < 3; i++) {
            tv[i].q = (lcg(&x) >> (2 + lcg(&x) % 20)) | 1u;
            for (int j = 0; j < 6; j++) {
                const int32_t base = s32(lcg(&x)) >> 2;
                int32_t e = small ? s32(lcg(&x)) >> 17 : s32(lcg(&x)) >> 2;
                if (small && t % 8 == 1)
                    e = j & 1 ? 32767 : -32768;
                tv[i].attr[j] = i == 0 ? base : tv[0].attr[j] + e;
            }
        }
        for (int k = 0; k < FX_QUAD_NODES; k++, np++) {
            int32_t got6[6], want6[6];
            fx_quad_persp(pv, fx_quad_node[k], 6, got6);
            persp_ref(pv, fx_quad_node[k], 6, want6);
            for (int j = 0; j < 6; j++)
                if (got6[j] != want6[j]) {
                    if (badp++ < 8)
                        printf("fx_quad_persp: triangle %u node %d attribute %d: got %ld, want %ld\n", t, k, j,
                               (long)got6[j], (long)want6[j]);
                    break;
                }
        }
    }
    printf("fx_smul64, fx_umul64, fx_mul64_32: %u products each, %u differ; fx_cross64, fx_floor_divmod, "
           "fx_mat4_apply_rows: %u cases, "
           "%u differ; fx_udiv30: %u quotients, %u differ; fx_clz32: %u values, %u differ; fx_pixel_fill: %u "
           "runs, %u differ; fx_quad_persp: %u nodes, %u differ\n",
           n, bad, nx, badx, nq, badq, nc, badc, nf, badf, np, badp);
    return bad != 0 || badx != 0 || badq != 0 || badc != 0 || badf != 0 || badp != 0;
}
