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
/* Component-wise, saturated. */
fx_vec3_t fx_vec3_add(fx_vec3_t a, fx_vec3_t b);
fx_vec3_t fx_vec3_sub(fx_vec3_t a, fx_vec3_t b);
/* fx_mul per component. */
fx_vec3_t fx_vec3_scale(fx_vec3_t a, q16_16_t s);
/* a.b in Q16.16, one rounding, saturated (exact over the whole int32 range:
 * the 3 * 2^62 worst-case sum does not overflow). */
q16_16_t fx_vec3_dot(fx_vec3_t a, fx_vec3_t b);
/* a x b, one rounding per component, saturated. */
fx_vec3_t fx_vec3_cross(fx_vec3_t a, fx_vec3_t b);
/* |a| in Q16.16 (exact floor of the root of the 64-bit sum of squares). */
q16_16_t fx_vec3_length(fx_vec3_t a);
/* a / |a|, components within 0.5001 LSB of the exact unit vector (0.5
 * rounding + < 2^-14); the zero vector returns the zero vector. Uses
 * fx_rsqrt_norm, no division. */
fx_vec3_t fx_vec3_normalize(fx_vec3_t a);

void fx_mat4_identity(fx_mat4_t *out);
/* out = a * b (out may alias a or b); exact sums, one rounding, saturated. */
void fx_mat4_mul(fx_mat4_t *out, const fx_mat4_t *a, const fx_mat4_t *b);
void fx_mat4_translate(fx_mat4_t *out, fx_vec3_t t);
void fx_mat4_scale(fx_mat4_t *out, fx_vec3_t s);
/* Right-handed rotations; entries within 0.5 + 2^-14 LSB of the exact
 * cos/sin, exact at multiples of 90 degrees. */
void fx_mat4_rotate_x(fx_mat4_t *out, q16_16_t deg);
void fx_mat4_rotate_y(fx_mat4_t *out, q16_16_t deg);
void fx_mat4_rotate_z(fx_mat4_t *out, q16_16_t deg);

/* M = T * Rz * Ry * Rx * S. R is composed in Q2.30 (within 7 LSB of
 * Q2.30 by analysis, measured 1.3) and each entry rounded once: entries
 * within 0.5 LSB + |s_j| * 2^-12 LSB of the exact product (column j). */
void fx_mat4_object(fx_mat4_t *out, fx_vec3_t scale, fx_vec3_t rotate_deg, fx_vec3_t translate);

/* Normal matrix of the object transform: the inverse transpose of its upper
 * 3x3, which for T*R*S is R * S^-1 (scale components must be non-zero).
 * Returned in the upper 3x3 of out (rest identity); normals transformed by it
 * still need renormalising. Returns 0, or -EINVAL for a zero scale (out is
 * then untouched). Entries R_ij / s_j within 0.5 + 16 / |s_j raw| LSB
 * (measured 0.5 + 5.3 / |s_j raw|), saturated. */
int fx_mat4_normal(fx_mat4_t *out, fx_vec3_t scale, fx_vec3_t rotate_deg);

/* gluLookAt(eye, target, up). Returns 0, or -EINVAL when eye == target or
 * up is parallel to the view direction (zero up, or every component of
 * f x up/|up| below 2^-16 in magnitude);
 * out is untouched on error. target - eye may exceed the Q16.16 range.
 * Rotation entries within 0.5 + 2^-12 / sin(angle(f, up)) LSB of the exact
 * gluLookAt; the translation is -R eye of the stored, rounded rows R,
 * rounded once, so M * eye is exactly (0, 0, 0, 1). */
int fx_mat4_look_at(fx_mat4_t *out, fx_vec3_t eye, fx_vec3_t target, fx_vec3_t up);

/* gluPerspective(fovy, width/height, near, far). Returns 0 or -EINVAL for
 * values outside 0 < fov < 180, width, height >= 1, 0 < near < far (out is
 * then untouched). f = cot(fovy/2) from the exact half angle: m[1][1] = f
 * and m[0][0] = f * height / width are within 0.5 LSB + |entry| * 2^-30 *
 * (1/sin + 1/cos)(fovy/2) (height >= 2^17: f is rounded first, + 0.5 *
 * height/width LSB); m[2][2], m[2][3] are correctly rounded (ties away from
 * zero); all saturated. */
int fx_mat4_perspective(fx_mat4_t *out, q16_16_t fovy_deg, int width, int height,
                        q16_16_t near_z, q16_16_t far_z);

/* M p with p = (x, y, z, 1); exact sums, one rounding, saturated. */
fx_vec4_t fx_mat4_apply(const fx_mat4_t *m, fx_vec3_t p);
/* The same bits, faster for a point within the world (|x|, |y|, |z| <=
 * 2^29 raw: one int64 sum instead of fx_mat4_apply's exact accumulation;
 * other points take fx_mat4_apply). */
fx_vec4_t fx_mat4_apply_world(const fx_mat4_t *m, fx_vec3_t p);
/* ... only the rows whose bit is set in `rows` (bit i: row i; the others
 * 0): a model matrix's xyz (7), the clip coordinates x, y, w (11). */
fx_vec4_t fx_mat4_apply_rows(const fx_mat4_t *m, fx_vec3_t p, unsigned rows);
/* 1 when m's upper 3x3 is the identity (an object that is only moved):
 * then rows 0..2 of M p are fx_mat4_move_point's bits, and for a direction
 * M v is v itself. */
int fx_mat4_is_translation(const fx_mat4_t *m);
/* Rows 0..2 of M p for such an m, without products: p + m[i][3],
 * saturated (fx_mat4_apply_rows(m, p, 7)'s bits). */
fx_vec3_t fx_mat4_move_point(const fx_mat4_t *m, fx_vec3_t p);
/* Upper 3x3 times v (directions, normals); same rounding. */
fx_vec3_t fx_mat4_apply_dir(const fx_mat4_t *m, fx_vec3_t v);

#endif /* FIXEL_VECMAT_H */
