/*
 * Tests of src/scene.c: the SCENE-FORMAT.md defaults and fx_scene_validate
 * on scenes built by hand (every range, every index).
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fixel/scene.h"
#include "harness.h"

static const fx_vec3_t tri_pos[3] = { { 0, 0, 0 }, { Q16_ONE, 0, 0 }, { 0, Q16_ONE, 0 } };
static const fx_vec3_t tri_nrm[3] = { { 0, 0, Q16_ONE }, { 0, 0, Q16_ONE }, { 0, 0, Q16_ONE } };
static const uint16_t tri_idx[3] = { 0, 1, 2 };

/* Integer vector in Q16.16 (the library's fx_vec3 lives in src/vecmat.c). */
static fx_vec3_t v3i(int32_t x, int32_t y, int32_t z)
{
    fx_vec3_t v = { x * Q16_ONE, y * Q16_ONE, z * Q16_ONE };
    return v;
}

static fx_material_t mats[1];
static fx_mesh_t meshes[1];
static fx_object_t objs[1];
static fx_vec3_t nrm[3];
static uint16_t idx[3];

/* A valid scene using every kind of light, then mutated by the tests. */
static void good_scene(fx_scene_t *s)
{
    fx_scene_defaults(s);
    s->width = 64;
    s->height = 48;
    s->camera.eye = v3i(0, 0, 5);
    s->camera.up = v3i(0, 1, 0);
    s->camera.fov_deg = Q16_INT(60);
    s->camera.near_z = Q16_ONE / 10;
    s->camera.far_z = Q16_INT(100);

    s->nlights = 3;
    memset(s->lights, 0, sizeof s->lights);
    s->lights[0].type = FX_LIGHT_DIRECTIONAL;
    s->lights[0].dir = v3i(0, -1, 0);
    s->lights[0].diffuse.r = Q16_ONE;
    s->lights[1].type = FX_LIGHT_POINT;
    s->lights[1].kc = Q16_ONE;
    s->lights[1].shadow = 1;
    s->lights[2].type = FX_LIGHT_SPOT;
    s->lights[2].dir = v3i(0, 0, -1);
    s->lights[2].kq = Q16_ONE;
    s->lights[2].cutoff_deg = Q16_INT(90);
    s->lights[2].exponent = 0;

    memset(mats, 0, sizeof mats);
    strcpy(mats[0].name, "m");
    mats[0].shininess = Q16_ONE;
    mats[0].specular.g = Q16_ONE;
    memcpy(nrm, tri_nrm, sizeof nrm);
    memcpy(idx, tri_idx, sizeof idx);
    memset(meshes, 0, sizeof meshes);
    strcpy(meshes[0].name, "tri");
    meshes[0].nverts = 3;
    meshes[0].ntris = 1;
    meshes[0].pos = tri_pos;
    meshes[0].normal = nrm;
    meshes[0].tris = idx;
    memset(objs, 0, sizeof objs);
    objs[0].shading = FX_SHADE_PHONG;
    objs[0].scale = v3i(1, -1, 2);
    objs[0].cull_back = 1;
    objs[0].cast = 1;
    s->nmaterials = 1;
    s->materials = mats;
    s->nmeshes = 1;
    s->meshes = meshes;
    s->nobjects = 1;
    s->objects = objs;
}

FX_TEST(scene_defaults)
{
    fx_scene_t s;
    memset(&s, 0x77, sizeof s);
    fx_scene_defaults(&s);
    CHECK_EQ(s.width, 0);
    CHECK_EQ(s.height, 0);
    CHECK_EQ(s.background.r, 0);
    CHECK_EQ(s.background.b, 0);
    CHECK_EQ(s.ambient.g, 0);
    CHECK_EQ(s.specular_model, FX_SPECULAR_BLINN);
    CHECK_EQ(s.shadow_mode, FX_SHADOWS_NONE);
    CHECK_EQ(s.shadow_size, 64);
    CHECK_EQ(s.shadow_bias, 0);
    CHECK_EQ(s.shadow_bias_set, 0);
    CHECK_EQ(s.nlights, 0);
    CHECK_EQ(s.nmaterials, 0);
    CHECK_EQ(s.nmeshes, 0);
    CHECK_EQ(s.nobjects, 0);
    CHECK(s.materials == NULL && s.meshes == NULL && s.objects == NULL);
    /* size and camera unset: not valid until given */
    CHECK_EQ(fx_scene_validate(&s), -EINVAL);
    CHECK_EQ(fx_scene_validate(NULL), -EINVAL);
}

/* fx_scene_validate_views: the check's answer, and the camera's matrices
 * as fx_mat4_look_at and fx_mat4_perspective give them (fx_plan_init takes
 * them from here). */
FX_TEST(scene_validate_views_matrices)
{
    fx_scene_t s;
    fx_mat4_t view, vp, want_view, proj, want_vp;
    good_scene(&s);
    CHECK_EQ(fx_scene_validate_views(&s, &view, &vp), 0);
    CHECK_EQ(fx_mat4_look_at(&want_view, s.camera.eye, s.camera.target, s.camera.up), 0);
    CHECK_EQ(fx_mat4_perspective(&proj, s.camera.fov_deg, s.width, s.height, s.camera.near_z, s.camera.far_z), 0);
    fx_mat4_mul(&want_vp, &proj, &want_view);
    CHECK(memcmp(&view, &want_view, sizeof view) == 0);
    CHECK(memcmp(&vp, &want_vp, sizeof vp) == 0);
    CHECK_EQ(fx_scene_validate_views(&s, NULL, &vp), -EINVAL);
    CHECK_EQ(fx_scene_validate_views(&s, &view, NULL), -EINVAL);
    CHECK_EQ(fx_scene_validate_views(NULL, &view, &vp), -EINVAL);
    s.width = 0;
    CHECK_EQ(fx_scene_validate_views(&s, &view, &vp), -EINVAL);
}

FX_TEST(scene_validate_good)
{
    fx_scene_t s;
    good_scene(&s);
    CHECK_EQ(fx_scene_validate(&s), 0);
    /* boundary values that are allowed */
    s.width = s.height = 2048;
    s.background.r = Q16_ONE;
    s.camera.fov_deg = Q16_INT(180) - 1;
    s.shadow_mode = FX_SHADOWS_BUFFER;
    s.shadow_size = 8;
    mats[0].shininess = Q16_INT(1024);
    s.lights[2].cutoff_deg = 1;
    s.nlights = 0; /* lights are optional */
    CHECK_EQ(fx_scene_validate(&s), 0);
    s.nobjects = 0; /* an empty scene renders its background */
    s.objects = NULL;
    CHECK_EQ(fx_scene_validate(&s), 0);
}

enum { NMUT = 54 };

/* Apply mutation i (each makes the scene invalid). */
static void mutate(fx_scene_t *s, int i)
{
    switch (i) {
    case 0: s->width = 0; break;
    case 1: s->height = 2049; break;
    case 2: s->background.g = -1; break;
    case 3: s->ambient.b = Q16_ONE + 1; break;
    case 4: s->camera.fov_deg = 0; break;
    case 5: s->camera.fov_deg = Q16_INT(180); break;
    case 6: s->camera.near_z = 0; break;
    case 7: s->camera.far_z = s->camera.near_z; break;
    case 8: s->camera.target = s->camera.eye; break;
    case 9: s->camera.up = v3i(0, 0, -3); break; /* parallel to the view */
    case 10: s->camera.up = v3i(0, 0, 0); break;
    case 11: s->specular_model = (fx_specular_model_t)2; break;
    case 12: s->shadow_mode = (fx_shadow_mode_t)3; break;
    case 13: s->shadow_mode = FX_SHADOWS_BUFFER; s->shadow_size = 7; break;
    case 14: s->shadow_mode = FX_SHADOWS_BUFFER; s->shadow_size = 513; break;
    case 15: s->shadow_mode = FX_SHADOWS_PLANE; break; /* plane 0 0 0 0 */
    case 16: s->nlights = FX_MAX_LIGHTS + 1; break;
    case 17: s->nlights = -1; break;
    case 18: s->lights[0].dir = v3i(0, 0, 0); break;
    case 19: s->lights[2].dir = v3i(0, 0, 0); break;
    case 20: s->lights[1].kc = 0; break; /* atten all zero */
    case 21: s->lights[1].kl = -1; break;
    case 22: s->lights[2].cutoff_deg = 0; break;
    case 23: s->lights[2].cutoff_deg = Q16_INT(90) + 1; break;
    case 24: s->lights[2].exponent = -1; break;
    case 25: s->lights[0].diffuse.r = Q16_ONE + 1; break;
    case 26: s->lights[1].specular.g = -1; break;
    case 27: s->lights[0].type = (fx_light_type_t)3; break;
    case 28: mats[0].shininess = Q16_ONE - 1; break;
    case 29: mats[0].shininess = Q16_INT(1024) + 1; break;
    case 30: mats[0].diffuse.r = -1; break;
    case 31: memset(mats[0].name, 'x', FX_NAME_MAX); break; /* no NUL */
    case 32: objs[0].mesh = 1; break;
    case 33: objs[0].material = 1; break;
    case 34: objs[0].scale.y = 0; break;
    case 35: objs[0].shading = (fx_shading_t)3; break;
    case 36: objs[0].cull_back = 2; break;
    case 37: idx[2] = 3; break; /* index past nverts */
    case 38: meshes[0].nverts = 0; break;
    case 39: meshes[0].ntris = 0; break;
    case 40: nrm[1] = v3i(0, 0, 0); break; /* not a unit normal */
    case 41: nrm[1].z = 2 * Q16_ONE; break;
    case 42: s->materials = NULL; break;
    /* the RANGES of fixel/scene.h */
    case 44: s->camera.eye.x = Q16_INT(FX_WORLD_MAX) + 1; break;
    case 45: s->camera.target.z = -Q16_INT(FX_WORLD_MAX) - 1; break;
    case 46: s->lights[1].pos.y = Q16_INT(FX_WORLD_MAX) + 1; break;
    case 47: s->lights[2].pos.x = -Q16_INT(FX_WORLD_MAX) - 1; break;
    case 48: objs[0].translate.x = Q16_INT(FX_WORLD_MAX); break; /* + the mesh's extent */
    case 49: objs[0].scale = v3i(9000, 1, 1); break;
    case 50: s->camera.far_z = s->camera.near_z * 65536 + 1; break; /* depth range */
    case 51: s->camera.fov_deg = Q16_ONE / 1000; break; /* cot(fov/2) >= 2^15 */
    case 52: s->camera.eye = v3i(8000, 0, 5); s->camera.target = v3i(8000, 0, 0);
             s->camera.fov_deg = Q16_INT(10); break;    /* 11.4 * 8000 >= FX_CLIP_MAX */
    case 53: s->camera.fov_deg = Q16_INT(1); objs[0].translate = v3i(0, 500, 0); break; /* clip */
    default: meshes[0].normal = NULL; break;
    }
}

FX_TEST(scene_validate_rejects_each_range)
{
    for (int i = 0; i < NMUT; i++) {
        fx_scene_t s;
        good_scene(&s);
        mutate(&s, i);
        CHECK_MSG(fx_scene_validate(&s) == -EINVAL, "mutation %d accepted", i);
    }
}

/* fx_mesh_check: a good mesh gets checked and its box; one that fails
 * each of the mesh mutations above stays unchecked (-EINVAL) and the scene
 * is refused; the scene's check of a checked mesh agrees with that of the
 * same mesh unchecked, on the object ranges too (the box it trusts is the
 * one it would compute); a checked value other than 0 or 1 is refused. */
FX_TEST(scene_mesh_check)
{
    static const int mesh_mut[] = {37, 38, 39, 40, 41, 43}; /* 43: no normals (the default case) */
    fx_scene_t s;

    good_scene(&s);
    CHECK_EQ(fx_mesh_check(&meshes[0]), 0);
    CHECK_EQ(meshes[0].checked, 1);
    CHECK(meshes[0].box_lo.x == 0 && meshes[0].box_lo.y == 0 && meshes[0].box_lo.z == 0);
    CHECK(meshes[0].box_hi.x == Q16_ONE && meshes[0].box_hi.y == Q16_ONE && meshes[0].box_hi.z == 0);
    CHECK_EQ(fx_scene_validate(&s), 0);
    for (unsigned i = 0; i < sizeof mesh_mut / sizeof mesh_mut[0]; i++) {
        good_scene(&s);
        mutate(&s, mesh_mut[i]);
        CHECK_MSG(fx_mesh_check(&meshes[0]) == -EINVAL && meshes[0].checked == 0, "mutation %d checked",
                  mesh_mut[i]);
        CHECK_MSG(fx_scene_validate(&s) == -EINVAL, "mutation %d accepted", mesh_mut[i]);
    }
    /* the object ranges from the kept box: the limits of scene_range_codes */
    for (int checked = 0; checked < 2; checked++) {
        good_scene(&s);
        if (checked)
            CHECK_EQ(fx_mesh_check(&meshes[0]), 0);
        objs[0].translate = v3i(FX_WORLD_MAX - 2, 0, 0);
        CHECK_EQ(fx_scene_object_range(&s, 0), FX_RANGE_OK);
        objs[0].translate = v3i(FX_WORLD_MAX, 0, 0);
        CHECK_EQ(fx_scene_object_range(&s, 0), FX_RANGE_WORLD);
        objs[0].translate = v3i(0, 0, 0);
        objs[0].scale = v3i(9000, 1, 1);
        CHECK_EQ(fx_scene_validate(&s), -EINVAL);
    }
    good_scene(&s);
    meshes[0].checked = 2;
    CHECK_EQ(fx_scene_validate(&s), -EINVAL);
}

/* The range checks one by one: the codes fx_scene_camera_range and
 * fx_scene_object_range give the parser's messages, and the limits are
 * inclusive where README "Ranges" says so. */
FX_TEST(scene_range_codes)
{
    fx_scene_t s;
    good_scene(&s);
    CHECK_EQ(fx_scene_camera_range(&s), FX_RANGE_OK);
    CHECK_EQ(fx_scene_object_range(&s, 0), FX_RANGE_OK);
    s.camera.eye = v3i(0, 0, FX_WORLD_MAX);     /* on the limit: inside */
    CHECK_EQ(fx_scene_camera_range(&s), FX_RANGE_OK);
    CHECK_EQ(fx_scene_validate(&s), 0);
    s.camera.eye.z++;
    CHECK_EQ(fx_scene_camera_range(&s), FX_RANGE_WORLD);
    good_scene(&s);
    s.camera.up = (fx_vec3_t){ 0, 1, 100 * Q16_ONE }; /* 2^-16 of the view direction */
    CHECK_EQ(fx_scene_camera_range(&s), FX_RANGE_VIEW);
    good_scene(&s);
    s.camera.fov_deg = Q16_ONE / 1000;
    CHECK_EQ(fx_scene_camera_range(&s), FX_RANGE_PROJ);
    good_scene(&s);
    s.camera.eye = v3i(8000, 0, 5);   /* x: cot(5) * 48/64 * 8000 = 68580 */
    s.camera.target = v3i(8000, 0, 0);
    s.camera.fov_deg = Q16_INT(10);
    CHECK_EQ(fx_scene_camera_range(&s), FX_RANGE_ZOOM);
    good_scene(&s);
    /* the unit triangle spans [0, 1]: translate 8191 reaches 8192 exactly */
    objs[0].translate = v3i(FX_WORLD_MAX - 2, 0, 0);
    CHECK_EQ(fx_scene_object_range(&s, 0), FX_RANGE_OK);
    objs[0].translate = v3i(FX_WORLD_MAX, 0, 0);
    CHECK_EQ(fx_scene_object_range(&s, 0), FX_RANGE_WORLD);
    good_scene(&s);
    s.camera.fov_deg = Q16_INT(1);
    objs[0].translate = v3i(0, 500, 0);
    CHECK_EQ(fx_scene_object_range(&s, 0), FX_RANGE_CLIP);
    objs[0].translate = v3i(0, 50, 0);
    CHECK_EQ(fx_scene_object_range(&s, 0), FX_RANGE_OK);
}

/* A mesh normal is accepted exactly when |n|^2 (Q32) is within 2^26 of
 * 2^32 and no component exceeds 2: the 32-bit shortcut of the check gives
 * the exact answer next to the bounds as well as far from them. */
FX_TEST(scene_validate_normal_length_exact)
{
    uint64_t st = 0x9E3779B97F4A7C15u;
    int bad = 0, near = 0;
    for (int it = 0; it < 20000; it++) {
        st = st * 6364136223846793005u + 1442695040888963407u;
        const uint32_t r1 = (uint32_t)(st >> 32);
        st = st * 6364136223846793005u + 1442695040888963407u;
        const uint32_t r2 = (uint32_t)(st >> 32);
        /* a length near one of the bounds (or anywhere, one case in 8) */
        const double bound = (r1 & 1u) ? 4294967296.0 + 67108864.0 : 4294967296.0 - 67108864.0;
        const double t = (r1 & 14u) == 0 ? (double)(r2 % 9000000u) * 1000.0 : bound + (double)(int32_t)(r2 % 4000001u) - 2e6;
        const double a = (r2 >> 8) * (6.283185307179586 / 16777216.0), b = ((r1 >> 4) % 1000u) / 1000.0 * 3.14159;
        const double len = sqrt(t > 0 ? t : 0);
        fx_vec3_t n = v3i(0, 0, 0);
        n.x = (int32_t)lround(len * sin(b) * cos(a));
        n.y = (int32_t)lround(len * sin(b) * sin(a));
        n.z = (int32_t)lround(len * cos(b)) + (int32_t)(r1 >> 28) - 8;
        const int64_t l2 = (int64_t)n.x * n.x + (int64_t)n.y * n.y + (int64_t)n.z * n.z;
        const int64_t lim = 2 * Q16_ONE;
        const int want = n.x >= -lim && n.x <= lim && n.y >= -lim && n.y <= lim && n.z >= -lim && n.z <= lim &&
                         l2 >= ((int64_t)1 << 32) - ((int64_t)1 << 26) && l2 <= ((int64_t)1 << 32) + ((int64_t)1 << 26);
        fx_scene_t s;
        good_scene(&s);
        nrm[1] = n;
        const int got = fx_scene_validate(&s) == 0;
        bad += got != want;
        near += (l2 - (((int64_t)1 << 32) - ((int64_t)1 << 26)) < (1 << 20) &&
                 l2 - (((int64_t)1 << 32) - ((int64_t)1 << 26)) > -(1 << 20)) ||
                (l2 - (((int64_t)1 << 32) + ((int64_t)1 << 26)) < (1 << 20) &&
                 l2 - (((int64_t)1 << 32) + ((int64_t)1 << 26)) > -(1 << 20));
    }
    CHECK_EQ(bad, 0);
    CHECK(near > 1000); /* the cases reach the bounds */
}
