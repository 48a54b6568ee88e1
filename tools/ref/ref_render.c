/*
 * fixel-ref: the yardstick renderer (conventions in ref_render.h).
 */
#include "ref_render.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ref_bvh.h"

#define PI 3.14159265358979323846
/* Shadow-ray offset and plane-receiver tolerance, as fractions of the
 * world bounding-box diagonal. Interpolated positions carry rounding of
 * about 1e-16 of the coordinates, far below; real features are far above. */
#define SHADOW_EPS_REL 1e-6
#define PLANE_TOL_REL 1e-6
/* BVH boxes are widened by this fraction of the diagonal against rounding. */
#define BVH_PAD_REL 1e-9

/* ---- small vector helpers ---------------------------------------------- */

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    double r[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    memcpy(out, r, sizeof r);
}

static void sub3(const double a[3], const double b[3], double out[3])
{
    for (int k = 0; k < 3; k++)
        out[k] = a[k] - b[k];
}

/* Normalise in place (scaled by the largest component first so tiny and
 * huge vectors survive). A zero or non-finite vector becomes (0,0,0) and
 * -1 is returned. */
static int norm3(double v[3])
{
    double m = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    double l;
    if (!(m > 0.0) || !isfinite(m)) {
        v[0] = v[1] = v[2] = 0.0;
        return -1;
    }
    for (int k = 0; k < 3; k++)
        v[k] /= m;
    l = sqrt(dot3(v, v));
    for (int k = 0; k < 3; k++)
        v[k] /= l;
    return 0;
}

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static double clamp01(double v)
{
    if (!(v > 0.0))
        return 0.0; /* also NaN */
    return v > 1.0 ? 1.0 : v;
}

static uint8_t to_byte(double c)
{
    return (uint8_t)floor(255.0 * clamp01(c) + 0.5);
}

void ref_sincos_deg(double deg, double *s, double *c)
{
    double r, a, sa, ca;
    int q;

    if (!isfinite(deg)) {
        *s = 0.0;
        *c = 1.0;
        return;
    }
    r = fmod(deg, 360.0); /* exact */
    if (r < 0.0)
        r += 360.0;
    if (r >= 360.0)
        r -= 360.0;
    q = (int)(r / 90.0);
    if (q > 3)
        q = 3;
    a = r - 90.0 * q;
    if (a < 0.0) {
        q--;
        a += 90.0;
    }
    if (a == 0.0) {
        sa = 0.0;
        ca = 1.0;
    } else if (a == 45.0) {
        sa = ca = sqrt(0.5);
    } else if (a == 30.0) {
        sa = 0.5;
        ca = sqrt(3.0) / 2.0;
    } else if (a == 60.0) {
        sa = sqrt(3.0) / 2.0;
        ca = 0.5;
    } else {
        sa = sin(a * (PI / 180.0));
        ca = cos(a * (PI / 180.0));
    }
    switch (q) {
    case 0: *s = sa; *c = ca; break;
    case 1: *s = ca; *c = -sa; break;
    case 2: *s = -sa; *c = -ca; break;
    default: *s = -ca; *c = sa; break;
    }
}

/* ---- context ----------------------------------------------------------- */

typedef struct xobj {
    const ref_object_t *obj;
    const ref_mesh_t *mesh;
    const ref_material_t *mat;
    ref_shading_t shading;
    double (*wpos)[3];      /* world positions, per mesh position */
    double (*clip)[4];      /* clip coordinates, per mesh position */
    double (*wnrm)[3];      /* world unit normals (or 0), per mesh normal */
    size_t base;            /* global index of the object's first triangle */
} xobj_t;

typedef struct ctx {
    const ref_scene_t *s;
    int W, H;
    xobj_t *xo;
    size_t nxo;
    double view_s[3], view_u[3], view_f[3];
    double proj_x, proj_y, proj_a, proj_b;
    double cos_cutoff[REF_MAX_LIGHTS];
    ref_bvh_t bvh;
    double diag, eps, plane_tol;
    double plane_n[3], plane_d; /* unit plane normal, offset */
    unsigned shadow_lights;     /* lights considered for shadows */
    double *depth;              /* 1/w of the visible fragment, 0 = none */
    double (*beta)[3];          /* its perspective-correct barycentrics */
    uint32_t *ids;
    uint32_t *coverage;
    size_t culled;
} ctx_t;

static void object_matrices(const ref_object_t *o, double L[3][3], double N[3][3])
{
    double sx, cx, sy, cy, sz, cz, R[3][3], T[3][3];
    ref_sincos_deg(o->rotate[0], &sx, &cx);
    ref_sincos_deg(o->rotate[1], &sy, &cy);
    ref_sincos_deg(o->rotate[2], &sz, &cz);
    {
        const double Rx[3][3] = {{1, 0, 0}, {0, cx, -sx}, {0, sx, cx}};
        const double Ry[3][3] = {{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}};
        const double Rz[3][3] = {{cz, -sz, 0}, {sz, cz, 0}, {0, 0, 1}};
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                T[i][j] = Ry[i][0] * Rx[0][j] + Ry[i][1] * Rx[1][j] + Ry[i][2] * Rx[2][j];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                R[i][j] = Rz[i][0] * T[0][j] + Rz[i][1] * T[1][j] + Rz[i][2] * T[2][j];
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            L[i][j] = R[i][j] * o->scale[j];
            N[i][j] = R[i][j] / o->scale[j];
        }
}

static void to_clip(const ctx_t *c, const double w[3], double out[4])
{
    double d[3], xe, ye, ze;
    sub3(w, c->s->camera.eye, d);
    xe = dot3(c->view_s, d);
    ye = dot3(c->view_u, d);
    ze = -dot3(c->view_f, d);
    out[0] = c->proj_x * xe;
    out[1] = c->proj_y * ye;
    out[2] = c->proj_a * ze + c->proj_b;
    out[3] = -ze;
}

static int setup_camera(ctx_t *c)
{
    const ref_camera_t *cam = &c->s->camera;
    double hs, hc, r;
    sub3(cam->target, cam->eye, c->view_f);
    if (norm3(c->view_f))
        return -1;
    cross3(c->view_f, cam->up, c->view_s);
    if (norm3(c->view_s))
        return -1;
    cross3(c->view_s, c->view_f, c->view_u);
    ref_sincos_deg(cam->fov_deg / 2.0, &hs, &hc);
    c->proj_y = hc / hs;
    c->proj_x = c->proj_y * (double)c->H / (double)c->W;
    /* (f + n) / (n - f) and 2 f n / (n - f), written with r = n / f so that
     * a huge far plane cannot overflow. */
    r = cam->znear / cam->zfar;
    c->proj_a = (1.0 + r) / (r - 1.0);
    c->proj_b = 2.0 * cam->znear / (r - 1.0);
    return 0;
}

/* ---- clipping ---------------------------------------------------------- */

typedef struct cvert {
    double c[4];            /* clip coordinates */
    double b[3];            /* barycentrics in the original triangle */
} cvert_t;

static double plane_dist(const cvert_t *v, int plane)
{
    return plane == 0 ? v->c[2] + v->c[3] : v->c[3] - v->c[2];
}

static int clip_poly(const cvert_t *in, int n, cvert_t *out, int plane)
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        const cvert_t *a = &in[i], *b = &in[(i + 1) % n];
        double da = plane_dist(a, plane), db = plane_dist(b, plane);
        int ain = da >= 0.0, bin = db >= 0.0;
        if (ain)
            out[m++] = *a;
        if (ain != bin) {
            const cvert_t *pi = ain ? a : b, *po = ain ? b : a;
            double di = ain ? da : db, dout = ain ? db : da;
            double t = di / (di - dout);
            cvert_t *v = &out[m++];
            for (int k = 0; k < 4; k++)
                v->c[k] = pi->c[k] + t * (po->c[k] - pi->c[k]);
            for (int k = 0; k < 3; k++)
                v->b[k] = pi->b[k] + t * (po->b[k] - pi->b[k]);
        }
    }
    return m;
}

/* ---- rasterisation ----------------------------------------------------- */

typedef struct sv {
    double x, y;            /* pixel coordinates, y down */
    double iw;              /* 1 / w */
    double bw[3];           /* original barycentrics / w */
} sv_t;

/* E(a, b, p) with a canonical endpoint order: see ref_render.h. */
static double edge_fn(const sv_t *a, const sv_t *b, double px, double py)
{
    if (a->y < b->y || (a->y == b->y && a->x < b->x))
        return (b->x - a->x) * (py - a->y) - (b->y - a->y) * (px - a->x);
    return -((a->x - b->x) * (py - b->y) - (a->y - b->y) * (px - b->x));
}

static int top_left(const sv_t *a, const sv_t *b)
{
    double dx = b->x - a->x, dy = b->y - a->y;
    return dy < 0.0 || (dy == 0.0 && dx > 0.0);
}

static int inside(double e, int tl)
{
    return e > 0.0 || (e == 0.0 && tl);
}

static void raster_piece(ctx_t *c, const sv_t *v0, const sv_t *v1, const sv_t *v2, int cull_back,
                         uint32_t id)
{
    double A = edge_fn(v0, v1, v2->x, v2->y);
    double minx, maxx, miny, maxy, fx0, fx1, fy0, fy1;
    int tl0, tl1, tl2, x0, x1, y0, y1;

    if (!(A != 0.0) || !isfinite(A))
        return;
    if (A > 0.0) {
        if (cull_back) {
            c->culled++;
            return;
        }
    } else {
        const sv_t *t = v1; /* front facing: reorder to A > 0 */
        v1 = v2;
        v2 = t;
    }
    tl0 = top_left(v1, v2);
    tl1 = top_left(v2, v0);
    tl2 = top_left(v0, v1);
    minx = fmin(v0->x, fmin(v1->x, v2->x));
    maxx = fmax(v0->x, fmax(v1->x, v2->x));
    miny = fmin(v0->y, fmin(v1->y, v2->y));
    maxy = fmax(v0->y, fmax(v1->y, v2->y));
    /* pixel x is a candidate when minx <= x + 0.5 <= maxx */
    fx0 = fmax(ceil(minx - 0.5), 0.0);
    fx1 = fmin(floor(maxx - 0.5), (double)(c->W - 1));
    fy0 = fmax(ceil(miny - 0.5), 0.0);
    fy1 = fmin(floor(maxy - 0.5), (double)(c->H - 1));
    if (!(fx0 <= fx1) || !(fy0 <= fy1))
        return;
    x0 = (int)fx0;
    x1 = (int)fx1;
    y0 = (int)fy0;
    y1 = (int)fy1;
    for (int y = y0; y <= y1; y++) {
        double py = (double)y + 0.5;
        for (int x = x0; x <= x1; x++) {
            double px = (double)x + 0.5;
            double e0 = edge_fn(v1, v2, px, py);
            double e1 = edge_fn(v2, v0, px, py);
            double e2 = edge_fn(v0, v1, px, py);
            double sum, l0, l1, l2, q;
            size_t pix;
            if (!inside(e0, tl0) || !inside(e1, tl1) || !inside(e2, tl2))
                continue;
            sum = e0 + e1 + e2;
            if (!(sum > 0.0) || !isfinite(sum))
                continue;
            l0 = e0 / sum;
            l1 = e1 / sum;
            l2 = e2 / sum;
            q = l0 * v0->iw + l1 * v1->iw + l2 * v2->iw;
            if (!(q > 0.0) || !isfinite(q))
                continue;
            pix = (size_t)y * (size_t)c->W + (size_t)x;
            if (c->coverage[pix] != UINT32_MAX)
                c->coverage[pix]++;
            if (q > c->depth[pix]) {
                c->depth[pix] = q;
                c->ids[pix] = id;
                for (int k = 0; k < 3; k++)
                    c->beta[pix][k] = (l0 * v0->bw[k] + l1 * v1->bw[k] + l2 * v2->bw[k]) / q;
            }
        }
    }
}

static void raster_triangle(ctx_t *c, const xobj_t *xo, size_t t, uint32_t id)
{
    cvert_t a[8], b[8];
    sv_t v[8];
    int n;
    double hw = 0.5 * (double)c->W, hh = 0.5 * (double)c->H;

    for (int i = 0; i < 3; i++) {
        memcpy(a[i].c, xo->clip[xo->mesh->tri_v[t][i]], sizeof a[i].c);
        for (int k = 0; k < 4; k++)
            if (!isfinite(a[i].c[k]))
                return;
        for (int k = 0; k < 3; k++)
            a[i].b[k] = i == k ? 1.0 : 0.0;
    }
    n = clip_poly(a, 3, b, 0);
    if (n < 3)
        return;
    n = clip_poly(b, n, a, 1);
    if (n < 3)
        return;
    for (int i = 0; i < n; i++) {
        double w = a[i].c[3];
        if (!(w > 0.0))
            return;
        v[i].x = (a[i].c[0] / w + 1.0) * hw;
        v[i].y = (1.0 - a[i].c[1] / w) * hh;
        v[i].iw = 1.0 / w;
        for (int k = 0; k < 3; k++)
            v[i].bw[k] = a[i].b[k] / w;
        if (!isfinite(v[i].x) || !isfinite(v[i].y) || !isfinite(v[i].iw))
            return;
    }
    for (int i = 1; i + 1 < n; i++)
        raster_piece(c, &v[0], &v[i], &v[i + 1], xo->obj->cull_back, id);
}

/* ---- illumination ------------------------------------------------------ */

/* Unclamped ambient (base) and each light's attenuated, spot-weighted
 * diffuse + specular (term) at p with unit normal m. */
static void shade_parts(const ctx_t *c, const ref_material_t *mt, const double p[3],
                        const double m[3], double base[3], double term[REF_MAX_LIGHTS][3])
{
    const ref_scene_t *s = c->s;
    double v[3];

    sub3(s->camera.eye, p, v);
    norm3(v);
    for (int k = 0; k < 3; k++)
        base[k] = s->ambient[k] * mt->ambient[k];
    for (int l = 0; l < s->nlights; l++) {
        const ref_light_t *lt = &s->lights[l];
        double sv[3], sm, diff, spec = 0.0, factor = 1.0;
        if (lt->kind == REF_LIGHT_DIRECTIONAL) {
            for (int k = 0; k < 3; k++)
                sv[k] = -lt->dir[k];
            norm3(sv);
        } else {
            double d, denom;
            sub3(lt->pos, p, sv);
            d = sqrt(dot3(sv, sv));
            norm3(sv);
            denom = lt->atten[0] + lt->atten[1] * d + lt->atten[2] * d * d;
            factor = denom > 0.0 ? 1.0 / denom : 0.0;
            if (!isfinite(factor))
                factor = 0.0; /* denom subnormal: s is ~0 there anyway */
            if (lt->kind == REF_LIGHT_SPOT) {
                double ca = -dot3(sv, lt->dir);
                factor *= ca >= c->cos_cutoff[l] ? pow(fmax(0.0, ca), lt->exponent) : 0.0;
            }
        }
        sm = dot3(sv, m);
        diff = fmax(0.0, sm);
        if (sm > 0.0) {
            double x;
            if (s->specular == REF_SPECULAR_BLINN) {
                double h[3] = {sv[0] + v[0], sv[1] + v[1], sv[2] + v[2]};
                norm3(h);
                x = fmax(0.0, dot3(h, m));
            } else {
                double r[3];
                for (int k = 0; k < 3; k++)
                    r[k] = 2.0 * sm * m[k] - sv[k];
                x = fmax(0.0, dot3(r, v));
            }
            spec = pow(x, mt->shininess);
        }
        for (int k = 0; k < 3; k++)
            term[l][k] = (lt->diffuse[k] * mt->diffuse[k] * diff +
                          lt->specular[k] * mt->specular[k] * spec) *
                         factor;
    }
}

static void combine(const ctx_t *c, const double base[3], double term[REF_MAX_LIGHTS][3],
                    unsigned occluded, double out[3])
{
    for (int k = 0; k < 3; k++) {
        double v = base[k];
        for (int l = 0; l < c->s->nlights; l++)
            if (!(occluded & (1u << l)))
                v += term[l][k];
        out[k] = clamp01(v);
    }
}

/* Lights (bit mask) considered for shadows at p. */
static unsigned considered(const ctx_t *c, const double p[3])
{
    switch (c->s->shadow_mode) {
    case REF_SHADOWS_BUFFER:
        return c->shadow_lights;
    case REF_SHADOWS_PLANE:
        return fabs(dot3(c->plane_n, p) + c->plane_d) <= c->plane_tol ? c->shadow_lights : 0u;
    default:
        return 0u;
    }
}

/* Of the lights in consider, those whose light does not reach p. */
static unsigned occluded_lights(const ctx_t *c, const double p[3], const double ng[3],
                                unsigned consider)
{
    unsigned occ = 0;
    for (int l = 0; l < c->s->nlights; l++) {
        const ref_light_t *lt = &c->s->lights[l];
        double d[3], o[3], side, tmax;
        if (!(consider & (1u << l)))
            continue;
        if (lt->kind == REF_LIGHT_DIRECTIONAL) {
            for (int k = 0; k < 3; k++)
                d[k] = -lt->dir[k];
        } else {
            sub3(lt->pos, p, d);
        }
        side = dot3(ng, d) >= 0.0 ? c->eps : -c->eps;
        for (int k = 0; k < 3; k++)
            o[k] = p[k] + side * ng[k];
        if (lt->kind == REF_LIGHT_DIRECTIONAL) {
            tmax = HUGE_VAL;
        } else {
            sub3(lt->pos, o, d); /* t = 1 is the light */
            tmax = 1.0;
        }
        if (ref_bvh_occluded(&c->bvh, o, d, tmax))
            occ |= 1u << l;
    }
    return occ;
}

static const xobj_t *find_object(const ctx_t *c, size_t g)
{
    size_t lo = 0, hi = c->nxo; /* last object with base <= g */
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (c->xo[mid].base <= g)
            lo = mid;
        else
            hi = mid;
    }
    return &c->xo[lo];
}

static void shade_pixel(const ctx_t *c, size_t pix, uint8_t rgb[3], uint8_t *mask)
{
    const xobj_t *xo;
    const double *bt = c->beta[pix];
    const double *P[3], *N[3];
    double p[3], e1[3], e2[3], ng[3], col[3], base[3], term[REF_MAX_LIGHTS][3];
    unsigned cons, occ = 0;
    size_t g, t;

    if (c->ids[pix] == 0) {
        for (int k = 0; k < 3; k++)
            rgb[k] = to_byte(c->s->background[k]);
        *mask = REF_MASK_NONE;
        return;
    }
    g = (size_t)c->ids[pix] - 1;
    xo = find_object(c, g);
    t = g - xo->base;
    for (int i = 0; i < 3; i++) {
        P[i] = xo->wpos[xo->mesh->tri_v[t][i]];
        N[i] = xo->wnrm[xo->mesh->tri_n[t][i]];
    }
    for (int k = 0; k < 3; k++)
        p[k] = bt[0] * P[0][k] + bt[1] * P[1][k] + bt[2] * P[2][k];
    sub3(P[1], P[0], e1);
    sub3(P[2], P[0], e2);
    cross3(e1, e2, ng);
    norm3(ng);

    cons = considered(c, p);
    if (cons)
        occ = occluded_lights(c, p, ng, cons);
    *mask = !cons ? REF_MASK_NONE : occ ? REF_MASK_SHADOW : REF_MASK_LIT;

    switch (xo->shading) {
    case REF_SHADE_FLAT: {
        double cen[3];
        for (int k = 0; k < 3; k++)
            cen[k] = (P[0][k] + P[1][k] + P[2][k]) / 3.0;
        shade_parts(c, xo->mat, cen, ng, base, term);
        combine(c, base, term, occ, col);
        break;
    }
    case REF_SHADE_GOURAUD: {
        double vc[3];
        col[0] = col[1] = col[2] = 0.0;
        for (int i = 0; i < 3; i++) {
            shade_parts(c, xo->mat, P[i], N[i], base, term);
            combine(c, base, term, occ, vc);
            for (int k = 0; k < 3; k++)
                col[k] += bt[i] * vc[k];
        }
        break;
    }
    default: {
        double m[3];
        for (int k = 0; k < 3; k++)
            m[k] = bt[0] * N[0][k] + bt[1] * N[1][k] + bt[2] * N[2][k];
        norm3(m);
        shade_parts(c, xo->mat, p, m, base, term);
        combine(c, base, term, occ, col);
        break;
    }
    }
    for (int k = 0; k < 3; k++)
        rgb[k] = to_byte(col[k]);
}

/* ---- driver ------------------------------------------------------------ */

void ref_frame_free(ref_frame_t *frame)
{
    free(frame->rgb);
    free(frame->ids);
    free(frame->coverage);
    free(frame->shadow);
    memset(frame, 0, sizeof *frame);
}

static int render_fail(ref_error_t *err, const char *msg)
{
    snprintf(err->message, sizeof err->message, "fixel-ref: %s", msg);
    return -1;
}

/* World data of every object; the scene's bounding-box diagonal. */
static int transform_objects(ctx_t *c, ref_error_t *err)
{
    const ref_scene_t *s = c->s;
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    size_t total = 0;

    c->nxo = s->nobjects;
    c->xo = calloc(s->nobjects ? s->nobjects : 1, sizeof *c->xo);
    if (!c->xo)
        return render_fail(err, "out of memory");
    for (size_t o = 0; o < s->nobjects; o++) {
        xobj_t *x = &c->xo[o];
        const ref_mesh_t *m = &s->meshes[s->objects[o].mesh];
        double L[3][3], N[3][3];
        x->obj = &s->objects[o];
        x->mesh = m;
        x->mat = &s->materials[x->obj->material];
        x->shading = x->obj->shading;
        x->base = total;
        if (m->ntri > (size_t)UINT32_MAX - 1 - total)
            return render_fail(err, "too many triangles for 32-bit IDs");
        total += m->ntri;
        x->wpos = malloc((m->npos ? m->npos : 1) * sizeof *x->wpos);
        x->clip = malloc((m->npos ? m->npos : 1) * sizeof *x->clip);
        x->wnrm = malloc((m->nnrm ? m->nnrm : 1) * sizeof *x->wnrm);
        if (!x->wpos || !x->clip || !x->wnrm)
            return render_fail(err, "out of memory");
        object_matrices(x->obj, L, N);
        for (size_t v = 0; v < m->npos; v++) {
            for (int i = 0; i < 3; i++)
                x->wpos[v][i] = L[i][0] * m->pos[v][0] + L[i][1] * m->pos[v][1] +
                                L[i][2] * m->pos[v][2] + x->obj->translate[i];
            to_clip(c, x->wpos[v], x->clip[v]);
            if (finite3(x->wpos[v]))
                for (int i = 0; i < 3; i++) {
                    lo[i] = fmin(lo[i], x->wpos[v][i]);
                    hi[i] = fmax(hi[i], x->wpos[v][i]);
                }
        }
        for (size_t v = 0; v < m->nnrm; v++) {
            for (int i = 0; i < 3; i++)
                x->wnrm[v][i] = N[i][0] * m->nrm[v][0] + N[i][1] * m->nrm[v][1] +
                                N[i][2] * m->nrm[v][2];
            norm3(x->wnrm[v]);
        }
    }
    c->diag = 0.0;
    if (lo[0] <= hi[0]) {
        double d[3];
        sub3(hi, lo, d);
        c->diag = sqrt(dot3(d, d));
        if (!isfinite(c->diag))
            c->diag = 0.0;
    }
    return 0;
}

static int build_shadows(ctx_t *c, ref_error_t *err)
{
    const ref_scene_t *s = c->s;
    double (*tri)[3][3] = NULL;
    size_t n = 0, cap = 0;

    c->eps = SHADOW_EPS_REL * c->diag;
    c->plane_tol = PLANE_TOL_REL * c->diag;
    c->shadow_lights = 0;
    for (int l = 0; l < s->nlights; l++)
        if (s->lights[l].shadow) {
            c->shadow_lights |= 1u << l;
            if (s->shadow_mode == REF_SHADOWS_PLANE)
                break; /* the first shadow light only */
        }
    if (s->shadow_mode == REF_SHADOWS_NONE || !c->shadow_lights) {
        c->shadow_lights = 0;
        return 0;
    }
    if (s->shadow_mode == REF_SHADOWS_PLANE) {
        double len;
        memcpy(c->plane_n, s->plane, sizeof c->plane_n);
        len = fmax(fabs(s->plane[0]), fmax(fabs(s->plane[1]), fabs(s->plane[2])));
        norm3(c->plane_n);
        /* D / |(A,B,C)|, computed without overflow */
        {
            double a = s->plane[0] / len, b = s->plane[1] / len, cc = s->plane[2] / len;
            c->plane_d = (s->plane[3] / len) / sqrt(a * a + b * b + cc * cc);
        }
    }
    for (size_t o = 0; o < c->nxo; o++) {
        const xobj_t *x = &c->xo[o];
        if (!x->obj->cast)
            continue;
        cap += x->mesh->ntri;
    }
    tri = malloc((cap ? cap : 1) * sizeof *tri);
    if (!tri)
        return render_fail(err, "out of memory");
    for (size_t o = 0; o < c->nxo; o++) {
        const xobj_t *x = &c->xo[o];
        if (!x->obj->cast)
            continue;
        for (size_t t = 0; t < x->mesh->ntri; t++) {
            double e1[3], e2[3], cr[3];
            int ok = 1;
            for (int i = 0; i < 3; i++) {
                memcpy(tri[n][i], x->wpos[x->mesh->tri_v[t][i]], sizeof tri[n][i]);
                ok = ok && finite3(tri[n][i]);
            }
            if (!ok)
                continue;
            sub3(tri[n][1], tri[n][0], e1);
            sub3(tri[n][2], tri[n][0], e2);
            cross3(e1, e2, cr);
            if (cr[0] == 0.0 && cr[1] == 0.0 && cr[2] == 0.0)
                continue; /* no area: cannot block */
            n++;
        }
    }
    if (ref_bvh_build(&c->bvh, (const double(*)[3][3])tri, n, BVH_PAD_REL * c->diag)) {
        free(tri);
        return render_fail(err, "out of memory");
    }
    free(tri);
    return 0;
}

static void ctx_free(ctx_t *c)
{
    for (size_t o = 0; c->xo && o < c->nxo; o++) {
        free(c->xo[o].wpos);
        free(c->xo[o].clip);
        free(c->xo[o].wnrm);
    }
    free(c->xo);
    free(c->depth);
    free(c->beta);
    ref_bvh_free(&c->bvh);
}

int ref_render(const ref_scene_t *scene, const ref_render_opts_t *opts, ref_frame_t *frame,
               ref_error_t *err)
{
    ctx_t c;
    size_t npix;
    int rc = -1;

    memset(&c, 0, sizeof c);
    memset(frame, 0, sizeof *frame);
    c.s = scene;
    c.W = scene->width;
    c.H = scene->height;
    if (c.W < 1 || c.H < 1 || c.W > REF_MAX_SIZE || c.H > REF_MAX_SIZE)
        return render_fail(err, "bad image size");
    if (setup_camera(&c))
        return render_fail(err, "degenerate camera");
    for (int l = 0; l < scene->nlights; l++) {
        double sn;
        ref_sincos_deg(scene->lights[l].cutoff_deg, &sn, &c.cos_cutoff[l]);
    }
    npix = (size_t)c.W * (size_t)c.H;
    frame->width = c.W;
    frame->height = c.H;
    frame->rgb = malloc(npix * 3);
    frame->ids = calloc(npix, sizeof *frame->ids);
    frame->coverage = calloc(npix, sizeof *frame->coverage);
    frame->shadow = calloc(npix, 1);
    c.depth = calloc(npix, sizeof *c.depth);
    c.beta = calloc(npix, sizeof *c.beta);
    if (!frame->rgb || !frame->ids || !frame->coverage || !frame->shadow || !c.depth || !c.beta) {
        render_fail(err, "out of memory");
        goto out;
    }
    c.ids = frame->ids;
    c.coverage = frame->coverage;
    if (transform_objects(&c, err) || build_shadows(&c, err))
        goto out;
    if (opts && opts->shading >= 0)
        for (size_t o = 0; o < c.nxo; o++)
            c.xo[o].shading = (ref_shading_t)opts->shading;

    for (size_t o = 0; o < c.nxo; o++) {
        const xobj_t *x = &c.xo[o];
        for (size_t t = 0; t < x->mesh->ntri; t++)
            raster_triangle(&c, x, t, (uint32_t)(x->base + t + 1));
        frame->triangles += x->mesh->ntri;
    }
    for (size_t pix = 0; pix < npix; pix++)
        shade_pixel(&c, pix, &frame->rgb[3 * pix], &frame->shadow[pix]);
    frame->culled = c.culled;
    rc = 0;
out:
    ctx_free(&c);
    if (rc)
        ref_frame_free(frame);
    return rc;
}
