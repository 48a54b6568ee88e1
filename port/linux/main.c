/*
 * fixel-panel: render a scene onto an SPI panel on a Linux board: data
 * through spidev (or bit-banged over GPIO), D/C, reset and backlight
 * through libgpiod.
 *
 *   fixel-panel --panel st7789 --spi /dev/spidev0.0 --gpiochip gpiochip0 \
 *               --dc 25 --rst 27 --bl 18 [--rotate R] [--hz N] [--frames N] [--spin]
 *               [--full-redraw] SCENE
 *
 * Prints frames per second, split into render and transfer time (the
 * transfer overlaps the next band's rendering unless --sync). From one
 * frame to the next the renderer keeps a frame state (fixel/framestate.h):
 * a band that did not change is neither drawn nor sent, the panel still
 * shows it (each band is its own CASET/RASET window); --full-redraw draws
 * and sends every band of every frame. With more than one frame the
 * summary adds the bands and bytes skipped over all frames. Exit
 * status: 0 done; 1 the scene, the device, a line or a transfer failed
 * (the message names it); 2 usage error.
 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../../sim/load.h"
#include "../panel/panel.h"
#include "board.h"
#include "fixel/config.h"
#include "fixel/framestate.h"
#include "fixel/render.h"

#define EXIT_USAGE 2

static const char usage_text[] =
    "usage: fixel-panel --panel NAME (--spi DEV | --bitbang) --gpiochip CHIP --dc LINE\n"
    "                   [options] SCENE\n"
    "Render a fixel scene onto an SPI display panel and print the frame rate.\n"
    "\n"
    "  --panel NAME      st7789 st7789-240x320 st7789-135x240 ili9341 st7735\n"
    "                    st7735-80x160 gc9a01 ('--panel list' describes them)\n"
    "  --spi DEV         spidev device, e.g. /dev/spidev0.0 (SPI0 CE0)\n"
    "  --bitbang         no SPI controller: toggle --sclk, --mosi (and --cs) lines\n"
    "                    through libgpiod instead (slow: seconds per frame)\n"
    "  --gpiochip CHIP   GPIO chip: path, name, number or label (gpiodetect lists them)\n"
    "  --dc LINE         data/command line: offset (25) or name (GPIO25)\n"
    "  --rst LINE        reset line (optional; else SWRESET)\n"
    "  --bl LINE         backlight line (optional)\n"
    "  --cs, --sclk, --mosi LINE   the bit-banged lines (--cs optional)\n"
    "  --rotate R        0..3, R x 90 degrees clockwise (default 0)\n"
    "  --hz N            pixel clock, Hz (default 40000000)\n"
    "  --cmd-hz N        clock for commands and parameters (default 10000000, at\n"
    "                    most --hz)\n"
    "  --mode M          SPI mode 0..3 (default 0)\n"
    "  --band B          lines per band (default 16)\n"
    "  --sync            send in the renderer's thread (default: a transfer thread\n"
    "                    sends band n while band n + 1 is drawn; spidev only)\n"
    "  --frames N        frames to draw (default 1, 100 with --spin)\n"
    "  --spin            turn every object 3 degrees about y per frame\n"
    "  --full-redraw     draw and send every band of every frame (default: the\n"
    "                    bands that did not change since the last frame are\n"
    "                    neither drawn nor sent; the panel still shows them)\n"
    "  -q, --quiet       print only errors\n"
    "  -h, --help        show this text\n"
    "\n"
    "The scene must fit the panel at that rotation; it is drawn at the top left\n"
    "on black. Exit status: 0 done; 1 scene, device, line or transfer failure;\n"
    "2 usage error.\n";

static int usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

static int usage_error(const char *fmt, ...)
{
    va_list ap;
    fputs("fixel-panel: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputs("\nTry 'fixel-panel --help'.\n", stderr);
    return EXIT_USAGE;
}

static int parse_u32(const char *s, uint32_t lo, uint32_t hi, uint32_t *out)
{
    uint64_t v = 0;
    if (!s || !*s)
        return -1;
    for (; *s; s++) {
        if (*s < '0' || *s > '9')
            return -1;
        v = v * 10u + (uint64_t)(*s - '0');
        if (v > hi)
            return -1;
    }
    if (v < lo)
        return -1;
    *out = (uint32_t)v;
    return 0;
}

static uint64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (uint64_t)t.tv_sec * 1000000000u + (uint64_t)t.tv_nsec;
}

/* "12.345 ms" */
static void print_ms(const char *label, uint64_t ns)
{
    uint64_t us = (ns + 500u) / 1000u;
    printf("%s %llu.%03llu ms", label, (unsigned long long)(us / 1000u),
           (unsigned long long)(us % 1000u));
}

typedef struct args {
    const char *panel, *scene;
    fxl_board_cfg_t cfg;
    int bitbang, rotate, band, spin, full_redraw, quiet;
    uint32_t frames;
    int frames_given;
} args_t;

static int parse_args(int argc, char **argv, args_t *a)
{
    memset(a, 0, sizeof *a);
    a->cfg.hz = 40000000u;
    a->cfg.cmd_hz = 10000000u;
    a->band = 16;
    a->frames = 1;
    int cmd_hz_given = 0;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        if (o[0] != '-') {
            if (a->scene)
                return usage_error("more than one scene file ('%s')", o);
            a->scene = o;
            continue;
        }
        if (!strcmp(o, "-h") || !strcmp(o, "--help")) {
            fputs(usage_text, stdout);
            return 1;
        }
        if (!strcmp(o, "--bitbang")) {
            a->bitbang = 1;
            continue;
        }
        if (!strcmp(o, "--sync")) {
            a->cfg.sync = 1;
            continue;
        }
        if (!strcmp(o, "--spin")) {
            a->spin = 1;
            continue;
        }
        if (!strcmp(o, "--full-redraw")) {
            a->full_redraw = 1;
            continue;
        }
        if (!strcmp(o, "-q") || !strcmp(o, "--quiet")) {
            a->quiet = 1;
            continue;
        }
        static const char *const valued[] = {"--panel", "--spi", "--gpiochip", "--dc", "--rst",
                                             "--bl", "--cs", "--sclk", "--mosi", "--rotate",
                                             "--hz", "--cmd-hz", "--mode", "--band", "--frames",
                                             NULL};
        int known = 0;
        for (int k = 0; valued[k]; k++)
            known |= !strcmp(o, valued[k]);
        if (!known)
            return usage_error("unknown option '%s'", o);
        if (i + 1 >= argc)
            return usage_error("option '%s' needs a value", o);
        const char *v = argv[++i];
        uint32_t n;
        if (!strcmp(o, "--panel")) {
            a->panel = v;
        } else if (!strcmp(o, "--spi")) {
            a->cfg.spi = v;
        } else if (!strcmp(o, "--gpiochip")) {
            a->cfg.chip = v;
        } else if (!strcmp(o, "--dc")) {
            a->cfg.dc = v;
        } else if (!strcmp(o, "--rst")) {
            a->cfg.rst = v;
        } else if (!strcmp(o, "--bl")) {
            a->cfg.bl = v;
        } else if (!strcmp(o, "--cs")) {
            a->cfg.cs = v;
        } else if (!strcmp(o, "--sclk")) {
            a->cfg.sclk = v;
        } else if (!strcmp(o, "--mosi")) {
            a->cfg.mosi = v;
        } else if (!strcmp(o, "--rotate")) {
            if (parse_u32(v, 0, 3, &n))
                return usage_error("--rotate must be 0, 1, 2 or 3, not '%s'", v);
            a->rotate = (int)n;
        } else if (!strcmp(o, "--hz") || !strcmp(o, "--cmd-hz")) {
            if (parse_u32(v, 1000, 1000000000u, &n))
                return usage_error("%s: bad clock '%s' (1000..1000000000 Hz)", o, v);
            if (o[2] == 'h')
                a->cfg.hz = n;
            else
                a->cfg.cmd_hz = n, cmd_hz_given = 1;
        } else if (!strcmp(o, "--mode")) {
            if (parse_u32(v, 0, 3, &n))
                return usage_error("--mode must be 0..3, not '%s'", v);
            a->cfg.mode = (int)n;
        } else if (!strcmp(o, "--band")) {
            if (parse_u32(v, 1, 2048, &n))
                return usage_error("--band must be 1..2048, not '%s'", v);
            a->band = (int)n;
        } else {
            if (parse_u32(v, 1, 1000000, &n))
                return usage_error("--frames must be 1..1000000, not '%s'", v);
            a->frames = n;
            a->frames_given = 1;
        }
    }
    if (a->panel && !strcmp(a->panel, "list"))
        return 0;
    if (!a->panel)
        return usage_error("no panel given (--panel NAME)");
    if (!fx_panel_find(a->panel))
        return usage_error("unknown panel '%s' (see --panel list)", a->panel);
    if (!a->scene)
        return usage_error("no scene file given");
    if (!a->bitbang == !a->cfg.spi)
        return usage_error("give one of --spi DEV and --bitbang");
    if (a->bitbang && (!a->cfg.sclk || !a->cfg.mosi))
        return usage_error("--bitbang needs --sclk and --mosi");
    if (!a->bitbang && (a->cfg.sclk || a->cfg.mosi || a->cfg.cs))
        return usage_error("--cs, --sclk and --mosi are for --bitbang (spidev drives CS itself)");
    if (!a->cfg.chip || !a->cfg.dc)
        return usage_error("--gpiochip and --dc are needed");
    if (!cmd_hz_given && a->cfg.cmd_hz > a->cfg.hz)
        a->cfg.cmd_hz = a->cfg.hz;
    if (a->spin && !a->frames_given)
        a->frames = 100;
    return 0;
}

static int list_panels(void)
{
    for (int i = 0; fx_panel_list[i]; i++) {
        const fx_panel_desc_t *d = fx_panel_list[i];
        printf("%-16s %-8s %3dx%-3d %s\n", d->name, d->controller, d->width, d->height, d->module);
    }
    return 0;
}

int main(int argc, char **argv)
{
    args_t a;
    int rc = parse_args(argc, argv, &a);
    if (rc)
        return rc == 1 ? 0 : rc;
    if (!strcmp(a.panel, "list"))
        return list_panels();

    fx_scene_t scene;
    sim_scene_mem_t mem;
    char msg[512];
    if (sim_load_scene(a.scene, &scene, &mem, msg, sizeof msg) != 0) {
        fprintf(stderr, "fixel-panel: %s\n", msg);
        return 1;
    }
    const fx_panel_desc_t *d = fx_panel_find(a.panel);
    int pw = a.rotate & 1 ? d->height : d->width, ph = a.rotate & 1 ? d->width : d->height;
    if (scene.width > pw || scene.height > ph) {
        fprintf(stderr, "fixel-panel: %s: the scene is %dx%d; %s at rotation %d shows %dx%d "
                "(change `size` in the scene)\n", a.scene, scene.width, scene.height, d->name,
                a.rotate, pw, ph);
        sim_scene_free(&mem);
        return 1;
    }
    int band = a.band < scene.height ? a.band : scene.height;
    size_t px = (size_t)band * (size_t)scene.width;
    size_t ws = fx_render_work_size(&scene);
    uint8_t *line = malloc(px * 4);     /* two RGB565 line buffers */
    fx_depth_t *depth = malloc(px * sizeof *depth);
    void *work = malloc(ws ? ws : 8);
    fx_object_t *objs = malloc(((size_t)scene.nobjects + 1u) * sizeof *objs);
    /* the renderer's memory of the last frame (none: every band every frame) */
    int skip = FX_ENABLE_FRAMESTATE && !a.full_redraw;
    size_t fs = skip ? fx_framestate_size(scene.height, band) : 0;
    fx_framestate_t *state = fs ? malloc(fs) : NULL;
    int state_ok = !skip || (state && fx_framestate_init(state, fs, scene.height, band) == 0);
    if (!line || !depth || !work || !objs || !ws || !state_ok) {
        fprintf(stderr, "fixel-panel: %s\n", !ws ? "invalid scene"
                : state_ok ? "out of memory" : "out of memory for the frame state");
        free(line), free(depth), free(work), free(objs), free(state);
        sim_scene_free(&mem);
        return 1;
    }
    memcpy(objs, scene.objects, (size_t)scene.nobjects * sizeof *objs);
    scene.objects = objs;

    fxl_board_t board;
    fx_panel_t panel;
    int status = 0;
    if (fxl_board_open(&board, &a.cfg) < 0) {
        fprintf(stderr, "fixel-panel: %s\n", board.err);
        status = 1;
        goto out_free;
    }
    if (board.warn[0] && !a.quiet)
        fprintf(stderr, "fixel-panel: warning: %s\n", board.warn);
    const fx_panel_io_t *io = fxl_board_io_for(&board);
    int async = io->write_start != NULL;
    rc = fx_panel_open(&panel, d, a.rotate, io, &board);
    if (rc == 0)
        rc = fx_panel_fill(&panel, 0x0000);
    if (rc == 0)
        rc = fx_panel_set_frame(&panel, 0, 0, scene.width, scene.height, async);
    if (rc < 0) {
        fprintf(stderr, "fixel-panel: %s: %s\n", d->name, board.err[0] ? board.err : strerror(-rc));
        status = 1;
        goto out_close;
    }

    fx_render_opts_t opts;
    fx_render_stats_t rs;
    fx_render_opts_default(&opts);
    opts.state = state;
    opts.stats = &rs;
    unsigned long long bands = 0, unchanged = 0, flushed = 0, skipped = 0;
    fx_target_t t;
    fx_panel_target(&panel, &t, line, async ? line + px * 2 : NULL, depth, band);
    uint64_t spi0 = board.spi.bytes;
    board.write_ns = board.sync_ns = board.wait_ns = 0;
    uint64_t t0 = now_ns();
    for (uint32_t f = 0; f < a.frames; f++) {
        if (a.spin && f) {
            for (int i = 0; i < scene.nobjects; i++) {
                /* Q16.16 degrees, kept in (-360, 360): no overflow */
                q16_16_t y = objs[i].rotate_deg.y % (360 * 65536) + 3 * 65536;
                objs[i].rotate_deg.y = y >= 360 * 65536 ? y - 360 * 65536 : y;
            }
        }
        rc = fx_render(&scene, &opts, work, ws, &t);
        /* a failed frame ends the run (the renderer has marked the state
         * invalid: what the panel shows is unknown) */
        if (rc < 0) {
            fprintf(stderr, "fixel-panel: frame %lu: %s\n", (unsigned long)f,
                    board.err[0] ? board.err : strerror(-rc));
            status = 1;
            break;
        }
        bands += (unsigned)rs.bands;
        unchanged += (unsigned)rs.bands_unchanged;
        flushed += rs.bytes_flushed;
        skipped += rs.bytes_skipped;
    }
    uint64_t total = now_ns() - t0;
    if (status == 0 && !a.quiet) {
        uint64_t per = total / a.frames, xfer = board.write_ns / a.frames;
        uint64_t waited = (board.sync_ns + board.wait_ns) / a.frames;
        uint64_t fps100 = total ? (uint64_t)a.frames * 100000000000u / total : 0;
        printf("fixel-panel: %s, %dx%d at rotation %d, %lu frame%s: %llu.%02llu fps;",
               d->name, scene.width, scene.height, a.rotate, (unsigned long)a.frames,
               a.frames == 1 ? "" : "s", (unsigned long long)(fps100 / 100u),
               (unsigned long long)(fps100 % 100u));
        print_ms(" per frame", per);
        print_ms(": render", per > waited ? per - waited : 0);
        print_ms(", transfer", xfer);
        if (async) {
            print_ms(" (overlapped; waited", board.wait_ns / a.frames);
            putchar(')');
        }
        if (board.use_spi)
            printf(" (%llu bytes per frame)",
                   (unsigned long long)((board.spi.bytes - spi0) / a.frames));
        if (a.frames > 1)
            printf("; %llu of %llu bands unchanged, %llu of %llu bytes skipped", unchanged, bands,
                   skipped, flushed + skipped);
        putchar('\n');
    }
out_close:
    fxl_board_close(&board);
out_free:
    free(line);
    free(depth);
    free(work);
    free(objs);
    free(state);
    sim_scene_free(&mem);
    return status;
}
