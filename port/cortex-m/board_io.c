/*
 * The panel driver's bus over the board interface (board.h).
 */
#include "board.h"

static int io_write(void *ctx, const uint8_t *data, size_t n, int pixels)
{
    (void)ctx, (void)pixels;    /* one clock: set it for the pixels in fx_board_init */
    return fx_board_spi_write(data, n);
}

static int io_start(void *ctx, const uint8_t *data, size_t n)
{
    (void)ctx;
    return fx_board_spi_dma_start(data, n);
}

static int io_wait(void *ctx)
{
    (void)ctx;
    return fx_board_spi_dma_wait();
}

static int io_set_line(void *ctx, fx_panel_line_t line, int level)
{
    (void)ctx;
    return fx_board_gpio_set(line, level);
}

static void io_delay(void *ctx, unsigned ms)
{
    (void)ctx;
    fx_board_delay_ms(ms);
}

const fx_panel_io_t fx_board_io = {
    .write = io_write,
    .set_line = io_set_line,
    .delay_ms = io_delay,
};

const fx_panel_io_t fx_board_io_dma = {
    .write = io_write,
    .write_start = io_start,
    .write_wait = io_wait,
    .set_line = io_set_line,
    .delay_ms = io_delay,
};
