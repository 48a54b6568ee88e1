/*
 * fxl_gpio over libgpiod 1.x (gpiod.h of 1.6: gpiod_chip_open_lookup,
 * gpiod_chip_get_line / gpiod_chip_find_line, gpiod_line_request_output,
 * gpiod_line_set_value). Closing the chip releases its lines, so the chip
 * stays open as long as the lines are used.
 */
#include <errno.h>
#include <gpiod.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gpio.h"

#ifndef GPIOD_API
#error "gpio_v1.c needs the libgpiod 1.x header; libgpiod 2.x builds port/linux/gpio_v2.c"
#endif

struct fxl_gpio {
    fxl_gpio_head_t h;          /* first */
    struct gpiod_chip *chip;
    struct gpiod_line *lines[FXL_GPIO_MAX_LINES];
};

int fxl_gpio_api(void)
{
    return 1;
}

fxl_gpio_t *fxl_gpio_open(const char *chip, const char *consumer, char *err, size_t errlen)
{
    fxl_gpio_t *g = fxl_gpio_alloc(sizeof *g, chip, consumer, err, errlen);
    if (!g)
        return NULL;
    g->chip = gpiod_chip_open_lookup(chip);
    return g->chip ? g : fxl_gpio_open_failed(g, chip, err, errlen);
}

int fxl_gpio_request(fxl_gpio_t *g, const char *line, int value, char *err, size_t errlen)
{
    long off = fxl_gpio_parse_offset(line);
    struct gpiod_line *l;

    if (fxl_gpio_check_room(&g->h, line, err, errlen) < 0)
        return -EINVAL;
    errno = 0;
    if (off >= 0) {
        if ((unsigned long)off >= gpiod_chip_num_lines(g->chip)) {
            snprintf(err, errlen, "GPIO line %s: %s has %u lines (0..%u)", line, g->h.name,
                     gpiod_chip_num_lines(g->chip), gpiod_chip_num_lines(g->chip) - 1u);
            return -EINVAL;
        }
        l = gpiod_chip_get_line(g->chip, (unsigned)off);
    } else {
        l = gpiod_chip_find_line(g->chip, line);
        if (!l && errno == 0)
            errno = ENOENT;
    }
    if (!l) {
        int e = errno ? errno : ENOENT;
        fxl_gpio_request_error(err, errlen, g->h.name, line, e, NULL);
        return -e;
    }
    if (gpiod_line_request_output(l, g->h.consumer, value ? 1 : 0) < 0) {
        int e = errno ? errno : EIO;
        fxl_gpio_request_error(err, errlen, g->h.name, line, e, gpiod_line_consumer(l));
        return -e;
    }
    g->lines[g->h.n] = l;
    return g->h.n++;
}

int fxl_gpio_set(fxl_gpio_t *g, int handle, int value)
{
    if (!g || handle < 0 || handle >= g->h.n)
        return -EINVAL;
    if (gpiod_line_set_value(g->lines[handle], value ? 1 : 0) < 0)
        return errno ? -errno : -EIO;
    return 0;
}

void fxl_gpio_close(fxl_gpio_t *g)
{
    if (!g)
        return;
    gpiod_chip_close(g->chip);      /* releases the lines */
    free(g);
}
