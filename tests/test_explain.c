/*
 * fx_plan_explain: the lines name what runs and what is skipped, with the
 * reason, for scenes whose plan is known.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../sim/load.h"
#include "fixel/explain.h"
#include "harness.h"
#include "testutil.h"

typedef struct lines {
    char text[8192];
    int n;
} lines_t;

static void collect(void *ctx, const char *line)
{
    lines_t *l = ctx;
    size_t len = strlen(l->text), add = strlen(line);
    CHECK(add < FX_EXPLAIN_LINE_MAX);
    CHECK(strchr(line, '\n') == NULL);
    if (len + add + 2 < sizeof l->text) {
        memcpy(l->text + len, line, add);
        l->text[len + add] = '\n';
        l->text[len + add + 1] = '\0';
    }
    l->n++;
}

static int explain(const char *rel, int shading, lines_t *out)
{
    char path[512], err[512];
    fx_scene_t s;
    sim_scene_mem_t mem;
    fx_plan_t p;
    fx_render_opts_t o;
    int rc = -1;
    memset(out, 0, sizeof *out);
    memset(&mem, 0, sizeof mem);
    snprintf(path, sizeof path, "%s/../scenes/%s", fx_test_dir, rel);
    if (sim_load_scene(path, &s, &mem, err, sizeof err) < 0) {
        CHECK_MSG(0, "%s", err);
        return -1;
    }
    fx_render_opts_default(&o);
    o.shading_override = shading;
    if (fx_plan_init(&p, &s, &o) == 0) {
        rc = fx_plan_explain(&p, &s, collect, out);
        CHECK_EQ(rc, out->n);
        CHECK_EQ(fx_plan_explain(NULL, &s, collect, out), -EINVAL);
        CHECK_EQ(fx_plan_explain(&p, &s, NULL, out), -EINVAL);
    }
    sim_scene_free(&mem);
    return rc;
}

#define HAS(l, str) CHECK_MSG(strstr((l)->text, str) != NULL, "missing line: %s\n%s", str, (l)->text)

FX_TEST(explain_trio)
{
    lines_t l;
    if (!FX_ENABLE_GOURAUD) {
        CHECK(explain("peer/trio.scene", -1, &l) < 0);
        return;
    }
    if (explain("peer/trio.scene", -1, &l) < 0)
        return;
    /* 5 frame lines, 5 per light (1), 8 per object (3) */
    CHECK_EQ(l.n, 5 + 5 + 3 * 8);
    HAS(&l, "frame: shadow pass: skip (shadows none)\n");
    HAS(&l, "frame: gouraud path: run (some object is drawn gouraud)\n");
    HAS(&l, "frame: phong path: skip (no object is drawn phong)\n");
    HAS(&l, "light 0 (point): attenuation: run (kc kl kq not 1 0 0)\n");
    HAS(&l, "light 0 (point): spot factor: skip (not a spot light)\n");
    HAS(&l, "light 0 (point): shadow map: skip");
    HAS(&l, "object 1 (cube): shading: gouraud (its own)\n");
    HAS(&l, "object 1 (cube): back faces: skip (culled: cull back)\n");
    HAS(&l, "object 2 (grid): depth-test skip: run");
    HAS(&l, "object 1 (cube): model products: skip (only moved: vertices translated, normals as they are)\n");
    HAS(&l, "object 0 (sphere): phong span evaluator: skip (not phong");
    HAS(&l, "object 0 (sphere): every light: run (no light is skipped for it)\n");
    /* the same scene drawn phong: one point light, Blinn, attenuation <= 1 */
    if (!FX_ENABLE_PHONG || !FX_SHADE_SPAN || explain("peer/trio.scene", FX_SHADE_PHONG, &l) < 0)
        return;
    HAS(&l, "object 0 (sphere): phong span evaluator: run (light samples interpolated");
}

FX_TEST(explain_shadow_and_override)
{
    lines_t l;
    if (!FX_ENABLE_SHADOWS || !FX_ENABLE_FLAT || !FX_ENABLE_SPOT) {
        /* the scene (spot light, shadow buffer) cannot be planned */
        CHECK(explain("shadow/spot.scene", FX_SHADE_FLAT, &l) < 0);
        return;
    }
    if (explain("shadow/spot.scene", FX_SHADE_FLAT, &l) < 0)
        return;
    HAS(&l, "frame: shadow pass: run (shadow lights with casters)\n");
    HAS(&l, "frame: shadow maps: 1 of 64 x 64 texels, 2 casting objects\n");
    HAS(&l, "frame: flat path: run");
    HAS(&l, "frame: shading override: run");
    HAS(&l, "light 0 (spot): spot factor: run (spot light)\n");
    HAS(&l, "light 0 (spot): shadow map: run");
    HAS(&l, "object 0 (sphere): shading: flat (override)\n");
    HAS(&l, "object 2 (plane): casts: skip");
    HAS(&l, "object 1 (torus): depth-test skip: skip (not a convex mesh under cull back)\n");
    HAS(&l, "object 1 (torus): model products: run (rotated or scaled: 9 products a vertex)\n");
    HAS(&l, "object 2 (plane): model products: run");
}

/* The demo's spot light aims at the ground in front of the left and middle
 * spheres: its cone misses the right sphere, the torus and the cube. */
FX_TEST(explain_spot_misses)
{
    lines_t l;
    if (!FX_ENABLE_SHADOWS || !FX_ENABLE_SPOT) {
        CHECK(explain("demo.scene", -1, &l) < 0);
        return;
    }
    /* a shading mode compiled out: every object Phong, or what the build has */
    if (explain("demo.scene", tu_own_or_enabled(FX_ENABLE_FLAT && FX_ENABLE_GOURAUD && FX_ENABLE_PHONG,
                                                FX_SHADE_PHONG), &l) < 0)
        return;
    HAS(&l, "object 0 (sphere): every light: run (no light is skipped for it)\n");
    HAS(&l, "object 1 (sphere): every light: run");
    HAS(&l, "object 2 (sphere): every light: skip (a spot light's cone misses it: that light is skipped for it)\n");
    HAS(&l, "object 3 (torus): every light: skip");
    HAS(&l, "object 4 (cube): every light: skip");
    HAS(&l, "object 5 (plane): every light: run");
}
