/*
 * What gpio_v1.c and gpio_v2.c share: parsing and error messages.
 */
#include <errno.h>
#include <stdio.h>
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
