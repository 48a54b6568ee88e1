/*
 * fixel ground-plane shadows (SCENE-FORMAT.md, `shadows plane A B C D`):
 * the casters projected from the first shadow light onto the plane, drawn
 * band by band as a 1-bit screen mask; the receiver pixels that lie on the
 * plane and under the mask keep only that light's ambient term.
 *
 *   per frame:  fx_pshadow_build(&ps, scene, plan, light, work, bytes)
 *   per band:   fx_pshadow_band(&ps, y0, lines)      (fills the mask)
 *   per triangle drawn: fx_pshadow_coplanar(&ps, p0, p1, p2) (a receiver?)
 *   per receiver pixel: fx_pshadow_masked(&ps, index in the band)
 *
 * CONVENTIONS
 *   The plane: n . p + d = 0 with n = (A, B, C) / |(A, B, C)| (Q2.30) and
 *   d = D / |(A, B, C)| (Q16.16), oriented so that the light is on the
 *   positive side: s(p) = n . p + d > 0 at a point or spot light's
 *   position, n . (-dir) > 0 for a directional light. s is the signed
 *   distance in Q16.16 world units.
 *   The projection (the course notes' matrix: the light moved to the origin,
 *   the central projection onto the plane, moved back; for a directional
 *   light the parallel projection along its direction):
 *     point, spot:  P = L + (X - L) s(L) / (s(L) - s(X))
 *     directional:  P = X + dir s(X) / (n . (-dir))
 *   A plane point P is in shadow when the segment from P to the light
 *   crosses a caster, i.e. when P is the projection of a caster point X
 *   with 0 <= s(X) < s(L) (directional: 0 <= s(X)). Caster triangles are
 *   clipped to that slab in world space before the projection (a triangle
 *   partly under the plane or above the light casts its part between the
 *   two); the upper bound is s(X) <= s(L) (1 - 2^-FX_PSHADOW_MAG_BITS):
 *   points nearer to the light's height than that cast beyond
 *   2^FX_PSHADOW_MAG_BITS times their distance to the light (far past any
 *   plane object) and are left out, which bounds P. Caster triangles whose
 *   three vertices lie on the plane (the receiver itself, when it casts)
 *   are skipped: a surface does not shadow itself.
 *   The projected triangles go through the frame's own camera transform,
 *   near / far / guard-band clipping and sub-pixel snap (fx_clip_triangle,
 *   fx_geometry_project), and are rasterized with the top-left rule at the
 *   pixel centres into the band's mask: bit i of the mask is pixel i of the
 *   band (i = row * width + x, as the depth band). The mask is a union, so
 *   overlapping casters darken a pixel once.
 *   Receiver: a drawn triangle whose three world vertices lie within
 *   FX_PSHADOW_PLANE_TOL of the plane (fx_pshadow_coplanar). Its pixels are
 *   shadowed where the mask is set; every other pixel is lit by the light.
 *
 * COST: per frame, one object transform per caster vertex and one
 * projection (a 64-bit division) per caster vertex in the slab, and each
 * caster triangle's row range; per band, a row-range test per caster
 * triangle, and for those in the band a division per edge per row covered
 * (the triangles crossing the slab's bounds or the camera's clip planes are
 * clipped again in every band); per receiver pixel, one bit read.
 * Measured figures: README "Shadows".
 *
 * RAM (workspace, fx_pshadow_work_size): 40 bytes per caster vertex, 4 per
 * caster triangle and the mask, ceil(band_lines * width / 32) * 4 bytes.
 *
 * LIMITS: projected points saturate at +-32767 world units (a directional
 * light grazing the plane moves far casters' shadows off any plane object).
 */
#ifndef FIXEL_PLANESHADOW_H
#define FIXEL_PLANESHADOW_H

#include <stddef.h>
#include <stdint.h>
#include "fixel/geometry.h"

/* Receiver tolerance: a vertex within this distance of the plane, in
 * Q16.16 world units (default 64 = 1/1024 world unit, some 40 times the
 * Q16.16 error of a transformed vertex); 1..65536. */
#ifndef FX_PSHADOW_PLANE_TOL
#define FX_PSHADOW_PLANE_TOL 64
#endif

/* Largest magnification of a point light's projection: 2^this, 4..12. */
#ifndef FX_PSHADOW_MAG_BITS
#define FX_PSHADOW_MAG_BITS 8
#endif

#if FX_PSHADOW_PLANE_TOL < 1 || FX_PSHADOW_PLANE_TOL > 65536
#error "FX_PSHADOW_PLANE_TOL must be 1..65536 (Q16.16 world units)"
#endif
#if FX_PSHADOW_MAG_BITS < 4 || FX_PSHADOW_MAG_BITS > 12
#error "FX_PSHADOW_MAG_BITS must be 4..12"
#endif

/* One caster vertex of the frame (private to src/planeshadow.c). */
typedef struct fx_pshadow_vert {
    fx_vec3_t w;                /* world position */
    q16_16_t s;                 /* signed distance to the plane */
    q16_16_t cx, cy, cw;        /* clip space of its projection (in the slab) */
    int32_t sx, sy;             /* screen, sub-pixel (projected, in front) */
    uint8_t slab;               /* 0 below the plane, 1 in the slab, 2 above */
    uint8_t outcode;            /* fx_clip_outcode of the projection */
    uint8_t on_plane;           /* |s| <= FX_PSHADOW_PLANE_TOL */
    uint8_t pad;
} fx_pshadow_vert_t;

/* Rows of the frame a caster triangle's projection may cover (private). */
typedef struct fx_pshadow_rows {
    int16_t lo, hi;             /* none: lo = INT16_MAX, hi = -1 */
} fx_pshadow_rows_t;

typedef struct fx_pshadow {
    int active;                 /* 0: nothing can be shadowed (every pixel lit) */
    int light;                  /* the light's index */
    int directional;
    q2_30_t n[3];               /* oriented unit normal */
    q16_16_t d;
    q16_16_t s_light;           /* point, spot: s(L) */
    q16_16_t s_max;             /* point, spot: the slab's upper bound */
    fx_vec3_t lpos;             /* point, spot: L */
    fx_vec3_t ldir;             /* directional: dir as written */
    q16_16_t k_dir;             /* directional: n . (-dir) > 0 */
    const fx_scene_t *scene;
    const fx_plan_t *plan;
    fx_pshadow_vert_t *verts;   /* caster vertices, objects in scene order */
    uint32_t nverts;
    fx_pshadow_rows_t *rows;    /* per caster triangle, objects in scene order */
    uint32_t *mask;             /* the band's bits */
    size_t mask_words;
    int width, y0, lines;       /* the band of the mask */
} fx_pshadow_t;

/* Workspace bytes for a frame of this scene in bands of band_lines lines
 * (0 for NULL or band_lines < 1). */
size_t fx_pshadow_work_size(const fx_scene_t *scene, int band_lines);

/* Per frame: orient the plane (scene->shadow_plane) toward
 * scene->lights[light] and project every caster vertex. Returns 0 (ps->active
 * 0 when nothing can cast: no caster, or the light on the plane or shining
 * along it), -EINVAL for NULL arguments or a light index out of range,
 * -ENOMEM when work_size is below fx_pshadow_work_size(scene, band_lines). */
int fx_pshadow_build(fx_pshadow_t *ps, const fx_scene_t *scene, const fx_plan_t *plan, int light,
                     int band_lines, void *work, size_t work_size);

/* Per band: clear the mask and draw the projected casters into it. lines
 * must be at most the band_lines of the build. */
void fx_pshadow_band(fx_pshadow_t *ps, int y0, int lines);

/* 1 when the three world points lie on the plane (a receiver triangle). */
int fx_pshadow_coplanar(const fx_pshadow_t *ps, fx_vec3_t a, fx_vec3_t b, fx_vec3_t c);

/* Signed distance of p to the oriented plane, Q16.16 (saturated). */
q16_16_t fx_pshadow_distance(const fx_pshadow_t *ps, fx_vec3_t p);

/* 1 when pixel i of the current band (row * width + x) is under a
 * projected caster. */
static inline int fx_pshadow_masked(const fx_pshadow_t *ps, size_t i)
{
    return (int)((ps->mask[i >> 5] >> (i & 31u)) & 1u);
}

#endif /* FIXEL_PLANESHADOW_H */
