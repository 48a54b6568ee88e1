/*
 * Triangle bins and the band-level depth-test skip (fixel/bin.h): every
 * bundled scene, in every shading mode and at several band heights, gives
 * the same bytes with the skip as with the depth test in every band; the
 * skip happens where it should (empty bands, one convex object) and not
 * where two objects meet; fx_mesh_convex tells convex meshes from others.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../sim/load.h"
#include "fixel/bin.h"
#include "fixel/plan.h"
#include "harness.h"
#include "testutil.h"


/* Renders with and without the skip; returns the bands drawn without the
 * depth test (stats of the skipping render). */
static int same_with_skip(const fx_scene_t *s, int shading, int band, fx_format_t fmt, const char *name)
{
    size_t n = (size_t)s->width * (size_t)s->height * 3;
    uint8_t *a = calloc(n, 1), *b = calloc(n, 1);
    fx_render_opts_t o;
    fx_render_stats_t rs;
    fx_render_opts_default(&o);
    o.shading_override = shading;
    o.stats = &rs;
    CHECK_EQ(tu_render_opts(s, &o, band, fmt, a, NULL), 0);
    o.depth_skip = 0;
    o.stats = NULL;
    CHECK_EQ(tu_render_opts(s, &o, band, fmt, b, NULL), 0);
    CHECK_MSG(memcmp(a, b, n) == 0, "%s shading %d band %d: depth-test skip changes the image", name,
              shading, band);
    free(a);
    free(b);
    return rs.bands_no_depth;
}

FX_TEST(bin_depth_skip_same_image_bundled_scenes)
{
    static const char *const scenes[] = {"peer/sphere.scene", "peer/trio.scene", "demo.scene",
                                         "shadow/spot.scene", "shadow/point.scene", "shadow/plane.scene"};
    static const int bands[] = {1, 16, 37};
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
        fx_scene_t s;
        sim_scene_mem_t mem;
        if (tu_load_bundled(scenes[i], &s, &mem) < 0)
            continue;
        for (int mode = -1; mode <= FX_SHADE_PHONG; mode++) {
            fx_scene_t t = s;
            fx_render_opts_t o;
            fx_plan_t p;
            fx_render_opts_default(&o);
            o.shading_override = mode;
            if (fx_plan_init(&p, &t, &o) < 0 || fx_render_work_size(&t) == 0)
                continue; /* a feature of the scene compiled out */
            for (size_t b = 0; b < sizeof bands / sizeof bands[0]; b++)
                same_with_skip(&s, mode, bands[b], b == 1 && FX_ENABLE_RGB565 ? FX_FORMAT_RGB565 : TU_FORMAT,
                               scenes[i]);
        }
        sim_scene_free(&mem);
    }
}

/* The convex sphere turned to many orientations and sizes, with the
 * depth test skipped in every band it alone reaches. */
FX_TEST(bin_depth_skip_sphere_orientations)
{
    fx_scene_t s;
    sim_scene_mem_t mem;
    fx_object_t obj;
    int skipped = 0;
    if (tu_load_bundled("peer/sphere.scene", &s, &mem) < 0)
        return;
    CHECK_EQ(s.nobjects, 1);
    CHECK(s.meshes[s.objects[0].mesh].convex);
    obj = s.objects[0];
    s.objects = &obj;
    for (int k = 0; k < 12; k++) {
        obj.rotate_deg = tu_vec(k * 37 % 360, k * 53 % 360, k * 11 % 360);
        obj.scale = tu_vec(0.6 + 0.1 * (k % 5), 0.7 + 0.05 * k, 1.0);
        skipped += same_with_skip(&s, k % 3 == 0 ? tu_own_or_enabled(FX_ENABLE_GOURAUD, FX_SHADE_GOURAUD)
                                                 : tu_mode_or_enabled(FX_SHADE_GOURAUD),
                                  1 + k * 5, TU_FORMAT, "sphere");
    }
    /* FX_ENABLE_DEPTH_SKIP=0: every band tests depth */
    if (FX_ENABLE_DEPTH_SKIP)
        CHECK_MSG(skipped > 100, "only %d bands without the depth test", skipped);
    else
        CHECK_EQ(skipped, 0);
    sim_scene_free(&mem);
}

FX_TEST(bin_depth_needed_decisions)
{
    fx_scene_t s;
    sim_scene_mem_t mem;
    fx_render_opts_t o;
    fx_render_stats_t rs;
    size_t n;
    uint8_t *img;
    if (tu_load_bundled("peer/trio.scene", &s, &mem) < 0)
        return;
    n = (size_t)s.width * (size_t)s.height * 3;
    img = malloc(n);
    fx_render_opts_default(&o);
    o.shading_override = tu_own_or_enabled(FX_ENABLE_GOURAUD, FX_SHADE_GOURAUD);
    o.stats = &rs;
    /* one band for the whole image: sphere, cube and grid overlap in it */
    CHECK_EQ(tu_render_opts(&s, &o, s.height, TU_FORMAT, img, NULL), 0);
    CHECK_EQ(rs.bands, 1);
    CHECK_EQ(rs.bands_no_depth, 0);
    /* one-line bands: some reach only one object, some two */
    CHECK_EQ(tu_render_opts(&s, &o, 1, TU_FORMAT, img, NULL), 0);
    if (!FX_ENABLE_DEPTH_SKIP) { /* compiled out: every band tests depth */
        CHECK_EQ(rs.bands_no_depth, 0);
        free(img);
        sim_scene_free(&mem);
        return;
    }
    CHECK(rs.bands_no_depth > 0 && rs.bands_no_depth < rs.bands);
    /* with cull none the same object's back faces land too: no skip
     * except in empty bands */
    fx_object_t objs[3];
    memcpy(objs, s.objects, sizeof objs);
    for (int i = 0; i < 3; i++)
        objs[i].cull_back = 0;
    s.objects = objs;
    CHECK_EQ(tu_render_opts(&s, &o, 1, TU_FORMAT, img, NULL), 0);
    CHECK_EQ(rs.bands_no_depth, rs.bands_empty);
    o.depth_skip = 0;
    CHECK_EQ(tu_render_opts(&s, &o, 1, TU_FORMAT, img, NULL), 0);
    CHECK_EQ(rs.bands_no_depth, 0);
    free(img);
    sim_scene_free(&mem);
}

FX_TEST(bin_mesh_convex)
{
    static const char *const yes[] = {"peer/sphere.scene"};
    fx_scene_t s;
    sim_scene_mem_t mem;
    (void)yes;
    if (tu_load_bundled("demo.scene", &s, &mem) < 0)
        return;
    for (int i = 0; i < s.nmeshes; i++) {
        const char *nm = s.meshes[i].name;
        int want = strcmp(nm, "torus") != 0; /* sphere, cube, plane are convex */
        CHECK_MSG(fx_mesh_convex(&s.meshes[i]) == want, "mesh %s: convex %d", nm, !want);
        CHECK_EQ(s.meshes[i].convex, want);
    }
    sim_scene_free(&mem);

    /* a roof (two faces meeting at a ridge) seen from above is convex, the
     * same turned into a valley is not */
    fx_vec3_t p[4] = {tu_vec(-1, 0, -1), tu_vec(-1, 0, 1), tu_vec(1, 0, 1), tu_vec(1, 0, -1)};
    uint16_t roof[6] = {0, 1, 2, 0, 2, 3};
    fx_mesh_t m;
    memset(&m, 0, sizeof m);
    m.nverts = 4;
    m.ntris = 2;
    m.pos = p;
    m.normal = p;
    m.tris = roof;
    p[1].y = p[3].y = tu_q16(0.5); /* ridge along 1-3? no: diagonal 0-2 is the fold */
    p[1].y = p[3].y = 0;
    p[0].y = p[2].y = tu_q16(0.5); /* the fold 0-2 is high: a ridge */
    CHECK_EQ(fx_mesh_convex(&m), 1);
    p[0].y = p[2].y = tu_q16(-0.5); /* low: a valley */
    CHECK_EQ(fx_mesh_convex(&m), 0);
    /* flat within the tolerance (2^-12 of the extent) still counts as convex */
    p[0].y = p[2].y = -1;
    CHECK_EQ(fx_mesh_convex(&m), 1);
    m.ntris = 0;
    CHECK_EQ(fx_mesh_convex(&m), 0);
    CHECK_EQ(fx_mesh_convex(NULL), 0);
}
