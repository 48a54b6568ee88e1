/*
 * fixel vectors and 4x4 matrices in Q16.16, and the transforms of
 * SCENE-FORMAT.md: object transform, look-at camera, perspective projection.
 *
 * CONVENTIONS
 *   Column vectors: p' = M p. m[row][col]. Right-handed world, y up.
 *   Object transform M = T * Rz * Ry * Rx * S (scale, then rotate about
 *   the world X, Y, Z axes in that order, then translate), angles in degrees.
 *   Camera: gluLookAt (the camera looks down -z in view space).
 *   Projection: gluPerspective (OpenGL clip space; w_clip = -z_view).
 *   All products accumulate in 64 bits and round once per output (half up).
 */
#ifndef FIXEL_VECMAT_H
#define FIXEL_VECMAT_H

#include "fixel/fixed.h"

typedef struct fx_vec3 { q16_16_t x, y, z; } fx_vec3_t;
typedef struct fx_vec4 { q16_16_t x, y, z, w; } fx_vec4_t;
typedef struct fx_mat4 { q16_16_t m[4][4]; } fx_mat4_t;

fx_vec3_t fx_vec3(q16_16_t x, q16_16_t y, q16_16_t z);
fx_vec3_t fx_vec3_add(fx_vec3_t a, fx_vec3_t b);
fx_vec3_t fx_vec3_sub(fx_vec3_t a, fx_vec3_t b);
fx_vec3_t fx_vec3_scale(fx_vec3_t a, q16_16_t s);
/* a.b in Q16.16, one rounding, saturated. */
q16_16_t fx_vec3_dot(fx_vec3_t a, fx_vec3_t b);
/* a x b, one rounding per component, saturated. */
fx_vec3_t fx_vec3_cross(fx_vec3_t a, fx_vec3_t b);
/* |a| in Q16.16 (exact floor of the root of the 64-bit sum of squares). */
q16_16_t fx_vec3_length(fx_vec3_t a);
/* a / |a|, components within 1 LSB of the exact unit vector;
 * the zero vector returns the zero vector. */
fx_vec3_t fx_vec3_normalize(fx_vec3_t a);

void fx_mat4_identity(fx_mat4_t *out);
/* out = a * b (out may alias a or b). */
void fx_mat4_mul(fx_mat4_t *out, const fx_mat4_t *a, const fx_mat4_t *b);
void fx_mat4_translate(fx_mat4_t *out, fx_vec3_t t);
void fx_mat4_scale(fx_mat4_t *out, fx_vec3_t s);
void fx_mat4_rotate_x(fx_mat4_t *out, q16_16_t deg);
void fx_mat4_rotate_y(fx_mat4_t *out, q16_16_t deg);
void fx_mat4_rotate_z(fx_mat4_t *out, q16_16_t deg);

/* M = T * Rz * Ry * Rx * S. */
void fx_mat4_object(fx_mat4_t *out, fx_vec3_t scale, fx_vec3_t rotate_deg, fx_vec3_t translate);

/* Normal matrix of the object transform: the inverse transpose of its upper
 * 3x3, which for T*R*S is R * S^-1 (scale components must be non-zero).
 * Returned in the upper 3x3 of out (rest identity); normals transformed by it
 * still need renormalising. Returns 0, or -EINVAL for a zero scale. */
int fx_mat4_normal(fx_mat4_t *out, fx_vec3_t scale, fx_vec3_t rotate_deg);

/* gluLookAt(eye, target, up). Returns 0, or -EINVAL when eye == target or
 * up is parallel to the view direction. */
int fx_mat4_look_at(fx_mat4_t *out, fx_vec3_t eye, fx_vec3_t target, fx_vec3_t up);

/* gluPerspective(fovy, width/height, near, far). Returns 0 or -EINVAL for
 * values outside 0 < fov < 180, width, height >= 1, 0 < near < far. */
int fx_mat4_perspective(fx_mat4_t *out, q16_16_t fovy_deg, int width, int height,
                        q16_16_t near_z, q16_16_t far_z);

/* M p with p = (x, y, z, 1). */
fx_vec4_t fx_mat4_apply(const fx_mat4_t *m, fx_vec3_t p);
/* Upper 3x3 times v (directions, normals). */
fx_vec3_t fx_mat4_apply_dir(const fx_mat4_t *m, fx_vec3_t v);

#endif /* FIXEL_VECMAT_H */
