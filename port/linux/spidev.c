/*
 * spidev transport (see spidev.h). The ioctls are those of
 * include/uapi/linux/spi/spidev.h: SPI_IOC_WR_MODE, SPI_IOC_WR_BITS_PER_WORD,
 * SPI_IOC_WR_MAX_SPEED_HZ, SPI_IOC_MESSAGE(1).
 */
#include <errno.h>
#include <fcntl.h>
#include <linux/spi/spidev.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include "spidev.h"

size_t fxl_spi_read_bufsiz(const char *path)
{
    char buf[32];
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return FXL_SPI_BUFSIZ_DEFAULT;
    ssize_t n = read(fd, buf, sizeof buf - 1);
    close(fd);
    if (n <= 0)
        return FXL_SPI_BUFSIZ_DEFAULT;
    size_t v = 0;
    ssize_t i = 0;
    for (; i < n && buf[i] >= '0' && buf[i] <= '9' && v < 100000000u; i++)
        v = v * 10u + (size_t)(buf[i] - '0');
    if (i == 0 || (i < n && buf[i] != '\n') || v == 0)
        return FXL_SPI_BUFSIZ_DEFAULT;
    return v;
}

int fxl_spi_open(fxl_spi_t *s, const char *path, int mode, uint32_t hz, char *err, size_t errlen,
                 char *warn, size_t warnlen)
{
    uint8_t m = (uint8_t)(mode & 3), bits = 8;
    memset(s, 0, sizeof *s);
    s->fd = -1;
    if (warn && warnlen)
        warn[0] = '\0';
    snprintf(s->path, sizeof s->path, "%s", path);
    int fd = open(path, O_RDWR | O_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        if (e == ENOENT)
            snprintf(err, errlen,
                     "%s: %s (enable SPI: dtparam=spi=on in /boot/firmware/config.txt, or "
                     "raspi-config, then reboot; 'ls /dev/spidev*' lists the devices)",
                     path, strerror(e));
        else if (e == EACCES || e == EPERM)
            snprintf(err, errlen, "%s: %s (add the user to the 'spi' group, or run as root)", path,
                     strerror(e));
        else
            snprintf(err, errlen, "%s: %s", path, strerror(e));
        return -e;
    }
    s->fd = fd;
    if (ioctl(fd, SPI_IOC_WR_MODE, &m) < 0) {
        int e = errno;
        if (e != EINVAL) {
            snprintf(err, errlen, "%s: setting SPI mode %d: %s", path, mode, strerror(e));
            fxl_spi_close(s);
            return -e;
        }
        if (warn)
            snprintf(warn, warnlen, "%s: the controller refuses SPI mode %d, keeping its own",
                     path, mode);
    }
    if (ioctl(fd, SPI_IOC_WR_BITS_PER_WORD, &bits) < 0 ||
        ioctl(fd, SPI_IOC_WR_MAX_SPEED_HZ, &hz) < 0) {
        int e = errno;
        snprintf(err, errlen, "%s: setting 8 bits per word at %lu Hz: %s", path, (unsigned long)hz,
                 strerror(e));
        fxl_spi_close(s);
        return -e;
    }
    s->bufsiz = fxl_spi_read_bufsiz(FXL_SPI_BUFSIZ_PATH);
    return 0;
}

int fxl_spi_write(fxl_spi_t *s, const uint8_t *data, size_t n, uint32_t hz, char *err,
                  size_t errlen)
{
    while (n) {
        size_t k = n < s->bufsiz ? n : s->bufsiz;
        struct spi_ioc_transfer x;
        memset(&x, 0, sizeof x);
        x.tx_buf = (uint64_t)(uintptr_t)data;
        x.len = (uint32_t)k;
        x.speed_hz = hz;
        x.bits_per_word = 8;
        if (ioctl(s->fd, SPI_IOC_MESSAGE(1), &x) < 0) {
            int e = errno;
            snprintf(err, errlen, "%s: SPI transfer of %zu bytes failed: %s%s", s->path, k,
                     strerror(e),
                     e == EMSGSIZE ? " (more than spidev.bufsiz; set spidev.bufsiz= on the kernel "
                                     "command line)" : "");
            return -e;
        }
        s->bytes += k;
        s->messages++;
        data += k;
        n -= k;
    }
    return 0;
}

void fxl_spi_close(fxl_spi_t *s)
{
    if (s->fd >= 0)
        close(s->fd);
    s->fd = -1;
}
