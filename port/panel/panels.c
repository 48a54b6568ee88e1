/*
 * The panels compiled in. A new module is a new const description in its
 * controller's file (port/panel/CONTROLLER.c) and a line here; the table
 * test (tests/port/test_panel.c) checks it.
 */
#include "panels.h"

const fx_panel_desc_t *const fx_panel_list[] = {
    &fx_panel_st7789,
    &fx_panel_st7789_240x320,
    &fx_panel_st7789_135x240,
    &fx_panel_ili9341,
    &fx_panel_st7735,
    &fx_panel_st7735_80x160,
    &fx_panel_gc9a01,
    NULL,
};
