/*
 * fixel scene defaults and validation (include/fixel/scene.h).
 *
 * The ranges are those of SCENE-FORMAT.md version 1, checked on the stored
 * Q16.16 values (the values the renderer uses). The text parser checks the
 * same ranges line by line with messages, then calls fx_scene_validate as a
 * last net; keep src/parse.c in step with this file.
 */
#include <errno.h>
#include <stdint.h>
#include <string.h>

#include "fixel/scene.h"

void fx_scene_defaults(fx_scene_t *scene)
{
    FX_ASSERT(scene != NULL);
    memset(scene, 0, sizeof *scene);
    scene->width = 0;
    scene->height = 0;
    scene->specular_model = FX_SPECULAR_BLINN;
    scene->nlights = 0;
    scene->shadow_mode = FX_SHADOWS_NONE;
    scene->shadow_size = 64;
    scene->shadow_bias = 0;
    scene->shadow_bias_set = 0;
    scene->materials = NULL;
    scene->meshes = NULL;
    scene->objects = NULL;
}

static int unit_ok(q16_16_t v)
{
    return v >= 0 && v <= Q16_ONE;
}

static int rgb_ok(const fx_rgb_t *c)
{
    return unit_ok(c->r) && unit_ok(c->g) && unit_ok(c->b);
}

static int vec_is_zero(fx_vec3_t v)
{
    return v.x == 0 && v.y == 0 && v.z == 0;
}

/* A NUL within the name's FX_NAME_MAX bytes (a loop: newlib's memchr is
 * 116 bytes of Cortex-M0 code that nothing else links) */
static int name_ok(const char *name)
{
    for (int i = 0; i < FX_NAME_MAX; i++)
        if (name[i] == '\0')
            return 1;
    return 0;
}

/*
 * 1 when the camera has no view basis: eye == target, or up parallel to the
 * view direction d = target - eye (or up == 0). Exact: d x up == 0 is tested
 * as equal products; |d| <= 2^32 - 1 and |up| <= 2^31, so each product is
 * below 2^63 and fits int64 (no subtraction is needed).
 * The same test is in src/parse.c (it reports the line there).
 */
static int view_degenerate(const fx_camera_t *c)
{
    int64_t dx = (int64_t)c->target.x - c->eye.x;
    int64_t dy = (int64_t)c->target.y - c->eye.y;
    int64_t dz = (int64_t)c->target.z - c->eye.z;
    int64_t ux = c->up.x, uy = c->up.y, uz = c->up.z;

    if (dx == 0 && dy == 0 && dz == 0)
        return 1;
    return dy * uz == dz * uy && dz * ux == dx * uz && dx * uy == dy * ux;
}

/* |x| <= FX_WORLD_MAX in each coordinate. With every world point inside
 * that cube, a difference of two is shorter than 2 sqrt(3) FX_WORLD_MAX =
 * 28378 < 2^15: view-space coordinates, light vectors and distances fit
 * Q16.16 without saturation. */
#define WORLD_RAW ((int64_t)FX_WORLD_MAX << 16)
/* (2 sqrt(3) W)^2 = 12 W^2 < 2^30 */
_Static_assert(12LL * FX_WORLD_MAX * FX_WORLD_MAX < (1LL << 30), "world differences must fit Q16.16");

static int world_ok(fx_vec3_t v)
{
    return v.x >= -WORLD_RAW && v.x <= WORLD_RAW && v.y >= -WORLD_RAW && v.y <= WORLD_RAW &&
           v.z >= -WORLD_RAW && v.z <= WORLD_RAW;
}

/* Depth is q = near / w, kept down to 2^-16 (the rasterizer clamps Z =
 * q 2^31 at 2^15, FX_DEPTH_BITS 16 keeps q 2^16): beyond w = 65536 near
 * every surface would get the same depth. So far <= 65536 near (near <
 * 2^31, the product < 2^47). */
#define FX_DEPTH_RANGE 65536
static int depth_range_ok(const fx_camera_t *c)
{
    return (int64_t)c->far_z <= (int64_t)c->near_z * FX_DEPTH_RANGE;
}

static int atten_ok(const fx_light_t *l)
{
    if (l->kc < 0 || l->kl < 0 || l->kq < 0)
        return 0;
    return l->kc != 0 || l->kl != 0 || l->kq != 0;
}

static int light_ok(const fx_light_t *l)
{
    if (!rgb_ok(&l->diffuse) || !rgb_ok(&l->specular) || l->shadow > 1)
        return 0;
    switch (l->type) {
    case FX_LIGHT_DIRECTIONAL:
        return !vec_is_zero(l->dir);
    case FX_LIGHT_POINT:
        return atten_ok(l) && world_ok(l->pos);
    case FX_LIGHT_SPOT:
        return !vec_is_zero(l->dir) && atten_ok(l) && world_ok(l->pos) && l->cutoff_deg > 0 &&
               l->cutoff_deg <= Q16_INT(90) && l->exponent >= 0;
    default:
        return 0;
    }
}

static int material_ok(const fx_material_t *m)
{
    return name_ok(m->name) && rgb_ok(&m->ambient) && rgb_ok(&m->diffuse) &&
           rgb_ok(&m->specular) && m->shininess >= Q16_ONE && m->shininess <= Q16_INT(1024);
}

/* Unit normal within 1/64 in squared length: a parsed normal is within a
 * few LSB of unit; this catches zero and unnormalised normals given by hand.
 * Components are bounded first so the sum of squares fits (3 * 2^34). */
static int normal_ok(fx_vec3_t n)
{
    const int32_t lim = 2 * Q16_ONE;
    int64_t len2;

    if (n.x < -lim || n.x > lim || n.y < -lim || n.y > lim || n.z < -lim || n.z > lim)
        return 0;
    {
        /* most normals are far from the bounds: the squares of n >> 2 in
         * 32 bits (|n >> 2| <= 2^15, the sum below 3 2^30) are within
         * 3 (2 2^15 + 1) < 2^18 of len2 / 16, the bounds 2^22 from 2^28 */
        const int32_t ax = fx_asr32(n.x, 2), ay = fx_asr32(n.y, 2), az = fx_asr32(n.z, 2);
        const uint32_t q = (uint32_t)(ax * ax) + (uint32_t)(ay * ay) + (uint32_t)(az * az);
        const uint32_t c = (uint32_t)1 << 28, tol = (uint32_t)1 << 22, slack = (uint32_t)1 << 18;
        if (q >= c - tol + slack && q + slack <= c + tol)
            return 1;
        if (q + slack < c - tol || q > c + tol + slack)
            return 0;
    }
    len2 = fx_smul64(n.x, n.x) + fx_smul64(n.y, n.y) + fx_smul64(n.z, n.z);
    return len2 >= ((int64_t)1 << 32) - ((int64_t)1 << 26) &&
           len2 <= ((int64_t)1 << 32) + ((int64_t)1 << 26);
}

/* The mesh's own checks; a checked one's normals and indices (fx_mesh_check)
 * are not read again. */
static int mesh_ok(const fx_mesh_t *m)
{
    if (!name_ok(m->name) || m->nverts < 1 || m->nverts > 65535 || m->ntris < 1)
        return 0;
    if (!m->pos || !m->normal || !m->tris)
        return 0;
    if (m->checked == 1)
        return 1;
    if (m->checked != 0)
        return 0;
    for (uint32_t i = 0; i < m->nverts; i++)
        if (!normal_ok(m->normal[i]))
            return 0;
    /* the largest index, one test at the end */
    uint32_t top = 0;
    for (size_t i = 0, n = 3 * (size_t)m->ntris; i < n; i++)
        top = m->tris[i] > top ? m->tris[i] : top;
    return top < m->nverts;
}

static int object_ok(const fx_object_t *o, const fx_scene_t *s)
{
    if (o->mesh >= s->nmeshes || o->material >= s->nmaterials)
        return 0;
    /* as unsigned: the enum's type may be signed or unsigned (short enums) */
    if ((unsigned)o->shading > (unsigned)FX_SHADE_PHONG)
        return 0;
    if (o->scale.x == 0 || o->scale.y == 0 || o->scale.z == 0)
        return 0;
    return o->cull_back <= 1 && o->cast <= 1;
}

/*
 * Camera ranges: eye and target in the world cube; a view basis (the same
 * test as fx_mat4_look_at, which also refuses an up within 2^-16 of the
 * view direction); projection entries that fit Q16.16: with f = cot(fov/2)
 * = c / s (Q2.30 cosine and sine of fov/2), m11 = f and m00 = f H / W must
 * stay below 2^15 - 1, i.e. c max(H, W) < (2^15 - 1) s W (c, s <= 2^30,
 * H, W <= 2^11: both sides < 2^57). On success *vp is the view-projection.
 */
static int camera_range(const fx_scene_t *sc, fx_mat4_t *vp, fx_mat4_t *view_out)
{
    const fx_camera_t *c = &sc->camera;
    fx_mat4_t view, proj;
    q2_30_t sn, cs;
    int32_t big = sc->height > sc->width ? sc->height : sc->width;

    if (!world_ok(c->eye) || !world_ok(c->target))
        return FX_RANGE_WORLD;
    if (fx_mat4_look_at(&view, c->eye, c->target, c->up) < 0)
        return FX_RANGE_VIEW;
    fx_sincos_half_deg(c->fov_deg, &sn, &cs);
    if (sn <= 0 || fx_smul64(cs, big) >= 32767 * fx_smul64(sn, sc->width))
        return FX_RANGE_PROJ;
    if (fx_mat4_perspective(&proj, c->fov_deg, sc->width, sc->height, c->near_z, c->far_z) < 0)
        return FX_RANGE_PROJ;
    /* The translation column of M = P V, sum_k P_ik V_k3, must not
     * saturate either: it is cot(fov/2) (times the aspect) times the eye's
     * distance from the origin along the view axes. Products < 2^62 are
     * summed as >> 2 (4 terms < 2^62) and compared in Q30. */
    for (int i = 0; i < 4; i++) {
        int64_t t = 0;
        for (int k = 0; k < 4; k++)
            t += fx_asr64(fx_smul64(proj.m[i][k], view.m[k][3]), 2);
        if (t >= ((int64_t)FX_CLIP_MAX << 30) || t <= -((int64_t)FX_CLIP_MAX << 30))
            return FX_RANGE_ZOOM;
    }
    fx_mat4_mul(vp, &proj, &view);
    if (view_out)
        *view_out = view;
    return FX_RANGE_OK;
}

/*
 * Object ranges, on the world box of the object: the mesh's bounding box
 * [c - h, c + h] (c = floor((lo + hi) / 2), h = ceil((hi - lo) / 2), both
 * < 2^31) goes through the model matrix M = T R S of the renderer
 * (fx_mat4_object, entries |M_jk| < 2^31): centre w_j = M_j . c + t_j,
 * half extent e_j = sum_k |M_jk| h_k. Each product < 2^62 is shifted to
 * Q16.16 before summing (3 terms < 2^47); 4 LSB cover those truncations
 * and the renderer's rounding of M p. World: |w_j| + e_j <= FX_WORLD_MAX.
 * Clip: for the rows x, y, w of the view-projection V (entries < 2^31;
 * |w_j|, e_j <= 2^29 once the world check passed), |V_i . (w, 1)| +
 * sum_j |V_ij| e_j bounds that clip coordinate over the object (products
 * < 2^60, sums < 2^63, in Q32) and must stay below FX_CLIP_MAX: clip
 * coordinates are Q16.16 and saturate at 2^15; FX_CLIP_MAX leaves 768
 * units for the rounding of V.
 */
_Static_assert(FX_CLIP_MAX < 32768 - 512, "FX_CLIP_MAX must leave room below 2^15");

/* The world box of an object: centre wc and half extents e (Q16.16 raw),
 * from its mesh's box through the model matrix, rounded outward (+4). */
/* The smallest and largest coordinates of a mesh's positions (nverts >= 1),
 * in six locals (as arrays they went through memory on every vertex). */
static void mesh_box(const fx_mesh_t *m, fx_vec3_t *lo, fx_vec3_t *hi)
{
    int32_t lx = INT32_MAX, ly = INT32_MAX, lz = INT32_MAX, hx = INT32_MIN, hy = INT32_MIN, hz = INT32_MIN;
    for (uint32_t i = 0; i < m->nverts; i++) {
        const fx_vec3_t p = m->pos[i];
        lx = p.x < lx ? p.x : lx;
        hx = p.x > hx ? p.x : hx;
        ly = p.y < ly ? p.y : ly;
        hy = p.y > hy ? p.y : hy;
        lz = p.z < lz ? p.z : lz;
        hz = p.z > hz ? p.z : hz;
    }
    *lo = (fx_vec3_t){lx, ly, lz};
    *hi = (fx_vec3_t){hx, hy, hz};
}

static void object_box(const fx_scene_t *sc, const fx_object_t *o, int64_t wc[3], int64_t e[3])
{
    const fx_mesh_t *m = &sc->meshes[o->mesh];
    fx_vec3_t blo, bhi;
    int64_t c[3], h[3];
    fx_mat4_t model;

    if (m->checked == 1) { /* fx_mesh_check's box (mesh_ok refuses other marks) */
        blo = m->box_lo;
        bhi = m->box_hi;
    } else {
        mesh_box(m, &blo, &bhi);
    }
    const int32_t lo[3] = {blo.x, blo.y, blo.z}, hi[3] = {bhi.x, bhi.y, bhi.z};
    for (int k = 0; k < 3; k++) {
        c[k] = fx_asr64((int64_t)lo[k] + hi[k], 1);
        h[k] = ((int64_t)hi[k] - lo[k] + 1) / 2;
    }
    fx_mat4_object(&model, o->scale, o->rotate_deg, o->translate);
    /* c fits int32 and h uint32 (h <= 2^31): 32 x 32-bit products */
    for (int j = 0; j < 3; j++) {
        wc[j] = model.m[j][3];
        e[j] = 4;
        for (int k = 0; k < 3; k++) {
            const int32_t mk = model.m[j][k];
            const uint32_t amk = mk < 0 ? 0u - (uint32_t)mk : (uint32_t)mk;
            wc[j] += fx_asr64(fx_smul64(mk, (int32_t)c[k]), 16);
            e[j] += (int64_t)((fx_umul64(amk, (uint32_t)h[k]) + 0xFFFF) >> 16);
        }
    }
}

static int object_range(const fx_scene_t *sc, const fx_object_t *o, const fx_mat4_t *vp)
{
    int64_t wc[3], e[3];

    object_box(sc, o, wc, e);
    for (int j = 0; j < 3; j++)
        if (wc[j] + e[j] > WORLD_RAW || wc[j] - e[j] < -WORLD_RAW)
            return FX_RANGE_WORLD;
    for (int i = 0; i < 4; i++) {
        int64_t cc = (int64_t)vp->m[i][3] * 65536, spread = 0;
        if (i == 2)
            continue;   /* z: the renderer keeps only x, y and w */
        /* |wc_j| + e_j <= 2^29 here: 32 x 32-bit products */
        for (int j = 0; j < 3; j++) {
            int32_t v = vp->m[i][j];
            cc += fx_smul64(v, (int32_t)wc[j]);
            spread += (int64_t)fx_umul64(v < 0 ? 0u - (uint32_t)v : (uint32_t)v, (uint32_t)e[j]);
        }
        if ((cc < 0 ? -cc : cc) + spread >= ((int64_t)FX_CLIP_MAX << 32))
            return FX_RANGE_CLIP;
    }
    return FX_RANGE_OK;
}

/* A ball about the object's translation that holds every vertex as the
 * renderer transforms it (Q16.16 raw; -1 when none is worth it):
 *   exact:   |R S p| <= s_max |p|, the mesh's radius about its origin
 *            (in Q8, rounded up: coordinates in Q8 below 2^24, squared
 *            lengths below 2^50) times the largest |scale|;
 *   entries: fx_mat4_object rounds R_ij s_j from a rotation within 7 units
 *            of Q2.30, so each is within 1/2 + 7 |s_j| 2^-30 raw units of
 *            the exact one: a world coordinate moves by at most that times
 *            (|x| + |y| + |z|) / 2^16, plus fx_mat4_apply's rounding (1/2);
 *            the vector by sqrt(3) times it, taken as 2.
 * A saturated entry (|R_ij s_j| >= 2^15 units) gives -1. */
int64_t fx_scene_object_radius(const fx_scene_t *scene, int index)
{
    FX_ASSERT(scene != NULL && index >= 0 && index < scene->nobjects);
    const fx_object_t *o = &scene->objects[index];
    const fx_mesh_t *m = &scene->meshes[o->mesh];
    const int64_t sc[3] = { o->scale.x, o->scale.y, o->scale.z };
    int64_t r2 = 0, l1 = 0, s = 0;
    fx_mat4_t model;

    fx_mat4_object(&model, o->scale, o->rotate_deg, o->translate);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (model.m[i][j] == INT32_MAX || model.m[i][j] == INT32_MIN)
                return -1;
    for (uint32_t i = 0; i < m->nverts; i++) {
        const int64_t p[3] = { m->pos[i].x, m->pos[i].y, m->pos[i].z };
        int64_t d2 = 0, a1 = 0;
        for (int k = 0; k < 3; k++) {
            int64_t a = p[k] < 0 ? -p[k] : p[k];
            int64_t d = a / 256 + 1;
            d2 += d * d;
            a1 += a;
        }
        r2 = d2 > r2 ? d2 : r2;
        l1 = a1 > l1 ? a1 : l1; /* < 3 2^31 */
    }
    for (int k = 0; k < 3; k++) {
        int64_t a = sc[k] < 0 ? -sc[k] : sc[k];
        s = a > s ? a : s;
    }
    /* entry error bound in 2^-8 raw units: 128 + 7 s 2^-22 (< 2^13) */
    const int64_t ent = 128 + ((7 * s) >> 22) + 1;
    /* r (Q8, < 2^26) 2^8 s (Q16, < 2^31) / 2^16; 2 (ent l1 / 2^24 + 1/2) */
    return ((int64_t)(fx_isqrt64((uint64_t)r2) + 1) * s + 255) / 256 + 2 * ((ent * l1 >> 24) + 2);
}

int fx_scene_camera_range(const fx_scene_t *scene)
{
    fx_mat4_t vp;
    FX_ASSERT(scene != NULL);
    return camera_range(scene, &vp, NULL);
}

int fx_scene_object_range(const fx_scene_t *scene, int index)
{
    fx_mat4_t vp;
    int rc;
    FX_ASSERT(scene != NULL && index >= 0 && index < scene->nobjects);
    rc = camera_range(scene, &vp, NULL);
    return rc != FX_RANGE_OK ? rc : object_range(scene, &scene->objects[index], &vp);
}

int fx_scene_validate(const fx_scene_t *s)
{
    fx_mat4_t view, vp;
    return fx_scene_validate_views(s, &view, &vp);
}

int fx_scene_validate_views(const fx_scene_t *s, fx_mat4_t *view, fx_mat4_t *viewproj)
{
    fx_mat4_t vp;
    const fx_camera_t *c;

    if (!s)
        return -EINVAL;
    if (s->width < 1 || s->width > FX_SCENE_MAX_SIZE || s->height < 1 ||
        s->height > FX_SCENE_MAX_SIZE)
        return -EINVAL;
    if (!rgb_ok(&s->background) || !rgb_ok(&s->ambient))
        return -EINVAL;

    c = &s->camera;
    if (c->fov_deg <= 0 || c->fov_deg >= Q16_INT(180))
        return -EINVAL;
    if (c->near_z <= 0 || c->far_z <= c->near_z || !depth_range_ok(c))
        return -EINVAL;
    if (view_degenerate(c))
        return -EINVAL;
    if (!view || !viewproj || camera_range(s, &vp, view) != FX_RANGE_OK)
        return -EINVAL;

    if ((int)s->specular_model != (int)FX_SPECULAR_BLINN &&
        (int)s->specular_model != (int)FX_SPECULAR_PHONG)
        return -EINVAL;

    switch (s->shadow_mode) {
    case FX_SHADOWS_NONE:
        break;
    case FX_SHADOWS_BUFFER:
        if (s->shadow_size < 8 || s->shadow_size > 512 || s->shadow_bias_set > 1)
            return -EINVAL;
        break;
    case FX_SHADOWS_PLANE:
        if (s->shadow_plane[0] == 0 && s->shadow_plane[1] == 0 && s->shadow_plane[2] == 0)
            return -EINVAL;
        break;
    default:
        return -EINVAL;
    }

    if (s->nlights < 0 || s->nlights > FX_MAX_LIGHTS)
        return -EINVAL;
    for (int i = 0; i < s->nlights; i++)
        if (!light_ok(&s->lights[i]))
            return -EINVAL;

    if (s->nmaterials < 0 || s->nmeshes < 0 || s->nobjects < 0)
        return -EINVAL;
    if ((s->nmaterials && !s->materials) || (s->nmeshes && !s->meshes) ||
        (s->nobjects && !s->objects))
        return -EINVAL;
    for (int i = 0; i < s->nmaterials; i++)
        if (!material_ok(&s->materials[i]))
            return -EINVAL;
    for (int i = 0; i < s->nmeshes; i++)
        if (!mesh_ok(&s->meshes[i]))
            return -EINVAL;
    for (int i = 0; i < s->nobjects; i++)
        if (!object_ok(&s->objects[i], s) || object_range(s, &s->objects[i], &vp) != FX_RANGE_OK)
            return -EINVAL;
    *viewproj = vp;
    return 0;
}

int fx_mesh_check(fx_mesh_t *m)
{
    FX_ASSERT(m != NULL);
    m->checked = 0;
    if (!mesh_ok(m))
        return -EINVAL;
    mesh_box(m, &m->box_lo, &m->box_hi);
    m->checked = 1;
    return 0;
}

/* Coordinates are shifted right until |c| < 2^19, so that differences are
 * < 2^20, the face normal's components < 2^41 and each dot product
 * < 3 * 2^61 (int64). */
int fx_mesh_convex(const fx_mesh_t *m)
{
    int64_t big = 0;
    unsigned sh = 0;
    int32_t lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
    int64_t tol;

    if (!m || !m->pos || !m->tris || m->ntris == 0)
        return 0;
    if ((uint64_t)m->ntris * m->nverts > FX_CONVEX_MAX_TESTS)
        return 0; /* too big to test: unknown */
    for (uint32_t i = 0; i < m->nverts; i++) {
        const int32_t c[3] = {m->pos[i].x, m->pos[i].y, m->pos[i].z};
        for (int k = 0; k < 3; k++) {
            int64_t a = c[k] < 0 ? -(int64_t)c[k] : c[k];
            big = a > big ? a : big;
            lo[k] = c[k] < lo[k] ? c[k] : lo[k];
            hi[k] = c[k] > hi[k] ? c[k] : hi[k];
        }
    }
    while ((big >> sh) >= ((int64_t)1 << 19))
        sh++;
    {
        int64_t ext = 0;
        for (int k = 0; k < 3; k++)
            ext = (int64_t)hi[k] - lo[k] > ext ? (int64_t)hi[k] - lo[k] : ext;
        tol = (ext >> sh >> 12) + 1; /* < 2^9 */
    }
    for (uint32_t t = 0; t < m->ntris; t++) {
        const fx_vec3_t *p0 = &m->pos[m->tris[3 * t]], *p1 = &m->pos[m->tris[3 * t + 1]],
                        *p2 = &m->pos[m->tris[3 * t + 2]];
        int64_t a[3] = {fx_asr32(p0->x, sh), fx_asr32(p0->y, sh), fx_asr32(p0->z, sh)};
        int64_t u[3] = {fx_asr32(p1->x, sh) - a[0], fx_asr32(p1->y, sh) - a[1], fx_asr32(p1->z, sh) - a[2]};
        int64_t v[3] = {fx_asr32(p2->x, sh) - a[0], fx_asr32(p2->y, sh) - a[1], fx_asr32(p2->z, sh) - a[2]};
        int64_t n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        int64_t nl1 = (n[0] < 0 ? -n[0] : n[0]) + (n[1] < 0 ? -n[1] : n[1]) + (n[2] < 0 ? -n[2] : n[2]);
        if (nl1 == 0)
            continue;
        for (uint32_t i = 0; i < m->nverts; i++) {
            int64_t d = (fx_asr32(m->pos[i].x, sh) - a[0]) * n[0] +
                        (fx_asr32(m->pos[i].y, sh) - a[1]) * n[1] +
                        (fx_asr32(m->pos[i].z, sh) - a[2]) * n[2];
            if (d > nl1 * tol) /* nl1 < 2^43, tol < 2^9 */
                return 0;
        }
    }
    return 1;
}
