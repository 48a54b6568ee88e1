/*
 * fixel pixel formats.
 */
#include <string.h>

#include "fixel/pixel.h"

void fx_pixel_fill(uint8_t *dst, fx_format_t format, uint32_t n, const uint8_t rgb[3])
{
    int bpp = fx_format_bpp(format);

    if (n == 0)
        return;
    fx_pixel_put(dst, format, rgb[0], rgb[1], rgb[2]);
    /* Double the filled prefix until the run is complete. */
    for (uint32_t done = 1; done < n;) {
        uint32_t k = done < n - done ? done : n - done;
        memcpy(dst + (size_t)done * (size_t)bpp, dst, (size_t)k * (size_t)bpp);
        done += k;
    }
}
