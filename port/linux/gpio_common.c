/*
 * What gpio_v1.c and gpio_v2.c share: parsing and error messages.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gpio.h"

long fxl_gpio_parse_offset(const char *s)
{
    long v = 0;
    if (!s || !*s)
        return -1;
    for (; *s; s++) {
        if (*s < '0' || *s > '9' || v > 100000)
            return -1;
        v = v * 10 + (*s - '0');
    }
    return v;
}

void fxl_gpio_open_error(char *err, size_t errlen, const char *chip, int e)
{
    if (e == EACCES || e == EPERM)
        snprintf(err, errlen,
                 "GPIO chip '%s': %s (add the user to the 'gpio' group, or run as root)", chip,
                 strerror(e));
    else
        snprintf(err, errlen,
                 "GPIO chip '%s': %s (give a path, name, number or label; 'gpiodetect' lists "
                 "them; a Raspberry Pi 5 has its header pins on label pinctrl-rp1)",
                 chip, strerror(e));
}

void fxl_gpio_request_error(char *err, size_t errlen, const char *chip, const char *line, int e,
                            const char *holder)
{
    if (e == EBUSY)
        snprintf(err, errlen,
                 "GPIO line %s on %s is in use%s%s%s (another program, a driver or a "
                 "device-tree overlay holds it; 'gpioinfo' shows the consumer)",
                 line, chip, holder ? " by '" : "", holder ? holder : "", holder ? "'" : "");
    else if (e == ENOENT)
        snprintf(err, errlen, "GPIO line %s: no line of that name on %s ('gpioinfo' lists them)",
                 line, chip);
    else
        snprintf(err, errlen, "GPIO line %s on %s: %s", line, chip, strerror(e));
}

void *fxl_gpio_alloc(size_t size, const char *chip, const char *consumer, char *err, size_t errlen)
{
    fxl_gpio_head_t *h = calloc(1, size);
    if (!h) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    snprintf(h->consumer, sizeof h->consumer, "%s", consumer);
    snprintf(h->name, sizeof h->name, "%s", chip);
    errno = 0;
    return h;
}

void *fxl_gpio_open_failed(void *g, const char *chip, char *err, size_t errlen)
{
    fxl_gpio_open_error(err, errlen, chip, errno ? errno : ENOENT);
    free(g);
    return NULL;
}

int fxl_gpio_check_room(const fxl_gpio_head_t *h, const char *line, char *err, size_t errlen)
{
    if (h->n < FXL_GPIO_MAX_LINES)
        return 0;
    snprintf(err, errlen, "GPIO line %s: more than %d lines", line, FXL_GPIO_MAX_LINES);
    return -EINVAL;
}
