/*
 * fixel-diff: error metrics between a test image and a reference image.
 *
 *   fixel-diff TEST.png REF.png [--heatmap OUT.png]
 *              [--ids-test A.ids --ids-ref B.ids] [--csv] [--csv-header]
 *
 * DEFINITIONS (errors are per 8-bit channel, in LSB = 1/255)
 *   e(p, c) = |test(p, c) - ref(p, c)|, e(p) = max over the three channels.
 *   psnr = 10 log10(255^2 / MSE), MSE over every channel of every pixel of
 *     the set; "inf" when MSE = 0.
 *   mean = mean of e(p, c) over every channel of the set; max = max e(p).
 *   within N = share of the set's pixels with e(p) <= N LSB (N = 1, 2).
 *   Shares are printed as percentages truncated (not rounded), so 100%
 *   means every pixel.
 *   Coverage (only with both ID files, FXID format of tools/ref/ref_ids.h):
 *   a pixel's coverage differs when its two IDs differ: another triangle,
 *   or background in one image only. The metrics are then given again for
 *   the same-coverage pixels and for the coverage-differing pixels.
 *   Without ID files coverage is not measured (it is never guessed from
 *   colours).
 * HEAT MAP (same size as the inputs): e(p) = 0 black, 1 dark blue (0,0,160),
 *   2 green (0,160,0), 3..63 yellow (255,255,0) fading linearly to red
 *   (255,0,0) at 63 and above; coverage-differing pixels magenta (255,0,255).
 * Exit status: 0 when the comparison ran, whatever the errors; 1 on bad
 * arguments, unreadable input or inputs of different sizes.
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../sim/png.h"
#include "ref/ref_ids.h"

#define HEAT_RED_AT 63

static const char usage_text[] =
    "usage: fixel-diff TEST.png REF.png [options]\n"
    "Compare a test image with a reference image (PNG or PPM): PSNR, mean and\n"
    "maximum absolute channel error in 8-bit LSB, the share of pixels whose\n"
    "largest channel error is within 1 and 2 LSB, and with ID files the share\n"
    "of pixels whose coverage differs, errors split by coverage.\n"
    "  --heatmap OUT        per-pixel max channel error as a colour image:\n"
    "                       0 black, 1 dark blue, 2 green, 3..63+ yellow to red,\n"
    "                       coverage-differing pixels magenta\n"
    "  --ids-test A.ids     triangle IDs of the test image (FXID format)\n"
    "  --ids-ref B.ids      triangle IDs of the reference image (both or neither)\n"
    "  --shadow-test A.pgm  shadow mask of the test image (fixel-sim --shadow-mask)\n"
    "  --shadow-ref B.pgm   shadow mask of the reference (fixel-ref --shadow-mask):\n"
    "                       prints the share of receiver pixels (tested in both)\n"
    "                       that both call lit or both call shadowed\n"
    "  --csv                print one comma-separated line instead of the report\n"
    "  --csv-header         print the CSV header line first (implies --csv);\n"
    "                       alone, print only the header\n"
    "  --help               this text\n"
    "Exit status: 0 when the comparison ran, 1 on bad input or different sizes.\n";

static const char csv_header[] =
    "test,ref,width,height,psnr_db,mean_lsb,max_lsb,within1_pct,within2_pct,"
    "coverage_diff_pct,same_pixels,same_psnr_db,same_mean_lsb,same_max_lsb,"
    "same_within1_pct,same_within2_pct,diff_pixels,diff_psnr_db,diff_mean_lsb,"
    "diff_max_lsb,diff_within1_pct,diff_within2_pct";

typedef struct stats {
    size_t pixels;
    double sq;                  /* sum of squared channel errors */
    unsigned long long abs_sum; /* sum of absolute channel errors */
    int max;
    size_t within1, within2;
} stats_t;

static void stats_add(stats_t *s, const int e[3])
{
    int m = e[0] > e[1] ? e[0] : e[1];
    if (e[2] > m)
        m = e[2];
    s->pixels++;
    for (int k = 0; k < 3; k++) {
        s->sq += (double)(e[k] * e[k]);
        s->abs_sum += (unsigned long long)e[k];
    }
    if (m > s->max)
        s->max = m;
    s->within1 += m <= 1;
    s->within2 += m <= 2;
}

static double pct_trunc(size_t part, size_t whole, double scale)
{
    double p;
    if (whole == 0)
        return 0.0;
    if (part == whole)
        return 100.0;
    p = 100.0 * (double)part / (double)whole;
    return floor(p * scale) / scale;
}

static void fmt_psnr(const stats_t *s, char *buf, size_t n)
{
    if (s->sq == 0.0)
        snprintf(buf, n, "inf");
    else
        snprintf(buf, n, "%.2f",
                 10.0 * log10(255.0 * 255.0 * 3.0 * (double)s->pixels / s->sq));
}

static double mean_lsb(const stats_t *s)
{
    return s->pixels ? (double)s->abs_sum / (3.0 * (double)s->pixels) : 0.0;
}

static void print_set(const char *label, const stats_t *s)
{
    char psnr[32];
    if (s->pixels == 0) {
        printf("%s (0 pixels): -\n", label);
        return;
    }
    fmt_psnr(s, psnr, sizeof psnr);
    printf("%s (%zu pixels): psnr %s%s, mean %.4f LSB, max %d LSB, within 1 LSB %.2f%%, "
           "within 2 LSB %.2f%%\n",
           label, s->pixels, psnr, s->sq == 0.0 ? "" : " dB", mean_lsb(s), s->max,
           pct_trunc(s->within1, s->pixels, 100.0), pct_trunc(s->within2, s->pixels, 100.0));
}

static void csv_field(const char *s)
{
    if (strpbrk(s, ",\"\n\r")) {
        putchar('"');
        for (; *s; s++) {
            if (*s == '"')
                putchar('"');
            putchar(*s);
        }
        putchar('"');
    } else {
        fputs(s, stdout);
    }
}

static void csv_set(const stats_t *s, int with_count)
{
    char psnr[32];
    if (with_count)
        printf(",%zu", s->pixels);
    if (s->pixels == 0) {
        printf(",,,,,");
        return;
    }
    fmt_psnr(s, psnr, sizeof psnr);
    printf(",%s,%.6f,%d,%.6f,%.6f", psnr, mean_lsb(s), s->max,
           pct_trunc(s->within1, s->pixels, 1e6), pct_trunc(s->within2, s->pixels, 1e6));
}

static void heat_colour(int e, int cov_diff, uint8_t out[3])
{
    if (cov_diff) {
        out[0] = 255;
        out[1] = 0;
        out[2] = 255;
    } else if (e == 0) {
        out[0] = out[1] = out[2] = 0;
    } else if (e == 1) {
        out[0] = 0;
        out[1] = 0;
        out[2] = 160;
    } else if (e == 2) {
        out[0] = 0;
        out[1] = 160;
        out[2] = 0;
    } else {
        int t = e >= HEAT_RED_AT ? HEAT_RED_AT - 3 : e - 3; /* 0..60 */
        out[0] = 255;
        out[1] = (uint8_t)((255 * (HEAT_RED_AT - 3 - t) + (HEAT_RED_AT - 3) / 2) /
                           (HEAT_RED_AT - 3));
        out[2] = 0;
    }
}

static int bad(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int bad(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "fixel-diff: ");
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return 1;
}

/* Read a shadow mask (PGM P5, maxval 2, as fixel-ref and fixel-sim
 * --shadow-mask write it) of w x h pixels. Returns a malloc'd array or NULL
 * with a message on stderr. */
static uint8_t *read_mask(const char *path, int w, int h)
{
    FILE *f = fopen(path, "rb");
    int mw = 0, mh = 0, maxv = 0, c;
    uint8_t *m = NULL;
    size_t n = (size_t)w * (size_t)h;

    if (!f) {
        fprintf(stderr, "fixel-diff: %s: %s\n", path, strerror(errno));
        return NULL;
    }
    if (fscanf(f, "P5 %d %d %d", &mw, &mh, &maxv) != 3 || maxv != 2 || (c = fgetc(f)) == EOF ||
        !isspace(c)) {
        fprintf(stderr, "fixel-diff: %s: not a shadow mask (PGM P5, maxval 2)\n", path);
        fclose(f);
        return NULL;
    }
    if (mw != w || mh != h) {
        fprintf(stderr, "fixel-diff: %s is %dx%d, the images are %dx%d\n", path, mw, mh, w, h);
        fclose(f);
        return NULL;
    }
    m = malloc(n);
    if (!m || fread(m, 1, n, f) != n) {
        fprintf(stderr, "fixel-diff: %s: %s\n", path, m ? "truncated" : "out of memory");
        free(m);
        m = NULL;
    }
    for (size_t i = 0; m && i < n; i++)
        if (m[i] > 2) {
            fprintf(stderr, "fixel-diff: %s: value %d above maxval 2\n", path, m[i]);
            free(m);
            m = NULL;
        }
    fclose(f);
    return m;
}

int main(int argc, char **argv)
{
    const char *test = NULL, *ref = NULL, *heat = NULL, *ids_test = NULL, *ids_ref = NULL;
    const char *sh_test = NULL, *sh_ref = NULL;
    uint8_t *ma = NULL, *mb = NULL;
    int csv = 0, header = 0, rc = 1;
    uint8_t *a = NULL, *b = NULL, *hm = NULL;
    uint32_t *ia = NULL, *ib = NULL;
    int wa = 0, ha = 0, wb = 0, hb = 0;
    img_error_t ierr;
    stats_t all, same, diff;
    size_t npix, ncov = 0;

    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        const char **dst = NULL;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            fputs(usage_text, stdout);
            return 0;
        } else if (!strcmp(o, "--csv")) {
            csv = 1;
            continue;
        } else if (!strcmp(o, "--csv-header")) {
            csv = header = 1;
            continue;
        } else if (!strcmp(o, "--heatmap")) {
            dst = &heat;
        } else if (!strcmp(o, "--ids-test")) {
            dst = &ids_test;
        } else if (!strcmp(o, "--ids-ref")) {
            dst = &ids_ref;
        } else if (!strcmp(o, "--shadow-test")) {
            dst = &sh_test;
        } else if (!strcmp(o, "--shadow-ref")) {
            dst = &sh_ref;
        } else if (o[0] == '-' && o[1] != '\0') {
            return bad("unknown option '%s' (fixel-diff --help for usage)", o);
        } else {
            if (!test)
                test = o;
            else if (!ref)
                ref = o;
            else
                return bad("too many images ('%s')", o);
            continue;
        }
        if (i + 1 >= argc || argv[i + 1][0] == '\0')
            return bad("%s needs a file name", o);
        if (*dst)
            return bad("%s given twice", o);
        *dst = argv[++i];
    }
    if (header && !test && !ref && !heat && !ids_test && !ids_ref) {
        puts(csv_header);
        return 0;
    }
    if (!test || !ref)
        return bad("%s", "need TEST and REF images (fixel-diff --help for usage)");
    if (!ids_test != !ids_ref)
        return bad("%s", "--ids-test and --ids-ref go together");
    if (!sh_test != !sh_ref)
        return bad("%s", "--shadow-test and --shadow-ref go together");

    if (img_read(test, &a, &wa, &ha, &ierr)) {
        fprintf(stderr, "fixel-diff: %s: %s\n", test, ierr.message);
        goto out;
    }
    if (img_read(ref, &b, &wb, &hb, &ierr)) {
        fprintf(stderr, "fixel-diff: %s: %s\n", ref, ierr.message);
        goto out;
    }
    if (wa != wb || ha != hb) {
        fprintf(stderr, "fixel-diff: sizes differ: %s is %dx%d, %s is %dx%d\n", test, wa, ha, ref,
                wb, hb);
        goto out;
    }
    if (wa < 1 || ha < 1) {
        fprintf(stderr, "fixel-diff: %s: empty image\n", test);
        goto out;
    }
    npix = (size_t)wa * (size_t)ha;
    if (ids_test) {
        char msg[512];
        uint32_t w, h;
        const char *names[2] = {ids_test, ids_ref};
        uint32_t **maps[2] = {&ia, &ib};
        for (int k = 0; k < 2; k++) {
            if (ref_map_read(names[k], REF_MAP_MAGIC_IDS, &w, &h, maps[k], msg, sizeof msg)) {
                fprintf(stderr, "fixel-diff: %s\n", msg);
                goto out;
            }
            if ((long)w != (long)wa || (long)h != (long)ha) {
                fprintf(stderr, "fixel-diff: %s is %lux%lu, the images are %dx%d\n", names[k],
                        (unsigned long)w, (unsigned long)h, wa, ha);
                goto out;
            }
        }
    }
    if (sh_test && (!(ma = read_mask(sh_test, wa, ha)) || !(mb = read_mask(sh_ref, wa, ha))))
        goto out;
    if (heat) {
        hm = malloc(npix * 3);
        if (!hm) {
            fprintf(stderr, "fixel-diff: out of memory\n");
            goto out;
        }
    }

    memset(&all, 0, sizeof all);
    memset(&same, 0, sizeof same);
    memset(&diff, 0, sizeof diff);
    for (size_t p = 0; p < npix; p++) {
        int e[3], m, cd = ia && ia[p] != ib[p];
        for (int k = 0; k < 3; k++) {
            int d = (int)a[3 * p + (size_t)k] - (int)b[3 * p + (size_t)k];
            e[k] = d < 0 ? -d : d;
        }
        m = e[0] > e[1] ? e[0] : e[1];
        if (e[2] > m)
            m = e[2];
        stats_add(&all, e);
        if (ia) {
            stats_add(cd ? &diff : &same, e);
            ncov += (size_t)cd;
        }
        if (hm)
            heat_colour(m, cd, &hm[3 * p]);
    }
    if (hm && img_write(heat, hm, wa, ha, &ierr)) {
        fprintf(stderr, "fixel-diff: %s: %s\n", heat, ierr.message);
        goto out;
    }

    if (csv) {
        if (header)
            puts(csv_header);
        csv_field(test);
        putchar(',');
        csv_field(ref);
        printf(",%d,%d", wa, ha);
        csv_set(&all, 0);
        if (ia) {
            printf(",%.6f", pct_trunc(ncov, npix, 1e6));
            csv_set(&same, 1);
            csv_set(&diff, 1);
        } else {
            printf(",,,,,,,,,,,,,");
        }
        putchar('\n');
    } else {
        char psnr[32];
        fmt_psnr(&all, psnr, sizeof psnr);
        printf("test: %s\nref: %s\nsize: %dx%d (%zu pixels)\n", test, ref, wa, ha, npix);
        printf("psnr: %s%s\n", psnr, all.sq == 0.0 ? "" : " dB");
        printf("mean abs error: %.4f LSB\n", mean_lsb(&all));
        printf("max abs error: %d LSB\n", all.max);
        printf("within 1 LSB: %.2f%% of pixels\n", pct_trunc(all.within1, npix, 100.0));
        printf("within 2 LSB: %.2f%% of pixels\n", pct_trunc(all.within2, npix, 100.0));
        if (ia) {
            printf("coverage differs: %.2f%% of pixels (%zu)\n", pct_trunc(ncov, npix, 100.0),
                   ncov);
            print_set("same coverage", &same);
            print_set("coverage differs", &diff);
        } else {
            printf("coverage: not measured\n");
        }
        if (ma) {
            /* receivers: pixels both renderers tested against a shadow light */
            size_t rec = 0, agree = 0, sa = 0, sb = 0;
            for (size_t p = 0; p < npix; p++) {
                if (!ma[p] || !mb[p])
                    continue;
                rec++;
                agree += ma[p] == mb[p];
                sa += ma[p] == 2;
                sb += mb[p] == 2;
            }
            printf("shadow agreement: %.2f%% of %zu receiver pixels (shadowed: test %zu, ref %zu)\n",
                   pct_trunc(agree, rec ? rec : 1, 100.0), rec, sa, sb);
        }
    }
    if (fflush(stdout) != 0) {
        fprintf(stderr, "fixel-diff: cannot write the report\n");
        goto out;
    }
    rc = 0;
out:
    free(a);
    free(b);
    free(hm);
    free(ia);
    free(ib);
    free(ma);
    free(mb);
    return rc;
}
