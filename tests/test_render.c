/*
 * The whole renderer on small hand-built scenes, with the expected pixels
 * computed by hand from SCENE-FORMAT.md's formulas (in the tests' format,
 * TU_FORMAT: a build without RGB888 checks them truncated to RGB565).
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "fixel/pixel.h"
#include "fixel/plan.h"
#include "fixel/render.h"
#include "harness.h"
#include "testutil.h"

#define MAXW 64
static uint8_t img[MAXW * MAXW * 3], img2[MAXW * MAXW * 3];

static fx_material_t mat_plain(double amb, double dif, double spec)
{
    fx_material_t m;
    memset(&m, 0, sizeof m);
    strcpy(m.name, "m");
    m.ambient = tu_rgb(amb, amb, amb);
    m.diffuse = tu_rgb(dif, dif, dif);
    m.specular = tu_rgb(spec, spec, spec);
    m.shininess = tu_q16(16);
    return m;
}

static fx_object_t object_default(void)
{
    fx_object_t o;
    memset(&o, 0, sizeof o);
    o.shading = (fx_shading_t)tu_mode_or_enabled(FX_SHADE_GOURAUD);
    o.scale = tu_vec(1, 1, 1);
    o.cull_back = 1;
    o.cast = 1;
    return o;
}

/* Pixels of im (a TU_FORMAT frame) of the 8-bit colour (r, g, b), as the
 * format holds it (truncated in RGB565). */
static int count_rgb(const uint8_t *im, int n, int r, int g, int b)
{
    int c = 0;
    for (int i = 0; i < n; i++)
        c += im[3 * i] == tu_chan(r, 0) && im[3 * i + 1] == tu_chan(g, 1) && im[3 * i + 2] == tu_chan(b, 2);
    return c;
}

/* Ambient only: I_a rho_a = (0.5, 0.4, 0.2) * (1, 0.5, 1) = (0.5, 0.2, 0.2)
 * -> round(255 c) = (128, 51, 51) on every pixel, in every shading mode. */
FX_TEST(render_ambient_only_quad_fills_view)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m = mat_plain(0, 0, 0);
    fx_object_t o = object_default();
    tu_scene(&s, 40, 30, 2.0);
    tu_quad(&q, 10.0);
    m.ambient = tu_rgb(1, 0.5, 1);
    s.ambient = tu_rgb(0.5, 0.4, 0.2);
    s.meshes = &q.mesh, s.nmeshes = 1;
    s.materials = &m, s.nmaterials = 1;
    s.objects = &o, s.nobjects = 1;
    for (int mode = 0; mode < 3; mode++) {
        if (!tu_mode_enabled(mode))
            continue;
        CHECK_EQ(tu_render(&s, mode, 8, TU_FORMAT, img, NULL), 0);
        CHECK_EQ(count_rgb(img, 40 * 30, 128, 51, 51), 40 * 30);
    }
}

/* Directional light, rho_d = 0.5, I_d = 0.8, no ambient, no specular.
 * Straight on: s.m = 1 -> 0.4 -> 102. At 60 degrees: s.m = 0.5 -> 0.2 -> 51. */
FX_TEST(render_directional_diffuse_by_hand)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m = mat_plain(0, 0.5, 0);
    fx_object_t o = object_default();
    tu_scene(&s, 24, 24, 2.0);
    tu_quad(&q, 10.0);
    s.meshes = &q.mesh, s.nmeshes = 1;
    s.materials = &m, s.nmaterials = 1;
    s.objects = &o, s.nobjects = 1;
    s.nlights = 1;
    memset(&s.lights[0], 0, sizeof s.lights[0]);
    s.lights[0].type = FX_LIGHT_DIRECTIONAL;
    s.lights[0].dir = tu_vec(0, 0, -1);
    s.lights[0].diffuse = tu_rgb(0.8, 0.8, 0.8);
    s.lights[0].kc = Q16_ONE;
    for (int mode = 0; mode < 3; mode++) {
        if (!tu_mode_enabled(mode))
            continue;
        CHECK_EQ(tu_render(&s, mode, 5, TU_FORMAT, img, NULL), 0);
        CHECK_EQ(count_rgb(img, 24 * 24, 102, 102, 102), 24 * 24);
    }
    /* dir = -(sin 60, 0, cos 60) */
    s.lights[0].dir = tu_vec(-0.8660254037844386, 0, -0.5);
    for (int mode = 0; mode < 3; mode++) {
        if (!tu_mode_enabled(mode))
            continue;
        CHECK_EQ(tu_render(&s, mode, 5, TU_FORMAT, img, NULL), 0);
        CHECK_EQ(count_rgb(img, 24 * 24, 51, 51, 51), 24 * 24);
    }
}

/* Point light at the eye (0, 0, 2), atten 1 0 1: at the image centre
 * p = (0, 0, 0), d = 2, factor 1 / (1 + 4) = 0.2; diffuse 1 * 1 * 1 -> 0.2;
 * blinn: v = s = (0, 0, 1), h.m = 1, I_s rho_s = 0.4 -> 0.08; sum 0.28 -> 71.4 -> 71
 * (FX_ENABLE_SPECULAR=0: the diffuse term alone, 0.2 -> 51).
 * A 33 x 33 image puts pixel (16, 16)'s centre on the axis. */
FX_TEST(render_point_light_attenuation_by_hand)
{
    const int centre = FX_ENABLE_SPECULAR ? 71 : 51;
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m = mat_plain(0, 1, 0.4);
    fx_object_t o = object_default();
    tu_scene(&s, 33, 33, 2.0);
    tu_quad(&q, 10.0);
    s.meshes = &q.mesh, s.nmeshes = 1;
    s.materials = &m, s.nmaterials = 1;
    s.objects = &o, s.nobjects = 1;
    s.nlights = 1;
    memset(&s.lights[0], 0, sizeof s.lights[0]);
    s.lights[0].type = FX_LIGHT_POINT;
    s.lights[0].pos = tu_vec(0, 0, 2);
    s.lights[0].diffuse = tu_rgb(1, 1, 1);
    s.lights[0].specular = tu_rgb(1, 1, 1);
    s.lights[0].kc = Q16_ONE;
    s.lights[0].kq = Q16_ONE;
    if (!FX_ENABLE_PHONG) { /* compiled out: refused */
        CHECK_EQ(tu_render(&s, FX_SHADE_PHONG, 33, TU_FORMAT, img, NULL), -EINVAL);
        return;
    }
    CHECK_EQ(tu_render(&s, FX_SHADE_PHONG, 33, TU_FORMAT, img, NULL), 0);
    CHECK_EQ(img[3 * (16 * 33 + 16)], tu_chan(centre, 0));
    /* phong reflection model gives the same here: r = s, r.v = 1 */
    s.specular_model = FX_SPECULAR_PHONG;
    CHECK_EQ(tu_render(&s, FX_SHADE_PHONG, 33, TU_FORMAT, img, NULL), 0);
    CHECK_EQ(img[3 * (16 * 33 + 16)], tu_chan(centre, 0));
    /* farther from the axis the light falls off: the corner is darker */
    CHECK(img[0] < tu_chan(centre, 0));
}

/* Spot light at the eye pointing at the quad, cutoff 10 degrees, exponent 0:
 * the centre is lit (factor 1: diffuse 0.5 -> 128 with rho_d 1, I_d 0.5;
 * 127.5 rounds up), the corners are outside the cone (radius 2 tan 10 = 0.35
 * at z = 0, the view's half-width there is 2 tan 30 = 1.15): black. */
FX_TEST(render_spot_cone_by_hand)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m = mat_plain(0, 1, 0);
    fx_object_t o = object_default();
    tu_scene(&s, 33, 33, 2.0);
    tu_quad(&q, 10.0);
    s.meshes = &q.mesh, s.nmeshes = 1;
    s.materials = &m, s.nmaterials = 1;
    s.objects = &o, s.nobjects = 1;
    s.nlights = 1;
    memset(&s.lights[0], 0, sizeof s.lights[0]);
    s.lights[0].type = FX_LIGHT_SPOT;
    s.lights[0].pos = tu_vec(0, 0, 2);
    s.lights[0].dir = tu_vec(0, 0, -1);
    s.lights[0].cutoff_deg = tu_q16(10);
    s.lights[0].diffuse = tu_rgb(0.4, 0.4, 0.4);
    s.lights[0].kc = Q16_ONE;
    if (!FX_ENABLE_SPOT || !FX_ENABLE_PHONG) { /* compiled out: refused, spot lights first */
        CHECK_EQ(tu_render(&s, FX_SHADE_PHONG, 4, TU_FORMAT, img, NULL),
                 !FX_ENABLE_SPOT ? -ENOTSUP : -EINVAL);
        return;
    }
    CHECK_EQ(tu_render(&s, FX_SHADE_PHONG, 4, TU_FORMAT, img, NULL), 0);
    CHECK_EQ(img[3 * (16 * 33 + 16)], tu_chan(102, 0)); /* 0.4 -> 102 */
    CHECK_EQ(img[0], 0);
    CHECK_EQ(img[3 * (33 * 33 - 1)], 0);
}

/* A ground plane under a level camera crosses the near plane: clipped, not
 * dropped or warped, it covers the whole lower half and nothing above the
 * horizon. */
FX_TEST(render_ground_plane_crossing_near)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m = mat_plain(1, 0, 0);
    fx_object_t o = object_default();
    int w = 48, h = 32, bad_low = 0, bad_high = 0;
    tu_scene(&s, w, h, 0);
    s.camera.eye = tu_vec(0, 1, 0);
    s.camera.target = tu_vec(0, 1, -10);
    s.camera.far_z = tu_q16(1000);
    s.ambient = tu_rgb(1, 1, 1);
    tu_quad(&q, 200.0);
    o.rotate_deg = tu_vec(-90, 0, 0); /* normal +z -> +y */
    s.meshes = &q.mesh, s.nmeshes = 1;
    s.materials = &m, s.nmaterials = 1;
    s.objects = &o, s.nobjects = 1;
    CHECK_EQ(tu_render(&s, tu_mode_or_enabled(FX_SHADE_GOURAUD), 7, TU_FORMAT, img, NULL), 0);
    /* The horizon of an infinite plane is the middle row; the plane ends at
     * z = -200, 1 / 200 of the half-height below it. */
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int lit = img[3 * (y * w + x)] == tu_chan(255, 0);
            if (y >= h / 2 + 1 && !lit)
                bad_low++;
            if (y < h / 2 - 1 && lit)
                bad_high++;
        }
    CHECK_EQ(bad_low, 0);
    CHECK_EQ(bad_high, 0);
}

/* A quad far larger than the guard band, partly beside and around the
 * camera's view: it still covers every pixel. */
FX_TEST(render_huge_off_screen_triangles)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m = mat_plain(1, 0, 0);
    fx_object_t o = object_default();
    tu_scene(&s, 31, 23, 0.5);
    s.ambient = tu_rgb(1, 1, 1);
    tu_quad(&q, 8000.0);
    o.translate = tu_vec(150, -90, 0);
    s.meshes = &q.mesh, s.nmeshes = 1;
    s.materials = &m, s.nmaterials = 1;
    s.objects = &o, s.nobjects = 1;
    CHECK_EQ(tu_render(&s, FX_ENABLE_FLAT ? FX_SHADE_FLAT : FX_SHADE_GOURAUD, 23, TU_FORMAT, img, NULL), 0);
    CHECK_EQ(count_rgb(img, 31 * 23, 255, 255, 255), 31 * 23);
    /* Beyond the world range (README "Ranges") the vertices would saturate:
     * the scene is refused. */
    o.translate = tu_vec(250, -90, 0);
    CHECK_EQ(fx_scene_object_range(&s, 0), FX_RANGE_WORLD);
    CHECK_EQ(fx_scene_validate(&s), -EINVAL);
    CHECK_EQ(fx_render_work_size(&s), 0);
}

/* A quad turned away: culled with `cull back`, drawn with `cull none`. */
FX_TEST(render_back_face_culling)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m = mat_plain(1, 0, 0);
    fx_object_t o = object_default();
    tu_scene(&s, 20, 20, 2.0);
    s.ambient = tu_rgb(1, 1, 1);
    s.background = tu_rgb(0, 0, 1);
    tu_quad(&q, 0.5);
    o.rotate_deg = tu_vec(0, 180, 0);
    s.meshes = &q.mesh, s.nmeshes = 1;
    s.materials = &m, s.nmaterials = 1;
    s.objects = &o, s.nobjects = 1;
    CHECK_EQ(tu_render(&s, -1, 20, TU_FORMAT, img, NULL), 0);
    CHECK_EQ(count_rgb(img, 400, 0, 0, 255), 400);
    o.cull_back = 0;
    CHECK_EQ(tu_render(&s, -1, 20, TU_FORMAT, img, NULL), 0);
    CHECK(count_rgb(img, 400, 255, 255, 255) > 20);
    o.rotate_deg = tu_vec(0, 0, 0);
    o.cull_back = 1;
    CHECK_EQ(tu_render(&s, -1, 20, TU_FORMAT, img, NULL), 0);
    CHECK(count_rgb(img, 400, 255, 255, 255) > 20);
}

/* Several overlapping, rotated objects in three shading modes. */
static void busy_scene(fx_scene_t *s, tu_quad_mesh_t *q, fx_material_t *m, fx_object_t o[4])
{
    tu_scene(s, 61, 47, 3.0);
    tu_quad(q, 1.0);
    *m = mat_plain(0.2, 0.7, 0.5);
    s->ambient = tu_rgb(0.3, 0.3, 0.3);
    s->background = tu_rgb(0.1, 0.2, 0.3);
    s->nlights = 2;
    memset(s->lights, 0, sizeof s->lights);
    s->lights[0].type = FX_LIGHT_POINT;
    s->lights[0].pos = tu_vec(1, 2, 3);
    s->lights[0].diffuse = tu_rgb(0.9, 0.8, 0.7);
    s->lights[0].specular = tu_rgb(1, 1, 1);
    s->lights[0].kc = Q16_ONE;
    s->lights[0].kl = tu_q16(0.1);
    s->lights[1].type = FX_LIGHT_DIRECTIONAL;
    s->lights[1].dir = tu_vec(1, -1, -1);
    s->lights[1].diffuse = tu_rgb(0.3, 0.3, 0.5);
    s->lights[1].kc = Q16_ONE;
    for (int i = 0; i < 4; i++) {
        o[i] = object_default();
        o[i].shading = (fx_shading_t)tu_mode_or_enabled(i % 3);
        o[i].rotate_deg = tu_vec(20.0 * i - 30, 35.0 * i - 40, 10.0 * i);
        o[i].translate = tu_vec(-1.2 + 0.8 * i, 0.3 * i - 0.5, -0.4 * i);
        o[i].cull_back = 0;
    }
    s->meshes = &q->mesh, s->nmeshes = 1;
    s->materials = m, s->nmaterials = 1;
    s->objects = o, s->nobjects = 4;
}

FX_TEST(render_identical_for_every_band_height)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m;
    fx_object_t o[4];
    static const int bands[] = {1, 7, 16, 47, 2, 46};
    tu_render_t info;
    busy_scene(&s, &q, &m, o);
    CHECK_EQ(tu_render(&s, -1, 47, TU_FORMAT, img, NULL), 0);
    for (size_t i = 0; i < sizeof bands / sizeof bands[0]; i++) {
        memset(&info, 0, sizeof info);
        CHECK_EQ(tu_render(&s, -1, bands[i], TU_FORMAT, img2, &info), 0);
        CHECK_MSG(memcmp(img, img2, 61 * 47 * 3) == 0, "band %d differs", bands[i]);
        CHECK_EQ(info.bands, (47 + bands[i] - 1) / bands[i]);
        CHECK(info.order_ok);
        CHECK_EQ(info.next_y, 47);
    }
}

/* RGB565 is RGB888 truncated to 5/6/5 bits, big-endian on the wire. */
FX_TEST(render_rgb565_matches_rgb888)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m;
    fx_object_t o[4];
    int bad = 0;
    busy_scene(&s, &q, &m, o);
    if (!FX_ENABLE_RGB888 || !FX_ENABLE_RGB565) {
        /* a format compiled out is refused */
        CHECK_EQ(tu_render(&s, -1, 9, FX_ENABLE_RGB888 ? FX_FORMAT_RGB565 : FX_FORMAT_RGB888, img, NULL),
                 -ENOTSUP);
        return;
    }
    CHECK_EQ(tu_render(&s, -1, 9, FX_FORMAT_RGB888, img, NULL), 0);
    CHECK_EQ(tu_render(&s, -1, 9, FX_FORMAT_RGB565, img2, NULL), 0);
    for (int i = 0; i < 61 * 47; i++)
        bad += img2[3 * i] != (img[3 * i] & 0xF8) || img2[3 * i + 1] != (img[3 * i + 1] & 0xFC) ||
               img2[3 * i + 2] != (img[3 * i + 2] & 0xF8);
    CHECK_EQ(bad, 0);
}

static int flush_nothing(void *ctx, int y0, int lines, const uint8_t *px)
{
    (void)ctx, (void)y0, (void)lines, (void)px;
    return 0;
}

FX_TEST(render_rejects_bad_arguments)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m;
    fx_object_t o[4];
    fx_render_opts_t opts;
    fx_target_t t;
    static uint8_t line[61 * 47 * 3];
    static fx_depth_t z[61 * 47];
    static uint64_t work[8192];
    size_t ws;
    tu_render_t info;

    busy_scene(&s, &q, &m, o);
    ws = fx_render_work_size(&s);
    CHECK(ws > 0 && ws <= sizeof work);
    fx_render_opts_default(&opts);
    memset(&t, 0, sizeof t);
    t.line_buf = line;
    t.depth_buf = z;
    t.format = TU_FORMAT;
    t.band_lines = 0;
    t.flush = NULL;
    CHECK_EQ(fx_render(&s, &opts, work, ws, &t), -EINVAL); /* no flush */
    CHECK_EQ(fx_render(NULL, &opts, work, ws, &t), -EINVAL);
    CHECK_EQ(fx_render(&s, NULL, work, ws, &t), -EINVAL);
    CHECK_EQ(fx_render(&s, &opts, work, ws, NULL), -EINVAL);
    /* band heights outside 1..H, a bad format, a bad override, too little work */
    memset(&info, 0, sizeof info);
    CHECK_EQ(tu_render(&s, -1, 0, TU_FORMAT, img, &info), -EINVAL);
    CHECK_EQ(tu_render(&s, -1, 48, TU_FORMAT, img, &info), -EINVAL);
    CHECK_EQ(tu_render(&s, -1, 4, (fx_format_t)7, img, &info), -EINVAL);
    CHECK_EQ(tu_render(&s, 3, 4, TU_FORMAT, img, &info), -EINVAL);
    CHECK_EQ(info.bands, 0);
    t.band_lines = 4;
    t.flush = flush_nothing;
#if FX_TRACK_IDS
    static uint32_t idb[61 * 47];
    t.id_buf = idb;
#endif
    /* too little for these options (fx_render_work_size: for any) */
    CHECK(fx_render_work_size_opts(&s, &opts, 4) <= ws);
    CHECK_EQ(fx_render(&s, &opts, work, fx_render_work_size_opts(&s, &opts, 4) - 8, &t), -ENOMEM);
    CHECK_EQ(fx_render(&s, &opts, work, ws, &t), 0);
    CHECK_EQ(fx_render(&s, &opts, (char *)work + 1, ws, &t), -EINVAL); /* misaligned */
    /* a bad scene */
    s.width = 0;
    CHECK_EQ(fx_render_work_size(&s), 0);
    s.width = 61;
    s.camera.near_z = 0;
    CHECK_EQ(fx_render_work_size(&s), 0);
    CHECK_EQ(fx_render(&s, &opts, work, ws, &t), -EINVAL);
    /* values outside README "Ranges": refused before anything is drawn */
    busy_scene(&s, &q, &m, o);
    s.camera.eye.x = Q16_INT(FX_WORLD_MAX + 1);
    CHECK_EQ(fx_render(&s, &opts, work, ws, &t), -EINVAL);
    busy_scene(&s, &q, &m, o);
    o[0].translate.y = Q16_INT(FX_WORLD_MAX);
    CHECK_EQ(fx_render(&s, &opts, work, ws, &t), -EINVAL);
    busy_scene(&s, &q, &m, o);
    s.camera.far_z = s.camera.near_z * 65536 + 1;
    CHECK_EQ(fx_render(&s, &opts, work, ws, &t), -EINVAL);
    busy_scene(&s, &q, &m, o);
    CHECK_EQ(fx_render(&s, &opts, work, ws, &t), 0);
}


/* A negative flush return stops the frame and is returned. */
FX_TEST(render_flush_error_stops_frame)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m;
    fx_object_t o[4];
    tu_render_t info;
    busy_scene(&s, &q, &m, o);
    memset(&info, 0, sizeof info);
    info.stop_after = 2;
    CHECK_EQ(tu_render(&s, -1, 10, TU_FORMAT, img, &info), -EIO);
    CHECK_EQ(info.bands, 2);
}

/* An asynchronous "panel": flush only records the band, the bytes are read
 * when the renderer waits for the buffer (as a DMA engine reads them late).
 * A renderer that drew into a buffer still in flight would corrupt the
 * delayed copy, so the picture proves the waits come in time. */
typedef struct async_sink {
    const uint8_t *pending[2];  /* buffers handed out, not yet waited for */
    int y0[2], lines[2];
    int width, flushes, waits, wrong, fail_wait_at;
    const uint8_t *seen[2];     /* the distinct buffers flush saw */
    uint8_t *rgb;
} async_sink_t;

static int async_flush(void *ctx, int y0, int lines, const uint8_t *px)
{
    async_sink_t *a = ctx;
    int slot = a->pending[0] ? 1 : 0;
    if (a->pending[slot] || (a->pending[0] == px))
        a->wrong++;             /* two bands in flight in one buffer */
    a->pending[slot] = px;
    a->y0[slot] = y0;
    a->lines[slot] = lines;
    if (!a->seen[0] || a->seen[0] == px)
        a->seen[0] = px;
    else
        a->seen[1] = px;
    a->flushes++;
    return 0;
}

static int async_wait(void *ctx, const uint8_t *px)
{
    async_sink_t *a = ctx;
    if (++a->waits == a->fail_wait_at)
        return -ETIMEDOUT;
    for (int s = 0; s < 2; s++) {
        if (a->pending[s] == px) {
            tu_decode(a->rgb + (size_t)a->y0[s] * (size_t)a->width * 3, px, TU_FORMAT,
                      (size_t)a->lines[s] * (size_t)a->width);
            a->pending[s] = NULL;
            return 0;
        }
    }
    a->wrong++;                 /* a wait for a buffer that is not in flight */
    return 0;
}

static int async_render(const fx_scene_t *s, int band, int two, async_sink_t *a)
{
    static uint8_t lb[2][61 * 47 * 3];
    static fx_depth_t depth[61 * 47];
    static uint64_t work[16384];
#if FX_TRACK_IDS
    static uint32_t ids[61 * 47];
#endif
    fx_render_opts_t opts;
    fx_render_opts_default(&opts);
    memset(lb, 0x5A, sizeof lb);
    a->width = s->width;
    a->rgb = img2;
    fx_target_t t = {.line_buf = lb[0], .depth_buf = depth, .band_lines = band,
                     .format = TU_FORMAT, .flush = async_flush, .flush_ctx = a,
#if FX_TRACK_IDS
                     .id_buf = ids,
#endif
                     .line_buf2 = two ? lb[1] : NULL, .wait = async_wait};
    if (fx_render_work_size(s) > sizeof work)
        return -ENOMEM;
    return fx_render(s, &opts, work, sizeof work, &t);
}

FX_TEST(render_double_buffer_async_flush_equals_direct)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m;
    fx_object_t o[4];
    static const int bands[] = {1, 5, 16, 46, 47};
    busy_scene(&s, &q, &m, o);
    CHECK_EQ(tu_render(&s, -1, 47, TU_FORMAT, img, NULL), 0);
    for (int two = 0; two < 2; two++) {
        for (size_t i = 0; i < sizeof bands / sizeof bands[0]; i++) {
            async_sink_t a;
            memset(&a, 0, sizeof a);
            memset(img2, 0, sizeof img2);
            CHECK_EQ(async_render(&s, bands[i], two, &a), 0);
            int nb = (47 + bands[i] - 1) / bands[i];
            CHECK_MSG(memcmp(img, img2, 61 * 47 * 3) == 0, "band %d, %d buffers: differs", bands[i],
                      1 + two);
            CHECK_EQ(a.flushes, nb);
            CHECK_EQ(a.waits, nb);      /* every buffer waited for, the last ones at the end */
            CHECK_EQ(a.wrong, 0);
            CHECK(a.pending[0] == NULL && a.pending[1] == NULL);
            /* two buffers alternate as soon as there are two bands */
            CHECK_EQ(a.seen[1] != NULL, two && nb > 1);
        }
    }
}

FX_TEST(render_double_buffer_wait_error_stops_frame)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m;
    fx_object_t o[4];
    async_sink_t a;
    busy_scene(&s, &q, &m, o);
    memset(&a, 0, sizeof a);
    a.fail_wait_at = 2;         /* the wait before band 3 fails */
    CHECK_EQ(async_render(&s, 5, 1, &a), -ETIMEDOUT);
    CHECK_EQ(a.flushes, 3);     /* bands 0, 1 sent; band 2 drawn after wait 1; then wait 2 fails */
    /* the other buffer still in flight is waited for before fx_render returns */
    CHECK_EQ(a.waits, 3);
    CHECK(a.pending[0] == NULL || a.pending[1] == NULL);
}

#if FX_ENABLE_SHADOWS
/* Shadow buffer scene: a 0.5 x 0.5 caster quad at y = 1 over a ground quad
 * at y = 0, a directional light travelling along (1, -1, 0): the shadow is
 * the caster moved by +1 in x. The camera looks straight down from y = 5
 * (up = -z), so image x follows world x: with fov 60 the ground's half-width
 * in view is 5 tan 30 = 2.887, and world x = +-1 lands on pixels
 * 20.5 +- 20.5 / 2.887 = 13.4 and 27.6 of a 41-pixel row.
 * Ground: rho_a = rho_d = 1, I_a = 0.2, I_d = 0.6, s.m = cos 45:
 * lit 0.2 + 0.6 * 0.7071 = 0.6243 -> 159; in shadow 0.2 -> 51. */
static void shadow_scene(fx_scene_t *s, tu_quad_mesh_t *q, fx_material_t m[2], fx_object_t o[2],
                         int n)
{
    tu_scene(s, 41, 41, 0);
    s->camera.eye = tu_vec(0, 5, 0);
    s->camera.target = tu_vec(0, 0, 0);
    s->camera.up = tu_vec(0, 0, -1);
    s->ambient = tu_rgb(0.2, 0.2, 0.2);
    tu_quad(q, 1.0);
    m[0] = mat_plain(1, 1, 0);
    m[1] = mat_plain(0, 0, 0); /* the caster: black */
    o[0] = object_default();
    o[0].scale = tu_vec(3, 3, 1);
    o[0].rotate_deg = tu_vec(-90, 0, 0); /* normal +z -> +y */
    o[0].cast = 0;
    o[1] = o[0];
    o[1].scale = tu_vec(0.25, 0.25, 1);
    o[1].translate = tu_vec(0, 1, 0);
    o[1].material = 1;
    o[1].cast = 1;
    s->meshes = &q->mesh, s->nmeshes = 1;
    s->materials = m, s->nmaterials = 2;
    s->objects = o, s->nobjects = 2;
    s->nlights = 1;
    memset(&s->lights[0], 0, sizeof s->lights[0]);
    s->lights[0].type = FX_LIGHT_DIRECTIONAL;
    s->lights[0].dir = tu_vec(1, -1, 0);
    s->lights[0].diffuse = tu_rgb(0.6, 0.6, 0.6);
    s->lights[0].kc = Q16_ONE;
    s->lights[0].shadow = 1;
    s->shadow_mode = FX_SHADOWS_BUFFER;
    s->shadow_size = n;
}

FX_TEST(render_shadow_buffer_lands_by_hand)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m[2];
    fx_object_t o[2];
    shadow_scene(&s, &q, m, o, 64);
    for (int mode = 0; mode < 3; mode++) {
        if (!tu_mode_enabled(mode))
            continue;
        CHECK_EQ(tu_render(&s, mode, 7, TU_FORMAT, img, NULL), 0);
        CHECK_MSG(img[3 * (20 * 41 + 28)] == tu_chan(51, 0), "mode %d: under the shadow %d, want %d", mode,
                  img[3 * (20 * 41 + 28)], tu_chan(51, 0));
        CHECK_MSG(img[3 * (20 * 41 + 13)] == tu_chan(159, 0), "mode %d: mirror side %d, want %d", mode,
                  img[3 * (20 * 41 + 13)], tu_chan(159, 0));
        CHECK_EQ(img[3 * (20 * 41 + 20)], 0);                /* the caster itself */
        CHECK_EQ(img[3 * (20 * 41 + 36)], tu_chan(159, 0)); /* far from it */
        CHECK_EQ(img[3 * (5 * 41 + 28)], tu_chan(159, 0));  /* beside the shadow in z */
    }
    /* without the shadow statement the same pixel is lit */
    s.shadow_mode = FX_SHADOWS_NONE;
    CHECK_EQ(tu_render(&s, -1, 7, TU_FORMAT, img, NULL), 0);
    CHECK_EQ(img[3 * (20 * 41 + 28)], tu_chan(159, 0));
}

/* A lit plane with nothing above it, the light 80 degrees from its normal
 * (the hard case for acne), the plane itself the only caster: not one
 * shadowed pixel, at every map size. Lit: 0.2 + 0.6 cos 80 = 0.3042 -> 78. */
FX_TEST(render_shadow_no_acne_on_lit_plane)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m[2];
    fx_object_t o[2];
    static const int sizes[] = {8, 16, 64, 256};
    shadow_scene(&s, &q, m, o, 64);
    s.nobjects = 1;
    o[0].cast = 1;
    s.lights[0].dir = tu_vec(0.984807753, -0.173648178, 0); /* 80 degrees from the normal */
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++)
        for (int mode = 0; mode < 3; mode++) {
            if (!tu_mode_enabled(mode))
                continue;
            s.shadow_size = sizes[i];
            CHECK_EQ(tu_render(&s, mode, 41, TU_FORMAT, img, NULL), 0);
            CHECK_MSG(count_rgb(img, 41 * 41, 78, 78, 78) == 41 * 41, "N %d mode %d: %d of %d lit",
                      sizes[i], mode, count_rgb(img, 41 * 41, 78, 78, 78), 41 * 41);
        }
}

FX_TEST(render_shadow_identical_for_every_band_height)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m[2];
    fx_object_t o[2];
    static const int bands[] = {1, 7, 16, 41};
    shadow_scene(&s, &q, m, o, 32);
    for (int mode = 0; mode < 3; mode++) {
        if (!tu_mode_enabled(mode))
            continue;
        CHECK_EQ(tu_render(&s, mode, 41, TU_FORMAT, img, NULL), 0);
        for (size_t i = 0; i < sizeof bands / sizeof bands[0]; i++) {
            CHECK_EQ(tu_render(&s, mode, bands[i], TU_FORMAT, img2, NULL), 0);
            CHECK_MSG(memcmp(img, img2, 41 * 41 * 3) == 0, "mode %d band %d differs", mode, bands[i]);
        }
    }
}

/* More shadow lights than the build honours: refused, not drawn wrong. */
FX_TEST(render_shadow_too_many_lights)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m[2];
    fx_object_t o[2];
    shadow_scene(&s, &q, m, o, 32);
    for (int i = 1; i <= FX_MAX_SHADOW_LIGHTS && i < FX_MAX_LIGHTS; i++)
        s.lights[s.nlights++] = s.lights[0];
    if (s.nlights > FX_MAX_SHADOW_LIGHTS) {
        static uint64_t work[16384];
        static uint8_t line[41 * 8 * 3];
        static fx_depth_t z[41 * 8];
        fx_render_opts_t opts;
        fx_target_t t;
        memset(&t, 0, sizeof t);
        t.line_buf = line;
        t.depth_buf = z;
        t.band_lines = 8;
        t.format = TU_FORMAT;
        t.flush = flush_nothing;
#if FX_TRACK_IDS
        static uint32_t idb[41 * 8];
        t.id_buf = idb;
#endif
        fx_render_opts_default(&opts);
        CHECK_EQ(fx_render_work_size(&s), 0);
        CHECK_EQ(fx_render(&s, &opts, work, sizeof work, &t), -ENOTSUP);
    }
    s.nlights = 1;
    CHECK_EQ(tu_render(&s, -1, 8, TU_FORMAT, img, NULL), 0);
}
#endif

/* fx_plan_init's verdict on a scene, and when it accepts, fx_render's. */
static int plan_and_render(const fx_scene_t *s, fx_format_t fmt)
{
    fx_plan_t p;
    fx_render_opts_t o;
    fx_render_opts_default(&o);
    int rc = fx_plan_init(&p, s, &o);
    return rc < 0 ? rc : tu_render(s, -1, 8, fmt, img, NULL);
}

/* Features compiled out (fixel/config.h) are refused with -ENOTSUP, never
 * drawn wrong; compiled in, the same scenes render. */
FX_TEST(render_compiled_out_features_refused)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m;
    fx_object_t o[4];
    const fx_format_t fmt = TU_FORMAT;
    busy_scene(&s, &q, &m, o);
    s.lights[1].type = FX_LIGHT_SPOT;
    s.lights[1].pos = tu_vec(0, 0, 4);
    s.lights[1].dir = tu_vec(0, 0, -1);
    s.lights[1].cutoff_deg = tu_q16(30);
    CHECK_EQ(plan_and_render(&s, fmt), FX_ENABLE_SPOT ? 0 : -ENOTSUP);
    s.lights[1].type = FX_LIGHT_DIRECTIONAL;
    s.shadow_mode = FX_SHADOWS_PLANE;
    s.shadow_plane[1] = Q16_ONE;
    s.shadow_plane[3] = Q16_ONE;
    CHECK_EQ(plan_and_render(&s, fmt), FX_ENABLE_PLANE_SHADOWS ? 0 : -ENOTSUP);
    s.shadow_mode = FX_SHADOWS_BUFFER;
    s.shadow_size = 16;
    s.lights[1].shadow = 1;
    CHECK_EQ(plan_and_render(&s, fmt), FX_ENABLE_SHADOWS ? 0 : -ENOTSUP);
}

/* fx_render_work_size_opts: the workspace for the given options. A frame
 * drawn without Phong keeps smaller set-ups in its cache, so it needs less
 * than fx_render_work_size (which holds for any options); it renders in
 * exactly that much (its own allocation) the same image as in the larger
 * workspace, and fails with -ENOMEM in 8 bytes less. */
FX_TEST(render_work_size_per_options)
{
    fx_scene_t s;
    tu_quad_mesh_t q;
    fx_material_t m;
    fx_object_t o[4];
    fx_render_opts_t opts;
    static uint8_t a[61 * 47 * 3], b[61 * 47 * 3];
    busy_scene(&s, &q, &m, o);
    const size_t any = fx_render_work_size_band(&s, 4);
    fx_render_opts_default(&opts);
    CHECK_EQ(fx_render_work_size_opts(NULL, &opts, 4), 0);
    CHECK_EQ(fx_render_work_size_opts(&s, NULL, 4), 0);
    CHECK_EQ(fx_render_work_size_opts(&s, &opts, 0), 0);
    opts.shading_override = 7;
    CHECK_EQ(fx_render_work_size_opts(&s, &opts, 4), 0);
    for (int mode = FX_SHADE_FLAT; mode <= FX_SHADE_PHONG; mode++) {
        if (!tu_mode_enabled(mode))
            continue;
        fx_render_opts_default(&opts);
        opts.shading_override = mode;
        size_t need = fx_render_work_size_opts(&s, &opts, 4);
        CHECK(need > 0 && need <= any);
        /* smaller for a frame without the quadratics where the build has
         * them (Phong; Gouraud with FX_GOURAUD_QUAD), else the same */
        const int quads = mode == FX_SHADE_PHONG || (FX_GOURAUD_QUAD && mode == FX_SHADE_GOURAUD);
        if (FX_SETUP_CACHE && (FX_ENABLE_PHONG || FX_GOURAUD_QUAD) && !quads)
            CHECK_MSG(need < any, "mode %d: %zu bytes, no less than any options' %zu", mode, need, any);
        else
            CHECK_EQ(need, any);
        const fx_format_t fmt = TU_FORMAT;
        CHECK_EQ(tu_render_opts_ws(&s, &opts, 4, fmt, b, NULL, need - 8), -ENOMEM);
        CHECK_EQ(tu_render_opts_ws(&s, &opts, 4, fmt, a, NULL, fx_render_work_size(&s)), 0);
        CHECK_EQ(tu_render_opts_ws(&s, &opts, 4, fmt, b, NULL, need), 0);
        CHECK_MSG(memcmp(a, b, sizeof a) == 0, "mode %d: the image differs in the smaller workspace", mode);
    }
}

/* fx_pixel_fill (a pixel, then doubling copies) writes
 * exactly what fx_pixel_put pixel by pixel would, at every start offset
 * and length, and nothing outside the run. */
FX_TEST(pixel_fill_equals_put)
{
    static const fx_format_t fmts[2] = {FX_FORMAT_RGB888, FX_FORMAT_RGB565};
    const uint8_t rgb[3] = {0xC5, 0x3A, 0x96};
    uint8_t got[160], want[160];
    int bad = 0, runs = 0;

    for (int f = 0; f < 2; f++) {
        const int bpp = fx_format_bpp(fmts[f]);
        for (int off = 0; off < 8; off++) {
            for (uint32_t n = 0; n <= 40; n++) {
                memset(got, 0x5A, sizeof got);
                memset(want, 0x5A, sizeof want);
                for (uint32_t i = 0; i < n; i++)
                    fx_pixel_put(want + 8 + off + i * (uint32_t)bpp, fmts[f], rgb[0], rgb[1], rgb[2]);
                fx_pixel_fill(got + 8 + off, fmts[f], n, rgb);
                bad += memcmp(got, want, sizeof got) != 0;
                runs++;
            }
        }
    }
    CHECK_EQ(runs, 2 * 8 * 41);
    CHECK_EQ(bad, 0);
}
