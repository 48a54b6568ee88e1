/*
 * A Linux board for the panel driver: an fx_panel_io_t over spidev (data)
 * and libgpiod (D/C, reset, backlight), or over libgpiod alone with the
 * SPI clock and data bit-banged (SCLK, MOSI and an optional CS line), for
 * boards whose SPI controller is not available. Bit-banging costs a GPIO
 * ioctl per clock edge: roughly 0.1 to 0.5 Mbit/s, seconds per frame.
 */
#ifndef FIXEL_PORT_LINUX_BOARD_H
#define FIXEL_PORT_LINUX_BOARD_H

#include <pthread.h>
#include <stdint.h>

#include "../panel/panel.h"
#include "gpio.h"
#include "spidev.h"

typedef struct fxl_board_cfg {
    const char *spi;            /* /dev/spidevB.C; NULL: bit-banged over GPIO */
    const char *chip;           /* GPIO chip: path, name, number or label */
    const char *dc, *rst, *bl;  /* lines: offset or name; rst, bl may be NULL */
    const char *cs;             /* GPIO chip select (bit-banged only; optional) */
    const char *sclk, *mosi;    /* bit-banged only */
    int mode;                   /* SPI mode 0..3 (spidev) */
    uint32_t hz;                /* pixel clock */
    uint32_t cmd_hz;            /* commands and parameters */
    int sync;                   /* 1: no transfer thread (spidev pixel data sent in the caller) */
} fxl_board_cfg_t;

enum { FXL_DC, FXL_RST, FXL_BL, FXL_CS, FXL_SCLK, FXL_MOSI, FXL_NLINES };

typedef struct fxl_board {
    fxl_spi_t spi;
    int use_spi;
    fxl_gpio_t *gpio;
    int line[FXL_NLINES];       /* gpio handles, -1 = none */
    int mosi_level;             /* bit-banged: the MOSI level last set */
    uint32_t hz, cmd_hz;
    uint64_t write_ns;          /* time the bus was busy (the transfer time) */
    uint64_t wait_ns;           /* time the caller waited for the transfer thread */
    uint64_t sync_ns;           /* time the caller spent in synchronous writes */
    /* the transfer thread (spidev, unless cfg.sync): write_start hands it
     * one buffer, write_wait waits until it is sent */
    int thread_on;
    pthread_t thread;
    pthread_mutex_t lock;
    pthread_cond_t cond;
    const uint8_t *job;         /* the buffer being sent, NULL when idle */
    size_t job_len;
    int job_rc;                 /* its result */
    int quit;
    char err[320];              /* the last error */
    char warn[160];             /* a warning from opening (SPI mode refused) */
} fxl_board_t;

int fxl_board_open(fxl_board_t *b, const fxl_board_cfg_t *cfg);
void fxl_board_close(fxl_board_t *b);

/* ctx = the fxl_board_t. fxl_board_io_for(b) is fxl_board_io_async
 * (pixel data sent by the transfer thread while the renderer draws the
 * next band) when the board has the thread, else fxl_board_io. */
extern const fx_panel_io_t fxl_board_io;
extern const fx_panel_io_t fxl_board_io_async;
const fx_panel_io_t *fxl_board_io_for(const fxl_board_t *b);

#endif
