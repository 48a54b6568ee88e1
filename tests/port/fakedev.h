/*
 * A fake kernel for the Linux port's tests: the port's own code and the
 * real libgpiod (linked statically) make their open, ioctl, read, lstat,
 * ... calls as on a board; the link wraps them (-Wl,--wrap=, see
 * port/port.mk) and these answer for /dev/spidev0.0, /dev/gpiochip0 and
 * their sysfs files. The GPIO lines wired to a panel (D/C, reset, CS,
 * SCLK, MOSI) drive the simulated panel: spidev messages arrive with CS
 * low, bit-banged bytes are decoded from the SCLK rising edges.
 */
#ifndef FIXEL_TESTS_FAKEDEV_H
#define FIXEL_TESTS_FAKEDEV_H

#include <stddef.h>
#include <stdint.h>

#include "../../sim/panel.h"

#define FAKE_NLINES 32

typedef struct fake_dev {
    int active;                 /* 0: every call goes to the real system */
    /* spidev */
    int spi_present, spi_eacces, spi_refuse_mode;
    char bufsiz_text[32];       /* sysfs bufsiz contents; "" = no such file */
    size_t bufsiz;              /* messages above fail with EMSGSIZE */
    int fail_message;           /* > 0: that message (1-based) fails with EIO */
    uint64_t messages, max_len, spi_bytes;
    uint32_t mode_set, hz_set;
    uint64_t cmd_msgs_slow, cmd_msgs_fast; /* messages with D/C low... at cmd_hz or not */
    uint32_t cmd_hz;            /* the clock expected for D/C-low messages */
    /* GPIO */
    int chip_present;
    uint32_t in_use;            /* lines held by "the kernel" (consumer "spi0 CS0") */
    uint32_t requested;         /* lines requested through a handle */
    int level[FAKE_NLINES];
    int dc, rst, cs, sclk, mosi, bl; /* line offsets wired to the panel, -1 = none */
    uint64_t line_sets;         /* SET_LINE_VALUES calls */
    int bits, byte;             /* bit-banged shift register */
    int open_fds;               /* fake descriptors still open */
    sim_panel_t *panel;
} fake_dev_t;

extern fake_dev_t fake;

/* Everything present, nothing in use, panel wired to D/C 25, RST 27, BL 18
 * (and CS 8, SCLK 11, MOSI 10 for bit-banging). */
void fake_reset(sim_panel_t *panel);

#endif
