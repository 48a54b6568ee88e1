/*
 * fixel-ref: BVH for shadow rays (see ref_bvh.h).
 */
#include "ref_bvh.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define LEAF_SIZE 4
#define HIT_TOL 1e-12

typedef struct builder {
    ref_bvh_t *bvh;
    const double (*tri)[3][3];
    double (*cent)[3];
    size_t *idx;
    double pad;
} builder_t;

/* Partition idx[lo, hi) so that idx[nth] holds the element of rank nth by
 * cent[.][axis] (quickselect with a three-way partition: equal keys make
 * progress too). */
static void select_nth(size_t *idx, const double (*cent)[3], size_t lo, size_t hi, size_t nth,
                       int axis)
{
    while (hi - lo > 1) {
        double pivot = cent[idx[lo + (hi - lo) / 2]][axis];
        size_t lt = lo, i = lo, gt = hi;
        while (i < gt) {
            double k = cent[idx[i]][axis];
            if (k < pivot) {
                size_t t = idx[i];
                idx[i++] = idx[lt];
                idx[lt++] = t;
            } else if (k > pivot) {
                size_t t = idx[i];
                idx[i] = idx[--gt];
                idx[gt] = t;
            } else {
                i++;
            }
        }
        if (nth < lt)
            hi = lt;
        else if (nth >= gt)
            lo = gt;
        else
            return;
    }
}

static size_t build(builder_t *B, size_t lo, size_t hi)
{
    ref_bvh_t *bvh = B->bvh;
    size_t node = bvh->nnodes++;
    ref_bvh_node_t *n = &bvh->nodes[node];
    double clo[3], chi[3];
    int axis = 0;

    for (int k = 0; k < 3; k++) {
        n->lo[k] = clo[k] = HUGE_VAL;
        n->hi[k] = chi[k] = -HUGE_VAL;
    }
    for (size_t i = lo; i < hi; i++) {
        const double(*t)[3] = B->tri[B->idx[i]];
        const double *c = B->cent[B->idx[i]];
        for (int k = 0; k < 3; k++) {
            for (int v = 0; v < 3; v++) {
                n->lo[k] = fmin(n->lo[k], t[v][k]);
                n->hi[k] = fmax(n->hi[k], t[v][k]);
            }
            clo[k] = fmin(clo[k], c[k]);
            chi[k] = fmax(chi[k], c[k]);
        }
    }
    for (int k = 0; k < 3; k++) {
        n->lo[k] -= B->pad;
        n->hi[k] += B->pad;
    }
    if (hi - lo <= LEAF_SIZE) {
        n->a = lo;
        n->b = 0;
        n->count = hi - lo;
        return node;
    }
    for (int k = 1; k < 3; k++)
        if (chi[k] - clo[k] > chi[axis] - clo[axis])
            axis = k;
    {
        size_t mid = lo + (hi - lo) / 2;
        size_t left, right;
        select_nth(B->idx, (const double(*)[3])B->cent, lo, hi, mid, axis);
        left = build(B, lo, mid);
        right = build(B, mid, hi);
        n = &bvh->nodes[node];
        n->a = left;
        n->b = right;
        n->count = 0;
    }
    return node;
}

void ref_bvh_free(ref_bvh_t *bvh)
{
    free(bvh->nodes);
    free(bvh->tris);
    memset(bvh, 0, sizeof *bvh);
}

int ref_bvh_build(ref_bvh_t *bvh, const double (*tri)[3][3], size_t n, double pad)
{
    builder_t B;

    memset(bvh, 0, sizeof *bvh);
    if (n == 0)
        return 0;
    if (n > SIZE_MAX / 2 / sizeof(ref_bvh_node_t))
        return -1;
    B.bvh = bvh;
    B.tri = tri;
    B.pad = pad;
    B.cent = malloc(n * sizeof *B.cent);
    B.idx = malloc(n * sizeof *B.idx);
    bvh->nodes = malloc(2 * n * sizeof *bvh->nodes);
    bvh->tris = malloc(n * sizeof *bvh->tris);
    if (!B.cent || !B.idx || !bvh->nodes || !bvh->tris) {
        free(B.cent);
        free(B.idx);
        ref_bvh_free(bvh);
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        B.idx[i] = i;
        for (int k = 0; k < 3; k++)
            B.cent[i][k] = (tri[i][0][k] + tri[i][1][k] + tri[i][2][k]) / 3.0;
    }
    build(&B, 0, n);
    for (size_t i = 0; i < n; i++) {
        const double(*t)[3] = tri[B.idx[i]];
        ref_bvh_tri_t *d = &bvh->tris[i];
        for (int k = 0; k < 3; k++) {
            d->v0[k] = t[0][k];
            d->e1[k] = t[1][k] - t[0][k];
            d->e2[k] = t[2][k] - t[0][k];
        }
    }
    bvh->ntris = n;
    free(B.cent);
    free(B.idx);
    return 0;
}

/* Slab test without division, so axis-parallel rays need no infinities. */
static int ray_box(const ref_bvh_node_t *n, const double o[3], const double d[3], double tmax)
{
    double t0 = 0.0, t1 = tmax;
    for (int k = 0; k < 3; k++) {
        if (d[k] == 0.0) {
            if (o[k] < n->lo[k] || o[k] > n->hi[k])
                return 0;
        } else {
            double inv = 1.0 / d[k];
            double a = (n->lo[k] - o[k]) * inv, b = (n->hi[k] - o[k]) * inv;
            if (a > b) {
                double t = a;
                a = b;
                b = t;
            }
            if (a > t0)
                t0 = a;
            if (b < t1)
                t1 = b;
            if (!(t0 <= t1))
                return 0;
        }
    }
    return 1;
}

/* Moller-Trumbore, two-sided. */
static int ray_tri(const ref_bvh_tri_t *t, const double o[3], const double d[3], double tmax)
{
    double p[3], q[3], s[3], det, inv, u, v, tt;
    p[0] = d[1] * t->e2[2] - d[2] * t->e2[1];
    p[1] = d[2] * t->e2[0] - d[0] * t->e2[2];
    p[2] = d[0] * t->e2[1] - d[1] * t->e2[0];
    det = t->e1[0] * p[0] + t->e1[1] * p[1] + t->e1[2] * p[2];
    if (det == 0.0 || !isfinite(det))
        return 0;
    inv = 1.0 / det;
    for (int k = 0; k < 3; k++)
        s[k] = o[k] - t->v0[k];
    u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) * inv;
    if (!(u >= -HIT_TOL && u <= 1.0 + HIT_TOL))
        return 0;
    q[0] = s[1] * t->e1[2] - s[2] * t->e1[1];
    q[1] = s[2] * t->e1[0] - s[0] * t->e1[2];
    q[2] = s[0] * t->e1[1] - s[1] * t->e1[0];
    v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) * inv;
    if (!(v >= -HIT_TOL && u + v <= 1.0 + HIT_TOL))
        return 0;
    tt = (t->e2[0] * q[0] + t->e2[1] * q[1] + t->e2[2] * q[2]) * inv;
    return tt > 0.0 && tt < tmax;
}

int ref_bvh_occluded(const ref_bvh_t *bvh, const double o[3], const double d[3], double tmax)
{
    size_t stack[REF_BVH_STACK];
    int sp = 0;

    if (bvh->nnodes == 0)
        return 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const ref_bvh_node_t *n = &bvh->nodes[stack[--sp]];
        if (!ray_box(n, o, d, tmax))
            continue;
        if (n->count) {
            for (size_t i = 0; i < n->count; i++)
                if (ray_tri(&bvh->tris[n->a + i], o, d, tmax))
                    return 1;
        } else {
            /* depth <= log2(n) + 1 keeps sp far below the bound */
            if (sp + 2 > REF_BVH_STACK)
                return 0;
            stack[sp++] = n->b;
            stack[sp++] = n->a;
        }
    }
    return 0;
}
