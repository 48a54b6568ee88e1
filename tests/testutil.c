#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../sim/load.h"
#include "fixel/plan.h"
#include "harness.h"
#include "testutil.h"

typedef struct ctx {
    const fx_scene_t *scene;
    fx_format_t format;
    uint8_t *rgb;
    tu_render_t *info;
} ctx_t;

static int flush(void *p, int y0, int lines, const uint8_t *px)
{
    ctx_t *c = p;
    int w = c->scene->width;
    c->info->bands++;
    if (y0 < c->info->next_y || lines < 1 || y0 + lines > c->scene->height)
        c->info->order_ok = 0;
    c->info->next_y = y0 + lines;
    tu_decode(c->rgb + (size_t)y0 * (size_t)w * 3u, px, c->format, (size_t)lines * (size_t)w);
    if (c->info->stop_after > 0 && c->info->bands == c->info->stop_after)
        return -EIO;
    return 0;
}

void tu_decode(uint8_t *rgb, const uint8_t *px, fx_format_t fmt, size_t n)
{
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++)
            rgb[3 * i + (size_t)c] = (uint8_t)tu_chan_at(px, fmt, i, c);
}

int tu_render(const fx_scene_t *scene, int shading_override, int band_lines, fx_format_t format,
              uint8_t *rgb, tu_render_t *info)
{
    fx_render_opts_t opts;
    fx_render_opts_default(&opts);
    opts.shading_override = shading_override;
    return tu_render_opts(scene, &opts, band_lines, format, rgb, info);
}

int tu_render_opts(const fx_scene_t *scene, const fx_render_opts_t *opts, int band_lines,
                   fx_format_t format, uint8_t *rgb, tu_render_t *info)
{
    /* exactly the bytes these options need; for invalid ones (0) the
     * general size, and for a scene invalid as it is (0 too: a feature it
     * needs compiled out, say) room for the plan, so that fx_render says
     * what is wrong rather than -ENOMEM */
    size_t ws = fx_render_work_size_opts(scene, opts, band_lines);
    if (!ws)
        ws = fx_render_work_size(scene);
    if (!ws)
        ws = (sizeof(fx_plan_t) + 7u) & ~(size_t)7u;
    return tu_render_opts_ws(scene, opts, band_lines, format, rgb, info, ws);
}

int tu_render_opts_ws(const fx_scene_t *scene, const fx_render_opts_t *opts, int band_lines,
                      fx_format_t format, uint8_t *rgb, tu_render_t *info, size_t ws)
{
    tu_render_t local;
    fx_target_t t = {0};   /* fields added later stay zero */
    ctx_t c;
    void *work = malloc(ws ? ws : 8);
    int rc;

    if (!info) {
        memset(&local, 0, sizeof local);
        info = &local;
    }
    info->bands = 0;
    info->next_y = 0;
    info->order_ok = 1;
    t.band_lines = band_lines;
    t.format = format;
    t.line_buf = malloc((size_t)band_lines * (size_t)scene->width * 3u + 1u);
    t.depth_buf = malloc((size_t)band_lines * (size_t)scene->width * sizeof(fx_depth_t) + 1u);
    t.flush = flush;
#if FX_TRACK_IDS
    t.id_buf = malloc((size_t)band_lines * (size_t)scene->width * sizeof(uint32_t) + 1u);
#endif
    c.scene = scene;
    c.format = format;
    c.rgb = rgb;
    c.info = info;
    t.flush_ctx = &c;
    rc = fx_render(scene, opts, work, ws, &t);
    free(work);
    free(t.line_buf);
    free(t.depth_buf);
#if FX_TRACK_IDS
    free(t.id_buf);
#endif
    return rc;
}

q16_16_t tu_q16(double v) { return (q16_16_t)llround(v * 65536.0); }
fx_vec3_t tu_vec(double x, double y, double z)
{
    fx_vec3_t v = {tu_q16(x), tu_q16(y), tu_q16(z)};
    return v;
}
fx_rgb_t tu_rgb(double r, double g, double b)
{
    fx_rgb_t c = {tu_q16(r), tu_q16(g), tu_q16(b)};
    return c;
}

void tu_quad(tu_quad_mesh_t *q, double h)
{
    static const uint16_t tris[6] = {0, 1, 2, 0, 2, 3};
    q->pos[0] = tu_vec(-h, -h, 0);
    q->pos[1] = tu_vec(h, -h, 0);
    q->pos[2] = tu_vec(h, h, 0);
    q->pos[3] = tu_vec(-h, h, 0);
    for (int i = 0; i < 4; i++)
        q->normal[i] = tu_vec(0, 0, 1);
    memcpy(q->tris, tris, sizeof tris);
    memset(&q->mesh, 0, sizeof q->mesh);
    strcpy(q->mesh.name, "quad");
    q->mesh.nverts = 4;
    q->mesh.ntris = 2;
    q->mesh.pos = q->pos;
    q->mesh.normal = q->normal;
    q->mesh.tris = q->tris;
}

void tu_scene(fx_scene_t *s, int w, int h, double dist)
{
    fx_scene_defaults(s);
    s->width = w;
    s->height = h;
    s->camera.eye = tu_vec(0, 0, dist);
    s->camera.target = tu_vec(0, 0, 0);
    s->camera.up = tu_vec(0, 1, 0);
    s->camera.fov_deg = tu_q16(60);
    s->camera.near_z = tu_q16(0.1);
    s->camera.far_z = tu_q16(100);
}

int tu_load_bundled(const char *rel, fx_scene_t *s, struct sim_scene_mem *mem)
{
    char path[512];
    snprintf(path, sizeof path, "../scenes/%s", rel);
    return tu_load_test(path, s, mem);
}

int tu_load_test(const char *rel, fx_scene_t *s, struct sim_scene_mem *mem)
{
    char path[512], err[512];
    memset(mem, 0, sizeof *mem);
    snprintf(path, sizeof path, "%s/%s", fx_test_dir, rel);
    if (sim_load_scene(path, s, mem, err, sizeof err) < 0) {
        CHECK_MSG(0, "%s", err);
        return -1;
    }
    return 0;
}
