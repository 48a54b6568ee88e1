/*
 * fixel-ref: scene and OBJ reader (see ref_scene.h for the conventions).
 */
#include "ref_scene.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A line's tokens are bounded only by memory (OBJ polygons may be long);
 * INT_MAX / 2 keeps token counts and indices in int. */
#define MAX_TOKENS (INT_MAX / 2)

typedef struct parser {
    const char *file;
    long line;
    ref_error_t *err;
    char **tok;             /* tokens of the current line */
    int ntok;
    size_t cap;
} parser_t;

static int fail(parser_t *p, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(parser_t *p, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (p->line > 0)
        snprintf(p->err->message, sizeof p->err->message, "%s:%ld: %s", p->file, p->line, msg);
    else
        snprintf(p->err->message, sizeof p->err->message, "%s: %s", p->file, msg);
    return -1;
}

/* ---- dynamic arrays ---------------------------------------------------- */

/* Returns ptr grown to hold at least need elements (cap updated), or NULL
 * with ptr and cap untouched when the size overflows or memory runs out. */
static void *grow_array(void *ptr, size_t *cap, size_t need, size_t elem)
{
    size_t ncap;
    void *np;

    if (need <= *cap)
        return ptr;
    ncap = *cap ? *cap : 16;
    while (ncap < need) {
        if (ncap > SIZE_MAX / 2)
            return NULL;
        ncap *= 2;
    }
    if (ncap > SIZE_MAX / elem)
        return NULL;
    np = realloc(ptr, ncap * elem);
    if (!np)
        return NULL;
    *cap = ncap;
    return np;
}

static char *dup_string(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* ---- lexing ------------------------------------------------------------ */

static int is_sep(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

/* Split line (len bytes as read) into p->tok; drops the comment. */
static int tokenize(parser_t *p, char *line, size_t len)
{
    char *s, *hash;

    p->ntok = 0;
    if (memchr(line, '\0', len))
        return fail(p, "NUL byte in line");
    hash = strchr(line, '#');
    if (hash)
        *hash = '\0';
    s = line;
    for (;;) {
        while (is_sep(*s))
            s++;
        if (!*s)
            break;
        if (p->ntok == MAX_TOKENS)
            return fail(p, "too many tokens on one line");
        if ((size_t)p->ntok == p->cap) {
            void *np = grow_array(p->tok, &p->cap, p->cap + 1, sizeof *p->tok);
            if (!np)
                return fail(p, "out of memory");
            p->tok = np;
        }
        p->tok[p->ntok++] = s;
        while (*s && !is_sep(*s))
            s++;
        if (*s)
            *s++ = '\0';
    }
    return 0;
}

/* 0: ok; -1: not a decimal number; -2: does not fit a double. */
static int parse_decimal(const char *s, double *out)
{
    const char *q = s;
    char *end;
    int digits = 0;
    double v;

    if (*q == '+' || *q == '-')
        q++;
    while (isdigit((unsigned char)*q)) {
        q++;
        digits++;
    }
    if (*q == '.') {
        q++;
        while (isdigit((unsigned char)*q)) {
            q++;
            digits++;
        }
    }
    if (!digits)
        return -1;
    if (*q == 'e' || *q == 'E') {
        int ed = 0;
        q++;
        if (*q == '+' || *q == '-')
            q++;
        while (isdigit((unsigned char)*q)) {
            q++;
            ed++;
        }
        if (!ed)
            return -1;
    }
    if (*q)
        return -1;
    errno = 0;
    v = strtod(s, &end);
    if (end != q)
        return -1;
    if (!isfinite(v))
        return -2;
    *out = v; /* underflow to 0 or a subnormal is accepted */
    return 0;
}

/* 0: ok; -1: not an integer; -2: out of long's range. */
static int parse_integer(const char *s, long *out)
{
    const char *q = s;
    char *end;
    long v;

    if (*q == '+' || *q == '-')
        q++;
    if (!isdigit((unsigned char)*q))
        return -1;
    while (isdigit((unsigned char)*q))
        q++;
    if (*q)
        return -1;
    errno = 0;
    v = strtol(s, &end, 10);
    if (errno == ERANGE)
        return -2;
    *out = v;
    return 0;
}

static int is_number(const char *s)
{
    double d;
    return parse_decimal(s, &d) == 0;
}

/* ---- typed values ------------------------------------------------------ */

static int get_num(parser_t *p, int i, const char *what, double *out)
{
    int r;
    if (i >= p->ntok)
        return fail(p, "%s: missing value", what);
    r = parse_decimal(p->tok[i], out);
    if (r == -1)
        return fail(p, "%s: '%s' is not a number", what, p->tok[i]);
    if (r == -2)
        return fail(p, "%s: %s is out of range", what, p->tok[i]);
    return 0;
}

/* A number in [lo, hi]; lo_open/hi_open make that end exclusive. */
static int get_num_in(parser_t *p, int i, const char *what, double lo, int lo_open, double hi,
                      int hi_open, double *out)
{
    double v;
    if (get_num(p, i, what, &v))
        return -1;
    if ((lo_open ? !(v > lo) : !(v >= lo)) || (hi_open ? !(v < hi) : !(v <= hi)))
        return fail(p, "%s: %s is out of range %c%g, %g%c", what, p->tok[i], lo_open ? '(' : '[',
                    lo, hi, hi_open ? ')' : ']');
    *out = v;
    return 0;
}

static int get_int_in(parser_t *p, int i, const char *what, long lo, long hi, long *out)
{
    long v = 0;
    int r;
    if (i >= p->ntok)
        return fail(p, "%s: missing value", what);
    r = parse_integer(p->tok[i], &v);
    if (r == -1)
        return fail(p, "%s: '%s' is not an integer", what, p->tok[i]);
    if (r == -2 || v < lo || v > hi)
        return fail(p, "%s: %s is out of range %ld..%ld", what, p->tok[i], lo, hi);
    *out = v;
    return 0;
}

/* Three numbers at tok[*i], any value; advances *i. */
static int get_vec3(parser_t *p, int *i, const char *what, double out[3])
{
    for (int k = 0; k < 3; k++)
        if (get_num(p, *i + k, what, &out[k]))
            return -1;
    *i += 3;
    return 0;
}

/* Three numbers in [0, 1] at tok[*i]; advances *i. */
static int get_rgb(parser_t *p, int *i, const char *what, double out[3])
{
    for (int k = 0; k < 3; k++)
        if (get_num_in(p, *i + k, what, 0.0, 0, 1.0, 0, &out[k]))
            return -1;
    *i += 3;
    return 0;
}

static double vlen(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* Normalise v in place: scaled first by its largest component so that tiny
 * and huge vectors neither underflow nor overflow. Returns 0, or -1 for a
 * zero vector. */
static int normalise3(double v[3])
{
    double m = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    double l;
    if (!(m > 0.0) || !isfinite(m))
        return -1;
    for (int k = 0; k < 3; k++)
        v[k] /= m;
    l = vlen(v);
    for (int k = 0; k < 3; k++)
        v[k] /= l;
    return 0;
}

/* An unexpected token where a keyword should be. */
static int unknown_keyword(parser_t *p, const char *stmt, const char *kw)
{
    if (is_number(kw))
        return fail(p, "%s: unexpected extra value %s", stmt, kw);
    return fail(p, "%s: unknown keyword '%s'", stmt, kw);
}

/* Keyword option already seen in this statement? Marks it. */
static int once(parser_t *p, unsigned *seen, unsigned bit, const char *stmt, const char *kw)
{
    if (*seen & bit)
        return fail(p, "%s: duplicate '%s'", stmt, kw);
    *seen |= bit;
    return 0;
}

/* ---- OBJ --------------------------------------------------------------- */

void ref_mesh_free(ref_mesh_t *mesh)
{
    free(mesh->name);
    free(mesh->path);
    free(mesh->pos);
    free(mesh->nrm);
    free(mesh->tri_v);
    free(mesh->tri_n);
    memset(mesh, 0, sizeof *mesh);
}

#define NO_NORMAL SIZE_MAX

/* Resolve an OBJ index (1-based, negative = relative) against count. */
static int obj_index(parser_t *p, const char *s, size_t count, const char *what, size_t *out)
{
    long v = 0;
    if (parse_integer(s, &v) != 0)
        return fail(p, "f: bad %s index '%s'", what, s);
    if (v > 0 && (unsigned long)v <= count) {
        *out = (size_t)v - 1;
        return 0;
    }
    if (v < 0 && v != LONG_MIN && (unsigned long)(-v) <= count) {
        *out = count - (size_t)(-v);
        return 0;
    }
    return fail(p, "f: %s index %s out of range (%zu defined)", what, s, count);
}

/* One face vertex reference: v, v/vt, v//vn, v/vt/vn. */
static int obj_ref(parser_t *p, char *s, size_t npos, size_t nnrm, size_t *vi, size_t *ni)
{
    char *part[3] = {s, NULL, NULL};
    int n = 1;
    long dummy;

    if (s[0] == '/' || s[strlen(s) - 1] == '/')
        return fail(p, "f: bad vertex reference '%s'", s);
    for (char *c = s; *c; c++) {
        if (*c == '/') {
            if (n == 3)
                return fail(p, "f: bad vertex reference (too many '/')");
            *c = '\0';
            part[n++] = c + 1;
        }
    }
    if (obj_index(p, part[0], npos, "vertex", vi))
        return -1;
    *ni = NO_NORMAL;
    if (n >= 2 && (n == 2 || part[1][0] != '\0') && parse_integer(part[1], &dummy) != 0)
        return fail(p, "f: bad texture index '%s'", part[1]);
    if (n == 3 && obj_index(p, part[2], nnrm, "normal", ni))
        return -1;
    return 0;
}

/* *open_errno is set when the file cannot be opened (nothing else set). */
static int obj_load(const char *path, ref_mesh_t *mesh, ref_error_t *err, int *open_errno)
{
    parser_t p = {path, 0, err, NULL, 0, 0};
    FILE *f;
    char *line = NULL;
    size_t linecap = 0;
    ssize_t got;
    size_t cap_pos = 0, cap_nrm = 0, cap_tri = 0, cap_tn = 0;
    size_t *fv = NULL, *fn = NULL, cap_fv = 0, cap_fn = 0;
    double (*acc)[3] = NULL;
    int rc = -1, need_smooth = 0;

    memset(mesh, 0, sizeof *mesh);
    *open_errno = 0;
    f = fopen(path, "rb");
    if (!f) {
        *open_errno = errno;
        return fail(&p, "cannot open: %s", strerror(errno));
    }

    while ((got = getline(&line, &linecap, f)) >= 0) {
        const char *kw;
        p.line++;
        if (tokenize(&p, line, (size_t)got))
            goto out;
        if (p.ntok == 0)
            continue;
        kw = p.tok[0];
        if (!strcmp(kw, "v") || !strcmp(kw, "vn")) {
            int isv = kw[1] == '\0';
            double v[3];
            void *np;
            if (p.ntok < 4 || (!isv && p.ntok != 4)) {
                fail(&p, "%s: expected 3 numbers", kw);
                goto out;
            }
            for (int k = 0; k < 3; k++)
                if (get_num(&p, 1 + k, kw, &v[k]))
                    goto out;
            if (isv) {
                np = grow_array(mesh->pos, &cap_pos, mesh->npos + 1, sizeof *mesh->pos);
                if (!np)
                    goto oom;
                mesh->pos = np;
                memcpy(mesh->pos[mesh->npos++], v, sizeof v);
            } else {
                np = grow_array(mesh->nrm, &cap_nrm, mesh->nnrm + 1, sizeof *mesh->nrm);
                if (!np)
                    goto oom;
                mesh->nrm = np;
                memcpy(mesh->nrm[mesh->nnrm++], v, sizeof v);
            }
        } else if (!strcmp(kw, "f")) {
            size_t n = (size_t)(p.ntok - 1);
            void *np;
            if (p.ntok < 4) {
                fail(&p, "f: a face needs at least 3 vertices");
                goto out;
            }
            if (!(np = grow_array(fv, &cap_fv, n, sizeof *fv)))
                goto oom;
            fv = np;
            if (!(np = grow_array(fn, &cap_fn, n, sizeof *fn)))
                goto oom;
            fn = np;
            for (size_t k = 0; k < n; k++) {
                if (obj_ref(&p, p.tok[1 + k], mesh->npos, mesh->nnrm, &fv[k], &fn[k]))
                    goto out;
                if (fn[k] == NO_NORMAL)
                    need_smooth = 1;
            }
            for (size_t k = 1; k + 1 < n; k++) {
                size_t t = mesh->ntri;
                if (!(np = grow_array(mesh->tri_v, &cap_tri, t + 1, sizeof *mesh->tri_v)))
                    goto oom;
                mesh->tri_v = np;
                if (!(np = grow_array(mesh->tri_n, &cap_tn, t + 1, sizeof *mesh->tri_n)))
                    goto oom;
                mesh->tri_n = np;
                mesh->tri_v[t][0] = fv[0];
                mesh->tri_v[t][1] = fv[k];
                mesh->tri_v[t][2] = fv[k + 1];
                mesh->tri_n[t][0] = fn[0];
                mesh->tri_n[t][1] = fn[k];
                mesh->tri_n[t][2] = fn[k + 1];
                mesh->ntri++;
            }
        }
        /* every other statement is ignored */
    }
    if (ferror(f)) {
        p.line = 0;
        fail(&p, "read error");
        goto out;
    }

    if (need_smooth) {
        /* Object-space area-weighted vertex normals; see ref_scene.h. */
        size_t extra = 0, base = mesh->nnrm;
        void *np;
        acc = calloc(mesh->npos ? mesh->npos : 1, sizeof *acc);
        if (!acc)
            goto oom;
        for (size_t t = 0; t < mesh->ntri; t++) {
            const double *a = mesh->pos[mesh->tri_v[t][0]];
            const double *b = mesh->pos[mesh->tri_v[t][1]];
            const double *c = mesh->pos[mesh->tri_v[t][2]];
            double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                           e1[0] * e2[1] - e1[1] * e2[0]};
            for (int k = 0; k < 3; k++)
                for (int j = 0; j < 3; j++)
                    acc[mesh->tri_v[t][k]][j] += n[j];
        }
        /* count corners that fall back to their face normal */
        for (size_t t = 0; t < mesh->ntri; t++)
            for (int k = 0; k < 3; k++)
                if (mesh->tri_n[t][k] == NO_NORMAL) {
                    double tmp[3];
                    memcpy(tmp, acc[mesh->tri_v[t][k]], sizeof tmp);
                    if (normalise3(tmp))
                        extra++;
                }
        if (mesh->npos > SIZE_MAX - base || mesh->npos + base > SIZE_MAX - extra)
            goto oom;
        if (!(np = grow_array(mesh->nrm, &cap_nrm, base + mesh->npos + extra, sizeof *mesh->nrm)))
            goto oom;
        mesh->nrm = np;
        for (size_t v = 0; v < mesh->npos; v++) {
            memcpy(mesh->nrm[base + v], acc[v], sizeof acc[v]);
            if (normalise3(mesh->nrm[base + v]))
                memset(mesh->nrm[base + v], 0, sizeof mesh->nrm[base + v]);
        }
        mesh->nnrm = base + mesh->npos;
        for (size_t t = 0; t < mesh->ntri; t++)
            for (int k = 0; k < 3; k++) {
                size_t v = mesh->tri_v[t][k];
                double *sn;
                if (mesh->tri_n[t][k] != NO_NORMAL)
                    continue;
                sn = mesh->nrm[base + v];
                if (sn[0] != 0.0 || sn[1] != 0.0 || sn[2] != 0.0) {
                    mesh->tri_n[t][k] = base + v;
                } else {
                    const double *a = mesh->pos[mesh->tri_v[t][0]];
                    const double *b = mesh->pos[mesh->tri_v[t][1]];
                    const double *c = mesh->pos[mesh->tri_v[t][2]];
                    double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
                    double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
                    double *dst = mesh->nrm[mesh->nnrm];
                    dst[0] = e1[1] * e2[2] - e1[2] * e2[1];
                    dst[1] = e1[2] * e2[0] - e1[0] * e2[2];
                    dst[2] = e1[0] * e2[1] - e1[1] * e2[0];
                    if (normalise3(dst))
                        memset(dst, 0, 3 * sizeof *dst);
                    mesh->tri_n[t][k] = mesh->nnrm++;
                }
            }
    }
    rc = 0;
    goto out;
oom:
    p.line = 0;
    fail(&p, "out of memory");
out:
    free(acc);
    free(fv);
    free(fn);
    free(line);
    free(p.tok);
    fclose(f);
    if (rc)
        ref_mesh_free(mesh);
    return rc;
}

int ref_obj_load(const char *path, ref_mesh_t *mesh, ref_error_t *err)
{
    int open_errno;
    return obj_load(path, mesh, err, &open_errno);
}

/* ---- scene statements -------------------------------------------------- */

enum {
    SEEN_FIXEL = 1u << 0,
    SEEN_SIZE = 1u << 1,
    SEEN_BACKGROUND = 1u << 2,
    SEEN_CAMERA = 1u << 3,
    SEEN_AMBIENT = 1u << 4,
    SEEN_SHADOWS = 1u << 5,
    SEEN_SPECULAR = 1u << 6
};

typedef struct loader {
    parser_t p;
    ref_scene_t *s;
    const char *dir;        /* scene directory with trailing '/', or "" */
    unsigned seen;
    size_t cap_materials, cap_meshes, cap_objects;
} loader_t;

static int want_args(parser_t *p, int n, const char *usage)
{
    if (p->ntok != n)
        return fail(p, "%s: expected '%s'", p->tok[0], usage);
    return 0;
}

static int stmt_size(loader_t *L)
{
    parser_t *p = &L->p;
    long w, h;
    if (want_args(p, 3, "size W H") || get_int_in(p, 1, "size", 1, REF_MAX_SIZE, &w) ||
        get_int_in(p, 2, "size", 1, REF_MAX_SIZE, &h))
        return -1;
    L->s->width = (int)w;
    L->s->height = (int)h;
    return 0;
}

static int stmt_rgb(loader_t *L, double out[3], const char *usage)
{
    parser_t *p = &L->p;
    int i = 1;
    if (want_args(p, 4, usage))
        return -1;
    return get_rgb(p, &i, p->tok[0], out);
}

static int stmt_camera(loader_t *L)
{
    parser_t *p = &L->p;
    ref_camera_t *c = &L->s->camera;
    unsigned seen = 0;
    double f[3], x[3];

    for (int i = 1; i < p->ntok;) {
        const char *kw = p->tok[i++];
        if (!strcmp(kw, "eye")) {
            if (once(p, &seen, 1u, "camera", kw) || get_vec3(p, &i, "camera eye", c->eye))
                return -1;
        } else if (!strcmp(kw, "target")) {
            if (once(p, &seen, 2u, "camera", kw) || get_vec3(p, &i, "camera target", c->target))
                return -1;
        } else if (!strcmp(kw, "up")) {
            if (once(p, &seen, 4u, "camera", kw) || get_vec3(p, &i, "camera up", c->up))
                return -1;
        } else if (!strcmp(kw, "fov")) {
            if (once(p, &seen, 8u, "camera", kw) ||
                get_num_in(p, i++, "camera fov", 0.0, 1, 180.0, 1, &c->fov_deg))
                return -1;
        } else if (!strcmp(kw, "near")) {
            if (once(p, &seen, 16u, "camera", kw) ||
                get_num_in(p, i++, "camera near", 0.0, 1, HUGE_VAL, 1, &c->znear))
                return -1;
        } else if (!strcmp(kw, "far")) {
            if (once(p, &seen, 32u, "camera", kw) ||
                get_num_in(p, i++, "camera far", 0.0, 1, HUGE_VAL, 1, &c->zfar))
                return -1;
        } else {
            return unknown_keyword(p, "camera", kw);
        }
    }
    {
        static const char *const names[6] = {"eye", "target", "up", "fov", "near", "far"};
        for (unsigned k = 0; k < 6; k++)
            if (!(seen & (1u << k)))
                return fail(p, "camera: missing '%s'", names[k]);
    }
    if (!(c->zfar > c->znear))
        return fail(p, "camera: far must be greater than near");
    for (int k = 0; k < 3; k++)
        f[k] = c->target[k] - c->eye[k];
    if (normalise3(f))
        return fail(p, "camera: eye and target coincide");
    memcpy(x, c->up, sizeof x);
    if (normalise3(x))
        return fail(p, "camera: up is a zero vector");
    {
        double cr[3] = {f[1] * x[2] - f[2] * x[1], f[2] * x[0] - f[0] * x[2],
                        f[0] * x[1] - f[1] * x[0]};
        if (!(vlen(cr) > 1e-9))
            return fail(p, "camera: up is parallel to the view direction");
    }
    return 0;
}

static int stmt_light(loader_t *L)
{
    parser_t *p = &L->p;
    ref_scene_t *s = L->s;
    ref_light_t lt;
    unsigned seen = 0, need;
    const char *kind;
    char stmt[32];
    enum { POS = 1, DIR = 2, CUT = 4, EXP = 8, DIF = 16, SPE = 32, ATT = 64, SHA = 128 };
    unsigned allowed;

    memset(&lt, 0, sizeof lt);
    lt.atten[0] = 1.0;
    if (p->ntok < 2)
        return fail(p, "light: missing type (directional, point or spot)");
    kind = p->tok[1];
    if (!strcmp(kind, "directional")) {
        lt.kind = REF_LIGHT_DIRECTIONAL;
        allowed = DIR | DIF | SPE | SHA;
        need = DIR | DIF | SPE;
    } else if (!strcmp(kind, "point")) {
        lt.kind = REF_LIGHT_POINT;
        allowed = POS | DIF | SPE | ATT | SHA;
        need = POS | DIF | SPE;
    } else if (!strcmp(kind, "spot")) {
        lt.kind = REF_LIGHT_SPOT;
        allowed = POS | DIR | CUT | EXP | DIF | SPE | ATT | SHA;
        need = POS | DIR | CUT | EXP | DIF | SPE;
    } else {
        return fail(p, "light: unknown type '%s' (directional, point or spot)", kind);
    }
    snprintf(stmt, sizeof stmt, "light %s", kind);
    if (s->nlights == REF_MAX_LIGHTS)
        return fail(p, "too many lights (at most %d)", REF_MAX_LIGHTS);

    for (int i = 2; i < p->ntok;) {
        const char *kw = p->tok[i++];
        unsigned bit = !strcmp(kw, "pos")        ? POS
                       : !strcmp(kw, "dir")      ? DIR
                       : !strcmp(kw, "cutoff")   ? CUT
                       : !strcmp(kw, "exponent") ? EXP
                       : !strcmp(kw, "diffuse")  ? DIF
                       : !strcmp(kw, "specular") ? SPE
                       : !strcmp(kw, "atten")    ? ATT
                       : !strcmp(kw, "shadow")   ? SHA
                                                 : 0;
        if (!(bit & allowed))
            return unknown_keyword(p, stmt, kw);
        if (once(p, &seen, bit, stmt, kw))
            return -1;
        switch (bit) {
        case POS:
            if (get_vec3(p, &i, "light pos", lt.pos))
                return -1;
            break;
        case DIR:
            if (get_vec3(p, &i, "light dir", lt.dir))
                return -1;
            if (normalise3(lt.dir))
                return fail(p, "%s: dir is a zero vector", stmt);
            break;
        case CUT:
            if (get_num_in(p, i++, "light cutoff", 0.0, 1, 90.0, 0, &lt.cutoff_deg))
                return -1;
            break;
        case EXP:
            if (get_num_in(p, i++, "light exponent", 0.0, 0, HUGE_VAL, 1, &lt.exponent))
                return -1;
            break;
        case DIF:
            if (get_rgb(p, &i, "light diffuse", lt.diffuse))
                return -1;
            break;
        case SPE:
            if (get_rgb(p, &i, "light specular", lt.specular))
                return -1;
            break;
        case ATT:
            for (int k = 0; k < 3; k++)
                if (get_num_in(p, i + k, "light atten", 0.0, 0, HUGE_VAL, 1, &lt.atten[k]))
                    return -1;
            i += 3;
            if (lt.atten[0] == 0.0 && lt.atten[1] == 0.0 && lt.atten[2] == 0.0)
                return fail(p, "%s: atten KC KL KQ must not all be zero", stmt);
            break;
        default: /* SHA */
            lt.shadow = 1;
            break;
        }
    }
    if ((seen & need) != need) {
        unsigned miss = need & ~seen;
        const char *name = (miss & POS)   ? "pos"
                           : (miss & DIR) ? "dir"
                           : (miss & CUT) ? "cutoff"
                           : (miss & EXP) ? "exponent"
                           : (miss & DIF) ? "diffuse"
                                          : "specular";
        return fail(p, "%s: missing '%s'", stmt, name);
    }
    s->lights[s->nlights++] = lt;
    return 0;
}

static int find_material(const ref_scene_t *s, const char *name, size_t *out)
{
    for (size_t k = 0; k < s->nmaterials; k++)
        if (!strcmp(s->materials[k].name, name)) {
            *out = k;
            return 0;
        }
    return -1;
}

static int find_mesh(const ref_scene_t *s, const char *name, size_t *out)
{
    for (size_t k = 0; k < s->nmeshes; k++)
        if (!strcmp(s->meshes[k].name, name)) {
            *out = k;
            return 0;
        }
    return -1;
}

static int stmt_material(loader_t *L)
{
    parser_t *p = &L->p;
    ref_scene_t *s = L->s;
    ref_material_t m;
    unsigned seen = 0;
    size_t dummy;
    void *np;

    memset(&m, 0, sizeof m);
    if (p->ntok < 2)
        return fail(p, "material: missing name");
    if (find_material(s, p->tok[1], &dummy) == 0)
        return fail(p, "material: '%s' is already defined", p->tok[1]);
    for (int i = 2; i < p->ntok;) {
        const char *kw = p->tok[i++];
        if (!strcmp(kw, "ambient")) {
            if (once(p, &seen, 1u, "material", kw) || get_rgb(p, &i, "material ambient", m.ambient))
                return -1;
        } else if (!strcmp(kw, "diffuse")) {
            if (once(p, &seen, 2u, "material", kw) || get_rgb(p, &i, "material diffuse", m.diffuse))
                return -1;
        } else if (!strcmp(kw, "specular")) {
            if (once(p, &seen, 4u, "material", kw) ||
                get_rgb(p, &i, "material specular", m.specular))
                return -1;
        } else if (!strcmp(kw, "shininess")) {
            if (once(p, &seen, 8u, "material", kw) ||
                get_num_in(p, i++, "material shininess", 1.0, 0, 1024.0, 0, &m.shininess))
                return -1;
        } else {
            return unknown_keyword(p, "material", kw);
        }
    }
    {
        static const char *const names[4] = {"ambient", "diffuse", "specular", "shininess"};
        for (unsigned k = 0; k < 4; k++)
            if (!(seen & (1u << k)))
                return fail(p, "material: missing '%s'", names[k]);
    }
    np = grow_array(s->materials, &L->cap_materials, s->nmaterials + 1, sizeof *s->materials);
    if (!np)
        return fail(p, "out of memory");
    s->materials = np;
    m.name = dup_string(p->tok[1]);
    if (!m.name)
        return fail(p, "out of memory");
    s->materials[s->nmaterials++] = m;
    return 0;
}

static int stmt_mesh(loader_t *L)
{
    parser_t *p = &L->p;
    ref_scene_t *s = L->s;
    ref_mesh_t m;
    size_t dummy, n;
    char *path;
    void *np;
    int open_errno;

    if (want_args(p, 3, "mesh NAME FILE.obj"))
        return -1;
    if (find_mesh(s, p->tok[1], &dummy) == 0)
        return fail(p, "mesh: '%s' is already defined", p->tok[1]);
    np = grow_array(s->meshes, &L->cap_meshes, s->nmeshes + 1, sizeof *s->meshes);
    if (!np)
        return fail(p, "out of memory");
    s->meshes = np;
    n = (p->tok[2][0] == '/' ? 0 : strlen(L->dir)) + strlen(p->tok[2]) + 1;
    path = malloc(n);
    if (!path)
        return fail(p, "out of memory");
    snprintf(path, n, "%s%s", p->tok[2][0] == '/' ? "" : L->dir, p->tok[2]);
    if (obj_load(path, &m, p->err, &open_errno)) {
        /* The OBJ's own FILE:LINE message stands; a file that cannot be
         * opened is reported at the scene's mesh line. */
        if (open_errno)
            fail(p, "mesh: cannot open '%s': %s", path, strerror(open_errno));
        free(path);
        return -1;
    }
    m.path = path;
    m.name = dup_string(p->tok[1]);
    if (!m.name) {
        ref_mesh_free(&m);
        return fail(p, "out of memory");
    }
    s->meshes[s->nmeshes++] = m;
    return 0;
}

static int stmt_object(loader_t *L)
{
    parser_t *p = &L->p;
    ref_scene_t *s = L->s;
    ref_object_t o;
    unsigned seen = 0;
    void *np;

    memset(&o, 0, sizeof o);
    o.shading = REF_SHADE_GOURAUD;
    o.scale[0] = o.scale[1] = o.scale[2] = 1.0;
    o.cull_back = 1;
    o.cast = 1;
    if (p->ntok < 2)
        return fail(p, "object: missing mesh name");
    if (find_mesh(s, p->tok[1], &o.mesh))
        return fail(p, "object: unknown mesh '%s'", p->tok[1]);
    for (int i = 2; i < p->ntok;) {
        const char *kw = p->tok[i++];
        if (!strcmp(kw, "material")) {
            if (once(p, &seen, 1u, "object", kw))
                return -1;
            if (i >= p->ntok)
                return fail(p, "object material: missing value");
            if (find_material(s, p->tok[i], &o.material))
                return fail(p, "object: unknown material '%s'", p->tok[i]);
            i++;
        } else if (!strcmp(kw, "shading")) {
            const char *v = i < p->ntok ? p->tok[i] : "";
            if (once(p, &seen, 2u, "object", kw))
                return -1;
            if (!strcmp(v, "flat"))
                o.shading = REF_SHADE_FLAT;
            else if (!strcmp(v, "gouraud"))
                o.shading = REF_SHADE_GOURAUD;
            else if (!strcmp(v, "phong"))
                o.shading = REF_SHADE_PHONG;
            else
                return fail(p, "object shading: expected flat, gouraud or phong");
            i++;
        } else if (!strcmp(kw, "scale")) {
            if (once(p, &seen, 4u, "object", kw) || get_num(p, i, "object scale", &o.scale[0]))
                return -1;
            if (i + 1 < p->ntok && is_number(p->tok[i + 1])) {
                if (!(i + 2 < p->ntok && is_number(p->tok[i + 2])))
                    return fail(p, "object scale: expected 1 or 3 numbers");
                if (get_num(p, i + 1, "object scale", &o.scale[1]) ||
                    get_num(p, i + 2, "object scale", &o.scale[2]))
                    return -1;
                i += 3;
            } else {
                o.scale[1] = o.scale[2] = o.scale[0];
                i += 1;
            }
            if (o.scale[0] == 0.0 || o.scale[1] == 0.0 || o.scale[2] == 0.0)
                return fail(p, "object scale: a scale factor of 0 is not allowed");
        } else if (!strcmp(kw, "rotate")) {
            if (once(p, &seen, 8u, "object", kw) || get_vec3(p, &i, "object rotate", o.rotate))
                return -1;
        } else if (!strcmp(kw, "translate")) {
            if (once(p, &seen, 16u, "object", kw) ||
                get_vec3(p, &i, "object translate", o.translate))
                return -1;
        } else if (!strcmp(kw, "cull")) {
            const char *v = i < p->ntok ? p->tok[i] : "";
            if (once(p, &seen, 32u, "object", kw))
                return -1;
            if (!strcmp(v, "back"))
                o.cull_back = 1;
            else if (!strcmp(v, "none"))
                o.cull_back = 0;
            else
                return fail(p, "object cull: expected back or none");
            i++;
        } else if (!strcmp(kw, "cast")) {
            const char *v = i < p->ntok ? p->tok[i] : "";
            if (once(p, &seen, 64u, "object", kw))
                return -1;
            if (!strcmp(v, "on"))
                o.cast = 1;
            else if (!strcmp(v, "off"))
                o.cast = 0;
            else
                return fail(p, "object cast: expected on or off");
            i++;
        } else {
            return unknown_keyword(p, "object", kw);
        }
    }
    if (!(seen & 1u))
        return fail(p, "object: missing 'material'");
    np = grow_array(s->objects, &L->cap_objects, s->nobjects + 1, sizeof *s->objects);
    if (!np)
        return fail(p, "out of memory");
    s->objects = np;
    s->objects[s->nobjects++] = o;
    return 0;
}

static int stmt_shadows(loader_t *L)
{
    parser_t *p = &L->p;
    ref_scene_t *s = L->s;
    const char *mode = p->ntok > 1 ? p->tok[1] : "";

    if (!strcmp(mode, "none")) {
        if (want_args(p, 2, "shadows none"))
            return -1;
        s->shadow_mode = REF_SHADOWS_NONE;
    } else if (!strcmp(mode, "buffer")) {
        long n;
        if (p->ntok != 3 && p->ntok != 5)
            return fail(p, "shadows: expected 'shadows buffer N [bias B]'");
        if (get_int_in(p, 2, "shadows buffer", 8, 512, &n))
            return -1;
        if (p->ntok == 5) {
            if (strcmp(p->tok[3], "bias"))
                return fail(p, "shadows buffer: unknown keyword '%s'", p->tok[3]);
            if (get_num(p, 4, "shadows bias", &s->shadow_bias))
                return -1;
        }
        s->shadow_mode = REF_SHADOWS_BUFFER;
        s->shadow_n = (int)n;
    } else if (!strcmp(mode, "plane")) {
        if (want_args(p, 6, "shadows plane A B C D"))
            return -1;
        for (int k = 0; k < 4; k++)
            if (get_num(p, 2 + k, "shadows plane", &s->plane[k]))
                return -1;
        if (s->plane[0] == 0.0 && s->plane[1] == 0.0 && s->plane[2] == 0.0)
            return fail(p, "shadows plane: A B C must not all be zero");
        s->shadow_mode = REF_SHADOWS_PLANE;
    } else {
        return fail(p, "shadows: expected none, buffer or plane");
    }
    return 0;
}

static int stmt_specular(loader_t *L)
{
    parser_t *p = &L->p;
    if (want_args(p, 2, "specular blinn|phong"))
        return -1;
    if (!strcmp(p->tok[1], "blinn"))
        L->s->specular = REF_SPECULAR_BLINN;
    else if (!strcmp(p->tok[1], "phong"))
        L->s->specular = REF_SPECULAR_PHONG;
    else
        return fail(p, "specular: expected blinn or phong");
    return 0;
}

static int statement(loader_t *L)
{
    parser_t *p = &L->p;
    const char *kw = p->tok[0];
    static const struct {
        const char *name;
        unsigned bit;
    } singles[] = {{"size", SEEN_SIZE},         {"background", SEEN_BACKGROUND},
                   {"camera", SEEN_CAMERA},     {"ambient", SEEN_AMBIENT},
                   {"shadows", SEEN_SHADOWS},   {"specular", SEEN_SPECULAR}};

    if (!(L->seen & SEEN_FIXEL)) {
        long v;
        if (strcmp(kw, "fixel"))
            return fail(p, "the first statement must be 'fixel 1'");
        if (want_args(p, 2, "fixel 1") || get_int_in(p, 1, "fixel", LONG_MIN, LONG_MAX, &v))
            return -1;
        if (v != 1)
            return fail(p, "unsupported version %ld (this reader knows version 1)", v);
        L->seen |= SEEN_FIXEL;
        return 0;
    }
    if (!strcmp(kw, "fixel"))
        return fail(p, "duplicate 'fixel' statement");
    for (size_t k = 0; k < sizeof singles / sizeof singles[0]; k++)
        if (!strcmp(kw, singles[k].name)) {
            if (L->seen & singles[k].bit)
                return fail(p, "duplicate '%s' statement", kw);
            L->seen |= singles[k].bit;
        }
    if (!strcmp(kw, "size"))
        return stmt_size(L);
    if (!strcmp(kw, "background"))
        return stmt_rgb(L, L->s->background, "background R G B");
    if (!strcmp(kw, "camera"))
        return stmt_camera(L);
    if (!strcmp(kw, "ambient"))
        return stmt_rgb(L, L->s->ambient, "ambient R G B");
    if (!strcmp(kw, "light"))
        return stmt_light(L);
    if (!strcmp(kw, "material"))
        return stmt_material(L);
    if (!strcmp(kw, "mesh"))
        return stmt_mesh(L);
    if (!strcmp(kw, "object"))
        return stmt_object(L);
    if (!strcmp(kw, "shadows"))
        return stmt_shadows(L);
    if (!strcmp(kw, "specular"))
        return stmt_specular(L);
    return fail(p, "unknown statement '%s'", kw);
}

void ref_scene_free(ref_scene_t *scene)
{
    for (size_t k = 0; k < scene->nmaterials; k++)
        free(scene->materials[k].name);
    for (size_t k = 0; k < scene->nmeshes; k++)
        ref_mesh_free(&scene->meshes[k]);
    free(scene->materials);
    free(scene->meshes);
    free(scene->objects);
    memset(scene, 0, sizeof *scene);
}

int ref_scene_load(const char *path, ref_scene_t *scene, ref_error_t *err)
{
    loader_t L;
    FILE *f;
    char *line = NULL, *dir = NULL;
    const char *slash;
    size_t linecap = 0, dlen;
    ssize_t got;
    int rc = -1;

    memset(&L, 0, sizeof L);
    memset(scene, 0, sizeof *scene);
    L.p.file = path;
    L.p.err = err;
    L.s = scene;
    err->message[0] = '\0';

    slash = strrchr(path, '/');
    dlen = slash ? (size_t)(slash - path) + 1 : 0;
    dir = malloc(dlen + 1);
    if (!dir)
        return fail(&L.p, "out of memory");
    memcpy(dir, path, dlen);
    dir[dlen] = '\0';
    L.dir = dir;

    f = fopen(path, "rb");
    if (!f) {
        fail(&L.p, "cannot open: %s", strerror(errno));
        free(dir);
        return -1;
    }
    while ((got = getline(&line, &linecap, f)) >= 0) {
        L.p.line++;
        if (tokenize(&L.p, line, (size_t)got))
            goto out;
        if (L.p.ntok == 0)
            continue;
        if (statement(&L))
            goto out;
    }
    if (ferror(f)) {
        L.p.line = 0;
        fail(&L.p, "read error");
        goto out;
    }
    if (L.p.line == 0)
        L.p.line = 1;
    if (!(L.seen & SEEN_FIXEL))
        fail(&L.p, "missing 'fixel 1' statement");
    else if (!(L.seen & SEEN_SIZE))
        fail(&L.p, "missing 'size' statement");
    else if (!(L.seen & SEEN_CAMERA))
        fail(&L.p, "missing 'camera' statement");
    else
        rc = 0;
out:
    free(line);
    free(dir);
    free(L.p.tok);
    fclose(f);
    if (rc)
        ref_scene_free(scene);
    return rc;
}
