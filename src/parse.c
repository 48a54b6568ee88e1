/*
 * fixel scene and OBJ text parsers (include/fixel/parse.h). The contract is
 * SCENE-FORMAT.md version 1; this file implements it as written.
 *
 * CONVENTIONS
 *   Text: lines end in "\n" or "\r\n", the last one may lack it. A NUL byte
 *   or a line longer than FX_PARSE_LINE_MAX bytes (without its line end) is
 *   an error. Tokens are split on spaces and tabs; '#' starts a comment
 *   anywhere on a line. Nothing is copied: tokens point into the text.
 *   Numbers: fx_parse_q16, exact round to nearest, ties away from zero.
 *   Ranges are checked on the rounded Q16.16 value, the value the renderer
 *   will use (so "near 0.000001" rounds to 0 and is rejected).
 *   Errors: the first error stops the parse. err gets the file, the 1-based
 *   line and a message naming the token and the allowed range. Line 0 is
 *   used for what belongs to no line: a missing `fixel`, `size` or `camera`
 *   statement, an OBJ without faces, an internal check.
 *   Memory: everything comes from the caller's arena, 8-byte aligned. The
 *   parsers also take temporaries from the free top end of the arena while
 *   they run (the scene's name indexes; the OBJ's input positions and
 *   normals and its dedup table); only the scene and mesh arrays stay
 *   allocated. Nothing outside the arena and the out structures is
 *   written, so a caller may retry with a bigger arena.
 *   Scene statements that appear once (size, camera, background, ambient,
 *   shadows, specular, fixel) are an error when repeated: the format gives
 *   a repeated one no meaning.
 */
#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdint.h>
#include <string.h>

#include "fixel/parse.h"

/* Longest accepted line in bytes, without the line end. The parsers keep no
 * line buffer (tokens point into the text), so this costs no RAM; it only
 * bounds what a corrupt file can make the parser walk as one line. */
#ifndef FX_PARSE_LINE_MAX
#define FX_PARSE_LINE_MAX 4096
#endif

/* Tokens quoted in messages are cut to this many bytes (then "..."). */
#define MSG_TOKEN_MAX 40

/* Most vertices a mesh may have: the triangle indices are uint16_t. */
#define MESH_MAX_VERTS 65535u

/* ------------------------------------------------------------------ */
/* Arena                                                               */
/* ------------------------------------------------------------------ */

void fx_arena_init(fx_arena_t *arena, void *base, size_t size)
{
    FX_ASSERT(arena != NULL);
    arena->base = base;
    arena->size = base ? size : 0;
    arena->used = 0;
}

/* Bytes needed to align base + off up to 8. */
static size_t align_pad(const unsigned char *base, size_t off)
{
    return (size_t)(0u - (uintptr_t)(base + off)) & 7u;
}

/* Allocate from the bottom of the arena, below `limit` (an offset). */
static void *arena_alloc_below(fx_arena_t *a, size_t limit, size_t bytes)
{
    size_t pad;
    unsigned char *p;

    if (!a->base || a->used > limit || limit > a->size)
        return NULL;
    if (bytes == 0)
        bytes = 1;
    pad = align_pad(a->base, a->used);
    if (pad > limit - a->used || bytes > limit - a->used - pad)
        return NULL;
    p = a->base + a->used + pad;
    a->used += pad + bytes;
    return p;
}

void *fx_arena_alloc(fx_arena_t *arena, size_t bytes)
{
    FX_ASSERT(arena != NULL);
    return arena_alloc_below(arena, arena->size, bytes);
}

/* The arena seen from both ends: permanent data from the bottom (a->used
 * grows), temporaries from the top (top shrinks) and released by resetting
 * top. Only fx_obj_parse uses the top, and only while it runs. */
typedef struct two_ended {
    fx_arena_t *a;
    size_t top;     /* offset of the lowest temporary byte */
} two_ended_t;

static int mul_size(size_t count, size_t size, size_t *bytes)
{
    if (size && count > SIZE_MAX / size)
        return -1;
    *bytes = count * size;
    return 0;
}

static void *bottom_alloc(two_ended_t *t, size_t count, size_t size)
{
    size_t bytes;
    if (mul_size(count, size, &bytes))
        return NULL;
    return arena_alloc_below(t->a, t->top, bytes);
}

static void *top_alloc(two_ended_t *t, size_t count, size_t size)
{
    fx_arena_t *a = t->a;
    size_t bytes, off;

    if (!a->base || mul_size(count, size, &bytes))
        return NULL;
    if (bytes == 0)
        bytes = 1;
    if (t->top > a->size || t->top < a->used || bytes > t->top - a->used)
        return NULL;
    off = t->top - bytes;
    off -= (size_t)((uintptr_t)(a->base + off) & 7u);
    if (off < a->used || off > t->top)
        return NULL;
    t->top = off;
    return a->base + off;
}

/* ------------------------------------------------------------------ */
/* Error messages (no stdio: a small formatter)                        */
/* ------------------------------------------------------------------ */

typedef struct tok {
    const char *s;
    size_t n;
} tok_t;

typedef struct where {
    fx_parse_error_t *err;
    const char *file;
    int line;
} where_t;

static void copy_cstr(char *dst, size_t cap, const char *src)
{
    size_t n = 0;
    if (src)
        while (n + 1 < cap && src[n])
            n++;
    if (n)
        memmove(dst, src, n); /* src may be dst itself */
    dst[n] = '\0';
}

static void msg_putc(fx_parse_error_t *err, size_t *len, char c)
{
    if (*len + 1 < sizeof err->message) {
        err->message[(*len)++] = c;
        err->message[*len] = '\0';
    }
}

static void msg_puts(fx_parse_error_t *err, size_t *len, const char *s)
{
    if (!s)
        s = "(null)";
    while (*s)
        msg_putc(err, len, *s++);
}

static void msg_putu(fx_parse_error_t *err, size_t *len, uint64_t v)
{
    char digits[24];
    int n = 0;
    do {
        digits[n++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v);
    while (n)
        msg_putc(err, len, digits[--n]);
}

/* A token, cut to MSG_TOKEN_MAX bytes, control bytes shown as '?'. */
static void msg_puttok(fx_parse_error_t *err, size_t *len, const tok_t *t)
{
    size_t n = t->n < MSG_TOKEN_MAX ? t->n : MSG_TOKEN_MAX;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)t->s[i];
        msg_putc(err, len, c < 0x20 || c == 0x7f ? '?' : (char)c);
    }
    if (n < t->n)
        msg_puts(err, len, "...");
}

/*
 * Format into err->message: %s C string, %d int, %z size_t, %t token
 * (const tok_t *), %% a percent sign. Sets the file and line too.
 */
static void err_vset(fx_parse_error_t *err, const char *file, int line, const char *fmt,
                     va_list ap)
{
    size_t len = 0;

    if (file != err->file)
        copy_cstr(err->file, sizeof err->file, file);
    err->line = line;
    err->message[0] = '\0';
    for (const char *f = fmt; *f; f++) {
        if (*f != '%') {
            msg_putc(err, &len, *f);
            continue;
        }
        f++;
        if (!*f)
            break;
        switch (*f) {
        case 's':
            msg_puts(err, &len, va_arg(ap, const char *));
            break;
        case 'd': {
            int v = va_arg(ap, int);
            if (v < 0) {
                msg_putc(err, &len, '-');
                msg_putu(err, &len, (uint64_t)0 - (uint64_t)(int64_t)v);
            } else {
                msg_putu(err, &len, (uint64_t)v);
            }
            break;
        }
        case 'z':
            msg_putu(err, &len, (uint64_t)va_arg(ap, size_t));
            break;
        case 't':
            msg_puttok(err, &len, va_arg(ap, const tok_t *));
            break;
        default:
            msg_putc(err, &len, *f);
            break;
        }
    }
}

static void err_set(fx_parse_error_t *err, const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    err_vset(err, file, line, fmt, ap);
    va_end(ap);
}

/* Report at w's file and line; returns -EINVAL. */
static int fail(const where_t *w, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    err_vset(w->err, w->file, w->line, fmt, ap);
    va_end(ap);
    return -EINVAL;
}

static int fail_nomem(const where_t *w, const fx_arena_t *a)
{
    err_set(w->err, w->file, w->line, "out of memory: the arena of %z bytes is too small",
            a->size);
    return -ENOMEM;
}

static void err_clear(fx_parse_error_t *err)
{
    err->file[0] = '\0';
    err->line = 0;
    err->message[0] = '\0';
}

/* ------------------------------------------------------------------ */
/* Lines and tokens                                                    */
/* ------------------------------------------------------------------ */

typedef struct cur {
    const char *p, *end;
} cur_t;

typedef struct lines {
    const char *text;
    size_t len, pos;
    int line;       /* number of the line last returned, 1-based */
} lines_t;

enum { LINE_END = 0, LINE_OK = 1, LINE_NUL = -1, LINE_LONG = -2, LINE_MANY = -3 };

static void lines_init(lines_t *l, const char *text, size_t len)
{
    l->text = text;
    l->len = text ? len : 0;
    l->pos = 0;
    l->line = 0;
}

/* Next line, without its line end and comment, as a token cursor. */
static int lines_next(lines_t *l, cur_t *c)
{
    const char *s, *nl, *hash;
    size_t n, rest;

    if (l->pos >= l->len)
        return LINE_END;
    if (l->line == INT_MAX)
        return LINE_MANY;
    l->line++;
    s = l->text + l->pos;
    rest = l->len - l->pos;
    nl = memchr(s, '\n', rest);
    n = nl ? (size_t)(nl - s) : rest;
    l->pos += nl ? n + 1 : n;
    if (n && s[n - 1] == '\r')
        n--;
    if (n > FX_PARSE_LINE_MAX)
        return LINE_LONG;
    if (memchr(s, '\0', n))
        return LINE_NUL;
    hash = memchr(s, '#', n);
    if (hash)
        n = (size_t)(hash - s);
    c->p = s;
    c->end = s + n;
    return LINE_OK;
}

static int line_fail(const where_t *w, int rc)
{
    if (rc == LINE_NUL)
        return fail(w, "NUL byte in the text");
    if (rc == LINE_LONG)
        return fail(w, "line longer than %d bytes", FX_PARSE_LINE_MAX);
    return fail(w, "too many lines");
}

static int tok_next(cur_t *c, tok_t *t)
{
    while (c->p < c->end && (*c->p == ' ' || *c->p == '\t'))
        c->p++;
    if (c->p == c->end)
        return 0;
    t->s = c->p;
    while (c->p < c->end && *c->p != ' ' && *c->p != '\t')
        c->p++;
    t->n = (size_t)(c->p - t->s);
    return 1;
}

static int tok_is(const tok_t *t, const char *kw)
{
    size_t n = strlen(kw);
    return t->n == n && memcmp(t->s, kw, n) == 0;
}

/* Index of t in a NULL-terminated list, or -1. */
static int tok_find(const tok_t *t, const char *const *names)
{
    for (int i = 0; names[i]; i++)
        if (tok_is(t, names[i]))
            return i;
    return -1;
}

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* Meant as a number (so a bad one is "bad number", not "unknown keyword"). */
static int tok_numeric(const tok_t *t)
{
    char c = t->s[0];
    return is_digit(c) || c == '-' || c == '+' || c == '.';
}

/* ------------------------------------------------------------------ */
/* Numbers                                                             */
/* ------------------------------------------------------------------ */

/* 5^17: floor(f * 2^17) for a 17-digit fraction f = N / 10^17 is N / 5^17. */
#define POW5_17 762939453125ull

/*
 * Decimal text -> Q16.16, exact. Returns 0, -EINVAL (not a number) or
 * -ERANGE (|x| >= 32768).
 *
 * With x = I + f (I the integer part, f in [0, 1)), G = floor(x * 2^17) =
 * I * 2^17 + floor(f * 2^17), and round-half-up of x * 2^16 is (G + 1) / 2.
 * f * 2^17 = (F17 + r) / 5^17 where F17 is f's first 17 decimal digits as
 * an integer and 0 <= r < 1 the rest, so floor(f * 2^17) = F17 / 5^17
 * exactly: digits past the 17th after the point never matter, and no big
 * arithmetic is needed. I < 32768 is checked while it accumulates.
 * The magnitude is rounded, so ties go away from zero. A value just below
 * 32768 that rounds to 2^31 saturates to Q16_MAX (-32768 is exact).
 */
static int parse_num(const char *s, size_t n, q16_16_t *out)
{
    size_t i = 0, ia, ilen, fa, flen = 0;
    int neg = 0;
    int64_t exp10 = 0, cap, len, point;
    uint64_t ip = 0, frac = 0, g, r;

    if (!s || n == 0)
        return -EINVAL;
    if (s[0] == '+' || s[0] == '-') {
        neg = s[0] == '-';
        i++;
    }
    ia = i;
    while (i < n && is_digit(s[i]))
        i++;
    ilen = i - ia;
    fa = i;
    if (i < n && s[i] == '.') {
        i++;
        fa = i;
        while (i < n && is_digit(s[i]))
            i++;
        flen = i - fa;
    }
    if (ilen + flen == 0)
        return -EINVAL;
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        size_t ea;
        int eneg = 0;
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-')) {
            eneg = s[i] == '-';
            i++;
        }
        ea = i;
        /* Saturate: past n + 32 the value is 0 or out of range anyway
         * (every digit would be shifted beyond 10^-32 or above 10^32). */
        cap = (int64_t)(n > (size_t)INT32_MAX ? (size_t)INT32_MAX : n) + 32;
        while (i < n && is_digit(s[i])) {
            if (exp10 <= cap)
                exp10 = exp10 * 10 + (s[i] - '0');
            i++;
        }
        if (i == ea)
            return -EINVAL;
        if (eneg)
            exp10 = -exp10;
    }
    if (i != n)
        return -EINVAL;

    /* The digits D = integer digits then fraction digits; the decimal point
     * sits before D[point]. Digit j of D, 0 <= j < len. */
#define DIGIT(j) ((unsigned)((j) < (int64_t)ilen ? s[ia + (size_t)(j)] - '0' \
                                                 : s[fa + (size_t)((j) - (int64_t)ilen)] - '0'))
    len = (int64_t)(ilen + flen);
    point = (int64_t)ilen + exp10;
    for (int64_t j = 0; j < point; j++) {
        if (j >= len && ip == 0)
            break; /* only zeros follow */
        ip = ip * 10u + (j < len ? DIGIT(j) : 0u);
        if (ip >= 32768u)
            return -ERANGE;
    }
    for (int k = 0; k < 17; k++) {
        int64_t j = point + k;
        frac = frac * 10u + (j >= 0 && j < len ? DIGIT(j) : 0u);
    }
#undef DIGIT
    g = (ip << 17) + frac / POW5_17; /* < 2^32 */
    r = (g + 1u) >> 1;               /* <= 2^31 */
    if (neg)
        *out = r >= ((uint64_t)1 << 31) ? INT32_MIN : -(int32_t)r;
    else
        *out = r > (uint64_t)INT32_MAX ? INT32_MAX : (int32_t)r;
    return 0;
}

int fx_parse_q16(const char *s, size_t n, q16_16_t *out)
{
    q16_16_t v;
    FX_ASSERT(out != NULL);
    if (parse_num(s, n, &v) != 0)
        return -EINVAL;
    *out = v;
    return 0;
}

/* ------------------------------------------------------------------ */
/* Integer unit vectors                                                */
/* ------------------------------------------------------------------ */

static unsigned bit_length(uint64_t v)
{
    unsigned b = 0;
    while (v) {
        b++;
        v >>= 1;
    }
    return b;
}

/*
 * Q16.16 unit vector along the 64-bit vector (x, y, z); 0 for the zero
 * vector. The magnitudes are shifted so the largest is in [2^29, 2^30)
 * (exact left shift, or a right shift losing < 2^-29 relative): the sum of
 * squares is < 3 * 2^60, its floor root len >= 2^29 has relative error
 * < 2^-29, and each |c| * 2^16 < 2^46 is divided once with rounding, so
 * every component is within 1 LSB of the exact unit vector. Sign-magnitude
 * throughout, so mirrored inputs give exactly mirrored outputs.
 */
static int unit_vec(int64_t x, int64_t y, int64_t z, fx_vec3_t *out)
{
    int64_t in[3] = { x, y, z };
    uint64_t m[3], mx = 0, sum = 0, len;
    q16_16_t c[3];
    unsigned b;

    for (int i = 0; i < 3; i++) {
        m[i] = in[i] < 0 ? (uint64_t)0 - (uint64_t)in[i] : (uint64_t)in[i];
        if (m[i] > mx)
            mx = m[i];
    }
    if (mx == 0)
        return 0;
    b = bit_length(mx);
    for (int i = 0; i < 3; i++) {
        m[i] = b > 30 ? m[i] >> (b - 30) : m[i] << (30 - b);
        sum += m[i] * m[i];
    }
    len = fx_isqrt64(sum);
    for (int i = 0; i < 3; i++) {
        int32_t v = (int32_t)((m[i] * 65536u + len / 2u) / len); /* <= 65536 */
        c[i] = in[i] < 0 ? -v : v;
    }
    out->x = c[0];
    out->y = c[1];
    out->z = c[2];
    return 1;
}

/* ------------------------------------------------------------------ */
/* OBJ                                                                 */
/* ------------------------------------------------------------------ */

typedef struct obj_counts {
    size_t v, vn, vt;
} obj_counts_t;

/* Dedup of (position, normal) corner pairs: open addressing, linear
 * probing, the table at most half full, entries are vertex + 1 (0 empty). */
typedef struct dedup {
    uint16_t *table;
    size_t mask;
    uint32_t *key_pos;  /* per output vertex: input position index */
    uint32_t *key_nrm;  /* per output vertex: input normal index + 1, 0 none */
    size_t n, cap;
} dedup_t;

static uint32_t hash_pair(uint32_t a, uint32_t b)
{
    uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u;
    h ^= h >> 16;
    h *= 0x7FEB352Du;
    h ^= h >> 15;
    return h;
}

/* Returns 0 with the vertex, or -1 when a new vertex does not fit. */
static int dedup_get(dedup_t *d, uint32_t p, uint32_t nrm, uint16_t *out)
{
    size_t h = hash_pair(p, nrm) & d->mask;
    for (;;) {
        uint16_t e = d->table[h];
        if (!e)
            break;
        if (d->key_pos[e - 1] == p && d->key_nrm[e - 1] == nrm) {
            *out = (uint16_t)(e - 1);
            return 0;
        }
        h = (h + 1) & d->mask;
    }
    if (d->n >= d->cap)
        return -1;
    d->key_pos[d->n] = p;
    d->key_nrm[d->n] = nrm;
    d->table[h] = (uint16_t)(d->n + 1);
    *out = (uint16_t)d->n;
    d->n++;
    return 0;
}

/*
 * One index of a face corner: [-]digits, not 0. A negative index counts
 * back from the `sofar` elements defined before this line; a positive one
 * may name any of the `total` elements of the file (forward references are
 * accepted, as common OBJ readers do).
 */
static int obj_index(const where_t *w, const tok_t *corner, const char *s, size_t n,
                     const char *kind, size_t sofar, size_t total, size_t *out)
{
    tok_t it = { s, n };
    size_t i = 0;
    uint64_t v = 0;
    int neg = 0;

    if (n && s[0] == '-') {
        neg = 1;
        i = 1;
    }
    if (i == n)
        return fail(w, "bad face vertex '%t': empty %s index", corner, kind);
    for (; i < n; i++) {
        if (!is_digit(s[i]))
            return fail(w, "bad %s index '%t' in face vertex '%t'", kind, &it, corner);
        if (v < ((uint64_t)1 << 40))
            v = v * 10u + (uint64_t)(s[i] - '0');
    }
    if (v == 0)
        return fail(w, "%s index 0 in '%t' (indices start at 1)", kind, corner);
    if (neg) {
        if (v > sofar)
            return fail(w, "%s index %t out of range (%z defined before this line)", kind,
                        &it, sofar);
        *out = sofar - (size_t)v;
    } else {
        if (v > total)
            return fail(w, "%s index %t out of range (%z in the file)", kind, &it, total);
        *out = (size_t)v - 1;
    }
    return 0;
}

/* v, v/vt, v//vn or v/vt/vn. *nrm = normal index + 1, or 0 for none. */
static int obj_corner(const where_t *w, const tok_t *t, const obj_counts_t *sofar,
                      const obj_counts_t *total, size_t *pos, size_t *nrm)
{
    const char *end = t->s + t->n;
    const char *s1 = memchr(t->s, '/', t->n);
    const char *s2 = NULL;
    size_t dummy;
    int rc;

    *nrm = 0;
    if (s1) {
        s2 = memchr(s1 + 1, '/', (size_t)(end - (s1 + 1)));
        if (s2 && memchr(s2 + 1, '/', (size_t)(end - (s2 + 1))))
            return fail(w, "bad face vertex '%t' (v, v/vt, v//vn or v/vt/vn)", t);
    }
    rc = obj_index(w, t, t->s, (size_t)((s1 ? s1 : end) - t->s), "vertex", sofar->v, total->v,
                   pos);
    if (rc || !s1)
        return rc;
    if (!s2) /* v/vt */
        return obj_index(w, t, s1 + 1, (size_t)(end - (s1 + 1)), "texture", sofar->vt,
                         total->vt, &dummy);
    if (s2 > s1 + 1) { /* v/vt/vn */
        rc = obj_index(w, t, s1 + 1, (size_t)(s2 - (s1 + 1)), "texture", sofar->vt, total->vt,
                       &dummy);
        if (rc)
            return rc;
    }
    rc = obj_index(w, t, s2 + 1, (size_t)(end - (s2 + 1)), "normal", sofar->vn, total->vn,
                   nrm);
    if (rc == 0)
        *nrm += 1;
    return rc;
}

/* Up to `max` numbers of an OBJ statement; *count gets how many. */
static int obj_numbers(const where_t *w, cur_t *c, const char *stmt, int max, q16_16_t *out,
                       int *count)
{
    tok_t t;
    int n = 0, rc;
    while (tok_next(c, &t)) {
        q16_16_t v;
        if (n == max)
            return fail(w, "too many values for '%s'", stmt);
        rc = parse_num(t.s, t.n, &v);
        if (rc == -ERANGE)
            return fail(w, "'%s' value %t is out of range (|x| < 32768)", stmt, &t);
        if (rc)
            return fail(w, "bad number '%t' in '%s'", &t, stmt);
        out[n++] = v;
    }
    *count = n;
    return 0;
}

/* fx_obj_parse with temporaries taken below `top` (the scene parser keeps
 * its own temporaries above it). */
static int obj_parse(fx_mesh_t *mesh, const char *text, size_t len, const char *filename,
                     fx_arena_t *arena, size_t top, fx_parse_error_t *err)
{
    where_t w = { err, filename, 0 };
    two_ended_t te;
    lines_t l;
    cur_t c;
    tok_t t;
    obj_counts_t total = { 0, 0, 0 }, sofar = { 0, 0, 0 };
    size_t ncorners = 0, ntris = 0, nfaces = 0, it = 0, iface = 0, top_keys, hsize;
    uint64_t maxv;
    fx_vec3_t *in_pos, *in_nrm, *out_pos, *out_nrm;
    uint16_t *tris;
    uint32_t *face_ntris; /* triangles of each face, in order */
    dedup_t dd;
    int rc, need_computed = 0;

    memset(mesh, 0, sizeof *mesh);
    err_clear(err);
    te.a = arena;
    te.top = top;

    /* Pass 1: count. It stops at a bad line, where pass 2 will stop too. */
    lines_init(&l, text, len);
    while (lines_next(&l, &c) == LINE_OK) {
        if (!tok_next(&c, &t))
            continue;
        if (tok_is(&t, "v")) {
            total.v++;
        } else if (tok_is(&t, "vn")) {
            total.vn++;
        } else if (tok_is(&t, "vt")) {
            total.vt++;
        } else if (tok_is(&t, "f")) {
            size_t k = 0;
            while (tok_next(&c, &t))
                k++;
            ncorners += k;
            nfaces++;
            if (k >= 3)
                ntris += k - 2;
        }
    }
    if (total.v >= UINT32_MAX || total.vn >= UINT32_MAX || nfaces >= UINT32_MAX)
        return fail(&w, "too many vertices");
    maxv = (uint64_t)total.v * ((uint64_t)total.vn + 1u); /* distinct pairs possible */
    if (maxv > ncorners)
        maxv = ncorners;
    if (maxv > MESH_MAX_VERTS)
        maxv = MESH_MAX_VERTS;

    in_pos = top_alloc(&te, total.v, sizeof *in_pos);
    in_nrm = top_alloc(&te, total.vn, sizeof *in_nrm);
    dd.key_pos = top_alloc(&te, (size_t)maxv, sizeof *dd.key_pos);
    dd.key_nrm = top_alloc(&te, (size_t)maxv, sizeof *dd.key_nrm);
    face_ntris = top_alloc(&te, nfaces, sizeof *face_ntris);
    top_keys = te.top;
    for (hsize = 16; hsize < 2 * (size_t)maxv; hsize <<= 1)
        ;
    dd.table = top_alloc(&te, hsize, sizeof *dd.table);
    dd.mask = hsize - 1;
    dd.n = 0;
    dd.cap = (size_t)maxv;
    tris = bottom_alloc(&te, ntris, 3 * sizeof *tris);
    if (!in_pos || !in_nrm || !dd.key_pos || !dd.key_nrm || !face_ntris || !dd.table || !tris)
        return fail_nomem(&w, arena);
    memset(dd.table, 0, hsize * sizeof *dd.table);

    /* Pass 2: values and faces. */
    lines_init(&l, text, len);
    while ((rc = lines_next(&l, &c)) != LINE_END) {
        w.line = l.line;
        if (rc < 0)
            return line_fail(&w, rc);
        if (!tok_next(&c, &t))
            continue;
        if (tok_is(&t, "v")) {
            q16_16_t v[6];
            int n;
            rc = obj_numbers(&w, &c, "v", 6, v, &n);
            if (rc)
                return rc;
            /* x y z [w]; x y z r g b (vertex colours) is accepted too.
             * w and colours are ignored. */
            if (n != 3 && n != 4 && n != 6)
                return fail(&w, "'v' takes x y z [w], got %d numbers", n);
            if (sofar.v >= total.v)
                return fail(&w, "internal: vertex count changed");
            in_pos[sofar.v].x = v[0];
            in_pos[sofar.v].y = v[1];
            in_pos[sofar.v].z = v[2];
            sofar.v++;
        } else if (tok_is(&t, "vn")) {
            q16_16_t v[3];
            int n;
            rc = obj_numbers(&w, &c, "vn", 3, v, &n);
            if (rc)
                return rc;
            if (n != 3)
                return fail(&w, "'vn' takes x y z, got %d numbers", n);
            if (sofar.vn >= total.vn)
                return fail(&w, "internal: normal count changed");
            /* A zero normal stays zero: corners using it get a computed one. */
            if (!unit_vec(v[0], v[1], v[2], &in_nrm[sofar.vn]))
                in_nrm[sofar.vn].x = in_nrm[sofar.vn].y = in_nrm[sofar.vn].z = 0;
            sofar.vn++;
        } else if (tok_is(&t, "vt")) {
            sofar.vt++; /* values ignored; the count keeps indices right */
        } else if (tok_is(&t, "f")) {
            size_t k = 0;
            uint16_t v0 = 0, vprev = 0, vi;
            while (tok_next(&c, &t)) {
                size_t pi, ni;
                rc = obj_corner(&w, &t, &sofar, &total, &pi, &ni);
                if (rc)
                    return rc;
                /* (a zero vn is found after the last line: a face may name
                 * a normal defined further down) */
                if (!ni)
                    need_computed = 1;
                if (dedup_get(&dd, (uint32_t)pi, (uint32_t)ni, &vi))
                    return fail(&w, "more than %d vertices (distinct v/vn pairs)",
                                (int)MESH_MAX_VERTS);
                if (k >= 2) {
                    if (it >= ntris)
                        return fail(&w, "internal: face count changed");
                    tris[3 * it + 0] = v0;
                    tris[3 * it + 1] = vprev;
                    tris[3 * it + 2] = vi;
                    it++;
                }
                if (k == 0)
                    v0 = vi;
                vprev = vi;
                k++;
            }
            if (k < 3)
                return fail(&w, "face needs at least 3 vertices, got %z", k);
            if (iface >= nfaces)
                return fail(&w, "internal: face count changed");
            face_ntris[iface++] = (uint32_t)(k - 2);
        }
        /* every other statement is ignored (o, g, s, usemtl, mtllib, l, p...) */
    }
    w.line = 0;
    if (it == 0)
        return fail(&w, "no faces in the mesh");

    te.top = top_keys; /* release the hash table */
    out_pos = bottom_alloc(&te, dd.n, sizeof *out_pos);
    out_nrm = bottom_alloc(&te, dd.n, sizeof *out_nrm);
    if (!out_pos || !out_nrm)
        return fail_nomem(&w, arena);
    for (size_t i = 0; i < dd.n; i++)
        out_pos[i] = in_pos[dd.key_pos[i]];

    /* Corners whose vn is the zero vector get a computed normal. */
    for (size_t i = 0; i < dd.n; i++) {
        const fx_vec3_t *n = dd.key_nrm[i] ? &in_nrm[dd.key_nrm[i] - 1] : NULL;
        if (n && n->x == 0 && n->y == 0 && n->z == 0) {
            dd.key_nrm[i] = 0;
            need_computed = 1;
        }
    }
    if (need_computed) {
        /*
         * Area-weighted vertex normals: a face's area vector is the sum of
         * the unnormalised cross products (p1 - p0) x (p2 - p0) of its fan
         * triangles (for a planar polygon, twice its area along its normal);
         * it is added once to each position the face uses (stamp = the last
         * face added to a position, + 1).
         * Overflow budget: edges are shifted right by sh so |e| <= 2^k with
         * 2k + 1 + bits(ntris) <= 63. A triangle's cross component is
         * <= 2^(2k+1); a position receives each face at most once, so its sum
         * covers at most ntris < 2^bits(ntris) triangles and stays below 2^63.
         * The shift is the same for the whole mesh, so the weights stay
         * proportional; sh = 0 unless the mesh spans more than about
         * 2^(k-16) units (k = 26 below 1024 triangles: 1024 units).
         */
        int64_t (*acc)[3] = top_alloc(&te, total.v, sizeof *acc);
        uint32_t *stamp = top_alloc(&te, total.v, sizeof *stamp);
        int64_t lo[3], hi[3], span = 0;
        unsigned k, sh, tb = bit_length(it);
        size_t t0 = 0;

        if (!acc || !stamp)
            return fail_nomem(&w, arena);
        memset(acc, 0, total.v * sizeof *acc);
        memset(stamp, 0, total.v * sizeof *stamp);
        lo[0] = hi[0] = in_pos[0].x;
        lo[1] = hi[1] = in_pos[0].y;
        lo[2] = hi[2] = in_pos[0].z;
        for (size_t i = 1; i < total.v; i++) {
            int64_t p[3] = { in_pos[i].x, in_pos[i].y, in_pos[i].z };
            for (int a = 0; a < 3; a++) {
                if (p[a] < lo[a])
                    lo[a] = p[a];
                if (p[a] > hi[a])
                    hi[a] = p[a];
            }
        }
        for (int a = 0; a < 3; a++)
            if (hi[a] - lo[a] > span)
                span = hi[a] - lo[a];
        k = (62u - tb) / 2u;
        sh = bit_length((uint64_t)span) > k ? bit_length((uint64_t)span) - k : 0u;
        for (size_t f = 0; f < iface; f++) {
            size_t m = face_ntris[f];
            int64_t fv[3] = { 0, 0, 0 };
            uint32_t fstamp = (uint32_t)f + 1u;
            for (size_t j = 0; j < m; j++) {
                const uint16_t *tri = &tris[3 * (t0 + j)];
                const fx_vec3_t *pa = &in_pos[dd.key_pos[tri[0]]];
                const fx_vec3_t *pb = &in_pos[dd.key_pos[tri[1]]];
                const fx_vec3_t *pc = &in_pos[dd.key_pos[tri[2]]];
                int64_t e1x = fx_asr64((int64_t)pb->x - pa->x, sh);
                int64_t e1y = fx_asr64((int64_t)pb->y - pa->y, sh);
                int64_t e1z = fx_asr64((int64_t)pb->z - pa->z, sh);
                int64_t e2x = fx_asr64((int64_t)pc->x - pa->x, sh);
                int64_t e2y = fx_asr64((int64_t)pc->y - pa->y, sh);
                int64_t e2z = fx_asr64((int64_t)pc->z - pa->z, sh);
                fv[0] += e1y * e2z - e1z * e2y;
                fv[1] += e1z * e2x - e1x * e2z;
                fv[2] += e1x * e2y - e1y * e2x;
            }
            /* the face's corners: v0, then the second corner of each fan
             * triangle, then the third corner of the last one */
            for (size_t j = 0; j <= m + 1; j++) {
                uint16_t v = j == 0 ? tris[3 * t0] : j <= m ? tris[3 * (t0 + j - 1) + 1]
                                                           : tris[3 * (t0 + m - 1) + 2];
                uint32_t p = dd.key_pos[v];
                if (stamp[p] == fstamp)
                    continue;
                stamp[p] = fstamp;
                acc[p][0] += fv[0];
                acc[p][1] += fv[1];
                acc[p][2] += fv[2];
            }
            t0 += m;
        }
        for (size_t i = 0; i < dd.n; i++) {
            const int64_t *sum = acc[dd.key_pos[i]];
            if (dd.key_nrm[i])
                continue;
            /* No area at all (degenerate faces, or opposite faces that
             * cancel): +y, a unit normal that lights like a floor. */
            if (!unit_vec(sum[0], sum[1], sum[2], &out_nrm[i])) {
                out_nrm[i].x = 0;
                out_nrm[i].y = Q16_ONE;
                out_nrm[i].z = 0;
            }
        }
    }
    for (size_t i = 0; i < dd.n; i++)
        if (dd.key_nrm[i])
            out_nrm[i] = in_nrm[dd.key_nrm[i] - 1];

    mesh->nverts = (uint32_t)dd.n;
    mesh->ntris = (uint32_t)it;
    mesh->pos = out_pos;
    mesh->normal = out_nrm;
    mesh->tris = tris;
    mesh->convex = (uint8_t)fx_mesh_convex(mesh);
    (void)fx_mesh_check(mesh); /* (a mesh that fails stays unchecked: the scene's check refuses it) */
    return 0;
}

int fx_obj_parse(fx_mesh_t *mesh, const char *text, size_t len, const char *filename,
                 fx_arena_t *arena, fx_parse_error_t *err)
{
    FX_ASSERT(mesh != NULL && arena != NULL && err != NULL);
    FX_ASSERT(text != NULL || len == 0);
    return obj_parse(mesh, text, len, filename, arena, arena->size, err);
}

/* ------------------------------------------------------------------ */
/* Scene                                                               */
/* ------------------------------------------------------------------ */

enum {
    R_LO = 1,       /* has a lower bound */
    R_HI = 2,       /* has an upper bound */
    R_LO_OPEN = 4,  /* the lower bound is excluded */
    R_HI_OPEN = 8,
    R_INT = 16,     /* integer */
    R_NONZERO = 32
};

typedef struct range {
    q16_16_t lo, hi;
    unsigned flags;
    const char *text;   /* completes "X must be ..." */
} range_t;

static const range_t r_unit = { 0, Q16_ONE, R_LO | R_HI, "in 0..1" };
static const range_t r_size = { Q16_INT(1), Q16_INT(FX_SCENE_MAX_SIZE), R_LO | R_HI | R_INT,
                                "an integer in 1..2048" };
static const range_t r_fov = { 0, Q16_INT(180), R_LO | R_HI | R_LO_OPEN | R_HI_OPEN,
                               "in (0, 180)" };
static const range_t r_positive = { 0, 0, R_LO | R_LO_OPEN, "> 0" };
static const range_t r_nonneg = { 0, 0, R_LO, ">= 0" };
static const range_t r_cutoff = { 0, Q16_INT(90), R_LO | R_HI | R_LO_OPEN, "in (0, 90]" };
static const range_t r_shininess = { Q16_INT(1), Q16_INT(1024), R_LO | R_HI, "in 1..1024" };
static const range_t r_shadow_n = { Q16_INT(8), Q16_INT(512), R_LO | R_HI | R_INT,
                                    "an integer in 8..512" };
static const range_t r_nonzero = { 0, 0, R_NONZERO, "non-zero" };
/* world positions: FX_WORLD_MAX (fixel/scene.h, derivation in src/scene.c) */
static const range_t r_world = { -Q16_INT(FX_WORLD_MAX), Q16_INT(FX_WORLD_MAX), R_LO | R_HI,
                                 "in -8192..8192 (the world range)" };
_Static_assert(FX_WORLD_MAX == 8192, "keep r_world's text in step with FX_WORLD_MAX");

static int in_range(const range_t *r, q16_16_t v)
{
    if ((r->flags & R_INT) && ((uint32_t)v & 0xFFFFu))
        return 0;
    if ((r->flags & R_NONZERO) && v == 0)
        return 0;
    if ((r->flags & R_LO) && ((r->flags & R_LO_OPEN) ? v <= r->lo : v < r->lo))
        return 0;
    if ((r->flags & R_HI) && ((r->flags & R_HI_OPEN) ? v >= r->hi : v > r->hi))
        return 0;
    return 1;
}

/* Names of materials or meshes -> their index: open addressing over the
 * element array (name of element i at names + i * stride), at most half
 * full, slots hold index + 1 (0 empty). Keeps lookups O(1) for scenes with
 * many materials and objects. */
typedef struct name_index {
    uint32_t *slot;
    size_t mask;
    const char *names;
    size_t stride;
} name_index_t;

static uint32_t hash_bytes(const char *s, size_t n)
{
    uint32_t h = 2166136261u; /* FNV-1a */
    for (size_t i = 0; i < n; i++) {
        h ^= (unsigned char)s[i];
        h *= 16777619u;
    }
    return h;
}

static int name_eq(const char *name, const tok_t *t)
{
    return t->n < FX_NAME_MAX && memcmp(name, t->s, t->n) == 0 && name[t->n] == '\0';
}

/* Table for up to cap names, from the top of the arena; 0 or -1 (no room). */
static int name_index_init(name_index_t *ix, two_ended_t *te, size_t cap, const char *names,
                           size_t stride)
{
    size_t size = 16;
    ix->slot = NULL;
    ix->mask = 0;
    ix->names = names;
    ix->stride = stride;
    if (cap == 0)
        return 0;
    while (size < cap || size - cap < cap) {
        if (size > SIZE_MAX / 16)
            return -1;
        size <<= 1;
    }
    ix->slot = top_alloc(te, size, sizeof *ix->slot);
    if (!ix->slot)
        return -1;
    memset(ix->slot, 0, size * sizeof *ix->slot);
    ix->mask = size - 1;
    return 0;
}

/* Index of the element named t, or -1 (then *free_slot is where it goes). */
static int name_find(const name_index_t *ix, const tok_t *t, size_t *free_slot)
{
    size_t h;
    *free_slot = 0;
    if (!ix->slot)
        return -1;
    h = hash_bytes(t->s, t->n) & ix->mask;
    while (ix->slot[h]) {
        uint32_t e = ix->slot[h] - 1u;
        if (name_eq(ix->names + e * ix->stride, t))
            return (int)e;
        h = (h + 1) & ix->mask;
    }
    *free_slot = h;
    return -1;
}

typedef struct st {
    where_t w;
    two_ended_t te;     /* bottom: the scene's arrays; top: the name indexes */
    name_index_t mat_ix, mesh_ix;
    fx_scene_t *scene;
    fx_arena_t *arena;
    fx_load_fn load;
    void *load_ctx;
    cur_t cur;          /* the rest of the current line */
    tok_t kw;           /* its statement keyword */
    fx_material_t *mats;
    fx_mesh_t *meshes;
    fx_object_t *objs;
    int *obj_lines;     /* the line of each object, for the range messages */
    size_t mats_cap, meshes_cap, objs_cap;
    int nmats, nmeshes, nobjs;
    /* line of the first statement of each kind that may appear once, 0 none */
    int line_fixel, line_size, line_camera, line_background, line_ambient, line_shadows,
        line_specular;
} st_t;

/* `count` numbers for keyword `what`, each checked against r (may be NULL). */
static int take_nums(st_t *st, const char *what, int count, const range_t *r, q16_16_t *out)
{
    for (int i = 0; i < count; i++) {
        tok_t t;
        int rc;
        if (!tok_next(&st->cur, &t)) {
            if (count == 1)
                return fail(&st->w, "missing value for '%s'", what);
            return fail(&st->w, "missing value for '%s' (takes %d numbers, got %d)", what, count,
                        i);
        }
        if (!tok_numeric(&t)) {
            if (count == 1)
                return fail(&st->w, "missing value for '%s' (got '%t')", what, &t);
            return fail(&st->w, "missing value for '%s' (takes %d numbers, got '%t')", what,
                        count, &t);
        }
        rc = parse_num(t.s, t.n, &out[i]);
        if (rc == -EINVAL)
            return fail(&st->w, "bad number '%t' for '%s'", &t, what);
        if (r && (rc || !in_range(r, out[i])))
            return fail(&st->w, "%s must be %s, got %t", what, r->text, &t);
        if (rc)
            return fail(&st->w, "%s value %t is out of range (|x| < 32768)", what, &t);
    }
    return 0;
}

static int take_vec3(st_t *st, const char *what, const range_t *r, fx_vec3_t *out)
{
    q16_16_t v[3];
    int rc = take_nums(st, what, 3, r, v);
    if (rc == 0) {
        out->x = v[0];
        out->y = v[1];
        out->z = v[2];
    }
    return rc;
}

static int take_rgb(st_t *st, const char *what, fx_rgb_t *out)
{
    q16_16_t v[3];
    int rc = take_nums(st, what, 3, &r_unit, v);
    if (rc == 0) {
        out->r = v[0];
        out->g = v[1];
        out->b = v[2];
    }
    return rc;
}

/* One word of a list; `allowed` lists them for messages ("on or off"). */
static int take_choice(st_t *st, const char *what, const char *const *choices,
                       const char *allowed, int *out)
{
    tok_t t;
    if (!tok_next(&st->cur, &t))
        return fail(&st->w, "missing value for '%s' (%s)", what, allowed);
    *out = tok_find(&t, choices);
    if (*out < 0)
        return fail(&st->w, "%s must be %s, got '%t'", what, allowed, &t);
    return 0;
}

static int expect_end(st_t *st)
{
    tok_t t;
    if (tok_next(&st->cur, &t))
        return fail(&st->w, "unexpected '%t' at the end of '%t'", &t, &st->kw);
    return 0;
}

/* A statement that may appear once; *line remembers where. */
static int once(st_t *st, int *line)
{
    if (*line)
        return fail(&st->w, "repeated '%t' statement (first at line %d)", &st->kw, *line);
    *line = st->w.line;
    return 0;
}

/*
 * The next option keyword of a statement: returns 1 with its index in
 * names (only those whose bit is set in `allowed`), 0 at the end of the
 * line, or -EINVAL for an unknown or repeated one.
 */
static int next_opt(st_t *st, const char *stmt, const char *const *names, unsigned allowed,
                    unsigned *seen, int *idx)
{
    tok_t t;
    int i;

    if (!tok_next(&st->cur, &t))
        return 0;
    i = tok_find(&t, names);
    if (i >= 0 && ((allowed >> i) & 1u)) {
        if ((*seen >> i) & 1u)
            return fail(&st->w, "repeated '%t' in '%s'", &t, stmt);
        *seen |= 1u << i;
        *idx = i;
        return 1;
    }
    if (tok_numeric(&t))
        return fail(&st->w, "unexpected value '%t' in '%s'", &t, stmt);
    return fail(&st->w, "unknown keyword '%t' in '%s'", &t, stmt);
}

/* Every required option present, or an error naming the first missing one. */
static int check_required(st_t *st, const char *stmt, const char *const *names,
                          unsigned required, unsigned seen)
{
    for (int i = 0; names[i]; i++)
        if (((required & ~seen) >> i) & 1u)
            return fail(&st->w, "missing '%s' in '%s'", names[i], stmt);
    return 0;
}

static int take_name(st_t *st, const char *what, tok_t *t)
{
    if (!tok_next(&st->cur, t))
        return fail(&st->w, "missing %s name", what);
    if (t->n >= FX_NAME_MAX)
        return fail(&st->w, "%s name '%t' is too long (at most %d bytes)", what, t,
                    FX_NAME_MAX - 1);
    return 0;
}

static void set_name(char *dst, const tok_t *t)
{
    memcpy(dst, t->s, t->n); /* t->n < FX_NAME_MAX, checked by take_name */
    memset(dst + t->n, 0, FX_NAME_MAX - t->n);
}

/* Same exact test as view_degenerate in src/scene.c: 1 for eye == target,
 * 2 for up parallel to target - eye (or up == 0). Products < 2^63. */
static int camera_degenerate(const fx_camera_t *c)
{
    int64_t dx = (int64_t)c->target.x - c->eye.x;
    int64_t dy = (int64_t)c->target.y - c->eye.y;
    int64_t dz = (int64_t)c->target.z - c->eye.z;
    int64_t ux = c->up.x, uy = c->up.y, uz = c->up.z;

    if (dx == 0 && dy == 0 && dz == 0)
        return 1;
    if (dy * uz == dz * uy && dz * ux == dx * uz && dx * uy == dy * ux)
        return 2;
    return 0;
}

static int stmt_fixel(st_t *st)
{
    tok_t t;
    q16_16_t v;
    int rc = once(st, &st->line_fixel);
    if (rc)
        return rc;
    if (!tok_next(&st->cur, &t))
        return fail(&st->w, "missing version in 'fixel' (expected 'fixel 1')");
    if (parse_num(t.s, t.n, &v) != 0 || v != Q16_ONE)
        return fail(&st->w, "unsupported version '%t' (this parser reads version 1)", &t);
    return expect_end(st);
}

static int stmt_size(st_t *st)
{
    q16_16_t w = 0, h = 0;
    int rc = once(st, &st->line_size);
    if (!rc)
        rc = take_nums(st, "width", 1, &r_size, &w);
    if (!rc)
        rc = take_nums(st, "height", 1, &r_size, &h);
    if (!rc)
        rc = expect_end(st);
    if (!rc) {
        st->scene->width = (int)(w / Q16_ONE);
        st->scene->height = (int)(h / Q16_ONE);
    }
    return rc;
}

static int stmt_background(st_t *st)
{
    int rc = once(st, &st->line_background);
    if (!rc)
        rc = take_rgb(st, "background", &st->scene->background);
    return rc ? rc : expect_end(st);
}

static int stmt_ambient(st_t *st)
{
    int rc = once(st, &st->line_ambient);
    if (!rc)
        rc = take_rgb(st, "ambient", &st->scene->ambient);
    return rc ? rc : expect_end(st);
}

static int stmt_camera(st_t *st)
{
    static const char *const opts[] = { "eye", "target", "up", "fov", "near", "far", NULL };
    fx_camera_t cam;
    unsigned seen = 0;
    int idx = 0, rc;

    memset(&cam, 0, sizeof cam);
    rc = once(st, &st->line_camera);
    if (rc)
        return rc;
    while ((rc = next_opt(st, "camera", opts, 0x3Fu, &seen, &idx)) > 0) {
        rc = 0;
        switch (idx) {
        case 0: rc = take_vec3(st, "eye", &r_world, &cam.eye); break;
        case 1: rc = take_vec3(st, "target", &r_world, &cam.target); break;
        case 2: rc = take_vec3(st, "up", NULL, &cam.up); break;
        case 3: rc = take_nums(st, "fov", 1, &r_fov, &cam.fov_deg); break;
        case 4: rc = take_nums(st, "near", 1, &r_positive, &cam.near_z); break;
        default: rc = take_nums(st, "far", 1, &r_positive, &cam.far_z); break;
        }
        if (rc)
            return rc;
    }
    if (rc < 0)
        return rc;
    rc = check_required(st, "camera", opts, 0x3Fu, seen);
    if (rc)
        return rc;
    if (cam.far_z <= cam.near_z)
        return fail(&st->w, "far must be greater than near");
    /* the depth range of src/scene.c (depth q = near / w down to 2^-16) */
    if ((int64_t)cam.far_z > (int64_t)cam.near_z * 65536)
        return fail(&st->w, "far must be at most 65536 * near (depth is near / w in 16 bits)");
    switch (camera_degenerate(&cam)) {
    case 1:
        return fail(&st->w, "camera eye and target are the same point");
    case 2:
        return fail(&st->w, "camera up is parallel to the view direction (or zero)");
    default:
        break;
    }
    st->scene->camera = cam;
    return 0;
}

enum {
    L_POS = 1u << 0, L_DIR = 1u << 1, L_CUTOFF = 1u << 2, L_EXPONENT = 1u << 3,
    L_DIFFUSE = 1u << 4, L_SPECULAR = 1u << 5, L_ATTEN = 1u << 6, L_SHADOW = 1u << 7
};

static int stmt_light(st_t *st)
{
    static const char *const types[] = { "directional", "point", "spot", NULL };
    static const char *const opts[] = { "pos", "dir", "cutoff", "exponent", "diffuse",
                                        "specular", "atten", "shadow", NULL };
    static const char *const names[] = { "light directional", "light point", "light spot" };
    static const unsigned allowed[] = {
        L_DIR | L_DIFFUSE | L_SPECULAR | L_SHADOW,
        L_POS | L_DIFFUSE | L_SPECULAR | L_ATTEN | L_SHADOW,
        L_POS | L_DIR | L_CUTOFF | L_EXPONENT | L_DIFFUSE | L_SPECULAR | L_ATTEN | L_SHADOW,
    };
    static const unsigned required[] = {
        L_DIR | L_DIFFUSE | L_SPECULAR,
        L_POS | L_DIFFUSE | L_SPECULAR,
        L_POS | L_DIR | L_CUTOFF | L_EXPONENT | L_DIFFUSE | L_SPECULAR,
    };
    fx_scene_t *sc = st->scene;
    fx_light_t lt;
    tok_t t;
    unsigned seen = 0;
    int type, idx = 0, rc;

    if (sc->nlights >= FX_MAX_LIGHTS)
        return fail(&st->w, "too many lights (at most %d)", FX_MAX_LIGHTS);
    if (!tok_next(&st->cur, &t))
        return fail(&st->w, "missing light type (directional, point or spot)");
    type = tok_find(&t, types);
    if (type < 0)
        return fail(&st->w, "unknown light type '%t' (directional, point or spot)", &t);
    memset(&lt, 0, sizeof lt);
    lt.type = (fx_light_type_t)type;
    lt.kc = Q16_ONE; /* atten 1 0 0 */
    while ((rc = next_opt(st, names[type], opts, allowed[type], &seen, &idx)) > 0) {
        rc = 0;
        switch (1u << idx) {
        case L_POS:
            rc = take_vec3(st, "pos", &r_world, &lt.pos);
            break;
        case L_DIR:
            rc = take_vec3(st, "dir", NULL, &lt.dir);
            if (!rc && lt.dir.x == 0 && lt.dir.y == 0 && lt.dir.z == 0)
                rc = fail(&st->w, "light dir must be non-zero");
            break;
        case L_CUTOFF:
            rc = take_nums(st, "cutoff", 1, &r_cutoff, &lt.cutoff_deg);
            break;
        case L_EXPONENT:
            rc = take_nums(st, "exponent", 1, &r_nonneg, &lt.exponent);
            break;
        case L_DIFFUSE:
            rc = take_rgb(st, "diffuse", &lt.diffuse);
            break;
        case L_SPECULAR:
            rc = take_rgb(st, "specular", &lt.specular);
            break;
        case L_ATTEN: {
            q16_16_t k[3];
            rc = take_nums(st, "atten", 3, &r_nonneg, k);
            if (!rc && k[0] == 0 && k[1] == 0 && k[2] == 0)
                rc = fail(&st->w, "atten KC KL KQ must not all be zero");
            lt.kc = k[0];
            lt.kl = k[1];
            lt.kq = k[2];
            break;
        }
        default:
            lt.shadow = 1;
            break;
        }
        if (rc)
            return rc;
    }
    if (rc < 0)
        return rc;
    rc = check_required(st, names[type], opts, required[type], seen);
    if (rc)
        return rc;
    sc->lights[sc->nlights++] = lt;
    return 0;
}

static int stmt_material(st_t *st)
{
    static const char *const opts[] = { "ambient", "diffuse", "specular", "shininess", NULL };
    fx_material_t m;
    tok_t name;
    size_t slot;
    unsigned seen = 0;
    int idx = 0, rc;

    rc = take_name(st, "material", &name);
    if (rc)
        return rc;
    if (name_find(&st->mat_ix, &name, &slot) >= 0)
        return fail(&st->w, "duplicate material name '%t'", &name);
    if ((size_t)st->nmats >= st->mats_cap || st->nmats >= (int)UINT16_MAX)
        return fail(&st->w, "too many materials");
    memset(&m, 0, sizeof m);
    set_name(m.name, &name);
    while ((rc = next_opt(st, "material", opts, 0xFu, &seen, &idx)) > 0) {
        rc = 0;
        switch (idx) {
        case 0: rc = take_rgb(st, "ambient", &m.ambient); break;
        case 1: rc = take_rgb(st, "diffuse", &m.diffuse); break;
        case 2: rc = take_rgb(st, "specular", &m.specular); break;
        default: rc = take_nums(st, "shininess", 1, &r_shininess, &m.shininess); break;
        }
        if (rc)
            return rc;
    }
    if (rc < 0)
        return rc;
    rc = check_required(st, "material", opts, 0xFu, seen);
    if (rc)
        return rc;
    st->mats[st->nmats] = m;
    st->mat_ix.slot[slot] = (uint32_t)++st->nmats;
    return 0;
}

static int stmt_mesh(st_t *st)
{
    tok_t name, path;
    const char *text = NULL;
    size_t len = 0;
    char *cpath;
    fx_mesh_t m;
    size_t slot;
    int rc;

    rc = take_name(st, "mesh", &name);
    if (rc)
        return rc;
    if (!tok_next(&st->cur, &path))
        return fail(&st->w, "missing file for mesh '%t'", &name);
    rc = expect_end(st);
    if (rc)
        return rc;
    if (name_find(&st->mesh_ix, &name, &slot) >= 0)
        return fail(&st->w, "duplicate mesh name '%t'", &name);
    if ((size_t)st->nmeshes >= st->meshes_cap || st->nmeshes >= (int)UINT16_MAX)
        return fail(&st->w, "too many meshes");
    if (!st->load)
        return fail(&st->w, "mesh '%t': no loader to read '%t'", &name, &path);
    /* The path as written, NUL-terminated; kept for the OBJ's messages. */
    cpath = bottom_alloc(&st->te, path.n + 1, 1);
    if (!cpath)
        return fail_nomem(&st->w, st->arena);
    memcpy(cpath, path.s, path.n);
    cpath[path.n] = '\0';

    err_clear(st->w.err);
    rc = st->load(st->load_ctx, cpath, &text, &len, st->w.err);
    if (rc != 0) {
        if (rc > 0)
            rc = -EIO;
        if (!st->w.err->message[0])
            err_set(st->w.err, st->w.file, st->w.line, "cannot load mesh file '%s'", cpath);
        else if (!st->w.err->file[0]) {
            copy_cstr(st->w.err->file, sizeof st->w.err->file, st->w.file);
            st->w.err->line = st->w.line;
        } else if (st->w.err->line == 0) {
            /* "FILE.obj: No such file or directory" becomes
             * "SCENE:LINE: mesh 'NAME': FILE.obj: No such file or directory" */
            char lfile[sizeof st->w.err->file], lmsg[sizeof st->w.err->message];
            copy_cstr(lfile, sizeof lfile, st->w.err->file);
            copy_cstr(lmsg, sizeof lmsg, st->w.err->message);
            err_set(st->w.err, st->w.file, st->w.line, "mesh '%t': %s: %s", &name, lfile, lmsg);
        }
        return rc;
    }
    err_clear(st->w.err);
    if (!text && len)
        return fail(&st->w, "mesh loader gave no text for '%s'", cpath);
    rc = obj_parse(&m, text, len, cpath, st->arena, st->te.top, st->w.err);
    if (rc)
        return rc;
    set_name(m.name, &name);
    st->meshes[st->nmeshes] = m;
    st->mesh_ix.slot[slot] = (uint32_t)++st->nmeshes;
    return 0;
}

static int stmt_object(st_t *st)
{
    static const char *const opts[] = { "material", "shading", "scale", "rotate",
                                        "translate", "cull", "cast", NULL };
    static const char *const shadings[] = { "flat", "gouraud", "phong", NULL };
    static const char *const culls[] = { "back", "none", NULL };
    static const char *const onoff[] = { "on", "off", NULL };
    fx_object_t o;
    tok_t t;
    unsigned seen = 0;
    size_t slot;
    int idx = 0, rc, mesh, choice = 0;

    if (!tok_next(&st->cur, &t))
        return fail(&st->w, "missing mesh name in 'object'");
    mesh = name_find(&st->mesh_ix, &t, &slot);
    if (mesh < 0)
        return fail(&st->w, "unknown mesh '%t'", &t);
    if ((size_t)st->nobjs >= st->objs_cap)
        return fail(&st->w, "too many objects");
    memset(&o, 0, sizeof o);
    o.mesh = (uint16_t)mesh;
    o.shading = FX_SHADE_GOURAUD;
    o.scale.x = o.scale.y = o.scale.z = Q16_ONE;
    o.cull_back = 1;
    o.cast = 1;
    while ((rc = next_opt(st, "object", opts, 0x7Fu, &seen, &idx)) > 0) {
        rc = 0;
        switch (idx) {
        case 0: {
            int mat;
            if (!tok_next(&st->cur, &t))
                return fail(&st->w, "missing value for 'material'");
            mat = name_find(&st->mat_ix, &t, &slot);
            if (mat < 0)
                return fail(&st->w, "unknown material '%t'", &t);
            o.material = (uint16_t)mat;
            break;
        }
        case 1:
            rc = take_choice(st, "shading", shadings, "flat, gouraud or phong", &choice);
            o.shading = (fx_shading_t)choice;
            break;
        case 2: {
            /* scale S | scale SX SY SZ: count the numbers that follow */
            cur_t peek = st->cur;
            int n = 0;
            while (n < 3 && tok_next(&peek, &t) && tok_numeric(&t))
                n++;
            if (n == 2)
                return fail(&st->w, "scale takes 1 or 3 numbers, got 2");
            if (n == 3) {
                rc = take_vec3(st, "scale", &r_nonzero, &o.scale);
            } else {
                rc = take_nums(st, "scale", 1, &r_nonzero, &o.scale.x);
                o.scale.y = o.scale.z = o.scale.x;
            }
            break;
        }
        case 3: rc = take_vec3(st, "rotate", NULL, &o.rotate_deg); break;
        case 4: rc = take_vec3(st, "translate", NULL, &o.translate); break;
        case 5:
            rc = take_choice(st, "cull", culls, "back or none", &choice);
            o.cull_back = choice == 0;
            break;
        default:
            rc = take_choice(st, "cast", onoff, "on or off", &choice);
            o.cast = choice == 0;
            break;
        }
        if (rc)
            return rc;
    }
    if (rc < 0)
        return rc;
    rc = check_required(st, "object", opts, 0x1u, seen);
    if (rc)
        return rc;
    st->obj_lines[st->nobjs] = st->w.line;
    st->objs[st->nobjs++] = o;
    return 0;
}

static int stmt_shadows(st_t *st)
{
    static const char *const modes[] = { "none", "buffer", "plane", NULL };
    static const char *const opts[] = { "bias", NULL };
    fx_scene_t *sc = st->scene;
    int mode = 0, rc, idx = 0;
    unsigned seen = 0;

    rc = once(st, &st->line_shadows);
    if (!rc)
        rc = take_choice(st, "shadows", modes, "none, buffer N or plane A B C D", &mode);
    if (rc)
        return rc;
    sc->shadow_mode = (fx_shadow_mode_t)mode;
    if (mode == FX_SHADOWS_BUFFER) {
        q16_16_t n;
        rc = take_nums(st, "buffer", 1, &r_shadow_n, &n);
        if (rc)
            return rc;
        sc->shadow_size = (int)(n / Q16_ONE);
        while ((rc = next_opt(st, "shadows buffer", opts, 1u, &seen, &idx)) > 0) {
            rc = take_nums(st, "bias", 1, NULL, &sc->shadow_bias);
            if (rc)
                return rc;
            sc->shadow_bias_set = 1;
        }
        return rc;
    }
    if (mode == FX_SHADOWS_PLANE) {
        rc = take_nums(st, "plane", 4, NULL, sc->shadow_plane);
        if (rc)
            return rc;
        if (sc->shadow_plane[0] == 0 && sc->shadow_plane[1] == 0 && sc->shadow_plane[2] == 0)
            return fail(&st->w, "shadows plane A B C must not all be zero");
    }
    return expect_end(st);
}

static int stmt_specular(st_t *st)
{
    static const char *const models[] = { "blinn", "phong", NULL };
    int model = 0;
    int rc = once(st, &st->line_specular);
    if (!rc)
        rc = take_choice(st, "specular", models, "blinn or phong", &model);
    if (rc)
        return rc;
    st->scene->specular_model = (fx_specular_model_t)model;
    return expect_end(st);
}

/* The ranges that depend on more than one statement (fixel/scene.h
 * RANGES), reported at the camera's or the object's line. */
static int range_check(st_t *st)
{
    st->w.line = st->line_camera;
    switch (fx_scene_camera_range(st->scene)) {
    case FX_RANGE_OK:
        break;
    case FX_RANGE_VIEW:
        return fail(&st->w, "camera up is too close to the view direction (no view basis)");
    case FX_RANGE_PROJ:
        return fail(&st->w, "fov too narrow for the image: cot(fov/2) * max(1, height/width) "
                            "must be below 32767");
    case FX_RANGE_ZOOM:
        return fail(&st->w, "camera eye too far from the origin for this fov: cot(fov/2) * "
                            "max(1, height/width) * distance must be below 32000");
    default:
        return fail(&st->w, "camera outside the world range -8192..8192");
    }
    for (int i = 0; i < st->nobjs; i++) {
        st->w.line = st->obj_lines[i];
        switch (fx_scene_object_range(st->scene, i)) {
        case FX_RANGE_OK:
            break;
        case FX_RANGE_WORLD:
            return fail(&st->w, "object reaches beyond the world range -8192..8192 "
                                "(mesh extent * scale + translate)");
        default:
            return fail(&st->w, "object beyond the clip-space range seen from the camera "
                                "(|x|, |y|, w of its vertices must stay below 32000 * "
                                "cot(fov/2) units; narrower fov or farther off the axis)");
        }
    }
    st->w.line = 0;
    return 0;
}

static const struct {
    const char *name;
    int (*fn)(st_t *st);
} statements[] = {
    { "fixel", stmt_fixel },       { "size", stmt_size },         { "background", stmt_background },
    { "camera", stmt_camera },     { "ambient", stmt_ambient },   { "light", stmt_light },
    { "material", stmt_material }, { "mesh", stmt_mesh },         { "object", stmt_object },
    { "shadows", stmt_shadows },   { "specular", stmt_specular },
};

int fx_scene_parse(fx_scene_t *scene, const char *text, size_t len, const char *filename,
                   fx_load_fn load, void *load_ctx, fx_arena_t *arena, fx_parse_error_t *err)
{
    st_t st;
    lines_t l;
    cur_t c;
    tok_t t;
    int rc;

    FX_ASSERT(scene != NULL && arena != NULL && err != NULL);
    FX_ASSERT(text != NULL || len == 0);
    err_clear(err);
    fx_scene_defaults(scene);
    memset(&st, 0, sizeof st);
    st.w.err = err;
    st.w.file = filename;
    st.te.a = arena;
    st.te.top = arena->size;
    st.scene = scene;
    st.arena = arena;
    st.load = load;
    st.load_ctx = load_ctx;

    /* Pass 1: count materials, meshes and objects to size their arrays. */
    lines_init(&l, text, len);
    while (lines_next(&l, &c) == LINE_OK) {
        if (!tok_next(&c, &t))
            continue;
        if (tok_is(&t, "material"))
            st.mats_cap++;
        else if (tok_is(&t, "mesh"))
            st.meshes_cap++;
        else if (tok_is(&t, "object"))
            st.objs_cap++;
    }
    if (st.mats_cap) {
        st.mats = bottom_alloc(&st.te, st.mats_cap, sizeof *st.mats);
        if (!st.mats)
            return fail_nomem(&st.w, arena);
    }
    if (st.meshes_cap) {
        st.meshes = bottom_alloc(&st.te, st.meshes_cap, sizeof *st.meshes);
        if (!st.meshes)
            return fail_nomem(&st.w, arena);
    }
    if (st.objs_cap) {
        st.objs = bottom_alloc(&st.te, st.objs_cap, sizeof *st.objs);
        st.obj_lines = st.objs ? top_alloc(&st.te, st.objs_cap, sizeof *st.obj_lines) : NULL;
        if (!st.objs || !st.obj_lines)
            return fail_nomem(&st.w, arena);
    }

    if (name_index_init(&st.mat_ix, &st.te, st.mats_cap, st.mats ? st.mats[0].name : NULL,
                        sizeof *st.mats) ||
        name_index_init(&st.mesh_ix, &st.te, st.meshes_cap,
                        st.meshes ? st.meshes[0].name : NULL, sizeof *st.meshes))
        return fail_nomem(&st.w, arena);

    /* Pass 2: the statements. */
    lines_init(&l, text, len);
    while ((rc = lines_next(&l, &st.cur)) != LINE_END) {
        size_t i;
        st.w.line = l.line;
        if (rc < 0)
            return line_fail(&st.w, rc);
        if (!tok_next(&st.cur, &st.kw))
            continue;
        if (!st.line_fixel && !tok_is(&st.kw, "fixel"))
            return fail(&st.w, "the first statement must be 'fixel 1', got '%t'", &st.kw);
        for (i = 0; i < sizeof statements / sizeof statements[0]; i++)
            if (tok_is(&st.kw, statements[i].name))
                break;
        if (i == sizeof statements / sizeof statements[0])
            return fail(&st.w, "unknown statement '%t'", &st.kw);
        rc = statements[i].fn(&st);
        if (rc)
            return rc;
    }

    st.w.line = 0;
    if (!st.line_fixel)
        return fail(&st.w, "missing 'fixel 1' statement");
    if (!st.line_size)
        return fail(&st.w, "missing 'size' statement");
    if (!st.line_camera)
        return fail(&st.w, "missing 'camera' statement");
    scene->nmaterials = st.nmats;
    scene->materials = st.mats;
    scene->nmeshes = st.nmeshes;
    scene->meshes = st.meshes;
    scene->nobjects = st.nobjs;
    scene->objects = st.objs;
    rc = range_check(&st);
    if (rc)
        return rc;
    if (fx_scene_validate(scene) != 0)
        return fail(&st.w, "internal: the parsed scene fails fx_scene_validate");
    return 0;
}
