/*
 * The fake kernel (see fakedev.h). Descriptors >= FAKE_FD0 are fake.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <linux/gpio.h>
#include <linux/spi/spidev.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <time.h>
#include <unistd.h>

#include "fakedev.h"

#define FAKE_FD0 900
#define FAKE_NFD 32
#define SPI_PATH "/dev/spidev0.0"
#define BUFSIZ_PATH "/sys/module/spidev/parameters/bufsiz"
#define CHIP_PATH "/dev/gpiochip0"
#define CHIP_SYSFS "/sys/bus/gpio/devices/gpiochip0/dev"
#define CHIP_DEV "254:0\n"

int __real_open(const char *path, int flags, ...);
int __real_close(int fd);
ssize_t __real_read(int fd, void *buf, size_t n);
int __real_ioctl(int fd, unsigned long req, ...);
int __real_lstat(const char *path, struct stat *st);
int __real_stat(const char *path, struct stat *st);
int __real_access(const char *path, int mode);
int __real_scandir(const char *dir, struct dirent ***list, int (*filter)(const struct dirent *),
                   int (*compar)(const struct dirent **, const struct dirent **));
int __real_nanosleep(const struct timespec *req, struct timespec *rem);

/* the wrappers, declared for -Wmissing-prototypes */
int __wrap_open(const char *path, int flags, ...);
int __wrap_close(int fd);
ssize_t __wrap_read(int fd, void *buf, size_t n);
int __wrap_ioctl(int fd, unsigned long req, ...);
int __wrap_lstat(const char *path, struct stat *st);
int __wrap_stat(const char *path, struct stat *st);
int __wrap_access(const char *path, int mode);
int __wrap_scandir(const char *dir, struct dirent ***list, int (*filter)(const struct dirent *),
                   int (*compar)(const struct dirent **, const struct dirent **));
int __wrap_nanosleep(const struct timespec *req, struct timespec *rem);

fake_dev_t fake;

enum { FD_FREE, FD_SPI, FD_BUFSIZ, FD_CHIP, FD_SYSDEV, FD_HANDLE };
static struct {
    int kind;
    size_t pos;                 /* read position (sysfs files) */
    uint32_t lines[GPIOHANDLES_MAX]; /* handle: its offsets */
    uint32_t nlines;
} fds[FAKE_NFD];

void fake_reset(sim_panel_t *panel)
{
    for (int i = 0; i < FAKE_NFD; i++)
        if (fds[i].kind != FD_FREE)
            fds[i].kind = FD_FREE;
    memset(&fake, 0, sizeof fake);
    fake.active = 1;
    fake.spi_present = 1;
    fake.chip_present = 1;
    snprintf(fake.bufsiz_text, sizeof fake.bufsiz_text, "4096\n");
    fake.bufsiz = 4096;
    fake.dc = 25;
    fake.rst = 27;
    fake.bl = 18;
    fake.cs = 8;
    fake.sclk = 11;
    fake.mosi = 10;
    for (int i = 0; i < FAKE_NLINES; i++)
        fake.level[i] = 0;
    fake.level[fake.cs] = 1;
    fake.panel = panel;
}

static int new_fd(int kind)
{
    for (int i = 0; i < FAKE_NFD; i++) {
        if (fds[i].kind == FD_FREE) {
            memset(&fds[i], 0, sizeof fds[i]);
            fds[i].kind = kind;
            fake.open_fds++;
            return FAKE_FD0 + i;
        }
    }
    errno = EMFILE;
    return -1;
}

static int fd_kind(int fd)
{
    if (!fake.active || fd < FAKE_FD0 || fd >= FAKE_FD0 + FAKE_NFD)
        return -1;
    return fds[fd - FAKE_FD0].kind;
}

int __wrap_open(const char *path, int flags, ...)
{
    va_list ap;
    va_start(ap, flags);
    mode_t mode = (flags & O_CREAT) ? (mode_t)va_arg(ap, int) : 0;
    va_end(ap);
    if (!fake.active)
        return __real_open(path, flags, mode);
    if (!strcmp(path, SPI_PATH)) {
        if (!fake.spi_present) {
            errno = ENOENT;
            return -1;
        }
        if (fake.spi_eacces) {
            errno = EACCES;
            return -1;
        }
        return new_fd(FD_SPI);
    }
    if (!strcmp(path, BUFSIZ_PATH)) {
        if (!fake.bufsiz_text[0]) {
            errno = ENOENT;
            return -1;
        }
        return new_fd(FD_BUFSIZ);
    }
    if (!strcmp(path, CHIP_PATH) || !strcmp(path, CHIP_SYSFS)) {
        if (!fake.chip_present) {
            errno = ENOENT;
            return -1;
        }
        return new_fd(path[1] == 'd' ? FD_CHIP : FD_SYSDEV);
    }
    if (!strncmp(path, "/dev/gpiochip", 13) || !strncmp(path, "/dev/spidev", 11) ||
        !strncmp(path, "/sys/bus/gpio/", 14)) {
        errno = ENOENT;         /* no other chip or SPI device on this board */
        return -1;
    }
    return __real_open(path, flags, mode);
}

int __wrap_close(int fd)
{
    int k = fd_kind(fd);
    if (k < 0)
        return __real_close(fd);
    if (k == FD_FREE) {
        errno = EBADF;
        return -1;
    }
    if (k == FD_HANDLE)
        for (uint32_t i = 0; i < fds[fd - FAKE_FD0].nlines; i++)
            fake.requested &= ~(1u << fds[fd - FAKE_FD0].lines[i]);
    fds[fd - FAKE_FD0].kind = FD_FREE;
    fake.open_fds--;
    return 0;
}

ssize_t __wrap_read(int fd, void *buf, size_t n)
{
    int k = fd_kind(fd);
    if (k < 0)
        return __real_read(fd, buf, n);
    const char *text = k == FD_BUFSIZ ? fake.bufsiz_text : k == FD_SYSDEV ? CHIP_DEV : NULL;
    if (!text) {
        errno = EINVAL;
        return -1;
    }
    size_t len = strlen(text), pos = fds[fd - FAKE_FD0].pos;
    size_t m = pos >= len ? 0 : len - pos < n ? len - pos : n;
    memcpy(buf, text + pos, m);
    fds[fd - FAKE_FD0].pos += m;
    return (ssize_t)m;
}

static int fake_chr(const char *path, struct stat *st)
{
    if (!fake.active || strcmp(path, CHIP_PATH) != 0)
        return 1;
    if (!fake.chip_present) {
        errno = ENOENT;
        return -1;
    }
    memset(st, 0, sizeof *st);
    st->st_mode = S_IFCHR | 0600;
    st->st_rdev = makedev(254, 0);
    return 0;
}

int __wrap_lstat(const char *path, struct stat *st)
{
    int r = fake_chr(path, st);
    return r <= 0 ? r : __real_lstat(path, st);
}

int __wrap_stat(const char *path, struct stat *st)
{
    int r = fake_chr(path, st);
    return r <= 0 ? r : __real_stat(path, st);
}

int __wrap_access(const char *path, int mode)
{
    if (fake.active && !strcmp(path, CHIP_SYSFS))
        return fake.chip_present ? 0 : (errno = ENOENT, -1);
    return __real_access(path, mode);
}

int __wrap_scandir(const char *dir, struct dirent ***list, int (*filter)(const struct dirent *),
                   int (*compar)(const struct dirent **, const struct dirent **))
{
    if (!fake.active || strcmp(dir, "/dev") != 0)
        return __real_scandir(dir, list, filter, compar);
    *list = NULL;
    if (!fake.chip_present)
        return 0;
    struct dirent *e = calloc(1, sizeof *e);
    struct dirent **l = malloc(sizeof *l);
    if (!e || !l) {
        free(e);
        free(l);
        errno = ENOMEM;
        return -1;
    }
    snprintf(e->d_name, sizeof e->d_name, "gpiochip0");
    if (filter && !filter(e)) {
        free(e);
        free(l);
        return 0;
    }
    l[0] = e;
    *list = l;
    return 1;
}

int __wrap_nanosleep(const struct timespec *req, struct timespec *rem)
{
    if (fake.active && fake.panel) {
        sim_panel_advance_us(fake.panel, (uint64_t)req->tv_sec * 1000000u +
                                             (uint64_t)req->tv_nsec / 1000u);
        return 0;
    }
    return __real_nanosleep(req, rem);
}

/* A line changes level: what the wired panel sees. */
static void line_set(uint32_t off, int v)
{
    int old = fake.level[off];
    fake.level[off] = v;
    sim_panel_t *p = fake.panel;
    if (!p)
        return;
    if ((int)off == fake.dc)
        sim_panel_set_dc(p, v);
    else if ((int)off == fake.rst)
        sim_panel_set_rst(p, v);
    else if ((int)off == fake.cs) {
        sim_panel_set_cs(p, v);
        fake.bits = 0;          /* CS high resets the shift register */
    } else if ((int)off == fake.sclk && v && !old) {
        /* mode 0: MOSI sampled on the rising edge, MSB first */
        fake.byte = (fake.byte << 1 | fake.level[fake.mosi]) & 0xFF;
        if (++fake.bits == 8) {
            uint8_t b = (uint8_t)fake.byte;
            fake.bits = 0;
            sim_panel_write(p, &b, 1);
        }
    }
}

static int chip_ioctl(unsigned long req, void *arg)
{
    if (req == GPIO_GET_CHIPINFO_IOCTL) {
        struct gpiochip_info *ci = arg;
        memset(ci, 0, sizeof *ci);
        snprintf(ci->name, sizeof ci->name, "gpiochip0");
        snprintf(ci->label, sizeof ci->label, "pinctrl-test");
        ci->lines = FAKE_NLINES;
        return 0;
    }
    if (req == GPIO_GET_LINEINFO_IOCTL) {
        struct gpioline_info *li = arg;
        uint32_t off = li->line_offset;
        if (off >= FAKE_NLINES) {
            errno = EINVAL;
            return -1;
        }
        memset(li, 0, sizeof *li);
        li->line_offset = off;
        snprintf(li->name, sizeof li->name, "GPIO%u", off);
        if (fake.in_use & (1u << off)) {
            li->flags = GPIOLINE_FLAG_KERNEL;
            snprintf(li->consumer, sizeof li->consumer, "spi0 CS0");
        } else if (fake.requested & (1u << off)) {
            li->flags = GPIOLINE_FLAG_KERNEL | GPIOLINE_FLAG_IS_OUT;
            snprintf(li->consumer, sizeof li->consumer, "fixel-panel");
        }
        return 0;
    }
    if (req == GPIO_GET_LINEHANDLE_IOCTL) {
        struct gpiohandle_request *hr = arg;
        if (hr->lines < 1 || hr->lines > GPIOHANDLES_MAX) {
            errno = EINVAL;
            return -1;
        }
        for (uint32_t i = 0; i < hr->lines; i++) {
            uint32_t off = hr->lineoffsets[i];
            if (off >= FAKE_NLINES) {
                errno = EINVAL;
                return -1;
            }
            if ((fake.in_use | fake.requested) & (1u << off)) {
                errno = EBUSY;
                return -1;
            }
        }
        int fd = new_fd(FD_HANDLE);
        if (fd < 0)
            return -1;
        fds[fd - FAKE_FD0].nlines = hr->lines;
        for (uint32_t i = 0; i < hr->lines; i++) {
            fds[fd - FAKE_FD0].lines[i] = hr->lineoffsets[i];
            fake.requested |= 1u << hr->lineoffsets[i];
            if (hr->flags & GPIOHANDLE_REQUEST_OUTPUT)
                line_set(hr->lineoffsets[i], hr->default_values[i] != 0);
        }
        hr->fd = fd;
        return 0;
    }
    errno = ENOTTY;
    return -1;
}

static int spi_ioctl(unsigned long req, void *arg)
{
    if (req == SPI_IOC_WR_MODE) {
        if (fake.spi_refuse_mode) {
            errno = EINVAL;
            return -1;
        }
        fake.mode_set = *(uint8_t *)arg;
        return 0;
    }
    if (req == SPI_IOC_WR_BITS_PER_WORD)
        return *(uint8_t *)arg == 8 ? 0 : (errno = EINVAL, -1);
    if (req == SPI_IOC_WR_MAX_SPEED_HZ) {
        fake.hz_set = *(uint32_t *)arg;
        return 0;
    }
    if (req == SPI_IOC_MESSAGE(1)) {
        const struct spi_ioc_transfer *x = arg;
        fake.messages++;
        if (fake.fail_message && fake.messages == (uint64_t)fake.fail_message) {
            errno = EIO;
            return -1;
        }
        if (x->len > fake.bufsiz) {
            errno = EMSGSIZE;
            return -1;
        }
        if (x->len > fake.max_len)
            fake.max_len = x->len;
        if (!fake.level[fake.dc]) {
            if (x->speed_hz == fake.cmd_hz)
                fake.cmd_msgs_slow++;
            else
                fake.cmd_msgs_fast++;
        }
        fake.spi_bytes += x->len;
        if (fake.panel) {
            /* spidev asserts the hardware CS for the message and releases it after */
            sim_panel_set_cs(fake.panel, 0);
            sim_panel_write(fake.panel, (const uint8_t *)(uintptr_t)x->tx_buf, x->len);
            sim_panel_set_cs(fake.panel, 1);
        }
        return (int)x->len;
    }
    errno = EINVAL;
    return -1;
}

int __wrap_ioctl(int fd, unsigned long req, ...)
{
    va_list ap;
    va_start(ap, req);
    void *arg = va_arg(ap, void *);
    va_end(ap);
    int k = fd_kind(fd);
    if (k < 0)
        return __real_ioctl(fd, req, arg);
    switch (k) {
    case FD_SPI: return spi_ioctl(req, arg);
    case FD_CHIP: return chip_ioctl(req, arg);
    case FD_HANDLE:
        if (req == GPIOHANDLE_SET_LINE_VALUES_IOCTL) {
            const struct gpiohandle_data *d = arg;
            fake.line_sets++;
            for (uint32_t i = 0; i < fds[fd - FAKE_FD0].nlines; i++)
                if (fake.level[fds[fd - FAKE_FD0].lines[i]] != (d->values[i] != 0))
                    line_set(fds[fd - FAKE_FD0].lines[i], d->values[i] != 0);
            return 0;
        }
        if (req == GPIOHANDLE_GET_LINE_VALUES_IOCTL) {
            struct gpiohandle_data *d = arg;
            for (uint32_t i = 0; i < fds[fd - FAKE_FD0].nlines; i++)
                d->values[i] = (uint8_t)fake.level[fds[fd - FAKE_FD0].lines[i]];
            return 0;
        }
        break;
    default: break;
    }
    errno = ENOTTY;
    return -1;
}
