/*
 * Render a scene through a panel driver (port/panel) into the simulated
 * panel (sim/panel.h): what `fixel-sim --panel` does, and what the tests
 * compare with the direct render.
 */
#ifndef FIXEL_SIM_PANELSIM_H
#define FIXEL_SIM_PANELSIM_H

#include <stddef.h>
#include <stdint.h>

#include "fixel/render.h"
#include "panel.h"

typedef struct sim_panel_run {
    /* in */
    const fx_panel_desc_t *desc;
    int rotation;               /* 0..3 */
    int band_lines;             /* 1..scene height */
    int async;                  /* 1: two line buffers, asynchronous writes */
    const fx_render_opts_t *opts;
    /* out */
    uint8_t *rgb;               /* glass image, glass.width x glass.height RGB888 (malloc'd) */
    int width, height;          /* of rgb */
    sim_panel_stats_t init;     /* bus traffic of reset and init (and the clear) */
    sim_panel_stats_t frame;    /* bus traffic of the frame alone */
    uint64_t windows;           /* bands sent (one window and one RAMWR each) */
    uint64_t async_writes;      /* asynchronous pixel writes started */
} sim_panel_run_t;

/* Returns 0, or -1 with a message in err (nothing allocated then). */
int sim_panel_render(const fx_scene_t *scene, sim_panel_run_t *run, char *err, size_t errlen);

/* Turn a direct render (w x h RGB888) as the panel shows it at rotation r,
 * at the top-left of the rotated panel, on a glass of gw x gh (black
 * elsewhere). -1 when it does not fit. */
int sim_panel_expect(const uint8_t *rgb, int w, int h, int rotation, uint8_t *glass, int gw, int gh);

#endif
