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

/* The tests' reference pixel format: RGB888 where the build has it, else
 * RGB565 (FX_ENABLE_RGB888=0). The frames tu_render fills are RGB888 bytes
 * either way: an RGB565 render is decoded by tu_decode. */
#define TU_FORMAT (FX_ENABLE_RGB888 ? FX_FORMAT_RGB888 : FX_FORMAT_RGB565)

/* Channel c (0 R, 1 G, 2 B) of pixel i of px, pixels in format fmt as this
 * build lays them out (fx_format_bpp), as 8 bits: RGB565's 5/6/5 bits in
 * the high bits, the low bits 0. */
static inline int tu_chan_at(const uint8_t *px, fx_format_t fmt, size_t i, int c)
{
    if (fx_format_bpp(fmt) == 2) {
        unsigned v = (unsigned)px[2 * i] << 8 | px[2 * i + 1];
        return (int)(c == 0 ? v >> 8 & 0xF8u : c == 1 ? v >> 3 & 0xFCu : v << 3 & 0xF8u);
    }
    return px[3 * i + (size_t)c];
}

/* Decodes n pixels of px (format fmt) into rgb, 3 bytes each. */
void tu_decode(uint8_t *rgb, const uint8_t *px, fx_format_t fmt, size_t n);

/* The 8-bit value v of channel c as a frame of TU_FORMAT holds it: v in
 * RGB888, v truncated to 5/6/5 bits in RGB565 (what fx_pixel_put keeps,
 * fixel/pixel.h). For hand-computed pixels. */
static inline int tu_chan(int v, int c)
{
    return fx_format_bpp(TU_FORMAT) == 2 ? v & (c == 1 ? 0xFC : 0xF8) : v;
}

/* The values of channel c an 8-bit value got of a TU_FORMAT frame stands
 * for are got .. got + tu_chan_span(c) (0 in RGB888, 7 or 3 in RGB565). */
static inline int tu_chan_span(int c) { return fx_format_bpp(TU_FORMAT) == 2 ? (c == 1 ? 3 : 7) : 0; }

/* How far an exact 8-bit value want lies from the values got (channel c of
 * a TU_FORMAT frame) stands for: |want - got| in RGB888; in RGB565 0 when
 * want truncates to got, else its distance to got's 8 (or 4) values. So
 * "within k LSB of want" is the same bound in either format: some 8-bit
 * value within k of want gives got. */
static inline int tu_chan_err(int want, int got, int c)
{
    int hi = got + tu_chan_span(c);
    return want < got ? got - want : want > hi ? want - hi : 0;
}

/* How far apart two values a, b of channel c of TU_FORMAT frames are at
 * the least in 8 bits: |a - b| in RGB888; in RGB565 0 for the same 5/6-bit
 * value, 1 for neighbours, 9 (or 5) and more beyond. */
static inline int tu_chan_dist(int a, int b, int c)
{
    int d = a > b ? a - b : b - a;
    return d > tu_chan_span(c) ? d - tu_chan_span(c) : 0;
}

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
