/*
 * fixel triangle bins (see fixel/bin.h).
 */
#include "fixel/bin.h"

size_t fx_bins_work_size(int height, int band_lines)
{
    return (size_t)fx_bins_count(height, band_lines) * sizeof(uint32_t);
}

void fx_bins_build(fx_bins_t *bins, fx_frame_t *f, uint32_t *heads, int height, int band_lines)
{
    bins->heads = heads;
    bins->band_lines = band_lines;
    bins->nbands = fx_bins_count(height, band_lines);
    bins->active = 0;
    for (int b = 0; b < bins->nbands; b++)
        heads[b] = 0;
    /* a shift for a power-of-two band (no divide instruction on ARMv6-M) */
    const int sh = (band_lines & (band_lines - 1)) == 0 ? 31 - fx_clz32((uint32_t)band_lines) : -1;
    /* Push from the last triangle down: each list ends up in ascending order. */
    for (uint32_t t = f->ntris; t-- > 0;) {
        /* row_min >= 0: an unsigned division (fx_bins_count) */
        int b = sh >= 0 ? f->tris[t].row_min >> sh
                        : (int)((unsigned)f->tris[t].row_min / (unsigned)band_lines);
        f->tris[t].next = heads[b];
        heads[b] = t + 1;
    }
}

void fx_bins_enter(fx_bins_t *bins, fx_frame_t *f, int b)
{
    int y0 = b * bins->band_lines;
    uint32_t x = bins->active, y = bins->heads[b];
    uint32_t head = 0, *tail = &head;

    bins->heads[b] = 0;
    /* Merge two ascending lists, dropping triangles that end above y0. */
    while (x || y) {
        uint32_t t;
        if (x && (!y || x < y)) {
            t = x;
            x = f->tris[x - 1].next;
        } else {
            t = y;
            y = f->tris[y - 1].next;
        }
        if (f->tris[t - 1].row_max < y0)
            continue;
        *tail = t;
        tail = &f->tris[t - 1].next;
    }
    *tail = 0;
    bins->active = head;
}

int fx_bins_depth_needed(const fx_bins_t *bins, const fx_frame_t *f)
{
#if !FX_ENABLE_DEPTH_SKIP
    (void)bins;
    (void)f;
    return 1;
#else
    uint32_t i = bins->active;
    const fx_tri_t *t0;
    const fx_object_t *obj;

    if (!i)
        return 0;
    t0 = &f->tris[i - 1];
    if (!t0->next)
        return (t0->flags & FX_TRI_CLIP) != 0;
    obj = &f->scene->objects[t0->object];
    if (!obj->cull_back || !f->scene->meshes[obj->mesh].convex)
        return 1;
    for (; i; i = f->tris[i - 1].next)
        if (f->tris[i - 1].object != t0->object || (f->tris[i - 1].flags & FX_TRI_CLIP))
            return 1;
    return 0;
#endif
}
