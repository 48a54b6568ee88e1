/*
 * fixel firmware: render the scene compiled into flash (fixel-scene2c) once,
 * band by band through a line buffer of FX_FW_BAND_LINES lines, and stream
 * every band to the host as it is flushed: a binary PPM written over
 * semihosting (fopen/fwrite on the host's file system, in QEMU's working
 * directory). On a real board the flush callback sends the band to the
 * panel instead (README.md).
 *
 * Prints, on stdout:
 *   fixel: scene 240x240, 720 triangles, band 16 lines, shading per object
 *   fixel: frame instructions 1234560
 *   fixel: flush instructions 45600 (stream to host, not in the frame count)
 *   fixel: ram line buffer ... + depth band ... + workspace ... + other static ... = ... bytes
 *   fixel: ram heap ... bytes (newlib stdio), stack peak ... of ... bytes
 *   fixel: wrote frame.ppm (240x240, 15 bands)
 * "frame instructions" counts fx_render only (not start-up, not the file
 * header), minus the time spent inside the flush callback, which here is
 * semihosting I/O that a panel driver would replace; each counter reading is
 * exact to 40 instructions (fw_port.h). Exit status 0, or 1 when the render
 * or the output fails.
 *
 * The scene's header (fixel-scene2c --header) comes in with
 * `-include SCENE.h`: it declares `fixel_scene` and its size macros, from
 * which every buffer here is sized statically. Nothing is allocated by this
 * file; newlib's stdio takes its FILE buffers from the heap.
 *
 * The same file builds for the host (port/cortex-m/host.c), where it proves
 * that the compiled-in scene renders exactly like the scene file.
 */
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "fixel/render.h"
#include "fw_port.h"
#include "fw_text.h"

#ifndef FIXEL_SCENE_WIDTH
#error "build with -include SCENE.h, the header that fixel-scene2c --header writes"
#endif

/* ---- options (override with -DNAME=VALUE) ----------------------------- */

/* Lines per band, 1..2048 (clamped to the scene height). RAM: B x width x
 * (3 + sizeof(fx_depth_t)) bytes for the line buffer and the depth band. */
#ifndef FX_FW_BAND_LINES
#define FX_FW_BAND_LINES 16
#endif

/* Shading for every object: -1 = each object's own (default),
 * FX_SHADE_FLAT, FX_SHADE_GOURAUD or FX_SHADE_PHONG (fixel-sim --shading). */
#ifndef FX_FW_SHADING
#define FX_FW_SHADING (-1)
#endif

/* File the frame is written to, on the host (semihosting), relative to the
 * debugger's (QEMU's) working directory. */
#ifndef FX_FW_OUTPUT
#define FX_FW_OUTPUT "frame.ppm"
#endif

/* Shadow options of the benchmark (fixel-sim --shadow-size, --pcf,
 * --no-shadows): FX_FW_SHADOW_SIZE 0 = the scene's `shadows buffer N`, or
 * 8..512 texels per side instead; FX_FW_PCF 1 = the 2 x 2 percentage-closer
 * filter; FX_FW_NO_SHADOWS 1 = render as with `shadows none`. Overriding
 * the scene copies its description (not its meshes) to RAM, ~1 KB. */
#ifndef FX_FW_SHADOW_SIZE
#define FX_FW_SHADOW_SIZE 0
#endif
#ifndef FX_FW_PCF
#define FX_FW_PCF 0
#endif
#ifndef FX_FW_NO_SHADOWS
#define FX_FW_NO_SHADOWS 0
#endif
#if FX_FW_SHADOW_SIZE != 0 && (FX_FW_SHADOW_SIZE < 8 || FX_FW_SHADOW_SIZE > 512)
#error "FX_FW_SHADOW_SIZE must be 0 (the scene's) or 8..512"
#endif
#if (FX_FW_PCF != 0 && FX_FW_PCF != 1) || (FX_FW_NO_SHADOWS != 0 && FX_FW_NO_SHADOWS != 1)
#error "FX_FW_PCF and FX_FW_NO_SHADOWS must be 0 or 1"
#endif

/* Geometry workspace reserved, bytes. The default is what fixel-scene2c
 * measured on its host, an upper bound for 32-bit targets (plus, for
 * FX_FW_SHADOW_SIZE, that size's maps); the exact need is checked (and
 * printed) at run time. */
#ifndef FX_FW_WORK_BYTES
#define FX_FW_WORK_BYTES                                                                  \
    (FIXEL_SCENE_WORK_BYTES_FOR(FX_FW_SHADING) +                                          \
     (size_t)FX_MAX_SHADOW_LIGHTS * 2u * (size_t)FX_FW_SHADOW_SIZE * (size_t)FX_FW_SHADOW_SIZE)
#endif

#if FX_FW_BAND_LINES < 1 || FX_FW_BAND_LINES > 2048
#error "FX_FW_BAND_LINES must be 1..2048"
#endif
/* enum constants are 0 to the preprocessor: check the value in C */
_Static_assert(FX_FW_SHADING >= -1 && FX_FW_SHADING <= FX_SHADE_PHONG,
               "FX_FW_SHADING must be -1, FX_SHADE_FLAT, FX_SHADE_GOURAUD or FX_SHADE_PHONG");

#define FW_BAND (FX_FW_BAND_LINES < FIXEL_SCENE_HEIGHT ? FX_FW_BAND_LINES : FIXEL_SCENE_HEIGHT)
#define FW_BPP 3                                /* RGB888, as the PPM holds it */
#define FW_ROW_BYTES ((size_t)FIXEL_SCENE_WIDTH * FW_BPP)

static uint8_t fw_line_buf[FW_BAND * FW_ROW_BYTES];
static fx_depth_t fw_depth_buf[(size_t)FW_BAND * FIXEL_SCENE_WIDTH];
static uint64_t fw_work[(FX_FW_WORK_BYTES + 7u) / 8u];   /* fx_render wants 8-byte alignment */

/* ---- the panel: a PPM file on the host --------------------------------- */

typedef struct fw_stream {
    FILE *f;
    int next_row;
    int bands;
    uint64_t flush_count;   /* instructions spent in flush_band */
} fw_stream_t;

/* fx_flush_fn: bands must come in order, each row once. */
static int flush_band(void *ctx, int y0, int lines, const uint8_t *pixels)
{
    fw_stream_t *s = ctx;
    uint64_t t0 = fw_counter_read();
    int rc = 0;

    if (y0 != s->next_row || lines < 1 || lines > FW_BAND || y0 + lines > FIXEL_SCENE_HEIGHT) {
        rc = -EINVAL;
    } else {
        size_t n = (size_t)lines * FW_ROW_BYTES;
        if (fwrite(pixels, 1, n, s->f) != n)
            rc = -EIO;
        s->next_row += lines;
        s->bands++;
    }
    s->flush_count += fw_counter_read() - t0;
    return rc;
}

static const char *shading_text(int s)
{
    switch (s) {
    case FX_SHADE_FLAT: return "flat";
    case FX_SHADE_GOURAUD: return "gouraud";
    case FX_SHADE_PHONG: return "phong";
    default: return "per object";
    }
}

static int fail(const char *what, long code)
{
    fw_text_t t = {.n = 0};
    text_str(&t, "fixel: ");
    text_str(&t, what);
    if (code) {
        text_str(&t, " (");
        text_int(&t, code);
        text_str(&t, ")");
    }
    text_line(&t, stderr);
    return 1;
}

int main(void)
{
#if FX_FW_SHADOW_SIZE || FX_FW_NO_SHADOWS
    static fx_scene_t fw_scene;
    fw_scene = fixel_scene;
    if (FX_FW_SHADOW_SIZE)
        fw_scene.shadow_size = FX_FW_SHADOW_SIZE;
    if (FX_FW_NO_SHADOWS)
        fw_scene.shadow_mode = FX_SHADOWS_NONE;
    const fx_scene_t *scene = &fw_scene;
#else
    const fx_scene_t *scene = &fixel_scene;
#endif
    fw_stream_t stream = {.f = NULL, .next_row = 0, .bands = 0, .flush_count = 0};
    fw_text_t t = {.n = 0};
    fx_render_opts_t opts;

    fx_render_opts_default(&opts);
    opts.shading_override = FX_FW_SHADING;
    opts.shadow_pcf = FX_FW_PCF;

    if (scene->width != FIXEL_SCENE_WIDTH || scene->height != FIXEL_SCENE_HEIGHT)
        return fail("scene size differs from its header's: regenerate both", 0);
    size_t need = fx_render_work_size_opts(scene, &opts, FW_BAND);
    if (need == 0)
        return fail("invalid scene", 0);
    if (need > sizeof fw_work) {
        text_str(&t, "fixel: workspace too small: fx_render_work_size_opts is ");
        text_u64(&t, need);
        text_str(&t, ", reserved ");
        text_u64(&t, sizeof fw_work);
        text_str(&t, "; build with -DFX_FW_WORK_BYTES=");
        text_u64(&t, need);
        text_line(&t, stderr);
        return 1;
    }

    stream.f = fopen(FX_FW_OUTPUT, "wb");
    if (!stream.f)
        return fail("cannot open " FX_FW_OUTPUT " on the host", 0);
    text_str(&t, "P6\n");   /* the header sim/png.c's ppm_encode writes */
    text_int(&t, FIXEL_SCENE_WIDTH);
    text_str(&t, " ");
    text_int(&t, FIXEL_SCENE_HEIGHT);
    text_str(&t, "\n255\n");
    int ok = fputs(t.buf, stream.f) >= 0;
    t.n = 0;

    fx_target_t target = {
        .line_buf = fw_line_buf,
        .depth_buf = fw_depth_buf,
        .band_lines = FW_BAND,
        .format = FX_FORMAT_RGB888,
        .flush = flush_band,
        .flush_ctx = &stream,
    };
    int rc = -EIO;
    uint64_t frame = 0;
    if (ok) {
        fw_counter_start();
        uint64_t t0 = fw_counter_read();
        rc = fx_render(scene, &opts, fw_work, sizeof fw_work, &target);
        uint64_t t1 = fw_counter_read();
        frame = t1 - t0 - stream.flush_count;
    }
    if (fclose(stream.f) != 0 && rc == 0)
        rc = -EIO;
    if (rc == 0 && stream.next_row != FIXEL_SCENE_HEIGHT)
        rc = -EINVAL;
    if (rc != 0) {
        remove(FX_FW_OUTPUT);
        return fail(rc == -EIO ? "writing " FX_FW_OUTPUT " failed" : "render failed", rc);
    }

    text_str(&t, "fixel: scene ");
    text_int(&t, FIXEL_SCENE_WIDTH);
    text_str(&t, "x");
    text_int(&t, FIXEL_SCENE_HEIGHT);
    text_str(&t, ", ");
    text_u64(&t, FIXEL_SCENE_TRIS);
    text_str(&t, " triangles, band ");
    text_int(&t, FW_BAND);
    text_str(&t, " lines, shading ");
    text_str(&t, shading_text(FX_FW_SHADING));
    text_line(&t, stdout);
    if (fw_counter_present()) {
        text_str(&t, "fixel: frame instructions ");
        text_u64(&t, frame);
        text_line(&t, stdout);
        text_str(&t, "fixel: flush instructions ");
        text_u64(&t, stream.flush_count);
        text_str(&t, " (stream to host, not in the frame count)");
        text_line(&t, stdout);
    }

    fw_ram_t ram;
    fw_ram_usage(&ram);
    size_t bufs = sizeof fw_line_buf + sizeof fw_depth_buf + sizeof fw_work;
    text_str(&t, "fixel: ram line buffer ");
    text_u64(&t, sizeof fw_line_buf);
    text_str(&t, " + depth band ");
    text_u64(&t, sizeof fw_depth_buf);
    text_str(&t, " + workspace ");
    text_u64(&t, sizeof fw_work);
    text_str(&t, " (needs ");
    text_u64(&t, need);
    text_str(&t, ")");
    if (ram.static_bytes >= bufs) {
        text_str(&t, " + other static ");
        text_u64(&t, ram.static_bytes - bufs);
        text_str(&t, " = ");
        text_u64(&t, ram.static_bytes);
    } else {
        text_str(&t, " = ");
        text_u64(&t, bufs);
    }
    text_str(&t, " bytes");
    text_line(&t, stdout);
    if (ram.stack_size) {
        text_str(&t, "fixel: ram heap ");
        text_u64(&t, ram.heap_bytes);
        text_str(&t, " bytes (newlib stdio), stack peak ");
        text_u64(&t, ram.stack_peak);
        text_str(&t, " of ");
        text_u64(&t, ram.stack_size);
        text_str(&t, " bytes");
        text_line(&t, stdout);
    }
    text_str(&t, "fixel: wrote " FX_FW_OUTPUT " (");
    text_int(&t, FIXEL_SCENE_WIDTH);
    text_str(&t, "x");
    text_int(&t, FIXEL_SCENE_HEIGHT);
    text_str(&t, ", ");
    text_int(&t, stream.bands);
    text_str(&t, stream.bands == 1 ? " band)" : " bands)");
    text_line(&t, stdout);
    return 0;
}
