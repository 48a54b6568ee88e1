/*
 * fixel's Thumb-1 Gouraud span loops (src/raster.c: fx_gspan888 and, with
 * the channel clamp, fx_gspan888c; Cortex-M0 only) against a C model of
 * the loop they replace (gouraud_span32_loop without the depth test, right
 * shift, RGB888), on QEMU (tests/qemu.sh). The spans are random within the
 * loop's preconditions: P scaled into [2^29, 2^31) and changing by less
 * than 1/64 of its smallest value per pixel, r its 2^30 / (P >> 15), the
 * attributes' (a >> 15) below 2^15 in magnitude, bases that put channels
 * around 0 and 255 (the clamp's both sides) as well as inside. Each span's
 * 3 n bytes and guard bytes around them are compared. Prints
 * "fx_gspan888, fx_gspan888c: N spans each, M differ"; exit status 0 when
 * M is 0 (and the runs below all equal).
 *
 * The routines take the first fourteen words of raster.c's span32_t
 * (_Static_assert there): da[3], b[3], dp, n, r, P, a[3], shift.
 *
 * Then fx_grun888, the straight runs' line (raster.c's run_line without
 * the depth test or the clamp, RGB888): m pixels of the channels' top
 * bytes, the channels stepped mod 2^32, for random values, steps and m in
 * 1..64. Prints "; fx_grun888: N runs, M differ" on the same line.
 *
 * Then fx_prun888, the Phong colour runs' line (phong_draw without the
 * depth test, RGB888: the channels' top bytes), and fx_qrun888, the colour
 * quadratics' span (span_quad_col_loop without the depth test or the
 * clamp, RGB888: bits 22 .. 29 of channels stepped by forward
 * differences), for random values: "; fx_prun888: N runs, M differ;
 * fx_qrun888: N spans, M differ".
 */
#include <stdint.h>
#include <stdio.h>

void fx_gspan888(uint8_t *px, const int32_t *w);
void fx_gspan888c(uint8_t *px, const int32_t *w);
void fx_grun888(uint8_t *px, const int32_t v[6], int m);
void fx_prun888(uint8_t *px, const uint32_t v[6], int m);
void fx_qrun888(uint8_t *px, const uint32_t w[9], int n);

enum { W_DA = 0, W_B = 3, W_DP = 6, W_N = 7, W_R = 8, W_P = 9, W_A = 10, W_SH = 13, W_WORDS = 14 };
#define MAXN 96
#define GUARD 8

static uint32_t lcg(uint32_t *x)
{
    *x = *x * 1664525u + 1013904223u;
    return *x;
}

/* a in [lo, hi] */
static int32_t range(uint32_t *x, int32_t lo, int32_t hi)
{
    return lo + (int32_t)(lcg(x) % (uint32_t)(hi - lo + 1));
}

/* The int32 with the bits of u, as the Cortex-M0 registers hold it. */
static int32_t s32(uint32_t u)
{
    return u < 0x80000000u ? (int32_t)u : (int32_t)(u - 0x80000000u) + INT32_MIN;
}

static int32_t asr(int32_t v, unsigned s) { return v >> s; }

static uint8_t got[3 * MAXN + 2 * GUARD], want[3 * MAXN + 2 * GUARD];

/* got against want, guard bytes included: the first difference of case i
 * (length len) printed for the first 8 failing cases; 1 when they differ */
static int differs(const char *name, const char *unit, int i, int len, unsigned failed)
{
    for (unsigned k = 0; k < sizeof got; k++) {
        if (got[k] != want[k]) {
            if (failed < 8)
                printf("%s %s %d (length %d): byte %u is %02x, want %02x\n", name, unit, i, len, k, got[k],
                       want[k]);
            return 1;
        }
    }
    return 0;
}

/* fx_grun888 (sh 16) or fx_prun888 (sh 24): 20,000 random lines of m in
 * 1..64 pixels, channel j bits sh .. sh + 7 of v[j] + t v[3 + j] (mod
 * 2^32); prints "NAME: N runs, M differ; " and returns M. */
static unsigned line_cases(uint32_t *x, unsigned sh)
{
    const char *name = sh == 16 ? "fx_grun888" : "fx_prun888";
    unsigned bad = 0;
    for (int i = 0; i < 20000; i++) {
        uint32_t v[6];
        const int m = i % 5 == 0 ? 1 : range(x, 1, 64);
        for (int j = 0; j < 6; j++)
            v[j] = lcg(x);
        for (unsigned k = 0; k < sizeof got; k++)
            got[k] = want[k] = (uint8_t)(k * 7u + 3u);
        if (sh == 16)
            fx_grun888(got + GUARD, (const int32_t *)v, m); /* (the same bits as int32) */
        else
            fx_prun888(got + GUARD, v, m);
        for (int t = 0; t < m; t++)
            for (int j = 0; j < 3; j++)
                want[GUARD + 3 * t + j] = (uint8_t)((v[j] + (uint32_t)t * v[3 + j]) >> sh);
        bad += (unsigned)differs(name, "run", i, m, bad);
    }
    printf("%s: 20000 runs, %u differ; ", name, bad);
    return bad;
}

/* the loop of gouraud_span32_loop (zt = 0, neg = 0), products and sums mod 2^32 */
static void model(uint8_t *px, const int32_t *w, int clamp)
{
    int32_t a[3] = {w[W_A], w[W_A + 1], w[W_A + 2]}, p = w[W_P], r = w[W_R];
    int n = w[W_N];
    for (;;) {
        for (int j = 0; j < 3; j++) {
            int32_t t = asr(s32((uint32_t)asr(a[j], 15) * (uint32_t)r), (unsigned)w[W_SH]);
            int32_t v = s32((uint32_t)w[W_B + j] + (uint32_t)t);
            int32_t c = asr(v, 16);
            if (clamp)
                px[j] = (uint8_t)((uint32_t)c > 255u ? (c < 0 ? 0 : 255) : c);
            else
                px[j] = (uint8_t)((uint32_t)v >> 16);
        }
        if (--n == 0)
            break;
        p = s32((uint32_t)p + (uint32_t)w[W_DP]);
        for (int j = 0; j < 3; j++)
            a[j] = s32((uint32_t)a[j] + (uint32_t)w[W_DA + j]);
        /* newton32 */
        uint32_t p16 = (uint32_t)p >> 15;
        int32_t e = s32((1u << 30) - p16 * (uint32_t)r);
        r = s32((uint32_t)r + (uint32_t)asr(s32((uint32_t)r * (uint32_t)asr(e, 12)), 18));
        px += 3;
    }
}

int main(void)
{
    uint32_t x = 12345u;
    unsigned n = 0, bad = 0;

    for (int i = 0; i < 20000; i++) {
        int32_t w[W_WORDS];
        const int len = i % 7 == 0 ? 1 : range(&x, 1, MAXN);
        /* P at both ends in [2^29, 2^31), |dP| 64 < min P */
        const int32_t p0 = range(&x, 1 << 29, INT32_MAX - (1 << 24));
        int32_t dp = 0;
        if (len > 1) {
            int32_t lim = p0 / 64 - 1, room;
            dp = range(&x, -lim, lim) / (i % 3 == 0 ? 1 : len);
            room = dp >= 0 ? INT32_MAX - p0 : p0 - (1 << 29);
            if ((int64_t)(dp < 0 ? -dp : dp) * (len - 1) > room)
                dp = 0;
            /* ... of the smaller end's P */
            while ((int64_t)(dp < 0 ? -dp : dp) * 64 >= (dp < 0 ? (int64_t)p0 + (int64_t)dp * (len - 1) : p0))
                dp /= 2;
        }
        w[W_N] = len;
        w[W_P] = p0;
        w[W_DP] = dp;
        w[W_R] = (int32_t)((1u << 30) / ((uint32_t)p0 >> 15));
        w[W_SH] = range(&x, 0, 20);
        for (int j = 0; j < 3; j++) {
            /* |a >> 15| < 2^15 on every pixel */
            int32_t a = range(&x, -(1 << 29), 1 << 29), da = 0;
            if (len > 1)
                da = range(&x, -(1 << 28), 1 << 28) / len;
            w[W_A + j] = a;
            w[W_DA + j] = da;
            /* a channel near 0, near 255 or anywhere in between (2^15: channel()'s rounding) */
            int32_t c = i % 3 == 0 ? range(&x, -3, 3) : i % 3 == 1 ? range(&x, 252, 258) : range(&x, 0, 255);
            w[W_B + j] = c * 65536 + range(&x, -65536, 65536) + 32768;
        }
        for (int clamp = 0; clamp < 2; clamp++) {
            for (unsigned k = 0; k < sizeof got; k++)
                got[k] = want[k] = (uint8_t)(k * 13u + 5u);
            (clamp ? fx_gspan888c : fx_gspan888)(got + GUARD, w);
            model(want + GUARD, w, clamp);
            for (unsigned k = 0; k < sizeof got; k++) {
                if (got[k] != want[k]) {
                    if (bad < 8)
                        printf("%s span %d (n %d, P %ld, dP %ld, shift %ld): byte %u is %02x, want %02x\n",
                               clamp ? "fx_gspan888c" : "fx_gspan888", i, len, (long)p0, (long)dp,
                               (long)w[W_SH], k, got[k], want[k]);
                    bad++;
                    break;
                }
            }
        }
        n++;
    }
    printf("fx_gspan888, fx_gspan888c: %u spans each, %u differ; ", n, bad);

    const unsigned rbad = line_cases(&x, 16), pbad = line_cases(&x, 24);

    /* fx_qrun888: forward-differenced channels (value, step, second
     * step), bits 22 .. 29 of each, n up to MAXN */
    unsigned qspans = 0, qbad = 0;
    for (int i = 0; i < 20000; i++) {
        uint32_t w[9], c[6];
        const int n = i % 7 == 0 ? 1 : range(&x, 1, MAXN);
        for (int j = 0; j < 9; j++)
            w[j] = lcg(&x);
        for (int j = 0; j < 6; j++)
            c[j] = w[j];
        for (unsigned k = 0; k < sizeof got; k++)
            got[k] = want[k] = (uint8_t)(k * 5u + 9u);
        fx_qrun888(got + GUARD, w, n);
        for (int t = 0; t < n; t++)
            for (int j = 0; j < 3; j++) {
                want[GUARD + 3 * t + j] = (uint8_t)(c[j] >> 22);
                c[j] += c[3 + j];
                c[3 + j] += w[6 + j];
            }
        qbad += (unsigned)differs("fx_qrun888", "span", i, n, qbad);
        qspans++;
    }
    printf("fx_qrun888: %u spans, %u differ\n", qspans, qbad);
    return bad != 0 || rbad != 0 || pbad != 0 || qbad != 0;
}
