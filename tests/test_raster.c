/*
 * Rasterizer: exact coverage (fill rule against a brute-force reference,
 * watertight random triangulations), perspective-correct interpolation and
 * the depth test.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fixel/raster.h"
#include "harness.h"
#include "testutil.h"

#define W 64
#define H 48
#define S FX_SUBPIXEL_BITS
#define ONE (1 << S)

/* the bands' pixels, in TU_FORMAT unless a test says otherwise */
static uint8_t pixels[W * H * 3];
/* channel c of pixel i of pixels (TU_FORMAT), and 8-bit value v of channel c
 * as it holds it (fixel/pixel.h: RGB565 truncates) */
#define PX(i, c) tu_chan_at(pixels, TU_FORMAT, (size_t)(i), c)
#define V(v, c) tu_chan(v, c)
static fx_depth_t depth[W * H];
static int count[W * H];

static uint32_t rng_state = 12345u;
static uint32_t rng(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return rng_state;
}
static int32_t rng_range(int32_t lo, int32_t hi) { return lo + (int32_t)(rng() % (uint32_t)(hi - lo + 1)); }

#if FX_TRACK_IDS
static uint32_t ids[W * H];
#endif

static fx_band_t full_band(void)
{
    fx_band_t b;
#if FX_TRACK_IDS
    b.ids = ids;
#endif
    b.y0 = 0;
    b.lines = H;
    b.width = W;
    b.format = TU_FORMAT;
    b.pixels = pixels;
    b.depth = depth;
    b.ztest = 1;
    return b;
}

/* Coverage tests draw in one colour: flat where it is compiled in, else
 * Gouraud with white at every vertex. */
#define COVER_MODE (FX_ENABLE_FLAT ? FX_SHADE_FLAT : FX_SHADE_GOURAUD)

static fx_vert_t vert(int32_t sx, int32_t sy)
{
    fx_vert_t v;
    memset(&v, 0, sizeof v);
    v.sx = sx;
    v.sy = sy;
    v.q = 1u << 29;
    v.attr[0] = v.attr[1] = v.attr[2] = Q16_ONE;
    return v;
}

/* Rasterize one flat triangle alone in bands of `lines` lines, with or
 * without the depth test, in a pixel format, and add its pixels to count[]
 * (white: every byte 0xFF in both formats). */
static void cover_bands(fx_vert_t a, fx_vert_t b, fx_vert_t c, int lines, int ztest, fx_format_t fmt)
{
    static const uint8_t white[3] = {255, 255, 255};
    const int bpp = fx_format_bpp(fmt);
    fx_plan_t plan;
    memset(&plan, 0, sizeof plan);
    memset(pixels, 0, sizeof pixels);
    memset(depth, 0, sizeof depth);
    for (int y0 = 0; y0 < H; y0 += lines) {
        fx_band_t band = full_band();
        band.y0 = y0;
        band.lines = y0 + lines > H ? H - y0 : lines;
        band.format = fmt;
        band.pixels = pixels + (size_t)y0 * W * (size_t)bpp;
        band.depth = depth + (size_t)y0 * W;
#if FX_TRACK_IDS
        band.ids = ids + (size_t)y0 * W;
#endif
        band.ztest = ztest;
        fx_raster_vertices(&plan, &band, &a, &b, &c, COVER_MODE, white, NULL);
    }
    for (int i = 0; i < W * H; i++)
        count[i] += pixels[bpp * i] == 255 && pixels[bpp * i + 1] == 255;
}

static void cover(fx_vert_t a, fx_vert_t b, fx_vert_t c) { cover_bands(a, b, c, H, 1, TU_FORMAT); }

/* Brute-force reference of the rule in raster.h: per pixel centre, each edge
 * function > 0, or == 0 on a top or left edge. */
static int ref_inside(const int64_t X[3], const int64_t Y[3], int64_t px, int64_t py)
{
    int64_t area2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    int o[3] = {0, 1, 2};
    if (area2 == 0)
        return 0;
    if (area2 < 0) {
        o[1] = 2;
        o[2] = 1;
    }
    for (int k = 0; k < 3; k++) {
        int64_t xa = X[o[k]], ya = Y[o[k]], xb = X[o[(k + 1) % 3]], yb = Y[o[(k + 1) % 3]];
        int64_t e = (xb - xa) * (py - ya) - (yb - ya) * (px - xa);
        int top_left = (ya > yb) || (ya == yb && xb > xa);
        if (e < 0 || (e == 0 && !top_left))
            return 0;
    }
    return 1;
}

static int check_against_ref_in(const int32_t X[3], const int32_t Y[3], int lines, int ztest, fx_format_t fmt)
{
    int64_t x64[3] = {X[0], X[1], X[2]}, y64[3] = {Y[0], Y[1], Y[2]};
    int bad = 0;
    memset(count, 0, sizeof count);
    cover_bands(vert(X[0], Y[0]), vert(X[1], Y[1]), vert(X[2], Y[2]), lines, ztest, fmt);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int64_t cx = (int64_t)x * ONE + ONE / 2, cy = (int64_t)y * ONE + ONE / 2;
            bad += count[y * W + x] != ref_inside(x64, y64, cx, cy);
        }
    return bad;
}

static int check_against_ref(const int32_t X[3], const int32_t Y[3])
{
    return check_against_ref_in(X, Y, H, 1, TU_FORMAT);
}

/* Pixel-centre aligned square from (1.5, 1.5) to (4.5, 4.5): left and top
 * edges in, right and bottom out -> exactly pixels 1..3 x 1..3. */
FX_TEST(raster_fill_rule_square_through_centres)
{
    int32_t a = ONE + ONE / 2, b = 4 * ONE + ONE / 2;
    memset(count, 0, sizeof count);
    cover(vert(a, a), vert(a, b), vert(b, b)); /* any winding */
    cover(vert(a, a), vert(b, b), vert(b, a));
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int want = x >= 1 && x <= 3 && y >= 1 && y <= 3;
            CHECK_MSG(count[y * W + x] == want, "pixel %d,%d count %d want %d", x, y,
                      count[y * W + x], want);
        }
}

/* Horizontal top edge and bottom edge through centres. */
FX_TEST(raster_fill_rule_horizontal_edges)
{
    int32_t h = ONE / 2;
    /* top edge y = 1.5 from x 1.5 to 5.5, apex below: row 1 is included */
    int32_t X1[3] = {ONE + h, 5 * ONE + h, 3 * ONE + h}, Y1[3] = {ONE + h, ONE + h, 5 * ONE + h};
    /* bottom edge y = 5.5, apex above: row 5 excluded */
    int32_t X2[3] = {3 * ONE + h, ONE + h, 5 * ONE + h}, Y2[3] = {ONE + h, 5 * ONE + h, 5 * ONE + h};
    CHECK_EQ(check_against_ref(X1, Y1), 0);
    CHECK_EQ(check_against_ref(X2, Y2), 0);
    memset(count, 0, sizeof count);
    cover(vert(X1[0], Y1[0]), vert(X1[1], Y1[1]), vert(X1[2], Y1[2]));
    CHECK_EQ(count[1 * W + 1], 1); /* on the top edge: in */
    CHECK_EQ(count[1 * W + 4], 1);
    CHECK_EQ(count[1 * W + 5], 0); /* the right vertex: out */
    memset(count, 0, sizeof count);
    cover(vert(X2[0], Y2[0]), vert(X2[1], Y2[1]), vert(X2[2], Y2[2]));
    for (int x = 0; x < W; x++)
        CHECK_EQ(count[5 * W + x], 0); /* on the bottom edge: out */
    CHECK_EQ(count[4 * W + 3], 1);
}

/* Random triangles on a coarse grid (many exact hits on centres and edges)
 * and at random sub-pixel positions, against the brute-force rule. */
FX_TEST(raster_fill_rule_random_vs_reference)
{
    int bad = 0;
    for (int i = 0; i < 3000; i++) {
        int32_t X[3], Y[3];
        int grid = i % 2; /* odd: any sub-pixel position; even: the half-pixel grid, which hits centres exactly */
        for (int k = 0; k < 3; k++) {
            if (grid) {
                X[k] = rng_range(-8 * ONE, (W + 8) * ONE);
                Y[k] = rng_range(-8 * ONE, (H + 8) * ONE);
            } else {
                X[k] = rng_range(-16, 2 * W + 16) * (ONE / 2);
                Y[k] = rng_range(-16, 2 * H + 16) * (ONE / 2);
            }
        }
        bad += check_against_ref(X, Y) != 0;
    }
    CHECK_EQ(bad, 0);
}

/* The same rule through the row loop's other paths: bands of 1, 3, 16
 * and 17 lines (walks carried from band to band), no depth test (the flat
 * rows without it), RGB565; triangles with vertices on the pixel-centre
 * grid and edges of slopes p/q, whose bounds land exactly on pixel centres
 * on rows reached by stepping (the walk's remainder reaches its divisor). */
FX_TEST(raster_fill_rule_bands_formats_exact_steps)
{
    static const int bands[] = {1, 3, 16, 17};
    int bad = 0, cases = 0;
    for (int i = 0; i < 2000; i++) {
        int32_t X[3], Y[3];
        X[0] = rng_range(-4, W + 4) * ONE + ONE / 2;
        Y[0] = rng_range(-4, H / 2) * ONE + ONE / 2;
        for (int k = 1; k < 3; k++) {
            /* from vertex 0 by a multiple of a small step: centres on the edge every q rows */
            int32_t p = rng_range(-5, 5), q = rng_range(1, 6), m = rng_range(1, 8);
            X[k] = X[0] + p * m * ONE * (k == 1 ? 1 : -1);
            Y[k] = Y[0] + q * m * ONE;
        }
        /* half of them one sub-pixel unit off the grid: centres one unit
         * from an edge, where a walk's remainder meets its divisor */
        if (i % 8 >= 4)
            for (int k = 0; k < 3; k++) {
                X[k] += rng_range(-1, 1);
                Y[k] += rng_range(-1, 1);
            }
        for (int f = 0; f < (FX_ENABLE_RGB565 && FX_ENABLE_RGB888 ? 2 : 1); f++) {
            const fx_format_t fmt = FX_ENABLE_RGB888 && f == 0 ? FX_FORMAT_RGB888 : FX_FORMAT_RGB565;
            /* (i / 8: every combination of the grid offset and the depth test) */
            bad += check_against_ref_in(X, Y, bands[i % 4], (i / 8) % 2, fmt) != 0;
            cases++;
        }
    }
    CHECK_MSG(bad == 0, "%d of %d triangles differ from the fill rule", bad, cases);
}

/* A triangulation of a square larger than the image, refined by splitting
 * the triangle that contains each new random point into three (slivers
 * included): every pixel must be covered exactly once. */
#define MAXT 800
static int point_in(const int64_t *X, const int64_t *Y, int64_t px, int64_t py)
{
    int sign = 0;
    for (int k = 0; k < 3; k++) {
        int64_t xa = X[k], ya = Y[k], xb = X[(k + 1) % 3], yb = Y[(k + 1) % 3];
        int64_t e = (xb - xa) * (py - ya) - (yb - ya) * (px - xa);
        if (e == 0)
            return 0;
        int sg = e > 0 ? 1 : -1;
        if (sign && sg != sign)
            return 0;
        sign = sg;
    }
    return 1;
}

static void watertight_run(int npoints, int rotate, int *twice, int *missed)
{
    static int64_t tx[MAXT][3], ty[MAXT][3];
    int nt = 2;
    double ang = rotate ? (double)(rng() % 6283) / 1000.0 : 0.0;
    double ca = cos(ang), sa = sin(ang);
    /* square of half-size 2 * W around the image centre, rotated */
    double cxm = W / 2.0, cym = H / 2.0, r = 2.0 * W;
    double sqx[4] = {-r, r, r, -r}, sqy[4] = {-r, -r, r, r};
    int64_t qx[4], qy[4];
    for (int k = 0; k < 4; k++) {
        qx[k] = (int64_t)llround((cxm + ca * sqx[k] - sa * sqy[k]) * ONE);
        qy[k] = (int64_t)llround((cym + sa * sqx[k] + ca * sqy[k]) * ONE);
    }
    tx[0][0] = qx[0], ty[0][0] = qy[0], tx[0][1] = qx[1], ty[0][1] = qy[1], tx[0][2] = qx[2], ty[0][2] = qy[2];
    tx[1][0] = qx[0], ty[1][0] = qy[0], tx[1][1] = qx[2], ty[1][1] = qy[2], tx[1][2] = qx[3], ty[1][2] = qy[3];
    for (int p = 0; p < npoints && nt + 2 <= MAXT; p++) {
        int64_t px = rng_range(-4 * ONE, (W + 4) * ONE), py = rng_range(-4 * ONE, (H + 4) * ONE);
        for (int t = 0; t < nt; t++) {
            if (!point_in(tx[t], ty[t], px, py))
                continue;
            int64_t ax = tx[t][0], ay = ty[t][0], bx = tx[t][1], by = ty[t][1], cx = tx[t][2],
                    cy = ty[t][2];
            tx[t][2] = px, ty[t][2] = py;                       /* a b p */
            tx[nt][0] = bx, ty[nt][0] = by, tx[nt][1] = cx, ty[nt][1] = cy;
            tx[nt][2] = px, ty[nt][2] = py;                     /* b c p */
            nt++;
            tx[nt][0] = cx, ty[nt][0] = cy, tx[nt][1] = ax, ty[nt][1] = ay;
            tx[nt][2] = px, ty[nt][2] = py;                     /* c a p */
            nt++;
            break;
        }
    }
    memset(count, 0, sizeof count);
    for (int t = 0; t < nt; t++) {
        fx_vert_t a = vert((int32_t)tx[t][0], (int32_t)ty[t][0]);
        fx_vert_t b = vert((int32_t)tx[t][1], (int32_t)ty[t][1]);
        fx_vert_t c = vert((int32_t)tx[t][2], (int32_t)ty[t][2]);
        if (rng() & 1)
            cover(a, c, b); /* winding must not matter */
        else
            cover(a, b, c);
    }
    for (int i = 0; i < W * H; i++) {
        *twice += count[i] > 1;
        *missed += count[i] == 0;
    }
}

FX_TEST(raster_watertight_random_triangulations)
{
    for (int run = 0; run < 12; run++) {
        int twice = 0, missed = 0;
        watertight_run(40 + run * 20, run > 0, &twice, &missed);
        CHECK_MSG(twice == 0 && missed == 0, "run %d: %d pixels twice, %d missed", run, twice, missed);
    }
}

/* A rotated grid of quads with jittered shared vertices. */
FX_TEST(raster_watertight_jittered_grid)
{
    enum { N = 12 };
    for (int run = 0; run < 8; run++) {
        static int32_t gx[N + 1][N + 1], gy[N + 1][N + 1];
        double ang = (double)run * 0.37, ca = cos(ang), sa = sin(ang);
        int twice = 0, missed = 0;
        for (int j = 0; j <= N; j++)
            for (int i = 0; i <= N; i++) {
                double u = (i - N / 2.0) * 14.0, v = (j - N / 2.0) * 14.0;
                double jx = (i > 0 && i < N) ? (double)rng_range(-40, 40) / 10.0 : 0.0;
                double jy = (j > 0 && j < N) ? (double)rng_range(-40, 40) / 10.0 : 0.0;
                gx[j][i] = (int32_t)llround((W / 2.0 + ca * (u + jx) - sa * (v + jy)) * ONE);
                gy[j][i] = (int32_t)llround((H / 2.0 + sa * (u + jx) + ca * (v + jy)) * ONE);
            }
        memset(count, 0, sizeof count);
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                fx_vert_t a = vert(gx[j][i], gy[j][i]), b = vert(gx[j][i + 1], gy[j][i + 1]);
                fx_vert_t c = vert(gx[j + 1][i + 1], gy[j + 1][i + 1]), d = vert(gx[j + 1][i], gy[j + 1][i]);
                if ((i + j) & 1) {
                    cover(a, b, c);
                    cover(a, c, d);
                } else {
                    cover(a, b, d);
                    cover(b, c, d);
                }
            }
        for (int i = 0; i < W * H; i++) {
            twice += count[i] > 1;
            missed += count[i] == 0;
        }
        CHECK_MSG(twice == 0 && missed == 0, "grid run %d: %d twice, %d missed", run, twice, missed);
    }
}

/* Gouraud colours with different depths per vertex: every pixel within one
 * 8-bit step of the exact perspective-correct value (of the exact affine
 * value when built with FX_PERSPECTIVE 0). */
/* The exact colour at (px, py) of a triangle whose vertices have colours
 * col[k] and depths q[k] (area: twice its signed area): perspective-correct
 * (affine when built with FX_PERSPECTIVE 0). */
static double exact_col(const int32_t X[3], const int32_t Y[3], double area, const double q[3],
                        const double col[3], double px, double py)
{
    double l[3], sum = 0, c = 0;
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        l[k] = ((X[b] - X[a]) * (py - Y[a]) - (Y[b] - Y[a]) * (px - X[a])) / area;
        sum += l[k] * q[k];
    }
    for (int k = 0; k < 3; k++)
        c += (FX_PERSPECTIVE ? l[k] * q[k] / sum : l[k]) * col[k];
    return c;
}

/* Clear the frame and rasterize one Gouraud triangle: vertex k at (X[k],
 * Y[k]) with depth q[k] and colour col[k] (channels in [0, 1]). */
static void draw_gouraud(const int32_t X[3], const int32_t Y[3], const double q[3], const double col[3][3])
{
    fx_plan_t plan;
    fx_band_t band = full_band();
    fx_vert_t v[3];

    memset(&plan, 0, sizeof plan);
    memset(pixels, 0, sizeof pixels);
    memset(depth, 0, sizeof depth);
    for (int k = 0; k < 3; k++) {
        v[k] = vert(X[k], Y[k]);
        v[k].q = (uint32_t)llround(q[k] * (1 << 30));
        for (int c = 0; c < 3; c++)
            v[k].attr[c] = (int32_t)llround(col[k][c] * 65536.0);
    }
    fx_raster_vertices(&plan, &band, &v[0], &v[1], &v[2], FX_SHADE_GOURAUD, NULL, NULL);
}

/* Rasterize one Gouraud triangle (grey levels col[k], depths q[k]) and
 * return the largest error in 8-bit steps against the exact formula. */
static int gouraud_error(const int32_t X[3], const int32_t Y[3], const double q[3],
                         const double col[3], int *checked)
{
    int worst = 0;
    double area = (double)(X[1] - X[0]) * (Y[2] - Y[0]) - (double)(X[2] - X[0]) * (Y[1] - Y[0]);
    int64_t x64[3] = {X[0], X[1], X[2]}, y64[3] = {Y[0], Y[1], Y[2]};
    const double grey[3][3] = {{col[0], col[0], col[0]}, {col[1], col[1], col[1]}, {col[2], col[2], col[2]}};

    draw_gouraud(X, Y, q, grey);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            double px = (x + 0.5) * ONE, py = (y + 0.5) * ONE;
            if (!ref_inside(x64, y64, (int64_t)px, (int64_t)py))
                continue;
            int want = (int)floor(255.0 * exact_col(X, Y, area, q, col, px, py) + 0.5);
            int err = tu_chan_err(want, PX(y * W + x, 0), 0);
            worst = err > worst ? err : worst;
            (*checked)++;
        }
    return worst;
}

/* Gouraud colours with different depths per vertex: every pixel within one
 * 8-bit step of the exact perspective-correct value (of the exact affine
 * value when built with FX_PERSPECTIVE 0): one large triangle, then random
 * ones from sliver-small to large (small ones take other code paths). */
FX_TEST(raster_perspective_correct_gouraud)
{
    int32_t X[3] = {2 * ONE, 60 * ONE, 10 * ONE}, Y[3] = {3 * ONE, 8 * ONE, 45 * ONE};
    double q[3] = {1.0, 0.25, 0.05}, col[3] = {0.0, 1.0, 0.5};
    int checked = 0, worst;

    worst = gouraud_error(X, Y, q, col, &checked);
    CHECK(checked > 500);
    if (!FX_ENABLE_GOURAUD) { /* compiled out: the triangle draws nothing (fixel/raster.h) */
        int drawn = 0;
        for (int i = 0; i < W * H; i++)
            drawn += PX(i, 0) != 0 || PX(i, 1) != 0 || PX(i, 2) != 0 || depth[i] != 0;
        CHECK_EQ(drawn, 0);
        return;
    }
    CHECK_MSG(worst <= 1, "large triangle: max error %d LSB", worst);
    for (int i = 0; i < 400; i++) {
        int size = 1 + (i % 6) * 9; /* pixels */
        int32_t cx = rng_range(size * ONE, (W - size) * ONE), cy = rng_range(size * ONE, (H - size) * ONE);
        for (int k = 0; k < 3; k++) {
            X[k] = cx + rng_range(-size * ONE, size * ONE);
            Y[k] = cy + rng_range(-size * ONE, size * ONE);
            q[k] = 0.01 + (double)(rng() % 1000) / 1010.0;
            col[k] = (double)(rng() % 65537) / 65536.0;
        }
        worst = gouraud_error(X, Y, q, col, &checked);
        CHECK_MSG(worst <= 1, "triangle %d (size %d, q %.3f %.3f %.3f): max error %d LSB", i, size, q[0], q[1], q[2], worst);
    }
}

/* Gouraud's straight runs (FX_GOURAUD_TOL, fixel/config.h): on triangles
 * of mild perspective (P changing by less than 1/64 a pixel, where the runs
 * draw) with steep colour ramps, every channel within 1/2 (rounding) +
 * FX_GOURAUD_TOL / 256 + 1/8 (knots, steps, vertex colours) of 255 times
 * the exact perspective-correct colour, and the runs' error visible: the
 * largest error above the per-pixel path's (FX_GOURAUD_TOL 0: 1/2 + 1/8).
 * RGB565 builds: within one step of their channels. */
FX_TEST(raster_gouraud_runs_within_tolerance)
{
    const double bound = 0.5 + FX_GOURAUD_TOL / 256.0 + 0.125;
    double worst = 0;
    int checked = 0, worst_step = 0;

    if (!FX_ENABLE_GOURAUD) {
        CHECK(!FX_ENABLE_GOURAUD); /* raster_perspective_correct_gouraud covers the compiled-out case */
        return;
    }
    for (int i = 0; i < 300; i++) {
        int32_t X[3], Y[3];
        double q[3], col[3][3], area;
        int64_t x64[3], y64[3];
        for (int k = 0; k < 3; k++) {
            X[k] = rng_range(0, (W - 1) * ONE);
            Y[k] = rng_range(0, (H - 1) * ONE);
            q[k] = 0.6 + (double)(rng() % 1000) / 2500.0;
            for (int c = 0; c < 3; c++)
                col[k][c] = 0.01 + (double)(rng() % 1000) / 1020.0;
            x64[k] = X[k];
            y64[k] = Y[k];
        }
        area = (double)(X[1] - X[0]) * (Y[2] - Y[0]) - (double)(X[2] - X[0]) * (Y[1] - Y[0]);
        if (fabs(area) < 64.0 * ONE * ONE)
            continue;
        draw_gouraud(X, Y, q, (const double(*)[3])col);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                double px = (x + 0.5) * ONE, py = (y + 0.5) * ONE;
                if (!ref_inside(x64, y64, (int64_t)px, (int64_t)py))
                    continue;
                for (int c = 0; c < 3; c++) {
                    const double cc[3] = {col[0][c], col[1][c], col[2][c]};
                    double want = 255.0 * exact_col(X, Y, area, q, cc, px, py);
                    int got = PX(y * W + x, c), e = tu_chan_err((int)floor(want + 0.5), got, c);
                    worst_step = e > worst_step ? e : worst_step;
                    if (fx_format_bpp(TU_FORMAT) == 3 && fabs(got - want) > worst)
                        worst = fabs(got - want);
                }
                checked++;
            }
    }
    CHECK(checked > 20000);
    CHECK_MSG(worst_step <= 1, "max error %d steps", worst_step);
    if (fx_format_bpp(TU_FORMAT) == 3) {
        printf("gouraud runs (FX_GOURAUD_TOL %d): %d pixels, max |channel - 255 c| %.3f LSB (bound %.3f)\n",
               FX_GOURAUD_TOL, checked, worst, bound);
        CHECK_MSG(worst <= bound, "max |channel - 255 c| %.3f LSB above %.3f", worst, bound);
        /* the tolerance is used: some pixel beyond the per-pixel path's error */
        if (FX_GOURAUD_TOL >= 64 && FX_PERSPECTIVE)
            CHECK_MSG(worst > 0.5 + 0.125, "max error %.3f: the runs never took their tolerance", worst);
    }
}

/* The nearer of two overlapping triangles wins whatever the draw order;
 * equal depth keeps the first drawn. */
static void paint(fx_vert_t *v, const uint8_t rgb[3])
{
    for (int k = 0; k < 3; k++)
        for (int c = 0; c < 3; c++)
            v[k].attr[c] = rgb[c] ? Q16_ONE : 0;
}

FX_TEST(raster_depth_test_order_independent)
{
    static const uint8_t red[3] = {255, 0, 0}, blue[3] = {0, 0, 255};
    fx_plan_t plan;
    fx_band_t band = full_band();
    fx_vert_t a[3] = {vert(0, 0), vert(40 * ONE, 0), vert(0, 40 * ONE)};
    fx_vert_t b[3] = {vert(10 * ONE, 10 * ONE), vert(60 * ONE, 10 * ONE), vert(10 * ONE, 46 * ONE)};
    memset(&plan, 0, sizeof plan);
    paint(a, red);
    paint(b, blue);
    for (int k = 0; k < 3; k++)
        b[k].q = 1u << 28; /* farther */
    for (int order = 0; order < 2; order++) {
        memset(pixels, 0, sizeof pixels);
        memset(depth, 0, sizeof depth);
        if (order == 0) {
            fx_raster_vertices(&plan, &band, &a[0], &a[1], &a[2], COVER_MODE, red, NULL);
            fx_raster_vertices(&plan, &band, &b[0], &b[1], &b[2], COVER_MODE, blue, NULL);
        } else {
            fx_raster_vertices(&plan, &band, &b[0], &b[1], &b[2], COVER_MODE, blue, NULL);
            fx_raster_vertices(&plan, &band, &a[0], &a[1], &a[2], COVER_MODE, red, NULL);
        }
        CHECK_EQ(PX(15 * W + 15, 0), V(255, 0)); /* overlap: red (nearer) */
        CHECK_EQ(PX(15 * W + 15, 2), 0);
        CHECK_EQ(PX(12 * W + 50, 2), V(255, 2)); /* blue only */
    }
    /* equal depth: first drawn stays */
    memset(pixels, 0, sizeof pixels);
    memset(depth, 0, sizeof depth);
    for (int k = 0; k < 3; k++)
        b[k].q = a[k].q;
    fx_raster_vertices(&plan, &band, &a[0], &a[1], &a[2], COVER_MODE, red, NULL);
    paint(a, blue);
    fx_raster_vertices(&plan, &band, &a[0], &a[1], &a[2], COVER_MODE, blue, NULL);
    CHECK_EQ(PX(5 * W + 5, 0), V(255, 0));
}

/* A band only receives its own rows, at the right offset. */
FX_TEST(raster_band_offset)
{
    static const uint8_t white[3] = {255, 255, 255};
    fx_plan_t plan;
    fx_band_t band = full_band();
    fx_vert_t a = vert(0, 0), b = vert(W * ONE, 0), c = vert(0, W * ONE);
    memset(&plan, 0, sizeof plan);
    memset(pixels, 0, sizeof pixels);
    memset(depth, 0, sizeof depth);
    band.y0 = 10;
    band.lines = 5;
    fx_raster_vertices(&plan, &band, &a, &b, &c, COVER_MODE, white, NULL);
    /* row 10 of the image is row 0 of the band; the hypotenuse x + y = 64 is
     * a right edge: at y = 10.5, centre 52.5 is in, 53.5 (on it) is out */
    CHECK_EQ(PX(0 * W + 0, 0), V(255, 0));
    CHECK_EQ(PX(0 * W + 52, 0), V(255, 0));
    CHECK_EQ(PX(0 * W + 53, 0), 0);
    CHECK_EQ(PX(4 * W + 48, 0), V(255, 0)); /* y = 14.5: 48.5 in */
    CHECK_EQ(PX(4 * W + 49, 0), 0);
    for (int i = 5 * W; i < W * H; i++)
        CHECK_EQ(PX(i, 0), 0); /* nothing beyond the band */
}

/* A band without the depth test (fx_band_t.ztest = 0) draws a triangle's
 * pixels whatever the build: with FX_ENABLE_DEPTH_SKIP=0 the test always
 * runs, against the cleared band (a flat span once passed Z = 0 there and
 * drew nothing), and writes the same depths. The same pixels as with the
 * test, flat and Gouraud. */
FX_TEST(raster_band_without_depth_test_draws)
{
    static const uint8_t white[3] = {255, 255, 255};
    fx_plan_t plan;
    fx_vert_t a = vert(2 * ONE, 3 * ONE), b = vert(60 * ONE, 9 * ONE), c = vert(17 * ONE, 50 * ONE);
    static fx_depth_t z1[W * H];
    memset(&plan, 0, sizeof plan);
    plan.width = W;
    plan.height = H;
    for (int mode = FX_SHADE_FLAT; mode <= FX_SHADE_GOURAUD; mode++) {
        long n[2] = {0, 0}, zdiff = 0;
        if (!(mode == FX_SHADE_FLAT ? FX_ENABLE_FLAT : FX_ENABLE_GOURAUD))
            continue;
        for (int zt = 1; zt >= 0; zt--) {
            fx_band_t band = full_band();
            band.ztest = zt;
            memset(pixels, 0, sizeof pixels);
            memset(depth, 0, sizeof depth);
            fx_raster_vertices(&plan, &band, &a, &b, &c, (fx_shading_t)mode, white, NULL);
            for (int i = 0; i < W * H; i++) {
                n[zt] += PX(i, 0) != 0;
                if (zt)
                    z1[i] = depth[i];
                else
                    zdiff += depth[i] != z1[i];
            }
        }
        CHECK(n[1] > 1000);
        CHECK_EQ(n[0], n[1]);
        /* where the test always runs, the depths it writes are the same too
         * (the Gouraud loop once stepped Z only for bands that test) */
        if (!FX_ENABLE_DEPTH_SKIP)
            CHECK_EQ(zdiff, 0);
    }
}

/* The depth test draws every pixel of a triangle at the far plane (q near
 * 2^14, Z near its floor) into an empty band, however far its pixels lie
 * from vertex 0 (the planes' 32-bit reference, plane32, drifts by up to
 * (W + H) / 2 units there): the same pixels as without the test. */
FX_TEST(raster_far_plane_pixels_all_drawn)
{
    enum { FW = 2048, FH = 64 };
    uint8_t *px = malloc((size_t)FW * FH * 3);
    fx_depth_t *zb = malloc((size_t)FW * FH * sizeof *zb);
#if FX_TRACK_IDS
    uint32_t *idb = malloc((size_t)FW * FH * sizeof *idb);
#endif
    static const uint8_t rgb[3] = {255, 255, 255};
    fx_plan_t plan;
    long missing = 0, covered = 0;

    CHECK(px != NULL && zb != NULL);
    if (!px || !zb)
        goto out;
    memset(&plan, 0, sizeof plan);
    plan.width = FW;
    plan.height = FH;
    for (int it = 0; it < 40; it++) {
        fx_vert_t v[3];
        fx_band_t band;
        long drawn = 0, cov = 0;
        v[0] = vert(2000 * ONE + (int32_t)(rng() % ONE), 30 * ONE + (int32_t)(rng() % ONE));
        v[1] = vert(10 * ONE + (int32_t)(rng() % ONE), 2 * ONE);
        v[2] = vert(12 * ONE + (int32_t)(rng() % ONE), 60 * ONE);
        v[0].q = (1u << 14) + (rng() % (1u << 14));
        v[1].q = 1u << 14;
        v[2].q = (1u << 14) + 40;
        memset(&band, 0, sizeof band);
        band.lines = FH;
        band.width = FW;
        band.format = TU_FORMAT;
        band.pixels = px;
        band.depth = zb;
#if FX_TRACK_IDS
        band.ids = idb;
#endif
        for (int pass = 0; pass < 2; pass++) {
            memset(px, 0, (size_t)FW * FH * 3);
            memset(zb, 0, (size_t)FW * FH * sizeof *zb);
            band.ztest = pass == 0;
            fx_raster_vertices(&plan, &band, &v[0], &v[1], &v[2], FX_ENABLE_FLAT ? FX_SHADE_FLAT : FX_SHADE_GOURAUD,
                               rgb, NULL);
            for (int i = 0; i < FW * FH; i++)
                *(pass == 0 ? &drawn : &cov) += tu_chan_at(px, TU_FORMAT, (size_t)i, 0) == V(255, 0);
        }
        missing += cov - drawn;
        covered += cov;
    }
    CHECK(covered > 100000); /* the triangles cover the band */
    CHECK_EQ(missing, 0);
out:
    free(px);
    free(zb);
#if FX_TRACK_IDS
    free(idb);
#endif
}

/* Vertices beyond the guard band (only a direct call can pass them) are not
 * drawn, and their differences overflow nothing (the sanitizer build runs
 * this). */
/* A band in a pixel format the build does not have draws nothing (in
 * fixel-tests built without RGB888 or RGB565: make test's matrix); one in
 * a format it has draws. */
FX_TEST(raster_format_not_compiled_in_draws_nothing)
{
    static const uint8_t rgb[3] = {255, 255, 255};
    const int has[2] = {FX_ENABLE_RGB888, FX_ENABLE_RGB565};
    fx_vert_t v[3] = {vert(ONE / 2, ONE / 2), vert(W * ONE, ONE / 2), vert(ONE / 2, H * ONE)};
    fx_plan_t plan;

    memset(&plan, 0, sizeof plan);
    for (int f = 0; f < 2; f++) {
        fx_band_t band = full_band();
        int drawn = 0;
        band.format = f ? FX_FORMAT_RGB565 : FX_FORMAT_RGB888;
        memset(pixels, 0, sizeof pixels);
        memset(depth, 0, sizeof depth);
        fx_raster_vertices(&plan, &band, &v[0], &v[1], &v[2], COVER_MODE, rgb, NULL);
        for (size_t i = 0; i < sizeof pixels; i++)
            drawn += pixels[i] != 0;
        if (has[f])
            CHECK_MSG(drawn > 0, "format %d: nothing drawn", f);
        else
            CHECK_MSG(drawn == 0, "format %d (not compiled in): %d bytes drawn", f, drawn);
    }
}

FX_TEST(raster_beyond_guard_band_not_drawn)
{
    fx_plan_t plan;
    fx_band_t band = full_band();
    fx_vert_t v[3] = {vert(-(1 << 30), 100), vert(1 << 30, 200), vert(0, 1 << 30)};
    static const uint8_t rgb[3] = {255, 255, 255};
    int drawn = 0;

    memset(&plan, 0, sizeof plan);
    memset(pixels, 0, sizeof pixels);
    memset(depth, 0, sizeof depth);
    fx_raster_vertices(&plan, &band, &v[0], &v[1], &v[2], FX_SHADE_FLAT, rgb, NULL);
    fx_raster_vertices(&plan, &band, &v[0], &v[1], &v[2], FX_SHADE_GOURAUD, rgb, NULL);
    for (int i = 0; i < W * H * 3; i++)
        drawn += pixels[i] != 0;
    CHECK_EQ(drawn, 0);
}
