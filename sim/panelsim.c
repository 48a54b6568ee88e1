/*
 * fixel-sim --panel: the renderer, the panel driver and the simulated
 * panel wired together (see panelsim.h).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "panelsim.h"

int sim_panel_render(const fx_scene_t *scene, sim_panel_run_t *run, char *err, size_t errlen)
{
    const fx_panel_desc_t *d = run->desc;
    sim_glass_t g;
    sim_panel_t model;
    sim_panel_io_t io = {0};
    fx_panel_t panel;
    fx_target_t t;
    int w = scene->width, h = scene->height, r = run->rotation;
    int pw = r & 1 ? d->height : d->width, ph = r & 1 ? d->width : d->height;
    int rc = -1;

    run->rgb = NULL;
    if (w > pw || h > ph) {
        snprintf(err, errlen, "the scene is %dx%d; panel %s at rotation %d shows %dx%d", w, h,
                 d->name, r, pw, ph);
        return -1;
    }
    sim_glass_from_desc(&g, d);
    size_t band_px = (size_t)w * (size_t)run->band_lines;
    uint16_t *mem = malloc(sim_panel_mem_entries(&g) * sizeof *mem);
    uint8_t *lb = malloc(band_px * 4);          /* two RGB565 line buffers */
    fx_depth_t *depth = malloc(band_px * sizeof *depth);
    size_t ws = fx_render_work_size(scene);
    void *work = malloc(ws ? ws : 8);
    uint8_t *rgb = malloc((size_t)g.width * g.height * 3);
    if (!mem || !lb || !depth || !work || !rgb) {
        snprintf(err, errlen, "out of memory");
        goto out;
    }
    sim_panel_init(&model, &g, mem);
    model.timing = 1;
    io.panel = &model;
    rc = fx_panel_open(&panel, d, r, run->async ? &sim_panel_io : &sim_panel_io_sync, &io);
    if (rc == 0)
        rc = fx_panel_fill(&panel, 0x0000);
    if (rc == 0)
        rc = fx_panel_set_frame(&panel, 0, 0, w, h, run->async);
    if (rc < 0) {
        snprintf(err, errlen, "panel %s: %s", d->name, strerror(-rc));
        rc = -1;
        goto out;
    }
    run->init = model.st;
    uint64_t starts = io.dma_starts;
    fx_panel_target(&panel, &t, lb, run->async ? lb + band_px * 2 : NULL, depth, run->band_lines);
    rc = fx_render(scene, run->opts, work, ws, &t);
    if (rc < 0) {
        snprintf(err, errlen, "render failed: %s (%d)", strerror(-rc), rc);
        rc = -1;
        goto out;
    }
    run->frame = model.st;
    run->frame.bytes -= run->init.bytes;
    run->frame.commands -= run->init.commands;
    run->frame.params -= run->init.params;
    run->frame.pixel_bytes -= run->init.pixel_bytes;
    run->frame.pixels -= run->init.pixels;
    run->frame.lost -= run->init.lost;
    run->frame.early -= run->init.early;
    run->windows = (uint64_t)((h + run->band_lines - 1) / run->band_lines);
    run->async_writes = io.dma_starts - starts;
    sim_panel_show(&model, rgb);
    run->rgb = rgb;
    run->width = g.width;
    run->height = g.height;
    rgb = NULL;
    rc = 0;
out:
    free(mem);
    free(lb);
    free(depth);
    free(work);
    free(rgb);
    return rc;
}

int sim_panel_expect(const uint8_t *rgb, int w, int h, int r, uint8_t *glass, int gw, int gh)
{
    int pw = r & 1 ? gh : gw, ph = r & 1 ? gw : gh;
    if (w > pw || h > ph || r < 0 || r > 3)
        return -1;
    memset(glass, 0, (size_t)gw * (size_t)gh * 3);
    for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++) {
            /* rotation r: the picture turned r x 90 degrees clockwise */
            int gx = r == 0 ? x : r == 1 ? gw - 1 - y : r == 2 ? gw - 1 - x : y;
            int gy = r == 0 ? y : r == 1 ? x : r == 2 ? gh - 1 - y : gh - 1 - x;
            memcpy(glass + 3 * ((size_t)gy * gw + gx), rgb + 3 * ((size_t)y * w + x), 3);
        }
    }
    return 0;
}
