/*
 * Ground-plane shadows (src/planeshadow.c): the projected casters' mask on
 * hand-computed pixels (directional and point lights), a caster's shadow in
 * the rendered frame in every shading mode, two overlapping casters no
 * darker than one, identical frames at every band height, nothing darkened
 * off the plane, no self-shadow of the plane and nothing on a lit plane
 * without casters, the slab (casters under the plane or above the light
 * cast nothing), bad arguments.
 *
 * The hand-built world: the plane z = 0 seen straight on by tu_scene's
 * camera at (0, 0, 5), fov 60, 64 x 64 pixels. Pixel (px, py) sees the
 * plane point x = ((px + 0.5) / 32 - 1) T, y = (1 - (py + 0.5) / 32) T,
 * T = 5 tan 30 degrees.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fixel/planeshadow.h"
#include "harness.h"
#include "testutil.h"

#if !FX_ENABLE_PLANE_SHADOWS
#include "fixel/plan.h"

/* Ground-plane shadows compiled out: a scene asking for them is refused. */
FX_TEST(pshadow_compiled_out_refused)
{
    fx_scene_t s;
    fx_plan_t plan;
    fx_render_opts_t opts;
    tu_scene(&s, 8, 8, 3.0);
    s.nlights = 1;
    memset(s.lights, 0, sizeof s.lights);
    s.lights[0].type = FX_LIGHT_DIRECTIONAL;
    s.lights[0].dir = tu_vec(0, -1, 0);
    s.lights[0].kc = Q16_ONE;
    s.lights[0].shadow = 1;
    s.shadow_mode = FX_SHADOWS_PLANE;
    s.shadow_plane[1] = Q16_ONE;
    fx_render_opts_default(&opts);
    CHECK_EQ(fx_plan_init(&plan, &s, &opts), -ENOTSUP);
    CHECK_EQ(fx_render_work_size(&s), 0);
}
#else

#define W 64
#define H 64

typedef struct world {
    fx_scene_t s;
    tu_quad_mesh_t quads[4];
    fx_mesh_t meshes[4];
    fx_material_t mat;
    fx_object_t objs[4];
} world_t;

static world_t WD;
/* phong, or the first mode the configuration has */
#define MODE (FX_ENABLE_PHONG ? FX_SHADE_PHONG : FX_ENABLE_GOURAUD ? FX_SHADE_GOURAUD : FX_SHADE_FLAT)
static uint8_t IMG[W * H * 3], BASE[W * H * 3];

/* The ground quad (half-size ground_half, on z = 0) and nothing else; a
 * directional or point light added with light_*. */
static void world_init(double ground_half)
{
    memset(&WD, 0, sizeof WD);
    tu_scene(&WD.s, W, H, 5.0);
    strcpy(WD.mat.name, "m");
    WD.mat.ambient = tu_rgb(1, 1, 1);
    WD.mat.diffuse = tu_rgb(1, 1, 1);
    WD.mat.shininess = tu_q16(8);
    WD.s.ambient = tu_rgb(0.2, 0.2, 0.2);
    WD.s.materials = &WD.mat, WD.s.nmaterials = 1;
    WD.s.meshes = WD.meshes;
    WD.s.objects = WD.objs;
    WD.s.shadow_mode = FX_SHADOWS_PLANE;
    WD.s.shadow_plane[2] = 65536; /* 0 0 1 0: z = 0 */
    tu_quad(&WD.quads[0], ground_half);
    WD.meshes[0] = WD.quads[0].mesh;
    WD.s.nmeshes = 1;
}

/* An object: quad mesh of half-size h (a new mesh) translated to (x, y, z). */
static fx_object_t *add_quad(double h, double x, double y, double z, int cast)
{
    int m = WD.s.nmeshes;
    fx_object_t *o;
    if (h > 0) {
        tu_quad(&WD.quads[m], h);
        WD.meshes[m] = WD.quads[m].mesh;
        WD.s.nmeshes++;
    } else {
        m = 0; /* the ground mesh */
    }
    o = &WD.objs[WD.s.nobjects++];
    memset(o, 0, sizeof *o);
    o->mesh = (uint16_t)m;
    o->shading = MODE;
    o->scale = tu_vec(1, 1, 1);
    o->translate = tu_vec(x, y, z);
    o->cull_back = 1;
    o->cast = (uint8_t)cast;
    return o;
}

static fx_light_t *light(fx_light_type_t type, double a, double b, double c)
{
    fx_light_t *l = &WD.s.lights[WD.s.nlights++];
    memset(l, 0, sizeof *l);
    l->type = type;
    if (type == FX_LIGHT_DIRECTIONAL)
        l->dir = tu_vec(a, b, c);
    else
        l->pos = tu_vec(a, b, c);
    l->diffuse = tu_rgb(1, 1, 1);
    l->kc = 65536;
    l->cutoff_deg = tu_q16(45);
    l->shadow = 1;
    return l;
}

static double T_HALF(void) { return 5.0 * tan(30.0 * 3.14159265358979323846 / 180.0); }
static double pix_x(int px) { return ((px + 0.5) / 32.0 - 1.0) * T_HALF(); }
static double pix_y(int py) { return (1.0 - (py + 0.5) / 32.0) * T_HALF(); }

/* -1 when the plane point of pixel (px, py) lies within 0.01 world units
 * (0.11 pixel, far above the Q16.16 and sub-pixel errors) of the edge of
 * the rectangle [x0, x1] x [y0, y1]; else 1 inside, 0 outside. */
static int in_rect(int px, int py, double x0, double x1, double y0, double y1)
{
    const double e = 0.01;
    double x = pix_x(px), y = pix_y(py);
    if (x > x0 + e && x < x1 - e && y > y0 + e && y < y1 - e)
        return 1;
    if (x < x0 - e || x > x1 + e || y < y0 - e || y > y1 + e)
        return 0;
    return -1;
}

/* The mask of the whole frame as one band, for the current world. */
static int MASK[W * H];
static int mask_frame(int band_lines)
{
    static uint64_t work[8192];
    fx_render_opts_t opts;
    fx_plan_t plan;
    fx_pshadow_t ps;
    int rc;

    fx_render_opts_default(&opts);
    if (fx_plan_init(&plan, &WD.s, &opts) < 0)
        return -1;
    if (fx_pshadow_work_size(&WD.s, band_lines) > sizeof work)
        return -1;
    rc = fx_pshadow_build(&ps, &WD.s, &plan, 0, band_lines, work, sizeof work);
    if (rc < 0)
        return rc;
    for (int y0 = 0; y0 < H; y0 += band_lines) {
        int lines = H - y0 < band_lines ? H - y0 : band_lines;
        fx_pshadow_band(&ps, y0, lines);
        for (int i = 0; i < lines * W; i++)
            MASK[y0 * W + i] = ps.active && fx_pshadow_masked(&ps, (size_t)i);
    }
    return ps.active;
}

/* Mask pixels set against the rectangle: returns the number of mismatches
 * (away from the edges) and counts the pixels inside. */
static int mask_mismatches(double x0, double x1, double y0, double y1, int *inside)
{
    int bad = 0;
    *inside = 0;
    for (int py = 0; py < H; py++)
        for (int px = 0; px < W; px++) {
            int r = in_rect(px, py, x0, x1, y0, y1);
            if (r < 0)
                continue;
            *inside += r;
            bad += MASK[py * W + px] != r;
        }
    return bad;
}

static int render(int shading, int band)
{
    return tu_render(&WD.s, shading, band, TU_FORMAT, IMG, NULL);
}

/* The frame without shadows into BASE. */
static int render_base(int shading)
{
    fx_shadow_mode_t m = WD.s.shadow_mode;
    int rc;
    WD.s.shadow_mode = FX_SHADOWS_NONE;
    rc = tu_render(&WD.s, shading, 16, TU_FORMAT, BASE, NULL);
    WD.s.shadow_mode = m;
    return rc;
}

static int px_differs(int px, int py)
{
    return memcmp(&IMG[(py * W + px) * 3], &BASE[(py * W + px) * 3], 3) != 0;
}

/* The caster: a quad of half 0.5 at z = 1.5 under the light (1, 0, -1):
 * its shadow is the square x in [1, 2], y in [-0.5, 0.5] on the plane. */
static void oblique_world(void)
{
    world_init(4.0);
    add_quad(0, 0, 0, 0, 0);
    add_quad(0.5, 0, 0, 1.5, 1);
    light(FX_LIGHT_DIRECTIONAL, 1, 0, -1);
}

FX_TEST(pshadow_mask_directional_hand_computed)
{
    int inside;
    oblique_world();
    CHECK_EQ(mask_frame(H), 1);
    CHECK_EQ(mask_mismatches(1.0, 2.0, -0.5, 0.5, &inside), 0);
    /* x from 1 to 2 is 11 pixel columns (0.0902 per pixel), y 11 rows */
    CHECK(inside >= 100 && inside <= 121);
}

FX_TEST(pshadow_mask_point_hand_computed)
{
    int inside;
    /* light at (-1, 0, 4), caster half 0.25 at z = 2: magnified 4 / (4 - 2)
     * = 2 about the light, the square x in [0.5, 1.5], y in [-0.5, 0.5] */
    world_init(4.0);
    add_quad(0, 0, 0, 0, 0);
    add_quad(0.25, 0, 0, 2.0, 1);
    light(FX_LIGHT_POINT, -1, 0, 4);
    CHECK_EQ(mask_frame(H), 1);
    CHECK_EQ(mask_mismatches(0.5, 1.5, -0.5, 0.5, &inside), 0);
    CHECK(inside >= 100);
    /* the spot light projects as a point light from its position */
    WD.s.lights[0].type = FX_LIGHT_SPOT;
    WD.s.lights[0].dir = tu_vec(1, 0, -4);
    if (!FX_ENABLE_SPOT) { /* compiled out: the scene is refused */
        fx_plan_t plan;
        fx_render_opts_t opts;
        fx_render_opts_default(&opts);
        CHECK_EQ(fx_plan_init(&plan, &WD.s, &opts), -ENOTSUP);
        return;
    }
    CHECK_EQ(mask_frame(H), 1);
    CHECK_EQ(mask_mismatches(0.5, 1.5, -0.5, 0.5, &inside), 0);
}

FX_TEST(pshadow_shadow_pixels_every_shading)
{
    for (int mode = 0; mode < 3; mode++) {
        int bad = 0, dark = 0;
        if (!tu_mode_enabled(mode))
            continue;
        oblique_world();
        CHECK_EQ(render_base(mode), 0);
        CHECK_EQ(render(mode, 16), 0);
        for (int py = 0; py < H; py++)
            for (int px = 0; px < W; px++) {
                int r = in_rect(px, py, 1.0, 2.0, -0.5, 0.5);
                if (fabs(pix_x(px)) < 0.75 && fabs(pix_y(py)) < 0.75)
                    continue; /* the caster's own image (|x|, |y| < 0.72 on the plane) */
                if (r < 0)
                    continue;
                if (r) {
                    /* ambient only: 0.2 of white, 51 */
                    const uint8_t *c = &IMG[(py * W + px) * 3];
                    dark += c[0] == tu_chan(51, 0) && c[1] == tu_chan(51, 1) && c[2] == tu_chan(51, 2);
                    bad += c[0] != tu_chan(51, 0);
                } else {
                    bad += px_differs(px, py);
                }
            }
        CHECK_MSG(bad == 0, "shading %d: %d pixels wrong", mode, bad);
        CHECK_MSG(dark >= 100, "shading %d: %d shadowed pixels", mode, dark);
    }
}

FX_TEST(pshadow_overlap_not_darker_than_one)
{
    static uint8_t one[W * H * 3];
    int overlap = 0, bad = 0;
    /* two casters whose shadows overlap on x in [1.3, 2], y in [-0.5, 0.5] */
    oblique_world();
    add_quad(0.5, 0.3, 0, 1.5, 1);
    CHECK_EQ(render(MODE, 16), 0);
    memcpy(one, IMG, sizeof one);
    WD.objs[2].cast = 0; /* the second one no longer casts (still drawn) */
    CHECK_EQ(render(MODE, 16), 0);
    for (int py = 0; py < H; py++)
        for (int px = 0; px < W; px++)
            if (in_rect(px, py, 1.3, 2.0, -0.5, 0.5) == 1) {
                overlap++;
                bad += memcmp(&one[(py * W + px) * 3], &IMG[(py * W + px) * 3], 3) != 0;
                bad += IMG[(py * W + px) * 3] != tu_chan(51, 0);
            }
    CHECK(overlap >= 60);
    CHECK_EQ(bad, 0);
    /* both casting: every shadowed pixel of the frame has the one-shadow colour */
    WD.objs[2].cast = 1;
    CHECK_EQ(mask_frame(H), 1);
    for (int i = 0; i < W * H; i++)
        if (MASK[i] && one[i * 3] != tu_chan(51, 0) && one[i * 3] != IMG[i * 3])
            bad++;
    CHECK_EQ(bad, 0);
}

FX_TEST(pshadow_identical_at_every_band_height)
{
    static uint8_t ref[W * H * 3];
    static int mref[W * H];
    oblique_world();
    add_quad(0.3, -1.0, 1.0, 0.8, 1);
    WD.s.lights[0].type = FX_LIGHT_POINT;
    WD.s.lights[0].pos = tu_vec(-2, 1, 3);
    for (int mode = 0; mode < 3; mode++) {
        if (!tu_mode_enabled(mode))
            continue;
        CHECK_EQ(render(mode, H), 0);
        memcpy(ref, IMG, sizeof ref);
        for (int b = 1; b < H; b += b < 4 ? 1 : 9) {
            CHECK_EQ(render(mode, b), 0);
            CHECK_MSG(memcmp(ref, IMG, sizeof ref) == 0, "shading %d band %d differs", mode, b);
        }
    }
    CHECK_EQ(mask_frame(H), 1);
    memcpy(mref, MASK, sizeof mref);
    for (int b = 1; b < H; b += 5) {
        CHECK_EQ(mask_frame(b), 1);
        CHECK(memcmp(mref, MASK, sizeof mref) == 0);
    }
}

FX_TEST(pshadow_nothing_outside_the_plane)
{
    int on = 0, bad = 0;
    /* ground half 1.4: the shadow square (x 1 .. 2) runs off its edge onto
     * a backdrop 0.5 behind the plane, parallel to it but not on it */
    world_init(1.4);
    add_quad(0, 0, 0, 0, 1);
    add_quad(0.5, 0, 0, 1.5, 1);
    add_quad(6.0, 0, 0, -0.5, 1);
    light(FX_LIGHT_DIRECTIONAL, 1, 0, -1);
    CHECK_EQ(render_base(tu_mode_or_enabled(FX_SHADE_GOURAUD)), 0);
    CHECK_EQ(render(tu_mode_or_enabled(FX_SHADE_GOURAUD), 5), 0);
    for (int py = 0; py < H; py++)
        for (int px = 0; px < W; px++) {
            double x = pix_x(px), y = pix_y(py);
            int on_plane = fabs(x) < 1.39 && fabs(y) < 1.39, off = fabs(x) > 1.41 || fabs(y) > 1.41;
            if (pix_x(px) < 0.9)
                continue; /* the caster */
            if (on_plane && in_rect(px, py, 1.0, 2.0, -0.5, 0.5) == 1)
                on += px_differs(px, py);
            else if (off)
                bad += px_differs(px, py); /* backdrop or plane outside the shadow */
        }
    CHECK(on >= 20);
    CHECK_EQ(bad, 0);
}

/* Largest channel difference between IMG and BASE (in RGB565 the least
 * 8-bit one their truncated values allow, tu_chan_dist). */
static int max_diff(void)
{
    int m = 0;
    for (int i = 0; i < W * H * 3; i++) {
        int d = tu_chan_dist(IMG[i], BASE[i], i % 3);
        m = d > m ? d : m;
    }
    return m;
}

/* Exact in flat; Gouraud's shadowed spans interpolate the lights' terms
 * apart from the rest, and phong's take the general evaluator where the
 * unshadowed spans take the span evaluator: within 1 LSB of those. */
FX_TEST(pshadow_lit_plane_without_caster_is_unchanged)
{
    /* the plane casting (onto itself: nothing), no other caster */
    for (int mode = 0; mode < 3; mode++) {
        if (!tu_mode_enabled(mode))
            continue;
        world_init(4.0);
        add_quad(0, 0, 0, 0, 1);
        light(FX_LIGHT_POINT, 0.5, 0.3, 3);
        CHECK_EQ(render_base(mode), 0);
        CHECK_EQ(render(mode, 16), 0);
        CHECK_MSG(max_diff() <= (mode != FX_SHADE_FLAT), "shading %d: off by %d", mode, max_diff());
        CHECK_EQ(mask_frame(H), 1);
        for (int i = 0; i < W * H; i++)
            CHECK_EQ(MASK[i], 0);
        /* a caster drawn but flagged cast off: no shadow pass at all */
        add_quad(0.5, 0, 0, 1.5, 0);
        WD.objs[0].cast = 0;
        CHECK_EQ(render_base(mode), 0);
        CHECK_EQ(render(mode, 16), 0);
        CHECK_EQ(max_diff(), 0);
    }
}

FX_TEST(pshadow_slab_under_plane_and_above_light)
{
    int inside;
    /* point light at z = 2: a caster at z = 3 (beyond it) and one at
     * z = -1 (under the plane) cast nothing */
    world_init(4.0);
    add_quad(0, 0, 0, 0, 0);
    add_quad(0.5, 0, 0, 3.0, 1);
    add_quad(0.5, 0, 0, -1.0, 1);
    light(FX_LIGHT_POINT, -1, 0, 2);
    CHECK_EQ(mask_frame(H), 1);
    for (int i = 0; i < W * H; i++)
        CHECK_EQ(MASK[i], 0);
    /* a caster crossing the plane: only its part above (z in [0, 1]) casts.
     * A square in the y z plane at x = 0, y and z in [-1, 1], light
     * directional (1, 0, -1): the part z in [0, 1] lands on x in [0, 1] */
    world_init(4.0);
    add_quad(0, 0, 0, 0, 0);
    add_quad(1.0, 0, 0, 0, 1)->rotate_deg = tu_vec(0, 90, 0);
    light(FX_LIGHT_DIRECTIONAL, 1, 0, -1);
    CHECK_EQ(mask_frame(16), 1);
    CHECK_EQ(mask_mismatches(0.0, 1.0, -1.0, 1.0, &inside), 0);
    CHECK(inside >= 200);
}

FX_TEST(pshadow_light_on_plane_or_along_it)
{
    world_init(4.0);
    add_quad(0, 0, 0, 0, 0);
    add_quad(0.5, 0, 0, 1.5, 1);
    light(FX_LIGHT_POINT, 3, 0, 0);
    CHECK_EQ(mask_frame(H), 0);
    WD.s.lights[0].type = FX_LIGHT_DIRECTIONAL;
    WD.s.lights[0].dir = tu_vec(1, 0, 0);
    CHECK_EQ(mask_frame(H), 0);
    /* a point light 0.002 above the plane, a caster 0.0019 above it: the
     * largest magnification (131 / 7 LSB) stays finite and covers the view */
    WD.s.lights[0].type = FX_LIGHT_POINT;
    WD.s.lights[0].pos = tu_vec(0, 0, 0.002);
    WD.objs[1].translate = tu_vec(0, 0, 0.0019);
    CHECK_EQ(mask_frame(H), 1);
    {
        int n = 0;
        for (int i = 0; i < W * H; i++)
            n += MASK[i];
        CHECK_EQ(n, W * H);
    }
    /* the caster at the light's height: above the slab, nothing (and no
     * division by zero) */
    WD.objs[1].translate = tu_vec(0, 0, 0.002);
    CHECK_EQ(mask_frame(H), 1);
    {
        int n = 0;
        for (int i = 0; i < W * H; i++)
            n += MASK[i];
        CHECK_EQ(n, 0);
    }
    WD.objs[1].translate = tu_vec(0, 0, 1.5);
    WD.s.lights[0].type = FX_LIGHT_DIRECTIONAL;
    /* a light under the plane (the plane's sign is immaterial) */
    WD.s.lights[0].dir = tu_vec(1, 0, -1);
    WD.s.shadow_plane[2] = -65536;
    CHECK_EQ(mask_frame(H), 1);
}

FX_TEST(pshadow_coplanar_and_distance)
{
    static uint64_t work[1024];
    fx_render_opts_t opts;
    fx_plan_t plan;
    fx_pshadow_t ps;
    world_init(4.0);
    add_quad(0, 0, 0, 0, 0);
    add_quad(0.5, 0, 0, 1.5, 1);
    light(FX_LIGHT_POINT, 0, 0, 4);
    /* the plane 0 0 2 -1 (z = 0.5), given at an odd scale */
    WD.s.shadow_plane[2] = 2 * 65536;
    WD.s.shadow_plane[3] = -65536;
    fx_render_opts_default(&opts);
    CHECK_EQ(fx_plan_init(&plan, &WD.s, &opts), 0);
    CHECK_EQ(plan.shadow_plane, 1);
    CHECK_EQ(plan.nshadow, 1);
    CHECK_EQ(fx_pshadow_build(&ps, &WD.s, &plan, 0, 4, work, sizeof work), 0);
    CHECK_NEAR(fx_pshadow_distance(&ps, tu_vec(3, -2, 2)) / 65536.0, 1.5, 1e-4);
    CHECK_NEAR(fx_pshadow_distance(&ps, tu_vec(0, 0, 0)) / 65536.0, -0.5, 1e-4);
    CHECK(fx_pshadow_coplanar(&ps, tu_vec(0, 0, 0.5), tu_vec(100, 3, 0.5), tu_vec(-7, 9, 0.5)));
    CHECK(!fx_pshadow_coplanar(&ps, tu_vec(0, 0, 0.5), tu_vec(1, 0, 0.5), tu_vec(0, 1, 0.51)));
    CHECK(fx_pshadow_coplanar(&ps, tu_vec(0, 0, 0.5), tu_vec(1, 0, 0.5), tu_vec(0, 1, 0.5005)));
}

FX_TEST(pshadow_bad_arguments)
{
    static uint64_t work[1024];
    fx_render_opts_t opts;
    fx_plan_t plan;
    fx_pshadow_t ps;
    oblique_world();
    fx_render_opts_default(&opts);
    CHECK_EQ(fx_plan_init(&plan, &WD.s, &opts), 0);
    CHECK_EQ(fx_pshadow_build(NULL, &WD.s, &plan, 0, 4, work, sizeof work), -EINVAL);
    CHECK_EQ(fx_pshadow_build(&ps, NULL, &plan, 0, 4, work, sizeof work), -EINVAL);
    CHECK_EQ(fx_pshadow_build(&ps, &WD.s, NULL, 0, 4, work, sizeof work), -EINVAL);
    CHECK_EQ(fx_pshadow_build(&ps, &WD.s, &plan, 1, 4, work, sizeof work), -EINVAL);
    CHECK_EQ(fx_pshadow_build(&ps, &WD.s, &plan, -1, 4, work, sizeof work), -EINVAL);
    CHECK_EQ(fx_pshadow_build(&ps, &WD.s, &plan, 0, 0, work, sizeof work), -EINVAL);
    CHECK_EQ(fx_pshadow_build(&ps, &WD.s, &plan, 0, 4, NULL, sizeof work), -EINVAL);
    CHECK_EQ(fx_pshadow_build(&ps, &WD.s, &plan, 0, 4, work, fx_pshadow_work_size(&WD.s, 4) - 1),
             -ENOMEM);
    CHECK_EQ(ps.active, 0);
    CHECK_EQ(fx_pshadow_work_size(NULL, 4), 0);
    CHECK_EQ(fx_pshadow_work_size(&WD.s, 0), 0);
    /* 4 caster vertices and 2 triangles (the ground does not cast), a 4 x 64-pixel mask */
    CHECK_EQ(fx_pshadow_work_size(&WD.s, 4), 4 * sizeof(fx_pshadow_vert_t) + 8 + 32);
    /* the render workspace shrinks with the band, and is enough */
    CHECK(fx_render_work_size_band(&WD.s, 4) < fx_render_work_size(&WD.s));
    CHECK_EQ(fx_render_work_size_band(&WD.s, H), fx_render_work_size(&WD.s));
    CHECK_EQ(fx_render_work_size_band(&WD.s, 0), 0);
}
#endif /* FX_ENABLE_PLANE_SHADOWS */
