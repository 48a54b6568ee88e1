/*
 * fixel geometry stage: per object, transform its vertices to world and clip
 * space and light them (gouraud) or keep position and normal (phong); per
 * triangle, reject, cull, clip-test and record it with its screen row range
 * (and, flat, its colour).
 */
#include <errno.h>
#include <string.h>

#include "fixel/clip.h"
#include "fixel/geometry.h"

#define SUB_ONE ((int32_t)1 << FX_SUBPIXEL_BITS)
#define SUB_HALF ((int32_t)1 << (FX_SUBPIXEL_BITS - 1))

static size_t align8(size_t n) { return (n + 7u) & ~(size_t)7u; }

size_t fx_geometry_work_size(const fx_scene_t *scene, const fx_plan_t *plan)
{
    return align8(plan->total_verts * sizeof(fx_vert_t)) + align8(plan->total_tris * sizeof(fx_tri_t)) +
           align8((size_t)scene->nmaterials * sizeof(fx_shade_mat_t)) + align8((size_t)scene->nobjects);
}

/* round(n / d) for d > 0, ties away from zero. */
static int64_t div_round(int64_t n, int64_t d)
{
    return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}

/* x / w in Q2.30 from the reciprocal 2^63 / (w 2^c), saturated at +-2^40
 * (vertices that far out belong to triangles the clipper re-projects). */
static int64_t ndc_q30(int32_t x, uint32_t rm, int c)
{
    int64_t t = fx_asr64(fx_smul64_u(x, rm), (unsigned)(33 - c)); /* |x rm| < 2^63 */
    const int64_t lim = (int64_t)1 << 40;
    return t > lim ? lim : t < -lim ? -lim : t;
}

/* Perspective divide without a division (one per vertex would be three
 * 64-bit library divisions on Cortex-M): 1/w from fx_recip_norm (relative
 * error < 2^-31), so screen positions are within 2^-10 sub-pixel of the
 * exact quotient before rounding. */
void fx_geometry_project(const fx_plan_t *plan, fx_vert_t *v)
{
    int64_t hw = (int64_t)plan->width * SUB_HALF, hh = (int64_t)plan->height * SUB_HALF;
    uint32_t w = (uint32_t)v->cw;
    int c;
    uint32_t rm;
    uint64_t q;

    FX_ASSERT(v->cw >= plan->near_z && v->cw > 0);
    c = fx_clz32(w);
    rm = fx_recip_norm(w << c); /* ~ 2^63 / (w 2^c) */
    /* |ndc| <= 2^40, hw, hh < 2^19: the products fit int64 */
    v->sx = (int32_t)(hw + fx_rshift_round64(fx_mul64x32(ndc_q30(v->cx, rm, c), (int32_t)hw), 30));
    v->sy = (int32_t)(hh - fx_rshift_round64(fx_mul64x32(ndc_q30(v->cy, rm, c), (int32_t)hh), 30));
    /* q = near 2^30 / w = near rm 2^(c - 33) rounded (within 1 of the exact
     * quotient), at most 2^30 since w >= near */
    q = (fx_umul64((uint32_t)plan->near_z, rm) + ((uint64_t)1 << (32 - c))) >> (33 - c);
    v->q = (uint32_t)(q > ((uint64_t)1 << 30) ? (uint64_t)1 << 30 : q);
}

/* ceil(a / 2^s) and floor(a / 2^s) for any sign. */
static int32_t ceil_shift(int32_t a, unsigned s) { return -fx_asr32(-a, s); }

/* Rows (or columns) whose centres lie in [lo, hi] sub-pixel units,
 * clamped to 0 .. n-1; returns 0 when there are none. */
static int centre_range(int32_t lo, int32_t hi, int n, int *first, int *last)
{
    int32_t a = ceil_shift(lo - SUB_HALF, FX_SUBPIXEL_BITS);
    int32_t b = fx_asr32(hi - SUB_HALF, FX_SUBPIXEL_BITS);
    if (a < 0)
        a = 0;
    if (b > n - 1)
        b = n - 1;
    *first = (int)a;
    *last = (int)b;
    return a <= b;
}

/* Geometric normal direction of a world-space triangle: the exact cross
 * product of its edges (Q32 in int64: edges < 2^31 each is not needed,
 * scene edges are far smaller; products are kept whole so tiny triangles
 * keep their direction), scaled into [2^29, 2^30). */
fx_vec3_t fx_geometry_face_dir(fx_vec3_t a, fx_vec3_t b, fx_vec3_t c)
{
    int32_t u[3], w[3];
    int64_t n[3];
    int shift;

    if ((fx_mag32(a.x) | fx_mag32(a.y) | fx_mag32(a.z) | fx_mag32(b.x) | fx_mag32(b.y) | fx_mag32(b.z) |
         fx_mag32(c.x) | fx_mag32(c.y) | fx_mag32(c.z)) < ((uint32_t)1 << 29)) {
        /* coordinates in [-2^29, 2^29) (the world's range): edges below
         * 2^30 in 32 bits */
        u[0] = b.x - a.x, u[1] = b.y - a.y, u[2] = b.z - a.z;
        w[0] = c.x - a.x, w[1] = c.y - a.y, w[2] = c.z - a.z;
    } else {
        int64_t ux = (int64_t)b.x - a.x, uy = (int64_t)b.y - a.y, uz = (int64_t)b.z - a.z;
        int64_t vx = (int64_t)c.x - a.x, vy = (int64_t)c.y - a.y, vz = (int64_t)c.z - a.z;
        /* Keep |u|, |v| below 2^30 so each product fits in 2^61. */
        while (ux > (1 << 30) || ux < -(1 << 30) || uy > (1 << 30) || uy < -(1 << 30) ||
               uz > (1 << 30) || uz < -(1 << 30) || vx > (1 << 30) || vx < -(1 << 30) ||
               vy > (1 << 30) || vy < -(1 << 30) || vz > (1 << 30) || vz < -(1 << 30)) {
            ux = fx_asr64(ux, 1);
            uy = fx_asr64(uy, 1);
            uz = fx_asr64(uz, 1);
            vx = fx_asr64(vx, 1);
            vy = fx_asr64(vy, 1);
            vz = fx_asr64(vz, 1);
        }
        u[0] = (int32_t)ux, u[1] = (int32_t)uy, u[2] = (int32_t)uz;
        w[0] = (int32_t)vx, w[1] = (int32_t)vy, w[2] = (int32_t)vz;
    }
    /* |u|, |w| <= 2^30: int32 x int32 products (fx_cross64: no 64 x 64
     * library product on Cortex-M0, 32-bit ones for short edges) */
    n[0] = fx_cross64(u[1], w[2], u[2], w[1]);
    n[1] = fx_cross64(u[2], w[0], u[0], w[2]);
    n[2] = fx_cross64(u[0], w[1], u[1], w[0]);
    /* Bring the largest component into [2^29, 2^30): shift by its bit
     * length - 30. */
    {
        uint64_t m = 0;
        FX_UNROLL
        for (int i = 0; i < 3; i++) {
            uint64_t a64 = n[i] < 0 ? 0u - (uint64_t)n[i] : (uint64_t)n[i];
            m = a64 > m ? a64 : m;
        }
        if (m == 0)
            return fx_vec3(0, 0, 0);
        shift = 64 - fx_clz64(m) - 30;
    }
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        n[i] = shift >= 0 ? fx_asr64(n[i], (unsigned)shift) : n[i] * ((int64_t)1 << -shift);
    return fx_vec3((q16_16_t)n[0], (q16_16_t)n[1], (q16_16_t)n[2]);
}

fx_vec3_t fx_geometry_face_normal(fx_vec3_t a, fx_vec3_t b, fx_vec3_t c)
{
    return fx_vec3_normalize(fx_geometry_face_dir(a, b, c));
}

/* round((a + b + c) / 3) = a + round((b - a + c - a) / 3): the difference
 * is small for a scene's triangles, so the division is usually 32-bit (a
 * 64-bit one is a long library loop on Cortex-M). */
static q16_16_t centroid1(q16_16_t a, q16_16_t b, q16_16_t c)
{
    int64_t d = (int64_t)b - a + ((int64_t)c - a);
    if (d >= INT32_MIN + 1 && d <= INT32_MAX - 1) {
        /* |d| + 1 <= 2^31 - 1: fx_udiv3 on ARMv6-M (no divide instruction) */
        const int32_t d32 = (int32_t)d;
        const uint32_t m = (uint32_t)(d32 >= 0 ? d32 : -d32) + 1u;
        const int32_t q = (int32_t)(FX_ARMV6M ? fx_udiv3(m) : m / 3u);
        return (q16_16_t)(a + (d32 >= 0 ? q : -q));
    }
    return (q16_16_t)(a + div_round(d, 3));
}

/* The lights that reach the object (fx_plan_object_lights, per frame). */
static unsigned obj_lights(const fx_frame_t *f, const fx_object_t *obj)
{
    return f->lights[obj - f->scene->objects];
}

static fx_vec3_t centroid3(const fx_vec3_t w[3])
{
    return fx_vec3(centroid1(w[0].x, w[1].x, w[2].x), centroid1(w[0].y, w[1].y, w[2].y),
                   centroid1(w[0].z, w[1].z, w[2].z));
}

void fx_geometry_flat_parts(const fx_frame_t *f, const fx_object_t *obj, const fx_vec3_t w[3],
                            uint32_t rest[3], uint32_t parts[][3])
{
    fx_shade_point_parts_in(&f->plan->shade, &f->mats[obj->material], centroid3(w),
                            fx_geometry_face_dir(w[0], w[1], w[2]), f->plan->shadow_split,
                            obj_lights(f, obj), rest, parts);
}

static void flat_colour(const fx_frame_t *f, const fx_object_t *obj, const fx_vec3_t w[3],
                        uint8_t rgb[3])
{
    fx_vec3_t centroid, n;
    fx_rgb_t c;

    centroid = centroid3(w);
    n = fx_geometry_face_dir(w[0], w[1], w[2]); /* the shading normalises it */
    c = fx_shade_point_in(&f->plan->shade, &f->mats[obj->material], centroid, n, NULL,
                          obj_lights(f, obj));
    rgb[0] = fx_channel8(c.r);
    rgb[1] = fx_channel8(c.g);
    rgb[2] = fx_channel8(c.b);
}

/* Transform one object's vertices into the frame's vertex array: clip
 * space, screen position, outcode and world position (attr[0..2]). */
static void transform_object(fx_frame_t *f, const fx_object_t *obj, const fx_mat4_t *model,
                             fx_vert_t *out)
{
    const fx_mesh_t *mesh = &f->scene->meshes[obj->mesh];
    const int moved = fx_mat4_is_translation(model); /* no rotation or scale: no products */

    for (uint32_t i = 0; i < mesh->nverts; i++) {
        fx_vert_t *v = &out[i];
        fx_vec3_t p;
        if (moved) {
            p = fx_mat4_move_point(model, mesh->pos[i]);
        } else {
            fx_vec4_t w4 = fx_mat4_apply_rows(model, mesh->pos[i], 7u); /* fx_mat4_apply's x, y, z */
            p = fx_vec3(w4.x, w4.y, w4.z);
        }
        fx_vec4_t c = fx_mat4_apply_rows(&f->plan->viewproj, p, 11u); /* x, y, w: z is not kept */

        v->cx = c.x;
        v->cy = c.y;
        v->cw = c.w;
        if (v->cw >= f->plan->near_z)
            fx_geometry_project(f->plan, v);
        else
            v->sx = v->sy = 0, v->q = 0;
        v->outcode = (uint8_t)fx_clip_outcode(f->plan, v);
        v->lit = 0;
        v->attr[0] = p.x;
        v->attr[1] = p.y;
        v->attr[2] = p.z;
    }
}

/* Final attributes of a vertex a drawn triangle uses: gouraud lights it
 * (so hidden and culled vertices are never lit), phong adds its normal. */
static void light_vertex(fx_frame_t *f, const fx_object_t *obj, const fx_mat4_t *normal,
                         fx_shading_t shading, fx_vert_t *v, uint32_t i)
{
    const fx_mesh_t *mesh = &f->scene->meshes[obj->mesh];
    fx_vec3_t n, p;
    fx_rgb_t col;

    if (v->lit)
        return;
    v->lit = 1;
    if (shading == FX_SHADE_FLAT)
        return;
    n = fx_vec3_normalize(fx_mat4_is_translation(normal) ? mesh->normal[i] /* the same bits */
                                                         : fx_mat4_apply_dir(normal, mesh->normal[i]));
    if (FX_ENABLE_PHONG && shading == FX_SHADE_PHONG) {
        v->attr[3] = n.x;
        v->attr[4] = n.y;
        v->attr[5] = n.z;
        return;
    }
    p = fx_vec3(v->attr[0], v->attr[1], v->attr[2]);
#if FX_ENABLE_SHADOWS
    if (f->plan->nshadow) {
        uint32_t rest[3], parts[FX_MAX_SHADOW_LIGHTS][3];
        fx_shade_point_parts_in(&f->plan->shade, &f->mats[obj->material], p, n, f->plan->shadow_split,
                                obj_lights(f, obj), rest, parts);
        v->attr[3] = p.x;
        v->attr[4] = p.y;
        v->attr[5] = p.z;
        FX_UNROLL
        for (int c = 0; c < 3; c++) {
            v->attr[c] = (int32_t)rest[c];
            for (int j = 0; j < f->plan->nshadow; j++)
                v->attr[6 + 3 * j + c] = (int32_t)parts[j][c];
        }
        return;
    }
#endif
    col = fx_shade_point_in(&f->plan->shade, &f->mats[obj->material], p, n, NULL,
                            obj_lights(f, obj));
    v->attr[0] = col.r;
    v->attr[1] = col.g;
    v->attr[2] = col.b;
}

/* Front facing = counter-clockwise with y up = negative area with y down.
 * Zero area covers no pixel centre. */
static inline int culled(const fx_object_t *obj, int64_t area2)
{
    return area2 == 0 || (obj->cull_back && area2 > 0);
}

int fx_geometry_run(fx_frame_t *f, const fx_scene_t *scene, const fx_plan_t *plan, void *work,
                    size_t work_size)
{
    unsigned char *p = work;
    uint32_t vbase = 0;
#if FX_TRACK_IDS
    uint32_t tbase = 0;
#endif
    size_t need = fx_geometry_work_size(scene, plan);

    if (work_size < need || (!work && need))
        return -ENOMEM;
    memset(f, 0, sizeof *f);
    f->scene = scene;
    f->plan = plan;
    f->verts = (fx_vert_t *)(void *)p;
    p += align8(plan->total_verts * sizeof(fx_vert_t));
    f->tris = (fx_tri_t *)(void *)p;
    p += align8(plan->total_tris * sizeof(fx_tri_t));
    f->mats = (fx_shade_mat_t *)(void *)p;
    p += align8((size_t)scene->nmaterials * sizeof(fx_shade_mat_t));
    _Static_assert(FX_MAX_LIGHTS <= 8, "a light mask per object is one byte");
    f->lights = p;
    for (int oi = 0; oi < scene->nobjects; oi++)
        f->lights[oi] = (uint8_t)fx_plan_object_lights(plan, scene, oi);
    for (int i = 0; i < scene->nmaterials; i++)
        fx_shade_material_init(&f->mats[i], &plan->shade, &scene->materials[i]);
    /* the span evaluator's power tables, for the materials of phong objects */
    for (int oi = 0; oi < scene->nobjects; oi++) {
        fx_shade_mat_t *m = &f->mats[scene->objects[oi].material];
        if (FX_ENABLE_PHONG && fx_plan_shading(plan, &scene->objects[oi]) == FX_SHADE_PHONG &&
            !m->pow_ready && fx_shade_span_covers(&plan->shade, m))
            fx_shade_material_span_init(m);
    }

    for (int oi = 0; oi < scene->nobjects; oi++) {
        const fx_object_t *obj = &scene->objects[oi];
        const fx_mesh_t *mesh = &scene->meshes[obj->mesh];
        fx_shading_t shading = fx_plan_shading(plan, obj);
        fx_vert_t *vs = &f->verts[vbase];
        fx_mat4_t model, normal;

        fx_mat4_object(&model, obj->scale, obj->rotate_deg, obj->translate);
        fx_mat4_normal(&normal, obj->scale, obj->rotate_deg);
        transform_object(f, obj, &model, vs);
        for (uint32_t t = 0; t < mesh->ntris; t++) {
            const uint16_t *idx = &mesh->tris[3 * t];
            fx_vert_t *a = &vs[idx[0]], *b = &vs[idx[1]], *c = &vs[idx[2]];
            unsigned oa = a->outcode, ob = b->outcode, oc = c->outcode;
            fx_tri_t *tri;
            uint8_t flags = 0;
            int64_t area2 = 0;
            int32_t ymin, ymax, xmin, xmax;
            int r0, r1, c0, c1;

            if (oa & ob & oc & FX_OUT_REJECT)
                continue;
            if ((oa | ob | oc) & FX_OUT_NEEDS_CLIP) {
                fx_vert_t poly[FX_CLIP_MAX_VERTS];
                int n = fx_clip_triangle(plan, a, b, c, 0, poly);
                if (n < 3)
                    continue;
                ymin = ymax = poly[0].sy;
                xmin = xmax = poly[0].sx;
                for (int i = 0; i < n; i++) {
                    int j = i + 1 == n ? 0 : i + 1;
                    area2 += (int64_t)poly[i].sx * poly[j].sy - (int64_t)poly[j].sx * poly[i].sy;
                    ymin = poly[i].sy < ymin ? poly[i].sy : ymin;
                    ymax = poly[i].sy > ymax ? poly[i].sy : ymax;
                    xmin = poly[i].sx < xmin ? poly[i].sx : xmin;
                    xmax = poly[i].sx > xmax ? poly[i].sx : xmax;
                }
                if (culled(obj, area2))
                    continue;
                flags = FX_TRI_CLIP;
            } else {
                /* inside the guard band: differences below 2^22 */
                area2 = fx_cross64(b->sx - a->sx, c->sy - a->sy, c->sx - a->sx, b->sy - a->sy);
                if (culled(obj, area2)) /* (before the box: half the triangles) */
                    continue;
                ymin = a->sy < b->sy ? a->sy : b->sy;
                ymin = c->sy < ymin ? c->sy : ymin;
                ymax = a->sy > b->sy ? a->sy : b->sy;
                ymax = c->sy > ymax ? c->sy : ymax;
                xmin = a->sx < b->sx ? a->sx : b->sx;
                xmin = c->sx < xmin ? c->sx : xmin;
                xmax = a->sx > b->sx ? a->sx : b->sx;
                xmax = c->sx > xmax ? c->sx : xmax;
            }
            if (!centre_range(ymin, ymax, plan->height, &r0, &r1) ||
                !centre_range(xmin, xmax, plan->width, &c0, &c1))
                continue;
            tri = &f->tris[f->ntris];
            tri->flags = flags;
            tri->v[0] = vbase + idx[0];
            tri->v[1] = vbase + idx[1];
            tri->v[2] = vbase + idx[2];
            tri->row_min = (int16_t)r0;
            tri->row_max = (int16_t)r1;
            tri->object = (uint16_t)oi;
            tri->shading = (uint8_t)shading;
            tri->next = 0;
#if FX_TRACK_IDS
            tri->id = tbase + t + 1;
#endif
            if (FX_ENABLE_FLAT && shading == FX_SHADE_FLAT) { /* compiled out with the flat path */
                fx_vec3_t w[3] = {fx_vec3(a->attr[0], a->attr[1], a->attr[2]),
                                  fx_vec3(b->attr[0], b->attr[1], b->attr[2]),
                                  fx_vec3(c->attr[0], c->attr[1], c->attr[2])};
                flat_colour(f, obj, w, tri->flat_rgb);
            }
            light_vertex(f, obj, &normal, shading, a, idx[0]);
            light_vertex(f, obj, &normal, shading, b, idx[1]);
            light_vertex(f, obj, &normal, shading, c, idx[2]);
            f->ntris++;
        }
        vbase += mesh->nverts;
#if FX_TRACK_IDS
        tbase += mesh->ntris;
#endif
    }
    f->nverts = vbase;
    return 0;
}
