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

static int name_ok(const char *name)
{
    return memchr(name, '\0', FX_NAME_MAX) != NULL;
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
        return atten_ok(l);
    case FX_LIGHT_SPOT:
        return !vec_is_zero(l->dir) && atten_ok(l) && l->cutoff_deg > 0 &&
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
    len2 = (int64_t)n.x * n.x + (int64_t)n.y * n.y + (int64_t)n.z * n.z;
    return len2 >= ((int64_t)1 << 32) - ((int64_t)1 << 26) &&
           len2 <= ((int64_t)1 << 32) + ((int64_t)1 << 26);
}

static int mesh_ok(const fx_mesh_t *m)
{
    if (!name_ok(m->name) || m->nverts < 1 || m->nverts > 65535 || m->ntris < 1)
        return 0;
    if (!m->pos || !m->normal || !m->tris)
        return 0;
    for (uint32_t i = 0; i < m->nverts; i++)
        if (!normal_ok(m->normal[i]))
            return 0;
    for (uint32_t i = 0; i < m->ntris; i++)
        for (uint32_t k = 0; k < 3; k++)
            if (m->tris[3 * (size_t)i + k] >= m->nverts)
                return 0;
    return 1;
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

int fx_scene_validate(const fx_scene_t *s)
{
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
    if (c->near_z <= 0 || c->far_z <= c->near_z)
        return -EINVAL;
    if (view_degenerate(c))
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
        if (!object_ok(&s->objects[i], s))
            return -EINVAL;
    return 0;
}
