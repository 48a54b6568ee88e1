/*
 * Sitronix ST7789V: 240 x 320 frame memory, 262K colours, SPI. Register
 * values from the ST7789V datasheet v1.6, section 9 (system and panel
 * function commands); the power-on defaults of most are fine, these set
 * 16-bit pixels, porch, gate and VCOM for the common IPS modules.
 *
 * Modules: 240x240 (1.3", 1.54"): the glass shows rows 0..239 of the
 * frame memory, so rotations that mirror the rows (MY) start 80 rows in.
 * 240x320 (2.0", 2.4"): all of it. 135x240 (1.14"): columns 52..186,
 * rows 40..279, hence offsets 52/40, and 53 where MX mirrors the columns
 * (240 - 52 - 135 = 53). All are IPS glass, which needs INVON.
 */
#include "panels.h"

static const uint8_t st7789_init[] = {
    FX_DCS_SLPOUT, 0, 10,                   /* 5 ms before the next command (9.1.12) */
    FX_DCS_COLMOD, 1, 0x55, 0,              /* 16 bits per pixel, both interfaces */
    0xB2, 5, 0x0C, 0x0C, 0x00, 0x33, 0x33, 0, /* PORCTRL: porch, the reset values */
    0xB7, 1, 0x35, 0,                       /* GCTRL: VGH 13.26 V, VGL -10.43 V */
    0xBB, 1, 0x19, 0,                       /* VCOMS: 0.725 V */
    0xC0, 1, 0x2C, 0,                       /* LCMCTRL */
    0xC2, 1, 0x01, 0,                       /* VDVVRHEN: VDV and VRH from the registers */
    0xC3, 1, 0x12, 0,                       /* VRHS: 4.45 V */
    0xC4, 1, 0x20, 0,                       /* VDVS: 0 V */
    0xC6, 1, 0x0F, 0,                       /* FRCTRL2: 60 Hz */
    0xD0, 2, 0xA4, 0xA1, 0,                 /* PWCTRL1: AVDD 6.8 V, AVCL -4.8 V, VDS 2.3 V */
    0xE0, 14, 0xD0, 0x04, 0x0D, 0x11, 0x13, 0x2B, 0x3F, 0x54, 0x4C, 0x18, 0x0D, 0x0B, 0x1F, 0x23, 0,
    0xE1, 14, 0xD0, 0x04, 0x0C, 0x11, 0x13, 0x2C, 0x3F, 0x44, 0x51, 0x2F, 0x1F, 0x1F, 0x20, 0x23, 0,
};

/* Rotation r = r x 90 degrees clockwise: MADCTL 0, MX|MV, MX|MY, MY|MV. */
#define ST7789_MADCTL {0x00, FX_MADCTL_MX | FX_MADCTL_MV, FX_MADCTL_MX | FX_MADCTL_MY, \
                       FX_MADCTL_MY | FX_MADCTL_MV}

const fx_panel_desc_t fx_panel_st7789 = {
    .name = "st7789",
    .controller = "ST7789",
    .module = "240x240 IPS (1.3\", 1.54\")",
    .width = 240, .height = 240,
    .mem_width = 240, .mem_height = 320,
    .glass_x = 0, .glass_y = 0,
    .bgr = 0, .invert = 1,
    .madctl = ST7789_MADCTL,
    .xoff = {0, 0, 0, 80}, .yoff = {0, 0, 80, 0},
    .init = st7789_init, .init_len = sizeof st7789_init,
};

const fx_panel_desc_t fx_panel_st7789_240x320 = {
    .name = "st7789-240x320",
    .controller = "ST7789",
    .module = "240x320 IPS (2.0\", 2.4\")",
    .width = 240, .height = 320,
    .mem_width = 240, .mem_height = 320,
    .glass_x = 0, .glass_y = 0,
    .bgr = 0, .invert = 1,
    .madctl = ST7789_MADCTL,
    .xoff = {0, 0, 0, 0}, .yoff = {0, 0, 0, 0},
    .init = st7789_init, .init_len = sizeof st7789_init,
};

const fx_panel_desc_t fx_panel_st7789_135x240 = {
    .name = "st7789-135x240",
    .controller = "ST7789",
    .module = "135x240 IPS (1.14\")",
    .width = 135, .height = 240,
    .mem_width = 240, .mem_height = 320,
    .glass_x = 52, .glass_y = 40,
    .bgr = 0, .invert = 1,
    .madctl = ST7789_MADCTL,
    .xoff = {52, 40, 53, 40}, .yoff = {40, 53, 40, 52},
    .init = st7789_init, .init_len = sizeof st7789_init,
};
