/*
 * The render plan's per-object light skipping (fx_plan_object_lights): a
 * spot light left out for the objects its cone misses changes no byte of
 * the image, in every shading mode and at several band heights, on the
 * bundled scenes with spot lights; the demo's spot is left out for the
 * objects it misses and kept for those it lights; opts.light_skip = 0
 * keeps every light.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../sim/load.h"
#include "fixel/plan.h"
#include "fixel/vecmat.h"
#include "harness.h"
#include "testutil.h"


FX_TEST(plan_light_skip_same_image)
{
    /* the bundled scenes with spot lights, and meshes far from their
     * origins, tiny scales, an origin outside the world */
    static const char *const scenes[] = {"../scenes/demo.scene", "../scenes/shadow/spot.scene",
                                         "data/lightskip/far.scene", "data/lightskip/small.scene",
                                         "data/lightskip/ovf.scene"};
    static const int bands[] = {1, 16, 37};
    int planned = 0;
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
        fx_scene_t s;
        sim_scene_mem_t mem;
        if (tu_load_test(scenes[i], &s, &mem) < 0)
            continue;
        size_t n = (size_t)s.width * (size_t)s.height * 3;
        uint8_t *a = calloc(n, 1), *b = calloc(n, 1);
        for (int mode = -1; mode <= FX_SHADE_PHONG && a && b; mode++) {
            fx_render_opts_t o;
            fx_plan_t p;
            fx_render_opts_default(&o);
            o.shading_override = mode;
            if (fx_plan_init(&p, &s, &o) < 0)
                continue; /* a feature of the scene compiled out */
            planned++;
            for (size_t k = 0; k < sizeof bands / sizeof bands[0]; k++) {
                fx_format_t fmt = TU_FORMAT;
                const int bl = bands[k] < s.height ? bands[k] : s.height;
                o.light_skip = 1;
                CHECK_EQ(tu_render_opts(&s, &o, bl, fmt, a, NULL), 0);
                o.light_skip = 0;
                CHECK_EQ(tu_render_opts(&s, &o, bl, fmt, b, NULL), 0);
                CHECK_MSG(memcmp(a, b, n) == 0, "%s shading %d band %d: light skipping changes the image",
                          scenes[i], mode, bands[k]);
            }
        }
        free(a);
        free(b);
        sim_scene_free(&mem);
    }
    /* both scenes have spot lights (and the demo shadows) */
    CHECK(planned > 0 || !FX_ENABLE_SPOT || !FX_ENABLE_SHADOWS);
}

FX_TEST(plan_light_skip_masks)
{
    fx_scene_t s;
    sim_scene_mem_t mem;
    fx_render_opts_t o;
    fx_plan_t p;
    if (tu_load_bundled("demo.scene", &s, &mem) < 0)
        return;
    fx_render_opts_default(&o);
    /* a shading mode compiled out: every object Phong, or what the build has */
    o.shading_override = tu_own_or_enabled(FX_ENABLE_FLAT && FX_ENABLE_GOURAUD && FX_ENABLE_PHONG, FX_SHADE_PHONG);
    if (fx_plan_init(&p, &s, &o) < 0) {
        CHECK(!FX_ENABLE_SPOT || !FX_ENABLE_SHADOWS);
        sim_scene_free(&mem);
        return;
    }
    /* light 2 is the spot: lights the ground and the left and middle
     * spheres' side of it, misses the right sphere, the torus, the cube */
    static const int lit[6] = {1, 1, 0, 0, 0, 1};
    for (int i = 0; i < s.nobjects; i++) {
        unsigned m = fx_plan_object_lights(&p, &s, i);
        CHECK_MSG(((m >> 2) & 1u) == (unsigned)lit[i], "object %d: spot %s", i, lit[i] ? "dropped" : "kept");
        CHECK_EQ(m & 3u, 3u); /* the directional and point lights always */
    }
    o.light_skip = 0;
    CHECK_EQ(fx_plan_init(&p, &s, &o), 0);
    for (int i = 0; i < s.nobjects; i++)
        CHECK_EQ(fx_plan_object_lights(&p, &s, i), FX_SHADE_ALL_LIGHTS);
    o.light_skip = 2;
    CHECK_EQ(fx_plan_init(&p, &s, &o), -EINVAL);
    sim_scene_free(&mem);
}

/* fx_scene_object_radius: every vertex, transformed as the renderer does
 * (fx_mat4_object, fx_mat4_apply), lies within the radius of the object's
 * translation, for random meshes far from and near their origins, scales
 * from 2^-14 to 2^6, rotations and translations; and the radius is not
 * much larger than the farthest vertex for unit scales. */
FX_TEST(plan_object_radius_holds_the_mesh)
{
    static fx_vec3_t pos[8], nrm[8];
    static uint16_t tris[3] = {0, 1, 2};
    fx_mesh_t mesh;
    fx_object_t obj;
    fx_scene_t s;
    uint32_t seed = 4242u;
    int cases = 0, tight = 0;
    memset(&s, 0, sizeof s);
    memset(&mesh, 0, sizeof mesh);
    memset(&obj, 0, sizeof obj);
    mesh.pos = pos;
    mesh.normal = nrm;
    mesh.tris = tris;
    mesh.nverts = 8;
    mesh.ntris = 1;
    s.meshes = &mesh;
    s.nmeshes = 1;
    s.objects = &obj;
    s.nobjects = 1;
    for (int it = 0; it < 3000; it++) {
        double u[16];
        for (int k = 0; k < 16; k++) {
            seed = seed * 1664525u + 1013904223u;
            u[k] = (seed >> 8) / 16777216.0;
        }
        double off = it % 3 == 0 ? 0 : pow(2, 14 * u[0]) * (u[1] < 0.5 ? -1 : 1);
        for (int v = 0; v < 8; v++) {
            seed = seed * 1664525u + 1013904223u;
            double a = (seed >> 8) / 16777216.0 - 0.5;
            seed = seed * 1664525u + 1013904223u;
            double b = (seed >> 8) / 16777216.0 - 0.5;
            seed = seed * 1664525u + 1013904223u;
            double c = (seed >> 8) / 16777216.0 - 0.5;
            double size = pow(2, 10 * u[2] - 4);
            pos[v] = tu_vec(off + a * size, off * 0.5 + b * size, c * size);
        }
        double sc = pow(2, 20 * u[3] - 14);
        obj.scale = tu_vec(sc * (0.5 + u[4]), sc * (0.5 + u[5]), sc * (0.5 + u[6]));
        obj.rotate_deg = tu_vec(360 * u[7], 360 * u[8], 360 * u[9]);
        obj.translate = tu_vec(200 * u[10] - 100, 200 * u[11] - 100, 200 * u[12] - 100);
        int64_t r = fx_scene_object_radius(&s, 0);
        if (r < 0)
            continue; /* a saturated matrix entry: no ball */
        fx_mat4_t m;
        fx_mat4_object(&m, obj.scale, obj.rotate_deg, obj.translate);
        double worst = 0;
        for (int v = 0; v < 8; v++) {
            fx_vec4_t w = fx_mat4_apply(&m, pos[v]);
            double dx = (double)w.x - obj.translate.x, dy = (double)w.y - obj.translate.y,
                   dz = (double)w.z - obj.translate.z, d = sqrt(dx * dx + dy * dy + dz * dz);
            worst = d > worst ? d : worst;
            CHECK_MSG(d <= (double)r, "case %d vertex %d: %.0f raw units out, radius %lld", it, v, d, (long long)r);
        }
        cases++;
        tight += worst > 65536.0 && (double)r < 1.05 * worst * 1.5 + 4096;
    }
    CHECK(cases > 2500);
    CHECK_MSG(tight > 100, "only %d of %d radii close to the mesh", tight, cases);
}
