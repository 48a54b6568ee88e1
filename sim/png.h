/*
 * Image files for the simulator and the host tools: the project's own PNG
 * writer (zlib stream: deflate with fixed Huffman codes and an LZ77 matcher
 * over a 32 KB window, stored blocks where those are smaller; per-row
 * filter chosen by the minimum-sum-of-absolute-values heuristic; CRC-32,
 * Adler-32) and a PNG reader (full inflate: stored, fixed and dynamic
 * Huffman blocks; all five filter types; 8-bit grey, grey+alpha, RGB and
 * RGBA, no interlace; alpha is dropped), and binary PPM (P6, maxval 255)
 * both ways. No external library.
 *
 * Images are 8-bit RGB, rows top to bottom, 3 bytes per pixel, no padding,
 * at most IMG_MAX_DIM pixels wide and high.
 * Writers write to "PATH.tmp" beside the target and rename it into place,
 * so a failed write never leaves a partial file (the temporary is removed).
 * Decoders check every length against the input and never read outside it;
 * corrupt or unsupported input is an error with a message, not a crash.
 * All calls return 0, or -1 with a message in err (when err is not NULL).
 */
#ifndef FIXEL_SIM_PNG_H
#define FIXEL_SIM_PNG_H

#include <stddef.h>
#include <stdint.h>

#define IMG_MAX_DIM 16384   /* width and height limit, both ways (PNG and PPM) */

typedef struct img_error {
    char message[256];
} img_error_t;

/* Encode an RGB image as PNG into memory (malloc'd; free with free()). */
int png_encode(const uint8_t *rgb, int width, int height, uint8_t **out, size_t *out_len,
               img_error_t *err);
/* Decode PNG bytes to RGB (malloc'd). */
int png_decode(const uint8_t *data, size_t len, uint8_t **rgb, int *width, int *height,
               img_error_t *err);

/* The same for binary PPM (P6, maxval 255). The reader accepts '#'
 * comments and any whitespace between the header fields. */
int ppm_encode(const uint8_t *rgb, int width, int height, uint8_t **out, size_t *out_len,
               img_error_t *err);
int ppm_decode(const uint8_t *data, size_t len, uint8_t **rgb, int *width, int *height,
               img_error_t *err);

/* Write / read a file; the format follows the name: ".ppm" (any case) =
 * PPM, else PNG (reading: PNG or PPM detected from the file's first bytes).
 * Messages name the file: "out/x.png: No such file or directory". */
int img_write(const char *path, const uint8_t *rgb, int width, int height, img_error_t *err);
int img_read(const char *path, uint8_t **rgb, int *width, int *height, img_error_t *err);

/* Checksums, zlib convention: start with png_crc32(0, NULL, 0) = 0 and
 * png_adler32(1, NULL, 0) = 1, feed the data in any number of pieces.
 * CRC-32: ISO 3309 / PNG (reflected, polynomial 0xEDB88320), "123456789" ->
 * 0xCBF43926. Adler-32: RFC 1950, "Wikipedia" -> 0x11E60398. */
uint32_t png_crc32(uint32_t crc, const void *data, size_t len);
uint32_t png_adler32(uint32_t adler, const void *data, size_t len);

#endif /* FIXEL_SIM_PNG_H */
