/*
 * The simulated panel: a model of a MIPI-DCS display controller and its
 * glass that decodes the byte stream a real one receives, driven by the
 * D/C line (and chip select) as the hardware is.
 *
 * Modelled: hardware reset and SWRESET (registers to their defaults,
 * sleeping, display off, COLMOD 18 bits, MADCTL 0, the window the whole
 * memory; the frame memory keeps its contents), SLPOUT (pixel writes while
 * asleep are lost), DISPON/DISPOFF (nothing shows while off or asleep),
 * INVON/INVOFF, COLMOD (only 16 bits per pixel is decoded; pixel bytes in
 * another format are counted as lost), MADCTL MX, MY, MV and BGR,
 * CASET/RASET (inclusive bounds, big-endian), RAMWR (restarts at the
 * window origin), RAMWRC (continues), auto-increment row-major with wrap
 * inside the window, the module's glass at an offset inside the frame
 * memory, BGR and inverted glass. Unknown commands and their parameters
 * are ignored. Chip-select toggles and the boundaries of the writes do not
 * end a RAMWR; an odd byte carries over. Optionally (timing = 1) the delays
 * the datasheets ask for: commands less than 120 ms after a hardware reset
 * or 5 ms after SWRESET or SLPOUT are ignored and counted as early.
 *
 * Integer only and allocation free: it also runs inside the Cortex-M
 * firmware under QEMU.
 */
#ifndef FIXEL_SIM_PANEL_H
#define FIXEL_SIM_PANEL_H

#include <stddef.h>
#include <stdint.h>

#include "../port/panel/panel.h"

typedef struct sim_glass {
    uint16_t mem_width, mem_height;     /* frame memory */
    uint16_t x, y, width, height;       /* the visible part, in frame-memory order */
    uint8_t bgr;                        /* colour filters in B, G, R order */
    uint8_t inverted;                   /* shows inverted colours unless INVON */
} sim_glass_t;

typedef struct sim_panel_stats {
    uint64_t bytes;             /* everything received with CS low */
    uint64_t commands;          /* command bytes (D/C low) */
    uint64_t params;            /* parameter bytes */
    uint64_t pixel_bytes;       /* RAMWR / RAMWRC data */
    uint64_t pixels;            /* pixels stored in the frame memory */
    uint64_t lost;              /* pixel bytes dropped: asleep, not 16 bits, outside memory */
    uint64_t early;             /* commands ignored: too soon after reset or SLPOUT */
    uint64_t resets;            /* hardware resets */
} sim_panel_stats_t;

typedef struct sim_panel {
    sim_glass_t g;
    uint16_t *mem;              /* mem_width * mem_height RGB565 values */
    int dc, cs, rst;            /* line levels */
    int asleep, display_on, invon;
    uint8_t colmod, madctl;
    uint16_t xs, xe, ys, ye;    /* window (CASET, RASET), logical addresses */
    uint16_t x, y;              /* write position */
    uint8_t cmd;                /* the command whose data is arriving */
    int ignore;                 /* 1: its data are ignored (unknown or early command) */
    int nparam;                 /* parameter bytes of cmd so far */
    uint8_t param[4];
    int have_half;              /* an odd pixel byte is waiting */
    uint8_t half;
    int timing;                 /* enforce reset and SLPOUT delays */
    uint64_t now_us, ready_us;  /* model time; commands before ready_us are early */
    sim_panel_stats_t st;
} sim_panel_t;

/* Frame-memory entries the glass needs (mem_width * mem_height). */
size_t sim_panel_mem_entries(const sim_glass_t *g);

/* The glass of a described module (its physical side: memory size, the
 * visible window, colour order, inversion; not the driver's offsets). */
void sim_glass_from_desc(sim_glass_t *g, const fx_panel_desc_t *d);

/* Power on: frame memory cleared to 0, registers as after a reset. */
void sim_panel_init(sim_panel_t *p, const sim_glass_t *g, uint16_t *mem);

void sim_panel_set_dc(sim_panel_t *p, int level);
void sim_panel_set_cs(sim_panel_t *p, int level);  /* low = selected; high ends nothing */
void sim_panel_set_rst(sim_panel_t *p, int level); /* a rising edge after low resets */
void sim_panel_advance_us(sim_panel_t *p, uint64_t us);

/* Bytes on MOSI while CS is low, with the current D/C level. */
void sim_panel_write(sim_panel_t *p, const uint8_t *data, size_t n);

/* What the glass shows, width x height RGB888 in its own (rotation 0)
 * order; black while asleep or off. */
void sim_panel_show(const sim_panel_t *p, uint8_t *rgb);

/* Microseconds n bytes take at hz, rounded up (0 when hz is 0). */
uint64_t sim_panel_bus_us(uint64_t bytes, uint32_t hz);

/* An fx_panel_io_t that wires a driver to the model (ctx: sim_panel_io_t).
 * write_start keeps the pointer and the model reads the bytes only at
 * write_wait, as a DMA engine reads memory late: a renderer that reused a
 * buffer too soon would show. `delay_ms` advances the model's clock. */
typedef struct sim_panel_io {
    sim_panel_t *panel;
    const uint8_t *dma;         /* write_start's buffer, not yet read */
    size_t dma_len;
    uint64_t dma_starts;        /* asynchronous writes started */
} sim_panel_io_t;

extern const fx_panel_io_t sim_panel_io;        /* with write_start / write_wait */
extern const fx_panel_io_t sim_panel_io_sync;   /* write only */

#endif /* FIXEL_SIM_PANEL_H */
