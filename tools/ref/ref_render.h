/*
 * fixel-ref: the double-precision yardstick renderer of SCENE-FORMAT.md v1.
 *
 * CONVENTIONS
 *   Transform: M = T * Rz * Ry * Rx * S (right-handed rotations, degrees;
 *   sin and cos are exactly 0, +-0.5 and +-1 where they should be, and
 *   equal at odd multiples of 45, so rotate 90 and fov 90 are exact).
 *   Normals: R * S^-1 (the inverse transpose
 *   of R*S, R orthonormal), renormalised.
 *   Camera: gluLookAt (f = normalise(target - eye), s = normalise(f x up),
 *   u = s x f) and gluPerspective; clip space is OpenGL's.
 *   Clipping: each triangle is clipped against the near (z >= -w) and far
 *   (z <= w) planes in clip space (Sutherland-Hodgman; points on a plane
 *   are inside), the polygon fan-triangulated from its first vertex. A new
 *   vertex is interpolated from the inside endpoint towards the outside
 *   one, so the two triangles of a shared edge create bit-identical
 *   vertices. No side-plane clipping: the raster loop bounds the pixels.
 *   Screen: sx = (x/w + 1) * W/2, sy = (1 - y/w) * H/2 (y down); pixel
 *   (x, y) is sampled at (x + 0.5, y + 0.5).
 *   Winding and culling: with E(a,b,p) = (b.x-a.x)(p.y-a.y) - (b.y-a.y)(p.x-a.x)
 *   in these y-down pixel coordinates, A = E(v0,v1,v2) < 0 means the
 *   vertices run counter-clockwise as seen on the screen (OpenGL's CCW with
 *   y up): front facing. A > 0 is back facing (dropped by `cull back`),
 *   A == 0 draws nothing. Each clipped piece is tested; pieces of one
 *   triangle share its plane and so its facing. Back faces drawn with
 *   `cull none` keep their normals (no two-sided lighting).
 *   Coverage: a front triangle is reordered to A > 0; then the pixel centre
 *   p is inside when every edge a->b has E(a,b,p) > 0, or E == 0 and the
 *   edge is a top or left edge: top = horizontal (dy == 0) with dx > 0,
 *   i.e. the triangle lies below it; left = dy < 0, i.e. the edge runs up
 *   the screen with the triangle to its right (the Direct3D / OpenGL rule
 *   in y-down coordinates). E is evaluated in double from the endpoints
 *   taken in a canonical order (smaller y, then smaller x, first) and
 *   negated as needed, so the two triangles of a shared edge see exactly
 *   opposite values: each pixel centre on the edge goes to exactly one.
 *   Depth: 1/w, exact in screen space for a plane, is compared; nearer =
 *   larger 1/w (the same order as depth "less" on z_ndc). A fragment wins
 *   only when strictly nearer: equal depth keeps the first drawn, objects
 *   drawn in scene order, triangles in mesh order.
 *   Interpolation: screen barycentrics of the piece are turned into
 *   perspective-correct barycentrics of the original triangle, and every
 *   attribute (position, normal, Gouraud colour) is interpolated with those.
 *   Shading (deferred: only the visible fragment of each pixel is shaded):
 *     flat: illumination at the world centroid with the normalised world
 *       cross product (v1 - v0) x (v2 - v0) as the normal;
 *     gouraud: illumination at each vertex with its vertex normal, each
 *       vertex colour clamped to [0,1], then interpolated;
 *     phong: interpolated world position, interpolated normal renormalised.
 *   Output channel: round(255 * clamp(c, 0, 1)), halves up.
 *   Shadows (exact, both `buffer` and `plane`): the surface point p of a
 *   pixel is in shadow from a considered light when the segment from p to
 *   the light (directional: the ray towards -dir) hits any triangle of a
 *   `cast on` object, front or back, clipped or culled or not. The ray
 *   starts at p + eps*n, n the triangle's geometric normal turned to the
 *   light's side, eps = 1e-6 * D, D the diagonal of the world bounding box
 *   of all objects. `buffer`: every light flagged `shadow` is considered,
 *   every pixel receives. `plane`: only the first light flagged `shadow`
 *   is considered, and only pixels whose p lies within 1e-6 * D of the
 *   plane receive. `shadows none`: no shadows, whatever the flags. The
 *   shadow test is per pixel for all shadings: a shadowed light's diffuse
 *   and specular terms are left out of the sum before clamping (Gouraud:
 *   out of each vertex's sum, then the clamped vertex colours are
 *   interpolated), so a scene whose shadows hit nothing renders exactly as
 *   without shadows.
 *   Attenuation with a zero denominator (light on the surface, KC = 0)
 *   contributes nothing; s for a point at the light is the zero vector.
 */
#ifndef FIXEL_REF_RENDER_H
#define FIXEL_REF_RENDER_H

#include <stddef.h>
#include <stdint.h>
#include "ref_scene.h"

typedef struct ref_render_opts {
    int shading;            /* -1: as the scene says; else a ref_shading_t for all */
} ref_render_opts_t;

/* Shadow mask values. */
enum {
    REF_MASK_NONE = 0,      /* background, or no shadow light considered here */
    REF_MASK_LIT = 1,       /* lit by every considered shadow light */
    REF_MASK_SHADOW = 2     /* in shadow from at least one */
};

typedef struct ref_frame {
    int width, height;
    uint8_t *rgb;           /* width * height * 3, rows top to bottom */
    uint32_t *ids;          /* 0 = background, else 1 + global triangle index */
    uint32_t *coverage;     /* fragments that passed the coverage test */
    uint8_t *shadow;        /* REF_MASK_* */
    size_t triangles;       /* triangles in the scene */
    size_t culled;          /* clipped pieces dropped as back facing */
} ref_frame_t;

int ref_render(const ref_scene_t *scene, const ref_render_opts_t *opts, ref_frame_t *frame,
               ref_error_t *err);
void ref_frame_free(ref_frame_t *frame);

/* sin and cos of an angle in degrees (exact values: see CONVENTIONS). */
void ref_sincos_deg(double deg, double *s, double *c);

#endif /* FIXEL_REF_RENDER_H */
