/*
 * Sitronix ST7735R/S: 132 x 162 frame memory (GM = 11), 262K colours,
 * SPI. Frame rate, inversion, power and gamma values per the ST7735S
 * datasheet v1.1, section 10.2; SLPOUT wants 120 ms here (10.1.11).
 *
 * Modules: 1.8" 128x160 ("green tab"): columns 2..129, rows 1..160, BGR.
 * 0.96" 80x160: columns 26..105, rows 1..160, BGR, IPS (INVON). Other
 * 128x160 batches sit at 0/0 or 2/3 and are RGB: add a description.
 */
#include "panels.h"

static const uint8_t st7735_init[] = {
    FX_DCS_SLPOUT, 0, 120,
    0xB1, 3, 0x01, 0x2C, 0x2D, 0,           /* FRMCTR1: normal mode frame rate */
    0xB2, 3, 0x01, 0x2C, 0x2D, 0,           /* FRMCTR2: idle mode */
    0xB3, 6, 0x01, 0x2C, 0x2D, 0x01, 0x2C, 0x2D, 0, /* FRMCTR3: partial mode */
    0xB4, 1, 0x07, 0,                       /* INVCTR: no line inversion */
    0xC0, 3, 0xA2, 0x02, 0x84, 0,           /* PWCTR1: AVDD 5 V, GVDD 4.6 V */
    0xC1, 1, 0xC5, 0,                       /* PWCTR2: VGH25 2.4 V */
    0xC2, 2, 0x0A, 0x00, 0,                 /* PWCTR3: opamp current small */
    0xC3, 2, 0x8A, 0x2A, 0,                 /* PWCTR4 */
    0xC4, 2, 0x8A, 0xEE, 0,                 /* PWCTR5 */
    0xC5, 1, 0x0E, 0,                       /* VMCTR1 */
    FX_DCS_COLMOD, 1, 0x05, 0,              /* 16 bits per pixel */
    0xE0, 16, 0x02, 0x1C, 0x07, 0x12, 0x37, 0x32, 0x29, 0x2D, 0x29, 0x25, 0x2B, 0x39, 0x00, 0x01,
    0x03, 0x10, 0,
    0xE1, 16, 0x03, 0x1D, 0x07, 0x06, 0x2E, 0x2C, 0x29, 0x2D, 0x2E, 0x2E, 0x37, 0x3F, 0x00, 0x00,
    0x02, 0x10, 0,
};

#define ST7735_MADCTL {FX_MADCTL_BGR, FX_MADCTL_MX | FX_MADCTL_MV | FX_MADCTL_BGR, \
                       FX_MADCTL_MX | FX_MADCTL_MY | FX_MADCTL_BGR,               \
                       FX_MADCTL_MY | FX_MADCTL_MV | FX_MADCTL_BGR}

const fx_panel_desc_t fx_panel_st7735 = {
    .name = "st7735",
    .controller = "ST7735",
    .module = "128x160 (1.8\", offsets 2/1, BGR)",
    .width = 128, .height = 160,
    .mem_width = 132, .mem_height = 162,
    .glass_x = 2, .glass_y = 1,
    .bgr = 1, .invert = 0,
    .madctl = ST7735_MADCTL,
    .xoff = {2, 1, 2, 1}, .yoff = {1, 2, 1, 2},
    .init = st7735_init, .init_len = sizeof st7735_init,
};

const fx_panel_desc_t fx_panel_st7735_80x160 = {
    .name = "st7735-80x160",
    .controller = "ST7735",
    .module = "80x160 IPS (0.96\", offsets 26/1, BGR)",
    .width = 80, .height = 160,
    .mem_width = 132, .mem_height = 162,
    .glass_x = 26, .glass_y = 1,
    .bgr = 1, .invert = 1,
    .madctl = ST7735_MADCTL,
    .xoff = {26, 1, 26, 1}, .yoff = {1, 26, 1, 26},
    .init = st7735_init, .init_len = sizeof st7735_init,
};
