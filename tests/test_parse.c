/*
 * Tests of src/parse.c: numbers, the scene statements and defaults of
 * SCENE-FORMAT.md, every class of error with its line, the OBJ reader,
 * the arena, the peer scenes, and a fuzz-ish robustness pass.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fixel/parse.h"
#include "harness.h"

/* ------------------------------------------------------------------ */
/* Fixtures                                                            */
/* ------------------------------------------------------------------ */

#define ARENA_BYTES (24u << 20)
static uint64_t arena_mem[ARENA_BYTES / 8];
static fx_arena_t arena;
static fx_scene_t sc;
static fx_parse_error_t perr;

typedef struct memfile {
    const char *path;
    const char *text;
    size_t len; /* 0: strlen(text) */
} memfile_t;

static int mem_load(void *ctx, const char *path, const char **text, size_t *len,
                    fx_parse_error_t *err)
{
    const memfile_t *f = ctx;
    for (; f && f->path; f++) {
        if (!strcmp(f->path, path)) {
            *text = f->text;
            *len = f->len ? f->len : strlen(f->text);
            return 0;
        }
    }
    snprintf(err->file, sizeof err->file, "%s", path);
    err->line = 0;
    snprintf(err->message, sizeof err->message, "no such file");
    return -ENOENT;
}

static const char tri_obj[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
static const char quad_obj[] = "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 4 3 2 1\n";
static const char badidx_obj[] = "# bad index on line 5\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                 "f 1 2 4\n";

static const memfile_t files[] = {
    { "tri.obj", tri_obj, 0 },
    { "quad.obj", quad_obj, 0 },
    { "badidx.obj", badidx_obj, 0 },
    { "../Meshes/Tri.OBJ", tri_obj, 0 },
    { NULL, NULL, 0 },
};

/* The required statements: lines 1-3. */
#define HDR "fixel 1\nsize 64 48\ncamera eye 0 0 5 target 0 0 0 up 0 1 0 fov 60 near 0.1 far 100\n"

static int parse_len(const char *text, size_t len)
{
    fx_arena_init(&arena, arena_mem, sizeof arena_mem);
    memset(&perr, 0x5A, sizeof perr); /* the parser must overwrite it */
    return fx_scene_parse(&sc, text, len, "t.scene", mem_load, (void *)files, &arena, &perr);
}

static int parse(const char *text)
{
    return parse_len(text, strlen(text));
}

static int obj(fx_mesh_t *m, const char *text)
{
    fx_arena_init(&arena, arena_mem, sizeof arena_mem);
    memset(&perr, 0x5A, sizeof perr);
    return fx_obj_parse(m, text, strlen(text), "m.obj", &arena, &perr);
}

/* rc == -EINVAL, err at file:line, message containing want. */
static void check_err_at(const char *src, int srcline, int rc, const char *file, int line,
                         const char *want)
{
    fx_test_checks++;
    if (rc != -EINVAL || perr.line != line || strcmp(perr.file, file) != 0 ||
        !strstr(perr.message, want))
        fx_test_fail(src, srcline, "want -EINVAL %s:%d: ...%s... got rc %d %s:%d: %s", file,
                     line, want, rc, perr.file, perr.line, perr.message);
}

#define CHECK_SCENE_ERR(text, line, want) \
    check_err_at(__FILE__, __LINE__, parse(text), "t.scene", line, want)
#define CHECK_OBJ_ERR(text, line, want)                                                   \
    do {                                                                                  \
        fx_mesh_t m_;                                                                     \
        check_err_at(__FILE__, __LINE__, obj(&m_, text), "m.obj", line, want);            \
    } while (0)

#define CHECK_OK(text)                                                                    \
    do {                                                                                  \
        int rc_ = parse(text);                                                            \
        CHECK_MSG(rc_ == 0, "rc %d: %s:%d: %s", rc_, perr.file, perr.line, perr.message); \
    } while (0)

static q16_16_t q(double v)
{
    return (q16_16_t)llround(v * 65536.0);
}

static char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    if (!f)
        return NULL;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return NULL;
    }
    buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    if (buf) {
        buf[n] = '\0';
        *len = (size_t)n;
    }
    return buf;
}

/* Loader reading files relative to a directory; buffers freed afterwards. */
typedef struct dir_loader {
    const char *dir;
    char *bufs[16];
    int n;
} dir_loader_t;

static int dir_load(void *ctx, const char *path, const char **text, size_t *len,
                    fx_parse_error_t *err)
{
    dir_loader_t *d = ctx;
    char full[512];
    char *buf;
    snprintf(full, sizeof full, "%s/%s", d->dir, path);
    if (d->n == 16 || !(buf = read_file(full, len))) {
        snprintf(err->file, sizeof err->file, "%.200s", full);
        err->line = 0;
        snprintf(err->message, sizeof err->message, "cannot read");
        return -ENOENT;
    }
    d->bufs[d->n++] = buf;
    *text = buf;
    return 0;
}

static void dir_free(dir_loader_t *d)
{
    while (d->n)
        free(d->bufs[--d->n]);
}

static double vlen(fx_vec3_t v)
{
    return sqrt((double)v.x * v.x + (double)v.y * v.y + (double)v.z * v.z) / 65536.0;
}

/* ------------------------------------------------------------------ */
/* Numbers                                                             */
/* ------------------------------------------------------------------ */

static int num(const char *s, q16_16_t *out)
{
    return fx_parse_q16(s, strlen(s), out);
}

#define CHECK_NUM(s, want)                                                      \
    do {                                                                        \
        q16_16_t v_ = 12345;                                                    \
        int rc_ = num(s, &v_);                                                  \
        CHECK_MSG(rc_ == 0 && v_ == (want), "\"%s\": rc %d value %ld, want %ld", \
                  s, rc_, (long)v_, (long)(want));                               \
    } while (0)

#define CHECK_NOT_NUM(s)                                                        \
    do {                                                                        \
        q16_16_t v_ = 12345;                                                    \
        int rc_ = num(s, &v_);                                                  \
        CHECK_MSG(rc_ == -EINVAL && v_ == 12345, "\"%s\": rc %d value %ld", s,   \
                  rc_, (long)v_);                                                \
    } while (0)

FX_TEST(parse_q16_hand_values)
{
    CHECK_NUM("0", 0);
    CHECK_NUM("-0", 0);
    CHECK_NUM("+0.0", 0);
    CHECK_NUM("1", 65536);
    CHECK_NUM("2", 131072);
    CHECK_NUM("0.1", 6554);
    CHECK_NUM("-0.1", -6554);
    CHECK_NUM("-1.5", -98304);
    CHECK_NUM("1e-3", 66);
    CHECK_NUM("2E+2", 13107200);
    CHECK_NUM("2e2", 13107200);
    CHECK_NUM("1.", 65536);
    CHECK_NUM(".5", 32768);
    CHECK_NUM("+.5", 32768);
    CHECK_NUM("-.25", -16384);
    CHECK_NUM("0.094", 6160);    /* 6160.38 */
    CHECK_NUM("0.863", 56558);   /* 56557.57 */
    CHECK_NUM("1.5e1", 983040);
    CHECK_NUM("150e-1", 983040);
    CHECK_NUM("0.0000152587890625", 1); /* 2^-16 exactly */
    CHECK_NUM("32767", 32767 * 65536);
    CHECK_NUM("32767.99999", 2147483647);
    CHECK_NUM("-32767.99999", -2147483647);
    CHECK_NUM("-32767.9999999", INT32_MIN); /* rounds to -32768, representable */
    CHECK_NUM("32767.9999999", INT32_MAX);  /* below 32768, saturates */
    CHECK_NUM("-32767", -32767 * 65536);
}

FX_TEST(parse_q16_rounding_ties_and_long_inputs)
{
    /* 2^-17 = half an LSB: ties go away from zero */
    CHECK_NUM("0.00000762939453125", 1);
    CHECK_NUM("-0.00000762939453125", -1);
    CHECK_NUM("0.0000076293945312499999999999999", 0);
    CHECK_NUM("0.00000762939453125000000000000001", 1);
    CHECK_NUM("1.00000762939453125", 65537);
    CHECK_NUM("1.0000228881835937499999", 65537); /* 1.5 LSB - tiny */
    CHECK_NUM("1.00002288818359375", 65538);      /* 1.5 LSB tie */
    /* digits beyond what matters, exponents that move the point far */
    CHECK_NUM("0.1000000000000000000000000000000000000001", 6554);
    CHECK_NUM("1000000000000000000000000000000e-30", 65536);
    CHECK_NUM("0.00000000000000000000000000000001e32", 65536);
    CHECK_NUM("000000000000000000000000000000000012.5", 819200);
    CHECK_NUM("12.50000000000000000000000000000000000", 819200);
    CHECK_NUM("1e-100000000000000000000000000", 0);
    CHECK_NUM("0e99999999999999999999999", 0);
    CHECK_NUM("0.0e+5", 0);
    CHECK_NUM("3.2767e4", 32767 * 65536);
    {
        char big[700];
        /* 600 digits after the point, all 3s: 1/3 */
        memcpy(big, "0.", 2);
        memset(big + 2, '3', 600);
        big[602] = '\0';
        CHECK_NUM(big, 21845); /* 21845.33 */
        /* 300 zeros then 1 with a matching exponent: 1.0 */
        memset(big, '0', 300);
        memcpy(big + 300, "1e0", 4);
        CHECK_NUM(big, 65536);
    }
    {
        /* the token is bounded by n, not by a NUL */
        q16_16_t v = 0;
        CHECK_EQ(fx_parse_q16("1.5", 1, &v), 0);
        CHECK_EQ(v, 65536);
        CHECK_EQ(fx_parse_q16("2.5xyz", 3, &v), 0);
        CHECK_EQ(v, 163840);
        CHECK_EQ(fx_parse_q16(NULL, 0, &v), -EINVAL);
    }
}

FX_TEST(parse_q16_rejects)
{
    static const char *const bad[] = {
        "", "-", "+", ".", "-.", "1..2", "e5", "1e", "1e+", "1e-", "abc", "0x10", "inf",
        "-inf", "nan", "NaN", "1 ", " 1", "1,5", "--1", "+-1", "1.2.3", "1e5.0", "1e1e1",
        "1f", "1ee2", ".e1", "1/2", "١",
        /* out of range: |x| >= 32768 */
        "32768", "-32768", "32768.0", "1e5", "40000", "-99999.5", "3.2768e4",
        "99999999999999999999999999999999999999", "1e100000000000000000000",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK_NOT_NUM(bad[i]);
}

/* Random decimal strings against double (strtod is correctly rounded). */
FX_TEST(parse_q16_random_vs_double)
{
    uint32_t seed = 12345;
    int mismatches = 0;
    for (int iter = 0; iter < 20000; iter++) {
        char s[64];
        size_t n = 0;
        int idigits, fdigits;
        seed = seed * 1103515245u + 12345u;
        if (seed & 0x10000u)
            s[n++] = '-';
        idigits = (int)((seed >> 17) % 6u);
        seed = seed * 1103515245u + 12345u;
        fdigits = (int)((seed >> 17) % 14u);
        if (idigits + fdigits == 0)
            idigits = 1;
        for (int i = 0; i < idigits; i++) {
            seed = seed * 1103515245u + 12345u;
            s[n++] = (char)('0' + (seed >> 16) % 10u);
        }
        if (fdigits || (seed & 0x100u)) {
            s[n++] = '.';
            for (int i = 0; i < fdigits; i++) {
                seed = seed * 1103515245u + 12345u;
                s[n++] = (char)('0' + (seed >> 16) % 10u);
            }
        }
        seed = seed * 1103515245u + 12345u;
        if ((seed >> 16) % 4u == 0) {
            int e = (int)((seed >> 20) % 11u) - 5;
            n += (size_t)snprintf(s + n, sizeof s - n, "e%d", e);
        }
        s[n] = '\0';
        {
            double x = strtod(s, NULL) * 65536.0;
            q16_16_t v = 0;
            int rc = num(s, &v);
            double frac = fabs(x) - floor(fabs(x));
            if (fabs(x) >= 2147483648.0 - 0.5) {
                /* at or beyond 32768 (or rounding to it) */
                if (fabs(x) >= 2147483648.0 + 1.0 && rc != -EINVAL)
                    mismatches++;
                continue;
            }
            if (rc != 0) {
                mismatches++;
            } else if (fabs(frac - 0.5) > 1e-6) {
                double want = x < 0 ? -floor(-x + 0.5) : floor(x + 0.5);
                if ((double)v != want)
                    mismatches++;
            } else if (fabs((double)v - x) > 0.5 + 1e-6) {
                mismatches++;
            }
            if (mismatches == 1) {
                fx_test_fail(__FILE__, __LINE__, "first mismatch: \"%s\" -> rc %d %ld (x %.6f)",
                             s, rc, (long)v, x);
                mismatches++;
            }
        }
    }
    CHECK_EQ(mismatches, 0);
}

/* ------------------------------------------------------------------ */
/* Arena                                                               */
/* ------------------------------------------------------------------ */

FX_TEST(parse_arena_alignment_and_limits)
{
    unsigned char *base = (unsigned char *)arena_mem + 3; /* misaligned on purpose */
    fx_arena_t a;
    void *p, *r;
    fx_arena_init(&a, base, 64);
    p = fx_arena_alloc(&a, 1);
    CHECK(p != NULL);
    CHECK_EQ((uintptr_t)p % 8u, 0);
    r = fx_arena_alloc(&a, 3);
    CHECK(r != NULL);
    CHECK_EQ((uintptr_t)r % 8u, 0);
    CHECK((unsigned char *)r >= (unsigned char *)p + 1);
    CHECK(fx_arena_alloc(&a, 1000) == NULL);
    {
        size_t used = a.used;
        CHECK(fx_arena_alloc(&a, 64) == NULL);
        CHECK_EQ(a.used, used); /* a failed allocation changes nothing */
    }
    while ((p = fx_arena_alloc(&a, 1)) != NULL)
        CHECK((unsigned char *)p + 1 <= base + 64);
    CHECK(a.used <= a.size);
    fx_arena_init(&a, NULL, 100);
    CHECK(fx_arena_alloc(&a, 1) == NULL);
    fx_arena_init(&a, arena_mem, 0);
    CHECK(fx_arena_alloc(&a, 1) == NULL);
    fx_arena_init(&a, arena_mem, 16);
    CHECK(fx_arena_alloc(&a, SIZE_MAX) == NULL);
    CHECK(fx_arena_alloc(&a, 16) == arena_mem);
}

/* ------------------------------------------------------------------ */
/* Scene: statements and defaults                                      */
/* ------------------------------------------------------------------ */

FX_TEST(parse_scene_minimal_defaults)
{
    CHECK_OK(HDR);
    CHECK_EQ(sc.width, 64);
    CHECK_EQ(sc.height, 48);
    CHECK_EQ(sc.background.r, 0);
    CHECK_EQ(sc.background.g, 0);
    CHECK_EQ(sc.background.b, 0);
    CHECK_EQ(sc.ambient.r, 0);
    CHECK_EQ(sc.ambient.g, 0);
    CHECK_EQ(sc.ambient.b, 0);
    CHECK_EQ(sc.specular_model, FX_SPECULAR_BLINN);
    CHECK_EQ(sc.shadow_mode, FX_SHADOWS_NONE);
    CHECK_EQ(sc.shadow_size, 64);
    CHECK_EQ(sc.shadow_bias_set, 0);
    CHECK_EQ(sc.nlights, 0);
    CHECK_EQ(sc.nmaterials, 0);
    CHECK_EQ(sc.nmeshes, 0);
    CHECK_EQ(sc.nobjects, 0);
    CHECK_EQ(sc.camera.eye.z, 5 * 65536);
    CHECK_EQ(sc.camera.up.y, 65536);
    CHECK_EQ(sc.camera.fov_deg, 60 * 65536);
    CHECK_EQ(sc.camera.near_z, 6554);
    CHECK_EQ(sc.camera.far_z, 100 * 65536);
    CHECK_EQ(perr.message[0], '\0');
    CHECK_EQ(perr.line, 0);
    CHECK_EQ(fx_scene_validate(&sc), 0);
}

FX_TEST(parse_scene_every_statement)
{
    static const char text[] =
        "# every statement of SCENE-FORMAT.md\n"
        "fixel 1\n"
        "size 320 240\n"
        "background 0.25 0.5 1\n"
        "camera fov 45 far 50 near 0.5 up 0 0 1 target 1 2 3 eye -1 -2 -3\n"
        "ambient 0.1 0.2 0.3\n"
        "light directional dir 0 -1 0 diffuse 1 1 1 specular 0.5 0.5 0.5\n"
        "light point pos 1 2 3 diffuse 0 0.5 1 specular 1 0 0 atten 1 0.05 0.02 shadow\n"
        "light spot pos 0 5 0 dir 0 -1 0 cutoff 30 exponent 2 diffuse 1 1 1 specular 1 1 1\n"
        "light spot shadow specular 0 0 0 diffuse 0.5 0.5 0.5 exponent 0 cutoff 90 dir 1 0 0 "
        "pos 0 0 0 atten 0 0 1\n"
        "material red ambient 0.8 0.2 0.2 diffuse 0.7 0.1 0.1 specular 1 1 1 shininess 16\n"
        "material blue shininess 1024 specular 0 0 0 diffuse 0 0 1 ambient 0 0 0.5\n"
        "mesh tri tri.obj\n"
        "mesh quad quad.obj\n"
        "object tri material red\n"
        "object quad material blue shading phong scale 2 rotate 10 20 30 translate 1 2 3 "
        "cull none cast off\n"
        "object tri cast on cull back scale 1 -2 3 shading flat material blue\n"
        "shadows buffer 256 bias 0.05\n"
        "specular phong\n";
    const fx_light_t *l;
    CHECK_OK(text);
    CHECK_EQ(sc.width, 320);
    CHECK_EQ(sc.height, 240);
    CHECK_EQ(sc.background.r, 16384);
    CHECK_EQ(sc.background.g, 32768);
    CHECK_EQ(sc.background.b, 65536);
    CHECK_EQ(sc.camera.eye.x, -65536);
    CHECK_EQ(sc.camera.eye.z, -3 * 65536);
    CHECK_EQ(sc.camera.target.y, 2 * 65536);
    CHECK_EQ(sc.camera.up.z, 65536);
    CHECK_EQ(sc.camera.fov_deg, 45 * 65536);
    CHECK_EQ(sc.camera.near_z, 32768);
    CHECK_EQ(sc.camera.far_z, 50 * 65536);
    CHECK_EQ(sc.ambient.r, q(0.1));
    CHECK_EQ(sc.ambient.g, q(0.2));
    CHECK_EQ(sc.ambient.b, q(0.3));

    CHECK_EQ(sc.nlights, 4);
    l = &sc.lights[0];
    CHECK_EQ(l->type, FX_LIGHT_DIRECTIONAL);
    CHECK_EQ(l->dir.y, -65536);
    CHECK_EQ(l->diffuse.g, 65536);
    CHECK_EQ(l->specular.b, 32768);
    CHECK_EQ(l->shadow, 0);
    l = &sc.lights[1];
    CHECK_EQ(l->type, FX_LIGHT_POINT);
    CHECK_EQ(l->pos.x, 65536);
    CHECK_EQ(l->pos.z, 3 * 65536);
    CHECK_EQ(l->diffuse.g, 32768);
    CHECK_EQ(l->specular.r, 65536);
    CHECK_EQ(l->kc, 65536);
    CHECK_EQ(l->kl, q(0.05));
    CHECK_EQ(l->kq, q(0.02));
    CHECK_EQ(l->shadow, 1);
    l = &sc.lights[2];
    CHECK_EQ(l->type, FX_LIGHT_SPOT);
    CHECK_EQ(l->pos.y, 5 * 65536);
    CHECK_EQ(l->dir.y, -65536);
    CHECK_EQ(l->cutoff_deg, 30 * 65536);
    CHECK_EQ(l->exponent, 2 * 65536);
    CHECK_EQ(l->kc, 65536); /* atten default 1 0 0 */
    CHECK_EQ(l->kl, 0);
    CHECK_EQ(l->kq, 0);
    CHECK_EQ(l->shadow, 0);
    l = &sc.lights[3];
    CHECK_EQ(l->type, FX_LIGHT_SPOT);
    CHECK_EQ(l->cutoff_deg, 90 * 65536);
    CHECK_EQ(l->exponent, 0);
    CHECK_EQ(l->dir.x, 65536);
    CHECK_EQ(l->kc, 0);
    CHECK_EQ(l->kq, 65536);
    CHECK_EQ(l->shadow, 1);

    CHECK_EQ(sc.nmaterials, 2);
    CHECK_STR(sc.materials[0].name, "red");
    CHECK_EQ(sc.materials[0].ambient.r, q(0.8));
    CHECK_EQ(sc.materials[0].diffuse.g, q(0.1));
    CHECK_EQ(sc.materials[0].specular.b, 65536);
    CHECK_EQ(sc.materials[0].shininess, 16 * 65536);
    CHECK_STR(sc.materials[1].name, "blue");
    CHECK_EQ(sc.materials[1].shininess, 1024 * 65536);
    CHECK_EQ(sc.materials[1].ambient.b, 32768);

    CHECK_EQ(sc.nmeshes, 2);
    CHECK_STR(sc.meshes[0].name, "tri");
    CHECK_EQ(sc.meshes[0].nverts, 3);
    CHECK_EQ(sc.meshes[0].ntris, 1);
    CHECK_STR(sc.meshes[1].name, "quad");
    CHECK_EQ(sc.meshes[1].ntris, 2);

    CHECK_EQ(sc.nobjects, 3);
    /* object defaults */
    CHECK_EQ(sc.objects[0].mesh, 0);
    CHECK_EQ(sc.objects[0].material, 0);
    CHECK_EQ(sc.objects[0].shading, FX_SHADE_GOURAUD);
    CHECK_EQ(sc.objects[0].scale.x, 65536);
    CHECK_EQ(sc.objects[0].scale.y, 65536);
    CHECK_EQ(sc.objects[0].scale.z, 65536);
    CHECK_EQ(sc.objects[0].rotate_deg.x, 0);
    CHECK_EQ(sc.objects[0].rotate_deg.z, 0);
    CHECK_EQ(sc.objects[0].translate.y, 0);
    CHECK_EQ(sc.objects[0].cull_back, 1);
    CHECK_EQ(sc.objects[0].cast, 1);
    /* every option */
    CHECK_EQ(sc.objects[1].mesh, 1);
    CHECK_EQ(sc.objects[1].material, 1);
    CHECK_EQ(sc.objects[1].shading, FX_SHADE_PHONG);
    CHECK_EQ(sc.objects[1].scale.x, 2 * 65536);
    CHECK_EQ(sc.objects[1].scale.y, 2 * 65536);
    CHECK_EQ(sc.objects[1].scale.z, 2 * 65536);
    CHECK_EQ(sc.objects[1].rotate_deg.x, 10 * 65536);
    CHECK_EQ(sc.objects[1].rotate_deg.y, 20 * 65536);
    CHECK_EQ(sc.objects[1].rotate_deg.z, 30 * 65536);
    CHECK_EQ(sc.objects[1].translate.x, 65536);
    CHECK_EQ(sc.objects[1].translate.z, 3 * 65536);
    CHECK_EQ(sc.objects[1].cull_back, 0);
    CHECK_EQ(sc.objects[1].cast, 0);
    /* any order, scale SX SY SZ */
    CHECK_EQ(sc.objects[2].mesh, 0);
    CHECK_EQ(sc.objects[2].material, 1);
    CHECK_EQ(sc.objects[2].shading, FX_SHADE_FLAT);
    CHECK_EQ(sc.objects[2].scale.x, 65536);
    CHECK_EQ(sc.objects[2].scale.y, -2 * 65536);
    CHECK_EQ(sc.objects[2].scale.z, 3 * 65536);
    CHECK_EQ(sc.objects[2].cull_back, 1);
    CHECK_EQ(sc.objects[2].cast, 1);

    CHECK_EQ(sc.shadow_mode, FX_SHADOWS_BUFFER);
    CHECK_EQ(sc.shadow_size, 256);
    CHECK_EQ(sc.shadow_bias, q(0.05));
    CHECK_EQ(sc.shadow_bias_set, 1);
    CHECK_EQ(sc.specular_model, FX_SPECULAR_PHONG);
    CHECK_EQ(fx_scene_validate(&sc), 0);
}

FX_TEST(parse_scene_shadows_and_specular_forms)
{
    CHECK_OK(HDR "shadows none\n");
    CHECK_EQ(sc.shadow_mode, FX_SHADOWS_NONE);
    CHECK_OK(HDR "shadows buffer 8\n");
    CHECK_EQ(sc.shadow_mode, FX_SHADOWS_BUFFER);
    CHECK_EQ(sc.shadow_size, 8);
    CHECK_EQ(sc.shadow_bias_set, 0);
    CHECK_OK(HDR "shadows buffer 512 bias 0\n");
    CHECK_EQ(sc.shadow_size, 512);
    CHECK_EQ(sc.shadow_bias_set, 1);
    CHECK_EQ(sc.shadow_bias, 0);
    CHECK_OK(HDR "shadows plane 0 1 0 -0.5\n");
    CHECK_EQ(sc.shadow_mode, FX_SHADOWS_PLANE);
    CHECK_EQ(sc.shadow_plane[0], 0);
    CHECK_EQ(sc.shadow_plane[1], 65536);
    CHECK_EQ(sc.shadow_plane[2], 0);
    CHECK_EQ(sc.shadow_plane[3], -32768);
    CHECK_OK(HDR "specular blinn\n");
    CHECK_EQ(sc.specular_model, FX_SPECULAR_BLINN);
    CHECK_OK(HDR "specular phong\n");
    CHECK_EQ(sc.specular_model, FX_SPECULAR_PHONG);
}

FX_TEST(parse_scene_limits_accepted)
{
    /* the narrowest fov for a 1 x 2048 image: cot(fov/2) * 2048 < 32767 */
    CHECK_OK("fixel 1\nsize 1 2048\ncamera eye 0 0 0 target 0 0 -1 up 0 1 0 fov 7.2 near "
             "0.0001 far 0.0002\n");
    CHECK_EQ(sc.width, 1);
    CHECK_EQ(sc.height, 2048);
    CHECK_OK("fixel 1\nsize 2048 1\ncamera eye 0 0 0 target 0 0 -1 up 0 1 0 fov 179.99 near "
             "1 far 32767\n");
    CHECK_OK(HDR "light spot pos 0 0 0 dir 0 0 -1 cutoff 0.01 exponent 1000 diffuse 0 0 0 "
                 "specular 1 1 1\n");
    CHECK_OK(HDR "material m ambient 0 0 0 diffuse 1 1 1 specular 0 0 0 shininess 1\n");
    /* size given as an exact integer in another spelling */
    CHECK_OK("fixel 1.0\nsize 2.4e2 1e1\ncamera eye 0 0 1 target 0 0 0 up 0 1 0 fov 60 near 1 "
             "far 2\n");
    CHECK_EQ(sc.width, 240);
    CHECK_EQ(sc.height, 10);
    /* a tiny up vector is still a direction */
    CHECK_OK("fixel 1\nsize 8 8\ncamera eye 0 0 1 target 0 0 0 up 0.00002 0 0 fov 60 near 1 "
             "far 2\n");
}

FX_TEST(parse_scene_lexical)
{
    /* CRLF, tabs, comments anywhere, blank lines, no final newline */
    CHECK_OK("# leading comment\r\n\r\n  \t\r\nfixel 1 # version\r\nsize\t64\t48\r\n"
             "camera eye 0 0 5 target 0 0 0 up 0 1 0 fov 60 near 0.1 far 100#no space\r\n"
             "background 1 1 1");
    CHECK_EQ(sc.background.r, 65536);
    CHECK_EQ(sc.camera.far_z, 100 * 65536);
    CHECK_OK(HDR "#\n#####\n   # x y z\n");
    /* mesh paths go to the loader exactly as written */
    CHECK_OK(HDR "mesh a ../Meshes/Tri.OBJ\n");
    CHECK_EQ(sc.meshes[0].ntris, 1);
    CHECK_SCENE_ERR(HDR "mesh a sub dir/x.obj\n", 4, "unexpected 'dir/x.obj'");
    /* errors in a CRLF file report the right line */
    CHECK_SCENE_ERR("fixel 1\r\nsize 64 48\r\n\r\nbackground 2 0 0\r\n", 4,
                    "background must be in 0..1, got 2");
    /* keywords are lower case */
    CHECK_SCENE_ERR(HDR "Ambient 1 1 1\n", 4, "unknown statement 'Ambient'");
    /* a CR inside a line is not a separator */
    CHECK_SCENE_ERR(HDR "ambient 1\r1 1\n", 4, "bad number '1?1'");
}

FX_TEST(parse_scene_nul_and_long_lines)
{
    static const char with_nul[] = HDR "ambient 0 0 0\n#x\0y\nspecular phong\n";
    char *text = malloc(20000);
    size_t n;
    check_err_at(__FILE__, __LINE__, parse_len(with_nul, sizeof with_nul - 1), "t.scene", 5,
                 "NUL byte");
    n = (size_t)snprintf(text, 20000, "%s", HDR "# ");
    memset(text + n, 'x', 5000);
    n += 5000;
    memcpy(text + n, "\nambient 0 0 0\n", 16);
    check_err_at(__FILE__, __LINE__, parse(text), "t.scene", 4, "line longer than 4096");
    /* 4096 bytes is still fine */
    n = (size_t)snprintf(text, 20000, "%s", HDR "#");
    memset(text + n, 'x', 4095);
    n += 4095;
    memcpy(text + n, "\r\n", 3);
    CHECK_OK(text);
    free(text);
    /* empty text */
    check_err_at(__FILE__, __LINE__, parse_len(NULL, 0), "t.scene", 0, "missing 'fixel 1'");
    check_err_at(__FILE__, __LINE__, parse(""), "t.scene", 0, "missing 'fixel 1'");
    check_err_at(__FILE__, __LINE__, parse("# only a comment\n\n"), "t.scene", 0,
                 "missing 'fixel 1'");
}

/* ------------------------------------------------------------------ */
/* Scene: errors, each with its line                                   */
/* ------------------------------------------------------------------ */

FX_TEST(parse_err_version_and_order)
{
    CHECK_SCENE_ERR("fixel 2\n", 1, "unsupported version '2'");
    CHECK_SCENE_ERR("\n# c\nfixel 0.5\n", 3, "unsupported version '0.5'");
    CHECK_SCENE_ERR("fixel one\n", 1, "unsupported version 'one'");
    CHECK_SCENE_ERR("fixel\n", 1, "missing version");
    CHECK_SCENE_ERR("fixel 1 1\n", 1, "unexpected '1'");
    CHECK_SCENE_ERR("size 64 48\nfixel 1\n", 1, "first statement must be 'fixel 1', got 'size'");
    CHECK_SCENE_ERR(HDR "fixel 1\n", 4, "repeated 'fixel' statement (first at line 1)");
}

FX_TEST(parse_err_missing_required)
{
    /* missing statements are reported at line 0 */
    CHECK_SCENE_ERR("fixel 1\ncamera eye 0 0 5 target 0 0 0 up 0 1 0 fov 60 near 0.1 far 100\n",
                    0, "missing 'size' statement");
    CHECK_SCENE_ERR("fixel 1\nsize 1 1\nambient 0 0 0\n", 0, "missing 'camera' statement");
    CHECK_SCENE_ERR("fixel 1\n", 0, "missing 'size'");
    CHECK_SCENE_ERR("fixel 1\nsize 1 1\ncamera eye 0 0 5 target 0 0 0 up 0 1 0 near 1 far 2\n",
                    3, "missing 'fov' in 'camera'");
    CHECK_SCENE_ERR(HDR "light point diffuse 1 1 1 specular 1 1 1\n", 4,
                    "missing 'pos' in 'light point'");
    CHECK_SCENE_ERR(HDR "light directional diffuse 1 1 1 specular 1 1 1\n", 4,
                    "missing 'dir' in 'light directional'");
    CHECK_SCENE_ERR(HDR "light spot pos 0 0 0 dir 0 0 1 exponent 1 diffuse 1 1 1 specular 1 1 1\n",
                    4, "missing 'cutoff' in 'light spot'");
    CHECK_SCENE_ERR(HDR "light point pos 0 0 0 specular 1 1 1\n", 4,
                    "missing 'diffuse' in 'light point'");
    CHECK_SCENE_ERR(HDR "material m ambient 0 0 0 diffuse 0 0 0 specular 0 0 0\n", 4,
                    "missing 'shininess' in 'material'");
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\nobject t shading flat\n", 5,
                    "missing 'material' in 'object'");
}

FX_TEST(parse_err_unknown_statement_and_keyword)
{
    CHECK_SCENE_ERR(HDR "lights point\n", 4, "unknown statement 'lights'");
    CHECK_SCENE_ERR(HDR "\n\n\nfog 1\n", 7, "unknown statement 'fog'");
    CHECK_SCENE_ERR(HDR "light point pos 0 0 0 diffuse 1 1 1 specular 1 1 1 colour 1\n", 4,
                    "unknown keyword 'colour' in 'light point'");
    CHECK_SCENE_ERR(HDR "light directional dir 0 -1 0 diffuse 1 1 1 specular 1 1 1 atten 1 0 0\n",
                    4, "unknown keyword 'atten' in 'light directional'");
    CHECK_SCENE_ERR(HDR "light point pos 0 0 0 dir 0 0 1 diffuse 1 1 1 specular 1 1 1\n", 4,
                    "unknown keyword 'dir' in 'light point'");
    CHECK_SCENE_ERR(HDR "light area pos 0 0 0\n", 4, "unknown light type 'area'");
    CHECK_SCENE_ERR(HDR "light\n", 4, "missing light type");
    CHECK_SCENE_ERR("fixel 1\nsize 1 1\ncamera eye 0 0 1 target 0 0 0 up 0 1 0 fov 60 near 1 "
                    "far 2 aspect 1\n",
                    3, "unknown keyword 'aspect' in 'camera'");
    CHECK_SCENE_ERR(HDR "material m ambient 0 0 0 diffuse 0 0 0 specular 0 0 0 shininess 2 "
                        "emission 1 1 1\n",
                    4, "unknown keyword 'emission' in 'material'");
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\nmaterial m ambient 0 0 0 diffuse 0 0 0 specular 0 0 "
                        "0 shininess 2\nobject t material m wireframe\n",
                    6, "unknown keyword 'wireframe' in 'object'");
    CHECK_SCENE_ERR(HDR "shadows buffer 64 softness 2\n", 4,
                    "unknown keyword 'softness' in 'shadows buffer'");
    CHECK_SCENE_ERR(HDR "shadows ray\n", 4, "shadows must be none, buffer N or plane A B C D");
    CHECK_SCENE_ERR(HDR "specular cook\n", 4, "specular must be blinn or phong, got 'cook'");
    CHECK_SCENE_ERR(HDR "camera eye 1 2 3 4\n", 4, "repeated 'camera'");
}

FX_TEST(parse_err_missing_and_bad_values)
{
    CHECK_SCENE_ERR(HDR "background 1 1\n", 4, "missing value for 'background' (takes 3 numbers, got 2)");
    CHECK_SCENE_ERR(HDR "ambient\n", 4, "missing value for 'ambient'");
    CHECK_SCENE_ERR("fixel 1\nsize 64\n", 2, "missing value for 'height'");
    CHECK_SCENE_ERR("fixel 1\nsize 1 1\ncamera eye 1 2 target 0 0 0\n", 3,
                    "missing value for 'eye' (takes 3 numbers, got 'target')");
    CHECK_SCENE_ERR("fixel 1\nsize 1 1\ncamera eye 1 2 3 target 0 0 0 up 0 1 0 fov near 1\n", 3,
                    "missing value for 'fov' (got 'near')");
    CHECK_SCENE_ERR(HDR "background 1 1..2 1\n", 4, "bad number '1..2' for 'background'");
    CHECK_SCENE_ERR("fixel 1\nsize 64 4.8.0\n", 2, "bad number '4.8.0' for 'height'");
    CHECK_SCENE_ERR("fixel 1\nsize 1 1\ncamera eye 0 0 1e target 0 0 0\n", 3,
                    "bad number '1e' for 'eye'");
    CHECK_SCENE_ERR(HDR "light point pos 0 0 0 diffuse 1 1 1 specular 1 1 1 atten 1 0\n", 4,
                    "missing value for 'atten'");
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\nmaterial m ambient 0 0 0 diffuse 0 0 0 specular 0 0 "
                        "0 shininess 2\nobject t material m shading\n",
                    6, "missing value for 'shading'");
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\nmaterial m ambient 0 0 0 diffuse 0 0 0 specular 0 0 "
                        "0 shininess 2\nobject t material\n",
                    6, "missing value for 'material'");
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\nmaterial m ambient 0 0 0 diffuse 0 0 0 specular 0 0 "
                        "0 shininess 2\nobject t material m scale\n",
                    6, "missing value for 'scale'");
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\nmaterial m ambient 0 0 0 diffuse 0 0 0 specular 0 0 "
                        "0 shininess 2\nobject t material m scale 1 2\n",
                    6, "scale takes 1 or 3 numbers, got 2");
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\nmaterial m ambient 0 0 0 diffuse 0 0 0 specular 0 0 "
                        "0 shininess 2\nobject t material m scale 1 2 3 4\n",
                    6, "unexpected value '4' in 'object'");
    CHECK_SCENE_ERR(HDR "shadows buffer\n", 4, "missing value for 'buffer'");
    CHECK_SCENE_ERR(HDR "shadows buffer 64 bias\n", 4, "missing value for 'bias'");
    CHECK_SCENE_ERR(HDR "shadows plane 0 1 0\n", 4, "missing value for 'plane'");
    CHECK_SCENE_ERR(HDR "shadows\n", 4, "missing value for 'shadows'");
    CHECK_SCENE_ERR(HDR "shadows none 1\n", 4, "unexpected '1' at the end of 'shadows'");
    CHECK_SCENE_ERR(HDR "specular\n", 4, "missing value for 'specular'");
    CHECK_SCENE_ERR(HDR "specular phong blinn\n", 4, "unexpected 'blinn'");
    CHECK_SCENE_ERR("fixel 1\nsize 64 48 32\n", 2, "unexpected '32' at the end of 'size'");
    CHECK_SCENE_ERR(HDR "ambient 0 0 0 0\n", 4, "unexpected '0' at the end of 'ambient'");
}

FX_TEST(parse_err_out_of_range)
{
    CHECK_SCENE_ERR("fixel 1\nsize 0 48\n", 2, "width must be an integer in 1..2048, got 0");
    CHECK_SCENE_ERR("fixel 1\nsize 64 2049\n", 2, "height must be an integer in 1..2048, got 2049");
    CHECK_SCENE_ERR("fixel 1\nsize 64.5 48\n", 2, "width must be an integer in 1..2048, got 64.5");
    CHECK_SCENE_ERR("fixel 1\nsize -1 48\n", 2, "width must be an integer in 1..2048, got -1");
    CHECK_SCENE_ERR("fixel 1\nsize 99999 48\n", 2, "width must be an integer in 1..2048, got 99999");
    CHECK_SCENE_ERR(HDR "background 0 -0.1 0\n", 4, "background must be in 0..1, got -0.1");
    CHECK_SCENE_ERR(HDR "ambient 1.01 0 0\n", 4, "ambient must be in 0..1, got 1.01");
#define CAM(opts) "fixel 1\nsize 1 1\ncamera " opts "\n"
    CHECK_SCENE_ERR(CAM("eye 0 0 1 target 0 0 0 up 0 1 0 fov 0 near 1 far 2"), 3,
                    "fov must be in (0, 180), got 0");
    CHECK_SCENE_ERR(CAM("eye 0 0 1 target 0 0 0 up 0 1 0 fov 180 near 1 far 2"), 3,
                    "fov must be in (0, 180), got 180");
    CHECK_SCENE_ERR(CAM("eye 0 0 1 target 0 0 0 up 0 1 0 fov 60 near 0 far 2"), 3,
                    "near must be > 0, got 0");
    CHECK_SCENE_ERR(CAM("eye 0 0 1 target 0 0 0 up 0 1 0 fov 60 near 0.000001 far 2"), 3,
                    "near must be > 0, got 0.000001");
    CHECK_SCENE_ERR(CAM("eye 0 0 1 target 0 0 0 up 0 1 0 fov 60 near 2 far 2"), 3,
                    "far must be greater than near");
    CHECK_SCENE_ERR(CAM("eye 0 0 1 target 0 0 0 up 0 1 0 fov 60 near 2 far -3"), 3,
                    "far must be > 0, got -3");
    CHECK_SCENE_ERR(CAM("eye 1 2 3 target 1 2 3 up 0 1 0 fov 60 near 1 far 2"), 3,
                    "eye and target are the same point");
    CHECK_SCENE_ERR(CAM("eye 0 0 0 target 0 5 0 up 0 -2 0 fov 60 near 1 far 2"), 3,
                    "up is parallel to the view direction");
    CHECK_SCENE_ERR(CAM("eye 1 1 1 target 2 3 4 up 2 4 6 fov 60 near 1 far 2"), 3,
                    "up is parallel");
    CHECK_SCENE_ERR(CAM("eye 1 1 1 target 2 3 4 up 0 0 0 fov 60 near 1 far 2"), 3,
                    "up is parallel");
    CHECK_SCENE_ERR(CAM("eye 0 0 1 target 0 0 0 up 0 1 0 fov 60 near 0.001 far 70"), 3,
                    "far must be at most 65536 * near");
    CHECK_OK("fixel 1\nsize 1 1\ncamera eye 0 0 1 target 0 0 0 up 0 1 0 fov 60 near 0.0009765625 "
             "far 64\n");
    CHECK_SCENE_ERR(CAM("eye 40000 0 0 target 0 0 0 up 0 1 0 fov 60 near 1 far 2"), 3,
                    "eye must be in -8192..8192 (the world range), got 40000");
    CHECK_SCENE_ERR(CAM("eye 0 0 0 target 8192.5 0 0 up 0 1 0 fov 60 near 1 far 2"), 3,
                    "target must be in -8192..8192 (the world range), got 8192.5");
    /* the view-projection's translation: cot(fov/2) * distance >= 32000 */
    CHECK_SCENE_ERR(CAM("eye 8000 0 0 target 8000 0 1 up 0 1 0 fov 10 near 1 far 2"), 3,
                    "camera eye too far from the origin for this fov");
    CHECK_SCENE_ERR(CAM("eye 0 0 0 target 0 0 1 up 0 0.0000153 100 fov 60 near 1 far 2"), 3,
                    "camera up is too close to the view direction");
#undef CAM
    CHECK_SCENE_ERR(HDR "light directional dir 0 0 0 diffuse 1 1 1 specular 1 1 1\n", 4,
                    "dir must be non-zero");
    CHECK_SCENE_ERR(HDR "light spot pos 0 0 0 dir 0 0 0 cutoff 10 exponent 1 diffuse 1 1 1 "
                        "specular 1 1 1\n",
                    4, "dir must be non-zero");
    CHECK_SCENE_ERR(HDR "light spot pos 0 0 0 dir 0 0 1 cutoff 0 exponent 1 diffuse 1 1 1 "
                        "specular 1 1 1\n",
                    4, "cutoff must be in (0, 90], got 0");
    CHECK_SCENE_ERR(HDR "light spot pos 0 0 0 dir 0 0 1 cutoff 90.5 exponent 1 diffuse 1 1 1 "
                        "specular 1 1 1\n",
                    4, "cutoff must be in (0, 90], got 90.5");
    CHECK_SCENE_ERR(HDR "light spot pos 0 0 0 dir 0 0 1 cutoff 9 exponent -1 diffuse 1 1 1 "
                        "specular 1 1 1\n",
                    4, "exponent must be >= 0, got -1");
    CHECK_SCENE_ERR(HDR "light point pos 0 0 0 diffuse 1 1 1 specular 1 1 1 atten 0 0 0\n", 4,
                    "atten KC KL KQ must not all be zero");
    CHECK_SCENE_ERR(HDR "light point pos 0 0 0 diffuse 1 1 1 specular 1 1 1 atten 1 -0.1 0\n", 4,
                    "atten must be >= 0, got -0.1");
    CHECK_SCENE_ERR(HDR "light point pos 0 0 0 diffuse 1 1 2 specular 1 1 1\n", 4,
                    "diffuse must be in 0..1, got 2");
    CHECK_SCENE_ERR(HDR "light point pos 0 0 0 diffuse 1 1 1 specular 1 1 -1\n", 4,
                    "specular must be in 0..1, got -1");
    CHECK_SCENE_ERR(HDR "material m ambient 0 0 0 diffuse 0 0 0 specular 0 0 0 shininess 0\n", 4,
                    "shininess must be in 1..1024, got 0");
    CHECK_SCENE_ERR(HDR "material m ambient 0 0 0 diffuse 0 0 0 specular 0 0 0 shininess 1025\n",
                    4, "shininess must be in 1..1024, got 1025");
    CHECK_SCENE_ERR(HDR "material m ambient 0 0 1.5 diffuse 0 0 0 specular 0 0 0 shininess 1\n",
                    4, "ambient must be in 0..1, got 1.5");
    CHECK_SCENE_ERR(HDR "shadows buffer 7\n", 4, "buffer must be an integer in 8..512, got 7");
    CHECK_SCENE_ERR(HDR "shadows buffer 513\n", 4, "buffer must be an integer in 8..512, got 513");
    CHECK_SCENE_ERR(HDR "shadows buffer 64.5\n", 4, "an integer in 8..512, got 64.5");
    CHECK_SCENE_ERR(HDR "shadows plane 0 0 0 1\n", 4, "A B C must not all be zero");
#define OBJ(opts)                                                                          \
    HDR "mesh t tri.obj\nmaterial m ambient 0 0 0 diffuse 0 0 0 specular 0 0 0 shininess 2\n" \
        "object t material m " opts "\n"
    CHECK_SCENE_ERR(OBJ("scale 0"), 6, "scale must be non-zero, got 0");
    CHECK_SCENE_ERR(OBJ("scale 1 0.000001 1"), 6, "scale must be non-zero, got 0.000001");
    CHECK_SCENE_ERR(OBJ("shading smooth"), 6, "shading must be flat, gouraud or phong, got 'smooth'");
    CHECK_SCENE_ERR(OBJ("cull front"), 6, "cull must be back or none, got 'front'");
    CHECK_SCENE_ERR(OBJ("cast yes"), 6, "cast must be on or off, got 'yes'");
    CHECK_SCENE_ERR(OBJ("scale 1 scale 2"), 6, "repeated 'scale' in 'object'");
    CHECK_SCENE_ERR(OBJ("material m"), 6, "repeated 'material' in 'object'");
    CHECK_OK(OBJ("scale -1 rotate -720 0 1e3 translate -100 0 8000"));
    CHECK_SCENE_ERR(OBJ("scale -1 rotate -720 0 1e3 translate -100 0 32767"), 6,
                    "object reaches beyond the world range -8192..8192");
    CHECK_SCENE_ERR(OBJ("scale 9000"), 6, "object reaches beyond the world range");
    CHECK_SCENE_ERR(HDR "light point pos 0 9000 0 diffuse 1 1 1 specular 1 1 1\n", 4,
                    "pos must be in -8192..8192 (the world range), got 9000");
#undef OBJ
    CHECK_SCENE_ERR("fixel 1\nsize 1 1\ncamera eye 0 0 1 eye 0 0 2\n", 3,
                    "repeated 'eye' in 'camera'");
    CHECK_SCENE_ERR(HDR "light point pos 0 0 0 pos 1 1 1\n", 4, "repeated 'pos' in 'light point'");
    CHECK_SCENE_ERR(HDR "light point shadow pos 0 0 0 diffuse 1 1 1 specular 1 1 1 shadow\n", 4,
                    "repeated 'shadow'");
    CHECK_SCENE_ERR(HDR "shadows buffer 64 bias 1 bias 2\n", 4, "repeated 'bias'");
    CHECK_SCENE_ERR(HDR "size 1 1\n", 4, "repeated 'size' statement (first at line 2)");
    CHECK_SCENE_ERR(HDR "ambient 0 0 0\n\nambient 0 0 0\n", 6, "repeated 'ambient' statement (first at line 4)");
    CHECK_SCENE_ERR(HDR "shadows none\nshadows none\n", 5, "repeated 'shadows'");
}

FX_TEST(parse_err_too_many_lights)
{
    char text[2048];
    size_t n = (size_t)snprintf(text, sizeof text, "%s", HDR);
    for (int i = 0; i < FX_MAX_LIGHTS; i++)
        n += (size_t)snprintf(text + n, sizeof text - n,
                              "light point pos %d 0 0 diffuse 1 1 1 specular 1 1 1\n", i);
    CHECK_OK(text);
    CHECK_EQ(sc.nlights, FX_MAX_LIGHTS);
    CHECK_EQ(sc.lights[FX_MAX_LIGHTS - 1].pos.x, (FX_MAX_LIGHTS - 1) * 65536);
    snprintf(text + n, sizeof text - n, "light directional dir 0 -1 0 diffuse 1 1 1 specular 1 1 1\n");
    CHECK_SCENE_ERR(text, 3 + FX_MAX_LIGHTS + 1, "too many lights");
}

FX_TEST(parse_err_names_meshes_materials)
{
#define MAT(n) "material " n " ambient 0 0 0 diffuse 0 0 0 specular 0 0 0 shininess 2\n"
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\n" MAT("m") "object x material m\n", 6,
                    "unknown mesh 'x'");
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\n" MAT("m") "object t material mm\n", 6,
                    "unknown material 'mm'");
    /* defined later does not count */
    CHECK_SCENE_ERR(HDR MAT("m") "object t material m\nmesh t tri.obj\n", 5, "unknown mesh 't'");
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\nobject t material m\n" MAT("m"), 5,
                    "unknown material 'm'");
    CHECK_SCENE_ERR(HDR MAT("m") MAT("m"), 5, "duplicate material name 'm'");
    CHECK_SCENE_ERR(HDR "mesh t tri.obj\nmesh t quad.obj\n", 5, "duplicate mesh name 't'");
    CHECK_SCENE_ERR(HDR MAT("a234567890123456789012345678901x"), 4, "is too long");
    CHECK_OK(HDR MAT("a234567890123456789012345678901")); /* 31 bytes fit */
    CHECK_STR(sc.materials[0].name, "a234567890123456789012345678901");
    /* a mesh and a material may share a name; names may look like keywords */
    CHECK_OK(HDR "mesh material tri.obj\n" MAT("material") "object material material material\n");
    CHECK_EQ(sc.nobjects, 1);
    CHECK_SCENE_ERR(HDR "material\n", 4, "missing material name");
    CHECK_SCENE_ERR(HDR "mesh\n", 4, "missing mesh name");
    CHECK_SCENE_ERR(HDR "mesh t\n", 4, "missing file for mesh 't'");
    CHECK_SCENE_ERR(HDR "object\n", 4, "missing mesh name in 'object'");
#undef MAT
}

FX_TEST(parse_err_mesh_files)
{
    fx_load_fn none = NULL;
    /* OBJ errors carry the OBJ's name and line */
    check_err_at(__FILE__, __LINE__, parse(HDR "mesh b badidx.obj\n"), "badidx.obj", 5,
                 "vertex index 4 out of range (3 in the file)");
    /* the loader's own error (a file, no line) is reported at the mesh
     * statement, with the loader's file and message */
    {
        int rc = parse(HDR "\nmesh x missing.obj\n");
        CHECK_EQ(rc, -ENOENT);
        CHECK_STR(perr.file, "t.scene");
        CHECK_EQ(perr.line, 5);
        CHECK_STR(perr.message, "mesh 'x': missing.obj: no such file");
    }
    /* no loader */
    {
        int rc;
        fx_arena_init(&arena, arena_mem, sizeof arena_mem);
        rc = fx_scene_parse(&sc, HDR "mesh t tri.obj\n", strlen(HDR "mesh t tri.obj\n"),
                            "t.scene", none, NULL, &arena, &perr);
        CHECK_EQ(rc, -EINVAL);
        CHECK_EQ(perr.line, 4);
        CHECK(strstr(perr.message, "no loader") != NULL);
    }
}

/* A loader that fails without writing a message, or returns a positive code. */
static int silent_load(void *ctx, const char *path, const char **text, size_t *len,
                       fx_parse_error_t *err)
{
    (void)path;
    (void)text;
    (void)len;
    (void)err;
    return ctx ? 5 : -EIO;
}

FX_TEST(parse_err_silent_loader)
{
    static const char text[] = HDR "mesh t tri.obj\n";
    int rc;
    fx_arena_init(&arena, arena_mem, sizeof arena_mem);
    rc = fx_scene_parse(&sc, text, strlen(text), "t.scene", silent_load, NULL, &arena, &perr);
    CHECK_EQ(rc, -EIO);
    CHECK_STR(perr.file, "t.scene");
    CHECK_EQ(perr.line, 4);
    CHECK(strstr(perr.message, "cannot load mesh file 'tri.obj'") != NULL);
    fx_arena_init(&arena, arena_mem, sizeof arena_mem);
    rc = fx_scene_parse(&sc, text, strlen(text), "t.scene", silent_load, &rc, &arena, &perr);
    CHECK_EQ(rc, -EIO); /* a positive code is not success */
    CHECK(perr.message[0] != '\0');
}

FX_TEST(parse_err_message_shape)
{
    /* long and binary tokens are cut and made printable in messages */
    CHECK_SCENE_ERR(HDR "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\n", 4,
                    "unknown statement 'aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa...'");
    CHECK_SCENE_ERR(HDR "\x01\x7f\xc3\xa9\n", 4, "unknown statement '??\xc3\xa9'");
    /* the file name is kept (cut to fit) */
    {
        char name[400];
        memset(name, 'n', sizeof name - 1);
        name[sizeof name - 1] = '\0';
        fx_arena_init(&arena, arena_mem, sizeof arena_mem);
        CHECK_EQ(fx_scene_parse(&sc, "fixel 3", 7, name, mem_load, (void *)files, &arena, &perr),
                 -EINVAL);
        CHECK_EQ(strlen(perr.file), sizeof perr.file - 1);
        CHECK_EQ(perr.line, 1);
    }
}

FX_TEST(parse_scene_many_names_fast)
{
    /* 20000 materials, 2000 meshes, 20000 objects: name lookups are hashed */
    const int nm = 20000, nmesh = 2000;
    size_t cap = 4u << 20, n = 0;
    char *t = malloc(cap);
    memfile_t *mf = calloc((size_t)nmesh + 1, sizeof *mf);
    char (*paths)[16] = calloc((size_t)nmesh, sizeof *paths);
    clock_t t0;
    int rc;
    n += (size_t)snprintf(t + n, cap - n, "%s", HDR);
    for (int i = 0; i < nm; i++)
        n += (size_t)snprintf(t + n, cap - n,
                              "material mat%d ambient 0 0 0 diffuse 1 1 1 specular 0 0 0 "
                              "shininess 2\n", i);
    for (int i = 0; i < nmesh; i++) {
        snprintf(paths[i], sizeof paths[i], "m%d.obj", i);
        mf[i].path = paths[i];
        mf[i].text = tri_obj;
        n += (size_t)snprintf(t + n, cap - n, "mesh mesh%d m%d.obj\n", i, i);
    }
    for (int i = 0; i < nm; i++)
        n += (size_t)snprintf(t + n, cap - n, "object mesh%d material mat%d\n",
                              (i * 7) % nmesh, nm - 1 - i);
    t0 = clock();
    fx_arena_init(&arena, arena_mem, sizeof arena_mem);
    rc = fx_scene_parse(&sc, t, n, "big.scene", mem_load, mf, &arena, &perr);
    CHECK_MSG(rc == 0, "rc %d %s:%d: %s", rc, perr.file, perr.line, perr.message);
    CHECK_EQ(sc.nmaterials, nm);
    CHECK_EQ(sc.nmeshes, nmesh);
    CHECK_EQ(sc.nobjects, nm);
    if (rc == 0) {
        CHECK_EQ(sc.objects[5].mesh, 35);
        CHECK_EQ(sc.objects[5].material, nm - 6);
        CHECK_STR(sc.meshes[35].name, "mesh35");
    }
    CHECK_MSG((double)(clock() - t0) / CLOCKS_PER_SEC < 5.0, "slow");
    /* a duplicate among many is still found */
    n += (size_t)snprintf(t + n, cap - n, "material mat12345 ambient 0 0 0 diffuse 1 1 1 "
                                          "specular 0 0 0 shininess 2\n");
    fx_arena_init(&arena, arena_mem, sizeof arena_mem);
    check_err_at(__FILE__, __LINE__, fx_scene_parse(&sc, t, n, "big.scene", mem_load, mf,
                                                    &arena, &perr),
                 "big.scene", 3 + nm + nmesh + nm + 1, "duplicate material name 'mat12345'");
    free(t);
    free(mf);
    free(paths);
}

/* ------------------------------------------------------------------ */
/* Memory                                                              */
/* ------------------------------------------------------------------ */

static const char trio_like[] =
    HDR "material m ambient 0 0 0 diffuse 1 1 1 specular 0 0 0 shininess 2\n"
        "mesh a tri.obj\nmesh b quad.obj\nobject a material m\nobject b material m\n";

FX_TEST(parse_enomem_and_retry)
{
    static unsigned char buf[1 << 16];
    size_t need = 0;
    int rc = 0;
    for (size_t size = 0; size < sizeof buf - 64; size += 8) {
        fx_arena_t a;
        memset(buf, 0xA5, sizeof buf);
        fx_arena_init(&a, buf, size);
        memset(&perr, 0, sizeof perr);
        rc = fx_scene_parse(&sc, trio_like, strlen(trio_like), "t.scene", mem_load,
                            (void *)files, &a, &perr);
        {
            int intact = 1;
            for (size_t i = size; i < sizeof buf; i++)
                intact &= buf[i] == 0xA5;
            CHECK_MSG(intact, "arena of %zu bytes: wrote past its end", size);
            if (!intact)
                break;
        }
        if (rc == 0) {
            need = size;
            break;
        }
        CHECK_MSG(rc == -ENOMEM && perr.message[0] && strstr(perr.message, "out of memory"),
                  "size %zu: rc %d %s", size, rc, perr.message);
        if (rc != -ENOMEM)
            break;
    }
    CHECK_MSG(rc == 0, "rc %d: %s:%d: %s", rc, perr.file, perr.line, perr.message);
    if (rc)
        return;
    CHECK(need > 0);
    CHECK_EQ(sc.nmeshes, 2);
    CHECK_EQ(sc.meshes[1].ntris, 2);
    CHECK_EQ(fx_scene_validate(&sc), 0);
    /* the OBJ parser alone behaves the same */
    for (size_t size = 0;; size += 8) {
        fx_arena_t a;
        fx_mesh_t m;
        fx_arena_init(&a, buf, size);
        rc = fx_obj_parse(&m, quad_obj, strlen(quad_obj), "q.obj", &a, &perr);
        if (rc == 0) {
            CHECK_EQ(m.ntris, 2);
            CHECK(a.used <= size);
            break;
        }
        CHECK_EQ(rc, -ENOMEM);
        CHECK_STR(perr.file, "q.obj");
        if (rc != -ENOMEM || size > 4096)
            break;
    }
}

/* ------------------------------------------------------------------ */
/* OBJ                                                                 */
/* ------------------------------------------------------------------ */

static int tri_eq(const fx_mesh_t *m, uint32_t t, int a, int b, int c)
{
    return m->tris[3 * t] == a && m->tris[3 * t + 1] == b && m->tris[3 * t + 2] == c;
}

static int vec_eq(fx_vec3_t v, int32_t x, int32_t y, int32_t z)
{
    return v.x == x && v.y == y && v.z == z;
}

FX_TEST(parse_obj_face_forms)
{
    static const char text[] =
        "o thing\ng group\ns 1\nusemtl red\nmtllib x.mtl\n"
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\n"
        "vt 0 0\nvt 1 0\nvt 1 1 0\n"
        "vn 0 0 1\nvn 0 0 2\n"
        "f 1 2 3\n"          /* v */
        "f 1/1 3/2 4/3\n"    /* v/vt */
        "f 1//1 2//2 3//1\n" /* v//vn */
        "f 1/1/1 2/2/2 3/3/1\n" /* v/vt/vn: the same corners as the line before */
        "l 1 2\np 3\nvp 0.5\ncurv 0 1 1 2\nfoo bar baz\n";
    fx_mesh_t m;
    int rc = obj(&m, text);
    CHECK_MSG(rc == 0, "%s:%d: %s", perr.file, perr.line, perr.message);
    if (rc)
        return;
    CHECK_EQ(m.ntris, 4);
    CHECK_EQ(m.nverts, 7); /* 4 without normals, (1,n1) (2,n2) (3,n1) */
    CHECK(tri_eq(&m, 0, 0, 1, 2));
    CHECK(tri_eq(&m, 1, 0, 2, 3));
    CHECK(tri_eq(&m, 2, 4, 5, 6));
    CHECK(tri_eq(&m, 3, 4, 5, 6));
    CHECK(vec_eq(m.pos[3], 0, 65536, 0));
    CHECK(vec_eq(m.pos[5], 65536, 0, 0));
    /* given normals normalised, computed ones from the faces (all in z = 0, CCW: +z) */
    for (uint32_t i = 0; i < m.nverts; i++)
        CHECK_MSG(vec_eq(m.normal[i], 0, 0, 65536), "normal %u: %d %d %d", i, m.normal[i].x,
                  m.normal[i].y, m.normal[i].z);
    CHECK_EQ(m.name[0], '\0');
    /* checked once by the parser (fx_mesh_check), with its box */
    CHECK_EQ(m.checked, 1);
    CHECK(vec_eq(m.box_lo, 0, 0, 0) && vec_eq(m.box_hi, 65536, 65536, 0));
}

FX_TEST(parse_obj_negative_indices_and_polygons)
{
    static const char pos[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
                              "f 1 2 3 4 5\n";
    static const char neg[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
                              "f -5 -4 -3 -2 -1\n";
    static const char mixed[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 2 -1\nv 0 1 0\nf 1 -2 -1\n"
                                "vn 0 0 1\nf 1//-1 2//1 3//-1\n";
    fx_mesh_t m;
    CHECK_EQ(obj(&m, pos), 0);
    CHECK_EQ(m.ntris, 3); /* pentagon: fan of 3 from the first vertex */
    CHECK(tri_eq(&m, 0, 0, 1, 2));
    CHECK(tri_eq(&m, 1, 0, 2, 3));
    CHECK(tri_eq(&m, 2, 0, 3, 4));
    CHECK_EQ(obj(&m, neg), 0);
    CHECK_EQ(m.ntris, 3);
    CHECK(tri_eq(&m, 0, 0, 1, 2));
    CHECK(tri_eq(&m, 1, 0, 2, 3));
    CHECK(tri_eq(&m, 2, 0, 3, 4));
    CHECK(vec_eq(m.pos[4], -65536, 32768, 0));
    CHECK_EQ(obj(&m, mixed), 0);
    CHECK_EQ(m.ntris, 3);
    CHECK_EQ(m.nverts, 7);
    CHECK(tri_eq(&m, 0, 0, 1, 2));
    CHECK(tri_eq(&m, 1, 0, 2, 3)); /* -2 on line 6 is vertex 3 */
    CHECK(tri_eq(&m, 2, 4, 5, 6));
    /* a quad */
    CHECK_EQ(obj(&m, quad_obj), 0);
    CHECK_EQ(m.ntris, 2);
    CHECK(tri_eq(&m, 0, 0, 1, 2));
    CHECK(tri_eq(&m, 1, 0, 2, 3));
    CHECK(vec_eq(m.pos[0], -65536, 0, 65536)); /* v 4 comes first */
    for (uint32_t i = 0; i < m.nverts; i++)
        CHECK(vec_eq(m.normal[i], 0, 65536, 0)); /* 4 3 2 1 is CCW seen from +y */
}

FX_TEST(parse_obj_computed_normals_tetrahedron)
{
    static const char text[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                               "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    const double p[4][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    const int f[4][3] = { { 0, 2, 1 }, { 0, 1, 3 }, { 0, 3, 2 }, { 1, 2, 3 } };
    double want[4][3] = { { 0 } };
    fx_mesh_t m;
    CHECK_EQ(obj(&m, text), 0);
    CHECK_EQ(m.nverts, 4);
    CHECK_EQ(m.ntris, 4);
    for (int i = 0; i < 4; i++) {
        const double *a = p[f[i][0]], *b = p[f[i][1]], *c = p[f[i][2]];
        double e1[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
        double e2[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
        double n[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                        e1[0] * e2[1] - e1[1] * e2[0] };
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++)
                want[f[i][k]][j] += n[j];
    }
    for (uint32_t o = 0; o < m.nverts; o++) {
        /* output vertices come in order of first use: find the input one */
        int v = -1;
        double l;
        for (int i = 0; i < 4; i++)
            if (m.pos[o].x == q(p[i][0]) && m.pos[o].y == q(p[i][1]) && m.pos[o].z == q(p[i][2]))
                v = i;
        CHECK(v >= 0);
        if (v < 0)
            continue;
        l = sqrt(want[v][0] * want[v][0] + want[v][1] * want[v][1] + want[v][2] * want[v][2]);
        CHECK_NEAR(m.normal[o].x, want[v][0] / l * 65536.0, 1.0);
        CHECK_NEAR(m.normal[o].y, want[v][1] / l * 65536.0, 1.0);
        CHECK_NEAR(m.normal[o].z, want[v][2] / l * 65536.0, 1.0);
    }
    /* the origin corner: three faces pointing -x, -y, -z with area 1/2, the
     * slanted face does not use it: (-1,-1,-1)/sqrt(3) */
    CHECK(vec_eq(m.normal[0], -37837, -37837, -37837));
    /* (0,0,1), output 3: faces -y and -x (cross products of length 1) and the
     * slanted one (1,1,1): the sum is exactly +z */
    CHECK(vec_eq(m.pos[3], 0, 0, 65536));
    CHECK(vec_eq(m.normal[3], 0, 0, 65536));
}

FX_TEST(parse_obj_computed_normals_cube_quads)
{
    /* 8 shared corners, 6 CCW quads: each corner's normal is (+-1,+-1,+-1)/sqrt(3)
     * whatever its place in the fans, because whole faces are weighted */
    static const char text[] =
        "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
        "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    fx_mesh_t m;
    CHECK_EQ(obj(&m, text), 0);
    CHECK_EQ(m.nverts, 8);
    CHECK_EQ(m.ntris, 12);
    for (uint32_t i = 0; i < m.nverts; i++) {
        fx_vec3_t p = m.pos[i], n = m.normal[i];
        CHECK_MSG(n.x == (p.x > 0 ? 37837 : -37837) && n.y == (p.y > 0 ? 37837 : -37837) &&
                      n.z == (p.z > 0 ? 37837 : -37837),
                  "vertex %u: normal %d %d %d", i, n.x, n.y, n.z);
    }
}

FX_TEST(parse_obj_normal_edge_cases)
{
    fx_mesh_t m;
    /* a degenerate face alone: documented fallback +y */
    CHECK_EQ(obj(&m, "v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n"), 0);
    for (uint32_t i = 0; i < m.nverts; i++)
        CHECK(vec_eq(m.normal[i], 0, 65536, 0));
    /* a zero vn is treated as no normal: the corner gets the computed one */
    CHECK_EQ(obj(&m, "v 0 0 0\nv 1 0 0\nv 0 0 -1\nvn 0 0 0\nf 1//1 2//1 3//1\n"), 0);
    CHECK_EQ(m.nverts, 3);
    for (uint32_t i = 0; i < m.nverts; i++)
        CHECK(vec_eq(m.normal[i], 0, 65536, 0));
    /* the same when the zero vn comes after the face that names it (found
     * by fuzzing: the zero test ran before the vn line was read) */
    CHECK_EQ(obj(&m, "v 0 0 0\nv 1 0 0\nv 0 0 -1\nf 1//1 2//1 3//2\nvn 0 0 0\nvn 0 1 0\n"), 0);
    CHECK_EQ(m.nverts, 3);
    for (uint32_t i = 0; i < m.nverts; i++)
        CHECK(vec_eq(m.normal[i], 0, 65536, 0));
    /* given normals are normalised, in any length and direction */
    CHECK_EQ(obj(&m, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 3 0 4\nvn 0 -0.001 0\nvn 1 1 1\n"
                     "f 1//1 2//2 3//3\n"),
             0);
    CHECK(vec_eq(m.normal[0], 39322, 0, 52429));
    CHECK(vec_eq(m.normal[1], 0, -65536, 0));
    CHECK(vec_eq(m.normal[2], 37837, 37837, 37837));
    /* huge coordinates do not overflow the area sums */
    CHECK_EQ(obj(&m, "v -32767 -32767 0\nv 32767 -32767 0\nv 32767 32767 0\nv -32767 32767 0\n"
                     "f 1 2 3 4\nf 1 2 3\nf 1 3 4\n"),
             0);
    for (uint32_t i = 0; i < m.nverts; i++)
        CHECK(vec_eq(m.normal[i], 0, 0, 65536));
    /* forward references are accepted */
    CHECK_EQ(obj(&m, "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"), 0);
    CHECK_EQ(m.ntris, 1);
    /* vertex colours (x y z r g b) are accepted and ignored; CRLF, no final newline */
    CHECK_EQ(obj(&m, "v 0 0 0 1 0 0\r\nv 1 0 0 0 1 0\r\nv 0 1 0 0 0 1\r\nf 1 2 3"), 0);
    CHECK_EQ(m.ntris, 1);
    CHECK(vec_eq(m.pos[1], 65536, 0, 0));
    for (uint32_t i = 0; i < m.nverts; i++)
        CHECK_NEAR(vlen(m.normal[i]), 1.0, 2.0 / 65536);
}

FX_TEST(parse_obj_errors)
{
#define V3 "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
    CHECK_OBJ_ERR(V3 "f 1 2 0\n", 4, "vertex index 0 in '0' (indices start at 1)");
    CHECK_OBJ_ERR(V3 "f 1 2 4\n", 4, "vertex index 4 out of range (3 in the file)");
    CHECK_OBJ_ERR(V3 "f 1 2 -4\n", 4, "vertex index -4 out of range (3 defined before this line)");
    CHECK_OBJ_ERR("v 0 0 0\nf -1 -2 -3\nv 1 0 0\nv 0 1 0\n", 2, "vertex index -2 out of range");
    CHECK_OBJ_ERR(V3 "vn 0 0 1\nf 1//1 2//2 3//1\n", 5, "normal index 2 out of range (1 in the file)");
    CHECK_OBJ_ERR(V3 "vn 0 0 1\nf 1//1 2//0 3//1\n", 5, "normal index 0");
    CHECK_OBJ_ERR(V3 "vn 0 0 1\nf 1//-2 2//1 3//1\n", 5, "normal index -2 out of range");
    CHECK_OBJ_ERR(V3 "vt 0 0\nf 1/1 2/2 3/1\n", 5, "texture index 2 out of range (1 in the file)");
    CHECK_OBJ_ERR(V3 "f 1/1 2/1 3/1\n", 4, "texture index 1 out of range (0 in the file)");
    CHECK_OBJ_ERR(V3 "f 1/ 2 3\n", 4, "bad face vertex '1/'");
    CHECK_OBJ_ERR(V3 "vn 0 0 1\nf 1// 2 3\n", 5, "bad face vertex '1//'");
    CHECK_OBJ_ERR(V3 "f /1 2 3\n", 4, "bad face vertex '/1'");
    CHECK_OBJ_ERR(V3 "f 1/1/1/1 2 3\n", 4, "bad face vertex '1/1/1/1'");
    CHECK_OBJ_ERR(V3 "f 1 2 x\n", 4, "bad vertex index 'x'");
    CHECK_OBJ_ERR(V3 "f 1 2 3.0\n", 4, "bad vertex index '3.0'");
    CHECK_OBJ_ERR(V3 "f 1 +2 3\n", 4, "bad vertex index '+2'");
    CHECK_OBJ_ERR(V3 "f 1 2 99999999999999999999999\n", 4, "out of range");
    CHECK_OBJ_ERR(V3 "f 1 2\n", 4, "face needs at least 3 vertices, got 2");
    CHECK_OBJ_ERR(V3 "f\n", 4, "face needs at least 3 vertices, got 0");
    CHECK_OBJ_ERR(V3, 0, "no faces");
    CHECK_OBJ_ERR("", 0, "no faces");
    CHECK_OBJ_ERR("# nothing\no x\n", 0, "no faces");
    CHECK_OBJ_ERR("v 0 0\n", 1, "'v' takes x y z [w], got 2 numbers");
    CHECK_OBJ_ERR("v 0 0 0 1 1\n", 1, "'v' takes x y z [w], got 5 numbers");
    CHECK_OBJ_ERR("v 0 0 0 1 1 1 1\n", 1, "too many values for 'v'");
    CHECK_OBJ_ERR("v 0 0 abc\n", 1, "bad number 'abc' in 'v'");
    CHECK_OBJ_ERR("v 0 0 1e\n", 1, "bad number '1e' in 'v'");
    CHECK_OBJ_ERR("\n\nv 0 0 40000\n", 3, "'v' value 40000 is out of range");
    CHECK_OBJ_ERR(V3 "vn 0 1\n", 4, "'vn' takes x y z, got 2 numbers");
    CHECK_OBJ_ERR(V3 "vn 0 nan 1\n", 4, "bad number 'nan' in 'vn'");
    {
        static const char with_nul[] = V3 "f 1 2 3\0\n";
        fx_mesh_t m;
        fx_arena_init(&arena, arena_mem, sizeof arena_mem);
        check_err_at(__FILE__, __LINE__,
                     fx_obj_parse(&m, with_nul, sizeof with_nul - 1, "m.obj", &arena, &perr),
                     "m.obj", 4, "NUL byte");
    }
    {
        char *long_text = malloc(10000);
        fx_mesh_t m;
        size_t n = (size_t)snprintf(long_text, 10000, V3 "f 1 2 3 ");
        memset(long_text + n, '3', 5000);
        long_text[n + 5000] = '\0';
        check_err_at(__FILE__, __LINE__, obj(&m, long_text), "m.obj", 4, "line longer than");
        free(long_text);
    }
#undef V3
}

/* Build an OBJ of nv vertices on a line and faces (3k+1, 3k+2, 3k+3). */
static char *many_vertices_obj(int nv, size_t *len)
{
    size_t cap = (size_t)nv * 40 + 64, n = 0;
    char *t = malloc(cap);
    for (int i = 0; i < nv; i++)
        n += (size_t)snprintf(t + n, cap - n, "v %d %d 0\n", i % 1000, i / 1000);
    for (int i = 0; i + 2 < nv; i += 3)
        n += (size_t)snprintf(t + n, cap - n, "f %d %d %d\n", i + 1, i + 2, i + 3);
    *len = n;
    return t;
}

FX_TEST(parse_obj_vertex_limit)
{
    size_t len;
    fx_mesh_t m;
    char *t = many_vertices_obj(65535, &len);
    fx_arena_init(&arena, arena_mem, sizeof arena_mem);
    CHECK_EQ(fx_obj_parse(&m, t, len, "big.obj", &arena, &perr), 0);
    CHECK_EQ(m.nverts, 65535);
    CHECK_EQ(m.ntris, 21845);
    free(t);
    /* 65538 vertices: vertex 65536 is on face 21845 (0-based), line 65538 + 21845 */
    t = many_vertices_obj(65538, &len);
    fx_arena_init(&arena, arena_mem, sizeof arena_mem);
    check_err_at(__FILE__, __LINE__, fx_obj_parse(&m, t, len, "big.obj", &arena, &perr),
                 "big.obj", 65538 + 21845 + 1, "more than 65535 vertices");
    free(t);
}

FX_TEST(parse_obj_large_grid_fast)
{
    /* 200 x 200 grid: 40000 v and 79202 f lines, ~120k lines */
    const int g = 200;
    size_t cap = 8u << 20, n = 0;
    char *t = malloc(cap);
    fx_mesh_t m;
    clock_t t0;
    double secs;
    int rc;
    for (int z = 0; z < g; z++)
        for (int x = 0; x < g; x++)
            n += (size_t)snprintf(t + n, cap - n, "v %d.%02d 0 %d.5\n", x - 100, z % 100, z - 100);
    for (int z = 0; z + 1 < g; z++)
        for (int x = 0; x + 1 < g; x++) {
            int a = z * g + x + 1, b = a + 1, c = a + g, d = c + 1;
            /* CCW seen from +y: a, c, d and a, d, b */
            n += (size_t)snprintf(t + n, cap - n, "f %d %d %d\nf %d %d %d\n", a, c, d, a, d, b);
        }
    t0 = clock();
    fx_arena_init(&arena, arena_mem, sizeof arena_mem);
    rc = fx_obj_parse(&m, t, n, "grid.obj", &arena, &perr);
    secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
    CHECK_MSG(rc == 0, "%s:%d: %s", perr.file, perr.line, perr.message);
    CHECK_EQ(m.nverts, (uint32_t)(g * g));
    CHECK_EQ(m.ntris, (uint32_t)(2 * (g - 1) * (g - 1)));
    if (rc == 0)
        for (uint32_t i = 0; i < m.nverts; i += 97)
            CHECK_MSG(vec_eq(m.normal[i], 0, 65536, 0), "vertex %u: %d %d %d", i,
                      m.normal[i].x, m.normal[i].y, m.normal[i].z);
    CHECK_MSG(secs < 5.0, "120k-line OBJ took %.2f s", secs);
    free(t);
}

/* ------------------------------------------------------------------ */
/* The peer scenes                                                     */
/* ------------------------------------------------------------------ */

static int parse_scene_file(const char *name, dir_loader_t *dl)
{
    char path[512];
    size_t len = 0;
    char *text;
    int rc;
    snprintf(path, sizeof path, "%s/%s", dl->dir, name);
    text = read_file(path, &len);
    if (!text) {
        fx_test_fail(__FILE__, __LINE__, "cannot read %s", path);
        return -ENOENT;
    }
    fx_arena_init(&arena, arena_mem, sizeof arena_mem);
    rc = fx_scene_parse(&sc, text, len, path, dir_load, dl, &arena, &perr);
    free(text);
    return rc;
}

static void check_meshes_sane(void)
{
    for (int i = 0; i < sc.nmeshes; i++) {
        const fx_mesh_t *m = &sc.meshes[i];
        int bad = 0;
        for (uint32_t v = 0; v < m->nverts; v++)
            bad += fabs(vlen(m->normal[v]) - 1.0) > 2.0 / 65536;
        for (uint32_t t = 0; t < 3 * m->ntris; t++)
            bad += m->tris[t] >= m->nverts;
        CHECK_MSG(bad == 0, "mesh %s: %d bad normals or indices", m->name, bad);
    }
}

FX_TEST(parse_peer_scenes)
{
    char dir[400];
    dir_loader_t dl = { dir, { NULL }, 0 };
    int rc;
    snprintf(dir, sizeof dir, "%s/data/peer", fx_test_dir);

    rc = parse_scene_file("sphere.scene", &dl);
    CHECK_MSG(rc == 0, "%s:%d: %s", perr.file, perr.line, perr.message);
    dir_free(&dl);
    if (rc == 0) {
        CHECK_EQ(sc.width, 240);
        CHECK_EQ(sc.height, 240);
        CHECK_EQ(sc.background.r, 6160);
        CHECK_EQ(sc.background.g, q(0.11));
        CHECK_EQ(sc.camera.eye.y, q(1.5));
        CHECK_EQ(sc.camera.fov_deg, 90 * 65536);
        CHECK_EQ(sc.camera.near_z, 16384);
        CHECK_EQ(sc.ambient.b, q(0.188));
        CHECK_EQ(sc.nlights, 1);
        CHECK_EQ(sc.lights[0].type, FX_LIGHT_POINT);
        CHECK_EQ(sc.lights[0].pos.x, -2 * 65536);
        CHECK_EQ(sc.lights[0].kl, q(0.05));
        CHECK_EQ(sc.lights[0].kq, q(0.02));
        CHECK_EQ(sc.nmaterials, 1);
        CHECK_EQ(sc.materials[0].shininess, 16 * 65536);
        CHECK_EQ(sc.nmeshes, 1);
        CHECK_EQ(sc.meshes[0].ntris, 720);
        CHECK_EQ(sc.meshes[0].nverts, 362);
        CHECK_EQ(sc.nobjects, 1);
        CHECK_EQ(sc.objects[0].translate.y, 65536);
        check_meshes_sane();
    }

    rc = parse_scene_file("trio.scene", &dl);
    CHECK_MSG(rc == 0, "%s:%d: %s", perr.file, perr.line, perr.message);
    dir_free(&dl);
    if (rc == 0) {
        uint32_t tris = 0;
        CHECK_EQ(sc.nmaterials, 3);
        CHECK_EQ(sc.nmeshes, 3);
        CHECK_EQ(sc.nobjects, 3);
        for (int i = 0; i < sc.nobjects; i++)
            tris += sc.meshes[sc.objects[i].mesh].ntris;
        CHECK_EQ(tris, 860);
        CHECK_STR(sc.meshes[1].name, "cube");
        CHECK_EQ(sc.meshes[1].nverts, 24);
        CHECK_EQ(sc.meshes[2].nverts, 81);
        CHECK_EQ(sc.objects[1].material, 1);
        CHECK_EQ(sc.objects[1].translate.z, -32768);
        CHECK_EQ(sc.objects[2].mesh, 2);
        CHECK_EQ(fx_scene_validate(&sc), 0);
        check_meshes_sane();
    }
}

/* ------------------------------------------------------------------ */
/* Robustness                                                          */
/* ------------------------------------------------------------------ */

static const char fuzz_scene[] =
    "fixel 1\nsize 32 24\nbackground 0.1 0.2 0.3\n"
    "camera eye 0 1 4 target 0 0 0 up 0 1 0 fov 60 near 0.5 far 50\n"
    "ambient 0.1 0.1 0.1\n"
    "light spot pos 0 4 0 dir 0 -1 0 cutoff 40 exponent 2 diffuse 1 1 1 specular 1 1 1 "
    "atten 1 0.1 0 shadow\n"
    "light directional dir -1 -1 -1 diffuse 0.5 0.5 0.5 specular 0 0 0\n"
    "material m ambient 0.2 0.2 0.2 diffuse 0.8 0.8 0.8 specular 1 1 1 shininess 32\n"
    "mesh c f.obj\n"
    "object c material m shading phong scale 1 2 1 rotate 0 45 0 translate 0 0.5 0\n"
    "shadows buffer 128 bias 0.02\nspecular phong\n";

static const char fuzz_obj_base[] =
    "# cube\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\n"
    "v -1 1 1\nvt 0 0\nvt 1 1\nvn 0 0 -1\nvn 0 0 1\nf 1/1/1 4/2/1 3/1/1 2/2/1\n"
    "f 5//2 6//2 7//2 8//2\nf 1 2 6 5\nf -7 -6 -2 -3\nf 3 4 8 7\nf 4/1 1/2 5/1 8/2\n";

static uint32_t rng = 0x12345678u;
static uint32_t rnd(uint32_t n)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng % n;
}

static void mutate(char *buf, size_t *len, size_t cap)
{
    static const char alphabet[] = "0123456789 -+.eE#/\n\r\t\0xfvn";
    int edits = 1 + (int)rnd(4);
    for (int e = 0; e < edits; e++) {
        size_t at = *len ? rnd((uint32_t)*len) : 0;
        char c = rnd(4) ? alphabet[rnd(sizeof alphabet - 1)] : (char)rnd(256);
        switch (rnd(3)) {
        case 0:
            if (*len)
                buf[at] = c;
            break;
        case 1:
            if (*len + 1 < cap) {
                memmove(buf + at + 1, buf + at, *len - at);
                buf[at] = c;
                (*len)++;
            }
            break;
        default:
            if (*len) {
                memmove(buf + at, buf + at + 1, *len - at - 1);
                (*len)--;
            }
            break;
        }
    }
}

/* Parse exactly len bytes from a malloc'd copy, so ASan sees any overread. */
static int fuzz_one(const char *scene, size_t slen, const char *objt, size_t olen, int *bad)
{
    char *s = malloc(slen ? slen : 1), *o = malloc(olen ? olen : 1);
    memfile_t f[2] = { { "f.obj", o, 0 }, { NULL, NULL, 0 } };
    int rc;
    memcpy(s, scene, slen);
    memcpy(o, objt, olen);
    /* mem_load uses strlen when len == 0: give the exact length instead */
    f[0].len = olen;
    if (olen == 0)
        f[0].text = "";
    fx_arena_init(&arena, arena_mem, 1u << 20);
    memset(&perr, 0, sizeof perr);
    rc = fx_scene_parse(&sc, s, slen, "fuzz.scene", mem_load, f, &arena, &perr);
    if (!(rc == 0 || (rc < 0 && perr.message[0] != '\0' && perr.line >= 0)))
        (*bad)++;
    if (rc == 0 && fx_scene_validate(&sc) != 0)
        (*bad)++;
    free(s);
    free(o);
    return rc;
}

FX_TEST(parse_fuzz_truncated_and_mutated)
{
    size_t slen = strlen(fuzz_scene), olen = strlen(fuzz_obj_base);
    char sbuf[sizeof fuzz_scene + 64], obuf[sizeof fuzz_obj_base + 64];
    int bad = 0, ok = 0;

    CHECK_EQ(fuzz_one(fuzz_scene, slen, fuzz_obj_base, olen, &bad), 0);
    for (size_t n = 0; n <= slen; n++)
        ok += fuzz_one(fuzz_scene, n, fuzz_obj_base, olen, &bad) == 0;
    for (size_t n = 0; n <= olen; n++)
        ok += fuzz_one(fuzz_scene, slen, fuzz_obj_base, n, &bad) == 0;
    for (int i = 0; i < 3000; i++) {
        size_t sl = slen, ol = olen;
        memcpy(sbuf, fuzz_scene, slen);
        memcpy(obuf, fuzz_obj_base, olen);
        if (i % 2)
            mutate(sbuf, &sl, sizeof sbuf);
        else
            mutate(obuf, &ol, sizeof obuf);
        ok += fuzz_one(sbuf, sl, obuf, ol, &bad) == 0;
    }
    CHECK_EQ(bad, 0);
    CHECK(ok > 0); /* some mutations (in comments, digits) still parse */
    /* the OBJ parser alone on random bytes */
    for (int i = 0; i < 500; i++) {
        size_t n = rnd(200);
        char *t = malloc(n ? n : 1);
        fx_mesh_t m;
        int rc;
        for (size_t k = 0; k < n; k++)
            t[k] = rnd(3) ? "vf 0123/-.\n"[rnd(11)] : (char)rnd(256);
        fx_arena_init(&arena, arena_mem, 1u << 20);
        rc = fx_obj_parse(&m, t, n, "r.obj", &arena, &perr);
        CHECK_MSG(rc == 0 || (rc < 0 && perr.message[0]), "rc %d", rc);
        free(t);
    }
}
