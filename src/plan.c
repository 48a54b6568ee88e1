/*
 * fixel frame plan: camera matrices, lights prepared for shading, and which
 * shading paths the frame uses (the others are never touched).
 */
#include <errno.h>
#include <string.h>

#include "fixel/plan.h"

unsigned fx_plan_object_lights(const fx_plan_t *plan, const fx_scene_t *scene, int i)
{
    const fx_object_t *o = &scene->objects[i];
    const int64_t origin[3] = { o->translate.x, o->translate.y, o->translate.z };

    if (!FX_ENABLE_SPOT || !plan->light_skip) /* only spot lights are skipped */
        return FX_SHADE_ALL_LIGHTS;
    /* the ball about the object's origin that holds its mesh (one pass
     * over the vertices; meshes are modelled about their origin), taken
     * only when some cone misses the origin itself; an origin beyond the
     * world or a radius of -1 or 2^30 and more keeps every light
     * (fx_shade_lights_reaching) */
    if (fx_shade_lights_reaching(&plan->shade, origin, 0) == FX_SHADE_ALL_LIGHTS)
        return FX_SHADE_ALL_LIGHTS;
    return fx_shade_lights_reaching(&plan->shade, origin, fx_scene_object_radius(scene, i));
}

int fx_plan_init(fx_plan_t *plan, const fx_scene_t *scene, const fx_render_opts_t *opts)
{
    fx_mat4_t view, viewproj;

    if (!plan || !scene || !opts)
        return -EINVAL;
    if (opts->shade_span < 0 || opts->shade_span > 1)
        return -EINVAL;
    if (opts->shading_override < -1 || opts->shading_override > FX_SHADE_PHONG)
        return -EINVAL;
    if (opts->light_skip < 0 || opts->light_skip > 1)
        return -EINVAL;
    if (fx_scene_validate_views(scene, &view, &viewproj) < 0)
        return -EINVAL;

    memset(plan, 0, sizeof *plan);
    plan->width = scene->width;
    plan->height = scene->height;
    plan->near_z = scene->camera.near_z;
    plan->far_z = scene->camera.far_z;
    plan->shading_override = opts->shading_override;

    plan->view = view; /* the validation's own (fx_mat4_look_at, fx_mat4_perspective) */
    plan->viewproj = viewproj;
    fx_shade_frame_init(&plan->shade, scene);
    for (int li = 0; li < plan->shade.nlights && opts->light_skip; li++)
        if (plan->shade.lights[li].type == FX_LIGHT_SPOT)
            plan->light_skip = 1;
    if (!opts->shade_span)
        plan->shade.span_lights = 0; /* the general evaluator at every pixel */

    for (int i = 0; i < scene->nobjects; i++) {
        const fx_object_t *obj = &scene->objects[i];
        const fx_mesh_t *mesh = &scene->meshes[obj->mesh];
        plan->uses[fx_plan_shading(plan, obj)] = 1;
        plan->total_verts += mesh->nverts;
        plan->total_tris += mesh->ntris;
    }
    if (scene->shadow_mode == FX_SHADOWS_BUFFER) {
        int casters = 0, n = 0;
        for (int i = 0; i < scene->nobjects; i++)
            casters |= scene->objects[i].cast;
        for (int li = 0; li < scene->nlights; li++)
            n += scene->lights[li].shadow != 0;
        if (casters && n) {
#if !FX_ENABLE_SHADOWS
            return -ENOTSUP;
#else
            if (n > FX_MAX_SHADOW_LIGHTS)
                return -ENOTSUP;
            for (int li = 0; li < scene->nlights; li++)
                if (scene->lights[li].shadow) {
                    plan->shadow_light[plan->nshadow++] = (uint8_t)li;
                    plan->shadow_split |= 1u << li;
                }
            plan->shadow_size = scene->shadow_size;
#endif
        }
    } else if (scene->shadow_mode == FX_SHADOWS_PLANE) {
        /* ground-plane projection: the first shadow light, when some object casts */
        int casters = 0;
        for (int i = 0; i < scene->nobjects; i++)
            casters |= scene->objects[i].cast;
        for (int li = 0; li < scene->nlights && casters && !plan->nshadow; li++)
            if (scene->lights[li].shadow) {
#if !FX_ENABLE_SHADOWS
                return -ENOTSUP;
#else
                plan->shadow_light[plan->nshadow++] = (uint8_t)li;
                plan->shadow_split = 1u << li;
                plan->shadow_plane = 1;
#endif
            }
    }
    plan->bg_rgb[0] = fx_channel8(scene->background.r);
    plan->bg_rgb[1] = fx_channel8(scene->background.g);
    plan->bg_rgb[2] = fx_channel8(scene->background.b);
    for (int li = 0; li < scene->nlights; li++)
        if (scene->lights[li].type == FX_LIGHT_SPOT && !FX_ENABLE_SPOT)
            return -ENOTSUP; /* compiled out */
    if (scene->shadow_mode == FX_SHADOWS_PLANE && !FX_ENABLE_PLANE_SHADOWS)
        return -ENOTSUP;
#if !FX_ENABLE_FLAT
    if (plan->uses[FX_SHADE_FLAT])
        return -EINVAL; /* compiled out */
#endif
#if !FX_ENABLE_GOURAUD
    if (plan->uses[FX_SHADE_GOURAUD])
        return -EINVAL;
#endif
#if !FX_ENABLE_PHONG
    if (plan->uses[FX_SHADE_PHONG])
        return -EINVAL;
#endif
    return 0;
}
