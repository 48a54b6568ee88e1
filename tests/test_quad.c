/*
 * Quadratics over a screen triangle (fixel/quad.h): a quadratic of the
 * pixel position given at the six fit nodes is reproduced at every pixel
 * by the coefficients and the forward differences; the check nodes see it
 * exactly; fx_quad_persp is the perspective-correct mean.
 */
#include <math.h>
#include <stdlib.h>

#include "fixel/quad.h"
#include "harness.h"

/* A triangle in sub-pixel units and its pixel frame, set up here in double
 * (the rasterizer does it with its division-free gradients). */
typedef struct tri {
    double x[3], y[3];
    fx_quad_frame_t g;
} tri_t;

static void tri_frame(tri_t *t)
{
    const double S = 1 << FX_SUBPIXEL_BITS;
    double x1 = t->x[1] - t->x[0], y1 = t->y[1] - t->y[0], x2 = t->x[2] - t->x[0], y2 = t->y[2] - t->y[0];
    double a = x1 * y2 - x2 * y1, q28 = 268435456.0;
    double ex, ey;
    t->g.qx = (int32_t)floor(t->x[0] / S);
    t->g.qy = (int32_t)floor(t->y[0] / S);
    ex = t->g.qx * S + S / 2 - t->x[0];
    ey = t->g.qy * S + S / 2 - t->y[0];
    t->g.ux = llround(y2 * S / a * q28);
    t->g.uy = llround(-x2 * S / a * q28);
    t->g.vx = llround(-y1 * S / a * q28);
    t->g.vy = llround(x1 * S / a * q28);
    t->g.u0 = llround((ex * y2 - ey * x2) / a * q28);
    t->g.v0 = llround((ey * x1 - ex * y1) / a * q28);
}

/* f(X, Y) in pixels from the reference pixel */
static double fq(const double k[6], double X, double Y)
{
    return k[0] + k[1] * X + k[2] * Y + k[3] * X * X + k[4] * X * Y + k[5] * Y * Y;
}

FX_TEST(quad_reproduces_a_quadratic)
{
    const double S = 1 << FX_SUBPIXEL_BITS;
    srand(7);
    double worst = 0;
    for (int trial = 0; trial < 200; trial++) {
        tri_t t;
        double k[6], bx[3], by[3];
        int64_t f[FX_QUAD_FIT], c[6];
        for (int i = 0; i < 3; i++) {
            t.x[i] = floor((20 + rand() % 200) * S + rand() % (int)S);
            t.y[i] = floor((20 + rand() % 200) * S + rand() % (int)S);
        }
        if (fabs((t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.x[2] - t.x[0]) * (t.y[1] - t.y[0])) < 400 * S * S)
            continue;
        tri_frame(&t);
        if (!fx_quad_frame_ok(&t.g))
            continue;
        /* a quadratic of moderate size (values below 2^24, as colours) */
        k[0] = 4e6 + rand() % 100000;
        k[1] = (rand() % 20001 - 10000);
        k[2] = (rand() % 20001 - 10000);
        k[3] = (rand() % 201 - 100) / 4.0;
        k[4] = (rand() % 201 - 100) / 4.0;
        k[5] = (rand() % 201 - 100) / 4.0;
        for (int i = 0; i < 3; i++) {
            bx[i] = (t.x[i] - S / 2) / S - t.g.qx;
            by[i] = (t.y[i] - S / 2) / S - t.g.qy;
        }
        /* the fit nodes: corners and edge middles (in pixel coordinates) */
        for (int n = 0; n < FX_QUAD_FIT; n++) {
            const uint8_t *b = fx_quad_node[n];
            double X = (b[0] * bx[0] + b[1] * bx[1] + b[2] * bx[2]) / 6.0;
            double Y = (b[0] * by[0] + b[1] * by[1] + b[2] * by[2]) / 6.0;
            f[n] = llround(fq(k, X, Y));
        }
        /* the check nodes see the quadratic itself */
        for (int n = FX_QUAD_FIT; n < FX_QUAD_NODES; n++) {
            const uint8_t *b = fx_quad_node[n];
            double X = (b[0] * bx[0] + b[1] * bx[1] + b[2] * bx[2]) / 6.0;
            double Y = (b[0] * by[0] + b[1] * by[1] + b[2] * by[2]) / 6.0;
            CHECK(fabs((double)fx_quad_at36(f, n) / 36.0 - fq(k, X, Y)) < 2.0);
        }
        fx_quad_coeffs(f, &t.g, 24, c);
        /* a row of 40 pixels stepped by forward differences */
        for (int row = -5; row <= 5; row += 5) {
            uint64_t val, d, dd;
            fx_quad_row(c, -3, row, &val, &d, &dd);
            for (int X = -3; X < 37; X++) {
                double got = (double)(int64_t)val / 16777216.0, want = fq(k, X, row);
                double e = fabs(got - want);
                worst = e > worst ? e : worst;
                val += d;
                d += dd;
            }
        }
    }
    printf("quadratic reproduced by coefficients and forward differences: max error %.3g (values ~4e6)\n", worst);
    /* the second-order terms use Q16 copies of the gradients: relative
     * 2^-16 of gradients ~1/100 per pixel. In the units of 255 c in Q16
     * (a colour), 1024 is 1/64 LSB. */
    CHECK(worst < 1024.0);
}

FX_TEST(quad_persp_mean)
{
    fx_vert_t v[3];
    const fx_vert_t *pv[3] = {&v[0], &v[1], &v[2]};
    const uint32_t q[3] = {1u << 29, 1u << 27, 3u << 26};
    for (int i = 0; i < 3; i++) {
        v[i].q = q[i];
        for (int j = 0; j < 6; j++)
            v[i].attr[j] = (int32_t)((i * 7 + j * 3 + 1) * 65536 * (j & 1 ? -1 : 1));
    }
    for (int n = 0; n < FX_QUAD_NODES; n++) {
        const uint8_t *b = fx_quad_node[n];
        int32_t out[6];
        fx_quad_persp(pv, b, 6, out);
        for (int j = 0; j < 6; j++) {
            double num = 0, den = 0;
            for (int i = 0; i < 3; i++) {
                double w = FX_PERSPECTIVE ? (double)q[i] : 1.0; /* affine: the screen's weights */
                num += b[i] * w * v[i].attr[j];
                den += b[i] * w;
            }
            CHECK(fabs(out[j] - num / den) <= 1.5);
        }
    }
}

/* At a corner node fx_quad_persp gives the vertex's values exactly. */
FX_TEST(quad_persp_corners_exact)
{
    uint64_t x = 88172645463325252ull;
    int bad = 0;
    for (int it = 0; it < 20000; it++) {
        fx_vert_t v[3];
        const fx_vert_t *pv[3] = {&v[0], &v[1], &v[2]};
        for (int i = 0; i < 3; i++) {
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            v[i].q = (uint32_t)(x >> 34) | 1u; /* (0, 2^30) */
            for (int j = 0; j < 6; j++) {
                x ^= x << 13, x ^= x >> 7, x ^= x << 17;
                v[i].attr[j] = (int32_t)(uint32_t)x / (1 << (x >> 60));
            }
        }
        for (int c = 0; c < 3; c++) {
            int32_t out[6];
            fx_quad_persp(pv, fx_quad_node[c], 6, out);
            for (int j = 0; j < 6; j++)
                bad += out[j] != v[c].attr[j];
        }
    }
    CHECK_EQ(bad, 0);
}

FX_TEST(quad_frame_rejects_slivers)
{
    fx_quad_frame_t g = {0, 0, 1 << 27, 0, 0, 1 << 27, 0, 0};
    CHECK(fx_quad_frame_ok(&g));
    g.ux = ((int64_t)1 << 28) + 1; /* a barycentric changing by more than 1 per pixel */
    CHECK(!fx_quad_frame_ok(&g));
    g.ux = 0;
    g.vy = -((int64_t)1 << 29);
    CHECK(!fx_quad_frame_ok(&g));
}

/* fx_quad_at36_32 and the sum with fx_quad_w36's weights equal fx_quad_at36
 * at every check node for values up to its bound |f| < 2^24: the extremes
 * of each sign and pseudo-random ones. */
FX_TEST(quad_at36_32_equals_64)
{
    const int32_t lim = (1 << 24) - 1;
    uint32_t seed = 12345u;
    for (int t = 0; t < 2000; t++) {
        int32_t f32[FX_QUAD_FIT];
        int64_t f64[FX_QUAD_FIT];
        for (int i = 0; i < FX_QUAD_FIT; i++) {
            seed = seed * 1664525u + 1013904223u;
            if (t < 64) /* every sign pattern of the extremes */
                f32[i] = (t >> i) & 1 ? lim : -lim;
            else
                f32[i] = (int32_t)(seed % (2u * (uint32_t)lim + 1u)) - lim; /* [-lim, lim] */
            f64[i] = f32[i];
        }
        for (int k = FX_QUAD_FIT; k < FX_QUAD_NODES; k++) {
            int32_t w[FX_QUAD_FIT];
            int64_t s = 0;
            CHECK_EQ(fx_quad_at36_32(f32, k), fx_quad_at36(f64, k));
            /* the weights (the rasterizer's sums at a node) give the same */
            fx_quad_w36(k, w);
            for (int i = 0; i < FX_QUAD_FIT; i++)
                s += (int64_t)w[i] * f32[i];
            CHECK_EQ(s, fx_quad_at36(f64, k));
        }
    }
}

/* fx_quad_div36 equals C's division by 36: every n within +-2^22 (the
 * range the span evaluator's fits give it), the ends of the int32 range
 * and pseudo-random values between. */
FX_TEST(quad_div36_equals_division)
{
    uint32_t seed = 777u;
    int bad = 0;
    for (int32_t n = -(1 << 22); n <= (1 << 22); n++)
        bad += fx_quad_div36(n) != n / 36;
    for (int32_t i = 0; i < 4096; i++)
        bad += (fx_quad_div36(INT32_MIN + i) != (INT32_MIN + i) / 36) + (fx_quad_div36(INT32_MAX - i) != (INT32_MAX - i) / 36);
    for (int i = 0; i < 200000; i++) {
        seed = seed * 1664525u + 1013904223u;
        int32_t n = (int32_t)(seed >> 1) - (int32_t)(seed & 1u ? 0x40000000 : 0);
        bad += fx_quad_div36(n) != n / 36;
    }
    CHECK_EQ(bad, 0);
}
