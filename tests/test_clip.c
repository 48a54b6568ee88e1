/*
 * Clipping in clip space: crossing the near plane, fully behind, far
 * outside the guard band; attributes interpolate linearly.
 */
#include <string.h>

#include "fixel/clip.h"
#include "harness.h"
#include "testutil.h"

static void plan_for(fx_plan_t *p)
{
    memset(p, 0, sizeof *p);
    p->width = 100;
    p->height = 80;
    p->near_z = tu_q16(0.5);
    p->far_z = tu_q16(50);
}

static fx_vert_t cv(double x, double y, double w)
{
    fx_vert_t v;
    memset(&v, 0, sizeof v);
    v.cx = tu_q16(x);
    v.cy = tu_q16(y);
    v.cw = tu_q16(w);
    /* attributes that are linear in clip space: copies of x, y, w */
    v.attr[0] = v.cx;
    v.attr[1] = v.cy;
    v.attr[2] = v.cw;
    return v;
}

FX_TEST(clip_inside_unchanged)
{
    fx_plan_t p;
    fx_vert_t out[FX_CLIP_MAX_VERTS];
    fx_vert_t a = cv(0, 0, 2), b = cv(1, 0, 2), c = cv(0, 1, 3);
    plan_for(&p);
    CHECK_EQ(fx_clip_outcode(&p, &a) | fx_clip_outcode(&p, &b) | fx_clip_outcode(&p, &c), 0);
    CHECK_EQ(fx_clip_triangle(&p, &a, &b, &c, 3, out), 3);
    CHECK_EQ(out[0].cx, a.cx);
    CHECK_EQ(out[1].cx, b.cx);
    CHECK_EQ(out[2].cw, c.cw);
    /* projected: centre of a 100 x 80 screen for x = y = 0 */
    CHECK_EQ(out[0].sx, 50 << FX_SUBPIXEL_BITS);
    CHECK_EQ(out[0].sy, 40 << FX_SUBPIXEL_BITS);
    CHECK_NEAR(out[0].q, (uint32_t)1 << 28, 1); /* near / w = 0.25 in Q2.30, within 1 */
}

FX_TEST(clip_crossing_near_gives_quad_on_plane)
{
    fx_plan_t p;
    fx_vert_t out[FX_CLIP_MAX_VERTS];
    fx_vert_t a = cv(0, 0, -1), b = cv(1, 0, 2), c = cv(0, 1, 2);
    int n, on_plane = 0;
    plan_for(&p);
    CHECK(fx_clip_outcode(&p, &a) & FX_OUT_NEAR);
    n = fx_clip_triangle(&p, &a, &b, &c, 3, out);
    CHECK_EQ(n, 4);
    for (int i = 0; i < n; i++) {
        CHECK(out[i].cw >= p.near_z);
        on_plane += out[i].cw == p.near_z;
        /* linear attributes follow the interpolated position (+-1 LSB) */
        CHECK_NEAR(out[i].attr[0], out[i].cx, 1);
        CHECK_NEAR(out[i].attr[1], out[i].cy, 1);
        CHECK(out[i].q <= (uint32_t)1 << 30);
    }
    CHECK_EQ(on_plane, 2);
    /* the edge a-b crosses w = 0.5 at t = 0.5: x = 0.5 */
    int found = 0;
    for (int i = 0; i < n; i++)
        found += out[i].cw == p.near_z && out[i].cy == 0 && out[i].cx >= tu_q16(0.5) - 1 &&
                 out[i].cx <= tu_q16(0.5) + 1;
    CHECK_EQ(found, 1);
}

FX_TEST(clip_fully_behind_or_beyond_far_is_empty)
{
    fx_plan_t p;
    fx_vert_t out[FX_CLIP_MAX_VERTS];
    fx_vert_t a = cv(0, 0, -1), b = cv(1, 0, -2), c = cv(0, 1, 0.2);
    fx_vert_t d = cv(0, 0, 60), e = cv(1, 0, 70), f = cv(0, 1, 51);
    plan_for(&p);
    CHECK_EQ(fx_clip_triangle(&p, &a, &b, &c, 3, out), 0);
    CHECK_EQ(fx_clip_triangle(&p, &d, &e, &f, 3, out), 0);
    CHECK(fx_clip_outcode(&p, &a) & fx_clip_outcode(&p, &b) & fx_clip_outcode(&p, &c) & FX_OUT_NEAR);
    CHECK(fx_clip_outcode(&p, &d) & FX_OUT_FAR);
}

FX_TEST(clip_huge_triangle_stays_in_guard_band)
{
    fx_plan_t p;
    fx_vert_t out[FX_CLIP_MAX_VERTS];
    fx_vert_t a = cv(-3000, -3000, 1), b = cv(3000, -3000, 1), c = cv(0, 6000, 1);
    int n;
    int32_t lim_x = (int32_t)((FX_GUARD + 1) * 50) << FX_SUBPIXEL_BITS;
    plan_for(&p);
    CHECK(fx_clip_outcode(&p, &a) & FX_OUT_GUARD);
    n = fx_clip_triangle(&p, &a, &b, &c, 3, out);
    CHECK(n >= 3);
    for (int i = 0; i < n; i++) {
        int64_t g = (int64_t)FX_GUARD * out[i].cw;
        CHECK(out[i].cx >= -g && out[i].cx <= g);
        CHECK(out[i].cy >= -g && out[i].cy <= g);
        CHECK(out[i].sx >= -lim_x && out[i].sx <= lim_x);
    }
    /* it covered the whole screen, so the clipped polygon is the guard square */
    CHECK_EQ(n, 4);
}

FX_TEST(clip_polygon_keeps_winding)
{
    fx_plan_t p;
    fx_vert_t out[FX_CLIP_MAX_VERTS];
    fx_vert_t a = cv(-0.5, -0.5, 1), b = cv(0.5, -0.5, 1), c = cv(0, 0.5, 0.2);
    int n;
    int64_t area = 0;
    plan_for(&p);
    n = fx_clip_triangle(&p, &a, &b, &c, 0, out);
    CHECK(n >= 3);
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        area += (int64_t)out[i].sx * out[j].sy - (int64_t)out[j].sx * out[i].sy;
    }
    /* counter-clockwise with y up (a -> b -> c here) = negative with y down */
    CHECK(area < 0);
}

/* fx_clip_outcode (32-bit tests where |cw| < 2^29, 64-bit beyond) against
 * the definition in 64 bits, at the ends of that range, the int32 ends
 * and random magnitudes. */
static unsigned outcode_ref(const fx_plan_t *p, int32_t cx, int32_t cy, int32_t cw)
{
    const int64_t w = cw, g = (int64_t)FX_GUARD * cw;
    return (cw < p->near_z ? FX_OUT_NEAR : 0u) | (cw > p->far_z ? FX_OUT_FAR : 0u) |
           (cx < -g || cx > g || cy < -g || cy > g ? FX_OUT_GUARD : 0u) | (cx < -w ? FX_OUT_LEFT : 0u) |
           (cx > w ? FX_OUT_RIGHT : 0u) | (cy < -w ? FX_OUT_BOTTOM : 0u) | (cy > w ? FX_OUT_TOP : 0u);
}

FX_TEST(clip_outcode_equals_definition)
{
    static const int32_t ends[] = {INT32_MIN, INT32_MIN + 1, -(1 << 29) - 1, -(1 << 29), -(1 << 29) + 1,
                                   -536870911 / 4, -1, 0, 1, (1 << 29) / 4, (1 << 29) - 1, 1 << 29,
                                   (1 << 29) + 1, INT32_MAX - 1, INT32_MAX};
    const int ne = (int)(sizeof ends / sizeof ends[0]);
    fx_plan_t p;
    long bad = 0, n = 0;
    uint32_t x = 12345;
    plan_for(&p);
    for (int i = 0; i < ne; i++)
        for (int j = 0; j < ne; j++)
            for (int k = 0; k < ne; k++, n++) {
                fx_vert_t v = cv(0, 0, 1);
                v.cx = ends[i], v.cy = ends[j], v.cw = ends[k];
                bad += fx_clip_outcode(&p, &v) != outcode_ref(&p, v.cx, v.cy, v.cw);
            }
    for (int i = 0; i < 100000; i++, n++) {
        fx_vert_t v = cv(0, 0, 1);
        int32_t c[3];
        for (int k = 0; k < 3; k++) {
            x = x * 1664525u + 1013904223u;
            const int32_t m = (int32_t)((x >> 1) >> (x & 31u));
            c[k] = x & 0x20u ? -m : m;
        }
        v.cx = c[0], v.cy = c[1], v.cw = c[2];
        bad += fx_clip_outcode(&p, &v) != outcode_ref(&p, v.cx, v.cy, v.cw);
    }
    CHECK_MSG(bad == 0, "fx_clip_outcode: %ld of %ld differ from the definition", bad, n);
}
