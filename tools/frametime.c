/*
 * fixel-frametime: wall time of fx_render alone (no loading, no image
 * writing), averaged over many frames, for the README and issue notes.
 *
 *   fixel-frametime SCENE [--shading flat|gouraud|phong] [--band B] [--frames N]
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../sim/load.h"
#include "fixel/render.h"

static int flush_none(void *ctx, int y0, int lines, const uint8_t *px)
{
    (void)ctx, (void)y0, (void)lines, (void)px;
    return 0;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int usage(FILE *f, int rc)
{
    fprintf(f, "usage: fixel-frametime SCENE [--shading flat|gouraud|phong] [--band B] [--frames N]\n"
               "Renders SCENE N times (default 200) into a line buffer of B lines (default 16)\n"
               "with a flush that does nothing, and prints the mean wall time of one frame.\n");
    return rc;
}

int main(int argc, char **argv)
{
    const char *path = NULL;
    int shading = -1, band = 16, frames = 200;
    char err[512];
    fx_scene_t scene;
    sim_scene_mem_t mem;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h"))
            return usage(stdout, 0);
        if ((!strcmp(a, "--shading") || !strcmp(a, "--band") || !strcmp(a, "--frames")) && i + 1 < argc) {
            const char *v = argv[++i];
            char *end;
            long n;
            if (!strcmp(a, "--shading")) {
                shading = !strcmp(v, "flat") ? 0 : !strcmp(v, "gouraud") ? 1 : !strcmp(v, "phong") ? 2 : -2;
                if (shading == -2) {
                    fprintf(stderr, "fixel-frametime: --shading must be flat, gouraud or phong\n");
                    return 2;
                }
                continue;
            }
            errno = 0;
            n = strtol(v, &end, 10);
            if (errno || *end || n < 1 || n > 1000000) {
                fprintf(stderr, "fixel-frametime: %s: bad number '%s'\n", a, v);
                return 2;
            }
            if (!strcmp(a, "--band"))
                band = (int)n;
            else
                frames = (int)n;
            continue;
        }
        if (a[0] == '-' || path) {
            fprintf(stderr, "fixel-frametime: unexpected argument '%s'\n", a);
            return usage(stderr, 2);
        }
        path = a;
    }
    if (!path)
        return usage(stderr, 2);
    memset(&mem, 0, sizeof mem);
    if (sim_load_scene(path, &scene, &mem, err, sizeof err) < 0) {
        fprintf(stderr, "fixel-frametime: %s\n", err);
        return 1;
    }
    if (band > scene.height)
        band = scene.height;
    {
        size_t ws = fx_render_work_size(&scene);
        void *work = malloc(ws ? ws : 8);
        uint8_t *line = malloc((size_t)band * (size_t)scene.width * 3);
        fx_depth_t *z = malloc((size_t)band * (size_t)scene.width * sizeof *z);
        fx_render_opts_t opts;
        fx_target_t t;
        double t0, t1;
        int rc = 0;
        memset(&t, 0, sizeof t);
        t.line_buf = line;
        t.depth_buf = z;
        t.band_lines = band;
        t.format = FX_FORMAT_RGB888;
        t.flush = flush_none;
        fx_render_opts_default(&opts);
        opts.shading_override = shading;
        t0 = now_s();
        for (int f = 0; f < frames && rc == 0; f++)
            rc = fx_render(&scene, &opts, work, ws, &t);
        t1 = now_s();
        if (rc != 0) {
            fprintf(stderr, "fixel-frametime: render failed (%d)\n", rc);
        } else {
            printf("%s: %d frames, %.1f us per frame (%dx%d, band %d)\n", path, frames,
                   (t1 - t0) / frames * 1e6, scene.width, scene.height, band);
        }
        free(work);
        free(line);
        free(z);
        sim_scene_free(&mem);
        return rc ? 1 : 0;
    }
}
