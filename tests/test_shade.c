/*
 * Tests of src/shade.c: pixels of simple configurations against values
 * worked out by hand from the formulas of SCENE-FORMAT.md (Illumination),
 * the power function against pow(), and a randomized comparison against a
 * double-precision evaluation of the same formula on the same fixed-point
 * inputs (the accuracy contract of fx_shade_point).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fixel/shade.h"
#include "harness.h"

/* Internal power function of src/shade.c: (1 - u / 2^32)^a in Q2.30. */
uint32_t fx_shade_pow1m(uint32_t u, q16_16_t a);

#define PI 3.14159265358979323846

static q16_16_t q16(double x)
{
    return (q16_16_t)lround(x * 65536.0);
}

static fx_vec3_t v3(double x, double y, double z)
{
    fx_vec3_t v;
    v.x = q16(x);
    v.y = q16(y);
    v.z = q16(z);
    return v;
}

static fx_rgb_t grey(double x)
{
    fx_rgb_t c;
    c.r = c.g = c.b = q16(x);
    return c;
}

/* A scene with no lights, eye at `eye`, ambient 0, Blinn specular. */
static void scene_empty(fx_scene_t *sc, fx_vec3_t eye)
{
    memset(sc, 0, sizeof *sc);
    sc->width = sc->height = 16;
    sc->camera.eye = eye;
    sc->camera.up = v3(0, 1, 0);
    sc->camera.fov_deg = q16(60);
    sc->camera.near_z = q16(0.1);
    sc->camera.far_z = q16(100);
    sc->specular_model = FX_SPECULAR_BLINN;
}

static fx_light_t *light_add(fx_scene_t *sc, fx_light_type_t type)
{
    fx_light_t *l = &sc->lights[sc->nlights++];
    memset(l, 0, sizeof *l);
    l->type = type;
    l->kc = Q16_ONE;
    return l;
}

static fx_material_t material(double ka, double kd, double ks, double shin)
{
    fx_material_t m;
    memset(&m, 0, sizeof m);
    m.ambient = grey(ka);
    m.diffuse = grey(kd);
    m.specular = grey(ks);
    m.shininess = q16(shin);
    return m;
}

/* Shade one point; returns the Q16 red channel, *c8 its 8-bit value. */
static q16_16_t shade1(const fx_scene_t *sc, const fx_material_t *mat, fx_vec3_t p, fx_vec3_t n,
                       int *c8)
{
    fx_shade_frame_t fr;
    fx_shade_mat_t sm;
    fx_rgb_t c;
    fx_shade_frame_init(&fr, sc);
    fx_shade_material_init(&sm, &fr, mat);
    c = fx_shade_point(&fr, &sm, p, n);
    if (c8)
        *c8 = fx_channel8(c.r);
    return c.r;
}

/* Directional light straight from above (dir (0,-1,0), s = (0,1,0)), normal
 * (0,1,0), I_d = 1, rho_d = 0.5: diffuse 1 * 0.5 * 1 = 0.5, 255 * 0.5 = 127.5 -> 128. */
FX_TEST(shade_diffuse_overhead)
{
    fx_scene_t sc;
    fx_material_t m = material(0, 0.5, 0, 1);
    fx_light_t *l;
    int c8;
    q16_16_t c;
    scene_empty(&sc, v3(0, 5, 5));
    l = light_add(&sc, FX_LIGHT_DIRECTIONAL);
    l->dir = v3(0, -1, 0);
    l->diffuse = grey(1);
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_NEAR(c, 32768, 4);
    CHECK_EQ(c8, 128);
    /* the direction's length does not matter: dir (0,-7,0) is the same light */
    l->dir = v3(0, -7, 0);
    c = shade1(&sc, &m, v3(3, -2, 1), v3(0, 0.01, 0), &c8);
    CHECK_NEAR(c, 32768, 4);
    CHECK_EQ(c8, 128);
}

/* Light at 45 degrees (dir (1,-1,0), s = (-1,1,0)/sqrt 2): s.m = cos 45 = 0.70711,
 * 0.5 * 0.70711 = 0.353553 -> Q16 23170.5, 8-bit 90.156 -> 90. */
FX_TEST(shade_diffuse_45deg)
{
    fx_scene_t sc;
    fx_material_t m = material(0, 0.5, 0, 1);
    fx_light_t *l;
    int c8;
    q16_16_t c;
    scene_empty(&sc, v3(0, 5, 5));
    l = light_add(&sc, FX_LIGHT_DIRECTIONAL);
    l->dir = v3(1, -1, 0);
    l->diffuse = grey(1);
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 2, 0), &c8);
    CHECK_NEAR(c, 23170.5, 4);
    CHECK_EQ(c8, 90);
    /* light from below the surface: s.m < 0, nothing */
    l->dir = v3(1, 1, 0);
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 2, 0), &c8);
    CHECK_EQ(c, 0);
}

/* Point light 2 above p, atten 1 0 1: 1 / (1 + 0 * 2 + 1 * 4) = 1/5; I_d = rho_d = 1,
 * s.m = 1 -> 0.2 = Q16 13107.2, 255 * 0.2 = 51.
 * atten 0 0 1 at 2: 1/4 -> 63.75 -> 64. atten 0 0 1 at 0.5: 1 / 0.25 = 4 (a factor
 * above 1), rho_d = 0.1: 0.4 -> 102. atten 1 0.5 0 at 2: 1/2 -> 0.5 (rho_d 1) -> 128. */
FX_TEST(shade_point_attenuation)
{
    fx_scene_t sc;
    fx_material_t m = material(0, 1, 0, 1);
    fx_light_t *l;
    int c8;
    q16_16_t c;
    scene_empty(&sc, v3(0, 5, 5));
    l = light_add(&sc, FX_LIGHT_POINT);
    l->pos = v3(0, 2, 0);
    l->diffuse = grey(1);
    l->kc = Q16_ONE;
    l->kq = Q16_ONE;
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_NEAR(c, 13107.2, 4);
    CHECK_EQ(c8, 51);

    l->kc = 0;
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_NEAR(c, 16384, 4);
    CHECK_EQ(c8, 64);

    l->pos = v3(10, 10.5, -3);
    m = material(0, 0.1, 0, 1);
    c = shade1(&sc, &m, v3(10, 10, -3), v3(0, 1, 0), &c8);
    CHECK_NEAR(c, 0.4 * 65536, 8);
    CHECK_EQ(c8, 102);

    l->pos = v3(0, 2, 0);
    l->kc = Q16_ONE;
    l->kl = Q16_HALF;
    l->kq = 0;
    m = material(0, 1, 0, 1);
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_NEAR(c, 32768, 4);
    CHECK_EQ(c8, 128);

    /* no attenuation (1 0 0): the distance does not matter */
    l->kl = 0;
    l->pos = v3(0, 90, 0);
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_NEAR(c, 65536, 2);
}

/* Spot at (0,2,0) pointing down (dir (0,-1,0)), I_d = 1, rho_d = 0.8, ambient 0.2:
 *  - p = (0,0,0), cutoff 30, E 2: on the axis, (-s).dir = 1, factor 1; s.m = 1
 *    -> 0.2 + 0.8 = 1.0 -> 255.
 *  - p = (1,0,0): s = (-1,2,0)/sqrt 5, (-s).dir = 2/sqrt 5 = 0.894427 (26.57 deg,
 *    inside 30): factor 0.894427^2 = 0.8, s.m = 0.894427
 *    -> 0.2 + 0.8 * 0.8 * 0.894427 = 0.772433 -> 196.97 -> 197.
 *  - p = (2,0,0): 45 deg, outside 30 -> ambient 0.2 -> 51.
 *  - the edge, p = (2,2,0) - (0,2,0) at 45 deg: with E = 0, cutoff 45.5 (just inside)
 *    -> 0.2 + 0.8 * cos 45 = 0.765685 -> 195.25 -> 195; cutoff 44.5 (just outside) -> 51.
 *    Exactly at the cutoff the comparison of (-s).dir with cos(cutoff) is decided by
 *    the last bit of fx_cos_deg; both sides are right there. */
#if FX_ENABLE_SPOT
FX_TEST(shade_spot_cone)
{
    fx_scene_t sc;
    fx_material_t m = material(1, 0.8, 0, 1);
    fx_light_t *l;
    int c8;
    scene_empty(&sc, v3(0, 5, 5));
    sc.ambient = grey(0.2);
    l = light_add(&sc, FX_LIGHT_SPOT);
    l->pos = v3(0, 2, 0);
    l->dir = v3(0, -3, 0);
    l->diffuse = grey(1);
    l->cutoff_deg = q16(30);
    l->exponent = q16(2);
    shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c8, 255);
    shade1(&sc, &m, v3(1, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c8, 197);
    shade1(&sc, &m, v3(2, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c8, 51);

    l->exponent = 0;
    l->cutoff_deg = q16(45.5);
    shade1(&sc, &m, v3(2, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c8, 195);
    l->cutoff_deg = q16(44.5);
    shade1(&sc, &m, v3(2, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c8, 51);
    /* cutoff 90 with E = 0 lights the half-space in front of the spot only */
    l->cutoff_deg = q16(90);
    l->pos = v3(0, 2, 0);
    l->dir = v3(1, 0, 0); /* pointing along +x: p = (2,0,0) in front, (-2,0,0) behind */
    shade1(&sc, &m, v3(2, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c8, 195);
    shade1(&sc, &m, v3(-2, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c8, 51);
}

/* Spot exponent: spot at (0,10,0) pointing down, cutoff 30, E = 50, I_d = rho_d = 1;
 * p = (1,0,0): (-s).dir = s.m = 10 / sqrt(101) = 0.995037, factor 0.995037^50 =
 * 0.779768, diffuse 0.779768 * 0.995037 = 0.775899 -> 197.85 -> 198. */
FX_TEST(shade_spot_exponent)
{
    fx_scene_t sc;
    fx_material_t m = material(0, 1, 0, 1);
    fx_light_t *l;
    int c8;
    q16_16_t c;
    scene_empty(&sc, v3(0, 5, 5));
    l = light_add(&sc, FX_LIGHT_SPOT);
    l->pos = v3(0, 10, 0);
    l->dir = v3(0, -1, 0);
    l->diffuse = grey(1);
    l->cutoff_deg = q16(30);
    l->exponent = q16(50);
    c = shade1(&sc, &m, v3(1, 0, 0), v3(0, 1, 0), &c8);
    CHECK_NEAR(c, 0.775899 * 65536, 4);
    CHECK_EQ(c8, 198);
}
#endif

/* A material without specular (rho_s = 0: has_specular 0) ignores the eye, even
 * an eye at p: I_d 1, rho_d 0.5 from straight above -> 0.5 -> 128. With specular
 * and the eye at p there is no view direction: no specular term either. */
#if FX_ENABLE_SPECULAR
FX_TEST(shade_no_specular_material)
{
    fx_scene_t sc;
    fx_material_t m = material(0, 0.5, 0, 10);
    fx_light_t *l;
    fx_shade_frame_t fr;
    fx_shade_mat_t sm;
    int c8;
    scene_empty(&sc, v3(0, 0, 0));
    l = light_add(&sc, FX_LIGHT_DIRECTIONAL);
    l->dir = v3(0, -1, 0);
    l->diffuse = grey(1);
    l->specular = grey(1);
    fx_shade_frame_init(&fr, &sc);
    fx_shade_material_init(&sm, &fr, &m);
    CHECK_EQ(sm.has_specular, 0);
    shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c8, 128);
    m = material(0, 0.5, 1, 10);
    fx_shade_material_init(&sm, &fr, &m);
    CHECK_EQ(sm.has_specular, 1);
    shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c8, 128);
}
#endif

#if FX_ENABLE_SPECULAR && FX_ENABLE_PHONG && FX_SHADE_SPAN
/* fx_shade_span_sum2's halfway difference d = m - h: its 32-bit branch
 * (the squares in Q30) takes every d_i in [-2^15, 2^15), the other branch
 * (Q14 differences, their last bit dropped) the rest, and the two differ in
 * the last bits of u, so the choice must be the same on every target
 * (FX_ARMV6M tests the magnitudes, the host the offsets; make test runs
 * this in both builds). Here d0 = -2^15 exactly and d1 odd, with
 * shininess 1 (where u's last bits reach the pixel): each pixel against
 * the Q30 branch's formula worked out here. */
FX_TEST(shade_span_halfway_boundary)
{
    fx_scene_t sc;
    fx_material_t m = material(0, 0, 1, 1);
    fx_light_t *l;
    fx_shade_frame_t fr;
    static fx_shade_mat_t sm;
    int cases = 0, specular = 0;
    scene_empty(&sc, v3(0, 0, 0));
    l = light_add(&sc, FX_LIGHT_DIRECTIONAL);
    l->dir = v3(0, -1, 0);
    l->diffuse = grey(0);
    l->specular = grey(1);
    fx_shade_frame_init(&fr, &sc);
    fx_shade_material_init(&sm, &fr, &m);
    fx_shade_material_span_init(&sm);
    for (int32_t m1 = 20001; m1 < 32768; m1 += 74)
        for (int32_t h1 = -3000; h1 < 3000; h1 += 82) {
            /* normal (0, m1, 0); sample: to the light (0, 1, 0), halfway
             * (1, h1, 0) in Q15, attenuation 1: d = (-2^15, m1 - h1, 0) */
            if (m1 - h1 >= 32768)
                continue; /* (d1 outside the branch: no specular either way) */
            const int32_t mv[3] = {0, m1, 0};
            const int32_t smp[FX_SHADE_SAMPLE_N] = {0, 32768, 0, 32768, h1, 0, 32768};
            int32_t s32[FX_SHADE_SAMPLE_N];
            uint32_t acc[3], want = (uint32_t)sm.ambient.r;
            unsigned lit;
            for (int i = 0; i < FX_SHADE_SAMPLE_N; i++)
                s32[i] = smp[i] * (1 << FX_SHADE_SAMPLE_FRAC32);
            fx_shade_span_sum2(&sm, 1, mv, NULL, s32, acc, &lit);
            const int32_t d1 = m1 - h1;
            const uint32_t u20 = ((uint32_t)32768 * 32768u + (uint32_t)(d1 * d1)) >> 11;
            if (u20 < sm.pow_umax20) {
                const uint32_t x = (u20 * sm.pow_m) >> 12, i = x >> 8;
                const int32_t t0 = sm.pow_tab[i], t1 = sm.pow_tab[i + 1];
                const int32_t v = (t1 - t0) * (int32_t)(x & 255u); /* / 256 rounded down */
                uint32_t ss = (uint32_t)(t0 + (v >= 0 ? v / 256 : -((255 - v) / 256)));
                ss = (32768u * ss) >> 15;
                want += ((uint32_t)sm.specular[0].r * ss) >> 15;
                specular++;
            }
            CHECK_MSG(acc[0] == want, "m1 %d h1 %d: %u, the Q30 formula %u", (int)m1, (int)h1, acc[0], want);
            cases++;
        }
    CHECK(cases > 10000);
    CHECK(specular > cases / 2);
}
#endif

/* Mirror configuration: normal (0,1,0), light from s = (-1,1,0)/sqrt 2 (dir (1,-1,0)),
 * eye along v = (1,1,0)/sqrt 2. Blinn: h = norm(s + v) = (0,1,0), h.m = 1. Phong:
 * r = 2 (s.m) m - s = 2 (0.70711)(0,1,0) - s = (1,1,0)/sqrt 2 = v, r.v = 1.
 * I_s = 1, rho_s = 0.5, rho_d = 0: 0.5 * 1^A = 0.5 -> 128 for every A, both models.
 * 10 deg off the mirror (v at 55 deg from the normal instead of 45), A = 8:
 *   Blinn h bisects s (-45 deg) and v (55 deg): 5 deg, h.m = cos 5 = 0.996195,
 *     0.5 * 0.996195^8 = 0.484980 -> 123.67 -> 124;
 *   Phong r.v = cos 10 = 0.984808, 0.5 * 0.984808^8 = 0.442366 -> 112.80 -> 113.
 * With FX_ENABLE_SPECULAR=0 the term is left out: 0 everywhere. */
FX_TEST(shade_specular_blinn_phong)
{
    fx_scene_t sc;
    fx_material_t m;
    fx_light_t *l;
    int c8;
    q16_16_t c;
    double a55 = 55.0 * PI / 180.0;
    static const double shin[] = { 1, 8, 100, 1024 };
    scene_empty(&sc, v3(5, 5, 0));
    l = light_add(&sc, FX_LIGHT_DIRECTIONAL);
    l->dir = v3(1, -1, 0);
    l->specular = grey(1);
    for (int model = 0; model < 2; model++) {
        sc.specular_model = model ? FX_SPECULAR_PHONG : FX_SPECULAR_BLINN;
        sc.camera.eye = v3(5, 5, 0);
        for (unsigned i = 0; i < sizeof shin / sizeof shin[0]; i++) {
            m = material(0, 0, 0.5, shin[i]);
            c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
            CHECK_NEAR(c, FX_ENABLE_SPECULAR ? 32768 : 0, 8);
            CHECK_EQ(c8, FX_ENABLE_SPECULAR ? 128 : 0);
        }
        sc.camera.eye = v3(5 * sin(a55), 5 * cos(a55), 0);
        m = material(0, 0, 0.5, 8);
        shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
        CHECK_EQ(c8, !FX_ENABLE_SPECULAR ? 0 : model ? 113 : 124);
    }
}


/* s.m <= 0 gives no specular even where h.m > 0 (Blinn) or r.v > 0 (Phong):
 * light from just below the horizon s = norm(1, -0.05, 0) (dir (-1, 0.05, 0)),
 * v = norm(-1, 0.5, 0): h = norm(s + v) has h.y > 0, r = 2 (s.m) m - s =
 * (-0.9988, -0.05, 0)... has r.v = 0.87 > 0. Both give ambient only: 0.1 * 1 -> 26. */
FX_TEST(shade_no_specular_behind)
{
    fx_scene_t sc;
    fx_material_t m = material(1, 1, 1, 2);
    fx_light_t *l;
    int c8;
    q16_16_t c;
    scene_empty(&sc, v3(-4, 2, 0));
    sc.ambient = grey(0.1);
    l = light_add(&sc, FX_LIGHT_DIRECTIONAL);
    l->dir = v3(-1, 0.05, 0);
    l->diffuse = grey(1);
    l->specular = grey(1);
    for (int model = 0; model < 2; model++) {
        sc.specular_model = model ? FX_SPECULAR_PHONG : FX_SPECULAR_BLINN;
        c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
        CHECK_EQ(c, q16(0.1));
        CHECK_EQ(c8, 26);
    }
}

/* Clamping: diffuse 0.8 (I_d 1, rho_d 0.8, s.m 1) + specular 0.8 (mirror) = 1.6 -> 1.0
 * = 65536 exactly -> 255; also ambient 1 * 1 plus any light stays 65536. */
#if FX_ENABLE_SPECULAR
FX_TEST(shade_clamp)
{
    fx_scene_t sc;
    fx_material_t m = material(0, 0.8, 0.8, 50);
    fx_light_t *l;
    int c8;
    q16_16_t c;
    scene_empty(&sc, v3(0, 5, 0));
    l = light_add(&sc, FX_LIGHT_DIRECTIONAL);
    l->dir = v3(0, -1, 0);
    l->diffuse = grey(1);
    l->specular = grey(1);
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c, Q16_ONE);
    CHECK_EQ(c8, 255);
    sc.ambient = grey(1);
    m = material(1, 1, 1, 1);
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c, Q16_ONE);
    /* a huge attenuation factor (atten 0 0 1 at 0.01: 10000) saturates, no wrap */
    l = light_add(&sc, FX_LIGHT_POINT);
    l->pos = v3(0, 0.01, 0);
    l->diffuse = grey(1);
    l->kc = 0;
    l->kq = Q16_ONE;
    sc.ambient = grey(0);
    m = material(0, 0.01, 0, 1);
    sc.lights[0].diffuse = grey(0);
    sc.lights[0].specular = grey(0);
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_EQ(c, Q16_ONE);
}
#endif

#if FX_MAX_LIGHTS >= 8
/* Eight lights sum: eight directional lights from above, I_d 0.1 each, rho_d 1:
 * 8 * 0.1 = 0.8 -> 204. Eight lights 60 deg off the normal at azimuths k * 45 deg:
 * s.m = cos 60 = 0.5 each, 8 * 0.1 * 0.5 = 0.4 -> 102. */
FX_TEST(shade_eight_lights)
{
    fx_scene_t sc;
    fx_material_t m = material(0, 1, 0, 1);
    int c8;
    q16_16_t c;
    scene_empty(&sc, v3(0, 5, 5));
    for (int i = 0; i < 8; i++) {
        fx_light_t *l = light_add(&sc, FX_LIGHT_DIRECTIONAL);
        l->dir = v3(0, -1, 0);
        l->diffuse = grey(0.1);
    }
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_NEAR(c, 0.8 * 65536, 8);
    CHECK_EQ(c8, 204);
    for (int i = 0; i < 8; i++) {
        double az = i * PI / 4, el = 60 * PI / 180;
        sc.lights[i].dir = v3(-sin(el) * cos(az), -cos(el), -sin(el) * sin(az));
    }
    c = shade1(&sc, &m, v3(0, 0, 0), v3(0, 1, 0), &c8);
    CHECK_NEAR(c, 0.4 * 65536, 8);
    CHECK_EQ(c8, 102);
}
#endif

/* A zero normal gives the ambient term only: I_a rho_a = 0.5 * 0.6 = 0.3 (Q16 19661). */
FX_TEST(shade_zero_normal)
{
    fx_scene_t sc;
    fx_material_t m = material(0.6, 1, 1, 10);
    fx_light_t *l;
    fx_shade_frame_t fr;
    fx_shade_mat_t sm;
    fx_rgb_t c;
    scene_empty(&sc, v3(0, 5, 5));
    sc.ambient = grey(0.5);
    l = light_add(&sc, FX_LIGHT_POINT);
    l->pos = v3(0, 1, 0);
    l->diffuse = grey(1);
    l->specular = grey(1);
    fx_shade_frame_init(&fr, &sc);
    fx_shade_material_init(&sm, &fr, &m);
    c = fx_shade_point(&fr, &sm, v3(0, 0, 0), v3(0, 0, 0));
    CHECK_EQ(c.r, fx_mul(q16(0.5), q16(0.6)));
    CHECK_EQ(c.g, c.r);
    CHECK_EQ(c.b, c.r);
    /* the same point with a normal is lit */
    c = fx_shade_point(&fr, &sm, v3(0, 0, 0), v3(0, 1, 0));
    CHECK_EQ(c.r, Q16_ONE);
}

/* The power function against pow(): (1 - u)^a for u over every magnitude and a in
 * 0..1024 (and spot exponents beyond). Bound stated in src/shade.c: 1.2e-5. */
FX_TEST(shade_pow_accuracy)
{
    uint64_t s = 0x9E3779B97F4A7C15ull;
    double worst = 0;
    for (long it = 0; it < 300000; it++) {
        uint32_t u;
        int32_t a;
        double ref, got, e, A;
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        u = (uint32_t)(s >> 32) >> (s % 32);
        A = it % 4 == 0 ? (double)(s >> 40) / (1 << 24) * 2 : exp(log(1024.0) * (double)((s >> 8) & 0xFFFFF) / 0x100000);
        if (it % 97 == 0)
            A = 1024 + (double)(s & 0xFFF);
        a = q16(A);
        if (u == 0xFFFFFFFFu)
            continue;
        ref = pow(1.0 - u / 4294967296.0, a / 65536.0);
        got = fx_shade_pow1m(u, a) / 1073741824.0;
        e = fabs(got - ref);
        if (a <= Q16_INT(1024) && e > worst)
            worst = e;
        if (a > Q16_INT(1024))
            CHECK_MSG(e < 1e-4, "u %u a %g: %.9g vs %.9g", u, a / 65536.0, got, ref);
    }
    printf("shade_pow_accuracy: max |error| %.3g (%.2f Q16 LSB)\n", worst, worst * 65536);
    CHECK(worst < 1.2e-5);
    CHECK_EQ(fx_shade_pow1m(0, q16(1024)), 1 << 30);
    CHECK_EQ(fx_shade_pow1m(0xFFFFFFFFu, q16(2)), 0);
    CHECK_EQ(fx_shade_pow1m(0x80000000u, 0), 1 << 30);
    CHECK_NEAR(fx_shade_pow1m(0x80000000u, Q16_ONE), 1 << 29, 1.2e-5 * (1 << 30));
}

/* ------------------------------------------------------------------------ */
/* Double-precision reference on the same fixed-point inputs.               */

typedef struct dv {
    double x, y, z;
} dv_t;

static dv_t dvq(fx_vec3_t v)
{
    dv_t r = { v.x / 65536.0, v.y / 65536.0, v.z / 65536.0 };
    return r;
}
static dv_t dsub(dv_t a, dv_t b)
{
    dv_t r = { a.x - b.x, a.y - b.y, a.z - b.z };
    return r;
}
static dv_t dadd(dv_t a, dv_t b)
{
    dv_t r = { a.x + b.x, a.y + b.y, a.z + b.z };
    return r;
}
static dv_t dscale(dv_t a, double s)
{
    dv_t r = { a.x * s, a.y * s, a.z * s };
    return r;
}
static double ddot(dv_t a, dv_t b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
static double dlen(dv_t a)
{
    return sqrt(ddot(a, a));
}
static dv_t dnorm(dv_t a)
{
    return dscale(a, 1.0 / dlen(a));
}

static void ref_shade(const fx_scene_t *sc, const fx_material_t *mt, fx_vec3_t pq, fx_vec3_t nq,
                      double out[3])
{
    const q16_16_t *ka = &mt->ambient.r, *kd = &mt->diffuse.r, *ks = &mt->specular.r;
    const q16_16_t *ia = &sc->ambient.r;
    dv_t p = dvq(pq), m = dnorm(dvq(nq)), v = dnorm(dsub(dvq(sc->camera.eye), p));
    double A = mt->shininess / 65536.0;
    for (int c = 0; c < 3; c++)
        out[c] = ia[c] / 65536.0 * ka[c] / 65536.0;
    for (int i = 0; i < sc->nlights; i++) {
        const fx_light_t *l = &sc->lights[i];
        const q16_16_t *id = &l->diffuse.r, *is = &l->specular.r;
        dv_t s;
        double sm, f = 1, spec;
        if (l->type == FX_LIGHT_DIRECTIONAL) {
            s = dnorm(dscale(dvq(l->dir), -1));
        } else {
            dv_t L = dsub(dvq(l->pos), p);
            double d = dlen(L);
            s = dscale(L, 1 / d);
            f = 1 / (l->kc / 65536.0 + l->kl / 65536.0 * d + l->kq / 65536.0 * d * d);
            if (l->type == FX_LIGHT_SPOT) {
                double x = -ddot(s, dnorm(dvq(l->dir)));
                double cc = cos(l->cutoff_deg / 65536.0 * PI / 180);
                f *= x >= cc ? pow(x > 0 ? x : 0, l->exponent / 65536.0) : 0;
            }
        }
        sm = ddot(s, m);
        if (sm <= 0)
            continue;
        if (sc->specular_model == FX_SPECULAR_PHONG) {
            dv_t r = dsub(dscale(m, 2 * sm), s);
            double rv = ddot(r, v);
            spec = rv > 0 ? pow(rv, A) : 0;
        } else {
            double hm = ddot(dnorm(dadd(s, v)), m);
            spec = hm > 0 ? pow(hm, A) : 0;
        }
        if (!FX_ENABLE_SPECULAR)
            spec = 0;
        for (int c = 0; c < 3; c++)
            out[c] += f * (id[c] / 65536.0 * kd[c] / 65536.0 * sm +
                           is[c] / 65536.0 * ks[c] / 65536.0 * spec);
    }
    for (int c = 0; c < 3; c++)
        out[c] = out[c] < 0 ? 0 : out[c] > 1 ? 1 : out[c];
}

/* splitmix64; each test sets its fixed seed */
static uint64_t rng_state = 1;
static double urand(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0;
}
static double urange(double a, double b)
{
    return a + (b - a) * urand();
}
static double logrange(double a, double b)
{
    return exp(urange(log(a), log(b)));
}
static dv_t rand_dir(void)
{
    double z = urange(-1, 1), t = urange(0, 2 * PI), r = sqrt(1 - z * z);
    dv_t d = { r * cos(t), r * sin(t), z };
    return d;
}
/* a unit vector at a random angle of about `spread` radians from d */
static dv_t perturb(dv_t d, double spread)
{
    dv_t e = rand_dir();
    dv_t t = dsub(e, dscale(d, ddot(e, d)));
    double ang = fabs(spread * (urand() + urand() + urand() - 1.5) * 1.4);
    if (dlen(t) < 1e-9)
        return d;
    t = dnorm(t);
    return dadd(dscale(d, cos(ang)), dscale(t, sin(ang)));
}
static fx_vec3_t q3(dv_t v)
{
    return v3(v.x, v.y, v.z);
}
static fx_rgb_t rand_rgb(double scale)
{
    fx_rgb_t c;
    c.r = q16(urand() * scale);
    c.g = q16(urand() * scale);
    c.b = q16(urand() * scale);
    return c;
}

/* Ranges of a random configuration. */
typedef struct rand_ranges {
    double pos;             /* p in +-pos */
    double dmin, dmax;      /* light and eye distances from p (log-uniform) */
    double nmin, nmax;      /* normal lengths (log-uniform) */
} rand_ranges_t;

/* One random configuration: nl lights of all three types, both specular models,
 * spots with cutoffs 1..90 and exponents 0..1024, attenuation off or kc kl kq in
 * 0..1, intensities and reflectances 0..1 (scaled by 1/nl half of the time so that
 * not every channel clamps), shininess 1..1024. Half of the lights are aimed near
 * the mirror direction of the viewer (within ~2/sqrt(A)) so that the specular
 * peaks, where errors are amplified most, are well sampled. Returns 0 when the
 * normal quantised to zero or the eye is at p. */
static int rand_case(const rand_ranges_t *rr, fx_scene_t *sc, fx_material_t *mt, fx_vec3_t *pq,
                     fx_vec3_t *nq)
{
    dv_t p, nd, vd;
    int nl = 1 + (int)(urand() * FX_MAX_LIGHTS);
    double iscale = urand() < 0.5 ? 1.0 : 1.0 / nl;
    double shin = urand() < 0.2 ? floor(logrange(1, 1025)) : logrange(1, 1024);

    p.x = urange(-rr->pos, rr->pos);
    p.y = urange(-rr->pos, rr->pos);
    p.z = urange(-rr->pos, rr->pos);
    *pq = q3(p);
    p = dvq(*pq);
    nd = rand_dir();
    *nq = q3(dscale(nd, logrange(rr->nmin, rr->nmax)));
    if (!nq->x && !nq->y && !nq->z)
        return 0;
    nd = dnorm(dvq(*nq));
    scene_empty(sc, q3(dadd(p, dscale(perturb(nd, 1.2), logrange(rr->dmin, rr->dmax)))));
    if (dlen(dsub(dvq(sc->camera.eye), p)) < 0.01)
        return 0;
    vd = dnorm(dsub(dvq(sc->camera.eye), p));
    sc->specular_model = urand() < 0.5 ? FX_SPECULAR_BLINN : FX_SPECULAR_PHONG;
    sc->ambient = rand_rgb(0.3);
    memset(mt, 0, sizeof *mt);
    mt->ambient = rand_rgb(1);
    mt->diffuse = rand_rgb(1);
    mt->specular = rand_rgb(1);
    mt->shininess = q16(shin);
    for (int i = 0; i < nl; i++) {
        double t = urand(), dist = logrange(rr->dmin, rr->dmax);
        fx_light_t *l = light_add(sc, t < 0.34 ? FX_LIGHT_DIRECTIONAL
                                      : t < 0.67 || !FX_ENABLE_SPOT ? FX_LIGHT_POINT : FX_LIGHT_SPOT);
        dv_t s;
        if (urand() < 0.5) {
            dv_t mir = dsub(dscale(nd, 2 * ddot(vd, nd)), vd);
            s = perturb(mir, 2.0 / sqrt(shin));
        } else {
            s = rand_dir();
        }
        l->diffuse = rand_rgb(iscale);
        l->specular = rand_rgb(iscale);
        if (l->type == FX_LIGHT_DIRECTIONAL) {
            l->dir = q3(dscale(s, -logrange(0.1, 10)));
            continue;
        }
        l->pos = q3(dadd(p, dscale(s, dist)));
        if (l->type == FX_LIGHT_SPOT) {
            double cut = urange(1, 90), ex = urand();
            l->cutoff_deg = q16(cut);
            l->exponent = q16(ex < 0.2 ? 0 : ex < 0.4 ? urange(0, 2)
                                  : ex < 0.8 ? urange(0, 128) : logrange(1, 1024));
            l->dir = q3(dscale(perturb(dscale(s, -1), 1.3 * cut * PI / 180), logrange(0.5, 5)));
        }
        if (urand() < 0.6) {
            double k = urand();
            l->kc = k < 0.25 ? 0 : k < 0.5 ? Q16_ONE : q16(urand());
            l->kl = urand() < 0.5 ? 0 : q16(urand());
            l->kq = urand() < 0.3 ? 0 : q16(urand());
            if (!l->kc && !l->kl && !l->kq)
                l->kq = Q16_ONE;
        }
    }
    return 1;
}

typedef struct rand_stats {
    long cases, within1, hist[4], worst_sample;
    int maxd;
    double maxcont;
} rand_stats_t;

/* Runs n random configurations, compares every channel with the double
 * reference (one case per channel). */
static void rand_compare(const rand_ranges_t *rr, long n, rand_stats_t *st)
{
    memset(st, 0, sizeof *st);
    for (long it = 0; it < n; it++) {
        fx_scene_t sc;
        fx_material_t mt;
        fx_shade_frame_t fr;
        fx_shade_mat_t sm;
        fx_vec3_t pq, nq;
        fx_rgb_t got;
        double ref[3];
        if (!rand_case(rr, &sc, &mt, &pq, &nq))
            continue;
        fx_shade_frame_init(&fr, &sc);
        fx_shade_material_init(&sm, &fr, &mt);
        got = fx_shade_point(&fr, &sm, pq, nq);
        ref_shade(&sc, &mt, pq, nq, ref);
        for (int c = 0; c < 3; c++) {
            q16_16_t g = c == 0 ? got.r : c == 1 ? got.g : got.b;
            int r8 = (int)floor(255 * ref[c] + 0.5), g8 = fx_channel8(g);
            int d = abs(g8 - r8);
            double cont = fabs(255.0 * g / 65536.0 - 255 * ref[c]);
            st->cases++;
            st->within1 += d <= 1;
            st->hist[d < 3 ? d : 3]++;
            if (d > st->maxd)
                st->maxd = d;
            if (cont > st->maxcont) {
                st->maxcont = cont;
                st->worst_sample = it;
            }
            CHECK_MSG(g >= 0 && g <= Q16_ONE, "channel %d out of range", g);
            if (d > 2)
                CHECK_MSG(d <= 2, "sample %ld channel %d: %d vs %d (ref %.6f)", it, c, g8, r8,
                          ref[c]);
        }
    }
}

static void rand_report(const char *name, const rand_stats_t *st)
{
    printf("%s: %ld cases, within 1 LSB %.4f%% (equal %.2f%%; off by 1: %ld, 2: %ld, >2: %ld), "
           "max %d LSB; max |255 c - 255 c_ref| %.4f LSB (sample %ld)\n",
           name, st->cases, 100.0 * (double)st->within1 / (double)st->cases,
           100.0 * (double)st->hist[0] / (double)st->cases, st->hist[1], st->hist[2], st->hist[3],
           st->maxd, st->maxcont, st->worst_sample);
}

/* The accuracy contract of fx_shade_point: scene-like random configurations
 * (p in +-100, lights and eye at 0.1..100 from p, normals of length 0.01..100),
 * 120000 samples = 360000 channel cases; round(255 c) within 1 LSB of the double
 * evaluation in >= 99.9% of cases and never off by more than 2. */
FX_TEST(shade_random_vs_double)
{
    rand_ranges_t rr = { 100, 0.1, 100, 0.01, 100 };
    rand_stats_t st;
    rng_state = 20240611;
    rand_compare(&rr, 120000, &st);
    rand_report("shade_random_vs_double", &st);
    CHECK(st.cases >= 300000);
    CHECK(st.maxd <= 2);
    CHECK((double)st.within1 >= 0.999 * (double)st.cases);
    /* what the error budget of src/shade.c promises: well below 1 LSB */
    CHECK(st.maxcont < 0.5);
}

/* Far outside scene ranges: coordinates up to +-30000 (differences overflow
 * int32 and are halved), distances 0.02..2000, normals 1e-4..3e4. Same bounds. */
FX_TEST(shade_random_large_coordinates)
{
    rand_ranges_t rr = { 30000, 0.02, 2000, 1e-4, 3e4 };
    rand_stats_t st;
    rng_state = 99;
    rand_compare(&rr, 20000, &st);
    rand_report("shade_random_large_coordinates", &st);
    CHECK(st.cases >= 50000);
    CHECK(st.maxd <= 2);
    CHECK((double)st.within1 >= 0.999 * (double)st.cases);
}

/* fx_shade_lights_reaching: a spot at the origin pointing down -y, cutoff
 * 30 degrees. The mask drops the spot (light 1; light 0 is a directional
 * light, always kept) exactly when the ball lies outside the cone. */
static unsigned reach(const fx_shade_frame_t *fr, double x, double y, double z, double r)
{
    int64_t c[3] = {q16(x), q16(y), q16(z)};
    return fx_shade_lights_reaching(fr, c, q16(r));
}

FX_TEST(shade_lights_reaching_cases)
{
    fx_scene_t sc;
    fx_shade_frame_t fr;
    fx_light_t *l;
    scene_empty(&sc, v3(0, 5, 5));
    l = light_add(&sc, FX_LIGHT_DIRECTIONAL);
    l->dir = v3(0, -1, 0);
    l->diffuse = grey(1);
    l = light_add(&sc, FX_LIGHT_SPOT);
    l->pos = v3(0, 0, 0);
    l->dir = v3(0, -1, 0);
    l->diffuse = grey(1);
    l->cutoff_deg = q16(30);
    fx_shade_frame_init(&fr, &sc);
    if (!FX_ENABLE_SPOT) {
        CHECK_EQ(reach(&fr, 10, 0, 0, 1), FX_SHADE_ALL_LIGHTS);
        return;
    }
    CHECK_EQ(reach(&fr, 0, -5, 0, 1), FX_SHADE_ALL_LIGHTS);           /* on the axis */
    CHECK_EQ(reach(&fr, 10, -1, 0, 1), FX_SHADE_ALL_LIGHTS & ~2u);    /* far to the side */
    CHECK_EQ(reach(&fr, 0, 5, 0, 1), FX_SHADE_ALL_LIGHTS & ~2u);      /* behind the light */
    CHECK_EQ(reach(&fr, 0, 5, 0, 6), FX_SHADE_ALL_LIGHTS);            /* ... but the ball holds it */
    /* the cone's edge at depth 10 is 10 tan 30 = 5.7735 from the axis: a
     * ball of radius 1 about a point 6.7735 + d out misses it by d cos 30 */
    CHECK_EQ(reach(&fr, 6.7735 + 0.5, -10, 0, 1), FX_SHADE_ALL_LIGHTS & ~2u);
    CHECK_EQ(reach(&fr, 6.7735 - 0.5, -10, 0, 1), FX_SHADE_ALL_LIGHTS);
    CHECK_EQ(reach(&fr, 6.7735, -10, 0, 1), FX_SHADE_ALL_LIGHTS);     /* within the margin */
    /* kept: attenuation that can pass 1 (kc < 1), a cone of 90 degrees */
    sc.lights[1].kc = q16(0.5);
    fx_shade_frame_init(&fr, &sc);
    CHECK_EQ(reach(&fr, 10, -1, 0, 1), FX_SHADE_ALL_LIGHTS);
    sc.lights[1].kc = Q16_ONE;
    sc.lights[1].cutoff_deg = q16(90);
    fx_shade_frame_init(&fr, &sc);
    CHECK_EQ(reach(&fr, 0, 5, 0, 1), FX_SHADE_ALL_LIGHTS);
}

/* Whenever the mask drops a spot light for a ball, fx_shade_point gives
 * every point of the ball the same colour without the light as with it
 * (exactly: the light contributes nothing there), for random spots, balls,
 * points (the ball's points nearest the cone's axis among them) and
 * normals; and some balls are dropped at all. */
FX_TEST(shade_lights_reaching_exact)
{
    uint32_t seed = 12345;
    int dropped = 0, points = 0;
    if (!FX_ENABLE_SPOT) { /* compiled out: every light kept */
        int64_t c[3] = {0, 0, 0};
        fx_shade_frame_t fr;
        memset(&fr, 0, sizeof fr);
        CHECK_EQ(fx_shade_lights_reaching(&fr, c, 0), FX_SHADE_ALL_LIGHTS);
        return;
    }
    for (int it = 0; it < 400; it++) {
        fx_scene_t sc;
        fx_shade_frame_t fr;
        fx_shade_mat_t sm;
        fx_material_t m = material(0.1, 0.8, 0.6, 20);
        fx_light_t *l;
        double u[12];
        for (int k = 0; k < 12; k++) {
            seed = seed * 1664525u + 1013904223u;
            u[k] = (seed >> 8) / 16777216.0;
        }
        scene_empty(&sc, v3(0, 3, 12));
        l = light_add(&sc, FX_LIGHT_SPOT);
        l->pos = v3(8 * u[0] - 4, 8 * u[1] - 4, 8 * u[2] - 4);
        l->dir = v3(2 * u[3] - 1, 2 * u[4] - 1 - 0.01, 2 * u[5] - 1);
        l->diffuse = grey(1);
        l->specular = grey(1);
        l->cutoff_deg = q16(5 + 80 * u[6]);
        l->exponent = q16(4 * u[7]);
        fx_shade_frame_init(&fr, &sc);
        fx_shade_material_init(&sm, &fr, &m);
        double cx = 16 * u[8] - 8, cy = 16 * u[9] - 8, cz = 16 * u[10] - 8, r = 0.1 + 3 * u[11];
        int64_t c[3] = {q16(cx), q16(cy), q16(cz)};
        if (fx_shade_lights_reaching(&fr, c, q16(r)) & 1u)
            continue;
        dropped++;
        for (int k = 0; k < 60; k++) {
            double d[3], n[3], len = 0, nl = 0;
            for (int j = 0; j < 3; j++) {
                seed = seed * 1664525u + 1013904223u;
                d[j] = (seed >> 8) / 8388608.0 - 1;
                seed = seed * 1664525u + 1013904223u;
                n[j] = (seed >> 8) / 8388608.0 - 1;
                len += d[j] * d[j];
                nl += n[j] * n[j];
            }
            len = sqrt(len);
            if (len < 1e-3 || nl < 1e-3)
                continue;
            /* on the sphere's surface (k even) or inside it; the first
             * point is the ball's nearest to the cone (toward the nearest
             * point of its surface, or of its apex) */
            double f = (k % 2 ? 0.5 : 1.0) * r / len;
            if (k == 0) {
                double ax[3] = {2 * u[3] - 1, 2 * u[4] - 1 - 0.01, 2 * u[5] - 1}, al = 0, t = 0, qv[3], ql = 0;
                double w[3] = {cx - (8 * u[0] - 4), cy - (8 * u[1] - 4), cz - (8 * u[2] - 4)};
                double th = (5 + 80 * u[6]) * PI / 180, near[3];
                for (int j = 0; j < 3; j++)
                    al += ax[j] * ax[j];
                for (int j = 0; j < 3; j++) {
                    ax[j] /= sqrt(al);
                    t += w[j] * ax[j];
                }
                for (int j = 0; j < 3; j++) {
                    qv[j] = w[j] - t * ax[j];
                    ql += qv[j] * qv[j];
                }
                ql = sqrt(ql);
                double sn = ql * sin(th) + t * cos(th); /* along the cone's side */
                for (int j = 0; j < 3; j++)
                    near[j] = sn > 0 && ql > 0 ? sn * (cos(th) * ax[j] + sin(th) * qv[j] / ql) : 0;
                double g[3] = {near[0] - w[0], near[1] - w[1], near[2] - w[2]};
                double gl = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
                if (gl > 1e-9)
                    for (int j = 0; j < 3; j++)
                        d[j] = g[j], f = 0.999 * r / gl;
            }
            fx_vec3_t p = v3(cx + d[0] * f, cy + d[1] * f, cz + d[2] * f), nv = v3(n[0], n[1], n[2]);
            fx_rgb_t a = fx_shade_point(&fr, &sm, p, nv), b = fx_shade_point_in(&fr, &sm, p, nv, NULL, 0);
            points++;
            CHECK_MSG(a.r == b.r && a.g == b.g && a.b == b.b, "case %d point %d: the dropped spot lights it",
                      it, k);
        }
    }
    CHECK_MSG(dropped >= 40, "only %d of 400 random balls dropped", dropped);
    CHECK(points > 1000);
}
