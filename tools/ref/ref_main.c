/*
 * fixel-ref: render a scene in double precision, the yardstick for fixel.
 *
 *   fixel-ref SCENE -o OUT.png [--shading flat|gouraud|phong] [--ids OUT.ids]
 *             [--coverage OUT.cnt] [--shadow-mask OUT.pgm] [--stats] [--help]
 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "../../sim/png.h"
#include "ref_ids.h"
#include "ref_render.h"
#include "ref_scene.h"

static const char usage_text[] =
    "usage: fixel-ref SCENE -o OUT.png [options]\n"
    "Render SCENE (SCENE-FORMAT.md version 1) in double precision: the yardstick\n"
    "fixel's fixed-point renderer is measured against (conventions:\n"
    "tools/ref/ref_render.h).\n"
    "  -o OUT               output image: .ppm writes binary PPM, any other name PNG\n"
    "  --shading MODE       flat, gouraud or phong for every object\n"
    "  --ids FILE           per-pixel triangle IDs: FXID format, 0 = background,\n"
    "                       else 1 + global triangle index (tools/ref/ref_ids.h)\n"
    "  --coverage FILE      per-pixel count of fragments that passed the coverage\n"
    "                       test (FXCN format): 1 inside a watertight surface\n"
    "  --shadow-mask FILE   PGM (P5, maxval 2): 0 = background or no shadow light\n"
    "                       considered, 1 = lit by all considered shadow lights,\n"
    "                       2 = in shadow from at least one\n"
    "  --stats              print triangles, culled pieces and run time on stderr\n"
    "  --help               this text\n"
    "Exit status: 0 rendered; 1 bad arguments, a scene error (reported as\n"
    "FILE:LINE: message; no output is written) or a failed write.\n";

/* Write buf to a temporary file beside path and rename it into place. */
static int write_atomic(const char *path, const uint8_t *buf, size_t len)
{
    size_t n = strlen(path) + 8;
    char *tmp = malloc(n);
    int fd;
    size_t done = 0;

    if (!tmp) {
        fprintf(stderr, "fixel-ref: %s: out of memory\n", path);
        return -1;
    }
    snprintf(tmp, n, "%s.XXXXXX", path);
    fd = mkstemp(tmp);
    if (fd < 0) {
        fprintf(stderr, "fixel-ref: %s: cannot create: %s\n", path, strerror(errno));
        free(tmp);
        return -1;
    }
    while (done < len) {
        ssize_t w = write(fd, buf + done, len - done);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            break;
        }
        done += (size_t)w;
    }
    if (done < len || fchmod(fd, 0644) != 0 || close(fd) != 0) {
        fprintf(stderr, "fixel-ref: %s: write failed: %s\n", path, strerror(errno));
        if (done < len)
            close(fd);
        unlink(tmp);
        free(tmp);
        return -1;
    }
    if (rename(tmp, path) != 0) {
        fprintf(stderr, "fixel-ref: %s: cannot rename into place: %s\n", path, strerror(errno));
        unlink(tmp);
        free(tmp);
        return -1;
    }
    free(tmp);
    return 0;
}

static int write_map(const char *path, const char *magic, const ref_frame_t *fr,
                     const uint32_t *values)
{
    size_t len = 0;
    uint8_t *buf = ref_map_encode(magic, (uint32_t)fr->width, (uint32_t)fr->height, values, &len);
    int rc;
    if (!buf) {
        fprintf(stderr, "fixel-ref: %s: out of memory\n", path);
        return -1;
    }
    rc = write_atomic(path, buf, len);
    free(buf);
    return rc;
}

static int write_mask(const char *path, const ref_frame_t *fr)
{
    char head[64];
    size_t npix = (size_t)fr->width * (size_t)fr->height;
    int hl = snprintf(head, sizeof head, "P5\n%d %d\n2\n", fr->width, fr->height);
    uint8_t *buf = malloc((size_t)hl + npix);
    int rc;
    if (!buf) {
        fprintf(stderr, "fixel-ref: %s: out of memory\n", path);
        return -1;
    }
    memcpy(buf, head, (size_t)hl);
    memcpy(buf + hl, fr->shadow, npix);
    rc = write_atomic(path, buf, (size_t)hl + npix);
    free(buf);
    return rc;
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int usage_error(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "fixel-ref: ");
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(fixel-ref --help for usage)\n");
    return 1;
}

int main(int argc, char **argv)
{
    const char *scene_path = NULL, *out = NULL, *ids = NULL, *cov = NULL, *mask = NULL;
    ref_render_opts_t opts = {-1};
    int stats = 0, rc = 1;
    ref_scene_t scene;
    ref_frame_t frame;
    ref_error_t err;
    img_error_t ierr;
    double t0;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char **dst = NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage_text, stdout);
            return 0;
        } else if (!strcmp(a, "-o")) {
            dst = &out;
        } else if (!strcmp(a, "--ids")) {
            dst = &ids;
        } else if (!strcmp(a, "--coverage")) {
            dst = &cov;
        } else if (!strcmp(a, "--shadow-mask")) {
            dst = &mask;
        } else if (!strcmp(a, "--stats")) {
            stats = 1;
            continue;
        } else if (!strcmp(a, "--shading")) {
            const char *m = i + 1 < argc ? argv[++i] : "";
            if (!strcmp(m, "flat"))
                opts.shading = REF_SHADE_FLAT;
            else if (!strcmp(m, "gouraud"))
                opts.shading = REF_SHADE_GOURAUD;
            else if (!strcmp(m, "phong"))
                opts.shading = REF_SHADE_PHONG;
            else
                return usage_error("--shading: expected flat, gouraud or phong, not '%s'", m);
            continue;
        } else if (a[0] == '-' && a[1] != '\0') {
            return usage_error("unknown option '%s'", a);
        } else {
            if (scene_path)
                return usage_error("more than one scene given ('%s')", a);
            scene_path = a;
            continue;
        }
        if (i + 1 >= argc || argv[i + 1][0] == '\0')
            return usage_error("%s needs a file name", a);
        if (*dst)
            return usage_error("%s given twice", a);
        *dst = argv[++i];
    }
    if (!scene_path)
        return usage_error("%s", "no scene given");
    if (!out)
        return usage_error("%s", "no output given (-o OUT.png)");

    t0 = now_seconds();
    if (ref_scene_load(scene_path, &scene, &err)) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
    }
    if (ref_render(&scene, &opts, &frame, &err)) {
        fprintf(stderr, "%s\n", err.message);
        ref_scene_free(&scene);
        return 1;
    }
    if ((ids && write_map(ids, REF_MAP_MAGIC_IDS, &frame, frame.ids)) ||
        (cov && write_map(cov, REF_MAP_MAGIC_COVERAGE, &frame, frame.coverage)) ||
        (mask && write_mask(mask, &frame)))
        goto out;
    if (img_write(out, frame.rgb, frame.width, frame.height, &ierr)) {
        fprintf(stderr, "fixel-ref: %s: %s\n", out, ierr.message);
        goto out;
    }
    if (stats)
        fprintf(stderr, "fixel-ref: %s: %dx%d, %zu triangles, %zu back-facing pieces culled, %.3f s\n",
                scene_path, frame.width, frame.height, frame.triangles, frame.culled,
                now_seconds() - t0);
    rc = 0;
out:
    ref_frame_free(&frame);
    ref_scene_free(&scene);
    return rc;
}
