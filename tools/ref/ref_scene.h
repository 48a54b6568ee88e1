/*
 * fixel-ref: double-precision reader of SCENE-FORMAT.md version 1 scenes and
 * of Wavefront OBJ meshes.
 *
 * This reader is the yardstick's own: it shares no code with src/ so that a
 * misreading of the format in one does not hide in both.
 *
 * CONVENTIONS (where SCENE-FORMAT.md leaves a choice, this reader decides so)
 *   Tokens are separated by spaces, tabs and carriage returns (CRLF files
 *   read like LF files); `#` starts a comment anywhere on a line; a NUL byte
 *   in a line is an error.
 *   Numbers: [+-] digits [. digits] | [+-] . digits, then an optional
 *   exponent e[+-]digits; "inf", "nan", hex and values that overflow a
 *   double are errors. Integer fields (fixel version, size, buffer N) take
 *   [+-]digits only.
 *   size, background, camera, ambient, shadows and specular may appear once;
 *   a second one is an error. Material and mesh names are unique; an object
 *   may only name a mesh and a material defined above it.
 *   Vectors that must have a direction (camera eye->target, up, light dir,
 *   plane normal) must not be zero; up must not be parallel to the view.
 *   A scale factor of 0 is an error (M would have no inverse transpose).
 *   Mesh paths are relative to the scene file's directory unless absolute.
 *   OBJ: v takes the first three numbers (w or colours after them are
 *   ignored); vn takes three; f takes three or more references v, v/vt,
 *   v//vn or v/vt/vn (vt is checked for syntax only); index 0 or one beyond
 *   the vertices read so far is an error; every other statement is ignored.
 *   Smooth normals (corners without vn) are computed in object space: the
 *   normalised sum over all triangles using the position of their cross
 *   products (twice the area times the unit normal); where that sum is
 *   zero the corner takes its own triangle's normal, or (0,0,0) when the
 *   triangle is degenerate too (then only ambient light reaches it).
 *
 * Errors: every call that can fail returns 0 or -1 and leaves
 * "FILE:LINE: message" (or "FILE: message" when no line applies) in err.
 */
#ifndef FIXEL_REF_SCENE_H
#define FIXEL_REF_SCENE_H

#include <stddef.h>

#define REF_MAX_LIGHTS 8
#define REF_MAX_SIZE 2048

typedef struct ref_error {
    char message[768];
} ref_error_t;

typedef enum ref_shading {
    REF_SHADE_FLAT = 0,
    REF_SHADE_GOURAUD = 1,
    REF_SHADE_PHONG = 2
} ref_shading_t;

typedef enum ref_light_kind {
    REF_LIGHT_DIRECTIONAL = 0,
    REF_LIGHT_POINT = 1,
    REF_LIGHT_SPOT = 2
} ref_light_kind_t;

typedef enum ref_shadow_mode {
    REF_SHADOWS_NONE = 0,
    REF_SHADOWS_BUFFER = 1,
    REF_SHADOWS_PLANE = 2
} ref_shadow_mode_t;

typedef enum ref_specular_model {
    REF_SPECULAR_BLINN = 0,
    REF_SPECULAR_PHONG = 1
} ref_specular_model_t;

typedef struct ref_light {
    ref_light_kind_t kind;
    double pos[3];          /* point, spot */
    double dir[3];          /* directional, spot: normalised on reading */
    double cutoff_deg;      /* spot: (0, 90] */
    double exponent;        /* spot: >= 0 */
    double diffuse[3];
    double specular[3];
    double atten[3];        /* KC KL KQ: point, spot; default 1 0 0 */
    int shadow;             /* flagged `shadow` */
} ref_light_t;

typedef struct ref_material {
    char *name;
    double ambient[3], diffuse[3], specular[3];
    double shininess;       /* 1..1024 */
} ref_material_t;

/* A triangulated OBJ mesh in object space. Triangle t has corners
 * pos[tri_v[t][k]] with normal nrm[tri_n[t][k]], k = 0..2, in the file's
 * order (counter-clockwise = front). nrm holds the file's vn entries
 * (not normalised) followed by the computed smooth normals. */
typedef struct ref_mesh {
    char *name;
    char *path;             /* as opened */
    double (*pos)[3];
    size_t npos;
    double (*nrm)[3];
    size_t nnrm;
    size_t (*tri_v)[3];
    size_t (*tri_n)[3];
    size_t ntri;
} ref_mesh_t;

typedef struct ref_object {
    size_t mesh;            /* index into scene meshes */
    size_t material;        /* index into scene materials */
    ref_shading_t shading;
    double scale[3];
    double rotate[3];       /* degrees about world X, Y, Z */
    double translate[3];
    int cull_back;          /* 1: cull back, 0: cull none */
    int cast;               /* cast on */
} ref_object_t;

typedef struct ref_camera {
    double eye[3], target[3], up[3];
    double fov_deg;         /* vertical, (0, 180) */
    double znear, zfar;     /* 0 < znear < zfar */
} ref_camera_t;

typedef struct ref_scene {
    int width, height;
    double background[3];
    ref_camera_t camera;
    double ambient[3];
    ref_light_t lights[REF_MAX_LIGHTS];
    int nlights;
    ref_material_t *materials;
    size_t nmaterials;
    ref_mesh_t *meshes;
    size_t nmeshes;
    ref_object_t *objects;
    size_t nobjects;
    ref_shadow_mode_t shadow_mode;
    int shadow_n;           /* buffer N: 8..512 (the reference ignores it) */
    double shadow_bias;     /* buffer bias (the reference ignores it) */
    double plane[4];        /* plane A B C D */
    ref_specular_model_t specular;
} ref_scene_t;

/* Read a scene file and the meshes it names. On failure the scene is left
 * empty (nothing to free) and err holds the message. */
int ref_scene_load(const char *path, ref_scene_t *scene, ref_error_t *err);
void ref_scene_free(ref_scene_t *scene);

/* Read one OBJ file into mesh (name and path left NULL). */
int ref_obj_load(const char *path, ref_mesh_t *mesh, ref_error_t *err);
void ref_mesh_free(ref_mesh_t *mesh);

#endif /* FIXEL_REF_SCENE_H */
