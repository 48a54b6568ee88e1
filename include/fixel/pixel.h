/*
 * fixel pixel formats: 8-bit RGB to the target format, written into a band.
 *   RGB888: 3 bytes R, G, B.
 *   RGB565: 16 bits RRRRRGGG GGGBBBBB sent high byte first (big-endian),
 *           as SPI panels take it; channels truncated to 5/6/5 bits.
 */
#ifndef FIXEL_PIXEL_H
#define FIXEL_PIXEL_H

#include <stdint.h>
#include "fixel/render.h"

static inline void fx_pixel_put(uint8_t *dst, fx_format_t format, uint8_t r, uint8_t g, uint8_t b)
{
    if (fx_format_bpp(format) == 2) {
        dst[0] = (uint8_t)((r & 0xF8u) | (g >> 5));
        dst[1] = (uint8_t)(((g & 0x1Cu) << 3) | (b >> 3));
    } else {
        dst[0] = r;
        dst[1] = g;
        dst[2] = b;
    }
}

/* Fill n pixels with one colour. */
void fx_pixel_fill(uint8_t *dst, fx_format_t format, uint32_t n, const uint8_t rgb[3]);

#endif /* FIXEL_PIXEL_H */
