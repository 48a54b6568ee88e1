/*
 * fixel pixel formats.
 */
#include <stddef.h>
#include <string.h>

#include "fixel/pixel.h"

#if defined(__ARM_ARCH_6M__) && defined(__GNUC__)
/* Cortex-M0 has no unaligned stores and newlib's small memcpy copies a word
 * at a time at best: long runs (the band clears) are filled with three
 * word stores per 12 bytes once the address is a multiple of 4. The bytes
 * are those of the copies below. may_alias keeps the word stores within the
 * aliasing rules. */
typedef uint32_t fx_word_alias_t __attribute__((may_alias));
#define FILL_WORDS_MIN 32u
#endif

void fx_pixel_fill(uint8_t *dst, fx_format_t format, uint32_t n, const uint8_t rgb[3])
{
    int bpp = fx_format_bpp(format);

    if (n == 0)
        return;
#ifdef FILL_WORDS_MIN
    if (n >= FILL_WORDS_MIN && (bpp == 3 || ((uintptr_t)dst & 1u) == 0)) {
        /* up to 3 pixels until the address is a multiple of 4 */
        while (((uintptr_t)dst & 3u) != 0) {
            fx_pixel_put(dst, format, rgb[0], rgb[1], rgb[2]);
            dst += bpp;
            n--;
        }
        /* 12 bytes: four RGB888 pixels or six RGB565 ones, as three words */
        uint8_t pat[12];
        uint32_t w[3];
        for (int i = 0; i < 12; i += bpp)
            fx_pixel_put(pat + i, format, rgb[0], rgb[1], rgb[2]);
        memcpy(w, pat, sizeof w);
        const uint32_t per = (uint32_t)(12 / bpp);
        fx_word_alias_t *d = (fx_word_alias_t *)(void *)dst;
        for (; n >= per; n -= per, d += 3) {
            d[0] = w[0];
            d[1] = w[1];
            d[2] = w[2];
        }
        for (dst = (uint8_t *)(void *)d; n > 0; n--, dst += bpp)
            fx_pixel_put(dst, format, rgb[0], rgb[1], rgb[2]);
        return;
    }
#endif
    fx_pixel_put(dst, format, rgb[0], rgb[1], rgb[2]);
    /* Double the filled prefix until the run is complete. */
    for (uint32_t done = 1; done < n;) {
        uint32_t k = done < n - done ? done : n - done;
        memcpy(dst + (size_t)done * (size_t)bpp, dst, (size_t)k * (size_t)bpp);
        done += k;
    }
}
