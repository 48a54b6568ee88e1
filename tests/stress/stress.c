/*
 * fixel-stress: random scenes and frames from a seed, each rendered by
 * fixel several ways and checked for invariants and against fixel-ref.
 *
 *   fixel-stress [--cases N] [--seed S] [--case SEED] [--out DIR] [--keep]
 *                [--progress|--no-progress] [--verbose] [--help]
 *
 * Built with -fsanitize=address,undefined and -DFX_TRACK_IDS=1 (make
 * stress; make test runs a bounded set). Every case comes from one 64-bit
 * case seed (the i-th case of run seed S has seed splitmix64(S + i)), is
 * written as a scene file and its OBJ meshes, read back by both fixel's
 * loader (sim/load.c) and fixel-ref's, and rendered by fixel with band
 * heights 1, a random B (with two line buffers) and the image height, in
 * RGB888 and RGB565, twice, with the span or the general Phong evaluator
 * and with or without PCF (from the seed).
 *
 * CHECKS (a failure prints the case seed, the failed check and the
 * directory OUT/SEED with the scene that reproduces it):
 *   - a scene inside the documented ranges (README "Ranges") loads; a scene
 *     the generator put outside one of them is refused by the loader with
 *     a FILE:LINE message (never rendered);
 *   - fx_render returns 0 (-ENOTSUP only where documented); the flush sees
 *     every row once, in order; guard bytes around the line buffer, depth
 *     band, id band and workspace are untouched (ASan checks the rest);
 *   - the same bytes twice (deterministic) and for every band height; the
 *     RGB565 frame is the RGB888 frame truncated to 5/6/5 bits;
 *   - every pixel with triangle ID k lies inside the screen-space bounding
 *     box of triangle k (clipped to the near plane, computed here in double
 *     from the scene values) widened by TOL = 1 px + the projection of 16
 *     Q16.16 LSB of world error and of 2 LSB of clip-space error at the
 *     triangle's nearest depth;
 *   - accuracy against fixel-ref, on well-conditioned cases only (below):
 *     over pixels both renderers give to the same triangle, flat and
 *     Gouraud within 1 LSB per channel, Phong within 1 LSB on >= 99.5 % of
 *     them (at most one pixel more on small images; the others are not
 *     bounded: the model is discontinuous at a spot cone's edge and where
 *     s.m crosses 0, and a pixel on such an edge may take either side);
 *     pixels whose triangle differs <= 1 % of the covered pixels + 16.
 *     Pixels of thin triangles (smallest screen altitude < 2 px) are left
 *     out of the colour bound and counted apart: snapping a vertex by up
 *     to 2^-9 px changes the barycentrics there by 2^-9 / altitude, which
 *     on a 0.01 px sliver is the whole range of the attributes.
 * WELL CONDITIONED: the nominal scale family and none of the hazards that
 * amplify input rounding (near-plane crossing, enormous or off-screen
 * triangles, degenerate triangles, unusual normals, a light on the
 * surface, strong attenuation, shininess 1024, grazing angles, cameras at
 * the range limits, shadows whose buffer approximation the reference does
 * not model). The others are counted by hazard in the summary, never
 * silently skipped: every invariant above except accuracy still applies.
 *
 * Output: a progress bar on stderr (a terminal, or --progress), then a
 * summary (cases, failures by check, hazards, worst error and its seed)
 * and "N passed, N failed" (cases). Exit 0 only with no failure.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#if defined(__has_include)
#if __has_include(<sanitizer/common_interface_defs.h>)
#include <sanitizer/common_interface_defs.h>
#define HAVE_SANITIZER_CALLBACK 1
#endif
#endif

#include "fixel/render.h"
#include "../../sim/load.h"
#include "../../tools/ref/ref_render.h"
#include "../../tools/ref/ref_scene.h"

#if !FX_TRACK_IDS
#error "fixel-stress needs a build with -DFX_TRACK_IDS=1 (make stress)"
#endif

/* ------------------------------------------------------------ random */

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

typedef struct rng { uint64_t s; } rng_t;

static uint64_t rnext(rng_t *r)
{
    r->s += 0x9E3779B97F4A7C15ull;
    return splitmix64(r->s);
}
static double runit(rng_t *r) { return (double)(rnext(r) >> 11) * (1.0 / 9007199254740992.0); }
static double runi(rng_t *r, double a, double b) { return a + (b - a) * runit(r); }
static int rint_(rng_t *r, int a, int b) { return a + (int)(rnext(r) % (uint64_t)(b - a + 1)); }
static int rchance(rng_t *r, double p) { return runit(r) < p; }
/* log-uniform in [a, b], a > 0 */
static double rlog(rng_t *r, double a, double b) { return a * pow(b / a, runit(r)); }

/* ------------------------------------------------------------ scene model */

/* Every value is a Q16.16 raw integer, written to the scene file exactly
 * (q16_text) so that both loaders read the same number. */
#define MAXV 96
#define MAXT 64
#define MAXMESH 3
#define MAXOBJ 4
#define MAXMAT 3
#define Q16MAXV 2147483647.0

enum {
    HZ_NEAR = 1 << 0,       /* camera among the geometry: near-plane crossings, behind the eye */
    HZ_HUGE_TRI = 1 << 1,   /* enormous and off-screen triangles */
    HZ_DEGEN = 1 << 2,      /* slivers, zero-area, collinear, repeated vertices */
    HZ_NORMALS = 1 << 3,    /* zero-length and unnormalised vn */
    HZ_LIGHT_ON = 1 << 4,   /* a point or spot light on a vertex (d -> 0) */
    HZ_ATTEN = 1 << 5,      /* huge attenuation coefficients */
    HZ_SHINY = 1 << 6,      /* shininess 1024 */
    HZ_GRAZING = 1 << 7,    /* grazing light and view */
    HZ_CAMLIMIT = 1 << 8,   /* fov, near, far at their limits */
    HZ_SHADOWS = 1 << 9,    /* shadow buffer or plane */
    HZ_SCALE = 1 << 10,     /* huge or tiny scale family */
    HZ_COUNT = 11
};
static const char *const hz_names[HZ_COUNT] = {
    "near-plane", "huge-tris", "degenerate", "normals", "light-on-surface", "attenuation",
    "shininess-1024", "grazing", "camera-limits", "shadows", "scale"
};

typedef struct gmesh {
    int nv, nvn, nt;
    int32_t pos[MAXV][3];
    int32_t vn[MAXV][3];
    int tri[MAXT][3];
    int trin[MAXT][3];      /* vn index per corner, -1 none */
} gmesh_t;

typedef struct glight {
    int type;               /* 0 directional, 1 point, 2 spot */
    int32_t pos[3], dir[3], diffuse[3], specular[3], atten[3], cutoff, exponent;
    int has_atten, shadow;
} glight_t;

typedef struct gmat { int32_t amb[3], dif[3], spe[3], shin; } gmat_t;

typedef struct gobj {
    int mesh, mat, shading, cull, cast;
    int32_t scale[3], rot[3], tr[3];
} gobj_t;

typedef struct gscene {
    int w, h;
    int32_t bg[3], amb[3];
    int32_t eye[3], target[3], up[3], fov, znear, zfar;
    int nlights;
    glight_t lights[8];
    int nmat, nmesh, nobj;
    gmat_t mat[MAXMAT];
    gmesh_t mesh[MAXMESH];
    gobj_t obj[MAXOBJ];
    int shadows;            /* 0 none, 1 buffer, 2 plane */
    int shadow_n;
    int32_t plane[4];
    int specular;           /* 0 blinn, 1 phong */
    unsigned hazards;
    int family;             /* 0 nominal, 1 huge, 2 tiny */
    const char *bad;        /* non-NULL: the value the generator put out of range */
} gscene_t;

static int32_t q(double v)
{
    double r = floor(v * 65536.0 + 0.5);
    if (r > Q16MAXV)
        r = Q16MAXV;
    if (r < -Q16MAXV)
        r = -Q16MAXV;
    return (int32_t)r;
}
static double dq(int32_t v) { return v / 65536.0; }

/* The exact decimal value of a Q16.16 number (2^-16 = 5^16 / 10^16). */
static const char *q16_text(int32_t v, char buf[40])
{
    uint64_t a = v < 0 ? (uint64_t)(-(int64_t)v) : (uint64_t)v;
    uint64_t ip = a >> 16, fp = (a & 0xFFFFu) * 152587890625ull;
    int n = snprintf(buf, 40, "%s%llu.%016llu", v < 0 ? "-" : "", (unsigned long long)ip,
                     (unsigned long long)fp);
    while (n > 0 && buf[n - 1] == '0')
        buf[--n] = '\0';
    if (n > 0 && buf[n - 1] == '.')
        buf[--n] = '\0';
    return buf;
}

/* ------------------------------------------------------------ generator */

static void rvec(rng_t *r, int32_t out[3], double lo, double hi)
{
    for (int i = 0; i < 3; i++)
        out[i] = q(runi(r, lo, hi));
}
static void rcolour(rng_t *r, int32_t out[3], double lo, double hi)
{
    for (int i = 0; i < 3; i++)
        out[i] = q(runi(r, lo, hi));
}

/* A mesh of about unit size around the origin (objects scale it). */
static void gen_mesh(rng_t *r, gmesh_t *m, unsigned *hz, double big)
{
    int kind = rint_(r, 0, 2);
    memset(m, 0, sizeof *m);
    if (kind == 0) {            /* triangle soup */
        m->nt = rint_(r, 1, 24);
        m->nv = m->nt * 3;
        for (int i = 0; i < m->nv; i++)
            rvec(r, m->pos[i], -1, 1);
        for (int t = 0; t < m->nt; t++)
            for (int k = 0; k < 3; k++)
                m->tri[t][k] = 3 * t + k;
    } else if (kind == 1) {     /* a height-field grid: shared edges, smooth normals */
        int n = rint_(r, 2, 5);
        double amp = runi(r, 0, 0.5);
        m->nv = (n + 1) * (n + 1);
        for (int y = 0; y <= n; y++)
            for (int x = 0; x <= n; x++) {
                int32_t *p = m->pos[y * (n + 1) + x];
                p[0] = q(-1 + 2.0 * x / n);
                p[1] = q(amp * sin(3.0 * x + 2.0 * y));
                p[2] = q(1 - 2.0 * y / n);
            }
        for (int y = 0; y < n; y++)
            for (int x = 0; x < n; x++) {
                int a = y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
                int *t0 = m->tri[m->nt++], *t1 = m->tri[m->nt++];
                t0[0] = c; t0[1] = d; t0[2] = b;
                t1[0] = c; t1[1] = b; t1[2] = a;
            }
    } else {                    /* a closed box (tetra-ish) with outward faces */
        static const int cube[12][3] = { {0,2,1},{0,3,2},{4,5,6},{4,6,7},{0,1,5},{0,5,4},
                                         {1,2,6},{1,6,5},{2,3,7},{2,7,6},{3,0,4},{3,4,7} };
        static const int cv[8][3] = { {-1,-1,-1},{1,-1,-1},{1,1,-1},{-1,1,-1},
                                      {-1,-1,1},{1,-1,1},{1,1,1},{-1,1,1} };
        m->nv = 8;
        m->nt = 12;
        for (int i = 0; i < 8; i++)
            for (int k = 0; k < 3; k++)
                m->pos[i][k] = q(cv[i][k] * runi(r, 0.5, 1));
        memcpy(m->tri, cube, sizeof cube);
    }
    if (*hz & HZ_DEGEN) {
        int nd = rint_(r, 1, 4);
        for (int j = 0; j < nd && m->nt < MAXT && m->nv + 3 <= MAXV; j++) {
            int *t = m->tri[m->nt++];
            int a = m->nv;
            int style = rint_(r, 0, 3);
            rvec(r, m->pos[a], -1, 1);
            rvec(r, m->pos[a + 1], -1, 1);
            for (int k = 0; k < 3; k++) {
                int32_t p0 = m->pos[a][k], p1 = m->pos[a + 1][k];
                if (style == 0)         /* collinear: the midpoint */
                    m->pos[a + 2][k] = (int32_t)(((int64_t)p0 + p1) / 2);
                else if (style == 1)    /* repeated vertex */
                    m->pos[a + 2][k] = p1;
                else if (style == 2)    /* sliver: 1 LSB off the line */
                    m->pos[a + 2][k] = (int32_t)(((int64_t)p0 + p1) / 2) + (k == 1);
                else                    /* all three the same */
                    m->pos[a + 2][k] = m->pos[a + 1][k] = p0;
            }
            t[0] = a; t[1] = a + 1; t[2] = a + 2;
            m->nv += 3;
        }
    }
    if (*hz & HZ_HUGE_TRI) {
        if (m->nt < MAXT && m->nv + 3 <= MAXV) {
            int *t = m->tri[m->nt++];
            int a = m->nv;
            for (int j = 0; j < 3; j++)
                rvec(r, m->pos[a + j], -big, big);
            t[0] = a; t[1] = a + 1; t[2] = a + 2;
            m->nv += 3;
        }
    }
    for (int t = 0; t < m->nt; t++)
        m->trin[t][0] = m->trin[t][1] = m->trin[t][2] = -1;
    if (*hz & HZ_NORMALS) {
        m->nvn = rint_(r, 1, 6);
        for (int i = 0; i < m->nvn; i++) {
            int style = rint_(r, 0, 3);
            double s = style == 0 ? 0 : style == 1 ? rlog(r, 1e-3, 1e-1) : rlog(r, 1, 1000);
            for (int k = 0; k < 3; k++)
                m->vn[i][k] = q(runi(r, -1, 1) * s);
        }
        for (int t = 0; t < m->nt; t++)
            if (rchance(r, 0.5))
                for (int k = 0; k < 3; k++)
                    m->trin[t][k] = rint_(r, 0, m->nvn - 1);
    }
}

/* An up vector not parallel to d (exactly: the cross product of the Q16
 * values must not vanish). */
static void pick_up(rng_t *r, const int32_t d[3], int32_t up[3])
{
    for (;;) {
        rvec(r, up, -1, 1);
        if (rchance(r, 0.5)) {
            up[0] = 0; up[1] = Q16_ONE; up[2] = 0;
        }
        int64_t cx = (int64_t)d[1] * up[2] - (int64_t)d[2] * up[1];
        int64_t cy = (int64_t)d[2] * up[0] - (int64_t)d[0] * up[2];
        int64_t cz = (int64_t)d[0] * up[1] - (int64_t)d[1] * up[0];
        double n = sqrt((double)cx * (double)cx + (double)cy * (double)cy + (double)cz * (double)cz);
        double ld = sqrt((double)d[0] * d[0] + (double)d[1] * d[1] + (double)d[2] * d[2]);
        double lu = sqrt((double)up[0] * up[0] + (double)up[1] * up[1] + (double)up[2] * up[2]);
        if (n > 1e-3 * ld * lu)
            return;
    }
}

/* The world ranges the generator stays inside (README "Ranges"). */
#define WORLD_MAX 8192.0

static void gen_scene(uint64_t seed, gscene_t *s)
{
    rng_t r = { seed };
    memset(s, 0, sizeof *s);
    for (int i = 0; i < HZ_COUNT - 1; i++)
        if (rchance(&r, 0.07))
            s->hazards |= 1u << i;
    s->family = rchance(&r, 0.7) ? 0 : rint_(&r, 1, 2);
    if (s->family)
        s->hazards |= HZ_SCALE;
    /* object size S and camera distance in world units */
    double S = s->family == 0 ? rlog(&r, 0.3, 5) : s->family == 1 ? rlog(&r, 200, 4000)
                                                                   : rlog(&r, 0.004, 0.03);
    int size_kind = rint_(&r, 0, 9);
    s->w = size_kind == 0 ? 1 : size_kind < 8 ? rint_(&r, 2, 72) : rint_(&r, 73, 200);
    s->h = size_kind == 1 ? 1 : size_kind < 8 ? rint_(&r, 2, 64) : rint_(&r, 65, 160);
    rcolour(&r, s->bg, 0, 1);
    rcolour(&r, s->amb, 0, 0.3);
    s->specular = rint_(&r, 0, 1);

    s->nmesh = rint_(&r, 1, MAXMESH);
    for (int i = 0; i < s->nmesh; i++)
        gen_mesh(&r, &s->mesh[i], &s->hazards, rchance(&r, 0.5) ? 50 : 400);
    s->nmat = rint_(&r, 1, MAXMAT);
    for (int i = 0; i < s->nmat; i++) {
        gmat_t *m = &s->mat[i];
        rcolour(&r, m->amb, 0, 1);
        rcolour(&r, m->dif, 0, 1);
        rcolour(&r, m->spe, 0, 1);
        m->shin = (s->hazards & HZ_SHINY) ? q(rchance(&r, 0.5) ? 1024 : 1)
                                         : q(rchance(&r, 0.2) ? 1 : runi(&r, 1, 128));
    }
    s->nobj = rint_(&r, 1, MAXOBJ);
    for (int i = 0; i < s->nobj; i++) {
        gobj_t *o = &s->obj[i];
        o->mesh = rint_(&r, 0, s->nmesh - 1);
        o->mat = rint_(&r, 0, s->nmat - 1);
        o->shading = rint_(&r, 0, 2);
        o->cull = rchance(&r, 0.6);
        o->cast = rchance(&r, 0.8);
        for (int k = 0; k < 3; k++) {
            double sc = S * runi(&r, 0.3, 1);
            o->scale[k] = q(rchance(&r, 0.1) ? -sc : sc);
            if (o->scale[k] == 0)
                o->scale[k] = 1;
        }
        if (rchance(&r, 0.3))
            o->scale[1] = o->scale[2] = o->scale[0];
        for (int k = 0; k < 3; k++)
            o->rot[k] = rchance(&r, 0.3) ? q(90.0 * rint_(&r, -4, 4)) : q(runi(&r, -360, 360));
        rvec(&r, o->tr, -S, S);
    }
    /* camera */
    double dist = S * (s->hazards & HZ_NEAR ? runi(&r, 0.05, 1.2) : runi(&r, 2.5, 6));
    for (int k = 0; k < 3; k++)
        s->target[k] = q(runi(&r, -0.3, 0.3) * S);
    {
        double d[3], n;
        do {
            for (int k = 0; k < 3; k++)
                d[k] = runi(&r, -1, 1);
            n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        } while (n < 0.1 || n > 1);
        if (s->hazards & HZ_GRAZING) {
            d[1] = runi(&r, -0.02, 0.02) * n;  /* along the grid's plane */
        }
        for (int k = 0; k < 3; k++)
            s->eye[k] = q(dq(s->target[k]) + d[k] / n * dist);
        if (s->eye[0] == s->target[0] && s->eye[1] == s->target[1] && s->eye[2] == s->target[2])
            s->eye[2] += Q16_ONE;
        int32_t dv[3] = { s->target[0] - s->eye[0], s->target[1] - s->eye[1],
                          s->target[2] - s->eye[2] };
        pick_up(&r, dv, s->up);
    }
    if (s->hazards & HZ_CAMLIMIT) {
        int k = rint_(&r, 0, 3);
        s->fov = k == 0 ? q(runi(&r, 0.5, 3)) : k == 1 ? q(runi(&r, 170, 179.9)) : q(runi(&r, 20, 120));
        s->znear = k == 2 ? 1 + rint_(&r, 0, 20) : q(dist * runi(&r, 0.01, 0.3));
        s->zfar = k == 3 ? q(runi(&r, 20000, 32767)) : q(dist * runi(&r, 3, 50) + S * 4);
    } else {
        s->fov = q(runi(&r, 20, 100));
        s->znear = q(dist * runi(&r, 0.01, 0.3));
        s->zfar = q(dist * runi(&r, 3, 50) + S * 4);
    }
    if ((s->hazards & HZ_CAMLIMIT) && rchance(&r, 0.25)) {
        /* exactly on the limits: the eye at the edge of the world, far =
         * 65536 near (near 32767 LSB: the largest near whose 65536 times
         * still fits Q16.16) */
        int axis = rint_(&r, 0, 2);
        s->eye[0] = q(runi(&r, -1, 1));
        s->eye[1] = q(runi(&r, -1, 1));
        s->eye[2] = q(runi(&r, -1, 1));
        s->eye[axis] = rchance(&r, 0.5) ? Q16_INT(8192) : -Q16_INT(8192);
        s->fov = q(runi(&r, 40, 100));
        s->znear = 32767;
        s->zfar = 32767 * 65536;
        int32_t dv[3] = { s->target[0] - s->eye[0], s->target[1] - s->eye[1],
                          s->target[2] - s->eye[2] };
        pick_up(&r, dv, s->up);
    }
    if (s->znear < 1)
        s->znear = 1;
    if (s->zfar <= s->znear)
        s->zfar = s->znear + Q16_ONE;
    /* lights */
    s->nlights = rchance(&r, 0.05) ? 8 : rint_(&r, 0, 4);
    for (int i = 0; i < s->nlights; i++) {
        glight_t *l = &s->lights[i];
        l->type = rint_(&r, 0, 2);
        rcolour(&r, l->diffuse, 0, 1);
        rcolour(&r, l->specular, 0, 1);
        rvec(&r, l->pos, -3 * S, 3 * S);
        do
            rvec(&r, l->dir, -1, 1);
        while (l->dir[0] == 0 && l->dir[1] == 0 && l->dir[2] == 0);
        if ((s->hazards & HZ_GRAZING) && rchance(&r, 0.6))
            l->dir[1] = q(runi(&r, -0.01, 0.01));   /* nearly in the grid's plane */
        if ((s->hazards & HZ_LIGHT_ON) && l->type != 0 && rchance(&r, 0.7)) {
            /* exactly on a world vertex of an identity-transformed object */
            gobj_t *o = &s->obj[0];
            const gmesh_t *m = &s->mesh[o->mesh];
            const int32_t *p = m->pos[rint_(&r, 0, m->nv - 1)];
            for (int k = 0; k < 3; k++) {
                o->scale[k] = Q16_ONE;
                o->rot[k] = 0;
                o->tr[k] = 0;
                l->pos[k] = p[k];
            }
        }
        l->cutoff = q(runi(&r, 1, 90));
        l->exponent = q(rchance(&r, 0.3) ? 0 : runi(&r, 0, 64));
        l->has_atten = l->type != 0 && rchance(&r, 0.6);
        if (l->has_atten) {
            if (s->hazards & HZ_ATTEN) {
                l->atten[0] = q(rchance(&r, 0.5) ? 0 : runi(&r, 0, 4));
                l->atten[1] = q(rlog(&r, 1e-3, 30000));
                l->atten[2] = q(rlog(&r, 1e-3, 30000));
            } else {
                l->atten[0] = q(runi(&r, 1, 2));
                l->atten[1] = q(runi(&r, 0, 1) / S);
                l->atten[2] = q(runi(&r, 0, 1) / (S * S));
            }
            if (l->atten[0] == 0 && l->atten[1] == 0 && l->atten[2] == 0)
                l->atten[0] = Q16_ONE;
        }
    }
    if ((s->hazards & HZ_SHADOWS) && s->nlights > 0) {
        s->shadows = rint_(&r, 1, 2);
        s->shadow_n = rint_(&r, 8, 64);
        int n = rint_(&r, 1, s->nlights < FX_MAX_SHADOW_LIGHTS ? s->nlights : FX_MAX_SHADOW_LIGHTS);
        for (int i = 0; i < n; i++)
            s->lights[i].shadow = 1;
        s->plane[0] = 0;
        s->plane[1] = Q16_ONE;
        s->plane[2] = 0;
        s->plane[3] = q(S * runi(&r, 0, 1));
    } else {
        s->hazards &= ~(unsigned)HZ_SHADOWS;
    }
    if (s->nlights == 0)
        s->hazards &= ~(unsigned)(HZ_LIGHT_ON | HZ_ATTEN | HZ_GRAZING);

    /* a few cases deliberately out of range: the loader must refuse them */
    if (rchance(&r, 0.04)) {
        int k = rint_(&r, 0, 2);
        if (k == 0) {
            s->eye[0] = q(runi(&r, WORLD_MAX + 1, 30000));
            s->bad = "camera eye beyond the world range";
        } else if (k == 1) {
            s->obj[0].tr[1] = q(-runi(&r, WORLD_MAX + 1, 30000));
            s->bad = "object translation beyond the world range";
        } else {
            s->obj[0].scale[0] = q(runi(&r, 20000, 30000));
            s->bad = "object scaled beyond the world range";
        }
    }
}

/* ------------------------------------------------------------ scene files */

static int write_text_file(const char *path, const char *text, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    int ok = fwrite(text, 1, n, f) == n;
    return (fclose(f) == 0 && ok) ? 0 : -1;
}

typedef struct sbuf { char *p; size_t n, cap; } sbuf_t;

static void sb_printf(sbuf_t *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_printf(sbuf_t *b, const char *fmt, ...)
{
    va_list ap;
    for (;;) {
        va_start(ap, fmt);
        int k = vsnprintf(b->p + b->n, b->cap - b->n, fmt, ap);
        va_end(ap);
        if (k >= 0 && (size_t)k < b->cap - b->n) {
            b->n += (size_t)k;
            return;
        }
        size_t ncap = b->cap * 2 + (size_t)k + 256;
        char *p = realloc(b->p, ncap);
        if (!p) {
            fprintf(stderr, "fixel-stress: out of memory\n");
            exit(2);
        }
        b->p = p;
        b->cap = ncap;
    }
}
static void sb_vec(sbuf_t *b, const int32_t v[3])
{
    char t[3][40];
    sb_printf(b, " %s %s %s", q16_text(v[0], t[0]), q16_text(v[1], t[1]), q16_text(v[2], t[2]));
}

static int write_case(const gscene_t *s, const char *dir, uint64_t seed)
{
    static const char *const shade[] = { "flat", "gouraud", "phong" };
    static const char *const ltype[] = { "directional", "point", "spot" };
    sbuf_t b = { NULL, 0, 0 };
    char path[600], t1[40], t2[40];
    int rc = 0;

    for (int i = 0; i < s->nmesh && rc == 0; i++) {
        const gmesh_t *m = &s->mesh[i];
        b.n = 0;
        sb_printf(&b, "# fixel-stress case %016llx mesh %d\n", (unsigned long long)seed, i);
        for (int v = 0; v < m->nv; v++) {
            sb_printf(&b, "v");
            sb_vec(&b, m->pos[v]);
            sb_printf(&b, "\n");
        }
        for (int v = 0; v < m->nvn; v++) {
            sb_printf(&b, "vn");
            sb_vec(&b, m->vn[v]);
            sb_printf(&b, "\n");
        }
        for (int t = 0; t < m->nt; t++) {
            sb_printf(&b, "f");
            for (int k = 0; k < 3; k++) {
                if (m->trin[t][k] >= 0)
                    sb_printf(&b, " %d//%d", m->tri[t][k] + 1, m->trin[t][k] + 1);
                else
                    sb_printf(&b, " %d", m->tri[t][k] + 1);
            }
            sb_printf(&b, "\n");
        }
        snprintf(path, sizeof path, "%s/mesh%d.obj", dir, i);
        rc = write_text_file(path, b.p, b.n);
    }
    b.n = 0;
    sb_printf(&b, "fixel 1\n# fixel-stress case %016llx (hazards 0x%x, family %d)\n",
              (unsigned long long)seed, s->hazards, s->family);
    if (s->bad)
        sb_printf(&b, "# out of range on purpose: %s\n", s->bad);
    sb_printf(&b, "size %d %d\nbackground", s->w, s->h);
    sb_vec(&b, s->bg);
    sb_printf(&b, "\nambient");
    sb_vec(&b, s->amb);
    sb_printf(&b, "\ncamera eye");
    sb_vec(&b, s->eye);
    sb_printf(&b, " target");
    sb_vec(&b, s->target);
    sb_printf(&b, " up");
    sb_vec(&b, s->up);
    sb_printf(&b, " fov %s near %s", q16_text(s->fov, t1), q16_text(s->znear, t2));
    sb_printf(&b, " far %s\n", q16_text(s->zfar, t1));
    sb_printf(&b, "specular %s\n", s->specular ? "phong" : "blinn");
    for (int i = 0; i < s->nlights; i++) {
        const glight_t *l = &s->lights[i];
        sb_printf(&b, "light %s", ltype[l->type]);
        if (l->type != 0) {
            sb_printf(&b, " pos");
            sb_vec(&b, l->pos);
        }
        if (l->type != 1) {
            sb_printf(&b, " dir");
            sb_vec(&b, l->dir);
        }
        if (l->type == 2)
            sb_printf(&b, " cutoff %s exponent %s", q16_text(l->cutoff, t1),
                      q16_text(l->exponent, t2));
        sb_printf(&b, " diffuse");
        sb_vec(&b, l->diffuse);
        sb_printf(&b, " specular");
        sb_vec(&b, l->specular);
        if (l->has_atten) {
            sb_printf(&b, " atten");
            sb_vec(&b, l->atten);
        }
        sb_printf(&b, "%s\n", l->shadow ? " shadow" : "");
    }
    if (s->shadows == 1)
        sb_printf(&b, "shadows buffer %d\n", s->shadow_n);
    else if (s->shadows == 2) {
        char t3[40], t4[40];
        sb_printf(&b, "shadows plane %s %s %s %s\n", q16_text(s->plane[0], t1),
                  q16_text(s->plane[1], t2), q16_text(s->plane[2], t3), q16_text(s->plane[3], t4));
    }
    for (int i = 0; i < s->nmat; i++) {
        const gmat_t *m = &s->mat[i];
        sb_printf(&b, "material m%d ambient", i);
        sb_vec(&b, m->amb);
        sb_printf(&b, " diffuse");
        sb_vec(&b, m->dif);
        sb_printf(&b, " specular");
        sb_vec(&b, m->spe);
        sb_printf(&b, " shininess %s\n", q16_text(m->shin, t1));
    }
    for (int i = 0; i < s->nmesh; i++)
        sb_printf(&b, "mesh g%d mesh%d.obj\n", i, i);
    for (int i = 0; i < s->nobj; i++) {
        const gobj_t *o = &s->obj[i];
        sb_printf(&b, "object g%d material m%d shading %s scale", o->mesh, o->mat, shade[o->shading]);
        sb_vec(&b, o->scale);
        sb_printf(&b, " rotate");
        sb_vec(&b, o->rot);
        sb_printf(&b, " translate");
        sb_vec(&b, o->tr);
        sb_printf(&b, " cull %s cast %s\n", o->cull ? "back" : "none", o->cast ? "on" : "off");
    }
    if (rc == 0) {
        snprintf(path, sizeof path, "%s/case.scene", dir);
        rc = write_text_file(path, b.p, b.n);
    }
    free(b.p);
    return rc;
}

/* ------------------------------------------------------------ screen bounds */

typedef struct bbox { double x0, y0, x1, y1, alt; int empty; } bbox_t;

typedef struct camera_d {
    double e[3], s[3], u[3], f[3], fx, fy, znear;
    int W, H;
} camera_d_t;

static void norm3(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; i++)
        v[i] /= n;
}

static void cam_setup(const gscene_t *g, camera_d_t *c)
{
    double up[3], sn, cs;
    for (int k = 0; k < 3; k++) {
        c->e[k] = dq(g->eye[k]);
        c->f[k] = dq(g->target[k]) - c->e[k];
        up[k] = dq(g->up[k]);
    }
    norm3(c->f);
    c->s[0] = c->f[1] * up[2] - c->f[2] * up[1];
    c->s[1] = c->f[2] * up[0] - c->f[0] * up[2];
    c->s[2] = c->f[0] * up[1] - c->f[1] * up[0];
    norm3(c->s);
    c->u[0] = c->s[1] * c->f[2] - c->s[2] * c->f[1];
    c->u[1] = c->s[2] * c->f[0] - c->s[0] * c->f[2];
    c->u[2] = c->s[0] * c->f[1] - c->s[1] * c->f[0];
    ref_sincos_deg(dq(g->fov) / 2, &sn, &cs);
    c->fy = cs / sn;
    c->fx = c->fy * g->h / g->w;
    c->znear = dq(g->znear);
    c->W = g->w;
    c->H = g->h;
}

/* World position of mesh vertex p under object o: T Rz Ry Rx S. */
static void obj_world(const gobj_t *o, const int32_t p[3], double out[3])
{
    double v[3], sn, cs, t;
    for (int k = 0; k < 3; k++)
        v[k] = dq(p[k]) * dq(o->scale[k]);
    ref_sincos_deg(dq(o->rot[0]), &sn, &cs);
    t = cs * v[1] - sn * v[2]; v[2] = sn * v[1] + cs * v[2]; v[1] = t;
    ref_sincos_deg(dq(o->rot[1]), &sn, &cs);
    t = cs * v[0] + sn * v[2]; v[2] = -sn * v[0] + cs * v[2]; v[0] = t;
    ref_sincos_deg(dq(o->rot[2]), &sn, &cs);
    t = cs * v[0] - sn * v[1]; v[1] = sn * v[0] + cs * v[1]; v[0] = t;
    for (int k = 0; k < 3; k++)
        out[k] = v[k] + dq(o->tr[k]);
}

/* Pixel-space bounds of a world triangle clipped to w >= near (slightly
 * widened: a vertex a rounding error in front of the plane may stay), and
 * the tolerance for pixels on its boundary. */
static bbox_t tri_bbox(const camera_d_t *c, const double wp[3][3], double *tol)
{
    double cv[3][3], poly[8][3];
    int n = 0;
    double nearc = c->znear * (1 - 1e-3);
    bbox_t b = { 1e300, 1e300, -1e300, -1e300, 1e300, 1 };

    for (int i = 0; i < 3; i++) {
        double d[3] = { wp[i][0] - c->e[0], wp[i][1] - c->e[1], wp[i][2] - c->e[2] };
        double xv = d[0] * c->s[0] + d[1] * c->s[1] + d[2] * c->s[2];
        double yv = d[0] * c->u[0] + d[1] * c->u[1] + d[2] * c->u[2];
        double wv = d[0] * c->f[0] + d[1] * c->f[1] + d[2] * c->f[2];
        cv[i][0] = c->fx * xv;
        cv[i][1] = c->fy * yv;
        cv[i][2] = wv;
    }
    for (int i = 0; i < 3; i++) {
        const double *a = cv[i], *bb = cv[(i + 1) % 3];
        int ain = a[2] >= nearc, bin = bb[2] >= nearc;
        if (ain)
            memcpy(poly[n++], a, sizeof poly[0]);
        if (ain != bin) {
            double t = (nearc - a[2]) / (bb[2] - a[2]);
            for (int k = 0; k < 3; k++)
                poly[n][k] = a[k] + t * (bb[k] - a[k]);
            poly[n][2] = nearc;
            n++;
        }
    }
    double wmin = 1e300, sxy[8][2];
    for (int i = 0; i < n; i++) {
        double sx = (poly[i][0] / poly[i][2] + 1) * c->W / 2;
        double sy = (1 - poly[i][1] / poly[i][2]) * c->H / 2;
        sxy[i][0] = sx;
        sxy[i][1] = sy;
        b.empty = 0;
        if (sx < b.x0) b.x0 = sx;
        if (sx > b.x1) b.x1 = sx;
        if (sy < b.y0) b.y0 = sy;
        if (sy > b.y1) b.y1 = sy;
        if (poly[i][2] < wmin)
            wmin = poly[i][2];
    }
    /* smallest altitude (pixels) of the fan triangles of the clipped piece */
    b.alt = 1e300;
    for (int i = 1; i + 1 < n; i++) {
        const double *p0 = sxy[0], *p1 = sxy[i], *p2 = sxy[i + 1];
        double a2 = fabs((p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0]));
        double l = fmax(hypot(p1[0] - p0[0], p1[1] - p0[1]),
                        fmax(hypot(p2[0] - p1[0], p2[1] - p1[1]), hypot(p0[0] - p2[0], p0[1] - p2[1])));
        double alt = l > 0 ? a2 / l : 0;
        if (alt < b.alt)
            b.alt = alt;
    }
    /* 16 LSB of world error seen at the nearest depth */
    double px_per_world = (c->fy * c->H / 2 > c->fx * c->W / 2 ? c->fy * c->H / 2 : c->fx * c->W / 2);
    /* plus 2 LSB of clip-space x, y (Q16.16) seen at that depth: where the
     * near plane cuts a triangle, w = near, and a near of a few LSB turns
     * that rounding into pixels ((W / 2) 2^-16 / near) */
    double wm = wmin > 0 ? wmin : c->znear;
    *tol = 1.0 + 16.0 / 65536.0 * px_per_world / wm + 2.0 / 65536.0 * (c->W > c->H ? c->W : c->H) / 2 / wm;
    return b;
}

/* ------------------------------------------------------------ ranges */

/* The ranges of README "Ranges" (fixel/scene.h) evaluated in double on the
 * generated values: 1 inside by more than 2 %, -1 outside by more than
 * 2 % (the loader must refuse), 0 on the border (either is right: the
 * library's bounds are conservative by a few LSB). */
static int range_verdict(const gscene_t *g, const char **why)
{
    camera_d_t c;
    int verdict = 1;
    const double lim = 32000.0, wl = 8192.0;
#define VERDICT(v, lo, hi, what)                                                         \
    do {                                                                                 \
        if ((v) > (hi)) { *why = what; return -1; }                                      \
        if ((v) > (lo)) { *why = what; verdict = 0; }                                    \
    } while (0)
    for (int k = 0; k < 3; k++) {
        VERDICT(fabs(dq(g->eye[k])), wl, wl, "camera eye beyond the world range");
        VERDICT(fabs(dq(g->target[k])), wl, wl, "camera target beyond the world range");
    }
    for (int i = 0; i < g->nlights; i++)
        if (g->lights[i].type != 0)
            for (int k = 0; k < 3; k++)
                VERDICT(fabs(dq(g->lights[i].pos[k])), wl, wl, "light beyond the world range");
    if ((double)g->zfar > 65536.0 * (double)g->znear) {
        *why = "far beyond 65536 * near";
        return -1;
    }
    cam_setup(g, &c);
    double big = g->h > g->w ? (double)g->h / g->w : 1.0;
    VERDICT(c.fy * big, 32767 * 0.98, 32767 * 1.02, "fov too narrow for the image");
    double rows[3][3], off[3];
    for (int k = 0; k < 3; k++) {
        rows[0][k] = c.fx * c.s[k];
        rows[1][k] = c.fy * c.u[k];
        rows[2][k] = c.f[k];
    }
    for (int i = 0; i < 3; i++) {
        off[i] = -(rows[i][0] * c.e[0] + rows[i][1] * c.e[1] + rows[i][2] * c.e[2]);
        VERDICT(fabs(off[i]), lim * 0.98, lim * 1.02, "camera too far from the origin for the fov");
    }
    for (int o = 0; o < g->nobj; o++) {
        const gobj_t *ob = &g->obj[o];
        const gmesh_t *m = &g->mesh[ob->mesh];
        double lo[3] = { 1e300, 1e300, 1e300 }, hi[3] = { -1e300, -1e300, -1e300 }, M[3][3];
        for (int v = 0; v < m->nv; v++)
            for (int k = 0; k < 3; k++) {
                lo[k] = fmin(lo[k], dq(m->pos[v][k]));
                hi[k] = fmax(hi[k], dq(m->pos[v][k]));
            }
        for (int k = 0; k < 3; k++) {   /* columns of R S: images of the scaled axes */
            int32_t e[3] = { 0, 0, 0 };
            double t0[3] = { 0, 0, 0 }, col[3];
            e[k] = Q16_ONE;
            obj_world(ob, e, col);
            obj_world(ob, (const int32_t[3]){ 0, 0, 0 }, t0);
            for (int j = 0; j < 3; j++)
                M[j][k] = col[j] - t0[j];
        }
        double wc[3], we[3];
        for (int j = 0; j < 3; j++) {
            wc[j] = dq(ob->tr[j]);
            we[j] = 0;
            for (int k = 0; k < 3; k++) {
                wc[j] += M[j][k] * (lo[k] + hi[k]) / 2;
                we[j] += fabs(M[j][k]) * (hi[k] - lo[k]) / 2;
            }
            VERDICT(fabs(wc[j]) + we[j], wl * 0.98, wl * 1.02, "object beyond the world range");
        }
        for (int i = 0; i < 3; i++) {
            double cc = off[i], sp = 0;
            for (int j = 0; j < 3; j++) {
                cc += rows[i][j] * wc[j];
                sp += fabs(rows[i][j]) * we[j];
            }
            VERDICT(fabs(cc) + sp, lim * 0.98, lim * 1.02, "object beyond the clip-space range");
        }
    }
#undef VERDICT
    return verdict;
}

/* ------------------------------------------------------------ rendering */

/* Triangles whose smallest screen altitude is below this are "thin". */
#define THIN_PX 2.0

#define GUARD 64
#define GUARD_BYTE 0xA5

typedef struct guarded { unsigned char *raw; size_t n; } guarded_t;

static void *g_alloc(guarded_t *g, size_t n)
{
    g->n = n;
    g->raw = malloc(n + 2 * GUARD + 8);
    if (!g->raw)
        return NULL;
    memset(g->raw, GUARD_BYTE, n + 2 * GUARD + 8);
    return g->raw + GUARD;
}
static int g_intact(const guarded_t *g)
{
    for (size_t i = 0; i < GUARD; i++)
        if (g->raw[i] != GUARD_BYTE || g->raw[GUARD + g->n + i] != GUARD_BYTE)
            return 0;
    return 1;
}

typedef struct out {
    uint8_t *rgb;           /* w * h * 3, decoded */
    uint32_t *ids;          /* w * h */
    int next_y, bad_order, lines;
    fx_format_t format;
    int w, h;
    const uint32_t *id_band;
} out_t;

static int flush(void *ctx, int y0, int lines, const uint8_t *px)
{
    out_t *o = ctx;
    if (y0 != o->next_y || lines < 1 || lines > o->lines || y0 + lines > o->h) {
        o->bad_order = 1;
        return -EIO;
    }
    o->next_y = y0 + lines;
    size_t n = (size_t)lines * (size_t)o->w;
    memcpy(o->ids + (size_t)y0 * (size_t)o->w, o->id_band, n * sizeof *o->ids);
    uint8_t *d = o->rgb + (size_t)y0 * (size_t)o->w * 3;
    if (o->format == FX_FORMAT_RGB888) {
        memcpy(d, px, n * 3);
    } else {
        for (size_t i = 0; i < n; i++) {   /* keep the raw 5/6/5 bits, left aligned */
            unsigned v = (unsigned)px[2 * i] << 8 | px[2 * i + 1];
            d[3 * i] = (uint8_t)(v >> 8 & 0xF8);
            d[3 * i + 1] = (uint8_t)(v >> 3 & 0xFC);
            d[3 * i + 2] = (uint8_t)(v << 3 & 0xF8);
        }
    }
    return 0;
}

/* The render options of the case (every render of a case uses the same). */
static fx_render_opts_t case_opts;

/* Returns fx_render's result; *guards_ok, rows complete and order checked. */
static int render_fx(const fx_scene_t *sc, int band, fx_format_t fmt, int two_buffers, uint8_t *rgb,
                     uint32_t *ids, char *why, size_t whylen)
{
    int w = sc->width, h = sc->height;
    size_t px = (size_t)w * (size_t)band;
    size_t ws = fx_render_work_size(sc);
    guarded_t gl, gl2, gd, gi, gw;
    uint8_t *line = g_alloc(&gl, px * (size_t)fx_format_bpp(fmt));
    uint8_t *line2 = g_alloc(&gl2, px * (size_t)fx_format_bpp(fmt));
    fx_depth_t *depth = g_alloc(&gd, px * sizeof(fx_depth_t));
    uint32_t *idb = g_alloc(&gi, px * sizeof(uint32_t));
    void *work = g_alloc(&gw, ws);
    out_t o = { rgb, ids, 0, 0, band, fmt, w, h, idb };
    int rc = -ENOMEM;

    why[0] = '\0';
    if (ws == 0) {
        snprintf(why, whylen, "fx_render_work_size is 0 for a loaded scene");
        rc = -EINVAL;
    } else if (line && line2 && depth && idb && work) {
        fx_render_opts_t opts = case_opts;
        fx_target_t t = { .line_buf = line, .depth_buf = depth, .band_lines = band, .format = fmt,
                          .flush = flush, .flush_ctx = &o, .id_buf = idb,
                          .line_buf2 = two_buffers ? line2 : NULL };
        rc = fx_render(sc, &opts, work, ws, &t);
        if (rc == 0 && (o.bad_order || o.next_y != h))
            snprintf(why, whylen, "flush: rows out of order or missing (band %d)", band);
        if (!g_intact(&gl) || !g_intact(&gl2) || !g_intact(&gd) || !g_intact(&gi) || !g_intact(&gw))
            snprintf(why, whylen, "write outside a buffer (band %d, %s)", band,
                     fmt == FX_FORMAT_RGB565 ? "rgb565" : "rgb888");
    } else {
        snprintf(why, whylen, "out of memory");
    }
    free(gl.raw);
    free(gl2.raw);
    free(gd.raw);
    free(gi.raw);
    free(gw.raw);
    return rc;
}

/* ------------------------------------------------------------ one case */

enum { F_LOAD, F_REJECT, F_RENDER, F_BUFFER, F_DETERMINISM, F_BANDS, F_RGB565, F_BOUNDS,
       F_ACCURACY, F_COVERAGE, F_REF, F_COUNT };
static const char *const f_names[F_COUNT] = {
    "load", "out-of-range accepted", "render", "buffers", "determinism", "band heights",
    "rgb565", "pixel outside triangle bounds", "accuracy", "coverage", "reference"
};

typedef struct totals {
    long cases, passed, failed, rejected, border, notsup, well, ill;
    long fail_by[F_COUNT];
    long hz_count[HZ_COUNT];
    long pixels_compared, phong_over1, thin_pixels;
    /* cases ill conditioned by exactly one hazard: what that hazard costs */
    long hz1_cases[HZ_COUNT], hz1_pixels[HZ_COUNT], hz1_over1[HZ_COUNT];
    int hz1_max[HZ_COUNT];
    int thin_max;
    int worst_err, worst_err_shading;
    uint64_t worst_seed;
    double worst_cov;
    uint64_t worst_cov_seed;
} totals_t;

typedef struct run_opts {
    const char *out_dir;
    const char *work_dir;
    int verbose;
    int keep;               /* keep every case's files, failed or not */
    FILE *digest;           /* --digest: a line per case, its frames' hash */
} run_opts_t;

/* FNV-1a, 64 bits, over n bytes from h */
static uint64_t fnv1a(uint64_t h, const void *p, size_t n)
{
    const uint8_t *b = p;
    for (size_t i = 0; i < n; i++)
        h = (h ^ b[i]) * 0x100000001b3ull;
    return h;
}

static int copy_file(const char *from, const char *to)
{
    FILE *a = fopen(from, "rb"), *b = a ? fopen(to, "wb") : NULL;
    char buf[8192];
    size_t n;
    int ok = a && b;
    while (ok && (n = fread(buf, 1, sizeof buf, a)) > 0)
        ok = fwrite(buf, 1, n, b) == n;
    if (a)
        fclose(a);
    if (b && fclose(b) != 0)
        ok = 0;
    return ok ? 0 : -1;
}

/* Keep the failing case's files in OUT/SEED. */
static void keep_case(const run_opts_t *ro, const gscene_t *g, uint64_t seed)
{
    char dir[600], from[700], to[700];
    mkdir(ro->out_dir, 0777);
    snprintf(dir, sizeof dir, "%s/%016llx", ro->out_dir, (unsigned long long)seed);
    mkdir(dir, 0777);
    snprintf(from, sizeof from, "%s/case.scene", ro->work_dir);
    snprintf(to, sizeof to, "%s/case.scene", dir);
    copy_file(from, to);
    for (int i = 0; i < g->nmesh; i++) {
        snprintf(from, sizeof from, "%s/mesh%d.obj", ro->work_dir, i);
        snprintf(to, sizeof to, "%s/mesh%d.obj", dir, i);
        copy_file(from, to);
    }
    fprintf(stderr, "  scene: %s/case.scene (fixel-sim %s/case.scene -o out.png)\n", dir, dir);
}

static int case_fail(totals_t *tt, int *failed, int which, uint64_t seed, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
static int case_fail(totals_t *tt, int *failed, int which, uint64_t seed, const char *fmt, ...)
{
    va_list ap;
    tt->fail_by[which]++;
    if (!*failed)
        fprintf(stderr, "\nFAIL case %016llx: ", (unsigned long long)seed);
    else
        fprintf(stderr, "  also: ");
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    *failed = 1;
    return 0;
}

/* The case being run, for a sanitizer report (which ends the process). */
static const gscene_t *current_g;
static uint64_t current_seed;
static const run_opts_t *current_ro;

static void on_death(void)
{
    if (!current_g)
        return;
    fprintf(stderr, "\nFAIL case %016llx: sanitizer report or crash (above)\n",
            (unsigned long long)current_seed);
    keep_case(current_ro, current_g, current_seed);
}

static void on_signal(int sig)
{
    on_death();
    signal(sig, SIG_DFL);
    raise(sig);
}

/* Sanitizer reports end in abort(), so that on_signal keeps the case. */
const char *__ubsan_default_options(void);
const char *__ubsan_default_options(void) { return "print_stacktrace=1:halt_on_error=1:abort_on_error=1"; }
const char *__asan_default_options(void);
const char *__asan_default_options(void) { return "abort_on_error=1:detect_leaks=1"; }

static int run_case(uint64_t seed, const run_opts_t *ro, totals_t *tt)
{
    gscene_t g;
    fx_scene_t sc;
    sim_scene_mem_t mem;
    char path[600], msg[1024], why[200];
    int failed = 0;

    gen_scene(seed, &g);
    current_g = &g;
    current_seed = seed;
    current_ro = ro;
    tt->cases++;
    if (write_case(&g, ro->work_dir, seed) != 0) {
        fprintf(stderr, "fixel-stress: cannot write the case to %s: %s\n", ro->work_dir,
                strerror(errno));
        exit(2);
    }
    snprintf(path, sizeof path, "%s/case.scene", ro->work_dir);
    int lrc = sim_load_scene(path, &sc, &mem, msg, sizeof msg);
    const char *range_why = NULL;
    int verdict = range_verdict(&g, &range_why);
    if (verdict == 0) {
        tt->border++;
        if (lrc != 0) {
            tt->rejected++;
            goto done;
        }
    } else if (verdict < 0 && !g.bad) {
        g.bad = range_why;
    } else if (verdict > 0 && g.bad) {
        g.bad = NULL;   /* the push out of range did not reach the limit */
    }
    if (g.bad) {
        if (lrc == 0)
            case_fail(tt, &failed, F_REJECT, seed, "loaded although %s", g.bad);
        else if (!strstr(msg, "case.scene:") || strstr(msg, "internal"))
            case_fail(tt, &failed, F_REJECT, seed, "refused without a FILE:LINE message: %s", msg);
        else
            tt->rejected++;
        if (lrc == 0)
            sim_scene_free(&mem);
        goto done;
    }
    if (lrc != 0) {
        case_fail(tt, &failed, F_LOAD, seed, "scene inside the ranges refused: %s", msg);
        goto done;
    }
    for (int i = 0; i < HZ_COUNT; i++)
        tt->hz_count[i] += (g.hazards >> i) & 1u;

    int w = sc.width, h = sc.height;
    size_t npx = (size_t)w * (size_t)h;
    uint8_t *rgb[5];
    uint32_t *ids[5];
    int bands[5] = { 1, h > 1 ? 1 + (int)(seed % (uint64_t)h) : 1, h, h, 1 };
    for (int i = 0; i < 5; i++) {
        rgb[i] = malloc(npx * 3);
        ids[i] = malloc(npx * sizeof(uint32_t));
        if (!rgb[i] || !ids[i]) {
            fprintf(stderr, "fixel-stress: out of memory\n");
            exit(2);
        }
    }
    /* the options: the span or the general Phong evaluator, PCF or not */
    fx_render_opts_default(&case_opts);
    case_opts.shade_span = (int)((seed >> 40) & 1u);
    case_opts.shadow_pcf = (int)((seed >> 41) & 1u);
    /* 0: band 1, 1: band B, 2: band h, 3: band h again, 4: RGB565 band B' */
    bands[4] = h > 2 ? 1 + (int)((seed >> 20) % (uint64_t)h) : h;
    int rcs[5];
    bbox_t *bb = NULL;
    for (int i = 0; i < 5; i++) {
        /* render 1 (band B) alternates two line buffers */
        rcs[i] = render_fx(&sc, bands[i], i == 4 ? FX_FORMAT_RGB565 : FX_FORMAT_RGB888, i == 1,
                           rgb[i], ids[i], why, sizeof why);
        if (why[0])
            case_fail(tt, &failed, F_BUFFER, seed, "%s", why);
    }
    if (ro->digest) {
        /* what two builds of the library must agree on: each frame's
         * return code, pixels and triangle IDs */
        uint64_t hsh = 0xcbf29ce484222325ull;
        for (int i = 0; i < 5; i++) {
            hsh = fnv1a(hsh, &rcs[i], sizeof rcs[i]);
            if (rcs[i] != 0)
                continue; /* (a failed frame's rows may never have been written) */
            hsh = fnv1a(hsh, rgb[i], npx * 3);
            hsh = fnv1a(hsh, ids[i], npx * sizeof(uint32_t));
        }
        fprintf(ro->digest, "%016llx %016llx\n", (unsigned long long)seed, (unsigned long long)hsh);
    }
    if (rcs[2] == -ENOTSUP && g.shadows == 1) {
        tt->notsup++;   /* more shadow lights than compiled in: documented */
        goto free_frames;
    }
    for (int i = 0; i < 5; i++)
        if (rcs[i] != 0) {
            case_fail(tt, &failed, F_RENDER, seed, "fx_render returned %d (band %d)", rcs[i], bands[i]);
            goto free_frames;
        }
    if (memcmp(rgb[2], rgb[3], npx * 3) || memcmp(ids[2], ids[3], npx * 4))
        case_fail(tt, &failed, F_DETERMINISM, seed, "two renders of the same frame differ");
    for (int i = 0; i < 2; i++)
        if (memcmp(rgb[i], rgb[2], npx * 3) || memcmp(ids[i], ids[2], npx * 4)) {
            size_t p = 0;
            while (p < npx && !memcmp(rgb[i] + 3 * p, rgb[2] + 3 * p, 3) && ids[i][p] == ids[2][p])
                p++;
            case_fail(tt, &failed, F_BANDS, seed, "band %d differs from band %d at pixel (%zu, %zu)",
                      bands[i], h, p % (size_t)w, p / (size_t)w);
        }
    for (size_t p = 0; p < npx; p++) {
        static const uint8_t mask[3] = { 0xF8, 0xFC, 0xF8 };
        int bad = ids[4][p] != ids[2][p];
        for (int k = 0; k < 3; k++)
            bad |= rgb[4][3 * p + k] != (rgb[2][3 * p + k] & mask[k]);
        if (bad) {
            case_fail(tt, &failed, F_RGB565, seed, "RGB565 pixel (%zu, %zu) is not the RGB888 one truncated",
                      p % (size_t)w, p / (size_t)w);
            break;
        }
    }

    /* screen bounds per triangle */
    {
        camera_d_t cam;
        size_t ntri = 0;
        for (int o = 0; o < g.nobj; o++)
            ntri += (size_t)g.mesh[g.obj[o].mesh].nt;
        bb = malloc((ntri + 1) * sizeof *bb);
        double *tol = malloc((ntri + 1) * sizeof *tol);
        if (!bb || !tol) {
            fprintf(stderr, "fixel-stress: out of memory\n");
            exit(2);
        }
        cam_setup(&g, &cam);
        size_t k = 0;
        for (int o = 0; o < g.nobj; o++) {
            const gmesh_t *m = &g.mesh[g.obj[o].mesh];
            for (int t = 0; t < m->nt; t++, k++) {
                double wp[3][3];
                for (int c = 0; c < 3; c++)
                    obj_world(&g.obj[o], m->pos[m->tri[t][c]], wp[c]);
                bb[k] = tri_bbox(&cam, wp, &tol[k]);
            }
        }
        for (size_t p = 0; p < npx; p++) {
            uint32_t id = ids[2][p] & FX_ID_MASK;
            if (id == 0)
                continue;
            double x = (double)(p % (size_t)w) + 0.5, y = (double)(p / (size_t)w) + 0.5;
            if (id > ntri) {
                case_fail(tt, &failed, F_BOUNDS, seed, "pixel (%.0f, %.0f) has triangle ID %u of %zu",
                          x - 0.5, y - 0.5, id, ntri);
                break;
            }
            const bbox_t *b = &bb[id - 1];
            double e = tol[id - 1];
            if (b->empty || x < b->x0 - e || x > b->x1 + e || y < b->y0 - e || y > b->y1 + e) {
                case_fail(tt, &failed, F_BOUNDS, seed,
                          "pixel (%.0f, %.0f) drawn by triangle %u outside its bounds "
                          "[%.2f, %.2f] x [%.2f, %.2f] (+-%.2f)%s",
                          x - 0.5, y - 0.5, id - 1, b->x0, b->x1, b->y0, b->y1, e,
                          b->empty ? " (entirely behind the near plane)" : "");
                break;
            }
        }
        free(tol);
    }

    /* against the reference */
    {
        unsigned ill_mask = HZ_NEAR | HZ_HUGE_TRI | HZ_DEGEN | HZ_NORMALS | HZ_LIGHT_ON | HZ_ATTEN |
                            HZ_SHINY | HZ_GRAZING | HZ_CAMLIMIT | HZ_SHADOWS | HZ_SCALE;
        int well = (g.hazards & ill_mask) == 0;
        ref_scene_t rs;
        ref_error_t re;
        ref_frame_t rf;
        if (ref_scene_load(path, &rs, &re) != 0) {
            case_fail(tt, &failed, F_REF, seed, "fixel-ref cannot read a scene fixel read: %s", re.message);
            goto free_frames;
        }
        ref_render_opts_t ro2 = { -1 };
        if (ref_render(&rs, &ro2, &rf, &re) != 0) {
            case_fail(tt, &failed, F_REF, seed, "fixel-ref failed: %s", re.message);
            ref_scene_free(&rs);
            goto free_frames;
        }
        well ? tt->well++ : tt->ill++;
        size_t covered = 0, covdiff = 0, same[3] = { 0, 0, 0 }, over1[3] = { 0, 0, 0 }, thin_px = 0;
        int thin_max = 0;
        int maxe[3] = { 0, 0, 0 };
        /* the shading of each global triangle */
        size_t ntri = 0;
        int *tshade = malloc(((size_t)g.nobj * MAXT + 1) * sizeof *tshade);
        for (int o = 0; o < g.nobj; o++)
            for (int t = 0; t < g.mesh[g.obj[o].mesh].nt; t++)
                tshade[ntri++] = g.obj[o].shading;
        for (size_t p = 0; p < npx; p++) {
            uint32_t a = ids[2][p] & FX_ID_MASK, b = rf.ids[p];
            if (a || b)
                covered++;
            if (a != b) {
                covdiff++;
                continue;
            }
            if (!a)
                continue;
            int sh = tshade[a - 1], e = 0;
            for (int k = 0; k < 3; k++) {
                int d = abs((int)rgb[2][3 * p + k] - (int)rf.rgb[3 * p + k]);
                if (d > e)
                    e = d;
            }
            if (bb[a - 1].alt < THIN_PX) {
                /* a thin triangle: snapping its vertices by up to 2^-9 px
                 * moves its barycentrics by 2^-9 / altitude, so Gouraud and
                 * Phong attributes are not bounded there; counted apart */
                thin_px++;
                if (e > thin_max)
                    thin_max = e;
                continue;
            }
            same[sh]++;
            over1[sh] += e > 1;
            if (e > maxe[sh])
                maxe[sh] = e;
        }
        free(tshade);
        ref_frame_free(&rf);
        ref_scene_free(&rs);
        if (!well && (g.hazards & (g.hazards - 1)) == 0) {
            int hz = 0;
            while (!((g.hazards >> hz) & 1u))
                hz++;
            tt->hz1_cases[hz]++;
            tt->hz1_pixels[hz] += (long)(same[0] + same[1] + same[2]);
            tt->hz1_over1[hz] += (long)(over1[0] + over1[1] + over1[2]);
            for (int sh = 0; sh < 3; sh++)
                if (maxe[sh] > tt->hz1_max[hz])
                    tt->hz1_max[hz] = maxe[sh];
        }
        if (well) {
            tt->thin_pixels += (long)thin_px;
            if (thin_max > tt->thin_max)
                tt->thin_max = thin_max;
            tt->pixels_compared += (long)(same[0] + same[1] + same[2]);
            tt->phong_over1 += (long)over1[2];
            for (int sh = 0; sh < 3; sh++)
                if (maxe[sh] > tt->worst_err) {
                    tt->worst_err = maxe[sh];
                    tt->worst_err_shading = sh;
                    tt->worst_seed = seed;
                }
            double cov = covered >= 100 ? (double)covdiff / (double)covered : 0;
            if (cov > tt->worst_cov) {
                tt->worst_cov = cov;
                tt->worst_cov_seed = seed;
            }
            if (maxe[0] > 1 || maxe[1] > 1)
                case_fail(tt, &failed, F_ACCURACY, seed,
                          "same-coverage error %d LSB flat, %d LSB gouraud (bound 1)", maxe[0], maxe[1]);
            if (over1[2] > (size_t)(0.005 * (double)same[2]) + 1)
                case_fail(tt, &failed, F_ACCURACY, seed,
                          "phong: %zu of %zu same-coverage pixels over 1 LSB, max %d (bound 0.5 %% + 1)",
                          over1[2], same[2], maxe[2]);
            if (covdiff > covered / 100 + 16)
                case_fail(tt, &failed, F_COVERAGE, seed, "coverage differs on %zu of %zu covered pixels",
                          covdiff, covered);
        }
        if (ro->verbose)
            fprintf(stderr, "case %016llx: %dx%d hz 0x%x %s max err %d/%d/%d cov %zu/%zu\n",
                    (unsigned long long)seed, w, h, g.hazards, well ? "well" : "ill", maxe[0],
                    maxe[1], maxe[2], covdiff, covered);
    }

free_frames:
    free(bb);
    for (int i = 0; i < 5; i++) {
        free(rgb[i]);
        free(ids[i]);
    }
    sim_scene_free(&mem);
done:
    current_g = NULL;
    if (failed) {
        tt->failed++;
        keep_case(ro, &g, seed);
    } else {
        tt->passed++;
        if (ro->keep)
            keep_case(ro, &g, seed);
    }
    return failed;
}

/* ------------------------------------------------------------ main */

static const char usage_text[] =
    "usage: fixel-stress [options]\n"
    "Render random scenes from a seed and check fixel's invariants and its\n"
    "accuracy against fixel-ref (see tests/stress/stress.c for every check).\n"
    "  --cases N      number of cases (default 1000)\n"
    "  --seed S       run seed (default 1); case i has seed splitmix64(S + i)\n"
    "  --case SEED    run the one case with this case seed (hex, as printed)\n"
    "  --out DIR      where failing cases are kept (default build/stress-fail)\n"
    "  --keep         keep passing cases there too\n"
    "  --digest FILE  write a line per rendered case to FILE: its seed and a\n"
    "                 hash of its frames (return codes, pixels, triangle IDs),\n"
    "                 for comparing two builds of the library (make test:\n"
    "                 the Cortex-M0 arithmetic against the host's)\n"
    "  --progress     draw the progress bar even when stderr is not a terminal\n"
    "  --no-progress  never draw it\n"
    "  --verbose      one line per case\n"
    "  -h, --help     this text\n"
    "Exit status: 0 when every case passed, 1 on any failure, 2 on bad usage.\n";

static void progress(long done, long total, long fails)
{
    int width = 40, fill = total ? (int)(done * width / total) : width;
    fprintf(stderr, "\r[");
    for (int i = 0; i < width; i++)
        fputc(i < fill ? '#' : '.', stderr);
    fprintf(stderr, "] %ld/%ld cases, %ld failed", done, total, fails);
    fflush(stderr);
}

int main(int argc, char **argv)
{
    long ncases = 1000;
    uint64_t run_seed = 1, one_case = 0;
    int have_case = 0, bar = isatty(2), verbose = 0, keep = 0;
    const char *out_dir = "build/stress-fail";
    const char *digest_path = NULL;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        char *end = NULL;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(usage_text, stdout);
            return 0;
        } else if (!strcmp(a, "--progress")) {
            bar = 1;
        } else if (!strcmp(a, "--no-progress")) {
            bar = 0;
        } else if (!strcmp(a, "--verbose")) {
            verbose = 1;
        } else if (!strcmp(a, "--keep")) {
            keep = 1;
        } else if (v && !strcmp(a, "--cases")) {
            ncases = strtol(v, &end, 10);
            if (*end || ncases < 1) {
                fprintf(stderr, "fixel-stress: --cases needs a positive number, not '%s'\n", v);
                return 2;
            }
            i++;
        } else if (v && !strcmp(a, "--seed")) {
            run_seed = strtoull(v, &end, 0);
            if (*end) {
                fprintf(stderr, "fixel-stress: bad --seed '%s'\n", v);
                return 2;
            }
            i++;
        } else if (v && !strcmp(a, "--case")) {
            one_case = strtoull(v, &end, 16);
            if (*end) {
                fprintf(stderr, "fixel-stress: bad --case '%s' (hex)\n", v);
                return 2;
            }
            have_case = 1;
            i++;
        } else if (v && !strcmp(a, "--out")) {
            out_dir = v;
            i++;
        } else if (v && !strcmp(a, "--digest")) {
            digest_path = v;
            i++;
        } else {
            fprintf(stderr, "fixel-stress: unknown option or missing value '%s'\nTry 'fixel-stress --help'.\n", a);
            return 2;
        }
    }

    char work_dir[] = "/tmp/fixel-stress.XXXXXX";
    const char *tmpdir = getenv("TMPDIR");
    char work_buf[512];
    char *wd;
    if (tmpdir && *tmpdir && strlen(tmpdir) < 400) {
        snprintf(work_buf, sizeof work_buf, "%s/fixel-stress.XXXXXX", tmpdir);
        wd = mkdtemp(work_buf);
    } else {
        wd = mkdtemp(work_dir);
    }
    if (!wd) {
        fprintf(stderr, "fixel-stress: cannot create a work directory: %s\n", strerror(errno));
        return 2;
    }
    /* the digest goes to FILE.tmp, renamed to FILE when every case ran */
    char digest_tmp[4096];
    FILE *digest = NULL;
    if (digest_path) {
        if (strlen(digest_path) > sizeof digest_tmp - 5) {
            fprintf(stderr, "fixel-stress: --digest path too long\n");
            rmdir(wd);
            return 2;
        }
        snprintf(digest_tmp, sizeof digest_tmp, "%s.tmp", digest_path);
        digest = fopen(digest_tmp, "w");
        if (!digest) {
            fprintf(stderr, "fixel-stress: cannot write %s: %s\n", digest_tmp, strerror(errno));
            rmdir(wd);
            return 2;
        }
    }
    run_opts_t ro = { out_dir, wd, verbose, keep, digest };
#ifdef HAVE_SANITIZER_CALLBACK
    __sanitizer_set_death_callback(on_death);
#endif
    signal(SIGABRT, on_signal);
    signal(SIGSEGV, on_signal);
    signal(SIGFPE, on_signal);
    totals_t tt;
    memset(&tt, 0, sizeof tt);

    if (have_case) {
        ncases = 1;
        run_case(one_case, &ro, &tt);
    } else {
        for (long i = 0; i < ncases; i++) {
            run_case(splitmix64(run_seed + (uint64_t)i), &ro, &tt);
            if (bar && (i % 16 == 0 || i == ncases - 1))
                progress(i + 1, ncases, tt.failed);
        }
        if (bar)
            fputc('\n', stderr);
    }
    char p[600];
    snprintf(p, sizeof p, "%s/case.scene", wd);
    remove(p);
    for (int i = 0; i < MAXMESH; i++) {
        snprintf(p, sizeof p, "%s/mesh%d.obj", wd, i);
        remove(p);
    }
    rmdir(wd);
    if (digest) {
        int bad = ferror(digest);
        errno = 0;
        bad |= fclose(digest) != 0;
        if (bad || rename(digest_tmp, digest_path) != 0) {
            fprintf(stderr, "fixel-stress: cannot write %s: %s\n", digest_path,
                    errno ? strerror(errno) : "write error");
            remove(digest_tmp);
            return 2;
        }
    }

    static const char *const shade[] = { "flat", "gouraud", "phong" };
    printf("stress: %ld cases (run seed %llu), %ld failed\n", tt.cases, (unsigned long long)run_seed,
           tt.failed);
    printf("stress: %ld compared with fixel-ref as well conditioned, %ld ill conditioned (invariants only), "
           "%ld out-of-range scenes refused at load (%ld within 2 %% of a range limit), %ld refused with -ENOTSUP\n",
           tt.well, tt.ill, tt.rejected, tt.border, tt.notsup);
    printf("stress: hazards:");
    for (int i = 0; i < HZ_COUNT; i++)
        printf(" %s %ld%s", hz_names[i], tt.hz_count[i], i + 1 < HZ_COUNT ? "," : "\n");
    printf("stress: well conditioned: %ld same-coverage pixels, worst error %d LSB (%s, case %016llx), "
           "phong pixels over 1 LSB %ld, worst coverage difference %.3f %% (of >= 100 covered pixels; case %016llx)\n",
           tt.pixels_compared, tt.worst_err, shade[tt.worst_err_shading],
           (unsigned long long)tt.worst_seed, tt.phong_over1, 100 * tt.worst_cov, (unsigned long long)tt.worst_cov_seed);
    printf("stress: well conditioned: %ld same-coverage pixels of triangles thinner than %.0f px "
           "(not bounded), worst error there %d LSB\n", tt.thin_pixels, THIN_PX, tt.thin_max);
    printf("stress: ill conditioned by one hazard (same-coverage pixels, thin triangles apart):");
    for (int i = 0; i < HZ_COUNT; i++)
        if (tt.hz1_cases[i])
            printf(" %s: %ld cases, %.3f %% over 1 LSB, max %d LSB;", hz_names[i], tt.hz1_cases[i],
                   tt.hz1_pixels[i] ? 100.0 * (double)tt.hz1_over1[i] / (double)tt.hz1_pixels[i] : 0.0,
                   tt.hz1_max[i]);
    printf("\n");
    if (tt.failed) {
        printf("stress: failures by check:");
        for (int i = 0; i < F_COUNT; i++)
            if (tt.fail_by[i])
                printf(" %s %ld", f_names[i], tt.fail_by[i]);
        printf("\n");
    }
    printf("%ld passed, %ld failed\n", tt.passed, tt.failed);
    return tt.failed ? 1 : 0;
}
