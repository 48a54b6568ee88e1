/*
 * fixel pixel formats.
 */
#include <stddef.h>
#include <string.h>

#include "fixel/pixel.h"

#if defined(__ARM_ARCH_6M__) && defined(__GNUC__)
/* Cortex-M0 has no unaligned stores and newlib's small memcpy copies a word
 * at a time at best: long runs (the band clears) are filled with three
 * word stores per 12 bytes once the address is a multiple of 4, four
 * STMIAs of three words per 48 while 48 bytes remain. The bytes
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
        /* by pointer from here: no division by the pattern's pixels */
        uint8_t *const end = dst + (size_t)n * (size_t)bpp;
        fx_word_alias_t *d = (fx_word_alias_t *)(void *)dst;
        if (end - dst >= 48) {
            /* 48 bytes an iteration in four STMIAs (the registers in
             * ascending order: word 0 at the lowest address); the register
             * variables are set right before the statement, no call between */
            const uintptr_t lim = (uintptr_t)(end - 47);
            register fx_word_alias_t *rd __asm__("r0") = d;
            register uint32_t r1 __asm__("r1") = w[0];
            register uint32_t r2 __asm__("r2") = w[1];
            register uint32_t r3 __asm__("r3") = w[2];
            register uintptr_t re __asm__("r4") = lim;
            /* (cmp and bcc: the same in divided and unified syntax) */
            __asm__ volatile("1:\n\t"
                             "stmia %0!, {%2, %3, %4}\n\t"
                             "stmia %0!, {%2, %3, %4}\n\t"
                             "stmia %0!, {%2, %3, %4}\n\t"
                             "stmia %0!, {%2, %3, %4}\n\t"
                             "cmp %0, %1\n\t"
                             "bcc 1b"
                             : "+l"(rd)
                             : "l"(re), "l"(r1), "l"(r2), "l"(r3)
                             : "memory", "cc");
            d = rd;
        }
        for (; end - (uint8_t *)(void *)d >= 12; d += 3) {
            d[0] = w[0];
            d[1] = w[1];
            d[2] = w[2];
        }
        for (dst = (uint8_t *)(void *)d; dst < end; dst += bpp)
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
