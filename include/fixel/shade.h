/*
 * fixel illumination: the Phong model of SCENE-FORMAT.md in integers.
 *
 * At a point p with normal m (renormalised here), viewer v = norm(eye - p),
 * per light s (point/spot: norm(pos - p); directional: norm(-dir)), d = |pos - p|:
 *   c = I_a rho_a
 *     + sum_lights att * spot * ( I_d rho_d max(0, s.m)
 *                                + I_s rho_s max(0, h.m)^A   [blinn, h = norm(s + v)]
 *                                  or        max(0, r.v)^A   [phong, r = 2(s.m)m - s]
 *                                  (specular zero where s.m <= 0) )
 *   att = 1 / (kc + kl d + kq d^2)  (point, spot), spot = max(0, (-s).dir)^E
 *   inside the cone of half-angle cutoff, 0 outside; each channel clamped to [0, 1].
 *
 * Work is split by how often it changes: fx_shade_frame_init once per frame
 * (lights, eye), fx_shade_material_init once per object (products of light
 * and material colours), fx_shade_point per vertex / triangle / pixel.
 */
#ifndef FIXEL_SHADE_H
#define FIXEL_SHADE_H

#include "fixel/scene.h"

typedef struct fx_shade_light {
    fx_light_type_t type;
    fx_vec3_t pos;          /* point, spot (world) */
    fx_vec3_t dir;          /* unit: spot axis, or the directional light's -dir (toward the light) */
    q16_16_t kc, kl, kq;
    uint8_t attenuate;      /* 0 when kc kl kq = 1 0 0: the factor is skipped */
    q2_30_t cos_cutoff;     /* spot */
    q16_16_t exponent;      /* spot */
    /* Set up by fx_shade_frame_init for fx_shade_point (formats in src/shade.c): */
    int32_t dir30[3];       /* dir in Q2.30 */
    uint32_t u_cut;         /* spot: 1 - cos_cutoff in UQ0.32 */
    uint16_t exp_m;         /* spot: exponent / ln 2 = exp_m * 2^-exp_sh */
    int8_t exp_sh;
    int8_t kc_e, kl_e, kq_e;/* kc = kc_m * 2^kc_e (real value), likewise kl, kq */
    uint16_t kc_m, kl_m, kq_m;
    uint8_t active;         /* 0 for a light that lights nothing (zero direction) */
    fx_rgb_t id, is;        /* I_d, I_s clamped to [0, 1] */
} fx_shade_light_t;

typedef struct fx_shade_frame {
    fx_vec3_t eye;
    fx_rgb_t ambient;                   /* I_a */
    fx_specular_model_t specular_model;
    int nlights;
    fx_shade_light_t lights[FX_MAX_LIGHTS];
    const fx_scene_t *scene;
} fx_shade_frame_t;

typedef struct fx_shade_mat {
    fx_rgb_t ambient;                   /* I_a * rho_a */
    fx_rgb_t diffuse[FX_MAX_LIGHTS];    /* I_d * rho_d per light */
    fx_rgb_t specular[FX_MAX_LIGHTS];   /* I_s * rho_s per light */
    uint8_t has_specular;               /* 0 when every specular product is 0 */
    q16_16_t shininess;
    fx_rgb_t rho_d, rho_s;              /* the material's reflectances, clamped to [0, 1] */
    uint16_t shin_m;                    /* shininess / ln 2 = shin_m * 2^-shin_sh */
    int8_t shin_sh;
} fx_shade_mat_t;

void fx_shade_frame_init(fx_shade_frame_t *frame, const fx_scene_t *scene);
void fx_shade_material_init(fx_shade_mat_t *mat, const fx_shade_frame_t *frame,
                            const fx_material_t *material);

/* Colour at world point p with normal n (any non-zero length; renormalised).
 * Result channels in [0, Q16_ONE]. A zero normal gives the ambient term only. */
fx_rgb_t fx_shade_point(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat,
                        fx_vec3_t p, fx_vec3_t n);

/* The same with light li's diffuse and specular terms scaled by
 * lit[li] / 2^16 (lit[li] in [0, 2^16]: the share of the light that
 * reaches p past the shadow casters); lit == NULL: all lit. */
fx_rgb_t fx_shade_point_lit(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat,
                            fx_vec3_t p, fx_vec3_t n, const uint32_t *lit);

/* The sum split for shadows: rest = ambient + the terms of the lights whose
 * bit is clear in `split`; parts[j] = the terms of the j-th light whose bit
 * is set. All unclamped, Q16 (each below 2^21); the colour of a point where
 * light j is lit by a fraction f_j is clamp(rest + sum f_j parts[j]). */
void fx_shade_point_parts(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat, fx_vec3_t p,
                          fx_vec3_t n, unsigned split, uint32_t rest[3], uint32_t parts[][3]);

/* An 8-bit channel from a Q16 intensity in [0, Q16_ONE]: round(255 c). */
static inline uint8_t fx_channel8(q16_16_t c)
{
    return (uint8_t)(((uint32_t)c * 255u + 32768u) >> 16);
}

#endif /* FIXEL_SHADE_H */
