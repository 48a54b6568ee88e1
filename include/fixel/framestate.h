/*
 * fixel frame state: what an animation keeps from one frame to the next so
 * that the bands that did not change are neither drawn nor flushed.
 *
 * Per band it holds a 64-bit hash of everything that decides the band's
 * pixels: the band's triangles in draw order (their screen vertices, depth,
 * attributes, clip-space vertices when clipped, shading, flat colour,
 * material), its ground-plane shadow mask, and what every band shares (image
 * size, pixel format, background, camera, lights, materials' shading data,
 * the shadow maps' contents and filter, the shadow plane, the shading
 * override). A band whose hash equals the
 * previous frame's is skipped: the panel (or whatever the flush callback
 * feeds) still holds its pixels. A spurious difference only costs a redraw;
 * two different bands alike would need a 64-bit collision (probability
 * 2^-64 per changed band).
 *
 * The caller owns the memory (fx_framestate_size bytes, e.g. static) and
 * passes it in fx_render_opts_t.state. The first frame after
 * fx_framestate_init or fx_framestate_reset draws every band, and so does
 * the frame after a flush failed (the panel's content is then unknown).
 * One state serves one target: same height, band height, width and format
 * (a change of width or format redraws everything).
 */
#ifndef FIXEL_FRAMESTATE_H
#define FIXEL_FRAMESTATE_H

#include <stddef.h>
#include <stdint.h>

#include "fixel/bin.h"

typedef struct fx_hash {
    uint32_t a, b;              /* two independent 32-bit lanes */
} fx_hash_t;

typedef struct fx_framestate {
    int height, band_lines, nbands;
    int width, format;          /* of the last frame drawn */
    int valid;                  /* 0: the next frame draws every band */
    fx_hash_t band[];           /* nbands: hash of each band as last flushed */
} fx_framestate_t;

/* Bytes of state for an image height and band height (0 when either is
 * outside 1..FX_SCENE_MAX_SIZE or band_lines > height). */
size_t fx_framestate_size(int height, int band_lines);

/* Prepare mem (size bytes, suitably aligned for uint32_t) for frames of
 * that height and band height. Returns 0, -EINVAL for bad sizes or a NULL
 * pointer, -ENOMEM when size is below fx_framestate_size. */
int fx_framestate_init(fx_framestate_t *st, size_t size, int height, int band_lines);

/* Forget the previous frame: the next one draws every band. */
void fx_framestate_reset(fx_framestate_t *st);

/* Hashing, for src/render.c and the tests. */
void fx_hash_init(fx_hash_t *h);
void fx_hash_words(fx_hash_t *h, const int32_t *w, size_t n);
void fx_hash_bytes(fx_hash_t *h, const void *p, size_t n);

/* The part every band of the frame shares (see above); maps may be NULL
 * when the plan has no shadow light. */
fx_hash_t fx_framestate_frame_hash(const fx_frame_t *frame, int format, int shadow_pcf);

/* The hash of the band whose active list bins holds, from the frame's
 * (with ground-plane shadows, after fx_pshadow_band for that band). */
fx_hash_t fx_framestate_band_hash(const fx_frame_t *frame, const fx_bins_t *bins, fx_hash_t base);

static inline int fx_hash_equal(fx_hash_t x, fx_hash_t y) { return x.a == y.a && x.b == y.b; }

#endif /* FIXEL_FRAMESTATE_H */
