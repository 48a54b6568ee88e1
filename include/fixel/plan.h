/*
 * fixel frame plan: what this scene needs, decided once per frame before
 * any geometry runs. Everything later reads the plan instead of re-deciding
 * per triangle or per pixel.
 */
#ifndef FIXEL_PLAN_H
#define FIXEL_PLAN_H

#include "fixel/render.h"
#include "fixel/shade.h"

/* Guard band: triangles are clipped in clip space only against
 * |x|, |y| <= FX_GUARD * w (and near/far); inside it they are rasterized
 * directly. Screen coordinates then stay within
 * [-(FX_GUARD-1)/2 * W, (FX_GUARD+1)/2 * W] (likewise H):
 * |X| <= 2.5 * 2048 * 2^8 < 2^21 sub-pixel units, so edge coefficients are
 * < 2^22 and edge functions and doubled areas < 2^44 (int64). */
#define FX_GUARD 4
/* That budget as code: |X| < 2^21, so edge coefficients (differences) are
 * < 2^22 and their products < 2^44, far inside int64. */
_Static_assert(((int64_t)(FX_GUARD + 1) * FX_SCENE_MAX_SIZE / 2 << FX_SUBPIXEL_BITS) < ((int64_t)1 << 21),
               "guard band screen coordinates must stay below 2^21 sub-pixel units");

typedef struct fx_plan {
    int width, height;
    fx_mat4_t view;             /* world -> view */
    fx_mat4_t viewproj;         /* world -> clip */
    q16_16_t near_z, far_z;
    fx_shade_frame_t shade;     /* lights and eye, prepared for shading */
    int shading_override;       /* -1 or an fx_shading_t */
    uint8_t uses[3];            /* uses[fx_shading_t]: some object is drawn that way */
    uint32_t total_verts;       /* sum of the objects' mesh vertices */
    uint32_t total_tris;        /* sum of the objects' mesh triangles */
    uint8_t bg_rgb[3];          /* background as 8-bit channels */
    /* Shadow buffers: lights flagged `shadow` under `shadows buffer N`, when
     * some object casts; `shadows plane`: the first of them. 0 when the
     * scene needs no shadow pass. */
    int nshadow;
    int shadow_size;                        /* N */
    unsigned shadow_split;                  /* bit per light index of the shadow lights */
    uint8_t shadow_light[FX_MAX_LIGHTS];    /* their indices, in order */
    uint8_t shadow_plane;                   /* 1: `shadows plane`, nshadow = 1, no maps */
    /* Per object, the lights that can reach it (fx_plan_object_lights) are
     * worked out when light_skip is set: some spot light could miss an
     * object (opts->light_skip and a spot light fx_shade_lights_reaching
     * may leave out). */
    uint8_t light_skip;
} fx_plan_t;

/* Prepare the plan. Returns 0 or -EINVAL (bad scene or options). */
int fx_plan_init(fx_plan_t *plan, const fx_scene_t *scene, const fx_render_opts_t *opts);

/* The lights object i is lit by (mask for fx_shade_point_in): those that
 * can reach its world box, every light without plan->light_skip. */
unsigned fx_plan_object_lights(const fx_plan_t *plan, const fx_scene_t *scene, int i);

/* The shading an object is drawn with, after the override. */
static inline fx_shading_t fx_plan_shading(const fx_plan_t *plan, const fx_object_t *obj)
{
    return plan->shading_override >= 0 ? (fx_shading_t)plan->shading_override : obj->shading;
}

#endif /* FIXEL_PLAN_H */
