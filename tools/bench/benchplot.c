/*
 * fixel-benchplot: turn the benchmark's results.csv into a readable report
 * (report.md), one plot per scene (SCENE.svg) and the targets table.
 *
 *   fixel-benchplot RESULTS.csv [--outdir DIR] [--report FILE] [--notes FILE]
 *                   [--no-svg] [--target-scene NAME] [--target-config NAME]
 *
 * A host tool (floating point, heap). It reads the CSV whole and checks it
 * before writing anything: a bad file is rejected with "FILE:LINE: message"
 * and exit status 1, and no output is written.
 *
 * INPUT: comma-separated, first line the header, fields may be quoted ("a,b",
 *   "" for a quote), LF or CRLF line ends. Columns are found by name, in any
 *   order; unknown columns are ignored. Required: scene, config, shading,
 *   host_ir, m0_insn, m3_insn, ram_bytes, code_bytes, psnr_db, max_err,
 *   pct_le1, coverage_diff_pct. Optional, used when present: pct_le2,
 *   psnr_all_db, max_err_all, pct_le1_all, m0_ram_bytes, fixel_code_bytes,
 *   fw_frame_ok, band, flags, shadow_agree_pct. A measurement may be empty (not measured);
 *   a present one must be a number: counts are >= 0, shares 0..100, PSNR a
 *   number or "inf". scene, config and shading are non-empty and each
 *   (scene, config, shading) appears once.
 *
 * PARETO FRONTIER (per scene and shading mode; every mode is measured against
 *   its own reference image, so errors of two modes are not comparable): a
 *   row dominates another when its instructions are <= and its pct_le1 >=,
 *   one of them strictly. The frontier is the rows no other row dominates;
 *   rows without an instruction count or without pct_le1 are not ranked.
 *   Instructions are host_ir; for a scene without any host_ir, m0_insn, then
 *   m3_insn (the plot and the report say which).
 *
 * OUTPUT: DIR/report.md (or --report FILE), DIR/SCENE.svg for each scene
 *   (the scene name after its last '/', other characters than [A-Za-z0-9._-]
 *   replaced by '_'), and on stdout the targets table: the three shading
 *   modes of the target scene (default "sphere") in the target configuration
 *   (default "default") against the thresholds of the issue, each MET, NOT
 *   MET or NOT MEASURED. --notes FILE adds its lines to the report as a list.
 * Exit status: 0 written (whether targets are met or not); 1 bad arguments,
 * a bad CSV or a failed write.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BP_PROG "fixel-benchplot"
#define BP_MAX_COLS 64
#define BP_MAX_ROWS 20000
#define BP_MAX_LINE 8192
#define BP_MAX_FIELD 512

/* ---- columns ------------------------------------------------------------ */

typedef enum col_kind {
    K_TEXT,     /* any text */
    K_NAME,     /* non-empty text */
    K_COUNT,    /* number >= 0 */
    K_PCT,      /* 0..100 */
    K_PSNR      /* number or "inf" */
} col_kind_t;

enum {
    C_SCENE, C_CONFIG, C_SHADING, C_HOST_IR, C_M0, C_M3, C_RAM, C_CODE, C_PSNR, C_MAXERR,
    C_LE1, C_COV, /* required above, optional below */
    C_LE2, C_PSNR_ALL, C_MAXERR_ALL, C_LE1_ALL, C_M0_RAM, C_FIXEL_CODE, C_FW_OK, C_BAND,
    C_FLAGS, C_SHADOW, C_NKNOWN
};
#define C_NREQUIRED (C_COV + 1)

typedef struct col_def {
    const char *name;
    col_kind_t kind;
    const char *title;      /* report column heading */
} col_def_t;

static const col_def_t cols[C_NKNOWN] = {
    {"scene", K_NAME, "scene"},
    {"config", K_NAME, "config"},
    {"shading", K_NAME, "shading"},
    {"host_ir", K_COUNT, "host instr."},
    {"m0_insn", K_COUNT, "M0 instr."},
    {"m3_insn", K_COUNT, "M3 instr."},
    {"ram_bytes", K_COUNT, "RAM B"},
    {"code_bytes", K_COUNT, "code B"},
    {"psnr_db", K_PSNR, "PSNR dB"},
    {"max_err", K_COUNT, "max err"},
    {"pct_le1", K_PCT, "<=1 LSB %"},
    {"coverage_diff_pct", K_PCT, "cov. diff %"},
    {"pct_le2", K_PCT, "<=2 LSB %"},
    {"psnr_all_db", K_PSNR, "PSNR all dB"},
    {"max_err_all", K_COUNT, "max err all"},
    {"pct_le1_all", K_PCT, "<=1 LSB all %"},
    {"m0_ram_bytes", K_COUNT, "M0 RAM B"},
    {"fixel_code_bytes", K_COUNT, "fixel code B"},
    {"fw_frame_ok", K_TEXT, "fw frame"},
    {"band", K_TEXT, "band"},
    {"flags", K_TEXT, "flags"},
    {"shadow_agree_pct", K_PCT, "shadow agree %"},
};

/* ---- the table ---------------------------------------------------------- */

typedef struct row {
    char *f[C_NKNOWN];      /* known columns ("" when the column is absent) */
    double v[C_NKNOWN];     /* numeric value when has[] */
    int has[C_NKNOWN];
    int line;
    int pareto;             /* on its (scene, shading) frontier */
} row_t;

typedef struct table {
    const char *path;
    int present[C_NKNOWN];
    row_t *rows;
    int nrows;
} table_t;

static int fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int fail(const char *fmt, ...)
{
    va_list ap;
    fputs(BP_PROG ": ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return -1;
}

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* Split one CSV line (no line end) into fields. Returns the number of
 * fields, or -1 with a message in err. */
static int split_csv(const char *line, char fields[][BP_MAX_FIELD], int max, char *err,
                     size_t errlen)
{
    int n = 0;
    const char *p = line;
    for (;;) {
        size_t k = 0;
        if (n == max) {
            snprintf(err, errlen, "more than %d fields", max);
            return -1;
        }
        if (*p == '"') {
            p++;
            for (;;) {
                if (*p == '\0') {
                    snprintf(err, errlen, "unterminated quoted field %d", n + 1);
                    return -1;
                }
                if (*p == '"') {
                    if (p[1] == '"') {
                        p++;
                    } else {
                        p++;
                        break;
                    }
                }
                if (k + 1 >= BP_MAX_FIELD) {
                    snprintf(err, errlen, "field %d longer than %d bytes", n + 1,
                             BP_MAX_FIELD - 1);
                    return -1;
                }
                fields[n][k++] = *p++;
            }
            if (*p != ',' && *p != '\0') {
                snprintf(err, errlen, "text after the closing quote of field %d", n + 1);
                return -1;
            }
        } else {
            while (*p != ',' && *p != '\0') {
                if (*p == '"') {
                    snprintf(err, errlen, "quote inside unquoted field %d", n + 1);
                    return -1;
                }
                if (k + 1 >= BP_MAX_FIELD) {
                    snprintf(err, errlen, "field %d longer than %d bytes", n + 1,
                             BP_MAX_FIELD - 1);
                    return -1;
                }
                fields[n][k++] = *p++;
            }
        }
        fields[n][k] = '\0';
        n++;
        if (*p == '\0')
            return n;
        p++;    /* the comma */
    }
}

/* Check a field of the given kind; on success *v is its value (0 and
 * *has = 0 when empty). Returns 0 or -1 with a message. */
static int parse_value(const char *s, col_kind_t kind, double *v, int *has, char *err,
                       size_t errlen)
{
    char *end;
    *v = 0.0;
    *has = 0;
    if (kind == K_TEXT)
        return 0;
    if (kind == K_NAME) {
        if (!*s) {
            snprintf(err, errlen, "empty name");
            return -1;
        }
        return 0;
    }
    if (!*s)
        return 0;
    if (kind == K_PSNR && !strcmp(s, "inf")) {
        *v = HUGE_VAL;
        *has = 1;
        return 0;
    }
    errno = 0;
    *v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(*v)) {
        snprintf(err, errlen, "'%s' is not a number", s);
        return -1;
    }
    if (kind == K_COUNT && *v < 0.0) {
        snprintf(err, errlen, "'%s' is negative", s);
        return -1;
    }
    if (kind == K_PCT && (*v < 0.0 || *v > 100.0)) {
        snprintf(err, errlen, "'%s' is not a percentage 0..100", s);
        return -1;
    }
    *has = 1;
    return 0;
}

static void table_free(table_t *t)
{
    for (int i = 0; i < t->nrows; i++)
        for (int c = 0; c < C_NKNOWN; c++)
            free(t->rows[i].f[c]);
    free(t->rows);
    t->rows = NULL;
    t->nrows = 0;
}

/* Read the next line into buf (line end removed). Returns 1, 0 at EOF, -1
 * when the line is too long or holds a NUL. */
static int read_line(FILE *f, char *buf, size_t n)
{
    size_t k = 0;
    int ch;
    while ((ch = fgetc(f)) != EOF) {
        if (ch == '\n')
            break;
        if (ch == '\0' || k + 1 >= n)
            return -1;
        buf[k++] = (char)ch;
    }
    if (ch == EOF && k == 0)
        return 0;
    if (k > 0 && buf[k - 1] == '\r')
        k--;
    buf[k] = '\0';
    return 1;
}

static int table_read(table_t *t, const char *path)
{
    static char line[BP_MAX_LINE];
    static char fields[BP_MAX_COLS][BP_MAX_FIELD];
    char err[256];
    int map[BP_MAX_COLS];   /* file column -> known column or -1 */
    int ncols = 0, lineno = 0, rc = -1, r;
    FILE *f = fopen(path, "rb");

    memset(t, 0, sizeof *t);
    t->path = path;
    if (!f)
        return fail("%s: %s", path, strerror(errno));
    while ((r = read_line(f, line, sizeof line)) != 0) {
        lineno++;
        if (r < 0) {
            fail("%s:%d: line too long or not text", path, lineno);
            goto out;
        }
        if (lineno > 1 && line[0] == '\0')
            continue;   /* blank lines between rows */
        int n = split_csv(line, fields, BP_MAX_COLS, err, sizeof err);
        if (n < 0) {
            fail("%s:%d: %s", path, lineno, err);
            goto out;
        }
        if (lineno == 1) {
            ncols = n;
            for (int i = 0; i < n; i++) {
                map[i] = -1;
                for (int c = 0; c < C_NKNOWN; c++) {
                    if (!strcmp(fields[i], cols[c].name)) {
                        if (t->present[c]) {
                            fail("%s:1: column '%s' given twice", path, cols[c].name);
                            goto out;
                        }
                        map[i] = c;
                        t->present[c] = 1;
                    }
                }
            }
            for (int c = 0; c < C_NREQUIRED; c++) {
                if (!t->present[c]) {
                    fail("%s:1: no column '%s' in the header", path, cols[c].name);
                    goto out;
                }
            }
            continue;
        }
        if (n != ncols) {
            fail("%s:%d: %d fields, the header has %d", path, lineno, n, ncols);
            goto out;
        }
        if (t->nrows == BP_MAX_ROWS) {
            fail("%s:%d: more than %d rows", path, lineno, BP_MAX_ROWS);
            goto out;
        }
        if (t->nrows % 64 == 0) {
            row_t *nr = realloc(t->rows, (size_t)(t->nrows + 64) * sizeof *nr);
            if (!nr) {
                fail("out of memory");
                goto out;
            }
            t->rows = nr;
        }
        row_t *row = &t->rows[t->nrows++];
        memset(row, 0, sizeof *row);
        row->line = lineno;
        for (int c = 0; c < C_NKNOWN; c++) {
            row->f[c] = NULL;
        }
        for (int i = 0; i < n; i++) {
            if (map[i] < 0)
                continue;
            row->f[map[i]] = dup_str(fields[i]);
        }
        for (int c = 0; c < C_NKNOWN; c++) {
            if (!row->f[c])
                row->f[c] = dup_str("");
            if (!row->f[c]) {
                fail("out of memory");
                goto out;
            }
            if (parse_value(row->f[c], cols[c].kind, &row->v[c], &row->has[c], err,
                            sizeof err) != 0 &&
                t->present[c]) {
                fail("%s:%d: column %s: %s", path, lineno, cols[c].name, err);
                goto out;
            }
        }
        for (int j = 0; j < t->nrows - 1; j++) {
            const row_t *o = &t->rows[j];
            if (!strcmp(o->f[C_SCENE], row->f[C_SCENE]) &&
                !strcmp(o->f[C_CONFIG], row->f[C_CONFIG]) &&
                !strcmp(o->f[C_SHADING], row->f[C_SHADING])) {
                fail("%s:%d: scene %s, config %s, shading %s already on line %d", path, lineno,
                     row->f[C_SCENE], row->f[C_CONFIG], row->f[C_SHADING], o->line);
                goto out;
            }
        }
    }
    if (ferror(f)) {
        fail("%s: read error", path);
        goto out;
    }
    if (lineno == 0) {
        fail("%s: empty file (no header)", path);
        goto out;
    }
    rc = 0;
out:
    fclose(f);
    if (rc)
        table_free(t);
    return rc;
}

/* ---- scenes, x metric, frontier ----------------------------------------- */

typedef struct scene_set {
    const char *name;
    int xcol;               /* C_HOST_IR, C_M0, C_M3, or -1 */
    int ycol;               /* C_SHADOW when a row of the scene has it, else C_LE1 */
} scene_set_t;

/* Distinct scenes in order of first appearance; -1 when more than max. */
static int scenes_list(const table_t *t, scene_set_t *out, int max)
{
    int n = 0;
    for (int i = 0; i < t->nrows; i++) {
        int seen = 0;
        for (int k = 0; k < n && !seen; k++)
            seen = !strcmp(out[k].name, t->rows[i].f[C_SCENE]);
        if (!seen && n == max)
            return fail("%s:%d: more than %d scenes", t->path, t->rows[i].line, max);
        if (!seen) {
            out[n].name = t->rows[i].f[C_SCENE];
            out[n].xcol = -1;
            out[n].ycol = C_LE1;
            n++;
        }
    }
    for (int k = 0; k < n; k++) {
        static const int pref[3] = {C_HOST_IR, C_M0, C_M3};
        for (int i = 0; i < t->nrows; i++)
            if (!strcmp(t->rows[i].f[C_SCENE], out[k].name) && t->rows[i].has[C_SHADOW])
                out[k].ycol = C_SHADOW;
        for (int p = 0; p < 3 && out[k].xcol < 0; p++)
            for (int i = 0; i < t->nrows; i++)
                if (!strcmp(t->rows[i].f[C_SCENE], out[k].name) && t->rows[i].has[pref[p]]) {
                    out[k].xcol = pref[p];
                    break;
                }
    }
    return n;
}

/* A row with the scene's x (instructions) and y (error) metrics. */
static int rankable(const row_t *r, const scene_set_t *sc)
{
    return sc->xcol >= 0 && r->has[sc->xcol] && r->has[sc->ycol];
}

static void mark_pareto(table_t *t, const scene_set_t *sc, int nsc)
{
    for (int s = 0; s < nsc; s++) {
        int x = sc[s].xcol, y = sc[s].ycol;
        for (int i = 0; i < t->nrows; i++) {
            row_t *a = &t->rows[i];
            if (strcmp(a->f[C_SCENE], sc[s].name) || !rankable(a, &sc[s]))
                continue;
            a->pareto = 1;
            for (int j = 0; j < t->nrows && a->pareto; j++) {
                const row_t *b = &t->rows[j];
                if (j == i || strcmp(b->f[C_SCENE], a->f[C_SCENE]) ||
                    strcmp(b->f[C_SHADING], a->f[C_SHADING]) || !rankable(b, &sc[s]))
                    continue;
                if (b->v[x] <= a->v[x] && b->v[y] >= a->v[y] &&
                    (b->v[x] < a->v[x] || b->v[y] > a->v[y]))
                    a->pareto = 0;
            }
        }
    }
}

/* ---- formatting --------------------------------------------------------- */

/* An integer with thousands separators. */
static void fmt_count(double v, char *buf, size_t n)
{
    char d[40];
    unsigned long long u = (unsigned long long)llround(v);
    snprintf(d, sizeof d, "%llu", u);
    size_t len = strlen(d), k = 0;
    for (size_t i = 0; i < len && k + 2 < n; i++) {
        if (i > 0 && (len - i) % 3 == 0)
            buf[k++] = ',';
        buf[k++] = d[i];
    }
    buf[k] = '\0';
}

/* A share, truncated (never rounded up to 100) to 3 decimals. The CSV holds
 * at most 6 decimals: the 1e-6 keeps a value like 0.29 (0.28999... in
 * binary) from truncating to 0.289. */
static void fmt_pct(double v, char *buf, size_t n)
{
    if (v >= 100.0)
        snprintf(buf, n, "100");
    else
        snprintf(buf, n, "%.3f", floor(v * 1000.0 + 1e-6) / 1000.0);
}

static void fmt_cell(const row_t *r, int c, char *buf, size_t n)
{
    if (cols[c].kind == K_TEXT || cols[c].kind == K_NAME) {
        snprintf(buf, n, "%s", r->f[c][0] ? r->f[c] : "-");
        return;
    }
    if (!r->has[c]) {
        snprintf(buf, n, "-");
        return;
    }
    switch (cols[c].kind) {
    case K_COUNT: fmt_count(r->v[c], buf, n); break;
    case K_PCT: fmt_pct(r->v[c], buf, n); break;
    default:
        if (isinf(r->v[c]))
            snprintf(buf, n, "inf");
        else
            snprintf(buf, n, "%.2f", r->v[c]);
        break;
    }
}

/* "1k", "20M", "1.5G" for axis ticks. */
static void fmt_si(double v, char *buf, size_t n)
{
    static const char *suffix[] = {"", "k", "M", "G", "T"};
    int k = 0;
    while (v >= 1000.0 && k < 4) {
        v /= 1000.0;
        k++;
    }
    if (fabs(v - floor(v + 0.5)) < 1e-9)
        snprintf(buf, n, "%.0f%s", v, suffix[k]);
    else
        snprintf(buf, n, "%.1f%s", v, suffix[k]);
}

static void xml_text(FILE *f, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*s, f); break;
        }
    }
}

/* Markdown table cell: a '|' would end the cell. */
static void md_text(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '|')
            fputs("\\|", f);
        else
            fputc(*s, f);
    }
}

static const char *xcol_title(int xcol)
{
    switch (xcol) {
    case C_HOST_IR: return "host instructions per frame (callgrind)";
    case C_M0: return "Cortex-M0 instructions per frame (QEMU)";
    case C_M3: return "Cortex-M3 instructions per frame (QEMU)";
    default: return "instructions per frame";
    }
}

/* ---- SVG ---------------------------------------------------------------- */

/* The plot's file name for a scene: the part after the last '/', with any
 * character but [A-Za-z0-9._-] replaced by '_', and ".svg". */
static void svg_name(const char *scene, char *buf, size_t n)
{
    const char *p = strrchr(scene, '/');
    size_t k = 0;
    for (p = p ? p + 1 : scene; *p && k + 5 < n; p++) {
        char c = *p;
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                 c == '.' || c == '-' || c == '_';
        buf[k++] = ok ? c : '_';
    }
    memcpy(buf + k, ".svg", 5);
}

#define SVG_W 760
#define SVG_H 520
#define PL 90.0     /* plot area: left, right, top, bottom margins */
#define PR 30.0
#define PT 50.0
#define PB 110.0
#define CHAR_W 6.2  /* label font: approximate advance at 11 px */
#define LINE_H 12.0 /* label line spacing */
#define CLUSTER_PX 5.0  /* points of a mode this close share one label */
#define LABEL_CHARS 30  /* a shared label wraps after this many characters */
#define LABEL_LINES 6

typedef struct rect {
    double x0, y0, x1, y1;
} rect_t;

static int shading_index(const char *s)
{
    if (!strcmp(s, "flat"))
        return 0;
    if (!strcmp(s, "gouraud"))
        return 1;
    if (!strcmp(s, "phong"))
        return 2;
    return 3;
}

static const char *const shade_colour[4] = {"#1f77b4", "#2ca02c", "#d62728", "#7f7f7f"};
static const char *const shade_name[4] = {"flat", "gouraud", "phong", "other"};

typedef struct axis {
    double lo, hi;          /* data range (x: log10 of instructions) */
    double p0, p1;          /* pixel range */
} axis_t;

static double axis_px(const axis_t *a, double v)
{
    return a->p0 + (v - a->lo) / (a->hi - a->lo) * (a->p1 - a->p0);
}

static int overlaps(const rect_t *a, const rect_t *b)
{
    return a->x0 < b->x1 && b->x0 < a->x1 && a->y0 < b->y1 && b->y0 < a->y1;
}

/* Place a label block of `lines` lines, the longest `len` characters, next
 * to point (px, py): the first of a few positions around it that stays in
 * the plot and clear of the labels and points placed so far. Returns the
 * text anchor x, the first baseline y and whether it is right-aligned. */
static void place_label(double px, double py, size_t len, int lines, rect_t *placed,
                        int *nplaced, const rect_t *points, int npoints, double *tx, double *ty,
                        int *right)
{
    double w = CHAR_W * (double)len, h = 11.0 + LINE_H * (double)(lines - 1);
    const double dy[] = {-4.0, 12.0, -4.0 - LINE_H * (double)(lines - 1), 12.0 + LINE_H,
                         -16.0 - LINE_H * (double)(lines - 1), 24.0 + LINE_H, -28.0 - h, 36.0 + h};
    for (int attempt = 0; attempt < 16; attempt++) {
        int side = attempt % 2;     /* 0: right of the point, 1: left */
        double base = py + dy[attempt / 2];
        rect_t r;
        r.x0 = side ? px - 6.0 - w : px + 6.0;
        r.x1 = r.x0 + w;
        r.y0 = base - 9.0;
        r.y1 = base - 9.0 + h;
        int ok = r.x0 >= PL && r.x1 <= SVG_W - PR + 20.0 && r.y0 >= PT - 10.0 &&
                 r.y1 <= SVG_H - PB;
        for (int k = 0; ok && k < *nplaced; k++)
            ok = !overlaps(&r, &placed[k]);
        for (int k = 0; ok && k < npoints; k++)
            ok = !overlaps(&r, &points[k]);
        if (ok || attempt == 15) {
            placed[(*nplaced)++] = r;
            *tx = side ? px - 6.0 : px + 6.0;
            *ty = base;
            *right = side;
            return;
        }
    }
}

static int write_svg(const table_t *t, const scene_set_t *sc, const char *path)
{
    FILE *f = fopen(path, "w");
    int x = sc->xcol, y = sc->ycol, n = 0;
    double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = 100.0;
    char buf[64];

    if (!f)
        return fail("%s: %s", path, strerror(errno));
    for (int i = 0; i < t->nrows; i++) {
        const row_t *r = &t->rows[i];
        if (strcmp(r->f[C_SCENE], sc->name) || !rankable(r, sc) || r->v[x] <= 0.0)
            continue;
        n++;
        xmin = fmin(xmin, r->v[x]);
        xmax = fmax(xmax, r->v[x]);
        ymin = fmin(ymin, r->v[y]);
    }
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
               "viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" font-size=\"11\">\n",
            SVG_W, SVG_H, SVG_W, SVG_H);
    fprintf(f, "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", SVG_W, SVG_H);
    fputs("<text x=\"380\" y=\"24\" text-anchor=\"middle\" font-size=\"15\" "
          "font-weight=\"bold\">fixel: ",
          f);
    xml_text(f, sc->name);
    fputs(" - instructions per frame against error</text>\n", f);

    axis_t ax = {0.0, 1.0, 0.0, 1.0}, ay = {0.0, 1.0, 0.0, 1.0};
    double step = 1.0;
    int nyticks = 0;
    if (n > 0) {
        /* x: log10 of the instructions, the points' span plus 8 % each side
         * (at least a tenth of a decade in all) */
        double xspan = log10(xmax) - log10(xmin), xpad = fmax(0.08 * xspan, 0.05);
        ax.lo = log10(xmin) - xpad;
        ax.hi = log10(xmax) + xpad;
        /* y: from below the worst share up to 100 %, ticks on a 1-2-5 step
         * (0.001 .. 50), at most 8 of them */
        double span = 100.0 - ymin;
        if (span < 0.005)
            span = 0.005;
        for (int e = -3; e <= 1; e++) {
            static const double mant[3] = {1.0, 2.0, 5.0};
            int found = 0;
            for (int m = 0; m < 3 && !found; m++) {
                step = mant[m] * pow(10.0, (double)e);
                found = span / step <= 8.0;
            }
            if (found)
                break;
        }
        nyticks = (int)ceil((span + 0.25 * step) / step - 1e-9);
        ay.lo = 100.0 - nyticks * step;
        ay.hi = 100.0 + 0.25 * step;
        ax.p0 = PL;
        ax.p1 = SVG_W - PR;
        ay.p0 = SVG_H - PB;
        ay.p1 = PT;

        /* grid and ticks: x at m * 10^k for the mantissas of the first set
         * that gives at least 4 ticks in the range, y every step */
        static const double mant_sets[4][12] = {
            {1.0, 2.0, 5.0},
            {1.0, 1.5, 2.0, 3.0, 5.0, 7.0},
            {1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0},
            {1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0},
        };
        static const int mant_n[4] = {3, 6, 9, 12};
        int set = 0;
        for (set = 0; set < 3; set++) {
            int count = 0;
            for (double d = floor(ax.lo); d <= ax.hi; d += 1.0)
                for (int m = 0; m < mant_n[set]; m++) {
                    double lv = d + log10(mant_sets[set][m]);
                    count += lv >= ax.lo && lv <= ax.hi;
                }
            if (count >= 4)
                break;
        }
        fputs("<g stroke=\"#dddddd\" stroke-width=\"1\">\n", f);
        for (double d = floor(ax.lo); d <= ax.hi; d += 1.0) {
            for (int m = 0; m < mant_n[set]; m++) {
                double lv = d + log10(mant_sets[set][m]);
                if (lv < ax.lo || lv > ax.hi)
                    continue;
                double px = axis_px(&ax, lv);
                fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"%s/>\n", px,
                        ay.p0, px, ay.p1, m == 0 ? " stroke=\"#bbbbbb\"" : "");
            }
        }
        for (int k = 0; k <= nyticks; k++) {
            double py = axis_px(&ay, 100.0 - k * step);
            fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", ax.p0, py,
                    ax.p1, py);
        }
        fputs("</g>\n", f);
        for (double d = floor(ax.lo); d <= ax.hi; d += 1.0) {
            for (int m = 0; m < mant_n[set]; m++) {
                double lv = d + log10(mant_sets[set][m]);
                if (lv < ax.lo || lv > ax.hi)
                    continue;
                fmt_si(pow(10.0, lv), buf, sizeof buf);
                fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n",
                        axis_px(&ax, lv), ay.p0 + 15.0, buf);
            }
        }
        int decimals = step >= 0.999 ? 0 : step >= 0.0999 ? 1 : step >= 0.00999 ? 2 : 3;
        for (int k = 0; k <= nyticks; k++)
            fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%.*f</text>\n",
                    ax.p0 - 6.0, axis_px(&ay, 100.0 - k * step) + 4.0, decimals,
                    100.0 - k * step);
    }
    fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
               "stroke=\"black\"/>\n",
            PL, PT, SVG_W - PR - PL, SVG_H - PB - PT);
    fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">", (PL + SVG_W - PR) / 2.0,
            SVG_H - PB + 34.0);
    xml_text(f, xcol_title(x));
    fputs(", log scale</text>\n", f);
    fprintf(f, "<text transform=\"translate(22 %.1f) rotate(-90)\" text-anchor=\"middle\">%s</text>\n",
            (PT + SVG_H - PB) / 2.0,
            y == C_SHADOW ? "shadow agreement with fixel-ref's ray-cast shadows (%)"
                          : "same-coverage pixels within 1 LSB of fixel-ref (%)");

    if (n == 0) {
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">no row has both an "
                   "instruction count and %s</text>\n",
                (PL + SVG_W - PR) / 2.0, (PT + SVG_H - PB) / 2.0, cols[y].name);
    } else {
        /* frontier staircases, one per shading mode */
        int *idx = malloc((size_t)t->nrows * sizeof *idx);
        if (!idx) {
            fclose(f);
            remove(path);
            return fail("out of memory");
        }
        for (int s = 0; s < 4; s++) {
            int m = 0;
            for (int i = 0; i < t->nrows; i++) {
                const row_t *r = &t->rows[i];
                if (!strcmp(r->f[C_SCENE], sc->name) && r->pareto && r->v[x] > 0.0 &&
                    shading_index(r->f[C_SHADING]) == s)
                    idx[m++] = i;
            }
            /* sort by instructions, then share (insertion sort: few points) */
            for (int a = 1; a < m; a++) {
                int v = idx[a], b = a;
                while (b > 0 && (t->rows[idx[b - 1]].v[x] > t->rows[v].v[x] ||
                                 (t->rows[idx[b - 1]].v[x] == t->rows[v].v[x] &&
                                  t->rows[idx[b - 1]].v[y] > t->rows[v].v[y]))) {
                    idx[b] = idx[b - 1];
                    b--;
                }
                idx[b] = v;
            }
            if (m == 0)
                continue;
            fprintf(f, "<path fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" "
                       "stroke-dasharray=\"5 3\" d=\"",
                    shade_colour[s]);
            for (int a = 0; a < m; a++) {
                const row_t *r = &t->rows[idx[a]];
                double px = axis_px(&ax, log10(r->v[x])), py = axis_px(&ay, r->v[y]);
                if (a == 0)
                    fprintf(f, "M%.1f %.1f", px, py);
                else
                    fprintf(f, " H%.1f V%.1f", px, py);
            }
            fputs("\"/>\n", f);
        }
        free(idx);
        /* points, then labels placed around them */
        rect_t *points = calloc((size_t)n, sizeof *points);
        rect_t *placed = calloc((size_t)n, sizeof *placed);
        int np = 0, nl = 0;
        if (!points || !placed) {
            free(points);
            free(placed);
            fclose(f);
            remove(path);
            return fail("out of memory");
        }
        for (int i = 0; i < t->nrows; i++) {
            const row_t *r = &t->rows[i];
            if (strcmp(r->f[C_SCENE], sc->name) || !rankable(r, sc) || r->v[x] <= 0.0)
                continue;
            double px = axis_px(&ax, log10(r->v[x])), py = axis_px(&ay, r->v[y]);
            int s = shading_index(r->f[C_SHADING]);
            points[np].x0 = px - 4.0;
            points[np].x1 = px + 4.0;
            points[np].y0 = py - 4.0;
            points[np].y1 = py + 4.0;
            np++;
            fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%s\" fill=\"%s\" stroke=\"black\" "
                       "stroke-width=\"%s\"><title>",
                    px, py, r->pareto ? "4.5" : "3.5", r->pareto ? shade_colour[s] : "white",
                    r->pareto ? "1" : "0.8");
            xml_text(f, r->f[C_CONFIG]);
            fputs(" ", f);
            xml_text(f, r->f[C_SHADING]);
            fmt_count(r->v[x], buf, sizeof buf);
            fprintf(f, ": %s instructions, ", buf);
            fmt_pct(r->v[y], buf, sizeof buf);
            fprintf(f, "%s %% within 1 LSB</title></circle>\n", buf);
            if (!r->pareto) /* hollow points still show their mode by the ring colour */
                fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2\" fill=\"%s\"/>\n", px, py,
                        shade_colour[s]);
        }
        /* labels: the points of one mode that (nearly) coincide share one,
         * their configurations in row order, wrapped */
        int *lead = malloc((size_t)t->nrows * sizeof *lead);
        if (!lead) {
            free(points);
            free(placed);
            fclose(f);
            remove(path);
            return fail("out of memory");
        }
        for (int i = 0; i < t->nrows; i++) {
            const row_t *r = &t->rows[i];
            lead[i] = strcmp(r->f[C_SCENE], sc->name) || !rankable(r, sc) || r->v[x] <= 0.0
                          ? -2      /* not plotted */
                          : -1;     /* not yet labelled */
        }
        for (int i = 0; i < t->nrows; i++) {
            if (lead[i] != -1)
                continue;
            const row_t *r = &t->rows[i];
            double px = axis_px(&ax, log10(r->v[x])), py = axis_px(&ay, r->v[y]);
            char text[LABEL_LINES][LABEL_CHARS + 40];
            int lines = 1;
            size_t longest = 0;
            text[0][0] = '\0';
            for (int j = i; j < t->nrows; j++) {
                const row_t *o = &t->rows[j];
                if (lead[j] != -1 || strcmp(o->f[C_SHADING], r->f[C_SHADING]) ||
                    fabs(axis_px(&ax, log10(o->v[x])) - px) > CLUSTER_PX ||
                    fabs(axis_px(&ay, o->v[y]) - py) > CLUSTER_PX)
                    continue;
                lead[j] = i;
                const char *name = o->f[C_CONFIG];
                size_t cur = strlen(text[lines - 1]), add = strlen(name);
                if (cur > 0 && cur + 2 + add > LABEL_CHARS && lines < LABEL_LINES) {
                    strcat(text[lines - 1], ",");
                    text[lines++][0] = '\0';
                    cur = 0;
                }
                if (cur + 2 + add + 4 >= sizeof text[0]) {
                    if (cur + 4 < sizeof text[0] && !strstr(text[lines - 1], "..."))
                        strcat(text[lines - 1], " ...");
                    continue;
                }
                if (cur > 0)
                    strcat(text[lines - 1], ", ");
                strcat(text[lines - 1], name);
            }
            for (int k = 0; k < lines; k++)
                if (strlen(text[k]) > longest)
                    longest = strlen(text[k]);
            double tx, ty;
            int right;
            place_label(px, py, longest, lines, placed, &nl, points, np, &tx, &ty, &right);
            fprintf(f, "<text x=\"%.1f\" y=\"%.1f\"%s fill=\"%s\">", tx, ty,
                    right ? " text-anchor=\"end\"" : "",
                    shade_colour[shading_index(r->f[C_SHADING])]);
            for (int k = 0; k < lines; k++) {
                if (lines == 1) {
                    xml_text(f, text[k]);
                    break;
                }
                fprintf(f, "<tspan x=\"%.1f\" dy=\"%.1f\">", tx, k ? LINE_H : 0.0);
                xml_text(f, text[k]);
                fputs("</tspan>", f);
            }
            fputs("</text>\n", f);
        }
        free(lead);
        free(points);
        free(placed);
    }

    /* legend and the rows left out */
    double ly = SVG_H - PB + 56.0, lx = PL;
    for (int s = 0; s < 3; s++) {
        fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4.5\" fill=\"%s\" stroke=\"black\"/>"
                   "<text x=\"%.1f\" y=\"%.1f\">%s</text>\n",
                lx + 5.0, ly - 4.0, shade_colour[s], lx + 14.0, ly, shade_name[s]);
        lx += 90.0;
    }
    fprintf(f, "<path d=\"M%.1f %.1f h30\" stroke=\"black\" stroke-dasharray=\"5 3\"/>"
               "<text x=\"%.1f\" y=\"%.1f\">Pareto frontier of each mode (filled points; "
               "hollow: dominated)</text>\n",
            lx, ly - 4.0, lx + 36.0, ly);
    fputs("<text x=\"90\" y=\"", f);
    fprintf(f, "%.1f\">higher and further left is better; each mode against its own "
               "fixel-ref image</text>\n",
            ly + 18.0);
    {
        size_t len = 0;
        char missing[600];
        missing[0] = '\0';
        for (int i = 0; i < t->nrows; i++) {
            const row_t *r = &t->rows[i];
            if (strcmp(r->f[C_SCENE], sc->name) || (rankable(r, sc) && r->v[x] > 0.0))
                continue;
            int k = snprintf(missing + len, sizeof missing - len, "%s%s %s", len ? ", " : "",
                             r->f[C_CONFIG], r->f[C_SHADING]);
            if (k < 0 || (size_t)k >= sizeof missing - len) {
                snprintf(missing + sizeof missing - 5, 5, "...");
                break;
            }
            len += (size_t)k;
        }
        if (missing[0]) {
            fprintf(f, "<text x=\"90\" y=\"%.1f\" fill=\"#a00000\">not plotted (no instruction "
                       "count or no pct_le1): ",
                    ly + 36.0);
            xml_text(f, missing);
            fputs("</text>\n", f);
        }
    }
    fputs("</svg>\n", f);
    if (fclose(f) != 0) {
        remove(path);
        return fail("%s: write failed", path);
    }
    return 0;
}

/* ---- targets ------------------------------------------------------------ */

typedef struct target {
    const char *shading;
    int col;
    int at_most;            /* 1: measured <= limit; 0: measured >= limit */
    double limit;
    const char *what;
} target_t;

/* The targets, peer sphere scene at 240x240, default configuration. */
static const target_t targets[] = {
    {"flat", C_HOST_IR, 1, 800000.0, "host instructions per frame"},
    {"flat", C_M0, 1, 1500000.0, "Cortex-M0 instructions per frame"},
    {"flat", C_LE1, 0, 99.9, "same-coverage pixels within 1 LSB, %"},
    {"flat", C_COV, 1, 0.05, "pixels whose coverage differs, %"},
    {"gouraud", C_HOST_IR, 1, 1000000.0, "host instructions per frame"},
    {"gouraud", C_M0, 1, 1800000.0, "Cortex-M0 instructions per frame"},
    {"gouraud", C_LE1, 0, 99.9, "same-coverage pixels within 1 LSB, %"},
    {"gouraud", C_COV, 1, 0.05, "pixels whose coverage differs, %"},
    {"phong", C_HOST_IR, 1, 3000000.0, "host instructions per frame"},
    {"phong", C_M0, 1, 6000000.0, "Cortex-M0 instructions per frame"},
    {"phong", C_LE1, 0, 99.5, "same-coverage pixels within 1 LSB, %"},
    {"phong", C_LE2, 0, 99.9, "same-coverage pixels within 2 LSB, %"},
    {"phong", C_COV, 1, 0.05, "pixels whose coverage differs, %"},
};
#define NTARGETS (sizeof targets / sizeof targets[0])

typedef struct target_result {
    char measured[48], limit[48];
    const char *verdict;    /* "MET", "NOT MET", "NOT MEASURED" */
} target_result_t;

static const row_t *find_row(const table_t *t, const char *scene, const char *config,
                             const char *shading)
{
    for (int i = 0; i < t->nrows; i++) {
        const row_t *r = &t->rows[i];
        const char *s = r->f[C_SCENE], *slash = strrchr(s, '/');
        if ((!strcmp(s, scene) || (slash && !strcmp(slash + 1, scene))) &&
            !strcmp(r->f[C_CONFIG], config) && !strcmp(r->f[C_SHADING], shading))
            return r;
    }
    return NULL;
}

static void eval_targets(const table_t *t, const char *scene, const char *config,
                         target_result_t *res, int *met, int *missed, int *unmeasured)
{
    *met = *missed = *unmeasured = 0;
    for (size_t k = 0; k < NTARGETS; k++) {
        const target_t *g = &targets[k];
        const row_t *r = find_row(t, scene, config, g->shading);
        int is_pct = cols[g->col].kind == K_PCT;
        char lim[40];
        if (is_pct)
            snprintf(lim, sizeof lim, "%g", g->limit);
        else
            fmt_count(g->limit, lim, sizeof lim);
        snprintf(res[k].limit, sizeof res[k].limit, "%s %s", g->at_most ? "<=" : ">=", lim);
        if (!r || !r->has[g->col]) {
            snprintf(res[k].measured, sizeof res[k].measured, "-");
            res[k].verdict = "NOT MEASURED";
            ++*unmeasured;
            continue;
        }
        double v = r->v[g->col];
        if (is_pct)
            fmt_pct(v, res[k].measured, sizeof res[k].measured);
        else
            fmt_count(v, res[k].measured, sizeof res[k].measured);
        int ok = g->at_most ? v <= g->limit : v >= g->limit;
        res[k].verdict = ok ? "MET" : "NOT MET";
        if (ok)
            ++*met;
        else
            ++*missed;
    }
}

/* ---- report ------------------------------------------------------------- */

static int write_report(const table_t *t, const scene_set_t *sc, int nsc, const char *path,
                        const char *notes_path, const char *tscene, const char *tconfig,
                        const target_result_t *res, int met, int missed, int unmeasured,
                        int svg)
{
    FILE *f = fopen(path, "w");
    char buf[128];
    static const int table_cols[] = {C_CONFIG, C_SHADING, C_HOST_IR, C_M0, C_M3, C_RAM,
                                     C_CODE, C_PSNR, C_MAXERR, C_LE1, C_LE2, C_COV,
                                     C_PSNR_ALL, C_MAXERR_ALL, C_M0_RAM, C_FIXEL_CODE,
                                     C_FW_OK, C_BAND, C_FLAGS, C_SHADOW};
    const int ntc = (int)(sizeof table_cols / sizeof table_cols[0]);

    if (!f)
        return fail("%s: %s", path, strerror(errno));
    fprintf(f, "# fixel benchmark\n\n");
    fprintf(f, "%d rows (scene x configuration x shading mode) from `%s`.\n\n", t->nrows,
            t->path);

    fprintf(f, "## Targets\n\n");
    fprintf(f, "Scene `%s`, configuration `%s`: %d met, %d not met, %d not measured.\n\n",
            tscene, tconfig, met, missed, unmeasured);
    fprintf(f, "| shading | metric | target | measured | result |\n");
    fprintf(f, "|---|---|---:|---:|---|\n");
    for (size_t k = 0; k < NTARGETS; k++)
        fprintf(f, "| %s | %s | %s | %s | %s |\n", targets[k].shading, targets[k].what,
                res[k].limit, res[k].measured,
                !strcmp(res[k].verdict, "MET") ? "MET" : !strcmp(res[k].verdict, "NOT MET")
                                                             ? "**NOT MET**"
                                                             : res[k].verdict);
    fputc('\n', f);

    if (notes_path) {
        FILE *nf = fopen(notes_path, "r");
        char line[1024];
        int first = 1;
        if (!nf) {
            fclose(f);
            remove(path);
            return fail("%s: %s", notes_path, strerror(errno));
        }
        while (fgets(line, sizeof line, nf)) {
            size_t len = strlen(line);
            while (len && (line[len - 1] == '\n' || line[len - 1] == '\r'))
                line[--len] = '\0';
            if (!len)
                continue;
            if (first)
                fprintf(f, "## Notes\n\n");
            first = 0;
            fprintf(f, "- %s\n", line);
        }
        fclose(nf);
        if (!first)
            fputc('\n', f);
    }

    fprintf(f, "## Columns\n\n"
               "- **host instr.** (`host_ir`): instructions of `fx_render` on the host, "
               "valgrind callgrind `--toggle-collect=fx_render`, without the simulator's "
               "flush callback (the panel; the firmware does not count it either).\n"
               "- **M0 / M3 instr.** (`m0_insn`, `m3_insn`): the firmware of "
               "`port/cortex-m` (-O2, `-mcpu=cortex-m0` / `cortex-m3`) on QEMU "
               "mps2-an385 with `-icount shift=0`, SysTick around `fx_render`, flush "
               "excluded; exact to 40 instructions.\n"
               "- **RAM B** (`ram_bytes`): line buffer + depth band + workspace "
               "(`fx_render_work_size_opts`) for the row's band height and shading, RGB888, as "
               "`fixel-sim --stats` allocates them on the host (64-bit pointers); "
               "**M0 RAM B** (`m0_ram_bytes`): the same buffers with the workspace the "
               "Cortex-M0 firmware reports it needs.\n"
               "- **code B** (`code_bytes`): text + data of the Cortex-M0 -Os firmware "
               "minus the scene's data (so fixel, the port, newlib's stdio and semihosting, "
               "libgcc); **fixel code B** (`fixel_code_bytes`): only the input sections "
               "from `libfixel.a` in that firmware's link map.\n"
               "- **PSNR dB**, **max err**, **<=1 LSB %%**, **<=2 LSB %%** (`psnr_db`, "
               "`max_err`, `pct_le1`, `pct_le2`): fixel-diff against fixel-ref (same scene "
               "and shading mode) over the pixels whose triangle ID is the same in both "
               "images; max err in 8-bit LSB of the worst channel; shares truncated.\n"
               "- **cov. diff %%** (`coverage_diff_pct`): share of all pixels whose triangle "
               "ID differs from fixel-ref's (ID files of both renderers).\n"
               "- **PSNR all dB**, **max err all** (`psnr_all_db`, `max_err_all`): the same "
               "over every pixel, coverage differences included.\n"
               "- **fw frame**: `same` when the firmware's frame equals fixel-sim's byte "
               "for byte (both Cortex-M builds), `DIFFERS` otherwise.\n"
               "- **shadow agree %%** (`shadow_agree_pct`): share of the receiver pixels "
               "(those both renderers test against a shadow light) that fixel "
               "(`fixel-sim --shadow-mask`, ID build) and fixel-ref's exact ray cast both "
               "call lit or both call shadowed (`fixel-diff --shadow-test --shadow-ref`).\n"
               "- **Pareto**: `yes` when no row of the same scene and shading mode has fewer "
               "or equal instructions and a higher or equal <=1 LSB share (one of them "
               "strictly); on a scene with shadow agreement, that share instead.\n"
               "- `-`: not measured (see the notes).\n\n");

    for (int s = 0; s < nsc; s++) {
        fprintf(f, "## %s\n\n", sc[s].name);
        if (svg) {
            char file[256];
            svg_name(sc[s].name, file, sizeof file);
            fprintf(f, "![%s](%s)\n\n", file, file);
        }
        if (sc[s].xcol >= 0)
            fprintf(f, "Pareto frontier on %s.\n\n", xcol_title(sc[s].xcol));
        else
            fprintf(f, "No instruction counts: no frontier.\n\n");
        fputc('|', f);
        for (int c = 0; c < ntc; c++)
            if (table_cols[c] < C_NREQUIRED || t->present[table_cols[c]])
                fprintf(f, " %s |", cols[table_cols[c]].title);
        fputs(" Pareto |\n|", f);
        for (int c = 0; c < ntc; c++)
            if (table_cols[c] < C_NREQUIRED || t->present[table_cols[c]])
                fputs(cols[table_cols[c]].kind == K_TEXT || cols[table_cols[c]].kind == K_NAME
                          ? "---|"
                          : "---:|",
                      f);
        fputs("---|\n", f);
        for (int i = 0; i < t->nrows; i++) {
            const row_t *r = &t->rows[i];
            if (strcmp(r->f[C_SCENE], sc[s].name))
                continue;
            fputc('|', f);
            for (int c = 0; c < ntc; c++) {
                if (!(table_cols[c] < C_NREQUIRED || t->present[table_cols[c]]))
                    continue;
                fmt_cell(r, table_cols[c], buf, sizeof buf);
                fputc(' ', f);
                md_text(f, buf);
                fputs(" |", f);
            }
            fprintf(f, " %s |\n", r->pareto ? "yes" : rankable(r, &sc[s]) ? "no" : "-");
        }
        fputc('\n', f);
    }
    if (fclose(f) != 0) {
        remove(path);
        return fail("%s: write failed", path);
    }
    return 0;
}

static void print_targets(const char *tscene, const char *tconfig, const target_result_t *res,
                          int met, int missed, int unmeasured)
{
    printf("Targets: scene %s, configuration %s\n", tscene, tconfig);
    printf("  %-8s %-38s %14s %14s  %s\n", "shading", "metric", "target", "measured",
           "result");
    for (size_t k = 0; k < NTARGETS; k++)
        printf("  %-8s %-38s %14s %14s  %s\n", targets[k].shading, targets[k].what,
               res[k].limit, res[k].measured, res[k].verdict);
    printf("Targets: %d met, %d not met, %d not measured\n", met, missed, unmeasured);
}

/* ---- skipping and code-size sections ------------------------------------ */

/* Append CSV (any columns; the first line is the header) to the report as
 * a Markdown table under a heading. Returns 0, or -1 with a message. */
static int append_csv_section(const char *report, const char *heading, const char *intro,
                              const char *csv)
{
    static char line[BP_MAX_LINE];
    static char fields[BP_MAX_COLS][BP_MAX_FIELD];
    char err[256];
    int lineno = 0, ncols = 0, r, rc = 0;
    FILE *in = fopen(csv, "rb"), *out;

    if (!in)
        return fail("%s: %s", csv, strerror(errno));
    out = fopen(report, "a");
    if (!out) {
        fclose(in);
        return fail("%s: %s", report, strerror(errno));
    }
    fprintf(out, "\n## %s\n\n%s\n\n", heading, intro);
    while ((r = read_line(in, line, sizeof line)) != 0) {
        lineno++;
        if (r < 0) {
            rc = fail("%s:%d: line too long or not text", csv, lineno);
            break;
        }
        int n = split_csv(line, fields, BP_MAX_COLS, err, sizeof err);
        if (n < 0 || (lineno > 1 && n != ncols)) {
            rc = fail("%s:%d: %s", csv, lineno, n < 0 ? err : "field count differs from the header");
            break;
        }
        if (lineno == 1)
            ncols = n;
        fputc('|', out);
        for (int i = 0; i < n; i++)
            fprintf(out, " %s |", fields[i]);
        fputc('\n', out);
        if (lineno == 1) {
            fputc('|', out);
            for (int i = 0; i < n; i++)
                fputs("---|", out);
            fputc('\n', out);
        }
    }
    fclose(in);
    if (fclose(out) != 0 && rc == 0)
        rc = fail("%s: %s", report, strerror(errno));
    return rc;
}

static int write_skip_sections(const char *report, const char *skip_csv, const char *size_csv)
{
    if (skip_csv &&
        append_csv_section(report, "Skipping: changed bands, band-level depth test, lights",
                           "Host instructions of fx_render (callgrind, flush excluded), default "
                           "build. `anim`: peer/trio, the cube turning 15 degrees per frame, 8 "
                           "frames, 16-line bands, with the frame state (`state`) and with "
                           "`--full-redraw` (`full`); bands and bytes over all frames. `depth`: "
                           "one gouraud frame with the band-level depth-test skip (`skip`) and "
                           "with `--no-depth-skip`. `light`: one frame, each object's own "
                           "shading, with the spot lights left out for the objects their cones "
                           "miss (`skip`) and with `--no-light-skip`.",
                           skip_csv) != 0)
        return -1;
    if (size_csv &&
        append_csv_section(report, "Code per configuration",
                           "tools/bench/configsize.sh: Cortex-M0 -Os, -DFX_NO_ASSERT, the render "
                           "path linked with --gc-sections (text + data); frame RAM from the "
                           "configuration's host fixel-sim --stats (peer/sphere, 240x240, 16 lines).",
                           size_csv) != 0)
        return -1;
    return 0;
}

/* ---- main --------------------------------------------------------------- */

static const char usage_text[] =
    "usage: fixel-benchplot RESULTS.csv [options]\n"
    "Write the benchmark report (report.md), one SVG plot per scene (instructions\n"
    "per frame against error, Pareto frontier per shading mode) and print the\n"
    "targets table.\n"
    "  --outdir DIR          where report.md and the SVGs go (default: the CSV's\n"
    "                        directory)\n"
    "  --report FILE         the report's path (default DIR/report.md)\n"
    "  --notes FILE          lines added to the report's notes\n"
    "  --no-svg              write no plots\n"
    "  --target-scene NAME   scene of the targets (default sphere)\n"
    "  --target-config NAME  configuration of the targets (default default)\n"
    "  --skip FILE           add the skipping rows (fixel-bench's skip.csv)\n"
    "  --size FILE           add the code per configuration (size.csv)\n"
    "  --help                this text\n"
    "Exit status: 0 written; 1 bad arguments, bad CSV (FILE:LINE: message) or a\n"
    "failed write. Nothing is written when the CSV is bad.\n";

int main(int argc, char **argv)
{
    const char *csv = NULL, *outdir = NULL, *report = NULL, *notes = NULL;
    const char *tscene = "sphere", *tconfig = "default";
    const char *skip_csv = NULL, *size_csv = NULL;
    int svg = 1, rc = 1;
    table_t t;
    static scene_set_t sc[256];
    static char dirbuf[4096], pathbuf[4096];
    target_result_t res[NTARGETS];
    int met, missed, unmeasured;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char **dst = NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage_text, stdout);
            return 0;
        } else if (!strcmp(a, "--no-svg")) {
            svg = 0;
            continue;
        } else if (!strcmp(a, "--outdir")) {
            dst = &outdir;
        } else if (!strcmp(a, "--report")) {
            dst = &report;
        } else if (!strcmp(a, "--notes")) {
            dst = &notes;
        } else if (!strcmp(a, "--target-scene")) {
            dst = &tscene;
        } else if (!strcmp(a, "--target-config")) {
            dst = &tconfig;
        } else if (!strcmp(a, "--skip")) {
            dst = &skip_csv;
        } else if (!strcmp(a, "--size")) {
            dst = &size_csv;
        } else if (a[0] == '-' && a[1] != '\0') {
            fail("unknown option '%s' (fixel-benchplot --help)", a);
            return 1;
        } else {
            if (csv) {
                fail("more than one CSV ('%s')", a);
                return 1;
            }
            csv = a;
            continue;
        }
        if (i + 1 >= argc || !argv[i + 1][0]) {
            fail("%s needs a value", a);
            return 1;
        }
        *dst = argv[++i];
    }
    if (!csv) {
        fail("no CSV given (fixel-benchplot --help)");
        return 1;
    }
    if (!outdir) {
        const char *slash = strrchr(csv, '/');
        size_t n = slash ? (size_t)(slash - csv) : 1;
        if (n >= sizeof dirbuf) {
            fail("%s: path too long", csv);
            return 1;
        }
        memcpy(dirbuf, slash ? csv : ".", n);
        dirbuf[n] = '\0';
        if (slash && n == 0)
            strcpy(dirbuf, "/");
        outdir = dirbuf;
    }
    if (table_read(&t, csv) != 0)
        return 1;

    int nsc = scenes_list(&t, sc, (int)(sizeof sc / sizeof sc[0]));
    if (nsc < 0)
        goto out;
    mark_pareto(&t, sc, nsc);
    eval_targets(&t, tscene, tconfig, res, &met, &missed, &unmeasured);

    if (svg) {
        for (int s = 0; s < nsc; s++) {
            char file[256];
            svg_name(sc[s].name, file, sizeof file);
            if (snprintf(pathbuf, sizeof pathbuf, "%s/%s", outdir, file) >= (int)sizeof pathbuf) {
                fail("%s: path too long", outdir);
                goto out;
            }
            if (write_svg(&t, &sc[s], pathbuf) != 0)
                goto out;
        }
    }
    if (!report) {
        if (snprintf(pathbuf, sizeof pathbuf, "%s/report.md", outdir) >= (int)sizeof pathbuf) {
            fail("%s: path too long", outdir);
            goto out;
        }
        report = pathbuf;
    }
    if (write_report(&t, sc, nsc, report, notes, tscene, tconfig, res, met, missed, unmeasured,
                     svg) != 0)
        goto out;
    if (write_skip_sections(report, skip_csv, size_csv) != 0)
        goto out;
    print_targets(tscene, tconfig, res, met, missed, unmeasured);
    rc = fflush(stdout) == 0 ? 0 : 1;
out:
    table_free(&t);
    return rc;
}
