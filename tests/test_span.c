/*
 * The Phong span evaluator (fixel/shade.h, the span paths of src/raster.c)
 * against the general evaluator at every pixel: the same scene rendered both
 * ways (fx_render_opts_t.shade_span) must agree within 1 LSB on every pixel,
 * in scenes that take each of its paths: the colour or the samples as
 * quadratics over triangles, runs along spans (three lights), large
 * triangles near a light, shininess 2 to 200, every band height. Built
 * without Phong (or a feature a scene needs), the scenes must be refused.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../sim/load.h"
#include "harness.h"
#include "testutil.h"

/* fx_render's result for a Phong scene: -EINVAL with Phong compiled out. */
#define PHONG_RC (FX_ENABLE_PHONG ? 0 : -EINVAL)
/* ... for shadow/spot.scene: -ENOTSUP without spot lights or shadow buffers
 * (refused before the shading mode is looked at). */
#define SPOT_RC (!FX_ENABLE_SHADOWS || !FX_ENABLE_SPOT ? -ENOTSUP : PHONG_RC)

/* Renders scene_rel (relative to tests/) both ways in the tests' format;
 * returns the largest channel difference (in RGB565 the least 8-bit one the
 * two truncated values allow, tu_chan_dist) and counts the pixels that
 * differ at all. want: what
 * fx_render returns in this build (0; or the refusal of a feature the scene
 * needs compiled out, checked both ways: then 0, nothing differs). */
static int span_vs_general(const char *scene_rel, int shading, int band, int want, size_t *ndiff)
{
    char path[512], err[512];
    fx_scene_t s;
    sim_scene_mem_t mem;
    fx_render_opts_t o;
    uint8_t *a, *b;
    size_t n;
    int maxd = -1;

    memset(&mem, 0, sizeof mem);
    *ndiff = 0;
    snprintf(path, sizeof path, "%s/%s", fx_test_dir, scene_rel);
    if (sim_load_scene(path, &s, &mem, err, sizeof err) < 0) {
        CHECK_MSG(0, "%s", err);
        return -1;
    }
    n = (size_t)s.width * (size_t)s.height * 3;
    a = calloc(n, 1);
    b = calloc(n, 1);
    fx_render_opts_default(&o);
    o.shading_override = shading;
    CHECK_EQ(tu_render_opts(&s, &o, band, TU_FORMAT, a, NULL), want);
    o.shade_span = 0;
    CHECK_EQ(tu_render_opts(&s, &o, band, TU_FORMAT, b, NULL), want);
    maxd = 0;
    for (size_t i = 0; i < n && want == 0; i += 3) {
        int d = 0;
        for (int c = 0; c < 3; c++) {
            int e = tu_chan_dist(a[i + c], b[i + c], c);
            d = e > d ? e : d;
        }
        *ndiff += d != 0;
        maxd = d > maxd ? d : maxd;
    }
    if (want == 0)
        printf("span vs general, %-28s band %2d: max %d LSB, %zu of %zu pixels differ\n", scene_rel, band,
               maxd, *ndiff, n / 3);
    free(a);
    free(b);
    sim_scene_free(&mem);
    return maxd;
}

FX_TEST(span_sphere_phong)
{
    size_t nd;
    CHECK(span_vs_general("../scenes/peer/sphere.scene", FX_SHADE_PHONG, 16, PHONG_RC, &nd) <= 1);
    CHECK(nd * 10 < 240 * 240); /* both approximate the model: < 10 % off by one */
}

/* The colour runs (src/raster.c span_phong_tri_runs_loop) across
 * terminators, silhouettes and highlights, one and two lights: narrow
 * highlights, the steep ramps at their edges and bends between a run's
 * knots, where three knots can miss the shape between them (phong_peak_ok),
 * and the specular term's cut at h.m = 0 (a kink). What each scene needs
 * is in its header. */
FX_TEST(span_runs_terminators_highlights)
{
    static const struct {
        const char *scene;
        int w, h;
    } sc[] = {
        {"data/span/terminator.scene", 200, 150}, {"data/span/narrow.scene", 800, 600},
        {"data/span/ramp.scene", 640, 480},       {"data/span/bend.scene", 640, 480},
        {"data/span/silhouette.scene", 1024, 768},
    };
    size_t nd;
    for (size_t i = 0; i < sizeof sc / sizeof sc[0]; i++) {
        CHECK(span_vs_general(sc[i].scene, -1, 16, PHONG_RC, &nd) <= 1);
        CHECK(nd * 10 < (size_t)sc[i].w * (size_t)sc[i].h);
    }
}

FX_TEST(span_two_lights)
{
    size_t nd;
    CHECK(span_vs_general("data/span/two.scene", -1, 16, PHONG_RC, &nd) <= 1);
    CHECK(nd * 10 < 200 * 150);
}

/* The per-triangle paths at every band height (two lights: quadratics
 * over triangles where the checks allow). */
FX_TEST(span_two_lights_every_band)
{
    static const int bands[] = {1, 7, 150};
    size_t nd;
    for (size_t i = 0; i < sizeof bands / sizeof bands[0]; i++) {
        CHECK(span_vs_general("data/span/two.scene", -1, bands[i], PHONG_RC, &nd) <= 1);
        CHECK(nd * 10 < 200 * 150);
    }
}

/* The hard cases: a highlight of shininess 1024 between the nodes of a
 * two-triangle plane (lost_highlight) and on the peer sphere (sphere1024),
 * colours near saturation whose quadratic overshoots (black_pixels), a
 * floor triangle close to a point light whose colour no quadratic fits
 * (fit4lsb), a grazing mirror angle (graze1), no light at all (nolight). */
FX_TEST(span_hard_cases)
{
    static const char *const scenes[] = {
        "data/span/lost_highlight.scene", "data/span/sphere1024.scene", "data/span/black_pixels.scene",
        "data/span/fit4lsb.scene",        "data/span/graze1.scene",     "data/span/nolight.scene",
    };
    size_t nd;
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++)
        CHECK(span_vs_general(scenes[i], -1, 16, PHONG_RC, &nd) <= 1);
}

FX_TEST(span_three_lights_every_band)
{
    static const int bands[] = {1, 7, 16, 150};
    size_t nd;
    for (size_t i = 0; i < sizeof bands / sizeof bands[0]; i++) {
        CHECK(span_vs_general("data/span/lights.scene", -1, bands[i], PHONG_RC, &nd) <= 1);
        CHECK(nd * 10 < 200 * 150);
    }
}

/* A light that the span evaluator does not cover (spot): the general
 * evaluator runs either way, so the images are the same. */
FX_TEST(span_scene_not_covered)
{
    size_t nd;
    CHECK_EQ(span_vs_general("../scenes/shadow/spot.scene", FX_SHADE_PHONG, 16, SPOT_RC, &nd), 0);
    CHECK_EQ(nd, 0);
}
