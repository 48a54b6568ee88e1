/*
 * fixel-meshgen: writes the test and demo meshes of fixel as Wavefront OBJ.
 *
 *   fixel-meshgen sphere [--segments N] [--rings N] [--radius R] -o FILE.obj
 *   fixel-meshgen torus  [--major R] [--minor r] [--segments N] [--sides N] -o FILE.obj
 *   fixel-meshgen cube   [--size S] -o FILE.obj
 *   fixel-meshgen plane  [--size S] [--divisions N] -o FILE.obj
 *
 * A host tool: it runs on the build machine, never on the target, so it
 * uses double precision and the heap. It does not link the library.
 *
 * CONVENTIONS
 *   Space: right-handed, y up, as SCENE-FORMAT.md. Shapes are centred on
 *   the origin; the torus and the plane lie in the xz plane (axis +y).
 *   Angles: longitude u runs from +x toward +z; sphere colatitude from +y
 *   (north pole) to -y; the torus tube angle from the outside of the ring
 *   toward +y. Every angle is an exact fraction of a turn (see turn_cos_sin).
 *   Winding: front faces counter-clockwise seen from outside (OpenGL), that
 *   is cross(b - a, c - a) points out of the solid. check_mesh() proves it
 *   for every face against the face's vertex normals before anything is
 *   written, on the rounded values a reader will parse.
 *   Normals: analytic, unit length, one per vertex for the smooth shapes
 *   (index == vertex index), one per face for the cube and the plane.
 *   Output: "%.9f" coordinates with negative zero written as zero, LF line
 *   ends, no timestamps or paths in the header: the same arguments give the
 *   same bytes. The header records the canonical command (every parameter,
 *   defaults included), so it also tells how to regenerate the file.
 *   Portability of the bytes: sin and cos are only ever called on [0, pi/4]
 *   and the rest follows by symmetry, so symmetric vertices are exactly
 *   symmetric. Across machines, the 9-decimal rounding absorbs ulp-level
 *   differences of libm (or of an fma contraction, which GCC does not do
 *   under the Makefile's -std=c11) unless a value lies within an ulp of a
 *   rounding boundary; tools/gen-meshes.sh --check tells.
 *
 * Errors (bad number, value out of range, unknown shape or option, missing
 * -o, unwritable path) print "fixel-meshgen: ..." on stderr and exit 1. The
 * mesh is written to FILE.tmp and renamed to FILE only when complete, so a
 * failed run leaves no FILE (and no FILE.tmp).
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MG_PROG "fixel-meshgen"

/* Counts: every N is at most MG_MAX_N, so the largest mesh is a torus or a
 * plane of 2 * 512 * 512 = 524288 triangles; all counts and 1-based indices
 * fit an int with a wide margin (and the 8 * num of turn_cos_sin a long). */
#define MG_MAX_N 512
/* Lengths: 9 decimals are written, so 0.001 still has 6 significant digits;
 * 1000 keeps every coordinate far inside Q16.16 (|x| < 32768) after any
 * sane scene scale. */
#define MG_MIN_LEN 0.001
#define MG_MAX_LEN 1000.0

/* check_mesh tolerances. Unit normals: the 9-decimal rounding moves a unit
 * vector's length by at most sqrt(3) * 0.5e-9, well inside 1e-8. */
#define MG_UNIT_TOL 1e-8

/* C11 has no M_PI. */
#define MG_PI 3.14159265358979323846

typedef struct mg_vec3 {
    double x, y, z;
} mg_vec3_t;

typedef struct mg_face {
    int v[3];   /* 0-based position indices */
    int n[3];   /* 0-based normal indices */
} mg_face_t;

typedef struct mg_mesh {
    mg_vec3_t *pos;
    mg_vec3_t *nrm;
    mg_face_t *face;
    int npos, nnrm, nface;          /* filled so far */
    int cap_pos, cap_nrm, cap_face; /* exact counts from the shape's formula */
} mg_mesh_t;

/* Every shape parameter; each shape reads its own. */
typedef struct mg_params {
    long segments, rings, sides, divisions;
    double radius, major, minor, size;
} mg_params_t;

typedef enum mg_kind {
    MG_INT,
    MG_LEN
} mg_kind_t;

typedef enum mg_param_id {
    P_SEGMENTS,
    P_RINGS,
    P_SIDES,
    P_DIVISIONS,
    P_RADIUS,
    P_MAJOR,
    P_MINOR,
    P_SIZE,
    P_COUNT
} mg_param_id_t;

typedef struct mg_option {
    const char *name;   /* without the leading "--" */
    mg_kind_t kind;
    long imin, imax;    /* MG_INT range */
    const char *help;
} mg_option_t;

static const mg_option_t mg_options[P_COUNT] = {
    [P_SEGMENTS]  = { "segments", MG_INT, 3, MG_MAX_N, "divisions around the y axis" },
    [P_RINGS]     = { "rings", MG_INT, 2, MG_MAX_N, "latitude bands, pole to pole" },
    [P_SIDES]     = { "sides", MG_INT, 3, MG_MAX_N, "divisions around the tube" },
    [P_DIVISIONS] = { "divisions", MG_INT, 1, MG_MAX_N, "cells along each edge" },
    [P_RADIUS]    = { "radius", MG_LEN, 0, 0, "sphere radius" },
    [P_MAJOR]     = { "major", MG_LEN, 0, 0, "ring radius: axis to tube centre" },
    [P_MINOR]     = { "minor", MG_LEN, 0, 0, "tube radius, less than --major" },
    [P_SIZE]      = { "size", MG_LEN, 0, 0, "edge length" },
};

typedef struct mg_shape mg_shape_t;
struct mg_shape {
    const char *name;
    const char *summary;
    const char *counts;                 /* the count formulas, for --help */
    mg_param_id_t opts[4];
    int nopts;
    mg_params_t defaults;
    const char *(*validate)(const mg_params_t *p);  /* NULL or an error */
    void (*size)(const mg_params_t *p, int *npos, int *nnrm, int *nface);
    void (*build)(mg_mesh_t *m, const mg_params_t *p);
    void (*describe)(char *buf, size_t n, const mg_params_t *p);
};

/* ---------------------------------------------------------------- numbers */

/* The text a coordinate is written as: "%.9f", and "-0.000000000" (a tiny
 * negative value, or -0.0) becomes "0.000000000" so that the output does not
 * depend on the sign of a rounding error. */
static void format_coord(char *buf, size_t n, double x)
{
    snprintf(buf, n, "%.9f", x);
    if (buf[0] == '-' && strspn(buf + 1, "0.") == strlen(buf + 1))
        memmove(buf, buf + 1, strlen(buf));
}

/* The value a reader gets back from the written text. */
static double quantise(double x)
{
    char buf[64];

    format_coord(buf, sizeof buf, x);
    return strtod(buf, NULL);
}

/* Shortest "%.*g" text that reads back as x: for the header, so that
 * "--minor 0.35" is recorded as 0.35, not 0.350000000000000. */
static void format_param(char *buf, size_t n, double x)
{
    int prec;

    for (prec = 1; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, x);
        if (strtod(buf, NULL) == x)
            return;
    }
}

/* cos and sin of num/den of a full turn, den > 0.
 * The angle is split into an octant (eighth of a turn) and an offset
 * a in [0, pi/4]: even octants measure a from their start, odd octants back
 * from their end. Angles that mirror each other about a multiple of pi/4
 * thus use the same a and get exactly mirrored results, and multiples of a
 * quarter turn give exact 0 and +-1. */
static void turn_cos_sin(long num, long den, double *c, double *s)
{
    long k, oct, rem;
    double a, ca, sa;

    num %= den;
    if (num < 0)
        num += den;
    k = 8 * num;            /* eighths of a turn, scaled by den */
    oct = k / den;          /* 0..7 */
    rem = k % den;          /* offset into the octant, units of 1/(8 den) turn */
    if (oct % 2 != 0)
        rem = den - rem;    /* odd octants: measured back from their end */
    a = (double)rem * (MG_PI / 4.0) / (double)den;
    ca = cos(a);
    sa = sin(a);
    switch (oct) {
    case 0: *c = ca;  *s = sa;  break;  /* a            */
    case 1: *c = sa;  *s = ca;  break;  /* pi/2 - a     */
    case 2: *c = -sa; *s = ca;  break;  /* pi/2 + a     */
    case 3: *c = -ca; *s = sa;  break;  /* pi - a       */
    case 4: *c = -ca; *s = -sa; break;  /* pi + a       */
    case 5: *c = -sa; *s = -ca; break;  /* 3 pi/2 - a   */
    case 6: *c = sa;  *s = -ca; break;  /* 3 pi/2 + a   */
    default: *c = ca; *s = -sa; break;  /* 2 pi - a     */
    }
}

/* ------------------------------------------------------------------- mesh */

static int mesh_alloc(mg_mesh_t *m, int npos, int nnrm, int nface)
{
    memset(m, 0, sizeof *m);
    m->pos = malloc((size_t)npos * sizeof *m->pos);
    m->nrm = malloc((size_t)nnrm * sizeof *m->nrm);
    m->face = malloc((size_t)nface * sizeof *m->face);
    if (!m->pos || !m->nrm || !m->face)
        return -1;
    m->cap_pos = npos;
    m->cap_nrm = nnrm;
    m->cap_face = nface;
    return 0;
}

static void mesh_free(mg_mesh_t *m)
{
    free(m->pos);
    free(m->nrm);
    free(m->face);
    memset(m, 0, sizeof *m);
}

/* Overrunning the formula's count is a bug in this file, not bad input. */
static void overrun(const char *what)
{
    fprintf(stderr, MG_PROG ": internal error: more %s than the formula says\n", what);
    exit(1);
}

/* Positions and normals are stored as they will be read back. */
static void add_pos(mg_mesh_t *m, double x, double y, double z)
{
    if (m->npos >= m->cap_pos)
        overrun("vertices");
    m->pos[m->npos].x = quantise(x);
    m->pos[m->npos].y = quantise(y);
    m->pos[m->npos].z = quantise(z);
    m->npos++;
}

static void add_nrm(mg_mesh_t *m, double x, double y, double z)
{
    double len = sqrt(x * x + y * y + z * z);

    if (m->nnrm >= m->cap_nrm)
        overrun("normals");
    m->nrm[m->nnrm].x = quantise(x / len);
    m->nrm[m->nnrm].y = quantise(y / len);
    m->nrm[m->nnrm].z = quantise(z / len);
    m->nnrm++;
}

/* Triangle a, b, c (0-based) with normals na, nb, nc. */
static void add_tri(mg_mesh_t *m, int a, int b, int c, int na, int nb, int nc)
{
    mg_face_t *f;

    if (m->nface >= m->cap_face)
        overrun("triangles");
    f = &m->face[m->nface++];
    f->v[0] = a;
    f->v[1] = b;
    f->v[2] = c;
    f->n[0] = na;
    f->n[1] = nb;
    f->n[2] = nc;
}

/* Triangle whose normal indices equal its vertex indices (smooth shapes). */
static void add_tri_smooth(mg_mesh_t *m, int a, int b, int c)
{
    add_tri(m, a, b, c, a, b, c);
}

static mg_vec3_t v3_sub(mg_vec3_t a, mg_vec3_t b)
{
    mg_vec3_t r = { a.x - b.x, a.y - b.y, a.z - b.z };
    return r;
}

static mg_vec3_t v3_cross(mg_vec3_t a, mg_vec3_t b)
{
    mg_vec3_t r = { a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x };
    return r;
}

static double v3_dot(mg_vec3_t a, mg_vec3_t b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

/* The proof that the mesh is what the header says: counts equal the
 * formula, indices in range, normals unit, every triangle non-degenerate and
 * wound so that its geometric normal cross(b - a, c - a) lies in the same
 * hemisphere as each of its three vertex normals (counter-clockwise seen
 * from the side the normals point to, i.e. from outside). Returns 0, or -1
 * after printing what is wrong. */
static int check_mesh(const mg_mesh_t *m, const char *shape)
{
    int i, k;

    if (m->npos != m->cap_pos || m->nnrm != m->cap_nrm || m->nface != m->cap_face) {
        fprintf(stderr, MG_PROG ": %s: internal error: built %d vertices, %d normals, "
                "%d triangles; the formula says %d, %d, %d\n", shape, m->npos, m->nnrm,
                m->nface, m->cap_pos, m->cap_nrm, m->cap_face);
        return -1;
    }
    for (i = 0; i < m->nnrm; i++) {
        double len = sqrt(v3_dot(m->nrm[i], m->nrm[i]));

        if (!(fabs(len - 1.0) <= MG_UNIT_TOL)) {
            fprintf(stderr, MG_PROG ": %s: internal error: normal %d has length %.12f\n",
                    shape, i + 1, len);
            return -1;
        }
    }
    for (i = 0; i < m->nface; i++) {
        const mg_face_t *f = &m->face[i];
        mg_vec3_t g;
        double glen;

        for (k = 0; k < 3; k++) {
            if (f->v[k] < 0 || f->v[k] >= m->npos || f->n[k] < 0 || f->n[k] >= m->nnrm) {
                fprintf(stderr, MG_PROG ": %s: internal error: triangle %d has an index "
                        "out of range\n", shape, i + 1);
                return -1;
            }
        }
        g = v3_cross(v3_sub(m->pos[f->v[1]], m->pos[f->v[0]]),
                     v3_sub(m->pos[f->v[2]], m->pos[f->v[0]]));
        glen = sqrt(v3_dot(g, g));
        if (!(glen > 0.0)) {
            fprintf(stderr, MG_PROG ": %s: triangle %d (f %d %d %d) is degenerate after "
                    "rounding to 9 decimals; use fewer divisions or a larger size\n",
                    shape, i + 1, f->v[0] + 1, f->v[1] + 1, f->v[2] + 1);
            return -1;
        }
        for (k = 0; k < 3; k++) {
            double d = v3_dot(g, m->nrm[f->n[k]]) / glen;

            if (!(d > 0.0)) {
                fprintf(stderr, MG_PROG ": %s: internal error: triangle %d (f %d//%d "
                        "%d//%d %d//%d) is wound against its normal %d "
                        "(cos = %.6f): not counter-clockwise seen from outside\n",
                        shape, i + 1, f->v[0] + 1, f->n[0] + 1, f->v[1] + 1, f->n[1] + 1,
                        f->v[2] + 1, f->n[2] + 1, f->n[k] + 1, d);
                return -1;
            }
        }
    }
    return 0;
}

/* ----------------------------------------------------------------- shapes */

/* UV sphere. Vertex 0 is the north pole (0, R, 0), then rings 1..rings-1 of
 * `segments` vertices from north to south (no duplicated seam), then the
 * south pole. The polar bands are triangle fans around the single pole
 * vertex, the others are split quads: the layout of the peer sphere.
 * Vertices 2 + S (R - 1), triangles 2 S (R - 1). */
static void sphere_size(const mg_params_t *p, int *npos, int *nnrm, int *nface)
{
    int s = (int)p->segments, r = (int)p->rings;

    *npos = 2 + s * (r - 1);
    *nnrm = *npos;
    *nface = 2 * s * (r - 1);
}

static void sphere_build(mg_mesh_t *m, const mg_params_t *p)
{
    long s = p->segments, r = p->rings;
    double rad = p->radius;
    long ring, j;
    int south;

    add_pos(m, 0.0, rad, 0.0);
    add_nrm(m, 0.0, 1.0, 0.0);
    for (ring = 1; ring < r; ring++) {
        double ct, st;

        turn_cos_sin(ring, 2 * r, &ct, &st);    /* colatitude pi ring / r */
        for (j = 0; j < s; j++) {
            double cu, su;

            turn_cos_sin(j, s, &cu, &su);
            add_pos(m, rad * st * cu, rad * ct, rad * st * su);
            add_nrm(m, st * cu, ct, st * su);
        }
    }
    south = m->npos;
    add_pos(m, 0.0, -rad, 0.0);
    add_nrm(m, 0.0, -1.0, 0.0);

    /* Index of vertex j (mod s) of ring 1..r-1. */
#define RING(ring_, j_) (1 + (int)(((ring_) - 1) * s + ((j_) % s)))
    for (j = 0; j < s; j++)
        add_tri_smooth(m, 0, RING(1, j + 1), RING(1, j));
    for (ring = 1; ring + 1 < r; ring++) {
        for (j = 0; j < s; j++) {
            int a = RING(ring, j), b = RING(ring, j + 1);
            int c = RING(ring + 1, j + 1), d = RING(ring + 1, j);

            add_tri_smooth(m, a, b, c);
            add_tri_smooth(m, a, c, d);
        }
    }
    for (j = 0; j < s; j++)
        add_tri_smooth(m, south, RING(r - 1, j), RING(r - 1, j + 1));
#undef RING
}

static void sphere_describe(char *buf, size_t n, const mg_params_t *p)
{
    char rad[32];

    format_param(rad, sizeof rad, p->radius);
    snprintf(buf, n, "UV sphere, radius %s, %ld segments x %ld rings, poles as single "
             "vertices with triangle fans", rad, p->segments, p->rings);
}

/* Torus around the y axis: vertex (i, j) = i * sides + j, i around the ring
 * (u), j around the tube (v, 0 = outermost, rising toward +y):
 *   p = ((R + r cos v) cos u, r sin v, (R + r cos v) sin u),
 *   n = (cos v cos u, sin v, cos v sin u).
 * Vertices S T, triangles 2 S T. */
static void torus_size(const mg_params_t *p, int *npos, int *nnrm, int *nface)
{
    int s = (int)p->segments, t = (int)p->sides;

    *npos = s * t;
    *nnrm = *npos;
    *nface = 2 * s * t;
}

static void torus_build(mg_mesh_t *m, const mg_params_t *p)
{
    long s = p->segments, t = p->sides;
    long i, j;

    for (i = 0; i < s; i++) {
        double cu, su;

        turn_cos_sin(i, s, &cu, &su);
        for (j = 0; j < t; j++) {
            double cv, sv, w;

            turn_cos_sin(j, t, &cv, &sv);
            w = p->major + p->minor * cv;
            add_pos(m, w * cu, p->minor * sv, w * su);
            add_nrm(m, cv * cu, sv, cv * su);
        }
    }
    /* At u = v = 0 the step in u is +z and the step in v is +y: outward +x
     * is cross(dv, du), so each quad runs (i,j) -> (i,j+1) -> (i+1,j+1). */
#define TV(i_, j_) ((int)((((i_) % s) * t) + ((j_) % t)))
    for (i = 0; i < s; i++) {
        for (j = 0; j < t; j++) {
            int a = TV(i, j), b = TV(i + 1, j), c = TV(i + 1, j + 1), d = TV(i, j + 1);

            add_tri_smooth(m, a, d, c);
            add_tri_smooth(m, a, c, b);
        }
    }
#undef TV
}

static const char *torus_validate(const mg_params_t *p)
{
    if (!(p->minor < p->major))
        return "--minor must be less than --major (the tube would pass through the axis)";
    return NULL;
}

static void torus_describe(char *buf, size_t n, const mg_params_t *p)
{
    char maj[32], min[32];

    format_param(maj, sizeof maj, p->major);
    format_param(min, sizeof min, p->minor);
    snprintf(buf, n, "torus around the y axis, major radius %s, minor radius %s, "
             "%ld segments x %ld sides", maj, min, p->segments, p->sides);
}

/* Cube of edge `size`: 4 vertices per face so that each face has its own
 * normal (flat shading with any shading mode). Face k has normal n and two
 * in-plane axes u, v with cross(u, v) = n; its corners run -u-v, +u-v, +u+v,
 * -u+v (counter-clockwise seen from n). 24 vertices, 6 normals, 12 triangles. */
static void cube_size(const mg_params_t *p, int *npos, int *nnrm, int *nface)
{
    (void)p;
    *npos = 24;
    *nnrm = 6;
    *nface = 12;
}

static void cube_build(mg_mesh_t *m, const mg_params_t *p)
{
    static const signed char axes[6][3][3] = {
        /*  n            u            v       */
        { { 1, 0, 0 },  { 0, 1, 0 }, { 0, 0, 1 } },   /* +x */
        { { -1, 0, 0 }, { 0, 0, 1 }, { 0, 1, 0 } },   /* -x */
        { { 0, 1, 0 },  { 0, 0, 1 }, { 1, 0, 0 } },   /* +y */
        { { 0, -1, 0 }, { 1, 0, 0 }, { 0, 0, 1 } },   /* -y */
        { { 0, 0, 1 },  { 1, 0, 0 }, { 0, 1, 0 } },   /* +z */
        { { 0, 0, -1 }, { 0, 1, 0 }, { 1, 0, 0 } },   /* -z */
    };
    static const signed char corner[4][2] = { { -1, -1 }, { 1, -1 }, { 1, 1 }, { -1, 1 } };
    double h = p->size / 2.0;
    int f, c, k;

    for (f = 0; f < 6; f++) {
        const signed char (*a)[3] = axes[f];

        for (c = 0; c < 4; c++) {
            double q[3];

            for (k = 0; k < 3; k++)
                q[k] = h * (double)(a[0][k] + corner[c][0] * a[1][k] + corner[c][1] * a[2][k]);
            add_pos(m, q[0], q[1], q[2]);
        }
        add_nrm(m, a[0][0], a[0][1], a[0][2]);
        add_tri(m, 4 * f, 4 * f + 1, 4 * f + 2, f, f, f);
        add_tri(m, 4 * f, 4 * f + 2, 4 * f + 3, f, f, f);
    }
}

static void cube_describe(char *buf, size_t n, const mg_params_t *p)
{
    char size[32];

    format_param(size, sizeof size, p->size);
    snprintf(buf, n, "cube, edge %s, centred on the origin, flat faces "
             "(4 vertices and one normal per face)", size);
}

/* Square on y = 0, edge `size`, centred, N x N cells, one normal +y. Vertex
 * (i, j) = j (N + 1) + i at x = size (2i - N) / 2N, z = size (2j - N) / 2N
 * (an exact integer numerator, so the grid is exactly symmetric). Each cell
 * is split along its (i,j)-(i+1,j+1) diagonal; seen from +y, (i,j) ->
 * (i,j+1) -> (i+1,j+1) is counter-clockwise. Vertices (N+1)^2, triangles 2N^2. */
static void plane_size(const mg_params_t *p, int *npos, int *nnrm, int *nface)
{
    int d = (int)p->divisions;

    *npos = (d + 1) * (d + 1);
    *nnrm = 1;
    *nface = 2 * d * d;
}

static void plane_build(mg_mesh_t *m, const mg_params_t *p)
{
    long d = p->divisions;
    long i, j;

    for (j = 0; j <= d; j++)
        for (i = 0; i <= d; i++)
            add_pos(m, p->size * (double)(2 * i - d) / (double)(2 * d), 0.0,
                    p->size * (double)(2 * j - d) / (double)(2 * d));
    add_nrm(m, 0.0, 1.0, 0.0);
#define PV(i_, j_) ((int)((j_) * (d + 1) + (i_)))
    for (j = 0; j < d; j++) {
        for (i = 0; i < d; i++) {
            int a = PV(i, j), b = PV(i + 1, j), c = PV(i + 1, j + 1), e = PV(i, j + 1);

            add_tri(m, a, e, c, 0, 0, 0);
            add_tri(m, a, c, b, 0, 0, 0);
        }
    }
#undef PV
}

static void plane_describe(char *buf, size_t n, const mg_params_t *p)
{
    char size[32];

    format_param(size, sizeof size, p->size);
    snprintf(buf, n, "plane y = 0, edge %s, centred on the origin, %ld x %ld cells, "
             "normal +y", size, p->divisions, p->divisions);
}

static const mg_shape_t mg_shapes[] = {
    {
        "sphere", "UV sphere, smooth normals, single-vertex poles",
        "vertices = normals = 2 + segments * (rings - 1), triangles = 2 * segments * (rings - 1)",
        { P_SEGMENTS, P_RINGS, P_RADIUS }, 3,
        { .segments = 32, .rings = 16, .radius = 1.0 },
        NULL, sphere_size, sphere_build, sphere_describe,
    },
    {
        "torus", "torus around the y axis, smooth normals",
        "vertices = normals = segments * sides, triangles = 2 * segments * sides",
        { P_MAJOR, P_MINOR, P_SEGMENTS, P_SIDES }, 4,
        { .major = 1.0, .minor = 0.25, .segments = 48, .sides = 24 },
        torus_validate, torus_size, torus_build, torus_describe,
    },
    {
        "cube", "cube with flat faces",
        "vertices = 24, normals = 6, triangles = 12",
        { P_SIZE }, 1,
        { .size = 1.0 },
        NULL, cube_size, cube_build, cube_describe,
    },
    {
        "plane", "square ground plane on y = 0, normal +y",
        "vertices = (divisions + 1)^2, normals = 1, triangles = 2 * divisions^2",
        { P_SIZE, P_DIVISIONS }, 2,
        { .size = 1.0, .divisions = 8 },
        NULL, plane_size, plane_build, plane_describe,
    },
};

#define MG_NSHAPES ((int)(sizeof mg_shapes / sizeof mg_shapes[0]))

/* ------------------------------------------------------------- parameters */

static long *param_int(mg_params_t *p, mg_param_id_t id)
{
    switch (id) {
    case P_SEGMENTS: return &p->segments;
    case P_RINGS: return &p->rings;
    case P_SIDES: return &p->sides;
    default: return &p->divisions;
    }
}

static double *param_len(mg_params_t *p, mg_param_id_t id)
{
    switch (id) {
    case P_RADIUS: return &p->radius;
    case P_MAJOR: return &p->major;
    case P_MINOR: return &p->minor;
    default: return &p->size;
    }
}

/* Text of a parameter's value, as it goes into the header and --help. */
static void format_value(char *buf, size_t n, const mg_params_t *p, mg_param_id_t id)
{
    mg_params_t copy = *p;  /* the accessors above take a mutable struct */

    if (mg_options[id].kind == MG_INT)
        snprintf(buf, n, "%ld", *param_int(&copy, id));
    else
        format_param(buf, n, *param_len(&copy, id));
}

/* Parse `text` as the value of option `id`. Returns NULL or an error. */
static const char *parse_value(mg_params_t *p, mg_param_id_t id, const char *text)
{
    static char msg[160];
    const mg_option_t *o = &mg_options[id];
    char *end;

    if (text[0] == '\0')
        return "empty value";
    errno = 0;
    if (o->kind == MG_INT) {
        long v = strtol(text, &end, 10);

        if (*end != '\0' || end == text)
            return "not an integer";
        if (errno == ERANGE || v < o->imin || v > o->imax) {
            snprintf(msg, sizeof msg, "out of range (%ld..%ld)", o->imin, o->imax);
            return msg;
        }
        *param_int(p, id) = v;
    } else {
        double v = strtod(text, &end);

        if (*end != '\0' || end == text)
            return "not a number";
        if (!isfinite(v) || !(v >= MG_MIN_LEN && v <= MG_MAX_LEN)) {
            snprintf(msg, sizeof msg, "out of range (%g..%g)", MG_MIN_LEN, MG_MAX_LEN);
            return msg;
        }
        *param_len(p, id) = v;
    }
    return NULL;
}

/* ------------------------------------------------------------------- help */

static void usage_main(FILE *out)
{
    int i;

    fprintf(out,
            "usage: " MG_PROG " SHAPE [OPTIONS] -o FILE.obj\n"
            "       " MG_PROG " SHAPE --help\n"
            "\n"
            "Writes a mesh for fixel as Wavefront OBJ (v, vn, f v//vn) with analytic unit\n"
            "normals, counter-clockwise front faces seen from outside (OpenGL), centred on\n"
            "the origin, y up. Every triangle's winding is checked against its normals\n"
            "before the file is written. The same arguments always give the same bytes.\n"
            "\n"
            "shapes:\n");
    for (i = 0; i < MG_NSHAPES; i++)
        fprintf(out, "  %-8s %s\n", mg_shapes[i].name, mg_shapes[i].summary);
    fprintf(out,
            "\n"
            "options:\n"
            "  -o, --output FILE   write FILE (via FILE.tmp, renamed when complete)\n"
            "  -h, --help          this text; after SHAPE, that shape's options\n"
            "\n"
            "Exit status 0 on success; 1 on any error, with no FILE written.\n");
}

static void usage_shape(FILE *out, const mg_shape_t *s)
{
    int i;

    fprintf(out, "usage: " MG_PROG " %s", s->name);
    for (i = 0; i < s->nopts; i++)
        fprintf(out, " [--%s %s]", mg_options[s->opts[i]].name,
                mg_options[s->opts[i]].kind == MG_INT ? "N" : "L");
    fprintf(out, " -o FILE.obj\n\n%s.\n%s.\n\noptions:\n", s->summary, s->counts);
    for (i = 0; i < s->nopts; i++) {
        const mg_option_t *o = &mg_options[s->opts[i]];
        char def[32], range[48], flag[32];

        format_value(def, sizeof def, &s->defaults, s->opts[i]);
        if (o->kind == MG_INT)
            snprintf(range, sizeof range, "%ld..%ld", o->imin, o->imax);
        else
            snprintf(range, sizeof range, "%g..%g", MG_MIN_LEN, MG_MAX_LEN);
        snprintf(flag, sizeof flag, "--%s %s", o->name, o->kind == MG_INT ? "N" : "L");
        fprintf(out, "  %-16s %s (%s, default %s)\n", flag, o->help, range, def);
    }
    fprintf(out, "  %-16s output file\n", "-o FILE");
}

/* A command-line mistake: the message, a pointer to --help, exit status 1. */
static int usage_error(const char *fmt, ...)
{
    va_list ap;

    fputs(MG_PROG ": ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputs("\ntry '" MG_PROG " --help'\n", stderr);
    return 1;
}

/* ----------------------------------------------------------------- output */

static void write_header(FILE *f, const mg_shape_t *s, const mg_params_t *p, const mg_mesh_t *m)
{
    char desc[256], val[32];
    int i;

    s->describe(desc, sizeof desc, p);
    fprintf(f, "# %s\n", desc);
    fprintf(f, "# generated by: " MG_PROG " %s", s->name);
    for (i = 0; i < s->nopts; i++) {
        format_value(val, sizeof val, p, s->opts[i]);
        fprintf(f, " --%s %s", mg_options[s->opts[i]].name, val);
    }
    fprintf(f, "\n# %d vertices, %d normal%s, %d triangles\n", m->npos, m->nnrm,
            m->nnrm == 1 ? "" : "s", m->nface);
    fprintf(f, "# y up; faces counter-clockwise seen from outside; analytic unit normals\n");
}

static void write_vec(FILE *f, const char *tag, mg_vec3_t v)
{
    char x[64], y[64], z[64];

    format_coord(x, sizeof x, v.x);
    format_coord(y, sizeof y, v.y);
    format_coord(z, sizeof z, v.z);
    fprintf(f, "%s %s %s %s\n", tag, x, y, z);
}

/* Write the OBJ to path + ".tmp", then rename it to path. Returns 0, or 1
 * after printing why and removing the temporary file. */
static int write_obj(const char *path, const mg_shape_t *s, const mg_params_t *p,
                     const mg_mesh_t *m)
{
    size_t len = strlen(path);
    char *tmp = malloc(len + sizeof ".tmp");
    FILE *f;
    int i, err;

    if (!tmp) {
        fprintf(stderr, MG_PROG ": out of memory\n");
        return 1;
    }
    memcpy(tmp, path, len);
    memcpy(tmp + len, ".tmp", sizeof ".tmp");
    f = fopen(tmp, "w");
    if (!f) {
        fprintf(stderr, MG_PROG ": cannot write %s: %s\n", tmp, strerror(errno));
        free(tmp);
        return 1;
    }
    write_header(f, s, p, m);
    for (i = 0; i < m->npos; i++)
        write_vec(f, "v", m->pos[i]);
    for (i = 0; i < m->nnrm; i++)
        write_vec(f, "vn", m->nrm[i]);
    for (i = 0; i < m->nface; i++) {
        const mg_face_t *t = &m->face[i];

        fprintf(f, "f %d//%d %d//%d %d//%d\n", t->v[0] + 1, t->n[0] + 1, t->v[1] + 1,
                t->n[1] + 1, t->v[2] + 1, t->n[2] + 1);
    }
    err = ferror(f);
    if (fclose(f) != 0 || err) {
        fprintf(stderr, MG_PROG ": error writing %s: %s\n", tmp,
                errno ? strerror(errno) : "I/O error");
        remove(tmp);
        free(tmp);
        return 1;
    }
    if (rename(tmp, path) != 0) {
        fprintf(stderr, MG_PROG ": cannot rename %s to %s: %s\n", tmp, path, strerror(errno));
        remove(tmp);
        free(tmp);
        return 1;
    }
    free(tmp);
    return 0;
}

/* ------------------------------------------------------------------- main */

static const mg_shape_t *find_shape(const char *name)
{
    int i;

    for (i = 0; i < MG_NSHAPES; i++)
        if (strcmp(mg_shapes[i].name, name) == 0)
            return &mg_shapes[i];
    return NULL;
}

/* The option of shape s called `name` (after "--"), or -1. */
static int find_option(const mg_shape_t *s, const char *name, size_t n)
{
    int i;

    for (i = 0; i < s->nopts; i++) {
        const char *o = mg_options[s->opts[i]].name;

        if (strlen(o) == n && strncmp(o, name, n) == 0)
            return (int)s->opts[i];
    }
    return -1;
}

int main(int argc, char **argv)
{
    const mg_shape_t *shape;
    const char *out = NULL;
    mg_params_t p;
    mg_mesh_t mesh;
    int npos, nnrm, nface, i, rc;
    const char *err;

    if (argc < 2)
        return usage_error("no shape given");
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage_main(stdout);
        return 0;
    }
    shape = find_shape(argv[1]);
    if (!shape) {
        if (argv[1][0] == '-')
            return usage_error("expected a shape before '%s'", argv[1]);
        return usage_error("unknown shape '%s' (sphere, torus, cube, plane)", argv[1]);
    }
    p = shape->defaults;

    for (i = 2; i < argc; i++) {
        const char *arg = argv[i];
        const char *val;
        const char *eq;
        int id;

        if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            usage_shape(stdout, shape);
            return 0;
        }
        if (strcmp(arg, "-o") == 0 || strcmp(arg, "--output") == 0) {
            if (i + 1 >= argc)
                return usage_error("%s needs a file name", arg);
            out = argv[++i];
            if (out[0] == '\0')
                return usage_error("%s: empty file name", arg);
            continue;
        }
        if (strncmp(arg, "--", 2) != 0)
            return usage_error("%s: unexpected argument '%s'", shape->name, arg);
        /* --name VALUE or --name=VALUE */
        eq = strchr(arg + 2, '=');
        id = find_option(shape, arg + 2, eq ? (size_t)(eq - (arg + 2)) : strlen(arg + 2));
        if (id < 0)
            return usage_error("%s: unknown option '%s'", shape->name, arg);
        if (eq) {
            val = eq + 1;
        } else {
            if (i + 1 >= argc)
                return usage_error("%s: %s needs a value", shape->name, arg);
            val = argv[++i];
        }
        err = parse_value(&p, (mg_param_id_t)id, val);
        if (err) {
            fprintf(stderr, MG_PROG ": %s: --%s '%s': %s\n", shape->name,
                    mg_options[id].name, val, err);
            return 1;
        }
    }
    if (!out)
        return usage_error("%s: no output file (-o FILE.obj)", shape->name);
    if (shape->validate && (err = shape->validate(&p)) != NULL) {
        fprintf(stderr, MG_PROG ": %s: %s\n", shape->name, err);
        return 1;
    }

    shape->size(&p, &npos, &nnrm, &nface);
    if (mesh_alloc(&mesh, npos, nnrm, nface) != 0) {
        fprintf(stderr, MG_PROG ": out of memory\n");
        mesh_free(&mesh);
        return 1;
    }
    shape->build(&mesh, &p);
    rc = check_mesh(&mesh, shape->name) != 0 ? 1 : write_obj(out, shape, &p, &mesh);
    mesh_free(&mesh);
    return rc;
}
