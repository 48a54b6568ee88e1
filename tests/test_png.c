/*
 * Tests of sim/png.c: checksums against their published check values,
 * encode/decode round trips over several sizes and contents, decoding of
 * PNGs made by another encoder (Python's zlib), rejection of corrupt,
 * truncated and unsupported input without crashing (the suite also runs
 * under ASan/UBSan), PPM both ways, and img_write leaving no file behind
 * when it fails.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "harness.h"
#include "../sim/png.h"

/* ------------------------------------------------------------------ */
/* Helpers                                                             */

static uint32_t rng_state = 0x12345678u;

static uint32_t rng(void)
{
    /* xorshift32 */
    uint32_t x = rng_state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    rng_state = x;
    return x;
}

static uint8_t *image_new(int w, int h)
{
    return malloc((size_t)w * (size_t)h * 3);
}

static void fill_random(uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        p[i] = (uint8_t)(rng() >> 24);
}

/* Something like a render: flat background, a shaded disc, a checkered floor. */
static void fill_render_like(uint8_t *p, int w, int h)
{
    for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++) {
            uint8_t *o = p + ((size_t)y * (size_t)w + (size_t)x) * 3;
            int dx = x - w / 2, dy = y - h / 2, r = w < h ? w / 3 : h / 3;
            if (dx * dx + dy * dy < r * r) {
                int shade = 255 - (dx * dx + dy * dy) * 200 / (r * r + 1);
                o[0] = (uint8_t)shade;
                o[1] = (uint8_t)(shade / 4);
                o[2] = (uint8_t)(shade / 5);
            } else if (y > h * 2 / 3) {
                int v = 80 + (y - h * 2 / 3) * 100 / (h / 3 + 1);
                if (((x / 8) + (y / 8)) & 1)
                    v = v * 3 / 4;
                o[0] = o[1] = o[2] = (uint8_t)v;
            } else {
                o[0] = 24;
                o[1] = 28;
                o[2] = 24;
            }
        }
    }
}

static int roundtrip_png(const uint8_t *img, int w, int h, size_t *png_len)
{
    uint8_t *png = NULL, *back = NULL;
    size_t n = 0;
    int bw = 0, bh = 0, ok = 0;
    img_error_t e;
    if (png_encode(img, w, h, &png, &n, &e) != 0) {
        printf("  encode %dx%d: %s\n", w, h, e.message);
        return 0;
    }
    if (png_decode(png, n, &back, &bw, &bh, &e) != 0)
        printf("  decode %dx%d: %s\n", w, h, e.message);
    else
        ok = bw == w && bh == h && memcmp(back, img, (size_t)w * (size_t)h * 3) == 0;
    if (png_len)
        *png_len = n;
    free(png);
    free(back);
    return ok;
}

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* Append one chunk to buf at *len (caller sized buf). */
static void add_chunk(uint8_t *buf, size_t *len, const char *type, const uint8_t *data, size_t n)
{
    uint8_t *p = buf + *len;
    put32(p, (uint32_t)n);
    memcpy(p + 4, type, 4);
    if (n)
        memcpy(p + 8, data, n);
    put32(p + 8 + n, png_crc32(0, p + 4, 4 + n));
    *len += 12 + n;
}

/* A PNG by hand: the given IHDR fields, `raw` (filter bytes and rows) in
 * one zlib stream of stored blocks (at most 65535 bytes each), IEND.
 * Returns a malloc'd buffer. */
static uint8_t *make_png(uint32_t w, uint32_t h, int depth, int ctype, int interlace,
                         const uint8_t *raw, size_t rawlen, size_t *out_len)
{
    size_t nblocks = rawlen / 65535 + 1;
    size_t zlen = 2 + rawlen + 5 * nblocks + 4;
    uint8_t *z = malloc(zlen);
    uint8_t *png = malloc(8 + 25 + 12 + zlen + 12);
    size_t zp = 0, pos = 0, len = 0;
    z[zp++] = 0x78;
    z[zp++] = 0x01;
    do {
        size_t n = rawlen - pos < 65535 ? rawlen - pos : 65535;
        z[zp++] = pos + n == rawlen ? 1 : 0;
        z[zp++] = (uint8_t)n;
        z[zp++] = (uint8_t)(n >> 8);
        z[zp++] = (uint8_t)~n;
        z[zp++] = (uint8_t)(~n >> 8);
        if (n)
            memcpy(z + zp, raw + pos, n);
        zp += n;
        pos += n;
    } while (pos < rawlen);
    put32(z + zp, png_adler32(1, raw, rawlen));
    zp += 4;
    static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    uint8_t ihdr[13];
    put32(ihdr, w);
    put32(ihdr + 4, h);
    ihdr[8] = (uint8_t)depth;
    ihdr[9] = (uint8_t)ctype;
    ihdr[10] = 0;
    ihdr[11] = 0;
    ihdr[12] = (uint8_t)interlace;
    memcpy(png, sig, 8);
    len = 8;
    add_chunk(png, &len, "IHDR", ihdr, 13);
    add_chunk(png, &len, "IDAT", z, zp);
    add_chunk(png, &len, "IEND", NULL, 0);
    free(z);
    *out_len = len;
    return png;
}

/* Decode expecting failure; checks the contract (rc -1, no image, a message). */
static int decode_fails(const uint8_t *data, size_t len, const char *want)
{
    uint8_t *rgb = (uint8_t *)1;
    int w = -1, h = -1;
    img_error_t e;
    e.message[0] = '\0';
    int rc = png_decode(data, len, &rgb, &w, &h, &e);
    int ok = rc == -1 && rgb == NULL && e.message[0] != '\0' &&
             (!want || strstr(e.message, want) != NULL);
    if (!ok)
        printf("  decode: rc %d, message \"%s\" (wanted \"%s\")\n", rc, e.message,
               want ? want : "any");
    if (rc == 0)
        free(rgb);
    return ok;
}

/* ------------------------------------------------------------------ */
/* Checksums                                                           */

FX_TEST(png_crc32_check_value)
{
    const char *s = "123456789";
    CHECK_EQ(png_crc32(0, s, 9), 0xCBF43926u);
    CHECK_EQ(png_crc32(png_crc32(0, s, 4), s + 4, 5), 0xCBF43926u);
    CHECK_EQ(png_crc32(0, NULL, 0), 0);
    /* the CRC of an IEND chunk, as every PNG file ends */
    CHECK_EQ(png_crc32(0, "IEND", 4), 0xAE426082u);
}

FX_TEST(png_adler32_check_value)
{
    const char *s = "Wikipedia";
    CHECK_EQ(png_adler32(1, s, 9), 0x11E60398u);
    CHECK_EQ(png_adler32(png_adler32(1, s, 3), s + 3, 6), 0x11E60398u);
    CHECK_EQ(png_adler32(1, NULL, 0), 1);
    /* long runs of 0xFF stress the deferred modulo: compare with the
     * textbook per-byte definition */
    static uint8_t big[200000];
    memset(big, 0xFF, sizeof big);
    uint32_t a = 1, b = 0;
    for (size_t i = 0; i < sizeof big; i++) {
        a = (a + big[i]) % 65521u;
        b = (b + a) % 65521u;
    }
    CHECK_EQ(png_adler32(1, big, sizeof big), (b << 16) | a);
}

/* ------------------------------------------------------------------ */
/* Round trips                                                         */

FX_TEST(png_roundtrip_sizes)
{
    static const int sizes[][2] = {{1, 1}, {3, 7}, {240, 240}, {4000, 1}, {1, 300}, {64, 64},
                                   {17, 5}};
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        int w = sizes[s][0], h = sizes[s][1];
        size_t n = (size_t)w * (size_t)h * 3;
        uint8_t *img = image_new(w, h);
        fill_random(img, n);
        CHECK_MSG(roundtrip_png(img, w, h, NULL), "random %dx%d", w, h);
        memset(img, 0x5A, n);
        CHECK_MSG(roundtrip_png(img, w, h, NULL), "flat %dx%d", w, h);
        fill_render_like(img, w, h);
        CHECK_MSG(roundtrip_png(img, w, h, NULL), "render-like %dx%d", w, h);
        /* mostly flat with sparse noise: short matches and literals mixed */
        for (size_t i = 0; i < n; i++)
            img[i] = (rng() & 15) == 0 ? (uint8_t)rng() : (uint8_t)(i % 3 * 40);
        CHECK_MSG(roundtrip_png(img, w, h, NULL), "sparse %dx%d", w, h);
        free(img);
    }
}

FX_TEST(png_roundtrip_window_edges)
{
    /* Rows repeat at distances just inside and just outside the 32 KB
     * window (row stride 1 + 3 * 100 = 301 bytes: 108 rows = 32508 bytes,
     * 109 rows = 32809 bytes). */
    int w = 100, h = 400;
    size_t stride = (size_t)w * 3;
    uint8_t *img = image_new(w, h);
    fill_random(img, stride * 120);
    for (int y = 120; y < h; y++)
        memcpy(img + (size_t)y * stride, img + (size_t)(y - (y % 2 ? 108 : 109)) * stride,
               stride);
    CHECK(roundtrip_png(img, w, h, NULL));
    free(img);
}

FX_TEST(png_compression)
{
    size_t n;
    int w = 240, h = 240;
    size_t raw = (size_t)w * (size_t)h * 3;
    uint8_t *img = image_new(w, h);

    memset(img, 0, raw);
    CHECK(roundtrip_png(img, w, h, &n));
    CHECK_MSG(n < 1500, "flat 240x240: %zu bytes", n);

    fill_render_like(img, w, h);
    CHECK(roundtrip_png(img, w, h, &n));
    CHECK_MSG(n * 8 < raw, "render-like 240x240: %zu bytes of %zu", n, raw);

    /* random data cannot be compressed: the stored-block fallback keeps
     * the file within a few bytes per 64 KB of the filtered data */
    fill_random(img, raw);
    CHECK(roundtrip_png(img, w, h, &n));
    CHECK_MSG(n < raw + (size_t)h + 200, "random 240x240: %zu bytes of %zu", n, raw);
    free(img);
}

FX_TEST(png_encode_rejects_bad_arguments)
{
    uint8_t px[3] = {0};
    uint8_t *out = (uint8_t *)1;
    size_t n = 1;
    img_error_t e;
    CHECK_EQ(png_encode(px, 0, 1, &out, &n, &e), -1);
    CHECK(out == NULL);
    CHECK_EQ(png_encode(px, 1, -3, &out, &n, &e), -1);
    CHECK_EQ(png_encode(px, IMG_MAX_DIM + 1, 1, &out, &n, &e), -1);
    CHECK(strstr(e.message, "outside") != NULL);
    CHECK_EQ(png_encode(NULL, 1, 1, &out, &n, &e), -1);
    CHECK_EQ(png_encode(px, 1, 1, &out, &n, NULL), 0); /* err may be NULL */
    free(out);
}

/* ------------------------------------------------------------------ */
/* PNGs from another encoder                                           */

/* Made once with a throwaway Python 3 script (zlib.compress at the level
 * given, rows filtered by hand with filter type y % 5 so that all five
 * filters appear, at 1, 2, 3 and 4 bytes per pixel) from ref_pixel() below. */
/* 24x16 colour type 0, zlib level 9 (dynamic Huffman), 1 IDAT chunk(s) */
static const uint8_t png_grey_dynamic[245] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d,
    0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x18, 0x00, 0x00, 0x00, 0x10,
    0x08, 0x00, 0x00, 0x00, 0x00, 0x29, 0x4f, 0xe0, 0x49, 0x00, 0x00, 0x00,
    0xbc, 0x49, 0x44, 0x41, 0x54, 0x78, 0xda, 0x5d, 0x90, 0x5b, 0x19, 0x43,
    0x21, 0x0c, 0x83, 0x73, 0x2e, 0x12, 0x10, 0x51, 0x11, 0x88, 0xa8, 0x88,
    0x23, 0x22, 0x12, 0x10, 0x31, 0x11, 0x15, 0x81, 0x88, 0x8a, 0x40, 0xc4,
    0xc2, 0x06, 0x0f, 0x1b, 0x2f, 0xe1, 0xe7, 0x83, 0x24, 0x05, 0x30, 0x12,
    0xa4, 0xfd, 0xeb, 0x01, 0x0f, 0x03, 0x90, 0x1e, 0xfe, 0xd1, 0x58, 0x7c,
    0x32, 0x99, 0xda, 0xc0, 0xcc, 0x5a, 0x68, 0x6d, 0xbe, 0xca, 0xb0, 0x5e,
    0xac, 0x20, 0x9e, 0xa8, 0x35, 0x06, 0x73, 0xf1, 0xad, 0xa7, 0x1e, 0x69,
    0x09, 0xdd, 0x6b, 0xb0, 0x86, 0xcd, 0x72, 0x76, 0xca, 0x08, 0x74, 0x98,
    0x93, 0x9b, 0x0f, 0xa6, 0x72, 0x75, 0x8e, 0x3f, 0x3d, 0xdb, 0xf4, 0x4a,
    0xad, 0x4f, 0x83, 0xd6, 0x36, 0x5f, 0xa0, 0x2a, 0x96, 0x5a, 0x5e, 0x6e,
    0x91, 0xe3, 0xa9, 0x7d, 0xf1, 0xad, 0x44, 0xce, 0xee, 0xae, 0x27, 0x0c,
    0xd1, 0x62, 0x0d, 0xa9, 0x3c, 0xce, 0xd8, 0x5f, 0x3d, 0xd4, 0x42, 0x8e,
    0x6e, 0x4d, 0xca, 0x54, 0xec, 0xe2, 0x33, 0x34, 0x6f, 0x2a, 0x6d, 0xcd,
    0x61, 0x9b, 0x2f, 0xf7, 0x00, 0xc7, 0xa8, 0x7d, 0xde, 0xed, 0x4f, 0xaf,
    0x8b, 0xef, 0xe9, 0x11, 0xc9, 0x60, 0x03, 0xbe, 0x8d, 0xbf, 0x0c, 0xcc,
    0x38, 0x4d, 0xed, 0xf3, 0x1b, 0x35, 0xf5, 0xe6, 0x37, 0x9b, 0xef, 0x90,
    0x73, 0x9e, 0xe2, 0x7e, 0xe8, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e,
    0x44, 0xae, 0x42, 0x60, 0x82,
};
/* 20x20 colour type 2, zlib level 9 (dynamic Huffman), 3 IDAT chunk(s) */
static const uint8_t png_rgb_dynamic[553] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d,
    0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x14, 0x00, 0x00, 0x00, 0x14,
    0x08, 0x02, 0x00, 0x00, 0x00, 0x02, 0xeb, 0x8a, 0x5a, 0x00, 0x00, 0x00,
    0x9e, 0x49, 0x44, 0x41, 0x54, 0x78, 0xda, 0x8d, 0x93, 0xd1, 0x79, 0xe4,
    0x20, 0x0c, 0x84, 0x65, 0xef, 0x96, 0x40, 0x7a, 0x50, 0x52, 0x03, 0x45,
    0x28, 0xa9, 0xc1, 0x45, 0x28, 0xa9, 0x80, 0x22, 0xb6, 0x08, 0x15, 0x41,
    0x11, 0xba, 0x1e, 0x48, 0x0f, 0x37, 0x12, 0x31, 0xe7, 0xdc, 0xc3, 0xe5,
    0x30, 0x9f, 0x97, 0x95, 0x07, 0x10, 0xbf, 0x06, 0xa2, 0xe7, 0x37, 0x7e,
    0xdf, 0x75, 0x7b, 0xd1, 0xe7, 0x37, 0x8c, 0xf1, 0xc6, 0x18, 0x91, 0xff,
    0x89, 0x6f, 0xf4, 0xfa, 0x21, 0x66, 0xc6, 0xd1, 0x88, 0x1b, 0xa1, 0xb9,
    0xba, 0xbb, 0xb8, 0x9b, 0x88, 0x70, 0xc3, 0x43, 0xf8, 0x14, 0x71, 0xc7,
    0x17, 0x73, 0x5d, 0xfa, 0x5d, 0xcd, 0x5c, 0x24, 0xe4, 0xee, 0x98, 0x16,
    0x3d, 0x1b, 0xcf, 0x1e, 0x73, 0xd9, 0x66, 0x17, 0xcc, 0x92, 0xab, 0xfe,
    0x56, 0xb6, 0xa7, 0x81, 0x45, 0xdc, 0x7b, 0xad, 0x05, 0xca, 0xd2, 0x4b,
    0xe9, 0xc4, 0x6e, 0xe5, 0x38, 0xb0, 0x83, 0x48, 0xed, 0xbd, 0x12, 0xd9,
    0x88, 0x86, 0x85, 0x1d, 0x3f, 0xa7, 0xfe, 0x8e, 0x25, 0x25, 0x45, 0x99,
    0x8c, 0x78, 0x64, 0x4f, 0x3e, 0x93, 0xa4, 0x19, 0x48, 0x2d, 0x16, 0x00,
    0x00, 0x00, 0x9e, 0x49, 0x44, 0x41, 0x54, 0xaf, 0x16, 0x87, 0xc9, 0x78,
    0x9e, 0x8a, 0x96, 0x9e, 0xe4, 0xc4, 0x20, 0xc0, 0x00, 0x36, 0xaf, 0x1f,
    0x9c, 0x1d, 0x03, 0xcd, 0xe0, 0x24, 0x04, 0x99, 0x66, 0xbf, 0xea, 0x37,
    0xfc, 0x4f, 0x40, 0x3a, 0xd7, 0xe3, 0x49, 0x88, 0x16, 0xb8, 0x7f, 0xc5,
    0xf7, 0x96, 0x18, 0x42, 0xa1, 0x41, 0x38, 0x80, 0x6a, 0x24, 0xbc, 0x72,
    0xa6, 0xac, 0xc2, 0x24, 0x07, 0xf1, 0x55, 0x7f, 0xa3, 0xed, 0x29, 0xf8,
    0x8e, 0xe1, 0x75, 0x98, 0x73, 0xa9, 0x8f, 0x0a, 0x6a, 0xcc, 0x8f, 0x52,
    0x02, 0x40, 0xef, 0x76, 0x74, 0x14, 0x6d, 0x1c, 0xfd, 0x30, 0x02, 0xb9,
    0x9e, 0xd8, 0xa6, 0xfe, 0x8e, 0x85, 0x27, 0x06, 0x6d, 0x64, 0x6a, 0x12,
    0x0f, 0xc7, 0x1e, 0x8d, 0x63, 0x73, 0x8d, 0xfa, 0xa1, 0x80, 0x76, 0x21,
    0xb7, 0xf4, 0xa4, 0x8b, 0xc4, 0xfb, 0x0e, 0x4e, 0x61, 0x23, 0xd8, 0x66,
    0x7a, 0xe8, 0xa7, 0xf8, 0x16, 0xf4, 0x26, 0x86, 0x49, 0x22, 0x8b, 0x00,
    0x43, 0x34, 0xe6, 0x15, 0x4f, 0xc7, 0x05, 0x37, 0x54, 0x35, 0x8e, 0x7e,
    0xc6, 0x77, 0x4b, 0x0c, 0x96, 0x3d, 0x66, 0x4e, 0x66, 0xa8, 0x05, 0x36,
    0x61, 0x00, 0x00, 0x00, 0x9c, 0x49, 0x44, 0x41, 0x54, 0xe1, 0xb6, 0xef,
    0x75, 0x6e, 0x69, 0xc8, 0xc6, 0x57, 0xfd, 0x4d, 0x3e, 0x37, 0x49, 0x03,
    0x51, 0x92, 0x18, 0x69, 0xa0, 0x9a, 0x06, 0xe2, 0x34, 0x1c, 0xa7, 0xe1,
    0x7a, 0x1a, 0xae, 0xa7, 0xe1, 0x96, 0xfe, 0x3e, 0x7d, 0x33, 0x73, 0xb4,
    0x99, 0x64, 0x16, 0x16, 0xef, 0xc6, 0xf2, 0x75, 0x25, 0xd2, 0x70, 0xcb,
    0xf3, 0x4b, 0x4f, 0xb4, 0x30, 0x9c, 0xf7, 0x2e, 0x5c, 0x85, 0xe0, 0xf6,
    0x12, 0xde, 0x82, 0xdb, 0x00, 0x2c, 0x99, 0x85, 0xab, 0x10, 0xbc, 0xe8,
    0xb7, 0x50, 0x48, 0xf0, 0x99, 0x35, 0xd0, 0xdc, 0xc4, 0x92, 0xdc, 0x8f,
    0xf1, 0x9d, 0x98, 0xd7, 0xbd, 0x8b, 0x2b, 0x92, 0xfe, 0xf9, 0x43, 0x2e,
    0xea, 0x7c, 0xde, 0xd2, 0xcc, 0xf9, 0xaa, 0xbf, 0xe9, 0xaf, 0x4f, 0x60,
    0x38, 0xe0, 0x24, 0xa2, 0x42, 0x42, 0xa3, 0xa6, 0x7f, 0x86, 0x4c, 0x72,
    0x8f, 0x01, 0x1d, 0x06, 0x5e, 0x4a, 0xfa, 0xad, 0x68, 0xef, 0x4b, 0x7f,
    0xff, 0xdb, 0xc3, 0xe7, 0x16, 0x0d, 0xc6, 0x3a, 0xaf, 0xde, 0xba, 0x8c,
    0xfa, 0xdd, 0xf3, 0xbf, 0x01, 0x72, 0xaa, 0x93, 0xe8, 0x63, 0xe8, 0xc4,
    0x8d, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60,
    0x82,
};
/* 5x4 colour type 6, zlib level 0 (stored blocks), 2 IDAT chunk(s), a tEXt chunk */
static const uint8_t png_rgba_stored[194] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d,
    0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00, 0x04,
    0x08, 0x06, 0x00, 0x00, 0x00, 0x46, 0x33, 0xf5, 0x40, 0x00, 0x00, 0x00,
    0x12, 0x74, 0x45, 0x58, 0x74, 0x43, 0x6f, 0x6d, 0x6d, 0x65, 0x6e, 0x74,
    0x00, 0x66, 0x69, 0x78, 0x65, 0x6c, 0x20, 0x74, 0x65, 0x73, 0x74, 0xc2,
    0x91, 0x35, 0x77, 0x00, 0x00, 0x00, 0x30, 0x49, 0x44, 0x41, 0x54, 0x78,
    0x01, 0x01, 0x54, 0x00, 0xab, 0xff, 0x00, 0x00, 0x29, 0x52, 0x7b, 0x28,
    0x79, 0x02, 0x2b, 0x78, 0x01, 0x2a, 0x53, 0x78, 0x29, 0x52, 0x7b, 0x00,
    0x29, 0x52, 0x7b, 0x01, 0x00, 0x51, 0x7a, 0x03, 0x50, 0xb0, 0xb0, 0x50,
    0xb0, 0x28, 0x28, 0xb0, 0x28, 0x28, 0x28, 0x28, 0x00, 0x28, 0x88, 0xb1,
    0xa2, 0x6a, 0x28, 0x00, 0x00, 0x00, 0x2f, 0x49, 0x44, 0x41, 0x54, 0x00,
    0x02, 0x78, 0xb0, 0xb0, 0x50, 0xd8, 0x50, 0x50, 0xd8, 0x78, 0xd8, 0xd8,
    0x50, 0xd8, 0xd8, 0xd8, 0xd8, 0x00, 0xd8, 0x78, 0xd8, 0x03, 0x14, 0x01,
    0x15, 0x2a, 0xec, 0x28, 0x28, 0xec, 0x28, 0xd8, 0xd8, 0x3c, 0xc4, 0x3c,
    0x3c, 0xc4, 0x14, 0x28, 0x88, 0x28, 0x7a, 0x53, 0x1e, 0xe7, 0x95, 0x6b,
    0x8d, 0xd0, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42,
    0x60, 0x82,
};
/* 7x5 colour type 4, zlib level 9 (dynamic Huffman), 1 IDAT chunk(s) */
static const uint8_t png_ga_dynamic[128] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d,
    0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x07, 0x00, 0x00, 0x00, 0x05,
    0x08, 0x04, 0x00, 0x00, 0x00, 0x23, 0x93, 0x3e, 0x53, 0x00, 0x00, 0x00,
    0x47, 0x49, 0x44, 0x41, 0x54, 0x78, 0xda, 0x15, 0xcb, 0x51, 0x15, 0x80,
    0x30, 0x0c, 0x43, 0xd1, 0x14, 0x90, 0x50, 0x11, 0xa9, 0x07, 0x44, 0x0c,
    0x37, 0xc1, 0x55, 0x45, 0x20, 0x22, 0x22, 0x26, 0x82, 0xed, 0xbc, 0xdf,
    0x77, 0x81, 0xe2, 0xab, 0x50, 0xa1, 0x54, 0x8a, 0xc0, 0x33, 0xba, 0x49,
    0x82, 0x00, 0x7c, 0xa8, 0x3d, 0x64, 0x1b, 0x3b, 0x9c, 0x19, 0x93, 0xf4,
    0x77, 0x27, 0x99, 0x99, 0x57, 0x73, 0xcd, 0x63, 0x03, 0x2f, 0xf1, 0x03,
    0x27, 0x53, 0x17, 0x4c, 0xfa, 0x8d, 0x7f, 0x8a, 0x00, 0x00, 0x00, 0x00,
    0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
};

/* The pixel formula the reference PNGs encode (channel c of pixel x, y). */
static uint8_t ref_pixel(int x, int y, int c)
{
    return (uint8_t)(40 * (((x * x * 7 + y * y * 3 + x * y + c * 5) >> 2) & 3) + c);
}

static int check_reference(const uint8_t *data, size_t len, int ew, int eh, int ctype)
{
    uint8_t *rgb = NULL;
    int w = 0, h = 0, bad = 0;
    img_error_t e;
    if (png_decode(data, len, &rgb, &w, &h, &e) != 0) {
        printf("  %s\n", e.message);
        return 0;
    }
    if (w != ew || h != eh) {
        free(rgb);
        return 0;
    }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < 3; c++) {
                /* grey types repeat channel 0; alpha is dropped */
                int want = ref_pixel(x, y, ctype == 0 || ctype == 4 ? 0 : c);
                if (rgb[((size_t)y * (size_t)w + (size_t)x) * 3 + (size_t)c] != want)
                    bad++;
            }
    free(rgb);
    return bad == 0;
}

FX_TEST(png_decode_reference_files)
{
    CHECK(check_reference(png_grey_dynamic, sizeof png_grey_dynamic, 24, 16, 0));
    CHECK(check_reference(png_rgb_dynamic, sizeof png_rgb_dynamic, 20, 20, 2));
    CHECK(check_reference(png_rgba_stored, sizeof png_rgba_stored, 5, 4, 6));
    CHECK(check_reference(png_ga_dynamic, sizeof png_ga_dynamic, 7, 5, 4));
}

FX_TEST(png_decode_hand_made_stored)
{
    /* every colour type through the hand-built stored-block writer, with a
     * raw stream longer than one stored block */
    static const int ctypes[4] = {0, 2, 4, 6}, chans[4] = {1, 3, 2, 4};
    for (int t = 0; t < 4; t++) {
        int w = 200, h = 120, ch = chans[t];
        size_t row = 1 + (size_t)w * (size_t)ch, rawlen = row * (size_t)h, n;
        uint8_t *raw = malloc(rawlen);
        for (int y = 0; y < h; y++) {
            raw[(size_t)y * row] = 0;
            for (int x = 0; x < w; x++)
                for (int c = 0; c < ch; c++)
                    raw[(size_t)y * row + 1 + (size_t)(x * ch + c)] = ref_pixel(x, y, c);
        }
        uint8_t *png = make_png((uint32_t)w, (uint32_t)h, 8, ctypes[t], 0, raw, rawlen, &n);
        CHECK_MSG(check_reference(png, n, w, h, ctypes[t]), "colour type %d", ctypes[t]);
        free(png);
        free(raw);
    }
}

/* ------------------------------------------------------------------ */
/* Corrupt and unsupported input                                       */

static const uint8_t *const refs[] = {png_grey_dynamic, png_rgb_dynamic, png_rgba_stored,
                                      png_ga_dynamic};
static const size_t ref_lens[] = {sizeof png_grey_dynamic, sizeof png_rgb_dynamic,
                                  sizeof png_rgba_stored, sizeof png_ga_dynamic};

FX_TEST(png_decode_truncated)
{
    for (size_t r = 0; r < 4; r++) {
        int all = 1;
        for (size_t cut = 0; cut < ref_lens[r]; cut++) {
            /* a copy of exactly `cut` bytes, so ASan sees any read past the end */
            uint8_t *p = malloc(cut ? cut : 1);
            memcpy(p, refs[r], cut);
            if (!decode_fails(p, cut, NULL)) {
                printf("  reference %zu cut at %zu\n", r, cut);
                all = 0;
            }
            free(p);
        }
        CHECK_MSG(all, "reference %zu: every truncation fails cleanly", r);
    }
    /* and an image of our own, cut at many points */
    uint8_t img[40 * 30 * 3], *png = NULL;
    size_t n = 0;
    fill_render_like(img, 40, 30);
    CHECK_EQ(png_encode(img, 40, 30, &png, &n, NULL), 0);
    int all = 1;
    for (size_t cut = 0; cut < n; cut++) {
        uint8_t *p = malloc(cut ? cut : 1);
        memcpy(p, png, cut);
        all &= decode_fails(p, cut, NULL);
        free(p);
    }
    CHECK(all);
    free(png);
}

FX_TEST(png_decode_flipped_bytes)
{
    /* Any changed byte breaks the signature, a length, a CRC or the data
     * under a CRC: each must be rejected. */
    for (size_t r = 0; r < 4; r++) {
        size_t n = ref_lens[r];
        uint8_t *p = malloc(n);
        int all = 1;
        for (size_t i = 0; i < n; i++) {
            static const uint8_t masks[3] = {0x01, 0x80, 0xFF};
            for (int m = 0; m < 3; m++) {
                memcpy(p, refs[r], n);
                p[i] ^= masks[m];
                if (!decode_fails(p, n, NULL)) {
                    printf("  reference %zu byte %zu ^ 0x%02x\n", r, i, masks[m]);
                    all = 0;
                }
            }
        }
        CHECK_MSG(all, "reference %zu", r);
        free(p);
    }
}

/* Corrupt the zlib data itself and fix up the CRC, so the inflater (not
 * the CRC check) sees the damage: it must stop with an error, never read
 * or write out of bounds. A damaged stream that still inflates to the
 * right length is caught by the Adler-32. */
FX_TEST(png_decode_corrupt_zlib_data)
{
    long failures = 0, runs = 0;
    for (size_t r = 0; r < 4; r++) {
        size_t n = ref_lens[r];
        uint8_t *p = malloc(n);
        for (int iter = 0; iter < 3000; iter++) {
            memcpy(p, refs[r], n);
            /* find the first IDAT */
            size_t pos = 8, idat = 0, dlen = 0;
            while (pos + 12 <= n) {
                uint32_t cl = get32(p + pos);
                if (memcmp(p + pos + 4, "IDAT", 4) == 0) {
                    idat = pos;
                    dlen = cl;
                    break;
                }
                pos += 12 + cl;
            }
            if (!idat || dlen < 3)
                break;
            int nflip = 1 + (int)(rng() % 4);
            for (int k = 0; k < nflip; k++) {
                /* keep the 2-byte zlib header intact half of the time */
                size_t at = (iter & 1) ? 2 + rng() % (dlen - 2) : rng() % dlen;
                p[idat + 8 + at] ^= (uint8_t)(1u << (rng() % 8));
            }
            put32(p + idat + 8 + dlen, png_crc32(0, p + idat + 4, 4 + (size_t)dlen));
            uint8_t *rgb = NULL;
            int w, h;
            int rc = png_decode(p, n, &rgb, &w, &h, NULL);
            runs++;
            if (rc == 0) {
                free(rgb);
            } else {
                CHECK(rgb == NULL);
                failures++;
            }
        }
        free(p);
    }
    CHECK(runs > 0);
    /* bit flips that leave the output unchanged are possible (e.g. in a
     * stored block's unused padding bits), but must be rare */
    CHECK_MSG(failures * 100 >= runs * 95, "%ld of %ld corruptions rejected", failures, runs);
}

/* Random bytes after a valid zlib header: exercises the block header and
 * dynamic code parsing paths with garbage. */
FX_TEST(png_decode_random_deflate)
{
    int all = 1;
    for (int iter = 0; iter < 3000; iter++) {
        uint8_t z[64];
        size_t zn = 3 + rng() % 60;
        z[0] = 0x78;
        z[1] = 0x01;
        fill_random(z + 2, zn - 2);
        if (iter % 3 == 0)
            z[2] = (uint8_t)((z[2] & ~6u) | 4u); /* force BTYPE 2: dynamic */
        uint8_t ihdr[13] = {0, 0, 0, 4, 0, 0, 0, 3, 8, 0, 0, 0, 0};
        uint8_t png[8 + 25 + 12 + 64 + 12];
        size_t len = 8;
        static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
        memcpy(png, sig, 8);
        add_chunk(png, &len, "IHDR", ihdr, 13);
        add_chunk(png, &len, "IDAT", z, zn);
        add_chunk(png, &len, "IEND", NULL, 0);
        uint8_t *rgb = NULL;
        int w, h;
        int rc = png_decode(png, len, &rgb, &w, &h, NULL);
        if (rc == 0)
            free(rgb); /* possible in principle; the Adler-32 makes it unlikely */
        else
            all &= rgb == NULL;
    }
    CHECK(all);
}

FX_TEST(png_decode_rejects_unsupported)
{
    uint8_t raw[2 * (1 + 2 * 4)] = {0};
    size_t n;
    uint8_t *p;
#define REJECT(w, h, depth, ct, il, want)                                      \
    do {                                                                       \
        p = make_png(w, h, depth, ct, il, raw, sizeof raw, &n);                \
        CHECK_MSG(decode_fails(p, n, want), "%s", want);                       \
        free(p);                                                               \
    } while (0)
    REJECT(2, 2, 8, 3, 0, "palette");
    REJECT(2, 2, 16, 2, 0, "bit depth 16");
    REJECT(2, 2, 4, 0, 0, "bit depth 4");
    REJECT(2, 2, 8, 5, 0, "colour type 5");
    REJECT(2, 2, 8, 2, 1, "interlaced");
    REJECT(0, 2, 8, 2, 0, "outside");
    REJECT(IMG_MAX_DIM + 1, 1, 8, 2, 0, "outside");
    REJECT(0x80000000u, 1, 8, 2, 0, "outside");
    /* right header, wrong amount of data */
    REJECT(2, 3, 8, 6, 0, "too short");
    REJECT(1, 2, 8, 6, 0, "more image data");
#undef REJECT
    /* filter type 5 */
    raw[9] = 5;
    p = make_png(2, 2, 8, 6, 0, raw, sizeof raw, &n);
    CHECK(decode_fails(p, n, "filter type 5"));
    free(p);
    raw[9] = 0;

    p = make_png(2, 2, 8, 6, 0, raw, sizeof raw, &n);
    uint8_t *q = malloc(n + 32);
    /* Adler-32 wrong (and CRC fixed up) */
    memcpy(q, p, n);
    size_t idat = 8 + 25, dlen = get32(q + idat);
    q[idat + 8 + dlen - 1] ^= 1;
    put32(q + idat + 8 + dlen, png_crc32(0, q + idat + 4, 4 + dlen));
    CHECK(decode_fails(q, n, "Adler-32"));
    /* preset dictionary flag: 0x78 0x20 | check bits */
    memcpy(q, p, n);
    q[idat + 9] = 0xBB; /* 0x78BB % 31 == 0, FDICT set */
    put32(q + idat + 8 + dlen, png_crc32(0, q + idat + 4, 4 + dlen));
    CHECK(decode_fails(q, n, "dictionary"));
    /* zlib header check */
    memcpy(q, p, n);
    q[idat + 9] = 0x02;
    put32(q + idat + 8 + dlen, png_crc32(0, q + idat + 4, 4 + dlen));
    CHECK(decode_fails(q, n, "header check"));
    /* bad CRC */
    memcpy(q, p, n);
    q[idat + 8 + dlen] ^= 0x40;
    CHECK(decode_fails(q, n, "CRC mismatch in IDAT"));
    /* an unknown critical chunk before IEND; an unknown ancillary one is skipped */
    memcpy(q, p, n - 12);
    size_t m = n - 12;
    add_chunk(q, &m, "ZZZZ", NULL, 0);
    add_chunk(q, &m, "IEND", NULL, 0);
    CHECK(decode_fails(q, m, "critical"));
    memcpy(q, p, n - 12);
    m = n - 12;
    add_chunk(q, &m, "zzZZ", (const uint8_t *)"hello", 5);
    add_chunk(q, &m, "IEND", NULL, 0);
    uint8_t *rgb = NULL;
    int w, h;
    CHECK_EQ(png_decode(q, m, &rgb, &w, &h, NULL), 0);
    free(rgb);
    /* no IDAT at all */
    memcpy(q, p, 8 + 25);
    m = 8 + 25;
    add_chunk(q, &m, "IEND", NULL, 0);
    CHECK(decode_fails(q, m, "no IDAT"));
    /* IHDR not first */
    memcpy(q, p, 8);
    m = 8;
    add_chunk(q, &m, "tEXt", (const uint8_t *)"a\0b", 3);
    memcpy(q + m, p + 8, n - 8);
    m += n - 8;
    CHECK(decode_fails(q, m, "not IHDR"));
    /* not a PNG */
    CHECK(decode_fails((const uint8_t *)"GIF89a", 6, "signature"));
    CHECK(decode_fails(p, 0, "signature"));
    free(q);
    free(p);
}

/* ------------------------------------------------------------------ */
/* PPM                                                                 */

FX_TEST(png_ppm_roundtrip_and_header_forms)
{
    int w = 13, h = 9;
    size_t n = (size_t)w * (size_t)h * 3, len;
    uint8_t *img = image_new(w, h), *ppm = NULL, *back = NULL;
    fill_random(img, n);
    img_error_t e;
    CHECK_EQ(ppm_encode(img, w, h, &ppm, &len, &e), 0);
    CHECK(len == n + strlen("P6\n13 9\n255\n"));
    CHECK(memcmp(ppm, "P6\n13 9\n255\n", 12) == 0);
    int bw, bh;
    CHECK_EQ(ppm_decode(ppm, len, &back, &bw, &bh, &e), 0);
    CHECK(bw == w && bh == h && back && memcmp(back, img, n) == 0);
    free(back);
    back = NULL;

    /* comments and odd whitespace in the header */
    const char *head = "P6 # made by hand\n#another comment\n 13\t9 \r\n# maxval next\n255\n";
    size_t hl = strlen(head);
    uint8_t *alt = malloc(hl + n);
    memcpy(alt, head, hl);
    memcpy(alt + hl, img, n);
    CHECK_EQ(ppm_decode(alt, hl + n, &back, &bw, &bh, &e), 0);
    CHECK(bw == w && bh == h && back && memcmp(back, img, n) == 0);
    free(back);
    back = NULL;

    /* every truncation fails cleanly */
    int all = 1;
    for (size_t cut = 0; cut < hl + n; cut++) {
        uint8_t *p = malloc(cut ? cut : 1);
        memcpy(p, alt, cut);
        back = (uint8_t *)1;
        all &= ppm_decode(p, cut, &back, &bw, &bh, NULL) == -1 && back == NULL;
        free(p);
    }
    CHECK(all);
    free(alt);
    free(ppm);
    free(img);

    static const char *const bad[] = {"P3\n1 1\n255\n   ", "P6\n1 1\n65535\n      ",
                                      "P6\n0 1\n255\n", "P6\n16385 1\n255\n", "P6\n1\n",
                                      "P6\n1 1 255\n", "P61 1\n255\n   "};
    static const char *const why[] = {"P6", "maxval 65535", "outside", "outside", "header",
                                      "truncated", "header"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        back = NULL;
        int rc = ppm_decode((const uint8_t *)bad[i], strlen(bad[i]), &back, &bw, &bh, &e);
        CHECK_MSG(rc == -1 && back == NULL && strstr(e.message, why[i]),
                  "\"%s\": rc %d, \"%s\"", bad[i], rc, e.message);
        if (rc == 0)
            free(back);
    }
}

/* ------------------------------------------------------------------ */
/* Files                                                               */

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

FX_TEST(png_img_write_and_read_files)
{
    char dir[] = "/tmp/fixel-png-XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char png_path[64], ppm_path[64], tmp_path[80];
    snprintf(png_path, sizeof png_path, "%s/a.png", dir);
    snprintf(ppm_path, sizeof ppm_path, "%s/b.PPM", dir);
    int w = 31, h = 17;
    uint8_t *img = image_new(w, h), *back = NULL;
    fill_render_like(img, w, h);
    img_error_t e;
    int bw, bh;
    CHECK_EQ(img_write(png_path, img, w, h, &e), 0);
    CHECK_EQ(img_write(ppm_path, img, w, h, &e), 0);
    snprintf(tmp_path, sizeof tmp_path, "%s.tmp", png_path);
    CHECK(!file_exists(tmp_path));
    snprintf(tmp_path, sizeof tmp_path, "%s.tmp", ppm_path);
    CHECK(!file_exists(tmp_path));

    /* the format follows the name; reading detects it from the content */
    FILE *f = fopen(ppm_path, "rb");
    char magic[2] = {0};
    CHECK(f && fread(magic, 1, 2, f) == 2 && magic[0] == 'P' && magic[1] == '6');
    if (f)
        fclose(f);
    CHECK_EQ(img_read(png_path, &back, &bw, &bh, &e), 0);
    CHECK(bw == w && bh == h && back && memcmp(back, img, (size_t)w * (size_t)h * 3) == 0);
    free(back);
    back = NULL;
    CHECK_EQ(img_read(ppm_path, &back, &bw, &bh, &e), 0);
    CHECK(bw == w && bh == h && back && memcmp(back, img, (size_t)w * (size_t)h * 3) == 0);
    free(back);

    /* overwriting an existing file works */
    CHECK_EQ(img_write(png_path, img, w, h, &e), 0);

    /* read errors name the file */
    char missing[80];
    snprintf(missing, sizeof missing, "%s/missing.png", dir);
    back = (uint8_t *)1;
    CHECK_EQ(img_read(missing, &back, &bw, &bh, &e), -1);
    CHECK(back == NULL);
    char want[128];
    snprintf(want, sizeof want, "%s: %s", missing, strerror(ENOENT));
    CHECK_STR(e.message, want);
    f = fopen(missing, "wb");
    CHECK(f != NULL);
    if (f) {
        fputs("hello", f);
        fclose(f);
    }
    CHECK_EQ(img_read(missing, &back, &bw, &bh, &e), -1);
    CHECK(strstr(e.message, "not a PNG") != NULL);
    unlink(missing);
    unlink(png_path);
    unlink(ppm_path);
    free(img);
    CHECK_EQ(rmdir(dir), 0);
}

FX_TEST(png_img_write_leaves_no_file_on_failure)
{
    char dir[] = "/tmp/fixel-png-XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    uint8_t img[4 * 4 * 3] = {0};
    img_error_t e;
    char path[96], tmp[100];

    /* a directory that does not exist */
    snprintf(path, sizeof path, "%s/nonexistent/out.png", dir);
    CHECK_EQ(img_write(path, img, 4, 4, &e), -1);
    CHECK(strstr(e.message, strerror(ENOENT)) != NULL);
    CHECK(strstr(e.message, "nonexistent/out.png") != NULL);
    CHECK(!file_exists(path));

    /* the rename fails: the target is a directory; the temporary goes away */
    snprintf(path, sizeof path, "%s/out.png", dir);
    CHECK_EQ(mkdir(path, 0755), 0);
    CHECK_EQ(img_write(path, img, 4, 4, &e), -1);
    CHECK_MSG(strstr(e.message, "out.png: ") != NULL, "%s", e.message);
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    CHECK(!file_exists(tmp));
    CHECK_EQ(rmdir(path), 0);

    /* invalid image: nothing is created */
    snprintf(path, sizeof path, "%s/bad.ppm", dir);
    CHECK_EQ(img_write(path, img, 0, 4, &e), -1);
    CHECK(strstr(e.message, "bad.ppm: ") != NULL);
    CHECK(!file_exists(path));
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    CHECK(!file_exists(tmp));

    CHECK_EQ(rmdir(dir), 0); /* fails if anything was left behind */
}
