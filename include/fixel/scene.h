/*
 * fixel scene: the fixed-point form of a SCENE-FORMAT.md version 1 scene.
 *
 * The scene is plain data: a caller may fill it by hand, have the text
 * parser (fixel/parse.h) fill it, or compile it into flash (const data).
 * The renderer only reads it.
 *
 * CONVENTIONS
 *   Positions, directions, sizes, angles (degrees): Q16.16.
 *   Colours, intensities, reflectances: Q16.16 in [0, Q16_ONE].
 *   Mesh normals: Q16.16 unit vectors.
 *   Triangles: three vertex indices, counter-clockwise = front facing.
 */
#ifndef FIXEL_SCENE_H
#define FIXEL_SCENE_H

#include <stddef.h>
#include <stdint.h>
#include "fixel/vecmat.h"

#define FX_SCENE_MAX_SIZE 2048      /* width and height: 1..2048 */

/*
 * RANGES beyond those of SCENE-FORMAT.md, enforced by fx_scene_validate
 * (so fx_render returns -EINVAL) and by the parser (FILE:LINE messages);
 * derivations in src/scene.c, measurements in the README ("Ranges").
 *   World: eye, target, light positions and every transformed vertex
 *     within +-FX_WORLD_MAX in each coordinate, so that any difference of
 *     two world points is shorter than 2 sqrt(3) FX_WORLD_MAX = 28378 < 2^15
 *     and every view-space coordinate fits Q16.16.
 *   Projection: cot(fov / 2) * max(1, height / width) < 2^15 (the
 *     projection matrix entries fit Q16.16; e.g. fov >= 0.0035 degrees at
 *     aspect 1), and the camera has a view basis (up not within 2^-16 of
 *     the view direction); the view-projection's translation, cot(fov/2)
 *     (times max(1, H/W)) times the eye's distance from the origin along
 *     the view axes, below FX_CLIP_MAX (e.g. |eye| < 18475 / cot(fov/2)).
 *   Clip space: every object's vertices, wherever the transform puts them
 *     within the bound used for the world check, have clip coordinates
 *     x, y, w below FX_CLIP_MAX in magnitude (Q16.16 without saturation;
 *     the clipper works in 64 bits after that).
 */
#define FX_WORLD_MAX 8192
#define FX_CLIP_MAX 32000

enum fx_range {
    FX_RANGE_OK = 0,
    FX_RANGE_WORLD = 1,     /* a position could lie beyond +-FX_WORLD_MAX */
    FX_RANGE_VIEW = 2,      /* the camera has no view basis */
    FX_RANGE_PROJ = 3,      /* the projection matrix would saturate */
    FX_RANGE_CLIP = 4,      /* an object's clip coordinates could reach FX_CLIP_MAX */
    FX_RANGE_ZOOM = 5       /* cot(fov/2) x the eye's distance from the origin too large */
};
#define FX_NAME_MAX 32              /* material and mesh names, with the NUL */

typedef struct fx_rgb { q16_16_t r, g, b; } fx_rgb_t;

typedef enum fx_shading {
    FX_SHADE_FLAT = 0,
    FX_SHADE_GOURAUD = 1,
    FX_SHADE_PHONG = 2
} fx_shading_t;

typedef enum fx_light_type {
    FX_LIGHT_DIRECTIONAL = 0,
    FX_LIGHT_POINT = 1,
    FX_LIGHT_SPOT = 2
} fx_light_type_t;

typedef enum fx_specular_model {
    FX_SPECULAR_BLINN = 0,
    FX_SPECULAR_PHONG = 1
} fx_specular_model_t;

typedef enum fx_shadow_mode {
    FX_SHADOWS_NONE = 0,
    FX_SHADOWS_BUFFER = 1,
    FX_SHADOWS_PLANE = 2
} fx_shadow_mode_t;

typedef struct fx_light {
    fx_light_type_t type;
    fx_vec3_t pos;          /* point, spot */
    fx_vec3_t dir;          /* directional, spot: as written (not normalised) */
    fx_rgb_t diffuse;
    fx_rgb_t specular;
    q16_16_t kc, kl, kq;    /* attenuation, point and spot; default 1 0 0 */
    q16_16_t cutoff_deg;    /* spot: (0, 90] */
    q16_16_t exponent;      /* spot: >= 0 */
    uint8_t shadow;         /* 1 when flagged `shadow` */
} fx_light_t;

typedef struct fx_material {
    char name[FX_NAME_MAX];
    fx_rgb_t ambient, diffuse, specular;
    q16_16_t shininess;     /* 1..1024 */
} fx_material_t;

typedef struct fx_mesh {
    char name[FX_NAME_MAX];
    uint32_t nverts;        /* <= 65535 */
    uint32_t ntris;
    const fx_vec3_t *pos;   /* nverts, object space */
    const fx_vec3_t *normal;/* nverts, unit */
    const uint16_t *tris;   /* 3 * ntris vertex indices */
    uint8_t convex;         /* 1: fx_mesh_convex holds (the parser sets it); 0: unknown.
                             * The renderer then skips the depth test in bands
                             * only this mesh's front faces reach (fixel/bin.h). */
    uint8_t checked;        /* 1: fx_mesh_check passed and box_lo, box_hi hold its
                             * box (the parser and fixel-scene2c's output set
                             * them); fx_scene_validate then trusts the normals,
                             * the indices and the box instead of reading every
                             * vertex each frame. 0: checked every frame (zero a
                             * mesh built by hand); other values are refused. */
    fx_vec3_t box_lo, box_hi; /* checked: the smallest and largest pos coordinates */
} fx_mesh_t;

typedef struct fx_object {
    uint16_t mesh;          /* index into scene meshes */
    uint16_t material;      /* index into scene materials */
    fx_shading_t shading;   /* default gouraud */
    fx_vec3_t scale;        /* default 1 1 1; non-zero */
    fx_vec3_t rotate_deg;   /* default 0 0 0 */
    fx_vec3_t translate;    /* default 0 0 0 */
    uint8_t cull_back;      /* 1 = `cull back` (default), 0 = `cull none` */
    uint8_t cast;           /* 1 = `cast on` (default) */
} fx_object_t;

typedef struct fx_camera {
    fx_vec3_t eye, target, up;
    q16_16_t fov_deg;       /* vertical, (0, 180) */
    q16_16_t near_z, far_z; /* 0 < near < far */
} fx_camera_t;

typedef struct fx_scene {
    int width, height;                  /* 1..2048 */
    fx_rgb_t background;                /* default 0 0 0 */
    fx_camera_t camera;
    fx_rgb_t ambient;                   /* I_a, default 0 0 0 */
    fx_specular_model_t specular_model; /* default blinn */

    int nlights;                        /* 0..FX_MAX_LIGHTS */
    fx_light_t lights[FX_MAX_LIGHTS];

    fx_shadow_mode_t shadow_mode;       /* default none */
    int shadow_size;                    /* buffer N, 8..512 (default 64) */
    q16_16_t shadow_bias;               /* buffer bias, world units */
    uint8_t shadow_bias_set;            /* 1 when the scene gave `bias` */
    q16_16_t shadow_plane[4];           /* plane A B C D */

    int nmaterials;
    const fx_material_t *materials;
    int nmeshes;
    const fx_mesh_t *meshes;
    int nobjects;
    const fx_object_t *objects;
} fx_scene_t;

/* Set every field to the SCENE-FORMAT.md default (size and camera unset:
 * width = height = 0). */
void fx_scene_defaults(fx_scene_t *scene);

/* Check a scene filled by hand or compiled in: every value in the range
 * SCENE-FORMAT.md allows, every index valid. Returns 0 or -EINVAL. */
int fx_scene_validate(const fx_scene_t *scene);

/* The same, and on success the camera's view matrix (fx_mat4_look_at) and
 * view-projection (fx_mat4_perspective times it), which the check computes
 * anyway: what fx_plan_init takes. */
int fx_scene_validate_views(const fx_scene_t *scene, fx_mat4_t *view, fx_mat4_t *viewproj);

/* The range checks of fx_scene_validate, one at a time, for messages: the
 * camera (eye, target, view basis, projection) and object `index` (world
 * reach, clip coordinates; the camera must pass first). Return an
 * enum fx_range value, FX_RANGE_OK when in range. */
int fx_scene_camera_range(const fx_scene_t *scene);
int fx_scene_object_range(const fx_scene_t *scene, int index);

/* A radius (Q16.16 raw, rounded up) about the object's origin (its
 * translation) that every vertex of its mesh lies within as the renderer
 * transforms it: the mesh's radius about its own origin times its largest
 * |scale|, plus the model matrix's rounding; -1 when a matrix entry
 * saturates. */
int64_t fx_scene_object_radius(const fx_scene_t *scene, int index);
/* 1 when every vertex of the mesh lies behind or on (within 2^-12 of the
 * mesh's extent) the plane of every non-degenerate triangle, facing out
 * (counter-clockwise from outside): the triangles then lie on the
 * boundary of their convex hull, so under back-face culling no two of
 * them cover the same pixel, provided no two triangles overlap one another
 * on a common plane (a duplicated face). 0 otherwise, and for meshes with
 * triangles x vertices > FX_CONVEX_MAX_TESTS (not tested). O(triangles x
 * vertices): call it once per mesh (the parser does), not per frame. */
#define FX_CONVEX_MAX_TESTS (1u << 22)
int fx_mesh_convex(const fx_mesh_t *mesh);

/* Check a mesh once (what fx_scene_validate checks of it: its name, counts
 * and arrays, unit normals, indices below nverts) and record its box; on
 * success set checked and the box and return 0, else clear checked and
 * return -EINVAL. The contract: a mesh whose arrays, counts or pointers
 * change after the check must be checked again (or its checked cleared);
 * the renderer trusts a checked mesh's normals, indices and box, and
 * reads out of its arrays or overflows when they are wrong. */
int fx_mesh_check(fx_mesh_t *mesh);

#endif /* FIXEL_SCENE_H */
