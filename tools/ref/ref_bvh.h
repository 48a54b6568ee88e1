/*
 * fixel-ref: bounding volume hierarchy over world-space triangles, for the
 * exact (ray-cast) shadows of the reference renderer.
 *
 * Built by median split on the longest axis of the centroid bounds, at most
 * four triangles per leaf, so the depth is at most log2(n) + 1 and the
 * traversal stack (REF_BVH_STACK) cannot overflow for any n < 2^100.
 * Triangles are two-sided; a ray hits a triangle when its barycentric
 * coordinates are >= -1e-12 and sum to <= 1 + 1e-12 (the tolerance closes
 * the rounding gap on shared edges, so shadow rays do not leak through a
 * closed mesh's seams; it widens occluders by 1e-12 of their size).
 */
#ifndef FIXEL_REF_BVH_H
#define FIXEL_REF_BVH_H

#include <stddef.h>

#define REF_BVH_STACK 128

typedef struct ref_bvh_node {
    double lo[3], hi[3];
    size_t a;               /* leaf: first triangle; inner: left child */
    size_t b;               /* inner: right child */
    size_t count;           /* leaf: triangles (> 0); inner: 0 */
} ref_bvh_node_t;

typedef struct ref_bvh_tri {
    double v0[3], e1[3], e2[3];
} ref_bvh_tri_t;

typedef struct ref_bvh {
    ref_bvh_node_t *nodes;
    size_t nnodes;
    ref_bvh_tri_t *tris;
    size_t ntris;
} ref_bvh_t;

/* tri[i] = three vertices. pad widens every box (world units) against
 * rounding. Returns 0, or -1 when out of memory. n may be 0. */
int ref_bvh_build(ref_bvh_t *bvh, const double (*tri)[3][3], size_t n, double pad);
void ref_bvh_free(ref_bvh_t *bvh);

/* 1 when a triangle is hit by o + t*d for some 0 < t < tmax. */
int ref_bvh_occluded(const ref_bvh_t *bvh, const double o[3], const double d[3], double tmax);

#endif /* FIXEL_REF_BVH_H */
