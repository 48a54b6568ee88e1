/*
 * fxl_gpio over libgpiod 2.x, written from the 2.x API documentation
 * (include/gpiod.h of libgpiod 2.0 and later): a chip opens by path only,
 * lines are requested through line settings, a line config and a request
 * config, and the request outlives the chip. This machine has only 1.6
 * packaged, so this file is not compiled in its test suite; keep it small.
 */
#include <dirent.h>
#include <errno.h>
#include <gpiod.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gpio.h"

#ifdef GPIOD_API
#error "gpio_v2.c needs the libgpiod 2.x header; libgpiod 1.x builds port/linux/gpio_v1.c"
#endif

struct fxl_gpio {
    fxl_gpio_head_t h;          /* first */
    struct gpiod_chip *chip;
    struct gpiod_line_request *req[FXL_GPIO_MAX_LINES];
    unsigned int off[FXL_GPIO_MAX_LINES];
};

int fxl_gpio_api(void)
{
    return 2;
}

/* A chip whose label is `label`, among /dev/gpiochip*. */
static struct gpiod_chip *open_by_label(const char *label)
{
    DIR *d = opendir("/dev");
    struct dirent *e;
    struct gpiod_chip *found = NULL;
    char path[300];
    if (!d)
        return NULL;
    while (!found && (e = readdir(d)) != NULL) {
        if (strncmp(e->d_name, "gpiochip", 8) != 0)
            continue;
        snprintf(path, sizeof path, "/dev/%s", e->d_name);
        struct gpiod_chip *c = gpiod_chip_open(path);
        if (!c)
            continue;
        struct gpiod_chip_info *info = gpiod_chip_get_info(c);
        if (info && strcmp(gpiod_chip_info_get_label(info), label) == 0)
            found = c;
        else
            gpiod_chip_close(c);
        if (info)
            gpiod_chip_info_free(info);
    }
    closedir(d);
    if (!found)
        errno = ENOENT;
    return found;
}

fxl_gpio_t *fxl_gpio_open(const char *chip, const char *consumer, char *err, size_t errlen)
{
    fxl_gpio_t *g = fxl_gpio_alloc(sizeof *g, chip, consumer, err, errlen);
    char path[300];
    if (!g)
        return NULL;
    if (chip[0] == '/')
        snprintf(path, sizeof path, "%s", chip);
    else if (fxl_gpio_parse_offset(chip) >= 0)
        snprintf(path, sizeof path, "/dev/gpiochip%s", chip);
    else
        snprintf(path, sizeof path, "/dev/%s", chip);
    g->chip = gpiod_chip_open(path);
    if (!g->chip && chip[0] != '/')
        g->chip = open_by_label(chip);
    return g->chip ? g : fxl_gpio_open_failed(g, chip, err, errlen);
}

int fxl_gpio_request(fxl_gpio_t *g, const char *line, int value, char *err, size_t errlen)
{
    long off = fxl_gpio_parse_offset(line);
    struct gpiod_line_settings *ls = NULL;
    struct gpiod_line_config *lc = NULL;
    struct gpiod_request_config *rc = NULL;
    struct gpiod_line_request *req = NULL;
    unsigned int o;
    int e = 0;

    if (fxl_gpio_check_room(&g->h, line, err, errlen) < 0)
        return -EINVAL;
    if (off < 0) {
        int r = gpiod_chip_get_line_offset_from_name(g->chip, line);
        if (r < 0) {
            fxl_gpio_request_error(err, errlen, g->h.name, line, ENOENT, NULL);
            return -ENOENT;
        }
        off = r;
    }
    o = (unsigned int)off;
    errno = 0;
    ls = gpiod_line_settings_new();
    lc = gpiod_line_config_new();
    rc = gpiod_request_config_new();
    if (ls && lc && rc &&
        gpiod_line_settings_set_direction(ls, GPIOD_LINE_DIRECTION_OUTPUT) == 0 &&
        gpiod_line_settings_set_output_value(ls, value ? GPIOD_LINE_VALUE_ACTIVE
                                                       : GPIOD_LINE_VALUE_INACTIVE) == 0 &&
        gpiod_line_config_add_line_settings(lc, &o, 1, ls) == 0) {
        gpiod_request_config_set_consumer(rc, g->h.consumer);
        req = gpiod_chip_request_lines(g->chip, rc, lc);
    }
    e = errno ? errno : EIO;
    if (ls)
        gpiod_line_settings_free(ls);
    if (lc)
        gpiod_line_config_free(lc);
    if (rc)
        gpiod_request_config_free(rc);
    if (!req) {
        const char *holder = NULL;
        struct gpiod_line_info *info = gpiod_chip_get_line_info(g->chip, o);
        if (info)
            holder = gpiod_line_info_get_consumer(info);
        fxl_gpio_request_error(err, errlen, g->h.name, line, e, holder);
        if (info)
            gpiod_line_info_free(info);
        return -e;
    }
    g->req[g->h.n] = req;
    g->off[g->h.n] = o;
    return g->h.n++;
}

int fxl_gpio_set(fxl_gpio_t *g, int handle, int value)
{
    if (!g || handle < 0 || handle >= g->h.n)
        return -EINVAL;
    if (gpiod_line_request_set_value(g->req[handle], g->off[handle],
                                     value ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE) < 0)
        return errno ? -errno : -EIO;
    return 0;
}

void fxl_gpio_close(fxl_gpio_t *g)
{
    if (!g)
        return;
    for (int i = 0; i < g->h.n; i++)
        gpiod_line_request_release(g->req[i]);
    gpiod_chip_close(g->chip);
    free(g);
}
