/*
 * The board interface (board.h) on QEMU's mps2-an385: there is no SPI
 * panel, so the bytes go into the simulated panel (sim/panel.c) compiled
 * into the firmware, the GPIO lines are its D/C, reset and CS, and the
 * "DMA" keeps the buffer and feeds it to the model only when waited for,
 * as a DMA engine reads memory late. After the frame, what the panel's
 * glass shows is written to the host over semihosting as a binary PPM
 * (FX_FW_OUTPUT), which make test compares with fixel-sim --panel.
 */
#include <errno.h>
#include <stdio.h>

#include "../../sim/panel.h"
#include "board.h"

#ifndef FX_FW_OUTPUT
#define FX_FW_OUTPUT "panel.ppm"
#endif
#ifndef FX_FW_PANEL
#define FX_FW_PANEL fx_panel_st7789
#endif

extern const fx_panel_desc_t FX_FW_PANEL;

/* the model's frame memory: the largest controller's (240 x 320) */
static uint16_t panel_mem[240u * 320u];
static sim_panel_t panel;
static const uint8_t *dma_buf;
static size_t dma_len;

int fx_board_init(void)
{
    sim_glass_t g;
    sim_glass_from_desc(&g, &FX_FW_PANEL);
    if (sim_panel_mem_entries(&g) > sizeof panel_mem / sizeof panel_mem[0])
        return -ENOMEM;
    sim_panel_init(&panel, &g, panel_mem);
    panel.timing = 1;
    return 0;
}

int fx_board_spi_write(const uint8_t *data, size_t n)
{
    if (dma_buf)
        return -EBUSY;
    sim_panel_write(&panel, data, n);
    return 0;
}

int fx_board_spi_dma_start(const uint8_t *data, size_t n)
{
    if (dma_buf)
        return -EBUSY;
    dma_buf = data;
    dma_len = n;
    return 0;
}

int fx_board_spi_dma_wait(void)
{
    if (dma_buf) {
        sim_panel_write(&panel, dma_buf, dma_len);
        dma_buf = NULL;
    }
    return 0;
}

int fx_board_gpio_set(fx_panel_line_t line, int level)
{
    switch (line) {
    case FX_PANEL_DC: sim_panel_set_dc(&panel, level); return 0;
    case FX_PANEL_RST: sim_panel_set_rst(&panel, level); return 0;
    case FX_PANEL_CS: sim_panel_set_cs(&panel, level); return 0;
    case FX_PANEL_BL: return 0;
    }
    return -EINVAL;
}

void fx_board_delay_ms(unsigned ms)
{
    sim_panel_advance_us(&panel, (uint64_t)ms * 1000u);
}

static void put_dec(char *b, size_t *n, unsigned v)
{
    char d[12];
    int k = 0;
    do {
        d[k++] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v);
    while (k)
        b[(*n)++] = d[--k];
}

int fx_board_frame_done(int frame)
{
    static uint8_t row[240u * 3u];
    char head[32];
    size_t n = 0;
    if (frame != 0)
        return 0;
    if (panel.st.lost || panel.st.early)
        return -EIO;            /* the driver broke a rule the model enforces */
    FILE *f = fopen(FX_FW_OUTPUT, "wb");
    if (!f)
        return -EIO;
    head[n++] = 'P', head[n++] = '6', head[n++] = '\n';
    put_dec(head, &n, panel.g.width);
    head[n++] = ' ';
    put_dec(head, &n, panel.g.height);
    head[n++] = '\n', head[n++] = '2', head[n++] = '5', head[n++] = '5', head[n++] = '\n';
    int ok = fwrite(head, 1, n, f) == n;
    /* sim_panel_show wants the whole picture: show it one row at a time
     * through a one-row view of the glass */
    sim_panel_t one = panel;
    one.g.height = 1;
    for (unsigned y = 0; ok && y < panel.g.height; y++) {
        one.g.y = (uint16_t)(panel.g.y + y);
        sim_panel_show(&one, row);
        ok = fwrite(row, 1, (size_t)panel.g.width * 3u, f) == (size_t)panel.g.width * 3u;
    }
    if (fclose(f) != 0)
        ok = 0;
    return ok ? 0 : -EIO;
}
