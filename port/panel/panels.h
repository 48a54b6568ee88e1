/*
 * The descriptions of port/panel/CONTROLLER.c, by name, for a firmware that links
 * only the one it needs (fx_panel_list pulls in all of them).
 */
#ifndef FIXEL_PORT_PANELS_H
#define FIXEL_PORT_PANELS_H

#include "panel.h"

extern const fx_panel_desc_t fx_panel_st7789;
extern const fx_panel_desc_t fx_panel_st7789_240x320;
extern const fx_panel_desc_t fx_panel_st7789_135x240;
extern const fx_panel_desc_t fx_panel_ili9341;
extern const fx_panel_desc_t fx_panel_st7735;
extern const fx_panel_desc_t fx_panel_st7735_80x160;
extern const fx_panel_desc_t fx_panel_gc9a01;

#endif
