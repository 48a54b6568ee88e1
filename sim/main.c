/*
 * fixel-sim: render a scene file the way a panel would receive it, band by
 * band through the line buffer, and save the frame as PNG or PPM.
 *
 *   fixel-sim SCENE -o OUT.png [--shading flat|gouraud|phong] [--band B]
 *             [--format rgb888|rgb565] [--ids OUT.ids] [--stats] [--pcf]
 *             [--shadow-size N] [--no-shadows] [--quiet]
 *   fixel-sim SCENE --stats [--band B] [--format F]     (buffer sizes only)
 *   fixel-sim SCENE --plan [-o OUT.png]        what the frame runs and skips
 *   fixel-sim SCENE -o OUT.png --frames N [--spin OBJ] [--step DEG] [--orbit DEG]
 *             [--full-redraw]                 an animation, one PNG per frame
 *   fixel-sim SCENE -o OUT.png --panel NAME [--rotate R] [--bus-stats] [--hz N]
 *
 * The flush callback plays the panel: it decodes each band's bytes (RGB888
 * as they are; RGB565 big-endian, as SPI panels take it) into a full RGB
 * frame and checks that every row arrives exactly once.
 *
 * --ids writes the triangle ID of every pixel in the FXID format of
 * tools/ref/ref_ids.h (0 = background, else 1 + the global triangle index),
 * which fixel-diff compares with fixel-ref's to measure coverage. Only a
 * core built with -DFX_TRACK_IDS=1 has the id band (fx_target_t.id_buf);
 * other builds reject the option. --stats prints the RAM the frame needs as
 * one line: "fixel-sim: ram line=L depth=D work=W total=T" (bytes; total =
 * L + D + W; an ID build appends " ids=N", the id band, which a product
 * does not have and which is not in the total).
 *
 * --panel renders through the panel driver (port/panel) into the simulated
 * panel (sim/panel.h), which decodes the SPI bytes, and writes what its
 * glass shows (the picture turned by the rotation, black around it);
 * --bus-stats prints the bytes that crossed the bus and the frame time at
 * --hz.
 *
 * --plan prints fx_plan_explain's lines (what runs, what is skipped and
 * why); with -o it renders too and adds the band decisions of the frame:
 * "band: B bands, E empty, Z without depth test".
 *
 * --frames N renders N frames of an animation: frame k (0-based) turns
 * object OBJ (--spin, an index in scene order) by k * DEG degrees about its
 * y axis (--step, default 10) after its own rotation, and/or moves the
 * camera eye by k * DEG degrees (--orbit) about the vertical axis through
 * the camera target; --frames alone orbits by 10 degrees per frame. Frames
 * go to OUT with -NNNN (frame number, 4 digits) before its extension
 * (anim.png: anim-0000.png, ...), each through a temporary file and a
 * rename. The renderer keeps a frame state (fixel/framestate.h) between
 * frames and neither draws nor flushes the bands that did not change; the
 * simulated panel keeps their rows from the frame before. --full-redraw
 * draws every band of every frame instead (the reference the skipping is
 * measured and tested against). Per frame one line:
 * "fixel-sim: frame K: wrote PATH (T bands: D drawn, U unchanged, Z without
 * depth test; F bytes flushed, S skipped)", and a total at the end.
 * --no-depth-skip takes the depth test in every band; --no-light-skip lights
 * every object by every light (no spot light is skipped for an object its
 * cone misses).
 *
 * Exit status: 0 written; 1 the scene could not be read or parsed, the
 * render or the write failed; 2 usage error (unknown option, missing or
 * bad value, --band outside 1..height, --ids in a build without IDs). On
 * any failure no output file is created (an existing one is left as it
 * was; when the ID file cannot be renamed into place after the image was
 * written, the image is removed again).
 */
#include <errno.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../tools/ref/ref_ids.h"
#include "fixel/explain.h"
#include "fixel/framestate.h"
#include "fixel/parse.h"
#include "fixel/plan.h"
#include "fixel/render.h"
#include "fixel/scene.h"
#include "load.h"
#include "panelsim.h"
#include "png.h"

#define EXIT_OK 0
#define EXIT_ERROR 1
#define EXIT_USAGE 2
#define DEFAULT_BAND 16
#define DEFAULT_HZ 40000000

static const char usage_text[] =
    "usage: fixel-sim SCENE -o OUT.png [options]\n"
    "Render a fixel scene file band by band, as a panel receives it, and write\n"
    "the frame as PNG (binary PPM when OUT ends in .ppm).\n"
    "\n"
    "  -o, --output OUT    output image (required)\n"
    "  --shading MODE      flat, gouraud or phong for every object\n"
    "                      (default: each object's own)\n"
    "  --band B            band height in lines, 1..image height\n"
    "                      (default 16, at most the image height)\n"
    "  --format FMT        line buffer pixel format: rgb888 (default) or rgb565\n"
    "  --ids OUT.ids       write each pixel's triangle ID (FXID format of\n"
    "                      tools/ref/ref_ids.h: 0 background, else 1 + global\n"
    "                      triangle index); needs a build with\n"
    "                      CPPFLAGS=-DFX_TRACK_IDS=1\n"
    "  --shadow-mask M.pgm write which pixels the shadow buffers put in shadow,\n"
    "                      as fixel-ref --shadow-mask does (PGM, 0 background or\n"
    "                      untested, 1 lit, 2 in shadow); ID builds only\n"
    "  --stats             print the RAM the frame needs, one line:\n"
    "                      \"fixel-sim: ram line=L depth=D work=W total=T\" (bytes);\n"
    "                      without -o nothing is rendered\n"
    "  --pcf               soften shadow-buffer edges with the 2 x 2\n"
    "                      percentage-closer filter\n"
    "  --evaluator E       per-pixel Phong: span (default: the span evaluator\n"
    "                      where it applies) or general (fx_shade_point at every\n"
    "                      pixel)\n"
    "  --panel NAME        render through the panel driver into the simulated\n"
    "                      panel and write what its glass shows; NAME is one of\n"
    "                      st7789 st7789-240x320 st7789-135x240 ili9341 st7735\n"
    "                      st7735-80x160 gc9a01 ('--panel list' describes them)\n"
    "  --rotate R          panel rotation 0..3, R x 90 degrees clockwise (default 0)\n"
    "  --bus-stats         print the bytes sent to the panel and the frame time\n"
    "  --hz N              SPI clock for --bus-stats, Hz (default 40000000)\n"
    "  --shadow-size N     shadow buffers of N x N texels (8..512) instead of\n"
    "                      the scene's `shadows buffer N`\n"
    "  --no-shadows        render as with `shadows none`\n"
    "  --plan              print what the frame runs and skips, and why; without\n"
    "                      -o nothing is rendered, with -o also the band decisions\n"
    "  --frames N          render N frames of an animation to OUT-0000.png, ...\n"
    "                      (1..100000), skipping the bands that did not change\n"
    "  --spin OBJ          animation: turn object OBJ (index, scene order) about\n"
    "                      its y axis by --step degrees per frame\n"
    "  --step DEG          degrees per frame for --spin (integer, default 10)\n"
    "  --orbit DEG         animation: move the camera eye DEG degrees per frame\n"
    "                      about the vertical axis through its target (integer);\n"
    "                      --frames alone orbits by 10\n"
    "  --full-redraw       with --frames: draw and flush every band of every frame\n"
    "  --no-depth-skip     take the depth test in every band\n"
    "  --no-light-skip     light every object by every light (by default a spot\n"
    "                      light is left out for the objects its cone misses)\n"
    "  -q, --quiet         do not print the summary line\n"
    "  -h, --help          show this text\n"
    "\n"
    "Exit status: 0 success; 1 unreadable or invalid scene, render or write\n"
    "failure; 2 usage error. No output file is created on failure.\n";

#define NO_IDS_MESSAGE \
    "this build does not track triangle IDs; build with CPPFLAGS=-DFX_TRACK_IDS=1"

static int usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

static int usage_error(const char *fmt, ...)
{
    va_list ap;
    fputs("fixel-sim: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputs("\nTry 'fixel-sim --help'.\n", stderr);
    return EXIT_USAGE;
}

/* A decimal number 0..INT_MAX-ish without sign or junk. */
static int parse_int(const char *s, int *out)
{
    long v = 0;
    if (!*s)
        return -1;
    for (; *s; s++) {
        if (*s < '0' || *s > '9')
            return -1;
        v = v * 10 + (*s - '0');
        if (v > 1000000)
            return -1;
    }
    *out = (int)v;
    return 0;
}

/* A clock in Hz: 1 .. 1000000000, decimal. */
static int parse_hz(const char *s, uint32_t *out)
{
    uint32_t v = 0;
    if (!*s)
        return -1;
    for (; *s; s++) {
        if (*s < '0' || *s > '9' || v > 100000000u)
            return -1;
        v = v * 10u + (uint32_t)(*s - '0');
    }
    if (v < 1 || v > 1000000000u)
        return -1;
    *out = v;
    return 0;
}

/* parse_int with an optional leading '-'. */
static int parse_signed(const char *s, int *out)
{
    int neg = *s == '-';
    if (parse_int(s + neg, out))
        return -1;
    if (neg)
        *out = -*out;
    return 0;
}

typedef struct frame {
    uint8_t *rgb;           /* width * height * 3 */
    uint8_t *row_seen;      /* height: rows flushed so far */
    int width, height, band_lines;
    fx_format_t format;
#if FX_TRACK_IDS
    uint32_t *ids;          /* width * height: the whole frame's triangle IDs */
    const uint32_t *id_band; /* the target's id band, filled when flush is called */
#endif
    int bands;              /* flush calls */
    char error[160];        /* set when a flush was refused */
} frame_t;

static uint8_t expand5(unsigned v) { return (uint8_t)((v << 3) | (v >> 2)); }
static uint8_t expand6(unsigned v) { return (uint8_t)((v << 2) | (v >> 4)); }

/* fx_flush_fn: the simulated panel. */
static int flush_band(void *vctx, int y0, int lines, const uint8_t *pixels)
{
    frame_t *f = vctx;
    if (!pixels || lines < 1 || lines > f->band_lines || y0 < 0 || y0 > f->height - lines) {
        snprintf(f->error, sizeof f->error, "renderer flushed rows %d..%d (%d per band, %d rows)",
                 y0, y0 + lines - 1, f->band_lines, f->height);
        return -EINVAL;
    }
    for (int y = y0; y < y0 + lines; y++) {
        if (f->row_seen[y]) {
            snprintf(f->error, sizeof f->error, "renderer flushed row %d twice", y);
            return -EINVAL;
        }
        f->row_seen[y] = 1;
    }
    size_t n = (size_t)lines * (size_t)f->width;
    uint8_t *o = f->rgb + (size_t)y0 * (size_t)f->width * 3;
#if FX_TRACK_IDS
    memcpy(f->ids + (size_t)y0 * (size_t)f->width, f->id_band, n * sizeof *f->ids);
#endif
    if (f->format == FX_FORMAT_RGB888) {
        memcpy(o, pixels, n * 3);
    } else {
        for (size_t i = 0; i < n; i++) {
            unsigned v = (unsigned)pixels[2 * i] << 8 | pixels[2 * i + 1]; /* big-endian */
            o[3 * i] = expand5(v >> 11);
            o[3 * i + 1] = expand6((v >> 5) & 63u);
            o[3 * i + 2] = expand5(v & 31u);
        }
    }
    f->bands++;
    return 0;
}

#if FX_TRACK_IDS
/* Write the FXID file to "PATH.tmp" (renamed into place by the caller once
 * the image is written). Returns the malloc'd temporary name, or NULL with
 * a message in msg (nothing left behind). */
static char *bytes_write_tmp(const char *path, uint8_t *data, size_t len, char *msg, size_t msglen)
{
    size_t plen = strlen(path);
    char *tmp = malloc(plen + 5);
    FILE *f = NULL;
    int e = 0;

    if (!data || !tmp) {
        snprintf(msg, msglen, "%s: out of memory", path);
        goto fail;
    }
    memcpy(tmp, path, plen);
    memcpy(tmp + plen, ".tmp", 5);
    f = fopen(tmp, "wb");
    if (!f) {
        snprintf(msg, msglen, "%s: %s", tmp, strerror(errno));
        goto fail;
    }
    if (fwrite(data, 1, len, f) != len)
        e = errno ? errno : EIO;
    if (fclose(f) != 0 && e == 0)
        e = errno ? errno : EIO;
    if (e != 0) {
        snprintf(msg, msglen, "%s: %s", tmp, strerror(e));
        remove(tmp);
        goto fail;
    }
    free(data);
    return tmp;
fail:
    free(data);
    free(tmp);
    return NULL;
}

/* The FXID file (IDs without the shadow bits) to "PATH.tmp". */
static char *ids_write_tmp(const char *path, int w, int h, const uint32_t *ids, char *msg,
                           size_t msglen)
{
    size_t len = 0, n = (size_t)w * (size_t)h;
    uint32_t *plain = malloc(n * sizeof *plain);
    uint8_t *data = NULL;
    if (plain) {
        for (size_t i = 0; i < n; i++)
            plain[i] = ids[i] & FX_ID_MASK;
        data = ref_map_encode(REF_MAP_MAGIC_IDS, (uint32_t)w, (uint32_t)h, plain, &len);
        free(plain);
    }
    return bytes_write_tmp(path, data, len, msg, msglen);
}

/* The shadow mask as fixel-ref writes it (PGM P5, maxval 2: 0 background or
 * not tested, 1 lit by every shadow light, 2 in shadow from one) to "PATH.tmp". */
static char *mask_write_tmp(const char *path, int w, int h, const uint32_t *ids, char *msg,
                            size_t msglen)
{
    char head[64];
    int hl = snprintf(head, sizeof head, "P5\n%d %d\n2\n", w, h);
    size_t n = (size_t)w * (size_t)h;
    uint8_t *data = malloc((size_t)hl + n);
    if (data) {
        memcpy(data, head, (size_t)hl);
        for (size_t i = 0; i < n; i++)
            data[(size_t)hl + i] = !(ids[i] & FX_ID_SHADOW_TESTED) ? 0 : ids[i] & FX_ID_SHADOWED ? 2 : 1;
    }
    return bytes_write_tmp(path, data, (size_t)hl + n, msg, msglen);
}
#endif

/* An interrupted run leaves no temporary behind: SIGINT, SIGTERM and SIGHUP
 * remove the "PATH.tmp" files of the outputs (unlink is async-signal-safe;
 * after a rename the name no longer exists), then end as the signal would. */
static char *tmp_names[3];

static void remove_tmps(int sig)
{
    for (int i = 0; i < 3; i++)
        if (tmp_names[i])
            unlink(tmp_names[i]);
    signal(sig, SIG_DFL);
    raise(sig);
}

static void guard_outputs(const char *const paths[3])
{
    for (int i = 0; i < 3; i++) {
        if (!paths[i])
            continue;
        size_t n = strlen(paths[i]);
        tmp_names[i] = malloc(n + 5);
        if (tmp_names[i])
            memcpy(tmp_names[i], paths[i], n), memcpy(tmp_names[i] + n, ".tmp", 5);
    }
    signal(SIGINT, remove_tmps);
    signal(SIGTERM, remove_tmps);
    signal(SIGHUP, remove_tmps);
}

/* fx_explain_fn: one line of the plan to stdout. */
static void print_line(void *ctx, const char *line)
{
    (void)ctx;
    printf("%s\n", line);
}

/* The animation's frame k: object spin's y angle + k * step, the eye
 * turned by k * orbit degrees about the vertical axis through the target. */
static void animate(fx_scene_t *s, fx_object_t *objs, const fx_object_t *base, fx_vec3_t eye0,
                    int k, int spin, int step, int orbit)
{
    if (spin >= 0) {
        objs[spin] = base[spin];
        objs[spin].rotate_deg.y = base[spin].rotate_deg.y + (q16_16_t)((k * step) % 360) * 65536;
    }
    if (orbit) {
        q2_30_t sn, cs;
        fx_vec3_t t = s->camera.target;
        int64_t x = (int64_t)eye0.x - t.x, z = (int64_t)eye0.z - t.z;
        fx_sincos_deg((q16_16_t)((k * orbit) % 360) * 65536, &sn, &cs);
        s->camera.eye.x = (q16_16_t)(t.x + fx_rshift_round64(x * cs + z * sn, 30));
        s->camera.eye.z = (q16_16_t)(t.z + fx_rshift_round64(z * cs - x * sn, 30));
    }
}

/* OUT with "-NNNN" (frame k) before its extension; malloc'd. */
static char *frame_path(const char *out, int k)
{
    size_t n = strlen(out);
    const char *dot = strrchr(out, '.'), *slash = strrchr(out, '/');
    size_t stem = dot && (!slash || dot > slash) && dot != out ? (size_t)(dot - out) : n;
    char *p = malloc(n + 16);
    if (p)
        snprintf(p, n + 16, "%.*s-%04d%s", (int)stem, out, k, out + stem);
    return p;
}

/* The value of option argv[*i]: after '=' in "--opt=value", else the next
 * argument. NULL when missing. */
static const char *option_value(int argc, char **argv, int *i, const char *eq)
{
    if (eq)
        return eq + 1;
    if (*i + 1 >= argc)
        return NULL;
    return argv[++*i];
}

static void print_rate(const char *what, uint64_t us)
{
    /* frames per second with one decimal, rounded */
    uint64_t fps10 = us ? (10000000u * 2u / us + 1u) / 2u : 0;
    printf("%s %llu.%03llu ms (%llu.%llu fps)", what, (unsigned long long)(us / 1000u),
           (unsigned long long)(us % 1000u), (unsigned long long)(fps10 / 10u),
           (unsigned long long)(fps10 % 10u));
}

/* fixel-sim --panel: render into the simulated panel, write its glass. */
static int run_panel(const fx_scene_t *scene, const fx_render_opts_t *opts, const char *name,
                     int rotate, int band, int bus_stats, uint32_t hz, int quiet, const char *out)
{
    sim_panel_run_t run = {.rotation = rotate, .band_lines = band, .async = 1, .opts = opts};
    char msg[256];
    run.desc = fx_panel_find(name);
    if (!run.desc)
        return usage_error("--panel: unknown panel '%s' (see --panel list)", name);
    if (sim_panel_render(scene, &run, msg, sizeof msg) != 0) {
        fprintf(stderr, "fixel-sim: %s\n", msg);
        return EXIT_ERROR;
    }
    img_error_t err;
    int rc = img_write(out, run.rgb, run.width, run.height, &err);
    free(run.rgb);
    if (rc != 0) {
        fprintf(stderr, "fixel-sim: %s\n", err.message);
        return EXIT_ERROR;
    }
    if (bus_stats) {
        const sim_panel_stats_t *f = &run.frame;
        printf("fixel-sim: bus init and clear %llu bytes (%llu commands); frame %llu bytes: %llu windows, "
               "%llu command and %llu parameter bytes, %llu pixel bytes\n",
               (unsigned long long)run.init.bytes, (unsigned long long)run.init.commands,
               (unsigned long long)f->bytes, (unsigned long long)run.windows,
               (unsigned long long)f->commands, (unsigned long long)f->params,
               (unsigned long long)f->pixel_bytes);
        printf("fixel-sim: bus at %lu Hz:", (unsigned long)hz);
        print_rate(" frame", sim_panel_bus_us(f->bytes, hz));
        putchar('\n');
        if (f->lost || f->early || run.init.early)
            printf("fixel-sim: bus %llu pixel bytes lost, %llu commands too early\n",
                   (unsigned long long)f->lost, (unsigned long long)(f->early + run.init.early));
    }
    if (!quiet)
        printf("fixel-sim: wrote %s (panel %s, rotation %d, %dx%d glass)\n", out, name, rotate,
               run.width, run.height);
    return EXIT_OK;
}

static int list_panels(void)
{
    for (int i = 0; fx_panel_list[i]; i++) {
        const fx_panel_desc_t *d = fx_panel_list[i];
        printf("%-16s %-8s %3dx%-3d %s\n", d->name, d->controller, d->width, d->height, d->module);
    }
    return EXIT_OK;
}

int main(int argc, char **argv)
{
    const char *scene_path = NULL, *out_path = NULL, *ids_path = NULL, *mask_path = NULL;
    int shading = -1, band = 0, band_given = 0, quiet = 0, stats = 0, pcf = 0, span_eval = 1;
    const char *panel_name = NULL;
    int rotate = 0, bus_stats = 0, rotate_given = 0, hz_given = 0, format_given = 0;
    uint32_t hz = DEFAULT_HZ;
    int shadow_size = 0, no_shadows = 0;
    int plan = 0, frames = 0, spin = -1, step = 10, step_given = 0, orbit = 0, orbit_given = 0;
    int full_redraw = 0, no_depth_skip = 0, no_light_skip = 0;
    fx_format_t format = FX_FORMAT_RGB888;
    int only_positional = 0;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (only_positional || a[0] != '-' || a[1] == '\0') {
            if (scene_path)
                return usage_error("more than one scene file ('%s')", a);
            scene_path = a;
            continue;
        }
        if (strcmp(a, "--") == 0) {
            only_positional = 1;
            continue;
        }
        /* "--name=value" */
        const char *eq = strncmp(a, "--", 2) == 0 ? strchr(a, '=') : NULL;
        size_t nlen = eq ? (size_t)(eq - a) : strlen(a);
        char name[32];
        if (nlen >= sizeof name)
            return usage_error("unknown option '%s'", a);
        memcpy(name, a, nlen);
        name[nlen] = '\0';

        int is_help = !strcmp(name, "-h") || !strcmp(name, "--help");
        int is_quiet = !strcmp(name, "-q") || !strcmp(name, "--quiet");
        int is_stats = !strcmp(name, "--stats");
        int is_pcf = !strcmp(name, "--pcf");
        int is_bus = !strcmp(name, "--bus-stats");
        int is_noshadow = !strcmp(name, "--no-shadows");
        int is_plan = !strcmp(name, "--plan");
        int is_full = !strcmp(name, "--full-redraw");
        int is_nodskip = !strcmp(name, "--no-depth-skip");
        int is_nlskip = !strcmp(name, "--no-light-skip");
        if ((is_help || is_quiet || is_stats || is_pcf || is_bus || is_noshadow || is_plan || is_full ||
             is_nodskip || is_nlskip) && eq)
            return usage_error("option '%s' takes no value", name);
        if (is_help) {
            fputs(usage_text, stdout);
            return EXIT_OK;
        }
        if (is_quiet) {
            quiet = 1;
            continue;
        }
        if (is_stats) {
            stats = 1;
            continue;
        }
        if (is_pcf) {
            pcf = 1;
            continue;
        }
        if (is_bus) {
            bus_stats = 1;
            continue;
        }
        if (is_noshadow) {
            no_shadows = 1;
            continue;
        }
        if (is_plan || is_full || is_nodskip || is_nlskip) {
            plan |= is_plan;
            full_redraw |= is_full;
            no_depth_skip |= is_nodskip;
            no_light_skip |= is_nlskip;
            continue;
        }
        if (!strcmp(name, "--frames") || !strcmp(name, "--spin") || !strcmp(name, "--step") ||
            !strcmp(name, "--orbit")) {
            const char *nv = option_value(argc, argv, &i, eq);
            int val;
            if (!nv)
                return usage_error("option '%s' needs a value", name);
            if (parse_signed(nv, &val))
                return usage_error("%s: bad number '%s'", name, nv);
            if (!strcmp(name, "--frames")) {
                if (val < 1 || val > 100000)
                    return usage_error("--frames must be 1..100000, not %d", val);
                frames = val;
            } else if (!strcmp(name, "--spin")) {
                if (val < 0)
                    return usage_error("--spin: object index must be >= 0, not %d", val);
                spin = val;
            } else if (!strcmp(name, "--step")) {
                step = val;
                step_given = 1;
            } else {
                orbit = val;
                orbit_given = 1;
            }
            continue;
        }
        if ((!strcmp(name, "--ids") || !strcmp(name, "--shadow-mask")) && !FX_TRACK_IDS)
            return usage_error("%s: " NO_IDS_MESSAGE, name);
        int is_out = !strcmp(name, "-o") || !strcmp(name, "--output");
        if (!is_out && strcmp(name, "--shading") && strcmp(name, "--band") &&
            strcmp(name, "--format") && strcmp(name, "--ids") && strcmp(name, "--shadow-mask") &&
            strcmp(name, "--evaluator") && strcmp(name, "--panel") && strcmp(name, "--rotate") &&
            strcmp(name, "--hz") && strcmp(name, "--shadow-size"))
            return usage_error("unknown option '%s'", a);
        const char *v = option_value(argc, argv, &i, eq);
        if (!v)
            return usage_error("option '%s' needs a value", name);
        if (is_out) {
            if (!*v)
                return usage_error("%s: empty file name", name);
            out_path = v;
        } else if (!strcmp(name, "--shading")) {
            if (!strcmp(v, "flat"))
                shading = FX_SHADE_FLAT;
            else if (!strcmp(v, "gouraud"))
                shading = FX_SHADE_GOURAUD;
            else if (!strcmp(v, "phong"))
                shading = FX_SHADE_PHONG;
            else
                return usage_error("--shading must be flat, gouraud or phong, not '%s'", v);
        } else if (!strcmp(name, "--evaluator")) {
            if (!strcmp(v, "span"))
                span_eval = 1;
            else if (!strcmp(v, "general"))
                span_eval = 0;
            else
                return usage_error("--evaluator must be span or general, not '%s'", v);
        } else if (!strcmp(name, "--ids")) {
            if (!*v)
                return usage_error("%s: empty file name", name);
            ids_path = v;
        } else if (!strcmp(name, "--shadow-mask")) {
            if (!*v)
                return usage_error("%s: empty file name", name);
            mask_path = v;
        } else if (!strcmp(name, "--panel")) {
            if (!strcmp(v, "list"))
                return list_panels();
            panel_name = v;
        } else if (!strcmp(name, "--rotate")) {
            rotate_given = 1;
            if (parse_int(v, &rotate) || rotate > 3)
                return usage_error("--rotate must be 0, 1, 2 or 3, not '%s'", v);
        } else if (!strcmp(name, "--hz")) {
            hz_given = 1;
            if (parse_hz(v, &hz))
                return usage_error("--hz: bad clock '%s' (1..1000000000 Hz)", v);
        } else if (!strcmp(name, "--shadow-size")) {
            if (parse_int(v, &shadow_size) || shadow_size < 8 || shadow_size > 512)
                return usage_error("--shadow-size must be 8..512, not '%s'", v);
        } else if (!strcmp(name, "--band")) {
            if (parse_int(v, &band))
                return usage_error("--band: bad number '%s'", v);
            band_given = 1;
        } else {
            format_given = 1;
            if (!strcmp(v, "rgb888"))
                format = FX_FORMAT_RGB888;
            else if (!strcmp(v, "rgb565"))
                format = FX_FORMAT_RGB565;
            else
                return usage_error("--format must be rgb888 or rgb565, not '%s'", v);
        }
    }
    if (!scene_path)
        return usage_error("no scene file given");
    if (!out_path && (ids_path || mask_path || frames || (!stats && !plan)))
        return usage_error("no output file given (-o OUT.png)");
    if (!frames && (spin >= 0 || step_given || orbit_given || full_redraw))
        return usage_error("--spin, --step, --orbit and --full-redraw need --frames N");
    if (frames && (ids_path || mask_path))
        return usage_error("--ids and --shadow-mask write one frame: not with --frames");
    if (frames && spin < 0 && !orbit_given)
        orbit = 10;
    if (out_path && ids_path && !strcmp(out_path, ids_path))
        return usage_error("--ids and -o name the same file ('%s')", out_path);
    if (mask_path && ((out_path && !strcmp(out_path, mask_path)) || (ids_path && !strcmp(ids_path, mask_path))))
        return usage_error("--shadow-mask names the same file as another output ('%s')", mask_path);

    if (!panel_name && (rotate_given || hz_given || bus_stats))
        return usage_error("--rotate, --hz and --bus-stats go with --panel");
    if (panel_name && (ids_path || mask_path || stats || format_given))
        return usage_error("--panel does not go with --ids, --shadow-mask, --stats or --format "
                           "(panels take RGB565)");
    if (panel_name && (plan || frames || no_depth_skip))
        return usage_error("--panel does not go with --plan, --frames or --no-depth-skip");

    const char *const outputs[3] = { out_path, ids_path, mask_path };
    guard_outputs(outputs);
    fx_scene_t scene;
    sim_scene_mem_t mem;
    char msg[512];
    if (sim_load_scene(scene_path, &scene, &mem, msg, sizeof msg) != 0) {
        fprintf(stderr, "fixel-sim: %s\n", msg);
        return EXIT_ERROR;
    }
    if (shadow_size)
        scene.shadow_size = shadow_size;
    if (no_shadows)
        scene.shadow_mode = FX_SHADOWS_NONE;
    int w = scene.width, h = scene.height;
    if (w < 1 || h < 1 || w > FX_SCENE_MAX_SIZE || h > FX_SCENE_MAX_SIZE) {
        fprintf(stderr, "fixel-sim: %s: image size %dx%d outside 1..%d\n", scene_path, w, h,
                FX_SCENE_MAX_SIZE);
        sim_scene_free(&mem);
        return EXIT_ERROR;
    }
    if (!band_given)
        band = DEFAULT_BAND < h ? DEFAULT_BAND : h;
    if (band < 1 || band > h) {
        fprintf(stderr, "fixel-sim: --band must be 1..%d\nTry 'fixel-sim --help'.\n", h);
        sim_scene_free(&mem);
        return EXIT_USAGE;
    }

    if (panel_name) {
        fx_render_opts_t opts;
        fx_render_opts_default(&opts);
        if (shading >= 0)
            opts.shading_override = shading;
        opts.shadow_pcf = pcf;
        opts.light_skip = !no_light_skip;
        int prc = run_panel(&scene, &opts, panel_name, rotate, band, bus_stats, hz, quiet, out_path);
        sim_scene_free(&mem);
        return prc;
    }

    /* the options of every frame (the animation adds its state and stats) */
    fx_render_opts_t fopts;
    fx_render_opts_default(&fopts);
    if (shading >= 0)
        fopts.shading_override = shading;
    fopts.shadow_pcf = pcf;
    fopts.shade_span = span_eval;
    fopts.light_skip = !no_light_skip;
    fopts.depth_skip = !no_depth_skip;
    size_t work_size = fx_render_work_size_opts(&scene, &fopts, band);
    if (work_size == 0) {
        fprintf(stderr, "fixel-sim: %s: invalid scene (no workspace size)\n", scene_path);
        sim_scene_free(&mem);
        return EXIT_ERROR;
    }
    size_t px = (size_t)w * (size_t)band;   /* <= 2048 * 2048: no overflow */
    size_t line_bytes = px * (size_t)fx_format_bpp(format);
    size_t depth_bytes = px * sizeof(fx_depth_t);
    if (stats) {
        printf("fixel-sim: ram line=%zu depth=%zu work=%zu total=%zu", line_bytes, depth_bytes,
               work_size, line_bytes + depth_bytes + work_size);
#if FX_TRACK_IDS
        printf(" ids=%zu", px * sizeof(uint32_t));
#endif
        putchar('\n');
        if (!out_path) {
            sim_scene_free(&mem);
            return fflush(stdout) == 0 ? EXIT_OK : EXIT_ERROR;
        }
    }
    if (plan) {
        fx_plan_t pl;
        fx_render_opts_t po;
        fx_render_opts_default(&po);
        if (shading >= 0)
            po.shading_override = shading;
        po.light_skip = !no_light_skip;
        int prc = fx_plan_init(&pl, &scene, &po);
        if (prc < 0) {
            fprintf(stderr, "fixel-sim: %s: no plan: %s (%d)\n", scene_path, strerror(-prc), prc);
            sim_scene_free(&mem);
            return EXIT_ERROR;
        }
        fx_plan_explain(&pl, &scene, print_line, NULL);
        if (!out_path) {
            sim_scene_free(&mem);
            return fflush(stdout) == 0 ? EXIT_OK : EXIT_ERROR;
        }
    }
    if (spin >= scene.nobjects) {
        fprintf(stderr, "fixel-sim: --spin %d: the scene has %d objects\nTry 'fixel-sim --help'.\n",
                spin, scene.nobjects);
        sim_scene_free(&mem);
        return EXIT_USAGE;
    }
    uint8_t *line_buf = malloc(line_bytes);
    fx_depth_t *depth_buf = malloc(depth_bytes);
    void *work = malloc(work_size);
    frame_t frame = {0};
    frame.rgb = malloc((size_t)w * (size_t)h * 3);
    frame.row_seen = calloc((size_t)h, 1);
    frame.width = w;
    frame.height = h;
    frame.band_lines = band;
    frame.format = format;
    int status = EXIT_OK;
    int ids_ok = 1;
#if FX_TRACK_IDS
    uint32_t *id_band = malloc(px * sizeof *id_band);
    frame.ids = calloc((size_t)w * (size_t)h, sizeof *frame.ids);
    frame.id_band = id_band;
    ids_ok = id_band && frame.ids;
#endif
    if (!line_buf || !depth_buf || !work || !frame.rgb || !frame.row_seen || !ids_ok) {
        fprintf(stderr, "fixel-sim: out of memory\n");
        status = EXIT_ERROR;
    }

    /* The animation works on a copy of the objects; the frame state is the
     * renderer's memory of the previous frame. */
    fx_object_t *objs = NULL;
    const fx_object_t *base_objs = scene.objects;
    fx_vec3_t eye0 = scene.camera.eye;
    fx_framestate_t *fstate = NULL;
    if (status == EXIT_OK && frames) {
        size_t fs = fx_framestate_size(h, band);
        objs = malloc((size_t)(scene.nobjects ? scene.nobjects : 1) * sizeof *objs);
        fstate = full_redraw ? NULL : malloc(fs);
        if (!objs || (!full_redraw && (!fstate || fx_framestate_init(fstate, fs, h, band) < 0))) {
            fprintf(stderr, "fixel-sim: out of memory\n");
            status = EXIT_ERROR;
        } else {
            if (scene.nobjects)
                memcpy(objs, base_objs, (size_t)scene.nobjects * sizeof *objs);
            scene.objects = objs;
        }
    }
    long tot_bands = 0, tot_unchanged = 0;
    unsigned long long tot_flushed = 0, tot_skipped = 0;
    for (int k = 0; status == EXIT_OK && k < (frames ? frames : 1); k++) {
        fx_render_opts_t opts = fopts;
        fx_render_stats_t rs;
        opts.state = fstate;
        opts.stats = &rs;
        fx_target_t target = {
            .line_buf = line_buf,
            .depth_buf = depth_buf,
            .band_lines = band,
            .format = format,
            .flush = flush_band,
            .flush_ctx = &frame,
#if FX_TRACK_IDS
            .id_buf = id_band,
#endif
        };
        if (frames)
            animate(&scene, objs, base_objs, eye0, k, spin, step, orbit);
        memset(frame.row_seen, 0, (size_t)h);
        frame.bands = 0;
        int rc = fx_render(&scene, &opts, work, work_size, &target);
        if (rc != 0) {
            if (frame.error[0])
                fprintf(stderr, "fixel-sim: render failed: %s\n", frame.error);
            else
                fprintf(stderr, "fixel-sim: render failed: %s (%d)\n", strerror(-rc), rc);
            status = EXIT_ERROR;
            break;
        }
        /* every row arrives, except those of unchanged bands (the panel keeps them) */
        int seen = 0;
        for (int y = 0; y < h; y++)
            seen += frame.row_seen[y];
        if ((size_t)seen * (size_t)w * (size_t)fx_format_bpp(format) != rs.bytes_flushed ||
            (rs.bands_unchanged == 0 && seen != h)) {
            fprintf(stderr, "fixel-sim: render failed: %d of %d rows flushed, %lu bytes reported\n",
                    seen, h, (unsigned long)rs.bytes_flushed);
            status = EXIT_ERROR;
            break;
        }
        if (plan)
            printf("band: %d bands, %d empty, %d without depth test\n", rs.bands, rs.bands_empty,
                   rs.bands_no_depth);
        if (!frames)
            break;
        tot_bands += rs.bands;
        tot_unchanged += rs.bands_unchanged;
        tot_flushed += rs.bytes_flushed;
        tot_skipped += rs.bytes_skipped;
        char *fp = frame_path(out_path, k);
        img_error_t ferr;
        if (!fp) {
            fprintf(stderr, "fixel-sim: out of memory\n");
            status = EXIT_ERROR;
        } else if (img_write(fp, frame.rgb, w, h, &ferr) != 0) {
            fprintf(stderr, "fixel-sim: %s\n", ferr.message);
            status = EXIT_ERROR;
        } else if (!quiet) {
            printf("fixel-sim: frame %d: wrote %s (%d bands: %d drawn, %d unchanged, %d without depth "
                   "test; %lu bytes flushed, %lu skipped)\n",
                   k, fp, rs.bands, rs.bands - rs.bands_unchanged, rs.bands_unchanged,
                   rs.bands_no_depth, (unsigned long)rs.bytes_flushed, (unsigned long)rs.bytes_skipped);
        }
        free(fp);
    }
    if (status == EXIT_OK && frames && !quiet)
        printf("fixel-sim: %d frames: %ld of %ld bands unchanged, %llu of %llu bytes skipped\n", frames,
               tot_unchanged, tot_bands, tot_skipped, tot_flushed + tot_skipped);
    free(objs);
    free(fstate);

    char *ids_tmp = NULL, *mask_tmp = NULL;
#if FX_TRACK_IDS
    if (status == EXIT_OK && ids_path) {
        ids_tmp = ids_write_tmp(ids_path, w, h, frame.ids, msg, sizeof msg);
        if (!ids_tmp) {
            fprintf(stderr, "fixel-sim: %s\n", msg);
            status = EXIT_ERROR;
        }
    }
    if (status == EXIT_OK && mask_path) {
        mask_tmp = mask_write_tmp(mask_path, w, h, frame.ids, msg, sizeof msg);
        if (!mask_tmp) {
            fprintf(stderr, "fixel-sim: %s\n", msg);
            status = EXIT_ERROR;
        }
    }
#endif
    if (status == EXIT_OK && !frames) {
        img_error_t err;
        if (img_write(out_path, frame.rgb, w, h, &err) != 0) {
            fprintf(stderr, "fixel-sim: %s\n", err.message);
            status = EXIT_ERROR;
        } else if (ids_tmp && rename(ids_tmp, ids_path) != 0) {
            fprintf(stderr, "fixel-sim: %s: %s\n", ids_path, strerror(errno));
            remove(out_path);   /* all outputs or none */
            status = EXIT_ERROR;
        } else if (mask_tmp && rename(mask_tmp, mask_path) != 0) {
            fprintf(stderr, "fixel-sim: %s: %s\n", mask_path, strerror(errno));
            remove(out_path);   /* all outputs or none */
            if (ids_path)
                remove(ids_path);
            status = EXIT_ERROR;
        } else if (!quiet) {
            printf("fixel-sim: wrote %s (%dx%d, %d band%s)\n", out_path, w, h, frame.bands,
                   frame.bands == 1 ? "" : "s");
        }
    }
    if (ids_tmp) {
        if (status != EXIT_OK)
            remove(ids_tmp);   /* gone already when the rename succeeded */
        free(ids_tmp);
    }
    if (mask_tmp) {
        if (status != EXIT_OK)
            remove(mask_tmp);
        free(mask_tmp);
    }
#if FX_TRACK_IDS
    free(id_band);
    free(frame.ids);
#endif
    free(line_buf);
    free(depth_buf);
    free(work);
    free(frame.rgb);
    free(frame.row_seen);
    sim_scene_free(&mem);
    for (int i = 0; i < 3; i++)
        free(tmp_names[i]);
    return status;
}
