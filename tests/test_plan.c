/*
 * The render plan's per-object light skipping (fx_plan_object_lights): a
 * spot light left out for the objects its cone misses changes no byte of
 * the image, in every shading mode and at several band heights, on the
 * bundled scenes with spot lights; the demo's spot is left out for the
 * objects it misses and kept for those it lights; opts.light_skip = 0
 * keeps every light.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../sim/load.h"
#include "fixel/plan.h"
#include "harness.h"
#include "testutil.h"


FX_TEST(plan_light_skip_same_image)
{
    static const char *const scenes[] = {"demo.scene", "shadow/spot.scene"};
    static const int bands[] = {1, 16, 37};
    int planned = 0;
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
        fx_scene_t s;
        sim_scene_mem_t mem;
        if (tu_load_bundled(scenes[i], &s, &mem) < 0)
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
                fx_format_t fmt = FX_ENABLE_RGB888 ? FX_FORMAT_RGB888 : FX_FORMAT_RGB565;
                o.light_skip = 1;
                CHECK_EQ(tu_render_opts(&s, &o, bands[k], fmt, a, NULL), 0);
                o.light_skip = 0;
                CHECK_EQ(tu_render_opts(&s, &o, bands[k], fmt, b, NULL), 0);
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
    if (fx_plan_init(&p, &s, &o) < 0) {
        CHECK(!FX_ENABLE_SPOT || !FX_ENABLE_FLAT || !FX_ENABLE_PHONG || !FX_ENABLE_SHADOWS);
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
