/*
 * fixel frame state: per-band hashes of what decides each band (see
 * fixel/framestate.h).
 */
#include <errno.h>
#include <string.h>

#include "fixel/framestate.h"
#include "fixel/planeshadow.h"
#include "fixel/shadow.h"

size_t fx_framestate_size(int height, int band_lines)
{
    if (height < 1 || height > FX_SCENE_MAX_SIZE || band_lines < 1 || band_lines > height)
        return 0;
    return sizeof(fx_framestate_t) + (size_t)fx_bins_count(height, band_lines) * sizeof(fx_hash_t);
}

int fx_framestate_init(fx_framestate_t *st, size_t size, int height, int band_lines)
{
    size_t need = fx_framestate_size(height, band_lines);

    if (!st || need == 0)
        return -EINVAL;
    if (size < need)
        return -ENOMEM;
    memset(st, 0, need);
    st->height = height;
    st->band_lines = band_lines;
    st->nbands = fx_bins_count(height, band_lines);
    return 0;
}

void fx_framestate_reset(fx_framestate_t *st)
{
    if (st)
        st->valid = 0;
}

/* Lane a: FNV-1a over words; lane b: a multiply-rotate mix (32-bit
 * multiplies only, cheap on Cortex-M0). */
static inline void mix(fx_hash_t *h, uint32_t w)
{
    h->a = (h->a ^ w) * 0x01000193u;
    h->b += w * 0x9E3779B1u;
    h->b = ((h->b << 13) | (h->b >> 19)) * 5u + 0xE6546B64u;
}

void fx_hash_init(fx_hash_t *h)
{
    h->a = 0x811C9DC5u;
    h->b = 0x2545F491u;
}

void fx_hash_words(fx_hash_t *h, const int32_t *w, size_t n)
{
    for (size_t i = 0; i < n; i++)
        mix(h, (uint32_t)w[i]);
}

void fx_hash_bytes(fx_hash_t *h, const void *p, size_t n)
{
    const uint8_t *b = p;
    size_t i = 0;
    for (; i + 4 <= n; i += 4)
        mix(h, (uint32_t)b[i] | (uint32_t)b[i + 1] << 8 | (uint32_t)b[i + 2] << 16 |
                   (uint32_t)b[i + 3] << 24);
    for (; i < n; i++)
        mix(h, b[i]);
    mix(h, (uint32_t)n);
}

#if FX_ENABLE_SHADOWS
static FX_OUTLINE void hash_i64(fx_hash_t *h, int64_t v)
{
    mix(h, (uint32_t)((uint64_t)v & 0xFFFFFFFFu));
    mix(h, (uint32_t)((uint64_t)v >> 32));
}

/* A shadow map field by field (its padding bytes are not data) and its texels. */
static void hash_map(fx_hash_t *h, const fx_shadow_map_t *m)
{
    int32_t w[] = {m->size, m->ortho, m->clipped, m->bias_per_t2, m->light, m->slope_q8, m->normal_q8,
                   m->eye.x, m->eye.y, m->eye.z, m->zn, m->zf, m->g[0], m->g[1],
                   (int32_t)m->k[0].m, (int32_t)m->k[0].s, (int32_t)m->k[1].m, (int32_t)m->k[1].s,
                   (int32_t)m->kz.m, (int32_t)m->kz.s};
    fx_hash_words(h, w, sizeof w / sizeof w[0]);
    fx_hash_words(h, &m->rot[0][0], 9);
    hash_i64(h, m->bias_q16);
    for (int k = 0; k < 2; k++) {
        hash_i64(h, m->a0[k]);
        hash_i64(h, m->a1[k]);
    }
    if (m->size > 0)
        fx_hash_bytes(h, m->texels, fx_shadow_texel_bytes(m->size));
}
#endif

fx_hash_t fx_framestate_frame_hash(const fx_frame_t *f, int format, int shadow_pcf)
{
    const fx_plan_t *plan = f->plan;
    const fx_scene_t *s = f->scene;
    fx_hash_t h;
    int32_t head[10] = {plan->width, plan->height, format, plan->shading_override,
                        plan->bg_rgb[0], plan->bg_rgb[1], plan->bg_rgb[2],
                        plan->near_z, plan->far_z, plan->nshadow};

    fx_hash_init(&h);
    fx_hash_words(&h, head, 10);
    /* lights and eye as prepared for shading (phong shades per pixel) */
    fx_hash_bytes(&h, &plan->shade, sizeof plan->shade);
    fx_hash_bytes(&h, f->mats, (size_t)s->nmaterials * sizeof *f->mats);
#if FX_ENABLE_SHADOWS
    if (plan->nshadow && f->maps) {
        /* shadow buffers (ground-plane shadows have a shadow light and no map) */
        mix(&h, (uint32_t)shadow_pcf);
        for (int i = 0; i < plan->nshadow; i++)
            hash_map(&h, &f->maps[i]);
    }
    if (f->pshadow) {
        /* ground-plane shadows: which light, the plane (receivers); the
         * casters' projections are in each band's mask */
        const fx_pshadow_t *ps = f->pshadow;
        int32_t w[6] = {ps->active, ps->light, ps->directional, ps->d, (int32_t)ps->mask_words, ps->width};
        fx_hash_words(&h, w, 6);
        fx_hash_words(&h, ps->n, 3);
    }
#else
    (void)shadow_pcf;
#endif
    return h;
}

fx_hash_t fx_framestate_band_hash(const fx_frame_t *f, const fx_bins_t *bins, fx_hash_t h)
{
#if FX_ENABLE_SHADOWS
    /* the band's ground-plane shadow mask (fx_pshadow_band ran for it) */
    if (f->pshadow && f->pshadow->active)
        fx_hash_words(&h, (const int32_t *)(const void *)f->pshadow->mask, f->pshadow->mask_words);
#endif
    for (uint32_t i = bins->active; i; i = f->tris[i - 1].next) {
        const fx_tri_t *t = &f->tris[i - 1];
        const int na = fx_attr_count((fx_shading_t)t->shading, f->plan->nshadow);
        int32_t w[6] = {t->shading, t->flags, t->flat_rgb[0] | t->flat_rgb[1] << 8 | t->flat_rgb[2] << 16,
                        f->scene->objects[t->object].material, t->row_min, t->row_max};
        fx_hash_words(&h, w, 6);
#if FX_TRACK_IDS
        mix(&h, t->id);
#endif
        for (int k = 0; k < 3; k++) {
            const fx_vert_t *v = &f->verts[t->v[k]];
            /* a clipped triangle is clipped again per band from clip space
             * (its vertices may not be projected) */
            int32_t sv[3] = {v->sx, v->sy, (int32_t)v->q}, cv[3] = {v->cx, v->cy, v->cw};
            fx_hash_words(&h, (t->flags & FX_TRI_CLIP) ? cv : sv, 3);
            fx_hash_words(&h, v->attr, (size_t)na);
        }
    }
    mix(&h, 0x9E3779B9u); /* end of the list */
    return h;
}
