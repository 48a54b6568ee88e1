/*
 * fixel ground-plane shadows: casters projected from the light onto the
 * plane, rasterized per band into a 1-bit screen mask (see
 * fixel/planeshadow.h for the conventions).
 */
#include <errno.h>
#include <string.h>

#include "fixel/clip.h"
#include "fixel/planeshadow.h"

#define SUB_ONE ((int64_t)1 << FX_SUBPIXEL_BITS)
#define SUB_HALF ((int64_t)1 << (FX_SUBPIXEL_BITS - 1))
/* A clipped caster triangle: 3 vertices plus one per slab plane. */
#define SLAB_MAX_VERTS 5

enum { SLAB_BELOW = 0, SLAB_IN = 1, SLAB_ABOVE = 2 };

static size_t align8(size_t n) { return (n + 7u) & ~(size_t)7u; }

static size_t mask_words(const fx_scene_t *scene, int band_lines)
{
    return ((size_t)band_lines * (size_t)scene->width + 31u) / 32u;
}

/* Vertices (tris = 0) or triangles (tris = 1) of the casters. */
static uint32_t caster_count(const fx_scene_t *scene, int tris)
{
    uint32_t n = 0;
    for (int i = 0; i < scene->nobjects; i++) {
        const fx_mesh_t *m = &scene->meshes[scene->objects[i].mesh];
        if (scene->objects[i].cast)
            n += tris ? m->ntris : m->nverts;
    }
    return n;
}

size_t fx_pshadow_work_size(const fx_scene_t *scene, int band_lines)
{
    if (!scene || band_lines < 1)
        return 0;
    return align8((size_t)caster_count(scene, 0) * sizeof(fx_pshadow_vert_t)) +
           align8((size_t)caster_count(scene, 1) * sizeof(fx_pshadow_rows_t)) +
           align8(mask_words(scene, band_lines) * sizeof(uint32_t));
}

/* n . p in Q16.16 (n Q2.30 unit, |p| < 2^15 units: each product < 2^61
 * and, n being a unit vector, every partial sum too), plus d, saturated. */
static q16_16_t dist(const q2_30_t n[3], q16_16_t d, fx_vec3_t p)
{
    int64_t acc = fx_smul64(n[0], p.x) + fx_smul64(n[1], p.y) + fx_smul64(n[2], p.z);
    return fx_sat32(fx_rshift_round64(acc, 30) + d);
}

q16_16_t fx_pshadow_distance(const fx_pshadow_t *ps, fx_vec3_t p) { return dist(ps->n, ps->d, p); }

static int near_plane(const fx_pshadow_t *ps, fx_vec3_t p)
{
    q16_16_t s = dist(ps->n, ps->d, p);
    return s >= -FX_PSHADOW_PLANE_TOL && s <= FX_PSHADOW_PLANE_TOL;
}

int fx_pshadow_coplanar(const fx_pshadow_t *ps, fx_vec3_t a, fx_vec3_t b, fx_vec3_t c)
{
    return near_plane(ps, a) && near_plane(ps, b) && near_plane(ps, c);
}

/* The unit normal (Q2.30) and offset (Q16.16) of A x + B y + C z + D = 0.
 * The coefficients are first scaled by a power of two so the largest of
 * A, B, C lies in [2^29, 2^30): the length then has 30 significant bits
 * whatever the scene's scale. Returns -EINVAL for A = B = C = 0. */
static int plane_normalise(const q16_16_t abcd[4], q2_30_t n[3], q16_16_t *d)
{
    int64_t c[4], q, r;
    uint64_t m = 0, len2 = 0, len;
    int sh;

    for (int i = 0; i < 3; i++) {
        uint64_t a = abcd[i] < 0 ? (uint64_t)-(int64_t)abcd[i] : (uint64_t)abcd[i];
        m = a > m ? a : m;
    }
    if (m == 0)
        return -EINVAL;
    sh = 30 - (64 - fx_clz64(m)); /* bit length of m -> 30 */
    for (int i = 0; i < 4; i++)
        c[i] = sh >= 0 ? (int64_t)abcd[i] * ((int64_t)1 << sh) : fx_asr64(abcd[i], (unsigned)-sh);
    for (int i = 0; i < 3; i++)
        len2 += (uint64_t)(c[i] * c[i]); /* < 3 * 2^60 */
    len = fx_isqrt64(len2);               /* in [2^29, 2^31) */
    for (int i = 0; i < 3; i++)
        n[i] = (q2_30_t)((c[i] * ((int64_t)1 << 30)) / (int64_t)len); /* |c| <= len */
    /* d = D / len in Q16.16: quotient and remainder, so D' may be large */
    q = c[3] / (int64_t)len;
    r = c[3] % (int64_t)len;
    if (q > 32767 || q < -32768) {
        *d = q > 0 ? INT32_MAX : INT32_MIN;
    } else {
        *d = fx_sat32(q * 65536 + (r * 65536) / (int64_t)len);
    }
    return 0;
}

/* The projection of world point x (s = its distance) onto the plane. */
static fx_vec3_t project(const fx_pshadow_t *ps, fx_vec3_t x, q16_16_t s)
{
    int32_t p[3], xv[3] = {x.x, x.y, x.z};
    if (ps->directional) {
        /* P = X + dir s / k: |dir s| < 2^62, k > 0 */
        const int32_t dv[3] = {ps->ldir.x, ps->ldir.y, ps->ldir.z};
        for (int i = 0; i < 3; i++)
            p[i] = fx_sat32((int64_t)xv[i] + ((int64_t)dv[i] * s) / ps->k_dir);
    } else {
        /* P = L + (X - L) s(L) / (s(L) - s(X)), s(L) - s(X) >= s(L) 2^-MAG */
        const int32_t lv[3] = {ps->lpos.x, ps->lpos.y, ps->lpos.z};
        int64_t den = (int64_t)ps->s_light - s;
        for (int i = 0; i < 3; i++) {
            int64_t dx = fx_sat32((int64_t)xv[i] - lv[i]);
            p[i] = fx_sat32((int64_t)lv[i] + (dx * ps->s_light) / den);
        }
    }
    return fx_vec3(p[0], p[1], p[2]);
}

/* Clip space, outcode and (in front) screen position of a projected point. */
static void to_screen(const fx_plan_t *plan, fx_vec3_t p, fx_vert_t *v)
{
    fx_vec4_t c = fx_mat4_apply_rows(&plan->viewproj, p, 11u); /* x, y, w; fx_mat4_apply beyond the world */
    v->cx = c.x;
    v->cy = c.y;
    v->cw = c.w;
    if (v->cw >= plan->near_z)
        fx_geometry_project(plan, v);
    else
        v->sx = v->sy = 0, v->q = 0;
    v->outcode = (uint8_t)fx_clip_outcode(plan, v);
}

/* The rows in [first, last] whose pixel centres lie between the smallest
 * and the largest of sy (sub-pixel units, within the guard band: |sy| <
 * 2^21); returns 0 when there are none. */
static int centre_rows(const int32_t sy[3], int64_t first, int64_t last, int64_t *r0, int64_t *r1)
{
    int32_t lo = sy[0], hi = sy[0];
    for (int i = 1; i < 3; i++) {
        lo = sy[i] < lo ? sy[i] : lo;
        hi = sy[i] > hi ? sy[i] : hi;
    }
    *r0 = -fx_asr64(-((int64_t)lo - SUB_HALF), FX_SUBPIXEL_BITS);
    *r1 = fx_asr64((int64_t)hi - SUB_HALF, FX_SUBPIXEL_BITS);
    *r0 = *r0 < first ? first : *r0;
    *r1 = *r1 > last ? last : *r1;
    return *r0 <= *r1;
}

/* What a caster triangle needs in every band: nothing (in the plane,
 * wholly under it or above the light), the mask rows its stored
 * projection covers, or (crossing the slab's bounds or needing the camera
 * clip) every row. Rows [lo, hi]; lo > hi: nothing. */
static fx_pshadow_rows_t tri_rows_of(const fx_pshadow_t *ps, const fx_pshadow_vert_t *const pv[3])
{
    fx_pshadow_rows_t r = {INT16_MAX, -1}; /* none: hi < every band */
    unsigned slab_or = 0, oc_or = 0, oc_and = ~0u;
    int64_t lo, hi;

    for (int i = 0; i < 3; i++)
        slab_or |= 1u << pv[i]->slab;
    if (pv[0]->on_plane && pv[1]->on_plane && pv[2]->on_plane)
        return r; /* in the plane: the receiver itself */
    if (!(slab_or & (1u << SLAB_IN)) && slab_or != ((1u << SLAB_BELOW) | (1u << SLAB_ABOVE)))
        return r; /* wholly below the plane or above the light */
    if (slab_or == (1u << SLAB_IN)) {
        for (int i = 0; i < 3; i++) {
            oc_or |= pv[i]->outcode;
            oc_and &= pv[i]->outcode;
        }
        if (oc_and & FX_OUT_REJECT)
            return r;
    }
    if (slab_or != (1u << SLAB_IN) || (oc_or & FX_OUT_NEEDS_CLIP)) {
        r.lo = 0;
        r.hi = (int16_t)(ps->scene->height - 1);
        return r;
    }
    {
        const int32_t sy[3] = {pv[0]->sy, pv[1]->sy, pv[2]->sy};
        if (!centre_rows(sy, 0, ps->scene->height - 1, &lo, &hi))
            return r;
    }
    r.lo = (int16_t)lo;
    r.hi = (int16_t)hi;
    return r;
}

static void tri_rows(fx_pshadow_t *ps)
{
    const fx_scene_t *scene = ps->scene;
    uint32_t base = 0, k = 0;
    for (int o = 0; o < scene->nobjects; o++) {
        const fx_mesh_t *mesh = &scene->meshes[scene->objects[o].mesh];
        if (!scene->objects[o].cast)
            continue;
        for (uint32_t t = 0; t < mesh->ntris; t++) {
            const fx_pshadow_vert_t *pv[3];
            for (int i = 0; i < 3; i++)
                pv[i] = &ps->verts[base + mesh->tris[3 * t + (uint32_t)i]];
            ps->rows[k++] = tri_rows_of(ps, pv);
        }
        base += mesh->nverts;
    }
}

int fx_pshadow_build(fx_pshadow_t *ps, const fx_scene_t *scene, const fx_plan_t *plan, int light,
                     int band_lines, void *work, size_t work_size)
{
    unsigned char *w = work;
    const fx_light_t *lt;
    int64_t s_l;
    uint32_t nv = 0;

    if (!ps)
        return -EINVAL;
    memset(ps, 0, sizeof *ps);
    if (!scene || !plan || !work || light < 0 || light >= scene->nlights || band_lines < 1)
        return -EINVAL;
    if (work_size < fx_pshadow_work_size(scene, band_lines))
        return -ENOMEM;
    if (plane_normalise(scene->shadow_plane, ps->n, &ps->d) < 0)
        return -EINVAL;
    ps->scene = scene;
    ps->plan = plan;
    ps->light = light;
    ps->width = scene->width;
    ps->verts = (fx_pshadow_vert_t *)(void *)w;
    ps->nverts = caster_count(scene, 0);
    w += align8((size_t)ps->nverts * sizeof(fx_pshadow_vert_t));
    ps->rows = (fx_pshadow_rows_t *)(void *)w;
    w += align8((size_t)caster_count(scene, 1) * sizeof(fx_pshadow_rows_t));
    ps->mask = (uint32_t *)(void *)w;
    ps->mask_words = mask_words(scene, band_lines);
    memset(ps->mask, 0, ps->mask_words * sizeof(uint32_t));

    lt = &scene->lights[light];
    if (lt->type == FX_LIGHT_DIRECTIONAL) {
        /* k = n . (-dir): the light must come from one side of the plane */
        int64_t k = -(fx_rshift_round64(fx_smul64(ps->n[0], lt->dir.x) + fx_smul64(ps->n[1], lt->dir.y) +
                                            fx_smul64(ps->n[2], lt->dir.z),
                                        30));
        ps->directional = 1;
        s_l = k;
        ps->ldir = lt->dir;
    } else {
        s_l = dist(ps->n, ps->d, lt->pos);
        ps->lpos = lt->pos;
    }
    if (s_l == 0 || (!ps->directional && s_l >= -FX_PSHADOW_PLANE_TOL && s_l <= FX_PSHADOW_PLANE_TOL))
        return 0; /* light in (or along) the plane: no shadow on it */
    if (s_l < 0) {
        for (int i = 0; i < 3; i++)
            ps->n[i] = -ps->n[i];
        ps->d = -ps->d;
        s_l = -s_l;
    }
    if (ps->directional) {
        ps->k_dir = (q16_16_t)s_l;
    } else {
        ps->s_light = (q16_16_t)s_l;
        /* at least 1 LSB below the light: s(L) - s(X) >= 1 in the projection */
        int64_t gap = s_l >> FX_PSHADOW_MAG_BITS;
        ps->s_max = (q16_16_t)(s_l - (gap > 0 ? gap : 1));
    }

    for (int o = 0; o < scene->nobjects; o++) {
        const fx_object_t *obj = &scene->objects[o];
        const fx_mesh_t *mesh = &scene->meshes[obj->mesh];
        fx_mat4_t model;
        if (!obj->cast)
            continue;
        fx_mat4_object(&model, obj->scale, obj->rotate_deg, obj->translate);
        for (uint32_t i = 0; i < mesh->nverts; i++) {
            fx_pshadow_vert_t *pv = &ps->verts[nv++];
            fx_vec4_t w4 = fx_mat4_apply_rows(&model, mesh->pos[i], 7u);
            pv->w = fx_vec3(w4.x, w4.y, w4.z);
            pv->s = dist(ps->n, ps->d, pv->w);
            pv->on_plane = pv->s >= -FX_PSHADOW_PLANE_TOL && pv->s <= FX_PSHADOW_PLANE_TOL;
            pv->slab = pv->s < 0 ? SLAB_BELOW : !ps->directional && pv->s > ps->s_max ? SLAB_ABOVE : SLAB_IN;
            if (pv->slab == SLAB_IN) {
                fx_vert_t v;
                to_screen(plan, project(ps, pv->w, pv->s), &v);
                pv->cx = v.cx, pv->cy = v.cy, pv->cw = v.cw;
                pv->sx = v.sx, pv->sy = v.sy;
                pv->outcode = v.outcode;
            }
        }
    }
    ps->active = nv > 0;
    tri_rows(ps);
    return 0;
}

/* floor(n / d), d > 0 */
static int64_t floor_div(int64_t n, int64_t d) { return fx_floor_divmod(n, d, NULL); }

/* Set bits a .. b (inclusive) of the mask. */
static void mask_set(uint32_t *m, size_t a, size_t b)
{
    size_t wa = a >> 5, wb = b >> 5;
    uint32_t ha = ~0u << (a & 31u), hb = ~0u >> (31u - (b & 31u));
    if (wa == wb) {
        m[wa] |= ha & hb;
        return;
    }
    m[wa] |= ha;
    for (size_t i = wa + 1; i < wb; i++)
        m[i] = ~0u;
    m[wb] |= hb;
}

/* One projected triangle (screen, sub-pixel units) into the band's mask:
 * pixel centres inside, top-left rule on the edges (the coverage rule of
 * fixel/raster.h), so triangles sharing an edge leave no gap. */
static void mask_tri(fx_pshadow_t *ps, const fx_vert_t *p0, const fx_vert_t *p1, const fx_vert_t *p2)
{
    const fx_vert_t *v[3] = {p0, p1, p2};
    int64_t A[3], B[3], C[3], bias[3], area2 = fx_geometry_area2(p0, p1, p2), r0, r1;
    const int32_t sy[3] = {p0->sy, p1->sy, p2->sy};

    if (area2 == 0 || !centre_rows(sy, ps->y0, ps->y0 + ps->lines - 1, &r0, &r1))
        return;
    if (area2 < 0) { /* wind it positive: edge functions > 0 inside */
        v[1] = p2;
        v[2] = p1;
    }
    for (int k = 0; k < 3; k++) {
        /* edge k from v[k+1] to v[k+2]: E = A x + B y + C > 0 inside;
         * coordinates within the guard band (< 2^21): |A|, |B| < 2^22,
         * |C| < 2^44 */
        const fx_vert_t *a = v[k == 2 ? 0 : k + 1], *b = v[k == 0 ? 2 : k - 1]; /* no division */
        A[k] = (int64_t)a->sy - b->sy;
        B[k] = (int64_t)b->sx - a->sx;
        C[k] = -(A[k] * a->sx + B[k] * a->sy);
        bias[k] = (A[k] > 0 || (A[k] == 0 && B[k] > 0)) ? 0 : 1;
    }
    for (int64_t py = r0; py <= r1; py++) {
        int64_t yc = py * SUB_ONE + SUB_HALF, xl = 0, xr = ps->width - 1;
        for (int k = 0; k < 3 && xl <= xr; k++) {
            /* inside: A ONE px + K >= 0 at the centre of pixel px */
            int64_t K = A[k] * SUB_HALF + B[k] * yc + C[k] - bias[k];
            if (A[k] > 0) {
                int64_t lo = -floor_div(K, A[k] * SUB_ONE); /* ceil(-K / (A ONE)) */
                xl = lo > xl ? lo : xl;
            } else if (A[k] < 0) {
                int64_t hi = floor_div(K, -A[k] * SUB_ONE);
                xr = hi < xr ? hi : xr;
            } else if (K < 0) {
                xr = -1;
            }
        }
        if (xl <= xr) {
            size_t row = (size_t)(py - ps->y0) * (size_t)ps->width;
            mask_set(ps->mask, row + (size_t)xl, row + (size_t)xr);
        }
    }
}

/* A projected triangle that may cross the near, far or guard planes. */
static void mask_tri_clip(fx_pshadow_t *ps, const fx_vert_t *a, const fx_vert_t *b, const fx_vert_t *c)
{
    fx_vert_t poly[FX_CLIP_MAX_VERTS];
    int n;

    if (a->outcode & b->outcode & c->outcode & FX_OUT_REJECT)
        return;
    if (!((a->outcode | b->outcode | c->outcode) & FX_OUT_NEEDS_CLIP)) {
        mask_tri(ps, a, b, c);
        return;
    }
    n = fx_clip_triangle(ps->plan, a, b, c, 0, poly);
    for (int i = 1; i + 1 < n; i++)
        mask_tri(ps, &poly[0], &poly[i], &poly[i + 1]);
}

/* A world point of the slab clipper. */
typedef struct slab_pt {
    fx_vec3_t w;
    q16_16_t s;
} slab_pt_t;

/* Lexicographic order, so that an edge shared by two triangles is cut at
 * the same point whichever way either walks it. */
static int pt_less(const slab_pt_t *a, const slab_pt_t *b)
{
    if (a->w.x != b->w.x)
        return a->w.x < b->w.x;
    if (a->w.y != b->w.y)
        return a->w.y < b->w.y;
    return a->w.z < b->w.z;
}

static FX_OUTLINE int32_t lerp(int32_t a, int32_t b, int64_t num, int64_t den)
{
    /* |b - a| < 2^32, 0 <= num <= den < 2^31: the product < 2^63 */
    return fx_sat32((int64_t)a + (((int64_t)b - a) * num) / den);
}

/* Where edge a - b crosses s = level (a and b on either side). */
static slab_pt_t slab_cut(const slab_pt_t *a, const slab_pt_t *b, q16_16_t level)
{
    const slab_pt_t *p = pt_less(a, b) ? a : b, *q = p == a ? b : a;
    int64_t num = (int64_t)level - p->s, den = (int64_t)q->s - p->s;
    slab_pt_t r;
    if (den < 0)
        num = -num, den = -den;
    while (den >= ((int64_t)1 << 31)) {
        num = fx_asr64(num, 1);
        den = fx_asr64(den, 1);
    }
    if (den == 0)
        return *p;
    r.w = fx_vec3(lerp(p->w.x, q->w.x, num, den), lerp(p->w.y, q->w.y, num, den),
                  lerp(p->w.z, q->w.z, num, den));
    r.s = level;
    return r;
}

/* Keep the part of polygon in (n points) where sign * (s - level) >= 0. */
static int slab_clip(const slab_pt_t *in, int n, slab_pt_t *out, q16_16_t level, int sign)
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        const slab_pt_t *a = &in[i], *b = &in[i + 1 == n ? 0 : i + 1];
        int ia = sign * ((int64_t)a->s - level) >= 0, ib = sign * ((int64_t)b->s - level) >= 0;
        if (ia)
            out[m++] = *a;
        if (ia != ib)
            out[m++] = slab_cut(a, b, level);
    }
    return m;
}

/* A caster triangle partly outside the slab: clip it in world space,
 * project the polygon's corners, draw its fan. */
static void mask_slab_tri(fx_pshadow_t *ps, const fx_pshadow_vert_t *const t[3])
{
    slab_pt_t a[SLAB_MAX_VERTS], b[SLAB_MAX_VERTS];
    fx_vert_t v[SLAB_MAX_VERTS];
    int n;

    for (int i = 0; i < 3; i++)
        a[i].w = t[i]->w, a[i].s = t[i]->s;
    n = slab_clip(a, 3, b, 0, 1);
    if (!ps->directional) {
        n = slab_clip(b, n, a, ps->s_max, -1);
    } else {
        memcpy(a, b, (size_t)n * sizeof a[0]);
    }
    if (n < 3)
        return;
    for (int i = 0; i < n; i++)
        to_screen(ps->plan, project(ps, a[i].w, a[i].s), &v[i]);
    for (int i = 1; i + 1 < n; i++)
        mask_tri_clip(ps, &v[0], &v[i], &v[i + 1]);
}

void fx_pshadow_band(fx_pshadow_t *ps, int y0, int lines)
{
    const fx_scene_t *scene = ps->scene;
    uint32_t base = 0, k = 0;

    ps->y0 = y0;
    ps->lines = lines;
    if (!ps->active)
        return;
    FX_ASSERT(((size_t)lines * (size_t)ps->width + 31u) / 32u <= ps->mask_words);
    memset(ps->mask, 0, ps->mask_words * sizeof(uint32_t));
    for (int o = 0; o < scene->nobjects; o++) {
        const fx_object_t *obj = &scene->objects[o];
        const fx_mesh_t *mesh = &scene->meshes[obj->mesh];
        if (!obj->cast)
            continue;
        for (uint32_t t = 0; t < mesh->ntris; t++) {
            const fx_pshadow_rows_t r = ps->rows[k++];
            const fx_pshadow_vert_t *pv[3];
            fx_vert_t v[3];
            if (r.hi < y0 || r.lo >= y0 + lines)
                continue; /* none: hi = -1 */
            for (int i = 0; i < 3; i++)
                pv[i] = &ps->verts[base + mesh->tris[3 * t + (uint32_t)i]];
            if (pv[0]->slab != SLAB_IN || pv[1]->slab != SLAB_IN || pv[2]->slab != SLAB_IN) {
                mask_slab_tri(ps, pv);
                continue;
            }
            /* in the slab: projected and snapped once per frame */
            for (int i = 0; i < 3; i++) {
                v[i].cx = pv[i]->cx, v[i].cy = pv[i]->cy, v[i].cw = pv[i]->cw;
                v[i].sx = pv[i]->sx, v[i].sy = pv[i]->sy, v[i].q = 0;
                v[i].outcode = pv[i]->outcode;
            }
            mask_tri_clip(ps, &v[0], &v[1], &v[2]);
        }
        base += mesh->nverts;
    }
}
