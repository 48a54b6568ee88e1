/*
 * Changed-band skipping (fixel/framestate.h): animated sequences rendered
 * with a frame state, where only the changed bands are drawn and flushed,
 * must equal a full redraw of every frame byte for byte, at several band
 * heights and both pixel formats; and the state must not skip what it has
 * not seen (first frame, after a flush failure, another band height).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../sim/load.h"
#include "fixel/framestate.h"
#include "harness.h"
#include "testutil.h"

typedef struct anim {
    fx_scene_t s;
    sim_scene_mem_t mem;
    fx_object_t *objs;
    const fx_object_t *base;
    fx_vec3_t eye0;
} anim_t;

static int anim_load(anim_t *a, const char *rel)
{
    char path[512], err[512];
    memset(a, 0, sizeof *a);
    snprintf(path, sizeof path, "%s/../scenes/%s", fx_test_dir, rel);
    if (sim_load_scene(path, &a->s, &a->mem, err, sizeof err) < 0) {
        CHECK_MSG(0, "%s", err);
        return -1;
    }
    a->base = a->s.objects;
    a->objs = malloc((size_t)a->s.nobjects * sizeof *a->objs);
    memcpy(a->objs, a->base, (size_t)a->s.nobjects * sizeof *a->objs);
    a->s.objects = a->objs;
    a->eye0 = a->s.camera.eye;
    return 0;
}

static void anim_free(anim_t *a)
{
    free(a->objs);
    sim_scene_free(&a->mem);
}

/* One sequence: each entry of moves is (object to move or -1, dx in
 * 1/16 units, rotate y in degrees, eye dx in 1/16 units); -1 -1 ... = repeat
 * the previous frame unchanged. Returns the number of bands skipped. */
typedef struct move {
    int obj, dx16, rot, eye16;
} move_t;

/* Without FX_ENABLE_FRAMESTATE a frame state is refused. Returns 1 then. */
static int refused_without_framestate(anim_t *a)
{
    if (FX_ENABLE_FRAMESTATE)
        return 0;
    size_t fs = fx_framestate_size(a->s.height, 16);
    fx_framestate_t *st = malloc(fs);
    uint8_t *img = malloc((size_t)a->s.width * (size_t)a->s.height * 3);
    fx_render_opts_t o;
    CHECK_EQ(fx_framestate_init(st, fs, a->s.height, 16), 0);
    fx_render_opts_default(&o);
    o.state = st;
    CHECK_EQ(tu_render_opts(&a->s, &o, 16, TU_FORMAT, img, NULL),
             -ENOTSUP);
    free(st);
    free(img);
    return 1;
}

/* Load a scene for a frame-state test: 0 when the test is to run; -1 when
 * not (load failed; or a feature it needs, feature_ok == 0, or the frame
 * state is compiled out, whose refusal is checked instead). */
static int anim_ready(anim_t *a, const char *rel, int feature_ok)
{
    if (anim_load(a, rel) < 0)
        return -1;
    if (!feature_ok)
        CHECK_EQ(fx_render_work_size(&a->s), 0); /* the scene is refused */
    if (!feature_ok || refused_without_framestate(a)) {
        anim_free(a);
        return -1;
    }
    return 0;
}

static long run_sequence(anim_t *a, const move_t *moves, int n, int band, fx_format_t fmt,
                         int shading)
{
    size_t npx = (size_t)a->s.width * (size_t)a->s.height * 3;
    uint8_t *panel = calloc(npx, 1), *full = calloc(npx, 1);
    size_t fs = fx_framestate_size(a->s.height, band);
    fx_framestate_t *st = malloc(fs);
    long skipped = 0;

    CHECK_EQ(fx_framestate_init(st, fs, a->s.height, band), 0);
    for (int k = 0; k < n; k++) {
        fx_render_opts_t o, of;
        fx_render_stats_t rs;
        tu_render_t info = {0};
        if (moves[k].obj >= 0) {
            fx_object_t *ob = &a->objs[moves[k].obj];
            ob->translate.x += moves[k].dx16 * 4096;
            ob->rotate_deg.y += moves[k].rot * 65536;
        }
        a->s.camera.eye.x += moves[k].eye16 * 4096;
        fx_render_opts_default(&o);
        o.shading_override = shading;
        o.state = st;
        o.stats = &rs;
        CHECK_EQ(tu_render_opts(&a->s, &o, band, fmt, panel, &info), 0);
        CHECK(info.order_ok);
        CHECK_EQ(info.bands, rs.bands - rs.bands_unchanged);
        skipped += rs.bands_unchanged;
        if (k == 0)
            CHECK_EQ(rs.bands_unchanged, 0);
        if (k > 0 && moves[k].obj < 0 && moves[k].eye16 == 0)
            CHECK_EQ(rs.bands_unchanged, rs.bands); /* nothing moved: nothing sent */
        /* the reference: every band drawn, with the depth test everywhere */
        fx_render_opts_default(&of);
        of.shading_override = shading;
        of.depth_skip = 0;
        CHECK_EQ(tu_render_opts(&a->s, &of, band, fmt, full, NULL), 0);
        CHECK_MSG(memcmp(panel, full, npx) == 0, "frame %d band %d format %d: skipped frame differs", k,
                  band, (int)fmt);
    }
    free(st);
    free(panel);
    free(full);
    return skipped;
}

static const move_t cube_moves[] = {
    {-1, 0, 0, 0}, {1, 0, 20, 0}, {1, 0, 20, 0}, {-1, 0, 0, 0}, {1, 3, 0, 0},
    {0, -2, 0, 0}, {-1, 0, 0, 2}, {-1, 0, 0, 0},
};

FX_TEST(framestate_trio_sequence_equals_full_redraw)
{
    static const int bands[] = {1, 7, 16, 240};
    const int shading = tu_own_or_enabled(FX_ENABLE_GOURAUD, FX_SHADE_GOURAUD); /* the trio: all Gouraud */
    anim_t a;
    if (anim_ready(&a, "peer/trio.scene", 1) < 0)
        return;
    for (size_t b = 0; b < sizeof bands / sizeof bands[0]; b++) {
        fx_format_t fmt = b & 1 && FX_ENABLE_RGB565 ? FX_FORMAT_RGB565 : TU_FORMAT;
        long sk = run_sequence(&a, cube_moves, 8, bands[b], fmt, shading);
        memcpy(a.objs, a.base, (size_t)a.s.nobjects * sizeof *a.objs);
        a.s.camera.eye = a.eye0;
        if (bands[b] < a.s.height)
            CHECK_MSG(sk > 8, "band %d: only %ld bands skipped", bands[b], sk);
    }
    anim_free(&a);
}

FX_TEST(framestate_phong_flat_sequences)
{
    anim_t a;
    if (anim_ready(&a, "peer/trio.scene", 1) < 0)
        return;
    const fx_format_t f888 = TU_FORMAT;
    const fx_format_t f565 = FX_ENABLE_RGB565 ? FX_FORMAT_RGB565 : FX_FORMAT_RGB888;
    if (tu_mode_enabled(FX_SHADE_PHONG))
        CHECK(run_sequence(&a, cube_moves, 5, 16, f888, FX_SHADE_PHONG) > 0);
    if (tu_mode_enabled(FX_SHADE_FLAT))
        CHECK(run_sequence(&a, cube_moves, 5, 5, f565, FX_SHADE_FLAT) > 0);
    if (!tu_mode_enabled(FX_SHADE_PHONG) && !tu_mode_enabled(FX_SHADE_FLAT))
        CHECK(run_sequence(&a, cube_moves, 5, 5, f565, FX_SHADE_GOURAUD) > 0);
    anim_free(&a);
}

/* A caster that moves changes the shadow maps, so bands it never touches
 * (where its shadow falls) must be redrawn too. */
FX_TEST(framestate_shadow_caster_moves)
{
    static const move_t moves[] = {{-1, 0, 0, 0}, {0, 2, 0, 0}, {-1, 0, 0, 0}, {1, 0, 15, 0}};
    anim_t a;
    if (anim_ready(&a, "shadow/spot.scene", FX_ENABLE_SHADOWS && FX_ENABLE_PHONG && FX_ENABLE_SPOT) < 0)
        return;
    CHECK(run_sequence(&a, moves, 4, 16, TU_FORMAT, -1) > 0);
    anim_free(&a);
}

/* Ground-plane shadows: the band's mask changes where a moving caster's
 * shadow falls, in bands the caster itself does not reach. */
FX_TEST(framestate_plane_shadow_caster_moves)
{
    static const move_t moves[] = {{-1, 0, 0, 0}, {0, 3, 0, 0}, {-1, 0, 0, 0}, {2, 0, 30, 0}, {1, -2, 0, 0}};
    anim_t a;
    if (anim_ready(&a, "shadow/plane.scene",
                   FX_ENABLE_PLANE_SHADOWS && FX_ENABLE_FLAT && FX_ENABLE_GOURAUD && FX_ENABLE_PHONG) < 0)
        return;
    CHECK(run_sequence(&a, moves, 5, 16, TU_FORMAT, -1) > 0);
    CHECK(run_sequence(&a, moves, 5, 7, FX_ENABLE_RGB565 ? FX_FORMAT_RGB565 : FX_FORMAT_RGB888, -1) > 0);
    anim_free(&a);
}

static int fail_flush(void *ctx, int y0, int lines, const uint8_t *px)
{
    int *left = ctx;
    (void)y0;
    (void)lines;
    (void)px;
    return --*left < 0 ? -EIO : 0;
}

FX_TEST(framestate_errors_and_invalidation)
{
    anim_t a;
    if (anim_ready(&a, "peer/trio.scene", 1) < 0)
        return;
    int h = a.s.height, w = a.s.width;
    CHECK_EQ(fx_framestate_size(0, 1), 0);
    CHECK_EQ(fx_framestate_size(10, 11), 0);
    CHECK_EQ(fx_framestate_size(10, 0), 0);
    CHECK(fx_framestate_size(240, 16) >= sizeof(fx_framestate_t) + 15 * sizeof(fx_hash_t));
    size_t fs = fx_framestate_size(h, 16);
    fx_framestate_t *st = malloc(fs);
    CHECK_EQ(fx_framestate_init(st, fs - 1, h, 16), -ENOMEM);
    CHECK_EQ(fx_framestate_init(NULL, fs, h, 16), -EINVAL);
    CHECK_EQ(fx_framestate_init(st, fs, h, 16), 0);

    fx_render_opts_t o;
    fx_render_stats_t rs;
    fx_render_opts_default(&o);
    o.shading_override = tu_own_or_enabled(FX_ENABLE_GOURAUD, FX_SHADE_GOURAUD);
    o.state = st;
    o.stats = &rs;
    size_t ws = fx_render_work_size_opts(&a.s, &o, h);
    void *work = malloc(ws);
    uint8_t *line = malloc((size_t)w * 16 * 3);
    fx_depth_t *depth = malloc((size_t)w * 16 * sizeof *depth);
    int left = 5;
    fx_target_t t = {.line_buf = line, .depth_buf = depth, .band_lines = 16,
                     .format = TU_FORMAT,
                     .flush = fail_flush, .flush_ctx = &left};
    const uint32_t frame_bytes = (uint32_t)(w * h * fx_format_bpp(t.format));
#if FX_TRACK_IDS
    t.id_buf = malloc((size_t)w * 16 * sizeof(uint32_t));
#endif
    /* a flush fails half-way: the next frame sends every band again */
    CHECK_EQ(fx_render(&a.s, &o, work, ws, &t), -EIO);
    left = 1000;
    CHECK_EQ(fx_render(&a.s, &o, work, ws, &t), 0);
    CHECK_EQ(rs.bands_unchanged, 0);
    CHECK_EQ(rs.bytes_flushed, frame_bytes);
    CHECK_EQ(fx_render(&a.s, &o, work, ws, &t), 0);
    CHECK_EQ(rs.bands_unchanged, rs.bands);
    CHECK_EQ(rs.bytes_skipped, frame_bytes);
    CHECK_EQ(rs.bytes_flushed, 0);
    /* reset: everything again */
    fx_framestate_reset(st);
    CHECK_EQ(fx_render(&a.s, &o, work, ws, &t), 0);
    CHECK_EQ(rs.bands_unchanged, 0);
    /* another pixel format: everything again */
    if (FX_ENABLE_RGB888 && FX_ENABLE_RGB565) {
        t.format = FX_FORMAT_RGB565;
        CHECK_EQ(fx_render(&a.s, &o, work, ws, &t), 0);
        CHECK_EQ(rs.bands_unchanged, 0);
    }
    /* a state made for another band height is refused */
    t.band_lines = 8;
    CHECK_EQ(fx_render(&a.s, &o, work, ws, &t), -EINVAL);
    /* the background is part of every band */
    t.band_lines = 16;
    CHECK_EQ(fx_render(&a.s, &o, work, ws, &t), 0);
    CHECK_EQ(rs.bands_unchanged, rs.bands);
    a.s.background.r ^= 0x1000;
    CHECK_EQ(fx_render(&a.s, &o, work, ws, &t), 0);
    CHECK_EQ(rs.bands_unchanged, 0);
    /* so is every light */
    a.s.lights[0].diffuse.g -= 0x100;
    CHECK_EQ(fx_render(&a.s, &o, work, ws, &t), 0);
    CHECK_EQ(rs.bands_unchanged, 0);
#if FX_TRACK_IDS
    free(t.id_buf);
#endif
    free(st);
    free(work);
    free(line);
    free(depth);
    anim_free(&a);
}

FX_TEST(framestate_hash_sees_every_word)
{
    int32_t w[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    fx_hash_t h0, h1;
    fx_hash_init(&h0);
    fx_hash_words(&h0, w, 8);
    for (int i = 0; i < 8; i++)
        for (int bit = 0; bit < 32; bit += 7) {
            w[i] ^= (int32_t)(1u << bit);
            fx_hash_init(&h1);
            fx_hash_words(&h1, w, 8);
            CHECK(h1.a != h0.a && h1.b != h0.b);
            w[i] ^= (int32_t)(1u << bit);
        }
    /* order matters */
    int32_t r[8] = {2, 1, 3, 4, 5, 6, 7, 8};
    fx_hash_init(&h1);
    fx_hash_words(&h1, r, 8);
    CHECK(!fx_hash_equal(h0, h1));
}
