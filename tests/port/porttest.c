#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../harness.h"
#include "../testutil.h"
#include "porttest.h"

static uint8_t expand5(unsigned v) { return (uint8_t)((v << 3) | (v >> 2)); }
static uint8_t expand6(unsigned v) { return (uint8_t)((v << 2) | (v >> 4)); }

typedef struct sink {
    uint8_t *rgb;
    int width;
} sink_t;

static int flush(void *ctx, int y0, int lines, const uint8_t *px)
{
    sink_t *s = ctx;
    size_t n = (size_t)lines * (size_t)s->width;
    uint8_t *o = s->rgb + (size_t)y0 * (size_t)s->width * 3;
    for (size_t i = 0; i < n; i++) {
        unsigned v = (unsigned)px[2 * i] << 8 | px[2 * i + 1];
        o[3 * i] = expand5(v >> 11);
        o[3 * i + 1] = expand6((v >> 5) & 63u);
        o[3 * i + 2] = expand5(v & 31u);
    }
    return 0;
}

int pt_direct(const fx_scene_t *scene, uint8_t *rgb)
{
    int band = scene->height < 16 ? scene->height : 16;
    size_t px = (size_t)band * (size_t)scene->width;
    size_t ws = fx_render_work_size(scene);
    uint8_t *line = malloc(px * 2);
    fx_depth_t *depth = malloc(px * sizeof *depth);
    void *work = malloc(ws ? ws : 8);
    sink_t s = {rgb, scene->width};
    fx_render_opts_t opts;
    fx_target_t t;
    int rc = -1;
    if (line && depth && work && ws) {
        memset(&t, 0, sizeof t);
        t.line_buf = line;
        t.depth_buf = depth;
        t.band_lines = band;
        t.format = FX_FORMAT_RGB565;
        t.flush = flush;
        t.flush_ctx = &s;
        fx_render_opts_default(&opts);
        rc = fx_render(scene, &opts, work, ws, &t);
    }
    free(line);
    free(depth);
    free(work);
    return rc;
}

int pt_load(const char *name, fx_scene_t *scene, sim_scene_mem_t *mem)
{
    char path[512], msg[512];
    snprintf(path, sizeof path, "%s/data/%s", fx_test_dir, name);
    int rc = sim_load_scene(path, scene, mem, msg, sizeof msg);
    CHECK_MSG(rc == 0, "%s", msg);
    return rc == 0 ? 0 : -1;
}

static tu_quad_mesh_t pt_quad;
static fx_material_t pt_mat;
static fx_object_t pt_obj[2];

int pt_small_scene(fx_scene_t *s, int w, int h)
{
    tu_scene(s, w, h, 3.0);
    tu_quad(&pt_quad, 1.0);
    memset(&pt_mat, 0, sizeof pt_mat);
    strcpy(pt_mat.name, "m");
    pt_mat.ambient = tu_rgb(0.3, 0.1, 0.1);
    pt_mat.diffuse = tu_rgb(0.9, 0.6, 0.2);
    pt_mat.specular = tu_rgb(0.5, 0.5, 0.5);
    pt_mat.shininess = tu_q16(16);
    s->ambient = tu_rgb(1, 1, 1);
    s->background = tu_rgb(0.1, 0.2, 0.5);
    s->nlights = 1;
    memset(s->lights, 0, sizeof s->lights);
    s->lights[0].type = FX_LIGHT_DIRECTIONAL;
    s->lights[0].dir = tu_vec(1, -1, -1);
    s->lights[0].diffuse = tu_rgb(1, 1, 1);
    s->lights[0].specular = tu_rgb(1, 1, 1);
    s->lights[0].kc = Q16_ONE;
    for (int i = 0; i < 2; i++) {
        memset(&pt_obj[i], 0, sizeof pt_obj[i]);
        pt_obj[i].shading = FX_SHADE_GOURAUD;
        pt_obj[i].scale = tu_vec(1, 1, 1);
        pt_obj[i].rotate_deg = tu_vec(25.0 - 50 * i, 30.0 + 20 * i, 15.0 * i);
        pt_obj[i].translate = tu_vec(-0.8 + 1.4 * i, 0.2 - 0.5 * i, -0.5 * i);
        pt_obj[i].cull_back = 0;
        pt_obj[i].cast = 1;
    }
    s->meshes = &pt_quad.mesh, s->nmeshes = 1;
    s->materials = &pt_mat, s->nmaterials = 1;
    s->objects = pt_obj, s->nobjects = 2;
    return fx_scene_validate(s);
}
