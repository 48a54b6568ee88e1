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

/* Bands of a frame, height >= 0 and band_lines >= 1 (validated scenes): an
 * unsigned division, as the library's other 32-bit ones on Cortex-M0 (its
 * signed library division would add 192 bytes of code). */
static inline int fx_bins_count(int height, int band_lines)
{
    return (int)(((unsigned)height + (unsigned)band_lines - 1u) / (unsigned)band_lines);
}

size_t fx_bins_work_size(int height, int band_lines);

/* Sort the frame's triangles into bands; heads has fx_bins_count entries. */
void fx_bins_build(fx_bins_t *bins, fx_frame_t *frame, uint32_t *heads, int height, int band_lines);

/* Make the active list that of band b (bands are visited in order 0, 1, ...). */
void fx_bins_enter(fx_bins_t *bins, fx_frame_t *frame, int b);

/* Whether the band whose active list this is needs the depth test: 0 when
 * no pixel of it can be covered twice, i.e. it has no triangle (it costs
 * only its fill), or one triangle that is not clipped, or only front faces
 * of one object under `cull back` whose mesh is convex (fx_mesh_convex)
 * and none of them clipped (a clipped triangle is drawn as a fan whose
 * snapped vertices may fold). Then every covered pixel is written once, as
 * the depth test would have let it, and the depth band need not be cleared. */
int fx_bins_depth_needed(const fx_bins_t *bins, const fx_frame_t *frame);

#endif /* FIXEL_BIN_H */
