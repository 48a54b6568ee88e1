/*
 * Shared test helpers: render a scene to a full RGB888 frame through the
 * band callback, and build small scenes by hand.
 */
#ifndef FIXEL_TESTS_TESTUTIL_H
#define FIXEL_TESTS_TESTUTIL_H

#include <stdint.h>
#include "fixel/render.h"

typedef struct tu_render {
    int bands;          /* flush calls */
    int next_y;         /* the row the next flush must start at */
    int order_ok;       /* every band came in order (rows rising, none twice), inside the image */
    int stop_after;     /* > 0: the flush returns -EIO on that call */
} tu_render_t;

/* Renders into rgb (width * height * 3, decoded from the target format).
 * Returns fx_render's result. */
int tu_render(const fx_scene_t *scene, int shading_override, int band_lines, fx_format_t format,
              uint8_t *rgb, tu_render_t *info);
/* The same with every render option given (frame state, depth skip,
 * stats...), in exactly fx_render_work_size_opts bytes of workspace. Only
 * the rows of flushed bands of rgb are written. */
int tu_render_opts(const fx_scene_t *scene, const fx_render_opts_t *opts, int band_lines,
                   fx_format_t format, uint8_t *rgb, tu_render_t *info);
/* ... in a workspace of exactly ws bytes (its own allocation: the address
 * sanitizer sees an access past it). */
int tu_render_opts_ws(const fx_scene_t *scene, const fx_render_opts_t *opts, int band_lines,
                      fx_format_t format, uint8_t *rgb, tu_render_t *info, size_t ws);

/* Hand-built scene pieces, static storage per call site is the caller's. */
typedef struct tu_quad_mesh {
    fx_vec3_t pos[4];
    fx_vec3_t normal[4];
    uint16_t tris[6];
    fx_mesh_t mesh;
} tu_quad_mesh_t;

/* Square [-h, h]^2 in the plane z = 0, normal +z, counter-clockwise seen
 * from +z. */
void tu_quad(tu_quad_mesh_t *q, double half);

/* A scene of size w x h, camera at (0, 0, dist) looking at the origin,
 * fov 60, near 0.1, far 100, no lights, no objects. */
void tu_scene(fx_scene_t *s, int w, int h, double dist);

/* 1 when the shading mode is compiled in (FX_ENABLE_*). */
static inline int tu_mode_enabled(int mode)
{
    return mode == FX_SHADE_FLAT ? FX_ENABLE_FLAT : mode == FX_SHADE_GOURAUD ? FX_ENABLE_GOURAUD : FX_ENABLE_PHONG;
}

/* mode when it is compiled in, else the first that is of Gouraud, flat,
 * Phong: for tests of something other than shading, which draw with
 * whatever the build has. */
static inline int tu_mode_or_enabled(int mode)
{
    if (tu_mode_enabled(mode))
        return mode;
    return FX_ENABLE_GOURAUD ? FX_SHADE_GOURAUD : FX_ENABLE_FLAT ? FX_SHADE_FLAT : FX_SHADE_PHONG;
}

/* The shading override for a loaded scene whose objects' modes may be
 * compiled out: -1 (each object its own) when own_ok, the build having
 * them all; else every object tu_mode_or_enabled(mode) (fx_render refuses
 * a compiled-out mode with -EINVAL). */
static inline int tu_own_or_enabled(int own_ok, int mode)
{
    return own_ok ? -1 : tu_mode_or_enabled(mode);
}

/* Load scenes/REL (the bundled scenes, from the tests/ directory); a load
 * error fails the running test. Returns 0 or -1; free with sim_scene_free. */
struct sim_scene_mem;
int tu_load_bundled(const char *rel, fx_scene_t *s, struct sim_scene_mem *mem);
/* The same for a path relative to the tests/ directory (data/...). */
int tu_load_test(const char *rel, fx_scene_t *s, struct sim_scene_mem *mem);

q16_16_t tu_q16(double v);
fx_vec3_t tu_vec(double x, double y, double z);
fx_rgb_t tu_rgb(double r, double g, double b);

#endif
