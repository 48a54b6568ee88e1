/*
 * Helpers of the port tests: the direct render a panel's picture must
 * equal, and small scenes.
 */
#ifndef FIXEL_TESTS_PORTTEST_H
#define FIXEL_TESTS_PORTTEST_H

#include <stdint.h>

#include "../../sim/load.h"
#include "fixel/render.h"

/* Render directly (RGB565, one band of 16) into rgb (w * h * 3), each
 * 5/6-bit value widened as the simulated panel shows it. 0 or negative. */
int pt_direct(const fx_scene_t *scene, uint8_t *rgb);

/* tests/data/NAME loaded into scene; 0 or -1 (a check failed then). */
int pt_load(const char *name, fx_scene_t *scene, sim_scene_mem_t *mem);

/* A w x h scene: two lit quads at angles, background colour, for panels of
 * every size. */
int pt_small_scene(fx_scene_t *scene, int w, int h);

#endif
