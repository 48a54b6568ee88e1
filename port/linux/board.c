/*
 * The Linux board (see board.h).
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "board.h"

#define CONSUMER "fixel-panel"

static uint64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (uint64_t)t.tv_sec * 1000000000u + (uint64_t)t.tv_nsec;
}

static int request(fxl_board_t *b, int which, const char *spec, int value, const char *what)
{
    char msg[256];
    if (!spec)
        return 0;
    int h = fxl_gpio_request(b->gpio, spec, value, msg, sizeof msg);
    if (h < 0) {
        snprintf(b->err, sizeof b->err, "%s: %s", what, msg);
        return h;
    }
    b->line[which] = h;
    return 0;
}

/* The transfer thread: sends each job handed over by write_start. */
static void *transfer_thread(void *arg)
{
    fxl_board_t *b = arg;
    char err[sizeof b->err];
    pthread_mutex_lock(&b->lock);
    for (;;) {
        while (!b->job && !b->quit)
            pthread_cond_wait(&b->cond, &b->lock);
        if (b->quit)
            break;
        const uint8_t *d = b->job;
        size_t n = b->job_len;
        pthread_mutex_unlock(&b->lock);
        uint64_t t0 = now_ns();
        err[0] = '\0';
        int rc = fxl_spi_write(&b->spi, d, n, b->hz, err, sizeof err);
        uint64_t dt = now_ns() - t0;
        pthread_mutex_lock(&b->lock);
        b->write_ns += dt;
        b->job_rc = rc;
        if (rc < 0)
            memcpy(b->err, err, sizeof err);
        b->job = NULL;
        pthread_cond_broadcast(&b->cond);
    }
    pthread_mutex_unlock(&b->lock);
    return NULL;
}

static int thread_start(fxl_board_t *b)
{
    if (pthread_mutex_init(&b->lock, NULL) != 0)
        goto fail;
    if (pthread_cond_init(&b->cond, NULL) != 0) {
        pthread_mutex_destroy(&b->lock);
        goto fail;
    }
    if (pthread_create(&b->thread, NULL, transfer_thread, b) != 0) {
        pthread_cond_destroy(&b->cond);
        pthread_mutex_destroy(&b->lock);
        goto fail;
    }
    b->thread_on = 1;
    return 0;
fail:
    snprintf(b->err, sizeof b->err, "cannot start the transfer thread");
    return -EAGAIN;
}

int fxl_board_open(fxl_board_t *b, const fxl_board_cfg_t *c)
{
    int rc;
    memset(b, 0, sizeof *b);
    b->spi.fd = -1;
    for (int i = 0; i < FXL_NLINES; i++)
        b->line[i] = -1;
    b->hz = c->hz;
    b->cmd_hz = c->cmd_hz ? c->cmd_hz : c->hz;
    if (!c->chip || !c->dc) {
        snprintf(b->err, sizeof b->err, "a GPIO chip and a D/C line are needed");
        return -EINVAL;
    }
    if (!c->spi && (!c->sclk || !c->mosi)) {
        snprintf(b->err, sizeof b->err, "bit-banged SPI needs SCLK and MOSI lines");
        return -EINVAL;
    }
    if (c->spi) {
        rc = fxl_spi_open(&b->spi, c->spi, c->mode, c->hz, b->err, sizeof b->err, b->warn,
                          sizeof b->warn);
        if (rc < 0)
            return rc;
        b->use_spi = 1;
    }
    char msg[256];
    b->gpio = fxl_gpio_open(c->chip, CONSUMER, msg, sizeof msg);
    if (!b->gpio) {
        snprintf(b->err, sizeof b->err, "%s", msg);
        fxl_board_close(b);
        return -ENODEV;
    }
    rc = request(b, FXL_DC, c->dc, 1, "D/C");
    if (rc == 0)
        rc = request(b, FXL_RST, c->rst, 1, "reset");
    if (rc == 0)
        rc = request(b, FXL_BL, c->bl, 0, "backlight");
    if (rc == 0 && !c->spi) {
        rc = request(b, FXL_CS, c->cs, 1, "CS");
        if (rc == 0)
            rc = request(b, FXL_SCLK, c->sclk, 0, "SCLK");
        if (rc == 0)
            rc = request(b, FXL_MOSI, c->mosi, 0, "MOSI");
    }
    if (rc == 0 && c->spi && !c->sync)
        rc = thread_start(b);
    if (rc < 0)
        fxl_board_close(b);
    return rc;
}

void fxl_board_close(fxl_board_t *b)
{
    if (b->thread_on) {
        pthread_mutex_lock(&b->lock);
        b->quit = 1;
        pthread_cond_broadcast(&b->cond);
        pthread_mutex_unlock(&b->lock);
        pthread_join(b->thread, NULL);
        pthread_cond_destroy(&b->cond);
        pthread_mutex_destroy(&b->lock);
        b->thread_on = 0;
    }
    fxl_spi_close(&b->spi);
    fxl_gpio_close(b->gpio);
    b->gpio = NULL;
}

static int set(fxl_board_t *b, int which, int v)
{
    int rc = fxl_gpio_set(b->gpio, b->line[which], v);
    if (rc < 0)
        snprintf(b->err, sizeof b->err, "setting GPIO line %d: %s", which, strerror(-rc));
    return rc;
}

/* SPI mode 0, most significant bit first: data valid on the rising edge. */
static int bitbang(fxl_board_t *b, const uint8_t *d, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        for (int bit = 7; bit >= 0; bit--) {
            int v = (d[i] >> bit) & 1;
            int rc = 0;
            if (v != b->mosi_level) {
                rc = set(b, FXL_MOSI, v);
                b->mosi_level = v;
            }
            if (rc == 0)
                rc = set(b, FXL_SCLK, 1);
            if (rc == 0)
                rc = set(b, FXL_SCLK, 0);
            if (rc < 0)
                return rc;
        }
    }
    return 0;
}

static int io_write(void *ctx, const uint8_t *data, size_t n, int pixels)
{
    fxl_board_t *b = ctx;
    uint64_t t0 = now_ns();
    int rc;
    if (b->use_spi)
        rc = fxl_spi_write(&b->spi, data, n, pixels ? b->hz : b->cmd_hz, b->err, sizeof b->err);
    else
        rc = bitbang(b, data, n);
    uint64_t dt = now_ns() - t0;
    b->write_ns += dt;
    b->sync_ns += dt;
    return rc;
}

static int io_write_start(void *ctx, const uint8_t *data, size_t n)
{
    fxl_board_t *b = ctx;
    pthread_mutex_lock(&b->lock);
    int busy = b->job != NULL;
    if (!busy) {
        b->job = data;
        b->job_len = n;
        b->job_rc = 0;
        pthread_cond_broadcast(&b->cond);
    }
    pthread_mutex_unlock(&b->lock);
    return busy ? -EBUSY : 0;
}

static int io_write_wait(void *ctx)
{
    fxl_board_t *b = ctx;
    uint64_t t0 = now_ns();
    pthread_mutex_lock(&b->lock);
    while (b->job)
        pthread_cond_wait(&b->cond, &b->lock);
    int rc = b->job_rc;
    b->job_rc = 0;
    pthread_mutex_unlock(&b->lock);
    b->wait_ns += now_ns() - t0;
    return rc;
}

static int io_set_line(void *ctx, fx_panel_line_t line, int level)
{
    fxl_board_t *b = ctx;
    int which = line == FX_PANEL_DC ? FXL_DC : line == FX_PANEL_RST ? FXL_RST
              : line == FX_PANEL_BL ? FXL_BL : FXL_CS;
    if (b->line[which] < 0)
        return -ENODEV;
    return set(b, which, level);
}

static void io_delay_ms(void *ctx, unsigned ms)
{
    (void)ctx;
    struct timespec t = {.tv_sec = ms / 1000u, .tv_nsec = (long)(ms % 1000u) * 1000000L};
    while (nanosleep(&t, &t) < 0 && errno == EINTR)
        ;
}

const fx_panel_io_t fxl_board_io = {
    .write = io_write,
    .set_line = io_set_line,
    .delay_ms = io_delay_ms,
};

const fx_panel_io_t fxl_board_io_async = {
    .write = io_write,
    .write_start = io_write_start,
    .write_wait = io_write_wait,
    .set_line = io_set_line,
    .delay_ms = io_delay_ms,
};

const fx_panel_io_t *fxl_board_io_for(const fxl_board_t *b)
{
    return b->thread_on ? &fxl_board_io_async : &fxl_board_io;
}
