/*
 * The board interface of the panel firmware (panel_main.c): the few calls
 * a user implements on top of a vendor SDK to put fixel on an SPI panel.
 *
 *   fx_board_spi_write      blocking SPI write (mode 0, MSB first, 8 bits)
 *   fx_board_spi_dma_start  optional: start a DMA write and return
 *   fx_board_spi_dma_wait   optional: block until that DMA write is done
 *   fx_board_gpio_set       D/C, reset, backlight, chip select
 *   fx_board_delay_ms       busy-wait or sleep
 *
 * Every call returns 0 or a negative errno value. A board without DMA
 * returns -ENOSYS from fx_board_spi_dma_start (the firmware then writes
 * synchronously); one whose CS is done by the SPI peripheral returns
 * -ENODEV for FX_PANEL_CS, one without a reset or backlight pin likewise.
 *
 * board_qemu.c implements it for QEMU's mps2-an385, where the "SPI" is
 * the simulated panel (sim/panel.c) compiled into the firmware;
 * board_template.c is the starting point for a real board.
 */
#ifndef FIXEL_FW_BOARD_H
#define FIXEL_FW_BOARD_H

#include <stddef.h>
#include <stdint.h>

#include "../panel/panel.h"

int fx_board_init(void);
int fx_board_spi_write(const uint8_t *data, size_t n);
int fx_board_spi_dma_start(const uint8_t *data, size_t n);
int fx_board_spi_dma_wait(void);
int fx_board_gpio_set(fx_panel_line_t line, int level);
void fx_board_delay_ms(unsigned ms);

/* Called after each frame (frame 0 first): a board may show statistics or,
 * like the QEMU board, hand the panel's picture to the host. */
int fx_board_frame_done(int frame);

/* fx_panel_io_t over the calls above (board_io.c); ctx is unused. With
 * `fx_board_io_dma` the pixel data go through fx_board_spi_dma_start. */
extern const fx_panel_io_t fx_board_io;
extern const fx_panel_io_t fx_board_io_dma;

#endif
