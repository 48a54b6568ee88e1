/*
 * Ilitek ILI9341: 240 x 320 frame memory, 262K colours, SPI; the 2.2" to
 * 3.2" modules show all of it, 320x240 at rotation 1 or 3, and their glass
 * is BGR. The vendor power, VCOM and gamma registers (ILI9341 datasheet
 * v1.11, sections 8.3 and 8.4) are written before SLPOUT, which needs
 * 120 ms before SLPIN and 5 ms before other commands (8.2.12).
 */
#include "panels.h"

static const uint8_t ili9341_init[] = {
    0xCF, 3, 0x00, 0xC1, 0x30, 0,           /* power control B */
    0xED, 4, 0x64, 0x03, 0x12, 0x81, 0,     /* power-on sequence control */
    0xE8, 3, 0x85, 0x00, 0x78, 0,           /* driver timing control A */
    0xCB, 5, 0x39, 0x2C, 0x00, 0x34, 0x02, 0, /* power control A: VCORE 1.6 V, DDVDH 5.6 V */
    0xF7, 1, 0x20, 0,                       /* pump ratio control: DDVDH = 2 x VCI */
    0xEA, 2, 0x00, 0x00, 0,                 /* driver timing control B */
    0xC0, 1, 0x23, 0,                       /* PWCTR1: GVDD 4.6 V */
    0xC1, 1, 0x10, 0,                       /* PWCTR2 */
    0xC5, 2, 0x3E, 0x28, 0,                 /* VMCTR1: VCOMH 4.25 V, VCOML -1.5 V */
    0xC7, 1, 0x86, 0,                       /* VMCTR2 */
    FX_DCS_COLMOD, 1, 0x55, 0,              /* 16 bits per pixel */
    0xB1, 2, 0x00, 0x18, 0,                 /* FRMCTR1: 79 Hz */
    0xB6, 3, 0x08, 0x82, 0x27, 0,           /* display function control */
    0xF2, 1, 0x00, 0,                       /* 3-gamma off */
    0x26, 1, 0x01, 0,                       /* gamma curve 1 */
    0xE0, 15, 0x0F, 0x31, 0x2B, 0x0C, 0x0E, 0x08, 0x4E, 0xF1, 0x37, 0x07, 0x10, 0x03, 0x0E, 0x09,
    0x00, 0,
    0xE1, 15, 0x00, 0x0E, 0x14, 0x03, 0x11, 0x07, 0x31, 0xC1, 0x48, 0x08, 0x0F, 0x0C, 0x31, 0x36,
    0x0F, 0,
    FX_DCS_SLPOUT, 0, 120,
};

const fx_panel_desc_t fx_panel_ili9341 = {
    .name = "ili9341",
    .controller = "ILI9341",
    .module = "240x320 TN, BGR (2.2\" to 3.2\"); 320x240 at rotation 1 or 3",
    .width = 240, .height = 320,
    .mem_width = 240, .mem_height = 320,
    .glass_x = 0, .glass_y = 0,
    .bgr = 1, .invert = 0,
    .madctl = {FX_MADCTL_BGR, FX_MADCTL_MX | FX_MADCTL_MV | FX_MADCTL_BGR,
               FX_MADCTL_MX | FX_MADCTL_MY | FX_MADCTL_BGR, FX_MADCTL_MY | FX_MADCTL_MV | FX_MADCTL_BGR},
    .xoff = {0, 0, 0, 0}, .yoff = {0, 0, 0, 0},
    .init = ili9341_init, .init_len = sizeof ili9341_init,
};
