/*
 * fixel panel drivers: MIPI-DCS SPI display controllers as data, and the
 * small bus they talk to.
 *
 * A controller is a `const fx_panel_desc_t`: its init table, frame-memory
 * size, where the module's glass sits in that memory, colour order,
 * inversion and the MADCTL value and address offsets of each rotation
 * (port/panel/st7789.c, ili9341.c, st7735.c, gc9a01.c; the list is in
 * panels.c). A board supplies an fx_panel_io_t: write bytes, set a line,
 * wait, and optionally start an asynchronous (DMA) write and wait for it.
 * The driver turns fixel's bands into one CASET/RASET window and one RAMWR
 * of RGB565 big-endian each.
 *
 * CONVENTIONS
 *   Frame memory: mem_width columns x mem_height rows, native order.
 *   Rotation r (0..3): the picture turned r x 90 degrees clockwise on the
 *   glass; rotation 0 is the frame memory's own order. Odd rotations swap
 *   width and height.
 *   Init table: entries `cmd, n, p[0] .. p[n-1], delay_ms`, back to back,
 *   init_len bytes in all. The driver itself sends MADCTL (rotation),
 *   INVON (when `invert`), NORON and DISPON after the table; tables hold
 *   neither these nor the window commands (the table test checks).
 *   Errors: 0 or a negative errno value; the io's own negative values are
 *   passed on.
 *
 * Nothing here allocates or uses floating point.
 */
#ifndef FIXEL_PORT_PANEL_H
#define FIXEL_PORT_PANEL_H

#include <stddef.h>
#include <stdint.h>

#include "fixel/render.h"

/* MIPI DCS commands (PORT-FACTS / the controllers' datasheets, section
 * "command list"). */
#define FX_DCS_NOP 0x00
#define FX_DCS_SWRESET 0x01
#define FX_DCS_SLPIN 0x10
#define FX_DCS_SLPOUT 0x11
#define FX_DCS_NORON 0x13
#define FX_DCS_INVOFF 0x20
#define FX_DCS_INVON 0x21
#define FX_DCS_DISPOFF 0x28
#define FX_DCS_DISPON 0x29
#define FX_DCS_CASET 0x2A
#define FX_DCS_RASET 0x2B
#define FX_DCS_RAMWR 0x2C
#define FX_DCS_MADCTL 0x36
#define FX_DCS_COLMOD 0x3A
#define FX_DCS_RAMWRC 0x3C

/* MADCTL bits */
#define FX_MADCTL_MY 0x80
#define FX_MADCTL_MX 0x40
#define FX_MADCTL_MV 0x20
#define FX_MADCTL_ML 0x10
#define FX_MADCTL_BGR 0x08
#define FX_MADCTL_MH 0x04

typedef struct fx_panel_desc {
    const char *name;           /* "st7789", "st7735-80x160", ... */
    const char *controller;     /* "ST7789" */
    const char *module;         /* one line: which modules this is */
    uint16_t width, height;     /* visible pixels at rotation 0 */
    uint16_t mem_width, mem_height; /* the controller's frame memory */
    uint16_t glass_x, glass_y;  /* first visible column and row of the frame memory */
    uint8_t bgr;                /* the glass is BGR: MADCTL BGR set */
    uint8_t invert;             /* the glass shows inverted colours: INVON */
    uint8_t madctl[4];          /* per rotation, BGR bit included */
    uint16_t xoff[4], yoff[4];  /* column and row address offsets per rotation */
    const uint8_t *init;        /* init table (see CONVENTIONS) */
    uint16_t init_len;
} fx_panel_desc_t;

/* The panels compiled in, NULL-terminated; fx_panel_find matches `name`
 * exactly. */
extern const fx_panel_desc_t *const fx_panel_list[];
const fx_panel_desc_t *fx_panel_find(const char *name);

/* ---- the bus --------------------------------------------------------- */

typedef enum fx_panel_line {
    FX_PANEL_DC = 0,            /* data/command: 0 = command byte */
    FX_PANEL_RST = 1,           /* reset, active low */
    FX_PANEL_BL = 2,            /* backlight: 1 = on */
    FX_PANEL_CS = 3             /* chip select, active low */
} fx_panel_line_t;

typedef struct fx_panel_io {
    /* Send n bytes and return when they are out. `pixels` is 1 for pixel
     * data (the full clock), 0 for commands and parameters (a port may
     * send those slower). Required. */
    int (*write)(void *ctx, const uint8_t *data, size_t n, int pixels);
    /* Optional (both or neither): start sending n pixel bytes and return
     * at once; `data` stays untouched until write_wait returns. */
    int (*write_start)(void *ctx, const uint8_t *data, size_t n);
    int (*write_wait)(void *ctx);
    /* Drive a line. Returns 0, or -ENODEV for a line the board does not
     * have (RST, BL and CS are optional; a port that toggles CS itself,
     * like spidev, has none). DC is required. */
    int (*set_line)(void *ctx, fx_panel_line_t line, int level);
    /* Wait at least ms milliseconds. Required. */
    void (*delay_ms)(void *ctx, unsigned ms);
} fx_panel_io_t;

typedef struct fx_panel {
    const fx_panel_desc_t *desc;
    const fx_panel_io_t *io;
    void *io_ctx;
    int rotation;
    int width, height;          /* visible pixels in this rotation */
    int frame_x, frame_y;       /* where fx_panel_flush puts row 0, column 0 */
    int frame_w, frame_h;       /* the frame fx_panel_flush takes */
    int pending;                /* an asynchronous write is in flight */
    const uint8_t *pending_buf; /* ... from this buffer */
    int async;                  /* use write_start/write_wait */
    int has_cs;                 /* the io drives CS */
} fx_panel_t;

/* Reset the controller (RST line, else SWRESET), run its init table, set
 * the rotation, turn the display and the backlight on. Returns 0,
 * -EINVAL (bad description, rotation or io), or the io's error. */
int fx_panel_open(fx_panel_t *p, const fx_panel_desc_t *desc, int rotation, const fx_panel_io_t *io,
                  void *io_ctx);

/* One command with n parameters (waits for a pending pixel write first). */
int fx_panel_command(fx_panel_t *p, uint8_t cmd, const uint8_t *params, size_t n);

/* Address window: columns x .. x + w - 1, rows y .. y + h - 1 of the
 * rotated panel, then RAMWR. */
int fx_panel_window(fx_panel_t *p, int x, int y, int w, int h);

/* Pixel bytes after fx_panel_window (asynchronously when the io can and
 * `async` was asked for; fx_panel_sync waits). */
int fx_panel_pixels(fx_panel_t *p, const uint8_t *data, size_t n);
int fx_panel_sync(fx_panel_t *p);

/* Fill the whole panel with one RGB565 colour, sent in pieces from a small
 * buffer on the stack. */
int fx_panel_fill(fx_panel_t *p, uint16_t rgb565);

/* Set where fixel's frame (w x h pixels) goes: columns x.., rows y.. of the
 * rotated panel. -EINVAL when it does not fit. `async`: send bands with
 * write_start when the io has it. */
int fx_panel_set_frame(fx_panel_t *p, int x, int y, int w, int h, int async);

/* fx_flush_fn and fx_wait_fn for fx_target_t (ctx = the fx_panel_t): each
 * band becomes one window and one RAMWR; pixels must be RGB565. */
int fx_panel_flush(void *ctx, int y0, int lines, const uint8_t *pixels);
int fx_panel_wait(void *ctx, const uint8_t *pixels);

/* Fill a target for this panel: RGB565, flush/wait above, the caller's
 * buffers (line_buf2 may be NULL for a single buffer). */
void fx_panel_target(fx_panel_t *p, fx_target_t *t, uint8_t *line_buf, uint8_t *line_buf2,
                     fx_depth_t *depth_buf, int band_lines);

/* Walk an init table: 0 when every entry is whole and the lengths add up
 * to `len`, -EINVAL otherwise. `fn` (may be NULL) sees each entry. */
int fx_panel_init_walk(const uint8_t *table, size_t len,
                       int (*fn)(void *ctx, uint8_t cmd, const uint8_t *params, uint8_t n,
                                 uint8_t delay_ms),
                       void *ctx);

#endif /* FIXEL_PORT_PANEL_H */
