/*
 * Per-pixel 32-bit maps written by fixel-ref (--ids, --coverage) and read by
 * fixel-diff (--ids-test, --ids-ref). Header only, so that fixel-diff, which
 * is built from tools/diff.c alone, reads the same definition.
 *
 * FILE FORMAT (every integer little-endian, whatever the host):
 *   offset  size  field
 *   0       4     magic: "FXID" = triangle IDs, "FXCN" = coverage counts
 *   4       4     width in pixels, uint32, 1..65535
 *   8       4     height in pixels, uint32, 1..65535
 *   12      4*W*H values, uint32, rows top to bottom, each left to right
 *                 (the order of the image's pixels); nothing follows.
 *
 * FXID value of a pixel: 0 = background (no triangle covers its centre),
 * else 1 + the global index of the triangle whose fragment is visible
 * there. Triangles are numbered across objects in scene order, within an
 * object in its mesh's order after fan triangulation of OBJ faces (a face
 * of n vertices gives n - 2 triangles, first (v1,v2,v3), then (v1,v3,v4),
 * ...). Every triangle gets a number, culled, clipped, off-screen or
 * degenerate; the pieces of a triangle split by near/far clipping share it.
 * FXCN value: how many triangle fragments passed the coverage test at the
 * pixel, before the depth test (back faces dropped by `cull back` are not
 * counted): 1 everywhere inside a watertight single-layer surface.
 */
#ifndef FIXEL_REF_IDS_H
#define FIXEL_REF_IDS_H

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define REF_MAP_MAGIC_IDS "FXID"
#define REF_MAP_MAGIC_COVERAGE "FXCN"
#define REF_MAP_HEADER 12u
#define REF_MAP_MAX_SIDE 65535u

static inline uint32_t ref_map_get_le32(const uint8_t *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static inline void ref_map_put_le32(uint8_t *b, uint32_t v)
{
    b[0] = (uint8_t)(v & 0xffu);
    b[1] = (uint8_t)((v >> 8) & 0xffu);
    b[2] = (uint8_t)((v >> 16) & 0xffu);
    b[3] = (uint8_t)(v >> 24);
}

/* Encode a map into a malloc'd buffer of REF_MAP_HEADER + 4*w*h bytes.
 * Returns NULL when out of memory or the size is out of range. */
static inline uint8_t *ref_map_encode(const char magic[4], uint32_t w, uint32_t h,
                                      const uint32_t *values, size_t *len)
{
    size_t n, bytes;
    uint8_t *buf;
    if (w < 1 || h < 1 || w > REF_MAP_MAX_SIDE || h > REF_MAP_MAX_SIDE)
        return NULL;
    n = (size_t)w * (size_t)h;
    bytes = REF_MAP_HEADER + 4 * n;
    buf = malloc(bytes);
    if (!buf)
        return NULL;
    memcpy(buf, magic, 4);
    ref_map_put_le32(buf + 4, w);
    ref_map_put_le32(buf + 8, h);
    for (size_t i = 0; i < n; i++)
        ref_map_put_le32(buf + REF_MAP_HEADER + 4 * i, values[i]);
    *len = bytes;
    return buf;
}

/* Read a map file. magic is the expected magic. On success *values is
 * malloc'd (free with free()). Returns 0, or -1 with a message in msg. */
static inline int ref_map_read(const char *path, const char magic[4], uint32_t *w, uint32_t *h,
                               uint32_t **values, char *msg, size_t msglen)
{
    FILE *f = fopen(path, "rb");
    uint8_t head[REF_MAP_HEADER];
    uint8_t *buf = NULL;
    size_t n;
    int extra;

    *values = NULL;
    if (!f) {
        snprintf(msg, msglen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    if (fread(head, 1, sizeof head, f) != sizeof head || memcmp(head, magic, 4) != 0) {
        snprintf(msg, msglen, "%s: not a %.4s file", path, magic);
        goto fail;
    }
    *w = ref_map_get_le32(head + 4);
    *h = ref_map_get_le32(head + 8);
    if (*w < 1 || *h < 1 || *w > REF_MAP_MAX_SIDE || *h > REF_MAP_MAX_SIDE) {
        snprintf(msg, msglen, "%s: bad size %lux%lu", path, (unsigned long)*w,
                 (unsigned long)*h);
        goto fail;
    }
    n = (size_t)*w * (size_t)*h;
    /* check the length before allocating what a forged header asks for */
    if (fseek(f, 0, SEEK_END) != 0 || ftell(f) != (long)(REF_MAP_HEADER + 4 * n) ||
        fseek(f, (long)REF_MAP_HEADER, SEEK_SET) != 0) {
        snprintf(msg, msglen, "%s: length does not match %lux%lu", path, (unsigned long)*w,
                 (unsigned long)*h);
        goto fail;
    }
    buf = malloc(4 * n);
    *values = malloc(n * sizeof **values);
    if (!buf || !*values) {
        snprintf(msg, msglen, "%s: out of memory", path);
        goto fail;
    }
    if (fread(buf, 1, 4 * n, f) != 4 * n) {
        snprintf(msg, msglen, "%s: truncated", path);
        goto fail;
    }
    extra = fgetc(f);
    if (extra != EOF) {
        snprintf(msg, msglen, "%s: trailing bytes after the data", path);
        goto fail;
    }
    for (size_t i = 0; i < n; i++)
        (*values)[i] = ref_map_get_le32(buf + 4 * i);
    free(buf);
    fclose(f);
    return 0;
fail:
    free(buf);
    free(*values);
    *values = NULL;
    fclose(f);
    return -1;
}

#endif /* FIXEL_REF_IDS_H */
