/*
 * fixel triangle bins: each recorded triangle waits in the list of the first
 * band it touches; before a band is drawn its arrivals are merged into the
 * active list and triangles that ended above the band leave it. Lists are
 * kept in recording (scene) order, so draw order, and with it the winner of
 * equal depths, is the same for every band height.
 */
#ifndef FIXEL_BIN_H
#define FIXEL_BIN_H

#include "fixel/geometry.h"

typedef struct fx_bins {
    uint32_t *heads;        /* per band: 1 + first triangle, 0 = empty */
    int nbands;
    int band_lines;
    uint32_t active;        /* 1 + first active triangle, 0 = none */
} fx_bins_t;

static inline int fx_bins_count(int height, int band_lines)
{
    return (height + band_lines - 1) / band_lines;
}

size_t fx_bins_work_size(int height, int band_lines);

/* Sort the frame's triangles into bands; heads has fx_bins_count entries. */
void fx_bins_build(fx_bins_t *bins, fx_frame_t *frame, uint32_t *heads, int height, int band_lines);

/* Make the active list that of band b (bands are visited in order 0, 1, ...). */
void fx_bins_enter(fx_bins_t *bins, fx_frame_t *frame, int b);

#endif /* FIXEL_BIN_H */
