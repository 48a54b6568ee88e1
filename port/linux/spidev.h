/*
 * SPI through the kernel's spidev (/dev/spidevB.C): mode and clock set
 * once, each write sent as messages of at most `bufsiz` bytes (the spidev
 * module parameter, /sys/module/spidev/parameters/bufsiz, 4096 when it
 * cannot be read), each at its own clock (commands slower than pixels).
 */
#ifndef FIXEL_PORT_LINUX_SPIDEV_H
#define FIXEL_PORT_LINUX_SPIDEV_H

#include <stddef.h>
#include <stdint.h>

#define FXL_SPI_BUFSIZ_PATH "/sys/module/spidev/parameters/bufsiz"
#define FXL_SPI_BUFSIZ_DEFAULT 4096u

typedef struct fxl_spi {
    int fd;
    size_t bufsiz;              /* bytes per message */
    char path[64];
    uint64_t bytes, messages;   /* sent so far */
} fxl_spi_t;

/* Open and configure. mode 0..3; hz the default (pixel) clock. Returns 0
 * or -errno with a message naming the device and what to check. A mode
 * the controller refuses (EINVAL) is a warning in `warn`, not an error. */
int fxl_spi_open(fxl_spi_t *s, const char *path, int mode, uint32_t hz, char *err, size_t errlen,
                 char *warn, size_t warnlen);

/* Send n bytes at hz, in messages of at most bufsiz. 0 or -errno (err
 * says which message failed). */
int fxl_spi_write(fxl_spi_t *s, const uint8_t *data, size_t n, uint32_t hz, char *err,
                  size_t errlen);

void fxl_spi_close(fxl_spi_t *s);

/* The spidev message limit read from `path` (FXL_SPI_BUFSIZ_PATH):
 * FXL_SPI_BUFSIZ_DEFAULT when unreadable or not a positive number. */
size_t fxl_spi_read_bufsiz(const char *path);

#endif
