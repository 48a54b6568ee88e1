/*
 * fixel-scene2c: compile a scene file into C source, so that a device can
 * render it from flash with no parser, no file system and no arena.
 *
 *   fixel-scene2c SCENE -o OUT.c [--name IDENT] [--header OUT.h]
 *                 [--depfile OUT.d] [--help]
 *
 * The scene is loaded with the host loader (sim/load.h), i.e. parsed by the
 * same integer parser a run-time load uses, so the compiled-in scene holds
 * exactly the Q16.16 values a run-time load gives, and renders to the same
 * bytes (tests/qemu.sh checks this on the host and on Cortex-M0/M3).
 *
 * OUT.c holds, as `static const` data with designated initialisers and
 * integer literals only (no floating point, no host-dependent sizes):
 *   IDENT_pos_N, IDENT_normal_N, IDENT_tris_N   per mesh (identical arrays
 *                                               of two meshes are stored once)
 *   IDENT_materials, IDENT_meshes, IDENT_objects
 *   const fx_scene_t IDENT                      (default `fixel_scene`)
 * Q16.16 values of the scene itself carry their decimal value as a comment.
 * The output depends only on the scene and the arguments (no dates, no
 * absolute paths that were not given), so it is reproducible.
 *
 * --header OUT.h writes `extern const fx_scene_t IDENT;` and the scene's
 * compile-time facts, for sizing static buffers (IDENT upper-cased):
 *   IDENT_WIDTH, IDENT_HEIGHT, IDENT_NLIGHTS, IDENT_VERTS, IDENT_TRIS,
 *   IDENT_WORK_BYTES (fx_render_work_size on this host, see below), and
 *   IDENT_WORK_BYTES_FOR(S) for a shading override S (-1: the objects' own). 
 * --depfile OUT.d writes a make rule: OUT.c [OUT.h]: SCENE MESH.obj ...
 *
 * Every output is written to PATH.tmp and renamed into place once all of
 * them are complete; on any error no output file is created or changed
 * (should a rename itself fail, the outputs renamed before it are removed,
 * so that no mismatched .c/.h pair is left).
 * Exit status: 0 written; 1 anything else (usage, unreadable scene, parse
 * error printed as FILE:LINE: message, write failure).
 */
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fixel/render.h"
#include "fixel/scene.h"
#include "../sim/load.h"  /* the host loader; the Makefile adds only -Iinclude */

#define EXIT_OK 0
#define EXIT_FAIL 1
#define IDENT_MAX 64
#define DEFAULT_IDENT "fixel_scene"

static const char usage_text[] =
    "usage: fixel-scene2c SCENE -o OUT.c [options]\n"
    "Compile a fixel scene file into C source: the fixed-point scene as const\n"
    "data (meshes, materials, objects) and `const fx_scene_t IDENT`.\n"
    "\n"
    "  -o, --output OUT.c  the C file to write (required)\n"
    "  --name IDENT        name of the fx_scene_t object (default " DEFAULT_IDENT ")\n"
    "  --header OUT.h      also write a header: extern declaration, size macros\n"
    "  --depfile OUT.d     also write a make rule listing the scene and its meshes\n"
    "  -h, --help          show this text\n"
    "\n"
    "Exit status: 0 success; 1 usage error, unreadable or invalid scene, or\n"
    "write failure. No output file is created on failure.\n";

static int fail_usage(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

static int fail_usage(const char *fmt, ...)
{
    va_list ap;
    fputs("fixel-scene2c: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputs("\nTry 'fixel-scene2c --help'.\n", stderr);
    return EXIT_FAIL;
}

/* ---- output with sticky error ------------------------------------------ */

typedef struct out {
    FILE *f;
    const char *path;       /* the temporary, for messages */
    int failed;
} out_t;

static void emit(out_t *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void emit(out_t *o, const char *fmt, ...)
{
    va_list ap;
    if (o->failed)
        return;
    va_start(ap, fmt);
    if (vfprintf(o->f, fmt, ap) < 0)
        o->failed = errno ? errno : EIO;
    va_end(ap);
}

/* An int32 as a C integer constant of type int on every target where int
 * is 32 bits: INT32_MIN cannot be written as a negated literal. */
static const char *lit32(int32_t v, char buf[24])
{
    if (v == INT32_MIN)
        snprintf(buf, 24, "(-2147483647 - 1)");
    else
        snprintf(buf, 24, "%ld", (long)v);
    return buf;
}

/* Decimal text of a Q16.16 value for comments: the shortest decimal that
 * the parser rounds back to the same value, so 0.094 reads "0.094" rather
 * than 6160 / 65536 = "0.0939941". 5 places always do (their rounding error,
 * 5e-6, is below half an LSB, 7.6e-6). Integer only. */
static const char *q16_text(int32_t v, char buf[32])
{
    uint64_t a = v < 0 ? (uint64_t)(-(int64_t)v) : (uint64_t)v;
    uint64_t p10 = 1, c;
    int k = 0;
    for (;;) {
        c = (a * p10 * 2u + 65536u) / (2u * 65536u);         /* a / 2^16 to k places */
        if (k == 5 || (c * 65536u * 2u + p10) / (2u * p10) == a)
            break;
        k++;
        p10 *= 10u;
    }
    int n = snprintf(buf, 32, "%s%llu", v < 0 ? "-" : "", (unsigned long long)(c / p10));
    if (k > 0)
        snprintf(buf + n, (size_t)(32 - n), ".%0*llu", k, (unsigned long long)(c % p10));
    return buf;
}

/* A Q16.16 field: "value, /+ decimal +/" */
static void emit_q16(out_t *o, const char *indent, const char *field, int32_t v)
{
    char l[24], t[32];
    emit(o, "%s.%s = %s, /* %s */\n", indent, field, lit32(v, l), q16_text(v, t));
}

static void emit_vec3(out_t *o, const char *indent, const char *field, fx_vec3_t v)
{
    char a[24], b[24], c[24], ta[32], tb[32], tc[32];
    emit(o, "%s.%s = { %s, %s, %s }, /* %s %s %s */\n", indent, field, lit32(v.x, a),
         lit32(v.y, b), lit32(v.z, c), q16_text(v.x, ta), q16_text(v.y, tb), q16_text(v.z, tc));
}

static void emit_rgb(out_t *o, const char *indent, const char *field, fx_rgb_t v)
{
    char a[24], b[24], c[24], ta[32], tb[32], tc[32];
    emit(o, "%s.%s = { %s, %s, %s }, /* %s %s %s */\n", indent, field, lit32(v.r, a),
         lit32(v.g, b), lit32(v.b, c), q16_text(v.r, ta), q16_text(v.g, tb), q16_text(v.b, tc));
}

/* A name as a C string literal: printable ASCII except \ " ? (no trigraphs)
 * as is, everything else as a 3-digit octal escape. */
static void emit_name(out_t *o, const char *indent, const char *name)
{
    char buf[FX_NAME_MAX * 4 + 1];
    size_t n = 0;
    for (size_t i = 0; i < FX_NAME_MAX && name[i]; i++) {
        unsigned char c = (unsigned char)name[i];
        if (c >= 0x20 && c < 0x7F && c != '\\' && c != '"' && c != '?') {
            buf[n++] = (char)c;
        } else {
            snprintf(buf + n, sizeof buf - n, "\\%03o", (unsigned)c);
            n += 4;
        }
    }
    buf[n] = '\0';
    emit(o, "%s.name = \"%s\",\n", indent, buf);
}

/* A comment-safe copy of a file name or mesh name: no "*" followed by "/",
 * no control characters, no "??" trigraph introducers. */
static void comment_safe(char *dst, size_t cap, const char *src)
{
    size_t n = 0;
    for (; *src && n + 1 < cap; src++) {
        char c = *src;
        if ((unsigned char)c < 0x20 || (unsigned char)c == 0x7F)
            c = '_';
        if (c == '/' && n > 0 && dst[n - 1] == '*')
            c = '_';
        if (c == '?' && n > 0 && dst[n - 1] == '?')
            c = '_';
        dst[n++] = c;
    }
    dst[n] = '\0';
}

/* ---- the scene ------------------------------------------------------- */

static const char *shading_name(fx_shading_t s)
{
    switch (s) {
    case FX_SHADE_FLAT: return "FX_SHADE_FLAT";
    case FX_SHADE_GOURAUD: return "FX_SHADE_GOURAUD";
    case FX_SHADE_PHONG: return "FX_SHADE_PHONG";
    }
    return NULL;
}

static const char *light_name(fx_light_type_t t)
{
    switch (t) {
    case FX_LIGHT_DIRECTIONAL: return "FX_LIGHT_DIRECTIONAL";
    case FX_LIGHT_POINT: return "FX_LIGHT_POINT";
    case FX_LIGHT_SPOT: return "FX_LIGHT_SPOT";
    }
    return NULL;
}

static const char *specular_name(fx_specular_model_t m)
{
    switch (m) {
    case FX_SPECULAR_BLINN: return "FX_SPECULAR_BLINN";
    case FX_SPECULAR_PHONG: return "FX_SPECULAR_PHONG";
    }
    return NULL;
}

static const char *shadow_name(fx_shadow_mode_t m)
{
    switch (m) {
    case FX_SHADOWS_NONE: return "FX_SHADOWS_NONE";
    case FX_SHADOWS_BUFFER: return "FX_SHADOWS_BUFFER";
    case FX_SHADOWS_PLANE: return "FX_SHADOWS_PLANE";
    }
    return NULL;
}

/* Index of the first mesh before `m` whose array `which` (0 pos, 1 normal,
 * 2 tris) has the same contents, or m itself. */
static int first_same(const fx_scene_t *s, int m, int which)
{
    const fx_mesh_t *a = &s->meshes[m];
    for (int i = 0; i < m; i++) {
        const fx_mesh_t *b = &s->meshes[i];
        if (which == 2) {
            if (a->ntris == b->ntris &&
                memcmp(a->tris, b->tris, 3 * (size_t)a->ntris * sizeof *a->tris) == 0)
                return i;
        } else if (a->nverts == b->nverts) {
            const fx_vec3_t *pa = which == 0 ? a->pos : a->normal;
            const fx_vec3_t *pb = which == 0 ? b->pos : b->normal;
            size_t k = 0;
            while (k < a->nverts && pa[k].x == pb[k].x && pa[k].y == pb[k].y &&
                   pa[k].z == pb[k].z)
                k++;
            if (k == a->nverts)
                return i;
        }
    }
    return m;
}

static void emit_vec3_array(out_t *o, const char *ident, const char *what, int m,
                            const fx_vec3_t *v, uint32_t n)
{
    char a[24], b[24], c[24];
    emit(o, "static const fx_vec3_t %s_%s_%d[%lu] = {\n", ident, what, m, (unsigned long)n);
    for (uint32_t i = 0; i < n; i++)
        emit(o, "    { %s, %s, %s },\n", lit32(v[i].x, a), lit32(v[i].y, b), lit32(v[i].z, c));
    emit(o, "};\n\n");
}

static void emit_tris_array(out_t *o, const char *ident, int m, const uint16_t *t, uint32_t ntris)
{
    emit(o, "static const uint16_t %s_tris_%d[%lu] = {\n", ident, m, 3ul * ntris);
    for (uint32_t i = 0; i < ntris; i++)
        emit(o, "    %u, %u, %u,\n", (unsigned)t[3 * (size_t)i], (unsigned)t[3 * (size_t)i + 1],
             (unsigned)t[3 * (size_t)i + 2]);
    emit(o, "};\n\n");
}

static void emit_light(out_t *o, const fx_light_t *l, int i)
{
    const char *in = "        ";
    emit(o, "    .lights[%d] = {\n", i);
    emit(o, "%s.type = %s,\n", in, light_name(l->type));
    emit_vec3(o, in, "pos", l->pos);
    emit_vec3(o, in, "dir", l->dir);
    emit_rgb(o, in, "diffuse", l->diffuse);
    emit_rgb(o, in, "specular", l->specular);
    emit_q16(o, in, "kc", l->kc);
    emit_q16(o, in, "kl", l->kl);
    emit_q16(o, in, "kq", l->kq);
    emit_q16(o, in, "cutoff_deg", l->cutoff_deg);
    emit_q16(o, in, "exponent", l->exponent);
    emit(o, "%s.shadow = %u,\n", in, (unsigned)l->shadow);
    emit(o, "    },\n");
}

static uint64_t total_verts(const fx_scene_t *s)
{
    uint64_t n = 0;
    for (int i = 0; i < s->nobjects; i++)
        n += s->meshes[s->objects[i].mesh].nverts;
    return n;
}

static uint64_t total_tris(const fx_scene_t *s)
{
    uint64_t n = 0;
    for (int i = 0; i < s->nobjects; i++)
        n += s->meshes[s->objects[i].mesh].ntris;
    return n;
}

static void emit_source(out_t *o, const fx_scene_t *s, const char *ident, const char *scene_path,
                        const char *header_name)
{
    char l[24], safe[512];
    const char *in = "    ";

    comment_safe(safe, sizeof safe, scene_path);
    emit(o, "/*\n * Generated by fixel-scene2c from %s. Do not edit.\n *\n", safe);
    emit(o, " * %dx%d, %d light%s, %d material%s, %d mesh%s, %d object%s,\n", s->width, s->height,
         s->nlights, s->nlights == 1 ? "" : "s", s->nmaterials, s->nmaterials == 1 ? "" : "s",
         s->nmeshes, s->nmeshes == 1 ? "" : "es", s->nobjects, s->nobjects == 1 ? "" : "s");
    emit(o, " * %llu vertices and %llu triangles drawn per frame.\n",
         (unsigned long long)total_verts(s), (unsigned long long)total_tris(s));
    emit(o, " * Values are the Q16.16 numbers of fixel/scene.h; comments give them in decimal.\n */\n");
    emit(o, "#include <stddef.h>\n#include <stdint.h>\n\n#include \"fixel/scene.h\"\n");
    if (header_name) {
        comment_safe(safe, sizeof safe, header_name);
        emit(o, "/* declared in %s, the header written with this file */\n", safe);
    }
    emit(o, "\n");
    if (s->nlights > 1) {
        emit(o, "#if FX_MAX_LIGHTS < %d\n", s->nlights);
        emit(o, "#error \"this scene has %d lights: build fixel with -DFX_MAX_LIGHTS=%d or more\"\n",
             s->nlights, s->nlights);
        emit(o, "#endif\n\n");
    }
    emit(o, "extern const fx_scene_t %s;\n\n", ident);

    for (int m = 0; m < s->nmeshes; m++) {
        const fx_mesh_t *me = &s->meshes[m];
        comment_safe(safe, sizeof safe, me->name);
        emit(o, "/* mesh %d '%s': %lu vertices, %lu triangles */\n", m, safe,
             (unsigned long)me->nverts, (unsigned long)me->ntris);
        if (first_same(s, m, 0) == m)
            emit_vec3_array(o, ident, "pos", m, me->pos, me->nverts);
        if (first_same(s, m, 1) == m)
            emit_vec3_array(o, ident, "normal", m, me->normal, me->nverts);
        if (first_same(s, m, 2) == m)
            emit_tris_array(o, ident, m, me->tris, me->ntris);
    }

    if (s->nmaterials > 0) {
        emit(o, "static const fx_material_t %s_materials[%d] = {\n", ident, s->nmaterials);
        for (int i = 0; i < s->nmaterials; i++) {
            const fx_material_t *ma = &s->materials[i];
            const char *mi = "        ";
            emit(o, "    [%d] = {\n", i);
            emit_name(o, mi, ma->name);
            emit_rgb(o, mi, "ambient", ma->ambient);
            emit_rgb(o, mi, "diffuse", ma->diffuse);
            emit_rgb(o, mi, "specular", ma->specular);
            emit_q16(o, mi, "shininess", ma->shininess);
            emit(o, "    },\n");
        }
        emit(o, "};\n\n");
    }

    if (s->nmeshes > 0) {
        emit(o, "static const fx_mesh_t %s_meshes[%d] = {\n", ident, s->nmeshes);
        for (int m = 0; m < s->nmeshes; m++) {
            const fx_mesh_t *me = &s->meshes[m];
            const char *mi = "        ";
            emit(o, "    [%d] = {\n", m);
            emit_name(o, mi, me->name);
            emit(o, "%s.nverts = %lu,\n", mi, (unsigned long)me->nverts);
            emit(o, "%s.ntris = %lu,\n", mi, (unsigned long)me->ntris);
            emit(o, "%s.pos = %s_pos_%d,\n", mi, ident, first_same(s, m, 0));
            emit(o, "%s.normal = %s_normal_%d,\n", mi, ident, first_same(s, m, 1));
            emit(o, "%s.tris = %s_tris_%d,\n", mi, ident, first_same(s, m, 2));
            emit(o, "%s.convex = %d,\n", mi, me->convex);
            if (me->checked) { /* (the loader's fx_mesh_check: the flash copy is the same) */
                emit(o, "%s.checked = 1,\n", mi);
                emit_vec3(o, mi, "box_lo", me->box_lo);
                emit_vec3(o, mi, "box_hi", me->box_hi);
            }
            emit(o, "    },\n");
        }
        emit(o, "};\n\n");
    }

    if (s->nobjects > 0) {
        emit(o, "static const fx_object_t %s_objects[%d] = {\n", ident, s->nobjects);
        for (int i = 0; i < s->nobjects; i++) {
            const fx_object_t *ob = &s->objects[i];
            const char *oi = "        ";
            comment_safe(safe, sizeof safe, s->meshes[ob->mesh].name);
            emit(o, "    [%d] = {\n", i);
            emit(o, "%s.mesh = %u, /* %s */\n", oi, (unsigned)ob->mesh, safe);
            comment_safe(safe, sizeof safe, s->materials[ob->material].name);
            emit(o, "%s.material = %u, /* %s */\n", oi, (unsigned)ob->material, safe);
            emit(o, "%s.shading = %s,\n", oi, shading_name(ob->shading));
            emit_vec3(o, oi, "scale", ob->scale);
            emit_vec3(o, oi, "rotate_deg", ob->rotate_deg);
            emit_vec3(o, oi, "translate", ob->translate);
            emit(o, "%s.cull_back = %u,\n", oi, (unsigned)ob->cull_back);
            emit(o, "%s.cast = %u,\n", oi, (unsigned)ob->cast);
            emit(o, "    },\n");
        }
        emit(o, "};\n\n");
    }

    emit(o, "const fx_scene_t %s = {\n", ident);
    emit(o, "%s.width = %d,\n%s.height = %d,\n", in, s->width, in, s->height);
    emit_rgb(o, in, "background", s->background);
    emit(o, "%s.camera = {\n", in);
    emit_vec3(o, "        ", "eye", s->camera.eye);
    emit_vec3(o, "        ", "target", s->camera.target);
    emit_vec3(o, "        ", "up", s->camera.up);
    emit_q16(o, "        ", "fov_deg", s->camera.fov_deg);
    emit_q16(o, "        ", "near_z", s->camera.near_z);
    emit_q16(o, "        ", "far_z", s->camera.far_z);
    emit(o, "%s},\n", in);
    emit_rgb(o, in, "ambient", s->ambient);
    emit(o, "%s.specular_model = %s,\n", in, specular_name(s->specular_model));
    emit(o, "%s.nlights = %d,\n", in, s->nlights);
    for (int i = 0; i < s->nlights; i++)
        emit_light(o, &s->lights[i], i);
    if (s->nlights < FX_MAX_LIGHTS)
        emit(o, "%s/* lights[%d..FX_MAX_LIGHTS - 1]: unused, zero */\n", in, s->nlights);
    emit(o, "%s.shadow_mode = %s,\n", in, shadow_name(s->shadow_mode));
    emit(o, "%s.shadow_size = %d,\n", in, s->shadow_size);
    emit_q16(o, in, "shadow_bias", s->shadow_bias);
    emit(o, "%s.shadow_bias_set = %u,\n", in, (unsigned)s->shadow_bias_set);
    emit(o, "%s.shadow_plane = { %s, ", in, lit32(s->shadow_plane[0], l));
    emit(o, "%s, ", lit32(s->shadow_plane[1], l));
    emit(o, "%s, ", lit32(s->shadow_plane[2], l));
    emit(o, "%s },\n", lit32(s->shadow_plane[3], l));
    emit(o, "%s.nmaterials = %d,\n", in, s->nmaterials);
    if (s->nmaterials > 0)
        emit(o, "%s.materials = %s_materials,\n", in, ident);
    else
        emit(o, "%s.materials = NULL,\n", in);
    emit(o, "%s.nmeshes = %d,\n", in, s->nmeshes);
    if (s->nmeshes > 0)
        emit(o, "%s.meshes = %s_meshes,\n", in, ident);
    else
        emit(o, "%s.meshes = NULL,\n", in);
    emit(o, "%s.nobjects = %d,\n", in, s->nobjects);
    if (s->nobjects > 0)
        emit(o, "%s.objects = %s_objects,\n", in, ident);
    else
        emit(o, "%s.objects = NULL,\n", in);
    emit(o, "};\n");
}

static void emit_header(out_t *o, const fx_scene_t *s, const char *ident, const char *scene_path,
                        size_t work)
{
    char up[IDENT_MAX + 1], safe[512];
    size_t i;
    for (i = 0; ident[i]; i++)
        up[i] = (ident[i] >= 'a' && ident[i] <= 'z') ? (char)(ident[i] - 'a' + 'A') : ident[i];
    up[i] = '\0';

    comment_safe(safe, sizeof safe, scene_path);
    emit(o, "/* Generated by fixel-scene2c from %s. Do not edit. */\n", safe);
    emit(o, "#ifndef %s_GENERATED_H\n#define %s_GENERATED_H\n\n", up, up);
    emit(o, "#include \"fixel/scene.h\"\n\n");
    emit(o, "extern const fx_scene_t %s;\n\n", ident);
    emit(o, "#define %s_WIDTH %d\n", up, s->width);
    emit(o, "#define %s_HEIGHT %d\n", up, s->height);
    emit(o, "#define %s_NLIGHTS %d\n", up, s->nlights);
    emit(o, "#define %s_VERTS %llu /* vertices drawn per frame */\n", up,
         (unsigned long long)total_verts(s));
    emit(o, "#define %s_TRIS %llu /* triangles drawn per frame */\n", up,
         (unsigned long long)total_tris(s));
    emit(o, "/* fx_render_work_size() as computed by fixel-scene2c on its host (%u-bit\n"
            " * pointers). The workspace holds the frame plan, one fx_vert_t per vertex,\n"
            " * one fx_tri_t per triangle, per-material shading data and the band\n"
            " * heads; only the plan contains a pointer, so a 32-bit target needs the\n"
            " * same or a little less. Check fx_render_work_size() at run time. */\n",
         (unsigned)(sizeof(void *) * 8));
    emit(o, "#define %s_WORK_BYTES %lluu\n", up, (unsigned long long)work);
    /* per shading override (-1: each object's own): fx_render_work_size_opts,
     * the same or less (no Phong: smaller set-up cache slots) */
    size_t per[4];
    for (int sh = -1; sh <= FX_SHADE_PHONG; sh++) {
        fx_render_opts_t opts;
        fx_render_opts_default(&opts);
        opts.shading_override = sh;
        per[sh + 1] = fx_render_work_size_opts(s, &opts, s->height);
        if (per[sh + 1] == 0) /* a mode compiled out: the any-options size */
            per[sh + 1] = work;
    }
    emit(o, "/* The same for one shading override S (-1: each object's own; an\n"
            " * fx_shading_t), from fx_render_work_size_opts: less when no object is\n"
            " * drawn Phong. */\n");
    emit(o, "#define %s_WORK_BYTES_FOR(S) ((S) == FX_SHADE_FLAT ? %lluu : (S) == FX_SHADE_GOURAUD ? %lluu : \\\n"
            "    (S) == FX_SHADE_PHONG ? %lluu : %lluu)\n\n",
         up, (unsigned long long)per[1], (unsigned long long)per[2], (unsigned long long)per[3],
         (unsigned long long)per[0]);
    emit(o, "#endif\n");
}

/* A path in make syntax: spaces and '#' escaped with a backslash, '$' doubled. */
static void emit_make_path(out_t *o, const char *p)
{
    for (; *p; p++) {
        if (*p == ' ' || *p == '#')
            emit(o, "\\%c", *p);
        else if (*p == '$')
            emit(o, "$$");
        else
            emit(o, "%c", *p);
    }
}

static void emit_depfile(out_t *o, const char *out_c, const char *out_h,
                         const sim_scene_mem_t *mem)
{
    emit_make_path(o, out_c);
    if (out_h) {
        emit(o, " ");
        emit_make_path(o, out_h);
    }
    emit(o, ":");
    for (size_t i = 0; i < mem->ntexts; i++) {
        emit(o, " \\\n  ");
        emit_make_path(o, mem->texts[i].path);
    }
    emit(o, "\n");
    /* each input as a target of its own, so a deleted mesh does not stop make */
    for (size_t i = 0; i < mem->ntexts; i++) {
        emit(o, "\n");
        emit_make_path(o, mem->texts[i].path);
        emit(o, ":\n");
    }
}

/* ---- files ----------------------------------------------------------- */

typedef struct outfile {
    const char *path;       /* final name, NULL = not requested */
    char *tmp;              /* path + ".tmp" */
    int renamed;
} outfile_t;

static int open_tmp(outfile_t *of, out_t *o)
{
    size_t n = strlen(of->path);
    of->tmp = malloc(n + 5);
    if (!of->tmp) {
        fprintf(stderr, "fixel-scene2c: out of memory\n");
        return -1;
    }
    memcpy(of->tmp, of->path, n);
    memcpy(of->tmp + n, ".tmp", 5);
    o->f = fopen(of->tmp, "w");
    o->path = of->tmp;
    o->failed = 0;
    if (!o->f) {
        fprintf(stderr, "fixel-scene2c: %s: %s\n", of->tmp, strerror(errno));
        free(of->tmp);
        of->tmp = NULL;
        return -1;
    }
    return 0;
}

/* Close; on a write error report it and remove the temporary. */
static int close_tmp(outfile_t *of, out_t *o)
{
    int err = o->failed;
    if (!err && ferror(o->f))
        err = EIO;
    if (fclose(o->f) != 0 && !err)
        err = errno ? errno : EIO;
    o->f = NULL;
    if (err) {
        fprintf(stderr, "fixel-scene2c: %s: %s\n", of->tmp, strerror(err));
        remove(of->tmp);
        return -1;
    }
    return 0;
}

static int valid_ident(const char *s)
{
    size_t n = strlen(s);
    if (n == 0 || n > IDENT_MAX)
        return 0;
    if (!((s[0] >= 'a' && s[0] <= 'z') || (s[0] >= 'A' && s[0] <= 'Z') || s[0] == '_'))
        return 0;
    for (size_t i = 1; i < n; i++)
        if (!((s[i] >= 'a' && s[i] <= 'z') || (s[i] >= 'A' && s[i] <= 'Z') ||
              (s[i] >= '0' && s[i] <= '9') || s[i] == '_'))
            return 0;
    return 1;
}

static const char *option_value(int argc, char **argv, int *i, const char *eq)
{
    if (eq)
        return eq + 1;
    if (*i + 1 >= argc)
        return NULL;
    return argv[++*i];
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

int main(int argc, char **argv)
{
    const char *scene_path = NULL, *ident = DEFAULT_IDENT;
    outfile_t files[3] = {{0}, {0}, {0}};   /* .c, .h, .d */
    int only_positional = 0;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (only_positional || a[0] != '-' || a[1] == '\0') {
            if (scene_path)
                return fail_usage("more than one scene file ('%s')", a);
            scene_path = a;
            continue;
        }
        if (strcmp(a, "--") == 0) {
            only_positional = 1;
            continue;
        }
        const char *eq = strncmp(a, "--", 2) == 0 ? strchr(a, '=') : NULL;
        size_t nlen = eq ? (size_t)(eq - a) : strlen(a);
        char name[32];
        if (nlen >= sizeof name)
            return fail_usage("unknown option '%s'", a);
        memcpy(name, a, nlen);
        name[nlen] = '\0';
        if (!strcmp(name, "-h") || !strcmp(name, "--help")) {
            if (eq)
                return fail_usage("option '%s' takes no value", name);
            fputs(usage_text, stdout);
            return EXIT_OK;
        }
        int slot = !strcmp(name, "-o") || !strcmp(name, "--output") ? 0
                   : !strcmp(name, "--header")                     ? 1
                   : !strcmp(name, "--depfile")                    ? 2
                   : !strcmp(name, "--name")                       ? 3
                                                                   : -1;
        if (slot < 0)
            return fail_usage("unknown option '%s'", a);
        const char *v = option_value(argc, argv, &i, eq);
        if (!v)
            return fail_usage("option '%s' needs a value", name);
        if (slot == 3) {
            if (!valid_ident(v))
                return fail_usage("--name: '%s' is not a C identifier of 1..%d characters", v,
                                  IDENT_MAX);
            ident = v;
        } else {
            if (!*v)
                return fail_usage("%s: empty file name", name);
            files[slot].path = v;
        }
    }
    if (!scene_path)
        return fail_usage("no scene file given");
    if (!files[0].path)
        return fail_usage("no output file given (-o OUT.c)");
    for (int a = 0; a < 3; a++)
        for (int b = a + 1; b < 3; b++)
            if (files[a].path && files[b].path && !strcmp(files[a].path, files[b].path))
                return fail_usage("'%s' given for two outputs", files[a].path);

    fx_scene_t scene;
    sim_scene_mem_t mem;
    char msg[512];
    if (sim_load_scene(scene_path, &scene, &mem, msg, sizeof msg) != 0) {
        fprintf(stderr, "fixel-scene2c: %s\n", msg);
        return EXIT_FAIL;
    }
    /* The parser validates; this is the same net the renderer uses, and it
     * guards the index lookups of the emitters. */
    size_t work = fx_render_work_size(&scene);
    if (fx_scene_validate(&scene) != 0 || work == 0) {
        fprintf(stderr, "fixel-scene2c: %s: the parsed scene does not validate\n", scene_path);
        sim_scene_free(&mem);
        return EXIT_FAIL;
    }

    int status = EXIT_OK;
    int opened = 0;
    for (int k = 0; k < 3 && status == EXIT_OK; k++) {
        out_t o;
        if (!files[k].path)
            continue;
        if (open_tmp(&files[k], &o) != 0) {
            status = EXIT_FAIL;
            break;
        }
        opened = k + 1;
        if (k == 0)
            emit_source(&o, &scene, ident, scene_path,
                        files[1].path ? base_name(files[1].path) : NULL);
        else if (k == 1)
            emit_header(&o, &scene, ident, scene_path, work);
        else
            emit_depfile(&o, files[0].path, files[1].path, &mem);
        if (close_tmp(&files[k], &o) != 0)
            status = EXIT_FAIL;
    }
    /* rename the .c last: it is the file make rules depend on */
    for (int k = 2; k >= 0 && status == EXIT_OK; k--) {
        if (!files[k].path)
            continue;
        if (rename(files[k].tmp, files[k].path) != 0) {
            fprintf(stderr, "fixel-scene2c: %s: %s\n", files[k].path, strerror(errno));
            status = EXIT_FAIL;
        } else {
            files[k].renamed = 1;
        }
    }
    for (int k = 0; k < 3; k++) {
        if (!files[k].tmp)
            continue;
        if (status != EXIT_OK) {
            if (files[k].renamed)
                remove(files[k].path);
            else if (k < opened)
                remove(files[k].tmp);
        }
        free(files[k].tmp);
    }
    sim_scene_free(&mem);
    return status;
}
