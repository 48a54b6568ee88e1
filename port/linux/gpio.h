/*
 * GPIO output lines through libgpiod, one interface over its two APIs:
 * gpio_v1.c (libgpiod 1.x: Debian 12, Raspberry Pi OS bookworm) and
 * gpio_v2.c (libgpiod 2.x); port/port.mk picks one from the major number
 * of `pkg-config --modversion libgpiod`.
 *
 * A chip is named by path (/dev/gpiochip0), name (gpiochip0), number (0)
 * or label (pinctrl-bcm2835, pinctrl-rp1); a line by offset (25) or by
 * name (GPIO25). Lines are requested once, as outputs, and held until
 * fxl_gpio_close. Errors: NULL / negative errno, with a message in err
 * that names the chip or line and what to check.
 */
#ifndef FIXEL_PORT_LINUX_GPIO_H
#define FIXEL_PORT_LINUX_GPIO_H

#include <stddef.h>

#define FXL_GPIO_MAX_LINES 8

typedef struct fxl_gpio fxl_gpio_t;

fxl_gpio_t *fxl_gpio_open(const char *chip, const char *consumer, char *err, size_t errlen);

/* Request `line` as an output at `value`; returns a handle >= 0. */
int fxl_gpio_request(fxl_gpio_t *g, const char *line, int value, char *err, size_t errlen);

/* Set a requested line: 0 or -errno. */
int fxl_gpio_set(fxl_gpio_t *g, int handle, int value);

/* Release every line and close the chip (NULL is fine). */
void fxl_gpio_close(fxl_gpio_t *g);

/* Which API this build uses: 1 or 2. */
int fxl_gpio_api(void);

/* ---- shared by gpio_v1.c and gpio_v2.c (gpio_common.c) ---- */

/* The first member of both backends' struct fxl_gpio. */
typedef struct fxl_gpio_head {
    int n;                      /* lines requested */
    char consumer[32];
    char name[64];              /* the chip as the user named it */
} fxl_gpio_head_t;

/* calloc an fxl_gpio of `size` bytes and fill its head; NULL (message in
 * err) when out of memory. */
void *fxl_gpio_alloc(size_t size, const char *chip, const char *consumer, char *err, size_t errlen);
/* The chip did not open (errno says why): message in err, g freed, NULL. */
void *fxl_gpio_open_failed(void *g, const char *chip, char *err, size_t errlen);
/* -EINVAL (message in err) when no more lines can be requested, else 0. */
int fxl_gpio_check_room(const fxl_gpio_head_t *h, const char *line, char *err, size_t errlen);

/* "25" -> 25, else -1 (a line name). */
long fxl_gpio_parse_offset(const char *s);

/* The message for a failed line request (errno e). */
void fxl_gpio_request_error(char *err, size_t errlen, const char *chip, const char *line, int e,
                            const char *holder);
/* The message for a chip that did not open (errno e). */
void fxl_gpio_open_error(char *err, size_t errlen, const char *chip, int e);

#endif
