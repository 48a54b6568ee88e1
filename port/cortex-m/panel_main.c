/*
 * fixel panel firmware: render the scene compiled into flash
 * (fixel-scene2c) onto an SPI panel through the board interface
 * (board.h) and the panel driver (port/panel), band by band. With
 * FX_FW_DMA the line buffer is doubled: band n + 1 is drawn while the DMA
 * sends band n.
 *
 * Prints, on stdout (semihosting under QEMU):
 *   fixel: panel st7789 rotation 0, scene 240x240, band 16 lines, DMA on
 *   fixel: frame instructions 1234560 (render and transfer)
 *   fixel: ram line buffers 15360 + depth band 7680 + workspace 41256 bytes
 * Exit status 0, or 1 when the board, the panel or the render fails.
 *
 * Options (-DNAME=VALUE): FX_FW_PANEL (a description of port/panel,
 * default fx_panel_st7789), FX_FW_ROTATION (0..3), FX_FW_BAND_LINES,
 * FX_FW_DMA (0 or 1), FX_FW_WORK_BYTES; the scene header comes in with
 * -include SCENE.h as for main.c.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>

#include "../panel/panels.h"
#include "board.h"
#include "fixel/render.h"
#include "fw_port.h"
#include "fw_text.h"

#ifndef FIXEL_SCENE_WIDTH
#error "build with -include SCENE.h, the header that fixel-scene2c --header writes"
#endif
#ifndef FX_FW_PANEL
#define FX_FW_PANEL fx_panel_st7789
#endif
#ifndef FX_FW_ROTATION
#define FX_FW_ROTATION 0
#endif
#ifndef FX_FW_BAND_LINES
#define FX_FW_BAND_LINES 16
#endif
#ifndef FX_FW_DMA
#define FX_FW_DMA 1
#endif
#ifndef FX_FW_WORK_BYTES
#define FX_FW_WORK_BYTES FIXEL_SCENE_WORK_BYTES_FOR(-1) /* each object's own shading */
#endif
#if FX_FW_ROTATION < 0 || FX_FW_ROTATION > 3
#error "FX_FW_ROTATION must be 0..3"
#endif
#if FX_FW_DMA != 0 && FX_FW_DMA != 1
#error "FX_FW_DMA must be 0 or 1"
#endif
#if FX_FW_BAND_LINES < 1 || FX_FW_BAND_LINES > 2048
#error "FX_FW_BAND_LINES must be 1..2048"
#endif

#define FW_BAND (FX_FW_BAND_LINES < FIXEL_SCENE_HEIGHT ? FX_FW_BAND_LINES : FIXEL_SCENE_HEIGHT)
#define FW_LINE_BYTES ((size_t)FW_BAND * FIXEL_SCENE_WIDTH * 2u)   /* RGB565 */

static uint8_t fw_line_buf[1 + FX_FW_DMA][FW_LINE_BYTES];
static fx_depth_t fw_depth_buf[(size_t)FW_BAND * FIXEL_SCENE_WIDTH];
static uint64_t fw_work[(FX_FW_WORK_BYTES + 7u) / 8u];

static int fail(const char *what, int rc)
{
    fw_text_t t = {.n = 0};
    text_str(&t, "fixel: ");
    text_str(&t, what);
    text_str(&t, " failed (");
    text_int(&t, rc);
    text_str(&t, ")");
    text_line(&t, stderr);
    return 1;
}

int main(void)
{
    const fx_scene_t *scene = &fixel_scene;
    fx_panel_t panel;
    fx_target_t target;
    fx_render_opts_t opts;
    fw_text_t t = {.n = 0};
    int rc;

    fx_render_opts_default(&opts);
    if (fx_render_work_size_opts(scene, &opts, FW_BAND) > sizeof fw_work)
        return fail("workspace too small: build with a larger -DFX_FW_WORK_BYTES", 0);
    rc = fx_board_init();
    if (rc < 0)
        return fail("board init", rc);
    rc = fx_panel_open(&panel, &FX_FW_PANEL, FX_FW_ROTATION, FX_FW_DMA ? &fx_board_io_dma : &fx_board_io,
                       NULL);
    if (rc == 0)
        rc = fx_panel_fill(&panel, 0x0000);
    if (rc == 0)
        rc = fx_panel_set_frame(&panel, 0, 0, FIXEL_SCENE_WIDTH, FIXEL_SCENE_HEIGHT, FX_FW_DMA);
    if (rc < 0)
        return fail("panel", rc);

    fx_panel_target(&panel, &target, fw_line_buf[0], FX_FW_DMA ? fw_line_buf[FX_FW_DMA] : NULL,
                    fw_depth_buf, FW_BAND);
    fw_counter_start();
    uint64_t t0 = fw_counter_read();
    rc = fx_render(scene, &opts, fw_work, sizeof fw_work, &target);
    uint64_t t1 = fw_counter_read();
    if (rc < 0)
        return fail("render", rc);
    rc = fx_board_frame_done(0);
    if (rc < 0)
        return fail("frame output", rc);

    text_str(&t, "fixel: panel ");
    text_str(&t, FX_FW_PANEL.name);
    text_str(&t, " rotation ");
    text_u64(&t, FX_FW_ROTATION);
    text_str(&t, ", scene ");
    text_u64(&t, FIXEL_SCENE_WIDTH);
    text_str(&t, "x");
    text_u64(&t, FIXEL_SCENE_HEIGHT);
    text_str(&t, ", band ");
    text_u64(&t, FW_BAND);
    text_str(&t, FX_FW_DMA ? " lines, DMA on" : " lines, DMA off");
    text_line(&t, stdout);
    if (fw_counter_present()) {
        text_str(&t, "fixel: frame instructions ");
        text_u64(&t, t1 - t0);
        text_str(&t, " (render and transfer)");
        text_line(&t, stdout);
    }
    text_str(&t, "fixel: ram line buffers ");
    text_u64(&t, sizeof fw_line_buf);
    text_str(&t, " + depth band ");
    text_u64(&t, sizeof fw_depth_buf);
    text_str(&t, " + workspace ");
    text_u64(&t, sizeof fw_work);
    text_str(&t, " bytes");
    text_line(&t, stdout);
    return 0;
}
