/*
 * Loading a scene file from disk for the host tools (see load.h).
 */
#include "load.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SIM_TEXT_MAX ((size_t)1 << 28)  /* 256 MB per file: far beyond any scene or mesh */
#define ARENA_SLACK ((size_t)64 << 10)

/* Read a whole file; returns 0 or a negative errno code. */
static int read_text(const char *path, char **text, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -errno;
    char *buf = NULL;
    size_t n = 0, cap = 0;
    int rc = 0;
    for (;;) {
        if (cap - n < 65536 + 1) {
            size_t ncap = cap ? 2 * cap : 65536 + 1;
            char *p = realloc(buf, ncap);
            if (!p) {
                rc = -ENOMEM;
                break;
            }
            buf = p;
            cap = ncap;
        }
        errno = 0;
        size_t k = fread(buf + n, 1, cap - n - 1, f);
        n += k;
        if (n > SIM_TEXT_MAX) {
            rc = -EFBIG;
            break;
        }
        if (k == 0) {
            if (ferror(f))
                rc = errno ? -errno : -EIO;
            break;
        }
    }
    fclose(f);
    if (rc != 0) {
        free(buf);
        return rc;
    }
    buf[n] = '\0';
    *text = buf;
    *len = n;
    return 0;
}

/* Add a text to mem, taking ownership of path, name and text. */
static int mem_add_text(sim_scene_mem_t *mem, char *path, char *name, char *text, size_t len)
{
    if (mem->ntexts == mem->texts_cap) {
        size_t ncap = mem->texts_cap ? 2 * mem->texts_cap : 8;
        sim_text_t *t = realloc(mem->texts, ncap * sizeof *t);
        if (!t)
            return -ENOMEM;
        mem->texts = t;
        mem->texts_cap = ncap;
    }
    mem->texts[mem->ntexts].path = path;
    mem->texts[mem->ntexts].name = name;
    mem->texts[mem->ntexts].text = text;
    mem->texts[mem->ntexts].len = len;
    mem->ntexts++;
    mem->text_bytes += len;
    return 0;
}

static char *str_join(const char *a, size_t alen, const char *b)
{
    size_t blen = strlen(b);
    char *s = malloc(alen + blen + 1);
    if (!s)
        return NULL;
    memcpy(s, a, alen);
    memcpy(s + alen, b, blen + 1);
    return s;
}

typedef struct load_ctx {
    sim_scene_mem_t *mem;
    const char *dir;        /* the scene path up to and including its last '/' */
    size_t dirlen;          /* 0: the scene is in the current directory */
    int loader_failed;      /* the last parse failed in the loader, not the parser */
} load_ctx_t;

static void set_error(fx_parse_error_t *err, const char *file, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void set_error(fx_parse_error_t *err, const char *file, const char *fmt, ...)
{
    va_list ap;
    snprintf(err->file, sizeof err->file, "%s", file);
    err->line = 0;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
}

/* fx_load_fn: mesh paths are relative to the scene's directory. Files are
 * read once and kept in mem, so a retry with a larger arena (or a second
 * mesh statement naming the same file) does not read them again. */
static int load_mesh(void *vctx, const char *path, const char **text, size_t *len,
                     fx_parse_error_t *err)
{
    load_ctx_t *ctx = vctx;
    sim_scene_mem_t *mem = ctx->mem;
    char *full = path[0] == '/' ? str_join("", 0, path) : str_join(ctx->dir, ctx->dirlen, path);
    if (!full) {
        ctx->loader_failed = 1;
        set_error(err, path, "out of memory");
        return -ENOMEM;
    }
    for (size_t i = 1; i < mem->ntexts; i++) {
        if (strcmp(mem->texts[i].path, full) == 0) {
            free(full);
            *text = mem->texts[i].text;
            *len = mem->texts[i].len;
            return 0;
        }
    }
    char *t = NULL, *name = str_join("", 0, path);
    size_t n;
    int rc = name ? read_text(full, &t, &n) : -ENOMEM;
    if (rc == 0)
        rc = mem_add_text(mem, full, name, t, n);
    if (rc != 0) {
        ctx->loader_failed = 1;
        set_error(err, full, "%s", rc == -EFBIG ? "file too large" : strerror(-rc));
        free(full);
        free(name);
        free(t);
        return rc;
    }
    *text = t;
    *len = n;
    return 0;
}

static void format_error(char *errbuf, size_t errlen, const char *file, int line,
                         const char *message)
{
    if (!errbuf || errlen == 0)
        return;
    if (line > 0)
        snprintf(errbuf, errlen, "%s:%d: %s", file, line, message);
    else
        snprintf(errbuf, errlen, "%s: %s", file, message);
}

void sim_scene_free(sim_scene_mem_t *mem)
{
    if (!mem)
        return;
    free(mem->arena);
    for (size_t i = 0; i < mem->ntexts; i++) {
        free(mem->texts[i].path);
        free(mem->texts[i].name);
        free(mem->texts[i].text);
    }
    free(mem->texts);
    memset(mem, 0, sizeof *mem);
}

/* a * 8 + 64 KB, saturated */
static size_t default_arena(size_t text_bytes)
{
    if (text_bytes > (SIM_ARENA_MAX - ARENA_SLACK) / 8)
        return SIM_ARENA_MAX;
    return 8 * text_bytes + ARENA_SLACK;
}

int sim_load_scene_ex(const char *path, fx_scene_t *scene, sim_scene_mem_t *mem,
                      size_t first_arena, char *errbuf, size_t errlen)
{
    if (errbuf && errlen)
        errbuf[0] = '\0';
    if (!path || !scene || !mem) {
        format_error(errbuf, errlen, "sim_load_scene", 0, "NULL argument");
        return -EINVAL;
    }
    memset(mem, 0, sizeof *mem);

    char *text, *pcopy = str_join("", 0, path);
    size_t len;
    int rc = pcopy ? read_text(path, &text, &len) : -ENOMEM;
    if (rc == 0 && (rc = mem_add_text(mem, pcopy, NULL, text, len)) != 0)
        free(text);
    if (rc != 0) {
        free(pcopy);
        format_error(errbuf, errlen, path, 0,
                     rc == -EFBIG ? "file too large" : strerror(-rc));
        sim_scene_free(mem);
        return rc;
    }

    const char *slash = strrchr(path, '/');
    load_ctx_t ctx = {mem, path, slash ? (size_t)(slash - path) + 1 : 0, 0};
    fx_parse_error_t perr;
    size_t size = first_arena ? first_arena : default_arena(len);
    for (;;) {
        void *arena = malloc(size);
        if (!arena) {
            memset(&perr, 0, sizeof perr);
            rc = -ENOMEM;
            break;
        }
        fx_arena_t a;
        fx_arena_init(&a, arena, size);
        memset(&perr, 0, sizeof perr);
        ctx.loader_failed = 0;
        rc = fx_scene_parse(scene, mem->texts[0].text, mem->texts[0].len, path, load_mesh, &ctx,
                            &a, &perr);
        if (rc == 0) {
            mem->arena = arena;
            mem->arena_size = size;
            mem->arena_used = a.used;
            return 0;
        }
        free(arena);
        if (rc != -ENOMEM || ctx.loader_failed || size >= SIM_ARENA_MAX)
            break;
        /* at least double; at once to the default rule when the meshes
         * read meanwhile make that larger */
        size_t next = size > SIM_ARENA_MAX / 2 ? SIM_ARENA_MAX : 2 * size;
        size_t want = default_arena(mem->text_bytes);
        size = next > want ? next : want;
    }

    /* The parser names a mesh file by the path written in the scene: name
     * it as opened instead, directory included. */
    const char *file = perr.file[0] ? perr.file : path;
    for (size_t i = 1; i < mem->ntexts; i++) {
        if (mem->texts[i].name && strcmp(mem->texts[i].name, file) == 0) {
            file = mem->texts[i].path;
            break;
        }
    }
    char other[64];
    const char *msg = perr.message;
    if (!msg[0]) {
        /* the parser gave no message: say what we know */
        if (rc == -ENOMEM)
            msg = "out of memory";
        else if (rc < 0)
            msg = strerror(-rc);
        else
            msg = (snprintf(other, sizeof other, "parser returned %d without a message", rc),
                   other);
    }
    format_error(errbuf, errlen, file, perr.line, msg);
    sim_scene_free(mem);
    return rc < 0 ? rc : -EINVAL;
}

int sim_load_scene(const char *path, fx_scene_t *scene, sim_scene_mem_t *mem, char *errbuf,
                   size_t errlen)
{
    return sim_load_scene_ex(path, scene, mem, 0, errbuf, errlen);
}
