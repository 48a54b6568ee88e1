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
    uint8_t span_lights;                /* the span evaluator covers these lights (fx_shade_span_ok) */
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
    /* The span evaluator's specular power: pow_tab[i] = (1 - u_i)^A in Q1.15
     * at u_i = i umax / 2^FX_POW_TABLE_BITS, umax = min(1, 16 / A) (beyond it
     * the power is below e^-16); pow_umax20 = umax in Q20, pow_m the index
     * scale (see fx_shade_span_pixel); h_close30[how]: the bound of
     * fx_shade_samples_close on the half vectors (Q2.30 squared distance);
     * peak_d24: 1 / (2 A) in Q24, the colour runs' bound on the squared
     * change of m - h over a run (src/raster.c phong_peak_ok). */
    uint32_t pow_umax20, pow_m, h_close30[2], peak_d24;
    uint8_t pow_ready;                  /* fx_shade_material_span_init done */
    uint16_t pow_tab[(1 << FX_POW_TABLE_BITS) + 1];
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

/* The same with only the lights whose bit is set in `lights` (bit li for
 * light li; FX_SHADE_ALL_LIGHTS: every one). A light left out contributes
 * nothing, as a light that cannot reach p (fx_shade_lights_reaching). */
#define FX_SHADE_ALL_LIGHTS ((1u << FX_MAX_LIGHTS) - 1u)
fx_rgb_t fx_shade_point_in(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat, fx_vec3_t p,
                           fx_vec3_t n, const uint32_t *lit, unsigned lights);

/* The lights (a mask for fx_shade_point_in) that may light some point of
 * the world ball of `radius` about `centre` (Q16.16 raw; a centre beyond
 * the world's 2^29 or a radius of 2^30 or more: every light): all but the
 * spot lights (themselves within 2^29) whose
 * cone the whole ball lies outside of (beyond the cutoff or behind the
 * light) by a margin, which fx_shade_point would find contributing exactly
 * nothing anywhere in it. Spot lights whose attenuation can exceed 1
 * (kc < 1) and cones of 90 degrees or more are always kept. */
unsigned fx_shade_lights_reaching(const fx_shade_frame_t *frame, const int64_t centre[3], int64_t radius);

/* The sum split for shadows: rest = ambient + the terms of the lights whose
 * bit is clear in `split`; parts[j] = the terms of the j-th light whose bit
 * is set. All unclamped, Q16 (each below 2^21); the colour of a point where
 * light j is lit by a fraction f_j is clamp(rest + sum f_j parts[j]). */
void fx_shade_point_parts(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat, fx_vec3_t p,
                          fx_vec3_t n, unsigned split, uint32_t rest[3], uint32_t parts[][3]);
/* ... with only the lights in `lights` (fx_shade_point_in). */
void fx_shade_point_parts_in(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat, fx_vec3_t p,
                             fx_vec3_t n, unsigned split, unsigned lights, uint32_t rest[3],
                             uint32_t parts[][3]);

/*
 * The span evaluator: per-pixel Phong for the rasterizer, split by how fast
 * things change. What depends on the position only (the unit vector to
 * each light, the half vector, the attenuation) is evaluated at sample
 * points of a span by fx_shade_sample and interpolated linearly between
 * them; the rasterizer takes two sample points close enough when
 * fx_shade_samples_close says so (their vectors turn by so little that the
 * chord deviates from the arc by < 0.03 LSB of colour). Per pixel only the
 * interpolated normal is renormalised and fx_shade_span_pixel sums the
 * terms, with the specular power from the material's table.
 * Covers: Blinn specular (or none), point and directional lights,
 * attenuation <= 1 (kc >= 1), at least one light; fx_shade_span_covers says
 * whether a material can take it in this frame, fx_shade_span_ok whether it
 * is set up for it; else fx_shade_point is the evaluator.
 *
 * A sample is FX_SHADE_SAMPLE_N int32 per light: the unit vector to the light
 * (Q1.15) x3, the unit half vector (Q1.15) x3, the attenuation (Q0.15,
 * <= 2^15).
 */
#define FX_SHADE_SAMPLE_N 7

static inline int fx_shade_span_covers(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat)
{
    return frame->span_lights && (frame->specular_model == FX_SPECULAR_BLINN || !mat->has_specular);
}

/* ... and the material's table is ready (fx_shade_material_span_init). */
static inline int fx_shade_span_ok(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat)
{
    return fx_shade_span_covers(frame, mat) && mat->pow_ready;
}

/* The span evaluator's part of a material (its power table, ~260 pow
 * evaluations): once per frame for the materials that phong objects use,
 * before fx_shade_span_pixel. */
void fx_shade_material_span_init(fx_shade_mat_t *mat);

/* The sample at world point p: FX_SHADE_SAMPLE_N * frame->nlights values. */
void fx_shade_sample(const fx_shade_frame_t *frame, fx_vec3_t p, int32_t *sample);

/* Interpolated samples are int64 with FX_SHADE_SAMPLE_FRAC more fraction
 * bits (Q1.55: the integer part is a 32-bit machine's high word). */
#define FX_SHADE_SAMPLE_FRAC 40

/* Whether samples may be interpolated, with two readings of (a, b):
 *   FX_SHADE_CLOSE_RUN  the samples at both ends of a run of pixels;
 *   FX_SHADE_CLOSE_TRI  a triangle's quadratic at a check point, and the
 *                       sample there.
 * Either bound keeps the interpolated terms within 2e-3 (0.5 LSB) where it
 * is checked. */
enum { FX_SHADE_CLOSE_RUN = 0, FX_SHADE_CLOSE_TRI = 1 };
int fx_shade_samples_close(const fx_shade_frame_t *frame, const fx_shade_mat_t *mat,
                           const int32_t *a, const int32_t *b, int how);

/* a / |a| in Q1.15 (each component within 2 units) for int32 components
 * of any scale; 0 (and a zero u) for the zero vector. */
int fx_shade_unit15(const int32_t a[3], int32_t u[3]);

/* The unclamped sum (Q16 channels, < 2^21) at a pixel with unit normal m
 * (Q1.15, length within 2^-11 of 1) and its interpolated sample (values
 * with FX_SHADE_SAMPLE_FRAC more fraction bits) of nl = frame->nlights
 * lights (a parameter, so that a caller can make it a constant). */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
/* Sample value i in Q1.15: from the 64-bit interpolants (FX_SHADE_SAMPLE_FRAC
 * more fraction bits) or, when s32 is not NULL, from 32-bit ones with
 * FX_SHADE_SAMPLE_FRAC32 more. */
#define FX_SHADE_SAMPLE_FRAC32 15
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline int32_t fx_shade_sample_q15(const int64_t *s64, const int32_t *s32, int i)
{
    return s32 ? fx_asr32(s32[i], FX_SHADE_SAMPLE_FRAC32) : (int32_t)fx_asr64(s64[i], FX_SHADE_SAMPLE_FRAC);
}

/* The sum of fx_shade_span_pixel from 64-bit samples (s64) or 32-bit ones
 * (s32, not NULL); when lit is not NULL, bit li of *lit set for each light
 * li that lights the pixel (s.m > 0: where that changes, the colour has a
 * kink, or a step where the light has a specular term), bit 8 + li where
 * its specular term is taken (u below the table's end: for A <= 16 that is
 * h.m > 0, a kink at A near 1). */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline void fx_shade_span_sum2(const fx_shade_mat_t *mat, int nl, const int32_t m[3],
                                      const int64_t *s64, const int32_t *s32, uint32_t acc[3], unsigned *lit)
{
    if (lit)
        *lit = 0;
    acc[0] = (uint32_t)mat->ambient.r;
    acc[1] = (uint32_t)mat->ambient.g;
    acc[2] = (uint32_t)mat->ambient.b;
    for (int li = 0, o = 0; li < nl; li++, o += FX_SHADE_SAMPLE_N) {
        const fx_rgb_t *kd = &mat->diffuse[li], *ks = &mat->specular[li];
        /* |m|, |s| <= 1 + 2^-12: the dot and its partial sums < 2^30.01 */
        int32_t ndl = fx_asr32(m[0] * fx_shade_sample_q15(s64, s32, o) + m[1] * fx_shade_sample_q15(s64, s32, o + 1) +
                                   m[2] * fx_shade_sample_q15(s64, s32, o + 2), 15);
        int32_t att32 = fx_shade_sample_q15(s64, s32, o + 6); /* interpolated: clamp to [0, 2^15] */
        uint32_t att = (uint32_t)att32 <= 32768u ? (uint32_t)att32 : att32 < 0 ? 0u : 32768u, sd; /* (one test inside) */

        if (ndl <= 0)
            continue;
        if (lit)
            *lit |= 1u << li;
        /* att, ndl <= 2^15 + 2^4: products < 2^31; kd, ks <= 2^16 */
        sd = (att * (uint32_t)ndl) >> 15;
        acc[0] += ((uint32_t)kd->r * sd) >> 15;
        acc[1] += ((uint32_t)kd->g * sd) >> 15;
        acc[2] += ((uint32_t)kd->b * sd) >> 15;
        if (ks->r | ks->g | ks->b) {
            /* u = 1 - h.m = |m - h|^2 / 2 (first-order blind to the lengths) */
            int32_t d0 = m[0] - fx_shade_sample_q15(s64, s32, o + 3), d1 = m[1] - fx_shade_sample_q15(s64, s32, o + 4);
            int32_t d2 = m[2] - fx_shade_sample_q15(s64, s32, o + 5);
            uint32_t u20, x, ss;
            int32_t t0, t1;
            unsigned i;
            /* each in [-2^15, 2^15): on Cortex-M0 one test of the three
             * fx_mag32 values (the peer sphere's Phong frame -1.6 %; on the
             * host the three tests are cheaper; an OR of the three offsets
             * costs both more). The same set on every target, as it must
             * be: the two branches differ in their last bits. */
            if (FX_ARMV6M ? (fx_mag32(d0) | fx_mag32(d1) | fx_mag32(d2)) < 32768u
                          : (uint32_t)d0 + 32768u < 65536u && (uint32_t)d1 + 32768u < 65536u &&
                                (uint32_t)d2 + 32768u < 65536u) {
                /* |d_i| <= 2^15: each square <= 2^30 (the sum <= 3 2^30 in
                 * 32 bits); |d|^2 in Q30, u = |d|^2 / 2 */
                u20 = ((uint32_t)(d0 * d0) + (uint32_t)(d1 * d1) + (uint32_t)(d2 * d2)) >> 11;
            } else {
                /* some |d_i| > 1, so u > 1/2: Q14 differences (|d| <= 2 + 2^-11) */
                int32_t e0 = fx_asr32(d0, 1), e1 = fx_asr32(d1, 1), e2 = fx_asr32(d2, 1);
                u20 = ((uint32_t)(e0 * e0) + (uint32_t)(e1 * e1) + (uint32_t)(e2 * e2)) >> 9;
            }
            if (u20 >= mat->pow_umax20)
                continue;
            if (lit)
                *lit |= 1u << (li + 8);
            /* u20 < umax20 and pow_m = 2^(bits + 20) / umax20: x < 2^(bits + 8) */
            x = (u20 * mat->pow_m) >> 12;
            i = x >> 8;
            t0 = mat->pow_tab[i];
            t1 = mat->pow_tab[i + 1];
            ss = (uint32_t)(t0 + fx_asr32((t1 - t0) * (int32_t)(x & 255u), 8)); /* Q15 */
            ss = (att * ss) >> 15;
            acc[0] += ((uint32_t)ks->r * ss) >> 15;
            acc[1] += ((uint32_t)ks->g * ss) >> 15;
            acc[2] += ((uint32_t)ks->b * ss) >> 15;
        }
    }
}

/* fx_shade_span_sum2 clamped: channels in [0, Q16_ONE]. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline fx_rgb_t fx_shade_span_pixel2(const fx_shade_mat_t *mat, int nl, const int32_t m[3],
                                            const int64_t *s64, const int32_t *s32)
{
    uint32_t acc[3];
    fx_rgb_t out;
    fx_shade_span_sum2(mat, nl, m, s64, s32, acc, NULL);
    /* ambient <= 2^16 plus <= 8 lights of two terms <= 2^16 + 2^5 each */
    out.r = acc[0] > (uint32_t)Q16_ONE ? Q16_ONE : (q16_16_t)acc[0];
    out.g = acc[1] > (uint32_t)Q16_ONE ? Q16_ONE : (q16_16_t)acc[1];
    out.b = acc[2] > (uint32_t)Q16_ONE ? Q16_ONE : (q16_16_t)acc[2];
    return out;
}

/* ... from 64-bit samples. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline fx_rgb_t fx_shade_span_pixel(const fx_shade_mat_t *mat, int nl, const int32_t m[3],
                                           const int64_t *sample)
{
    return fx_shade_span_pixel2(mat, nl, m, sample, NULL);
}

/* An 8-bit channel from a Q16 intensity in [0, Q16_ONE]: round(255 c). */
static inline uint8_t fx_channel8(q16_16_t c)
{
    return (uint8_t)(((uint32_t)c * 255u + 32768u) >> 16);
}

#endif /* FIXEL_SHADE_H */
