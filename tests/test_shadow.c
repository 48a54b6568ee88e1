/*
 * Shadow maps (src/shadow.c) on hand-built scenes: shadows where the
 * projection puts them (hand-computed), edges within one texel, no acne at
 * grazing light, PCF only near edges, the fallback frustum, bad arguments,
 * agreement with an exact ray cast (double) on a sphere's shadow, and the
 * Cortex-M0 arithmetic (src/shadow.c compiled again at the end of this
 * file with FX_SHADOW_MUL_HALVES=1) bit-identical to the host's.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fixel/shadow.h"
#include "harness.h"
#include "testutil.h"

#define PI 3.14159265358979323846
#define ONE 65536

/* ------------------------------------------------------------------ */
/* Scene pieces                                                        */

/* UV sphere, radius 1, centred at the origin: 24 segments x 16 rings =
 * 720 triangles (like scenes/peer/sphere.obj), outward normals. */
#define SEG 24
#define RING 16
#define SPH_V ((RING - 1) * SEG + 2)
#define SPH_T (2 * SEG * (RING - 1))
typedef struct sphere_mesh {
    fx_vec3_t pos[SPH_V], normal[SPH_V];
    uint16_t tris[3 * SPH_T];
    fx_mesh_t mesh;
} sphere_mesh_t;

static void make_sphere(sphere_mesh_t *m)
{
    int nv = 0, nt = 0;
    m->pos[nv] = tu_vec(0, 1, 0), m->normal[nv++] = tu_vec(0, 1, 0);
    for (int r = 1; r < RING; r++) {
        double th = PI * r / RING;
        for (int s = 0; s < SEG; s++) {
            double ph = 2 * PI * s / SEG;
            double x = sin(th) * cos(ph), y = cos(th), z = -sin(th) * sin(ph);
            m->pos[nv] = tu_vec(x, y, z);
            m->normal[nv++] = tu_vec(x, y, z);
        }
    }
    m->pos[nv] = tu_vec(0, -1, 0), m->normal[nv++] = tu_vec(0, -1, 0);
    for (int s = 0; s < SEG; s++) {
        int a = 1 + s, b = 1 + (s + 1) % SEG;
        m->tris[3 * nt] = 0, m->tris[3 * nt + 1] = (uint16_t)a, m->tris[3 * nt + 2] = (uint16_t)b, nt++;
    }
    for (int r = 0; r + 1 < RING - 1; r++)
        for (int s = 0; s < SEG; s++) {
            int a = 1 + r * SEG + s, b = 1 + r * SEG + (s + 1) % SEG;
            int c = a + SEG, d = b + SEG;
            m->tris[3 * nt] = (uint16_t)a, m->tris[3 * nt + 1] = (uint16_t)c, m->tris[3 * nt + 2] = (uint16_t)d, nt++;
            m->tris[3 * nt] = (uint16_t)a, m->tris[3 * nt + 1] = (uint16_t)d, m->tris[3 * nt + 2] = (uint16_t)b, nt++;
        }
    for (int s = 0; s < SEG; s++) {
        int a = 1 + (RING - 2) * SEG + s, b = 1 + (RING - 2) * SEG + (s + 1) % SEG;
        m->tris[3 * nt] = (uint16_t)a, m->tris[3 * nt + 1] = (uint16_t)(nv - 1), m->tris[3 * nt + 2] = (uint16_t)b, nt++;
    }
    memset(&m->mesh, 0, sizeof m->mesh);
    strcpy(m->mesh.name, "sphere");
    m->mesh.nverts = (uint32_t)nv;
    m->mesh.ntris = (uint32_t)nt;
    m->mesh.pos = m->pos;
    m->mesh.normal = m->normal;
    m->mesh.tris = m->tris;
}

/* Mesh 0: ground quad (half size 10), 1: small quad (half size given),
 * 2: sphere. Objects are added with add_obj. */
typedef struct world {
    fx_scene_t s;
    tu_quad_mesh_t ground, small;
    fx_mesh_t meshes[3];
    fx_material_t mat;
    fx_object_t objs[6];
} world_t;

static world_t W;
static sphere_mesh_t SPH;
static uint16_t TEX[512 * 512];

enum { M_GROUND = 0, M_SMALL = 1, M_SPHERE = 2 };

static void world_init(double small_half)
{
    static int sphere_made;
    if (!sphere_made) {
        make_sphere(&SPH);
        sphere_made = 1;
    }
    memset(&W, 0, sizeof W);
    tu_scene(&W.s, 32, 32, 5.0);
    tu_quad(&W.ground, 10.0);
    tu_quad(&W.small, small_half);
    W.meshes[M_GROUND] = W.ground.mesh;
    W.meshes[M_SMALL] = W.small.mesh;
    W.meshes[M_SPHERE] = SPH.mesh;
    strcpy(W.mat.name, "m");
    W.mat.diffuse = tu_rgb(1, 1, 1);
    W.mat.shininess = tu_q16(8);
    W.s.meshes = W.meshes, W.s.nmeshes = 3;
    W.s.materials = &W.mat, W.s.nmaterials = 1;
    W.s.objects = W.objs;
    W.s.shadow_mode = FX_SHADOWS_BUFFER;
}

/* A horizontal quad (the z = 0 quad rotated -90 about x: normal +y) at
 * height y, or the sphere at (x, y, z). */
static void add_obj(int mesh, double x, double y, double z, int cast, int flip)
{
    fx_object_t *o = &W.objs[W.s.nobjects++];
    memset(o, 0, sizeof *o);
    o->mesh = (uint16_t)mesh;
    o->shading = FX_SHADE_GOURAUD;
    o->scale = tu_vec(1, 1, 1);
    if (mesh != M_SPHERE)
        o->rotate_deg = tu_vec(flip ? 90 : -90, 0, 0);
    o->translate = tu_vec(x, y, z);
    o->cull_back = 1;
    o->cast = (uint8_t)cast;
}

static fx_light_t *set_light(fx_light_type_t type)
{
    fx_light_t *l = &W.s.lights[0];
    W.s.nlights = 1;
    memset(l, 0, sizeof *l);
    l->type = type;
    l->diffuse = tu_rgb(1, 1, 1);
    l->kc = ONE;
    l->cutoff_deg = tu_q16(45);
    l->shadow = 1;
    return l;
}

static fx_light_t *directional(double dx, double dy, double dz)
{
    fx_light_t *l = set_light(FX_LIGHT_DIRECTIONAL);
    l->dir = tu_vec(dx, dy, dz);
    return l;
}

static fx_light_t *point_light(double x, double y, double z)
{
    fx_light_t *l = set_light(FX_LIGHT_POINT);
    l->pos = tu_vec(x, y, z);
    return l;
}

static fx_light_t *spot_light(double x, double y, double z, double dx, double dy, double dz,
                              double cutoff)
{
    fx_light_t *l = set_light(FX_LIGHT_SPOT);
    l->pos = tu_vec(x, y, z);
    l->dir = tu_vec(dx, dy, dz);
    l->cutoff_deg = tu_q16(cutoff);
    return l;
}

static fx_shadow_map_t SM;

static int build(int n)
{
    return fx_shadow_build(&SM, &W.s, 0, TEX, n);
}

static const fx_vec3_t UP = {0, ONE, 0};

typedef struct dv { double x, y, z; } dv_t;

/* fraction lit of a ground point (normal up) */
static double lit_at(double x, double z, int pcf)
{
    return fx_shadow_lit(&SM, tu_vec(x, 0, z), UP, pcf) / 65536.0;
}

/* World size of a texel along the map's axes (both lateral axes, larger). */
static double texel_world(void)
{
    double sx = (double)(SM.a1[0] - SM.a0[0]) / SM.size, sy = (double)(SM.a1[1] - SM.a0[1]) / SM.size;
    double s = sx > sy ? sx : sy;
    return SM.ortho ? s / 65536.0 : s / 1073741824.0; /* perspective: tangent units */
}

/* World tolerance of one texel of a perspective map at ground point
 * (x, 0, z): a tangent step moves a ground point by up to dist^2 / height. */
static double persp_tol(double x, double z)
{
    dv_t l;
    double d2;
    l.x = W.s.lights[0].pos.x / 65536.0, l.y = W.s.lights[0].pos.y / 65536.0;
    l.z = W.s.lights[0].pos.z / 65536.0;
    d2 = (l.x - x) * (l.x - x) + l.y * l.y + (l.z - z) * (l.z - z);
    return texel_world() * d2 / l.y;
}

/* First x in [x0, x1] (step h) along z where the lit state differs from
 * that at x0; NAN if none. */
static double find_edge(double x0, double x1, double z, double h)
{
    int s0 = lit_at(x0, z, 0) > 0.5;
    for (double x = x0; x0 < x1 ? x <= x1 : x >= x1; x += x0 < x1 ? h : -h)
        if ((lit_at(x, z, 0) > 0.5) != s0)
            return x;
    return (double)NAN; /* NAN is a float */
}

/* ------------------------------------------------------------------ */
/* Exact reference: ray cast in double                                  */

static dv_t dvec(double x, double y, double z) { dv_t v = {x, y, z}; return v; }
static dv_t dsub(dv_t a, dv_t b) { return dvec(a.x - b.x, a.y - b.y, a.z - b.z); }
static dv_t dcross(dv_t a, dv_t b)
{
    return dvec(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static double ddot(dv_t a, dv_t b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static dv_t q2d(fx_vec3_t v) { return dvec(v.x / 65536.0, v.y / 65536.0, v.z / 65536.0); }

/* Does the ray o + t d, 0 < t < tmax, hit triangle (a, b, c)? Moller-Trumbore. */
static int ray_tri(dv_t o, dv_t d, double tmax, dv_t a, dv_t b, dv_t c)
{
    dv_t e1 = dsub(b, a), e2 = dsub(c, a), pv = dcross(d, e2), tv, qv;
    double det = ddot(e1, pv), inv, u, v, t;
    if (fabs(det) < 1e-12)
        return 0;
    inv = 1.0 / det;
    tv = dsub(o, a);
    u = ddot(tv, pv) * inv;
    if (u < 0 || u > 1)
        return 0;
    qv = dcross(tv, e1);
    v = ddot(d, qv) * inv;
    if (v < 0 || u + v > 1)
        return 0;
    t = ddot(e2, qv) * inv;
    return t > 1e-9 && t < tmax;
}

/* In shadow by the exact definition: a caster triangle between p and the
 * light. Objects here are translated only (no rotation or scale) or the
 * quads (rotated -90 about x: (x, y, 0) -> (x, 0, -y)). */
static int ray_shadowed(dv_t p)
{
    const fx_light_t *l = &W.s.lights[0];
    dv_t d;
    double tmax;
    if (l->type == FX_LIGHT_DIRECTIONAL) {
        d = dvec(-l->dir.x / 65536.0, -l->dir.y / 65536.0, -l->dir.z / 65536.0);
        tmax = 1e30;
    } else {
        d = dsub(q2d(l->pos), p);
        tmax = 1.0;
    }
    for (int o = 0; o < W.s.nobjects; o++) {
        const fx_object_t *ob = &W.objs[o];
        const fx_mesh_t *m = &W.meshes[ob->mesh];
        dv_t t = q2d(ob->translate);
        if (!ob->cast)
            continue;
        for (uint32_t i = 0; i < m->ntris; i++) {
            dv_t v[3];
            for (int k = 0; k < 3; k++) {
                dv_t q = q2d(m->pos[m->tris[3 * i + k]]);
                if (ob->mesh != M_SPHERE)
                    q = dvec(q.x, q.z, -q.y);
                v[k] = dvec(q.x + t.x, q.y + t.y, q.z + t.z);
            }
            if (ray_tri(p, d, tmax, v[0], v[1], v[2]))
                return 1;
        }
    }
    return 0;
}

static uint32_t rng_state = 12345;
static double rnd(void)
{
    rng_state = rng_state * 1664525u + 1013904223u;
    return (rng_state >> 8) / 16777216.0;
}

/* Random ground points and their ray-cast answers, for `agreement`. */
#define NPTS 20000
static double PX[NPTS], PZ[NPTS];
static uint8_t REF[NPTS];

static int reference_points(double x0, double x1, double z0, double z1)
{
    int sh = 0;
    rng_state = 12345;
    for (int i = 0; i < NPTS; i++) {
        PX[i] = x0 + (x1 - x0) * rnd(), PZ[i] = z0 + (z1 - z0) * rnd();
        REF[i] = (uint8_t)ray_shadowed(q2d(tu_vec(PX[i], 0, PZ[i])));
        sh += REF[i];
    }
    return sh;
}

/* Fraction of the points where fx_shadow_lit (<= 1/2: shadowed) agrees. */
static double agreement(int pcf)
{
    int agree = 0;
    for (int i = 0; i < NPTS; i++)
        agree += (fx_shadow_lit(&SM, tu_vec(PX[i], 0, PZ[i]), UP, pcf) <= 32768) == REF[i];
    return (double)agree / NPTS;
}

/* ------------------------------------------------------------------ */
/* Arguments                                                           */

FX_TEST(shadow_texel_bytes)
{
    CHECK_EQ(fx_shadow_texel_bytes(64), 8192);
    CHECK_EQ(fx_shadow_texel_bytes(8), 128);
    CHECK_EQ(fx_shadow_texel_bytes(512), 524288);
    CHECK_EQ(fx_shadow_texel_bytes(7), 0);
    CHECK_EQ(fx_shadow_texel_bytes(513), 0);
    CHECK_EQ(fx_shadow_texel_bytes(-64), 0);
}

FX_TEST(shadow_build_rejects_bad_arguments)
{
    world_init(1);
    add_obj(M_GROUND, 0, 0, 0, 1, 0);
    add_obj(M_SMALL, 0, 2, 0, 1, 0);
    directional(0, -1, 0);
    CHECK_EQ(build(64), 0);
    CHECK_EQ(build(7), -EINVAL);
    CHECK_EQ(SM.size, 0); /* an empty map after an error: everything lit */
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, 0), UP, 0), ONE);
    CHECK_EQ(build(513), -EINVAL);
    CHECK_EQ(build(0), -EINVAL);
    CHECK_EQ(build(8), 0);
    CHECK_EQ(build(512), 0);
    CHECK_EQ(fx_shadow_build(NULL, &W.s, 0, TEX, 64), -EINVAL);
    CHECK_EQ(fx_shadow_build(&SM, NULL, 0, TEX, 64), -EINVAL);
    CHECK_EQ(fx_shadow_build(&SM, &W.s, 0, NULL, 64), -EINVAL);
    CHECK_EQ(fx_shadow_build(&SM, &W.s, 1, TEX, 64), -EINVAL);
    CHECK_EQ(fx_shadow_build(&SM, &W.s, -1, TEX, 64), -EINVAL);
    W.s.lights[0].shadow = 0;
    CHECK_EQ(build(64), -EINVAL);
    W.s.lights[0].shadow = 1;
    W.s.width = 0; /* invalid scene */
    CHECK_EQ(build(64), -EINVAL);
    W.s.width = 32;
    CHECK_EQ(build(64), 0);
    /* the scene's shadow mode is the caller's business */
    W.s.shadow_mode = FX_SHADOWS_NONE;
    CHECK_EQ(build(64), 0);
}

FX_TEST(shadow_no_caster_returns_1_and_all_lit)
{
    world_init(1);
    add_obj(M_GROUND, 0, 0, 0, 0, 0);
    add_obj(M_SMALL, 0, 2, 0, 0, 0);
    directional(0, -1, 0);
    CHECK_EQ(build(64), 1);
    CHECK_EQ(SM.size, 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, 0), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, 0), UP, 1), ONE);
    point_light(0, 5, 0);
    CHECK_EQ(build(16), 1);
}

/* ------------------------------------------------------------------ */
/* Directional                                                         */

/* Light straight down; a 2 x 2 quad at height 2 over a 20 x 20 ground that
 * casts too (the map spans the ground: one texel = 20 / 62 world units at
 * N = 64, the fit pads a texel on each side). */
FX_TEST(shadow_directional_straight_down)
{
    world_init(1);
    add_obj(M_GROUND, 0, 0, 0, 1, 0);
    add_obj(M_SMALL, 0, 2, 0, 1, 0);
    directional(0, -1, 0);
    CHECK_EQ(build(64), 0);
    CHECK_EQ(SM.ortho, 1);
    CHECK_NEAR(texel_world(), 20.0 / 62, 0.01);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, 0), UP, 0), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0.6, 0, -0.6), UP, 0), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(5, 0, 0), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-3, 0, 7), UP, 0), ONE);
    /* the caster's own top face is lit (no acne), its underside faces away */
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0.3, 2, 0.2), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0.3, 2, 0.2), tu_vec(0, -1, 0), 0), 0);
    /* above everything, and outside the map: lit */
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 5, 0), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(30, 0, 0), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, -12), UP, 1), ONE);
    /* edges at x = +-1 and z = +-1 within one texel */
    {
        double tw = texel_world(), e;
        e = find_edge(0, 2, 0.3, 0.002);
        CHECK_MSG(fabs(e - 1) <= tw, "edge +x at %g (texel %g)", e, tw);
        e = find_edge(0, -2, -0.4, 0.002);
        CHECK_MSG(fabs(e + 1) <= tw, "edge -x at %g", e);
        for (double z = 0; z <= 2; z += 0.002)
            if (lit_at(0.2, z, 0) > 0.5) {
                CHECK_MSG(fabs(z - 1) <= tw, "edge +z at %g", z);
                break;
            }
    }
}

/* Ground receiving only: the map fits the 2 x 2 caster alone (texel 2/62),
 * so the edges are sharp. The covered texels are exactly those whose
 * centres lie inside the quad (fill rule), and the edge is within a texel. */
FX_TEST(shadow_directional_tight_fit_and_coverage)
{
    int covered = 0, expect = 0;
    world_init(1);
    add_obj(M_GROUND, 0, 0, 0, 0, 0);
    add_obj(M_SMALL, 0, 2, 0, 1, 0);
    directional(0, -1, 0);
    CHECK_EQ(build(64), 0);
    CHECK_NEAR(texel_world(), 2.0 / 62, 0.002);
    for (int i = 0; i < 64 * 64; i++)
        covered += TEX[i] != FX_SHADOW_EMPTY;
    /* texel centre (i + 1/2) / k + a0 in view x, y; |x|, |y| <= 1 is inside */
    for (int j = 0; j < 64; j++)
        for (int i = 0; i < 64; i++) {
            double x = ((double)SM.a0[0] + (i + 0.5) * (double)(SM.a1[0] - SM.a0[0]) / 64.0) / 65536.0;
            double y = ((double)SM.a1[1] - (j + 0.5) * (double)(SM.a1[1] - SM.a0[1]) / 64.0) / 65536.0;
            expect += fabs(x) < 1 && fabs(y) < 1;
        }
    CHECK_EQ(covered, expect);
    CHECK_EQ(covered, 62 * 62);
    for (double x = -0.9; x <= 0.9; x += 0.1)
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(x, 0, 0.5), UP, 0), 0);
    {
        double tw = texel_world(), e = find_edge(0, 1.2, 0.1, 0.0005);
        CHECK_MSG(fabs(e - 1) <= tw, "edge at %g, texel %g", e, tw);
    }
}

/* Tilted 30 degrees from vertical toward +x: the shadow of a caster at
 * height h moves by h tan(30) = 2 * 0.57735 = 1.1547 (x in [0.1547, 2.1547]). */
FX_TEST(shadow_directional_tilted_displacement)
{
    const double th = 30 * PI / 180, h = 2, off = h * tan(th);
    for (int cast_ground = 0; cast_ground < 2; cast_ground++) {
        world_init(1);
        add_obj(M_GROUND, 0, 0, 0, cast_ground, 0);
        add_obj(M_SMALL, 0, h, 0, 1, 0);
        directional(sin(th), -cos(th), 0);
        CHECK_EQ(build(64), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(off, 0, 0), UP, 0), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(off + 0.8, 0, 0.8), UP, 0), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-0.3, 0, 0), UP, 0), ONE); /* under the caster: lit */
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(off + 1.4, 0, 0), UP, 0), ONE);
        {
            /* along the light's tilt the ground texel is 1 / cos(30) larger */
            double tw = texel_world() / cos(th);
            double e1 = find_edge(off, off - 1.5, 0.2, 0.001), e2 = find_edge(off, off + 1.5, -0.2, 0.001);
            CHECK_MSG(fabs(e1 - (off - 1)) <= tw, "edge at %g, expected %g (texel %g)", e1, off - 1, tw);
            CHECK_MSG(fabs(e2 - (off + 1)) <= tw, "edge at %g, expected %g (texel %g)", e2, off + 1, tw);
        }
    }
    /* 45 degrees toward -z, caster at height 3: moved by 3 along -z */
    world_init(0.5);
    add_obj(M_GROUND, 0, 0, 0, 1, 0);
    add_obj(M_SMALL, 1, 3, 1, 1, 0);
    directional(0, -1, -1);
    CHECK_EQ(build(128), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(1, 0, -2), UP, 0), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(1, 0, 1), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(1, 0, -1.2), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(1, 0, -2.8), UP, 0), ONE);
}

/* ------------------------------------------------------------------ */
/* Spot and point                                                       */

/* Spot at height 6 straight down, 2 x 2 caster at height 2: shadow
 * half-width 1 * 6 / 4 = 1.5. Offset spot at (3, 6, 0) aimed at the origin:
 * the caster (x in [-1, 1], y = 2) shades x in [3 + (-1 - 3) 1.5, 3 + (1 - 3) 1.5]
 * = [-3, 0], z in [-1.5, 1.5]. */
FX_TEST(shadow_spot_projection)
{
    world_init(1);
    add_obj(M_GROUND, 0, 0, 0, 1, 0);
    add_obj(M_SMALL, 0, 2, 0, 1, 0);
    spot_light(0, 6, 0, 0, -1, 0, 45);
    CHECK_EQ(build(64), 0);
    CHECK_EQ(SM.ortho, 0);
    CHECK_EQ(SM.clipped, 1); /* the ground reaches outside the cone */
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, 0), UP, 0), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(1.3, 0, -1.3), UP, 0), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(1.7, 0, 0), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, -1.7), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0.5, 2, 0.5), UP, 0), ONE); /* the caster's top */
    {
        double tw = persp_tol(1.5, 0.3), e = find_edge(0, 2, 0.3, 0.001);
        CHECK_MSG(fabs(e - 1.5) <= tw, "edge at %g (texel %g)", e, tw);
    }
    spot_light(3, 6, 0, -3, -6, 0, 45);
    CHECK_EQ(build(64), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-1.5, 0, 0), UP, 0), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-2.7, 0, 1.2), UP, 0), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0.3, 0, 0), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-3.3, 0, 0), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-1.5, 0, 1.8), UP, 0), ONE);
    {
        double e1 = find_edge(-1.5, 1, 0, 0.001), e2 = find_edge(-1.5, -4, 0, 0.001);
        CHECK_MSG(fabs(e1 - 0) <= persp_tol(0, 0), "edge at %g (tol %g)", e1, persp_tol(0, 0));
        CHECK_MSG(fabs(e2 + 3) <= persp_tol(-3, 0), "edge at %g (tol %g)", e2, persp_tol(-3, 0));
    }
    /* outside the cone: lit whatever is above */
    spot_light(0, 6, 0, 1, -1, 0, 10);
    CHECK_EQ(build(32), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, 0), UP, 0), ONE);
}

/* Point light at (2, 8, 1), caster quad at height 2 (ground receiving
 * only): a caster point c maps to L + (c - L) 8 / 6, so x in [-2, 2/3],
 * z in [-5/3, 1], centre (-2/3, 0, -1/3). */
FX_TEST(shadow_point_projection)
{
    const double xs[2] = {-2, 2.0 / 3}, zs[2] = {-5.0 / 3, 1};
    for (int cast_ground = 0; cast_ground < 2; cast_ground++) {
        world_init(1);
        add_obj(M_GROUND, 0, 0, 0, cast_ground, 0);
        add_obj(M_SMALL, 0, 2, 0, 1, 0);
        point_light(2, 8, 1);
        CHECK_EQ(build(64), 0);
        /* every caster vertex in front, the ground within tan 73 degrees: a
         * tight frustum (the default FX_SHADOW_MAX_HALF_FOV is 75) */
        if (!cast_ground || FX_SHADOW_MAX_HALF_FOV >= 74)
            CHECK_EQ(SM.clipped, 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-2.0 / 3, 0, -1.0 / 3), UP, 0), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-1.8, 0, -1.5), UP, 0), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0.2, 0, 0.4), UP, 0), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, 0), UP, 0), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0.9, 0, 0), UP, 0), ONE);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-2.2, 0, 0), UP, 0), ONE);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-0.5, 0, 1.2), UP, 0), ONE);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(-0.5, 0, -1.9), UP, 0), ONE);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(2, 9, 1), UP, 0), ONE); /* behind the light */
        {
            double tw = persp_tol(-2, -1.7);
            double ex0 = find_edge(-0.5, -3, -0.3, 0.001), ex1 = find_edge(-0.5, 2, -0.3, 0.001);
            CHECK_MSG(fabs(ex0 - xs[0]) <= tw, "edge at %g, want %g (texel %g)", ex0, xs[0], tw);
            CHECK_MSG(fabs(ex1 - xs[1]) <= tw, "edge at %g, want %g (texel %g)", ex1, xs[1], tw);
            for (double z = -0.3; z <= 2; z += 0.001)
                if (lit_at(-0.5, z, 0) > 0.5) {
                    CHECK_MSG(fabs(z - zs[1]) <= tw, "edge at z %g, want %g", z, zs[1]);
                    break;
                }
        }
    }
}

/* The fallback: a point light inside its casters' hull (a quad above it is
 * behind its frustum). The frustum looks down at the casters' centre with
 * the FX_SHADOW_MAX_HALF_FOV square, near plane zf / 256, triangles
 * clipped. Light at (0, 2, 0), a 1 x 1 quad at height 1: shadow half-width
 * 0.5 * 2 / 1 = 1; the ground (casting) has no acne inside the frustum. */
FX_TEST(shadow_point_inside_casters_fallback)
{
    int bad = 0, total = 0;
    const double reach = 2 * tan(FX_SHADOW_MAX_HALF_FOV * PI / 180) * 0.95;
    world_init(0.5);
    add_obj(M_GROUND, 0, 0, 0, 1, 0);
    add_obj(M_SMALL, 0, 1, 0, 1, 0);
    add_obj(M_SMALL, 0, 3, 0, 1, 1); /* above the light, facing down */
    point_light(0, 2, 0);
    CHECK_EQ(build(128), 0);
    CHECK_EQ(SM.clipped, 1);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, 0), UP, 0), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0.8, 0, -0.8), UP, 0), 0);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(1.3, 0, 0), UP, 0), ONE);
    CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 3, 0), tu_vec(0, -1, 0), 0), ONE); /* behind: lit */
    for (double x = -reach; x <= reach; x += 0.05)
        for (double z = -reach; z <= reach; z += 0.05) {
            double l;
            if (fabs(x) < 1.2 && fabs(z) < 1.2)
                continue;
            if (fabs(x) > reach || fabs(z) > reach)
                continue;
            l = lit_at(x, z, 0);
            bad += l != 1.0;
            total++;
        }
    CHECK_MSG(bad == 0, "%d of %d ground points shadowed", bad, total);
}

/* ------------------------------------------------------------------ */
/* Acne, bias, PCF                                                     */

static int count_shadowed_grid(double half, double step, int pcf)
{
    int bad = 0;
    for (double x = -half; x <= half; x += step)
        for (double z = -half; z <= half; z += step)
            bad += fx_shadow_lit(&SM, tu_vec(x, 0, z), UP, pcf) != ONE;
    return bad;
}

/* The ground casts, nothing is above it, the light comes at 80 degrees from
 * the normal: not one shadowed point on a dense grid, at N = 16, 64, 256,
 * with and without PCF; and the same for point and spot lights low on the
 * horizon. */
FX_TEST(shadow_no_acne_at_grazing_light)
{
    const int sizes[3] = {16, 64, 256};
    const double th = 80 * PI / 180;
    for (int si = 0; si < 3; si++) {
        for (int kind = 0; kind < 4; kind++) {
            world_init(1);
            add_obj(M_GROUND, 0, 0, 0, 1, 0);
            if (kind == 0)
                directional(sin(th), -cos(th), 0);
            else if (kind == 1)
                directional(-sin(th) * 0.6, -cos(th), sin(th) * 0.8);
            else if (kind == 2)
                point_light(-5 * tan(th), 5, 0); /* 80 degrees at the centre */
            else
                spot_light(4 * tan(th) * 0.6, 4, 4 * tan(th) * 0.8, -0.6 * tan(th), -1,
                           -0.8 * tan(th), 30);
            CHECK_EQ(build(sizes[si]), 0);
            for (int pcf = 0; pcf < 2; pcf++) {
                int bad = count_shadowed_grid(9.9, 0.1, pcf);
                CHECK_MSG(bad == 0, "N %d light %d pcf %d: %d shadowed", sizes[si], kind, pcf, bad);
            }
        }
    }
}

/* The scene's bias replaces the constant: 4 world units (more than the
 * caster's height of 2) lets the ground under it through; 1 does not, but
 * lets through points within 0.5 of the caster. (Perspective: the bias is
 * converted at the receiver, d'(z) B, which is within the true world
 * distance for B small against z: here 4 at z = 6 acts as ~2.7.) */
FX_TEST(shadow_scene_bias_overrides_constant)
{
    for (int kind = 0; kind < 2; kind++) {
        world_init(1);
        add_obj(M_GROUND, 0, 0, 0, 1, 0);
        add_obj(M_SMALL, 0, 2, 0, 1, 0);
        if (kind == 0)
            directional(0, -1, 0);
        else
            point_light(0, 6, 0);
        W.s.shadow_bias_set = 1;
        W.s.shadow_bias = tu_q16(1);
        CHECK_EQ(build(64), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, 0), UP, 0), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0.5, 0), UP, 0), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 1.5, 0), UP, 0), ONE); /* within 1 of the caster */
        W.s.shadow_bias = tu_q16(4);
        CHECK_EQ(build(64), 0);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 0, 0), UP, 0), ONE);
        W.s.shadow_bias_set = 0;
        CHECK_EQ(build(64), 0);
        CHECK_EQ(SM.bias_q16, FX_SHADOW_BIAS_LSB * 65536);
        CHECK_EQ(fx_shadow_lit(&SM, tu_vec(0, 1.6, 0), UP, 0), 0); /* 0.4 under the caster */
    }
}

/* PCF: intermediate values only within its footprint (one texel, plus the
 * vertex snap) of the edges; 0 deep inside, 1 well outside; some
 * intermediate values do occur; monotone across an edge. */
FX_TEST(shadow_pcf_intermediate_only_near_edges)
{
#if !FX_SHADOW_PCF
    CHECK_EQ(fx_shadow_texel_bytes(64), 8192); /* compiled out: pcf is ignored */
    return;
#endif
    int mid = 0, far_mid = 0;
    world_init(1);
    add_obj(M_GROUND, 0, 0, 0, 1, 0);
    add_obj(M_SMALL, 0, 2, 0, 1, 0);
    directional(0, -1, 0);
    CHECK_EQ(build(32), 0);
    {
        double tw = texel_world();
        for (double x = -3; x <= 3; x += 0.01)
            for (double z = -3; z <= 3; z += 0.05) {
                double l = lit_at(x, z, 1);
                /* L-infinity distance to the square's boundary (the footprint
                 * is the 2 x 2 texel centres within one texel per axis) */
                double dx = fabs(x) - 1, dz = fabs(z) - 1;
                double dist = fabs(dx > dz ? dx : dz);
                if (l > 0 && l < 1) {
                    mid++;
                    if (dist > 1.02 * tw)
                        far_mid++;
                }
                if (dist > 1.02 * tw)
                    CHECK_EQ(l, (fabs(x) < 1 && fabs(z) < 1) ? 0 : 1);
            }
        CHECK(mid > 100);
        CHECK_EQ(far_mid, 0);
        /* monotone from inside to outside along x */
        {
            double prev = 0;
            int mono = 1;
            for (double x = 0; x <= 2; x += 0.002) {
                double l = lit_at(x, 0.37, 1);
                mono &= l >= prev;
                prev = l;
            }
            CHECK(mono);
            CHECK_EQ(prev, 1.0);
        }
    }
}

/* ------------------------------------------------------------------ */
/* Against the exact ray cast                                          */

static void sphere_scene(int kind)
{
    world_init(1);
    add_obj(M_GROUND, 0, 0, 0, 0, 0);
    add_obj(M_SPHERE, 0, 2, 0, 1, 0);
    if (kind == 0)
        directional(0.5, -0.8660254037844386, 0); /* 30 degrees */
    else if (kind == 1)
        point_light(-2, 6, 1);
    else
        spot_light(1, 6, -1, -1, -4, 1, 40);
}

/* Region of the ground around the shadow of the unit sphere at (0, 2, 0). */
static void sphere_region(int kind, double r[4])
{
    /* shadow centre: directional (2 tan 30, 0); point (-2, 6, 1) -> (1, 0, -0.5);
     * spot (1, 6, -1) -> (-0.5, 0, 0.5); radii ~1.2 .. 1.8 */
    static const double c[3][2] = {{1.1547, 0}, {1.0, -0.5}, {-0.5, 0.5}};
    static const double h[3] = {2.4, 3.2, 2.6};
    r[0] = c[kind][0] - h[kind], r[1] = c[kind][0] + h[kind];
    r[2] = c[kind][1] - h[kind], r[3] = c[kind][1] + h[kind];
}

/* For random ground points around the shadow of a 720-triangle sphere,
 * the map's answer against the exact ray cast; >= 99% at N >= 64. The
 * disagreements are within about a texel of the edge: they halve with
 * each doubling of N (measured up to N = 512), false shadow and false lit
 * about equally (no bias drift). */
FX_TEST(shadow_agrees_with_ray_cast)
{
    static const char *names[3] = {"directional", "point", "spot"};
    const int sizes[4] = {16, 32, 64, 128};
    for (int kind = 0; kind < 3; kind++) {
        double r[4];
        int sh;
        sphere_scene(kind);
        sphere_region(kind, r);
        sh = reference_points(r[0], r[1], r[2], r[3]);
        CHECK(sh > NPTS / 10 && sh < NPTS * 9 / 10);
        for (int si = 0; si < 4; si++) {
            double a[2];
            CHECK_EQ(build(sizes[si]), 0);
            for (int pcf = 0; pcf < 2; pcf++)
                a[pcf] = agreement(pcf);
            printf("shadow vs ray cast, %-11s N=%3d: %.2f%% agree, %.2f%% with PCF "
                   "(%d of %d points shadowed)\n",
                   names[kind], sizes[si], 100 * a[0], 100 * a[1], sh, NPTS);
            if (sizes[si] >= 64) {
                CHECK_MSG(a[0] >= 0.99, "%s N=%d: %.4f", names[kind], sizes[si], a[0]);
                CHECK_MSG(a[1] >= 0.99, "%s N=%d pcf: %.4f", names[kind], sizes[si], a[1]);
            } else {
                CHECK_MSG(a[0] >= 0.97, "%s N=%d: %.4f", names[kind], sizes[si], a[0]);
            }
        }
    }
}

/* The sphere shades itself correctly: points on its faces (barycentric
 * samples, interpolated normals) facing the light by more than ~17 degrees
 * of elevation are lit, those facing away are 0. */
FX_TEST(shadow_sphere_self_shadowing)
{
    for (int kind = 0; kind < 3; kind++) {
        int bad = 0, total = 0;
        sphere_scene(kind);
        CHECK_EQ(build(64), 0);
        rng_state = 99;
        for (uint32_t t = 0; t < SPH.mesh.ntris; t++)
            for (int k = 0; k < 4; k++) {
                double u = rnd(), v = rnd(), s[3];
                dv_t p = {0, 0, 0}, nn = {0, 0, 0}, tl;
                if (u + v > 1)
                    u = 1 - u, v = 1 - v;
                s[0] = 1 - u - v, s[1] = u, s[2] = v;
                for (int c = 0; c < 3; c++) {
                    dv_t q = q2d(SPH.pos[SPH.tris[3 * t + c]]), m = q2d(SPH.normal[SPH.tris[3 * t + c]]);
                    p = dvec(p.x + s[c] * q.x, p.y + s[c] * q.y, p.z + s[c] * q.z);
                    nn = dvec(nn.x + s[c] * m.x, nn.y + s[c] * m.y, nn.z + s[c] * m.z);
                }
                p.y += 2;
                if (W.s.lights[0].type == FX_LIGHT_DIRECTIONAL)
                    tl = dvec(-0.5, 0.8660254037844386, 0);
                else
                    tl = dsub(q2d(W.s.lights[0].pos), p);
                {
                    double cosang = ddot(tl, nn) / sqrt(ddot(tl, tl) * ddot(nn, nn));
                    q16_16_t l = fx_shadow_lit(&SM, tu_vec(p.x, p.y, p.z), tu_vec(nn.x, nn.y, nn.z), k & 1);
                    if (cosang > 0.3) {
                        total++;
                        bad += l != ONE;
                    } else if (cosang < -0.01) {
                        bad += l != 0;
                    }
                }
            }
        CHECK_MSG(bad == 0, "light %d: %d of %d lit sphere points shadowed", kind, bad, total);
    }
}

/* ------------------------------------------------------------------ */
/* The Cortex-M0 arithmetic on the host                                 */

/* src/shadow.c again, with the ARMv6-M products (16-bit halves, no long
 * multiply) forced on and its public functions renamed: its helpers must
 * equal the native products, and its maps and lookups must be
 * bit-identical to the library's. */
#undef FX_SHADOW_MUL_HALVES
#define FX_SHADOW_MUL_HALVES 1
#define fx_shadow_texel_bytes halves_texel_bytes
#define fx_shadow_build halves_build
#define fx_shadow_lit halves_lit
size_t halves_texel_bytes(int n);
int halves_build(fx_shadow_map_t *sm, const fx_scene_t *scene, int light, uint16_t *texels, int n);
q16_16_t halves_lit(const fx_shadow_map_t *sm, fx_vec3_t p, fx_vec3_t n, int pcf);
#include "../src/shadow.c"
#undef fx_shadow_texel_bytes
#undef fx_shadow_build
#undef fx_shadow_lit

FX_TEST(shadow_m0_arithmetic_identical)
{
    static const uint32_t edge[] = {0, 1, 0xFFFF, 0x10000, 0x7FFFFFFF, 0x80000000u, 0x80000001u,
                                    0xFFFFFFFFu, 0xFFFF0000u, 0xFFFE0001u};
    static uint16_t tex2[256 * 256];
    static fx_shadow_map_t sm2;
    uint64_t st = 88172645463325252ull;
    long bad = 0;
    for (int i = 0; i < 10; i++)
        for (int j = 0; j < 10; j++) {
            uint32_t a = edge[i], b = edge[j];
            bad += umul64(a, b) != (uint64_t)a * b;
            bad += smul64((int32_t)a, (int32_t)b) != (int64_t)(int32_t)a * (int32_t)b;
            bad += sumul64((int32_t)a, b) != (int64_t)(int32_t)a * (int64_t)b;
        }
    for (int k = 0; k < 200000; k++) {
        uint32_t a, b;
        int64_t x;
        st ^= st << 13, st ^= st >> 7, st ^= st << 17;
        a = (uint32_t)st, b = (uint32_t)(st >> 32), x = (int64_t)(st >> 24) - ((int64_t)1 << 39);
        bad += umul64(a, b) != (uint64_t)a * b;
        bad += smul64((int32_t)a, (int32_t)b) != (int64_t)(int32_t)a * (int32_t)b;
        bad += sumul64((int32_t)a, b >> 1) != (int64_t)(int32_t)a * (int64_t)(b >> 1);
        bad += mul64x32(x, b >> 8) != x * (int64_t)(b >> 8);
    }
    CHECK_EQ(bad, 0);
    for (int kind = 0; kind < 5; kind++) {
        static const int ns[3] = {16, 64, 256};
        if (kind < 3) {
            sphere_scene(kind);
        } else {
            world_init(0.5);
            add_obj(M_GROUND, 0, 0, 0, 1, 0);
            add_obj(M_SMALL, 0, 1, 0, 1, 0);
            add_obj(M_SMALL, 0, 3, 0, 1, 1);
            if (kind == 3)
                point_light(0, 2, 0); /* the clipped fallback */
            else
                spot_light(1, 5, 0, -0.2, -1, 0.1, 30);
        }
        for (int si = 0; si < 3; si++) {
            int n = ns[si], tdiff = 0, ldiff = 0;
            CHECK_EQ(build(n), halves_build(&sm2, &W.s, 0, tex2, n));
            for (int i = 0; i < n * n; i++)
                tdiff += TEX[i] != tex2[i];
            rng_state = 3;
            for (int i = 0; i < 4000; i++) {
                fx_vec3_t p = tu_vec(-6 + 12 * rnd(), 3 * rnd() * rnd(), -6 + 12 * rnd());
                fx_vec3_t nn = tu_vec(rnd() - 0.5, rnd(), rnd() - 0.5);
                ldiff += fx_shadow_lit(&SM, p, nn, i & 1) != halves_lit(&sm2, p, nn, i & 1);
            }
            CHECK_MSG(tdiff == 0 && ldiff == 0, "scene %d N %d: %d texels, %d lookups differ", kind,
                      n, tdiff, ldiff);
        }
    }
    CHECK_EQ(halves_texel_bytes(64), fx_shadow_texel_bytes(64));
}
