/*
 * board.h for a real microcontroller: copy this file, replace each body by
 * your vendor SDK's call and keep the contracts of board.h. As it stands
 * it drives nothing; the build uses it only to measure what fixel and the
 * panel driver take in flash and RAM on their own (make firmware-size).
 *
 * Typical mapping (STM32 HAL / Pico SDK / nrfx):
 *   fx_board_spi_write      HAL_SPI_Transmit / spi_write_blocking / nrfx_spim_xfer
 *   fx_board_spi_dma_start  HAL_SPI_Transmit_DMA / dma_channel_configure + start
 *   fx_board_spi_dma_wait   wait for the DMA-complete flag (set in its IRQ)
 *   fx_board_gpio_set       HAL_GPIO_WritePin / gpio_put / nrf_gpio_pin_write
 *   fx_board_delay_ms       HAL_Delay / sleep_ms / nrf_delay_ms
 */
#include <errno.h>

#include "board.h"

/* Stand-ins for the peripheral: a real board writes registers instead. */
static volatile uint32_t spi_dr, gpio_odr, ticks;

int fx_board_init(void)
{
    return 0;                   /* clocks, pins, SPI at the panel's clock, DMA channel */
}

int fx_board_spi_write(const uint8_t *data, size_t n)
{
    for (size_t i = 0; i < n; i++)
        spi_dr = data[i];       /* wait for TXE, write the data register */
    return 0;
}

int fx_board_spi_dma_start(const uint8_t *data, size_t n)
{
    (void)data, (void)n;
    return -ENOSYS;             /* no DMA in the template: synchronous writes */
}

int fx_board_spi_dma_wait(void)
{
    return 0;
}

int fx_board_gpio_set(fx_panel_line_t line, int level)
{
    uint32_t bit = 1u << (unsigned)line;
    gpio_odr = level ? gpio_odr | bit : gpio_odr & ~bit;
    return 0;
}

void fx_board_delay_ms(unsigned ms)
{
    for (uint32_t i = 0; i < ms * 1000u; i++)
        ticks = ticks + 1u;
}

int fx_board_frame_done(int frame)
{
    (void)frame;
    return 0;
}
