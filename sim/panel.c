/*
 * The simulated panel (see panel.h).
 */
#include <errno.h>
#include <string.h>

#include "panel.h"

#define SIM_RESET_US 120000u    /* hardware reset to the first command */
#define SIM_SWRESET_US 5000u    /* SWRESET, SLPOUT to the next command */

size_t sim_panel_mem_entries(const sim_glass_t *g)
{
    return (size_t)g->mem_width * (size_t)g->mem_height;
}

void sim_glass_from_desc(sim_glass_t *g, const fx_panel_desc_t *d)
{
    g->mem_width = d->mem_width;
    g->mem_height = d->mem_height;
    g->x = d->glass_x;
    g->y = d->glass_y;
    g->width = d->width;
    g->height = d->height;
    g->bgr = d->bgr;
    g->inverted = d->invert;
}

static void regs_reset(sim_panel_t *p)
{
    p->asleep = 1;
    p->display_on = 0;
    p->invon = 0;
    p->colmod = 0x66;           /* 18 bits per pixel after reset */
    p->madctl = 0;
    p->xs = 0;
    p->xe = (uint16_t)(p->g.mem_width - 1u);
    p->ys = 0;
    p->ye = (uint16_t)(p->g.mem_height - 1u);
    p->x = p->y = 0;
    p->cmd = FX_DCS_NOP;
    p->ignore = 1;
    p->nparam = 0;
    p->have_half = 0;
}

void sim_panel_init(sim_panel_t *p, const sim_glass_t *g, uint16_t *mem)
{
    memset(p, 0, sizeof *p);
    p->g = *g;
    p->mem = mem;
    memset(mem, 0, sim_panel_mem_entries(g) * sizeof *mem);
    p->dc = 1;
    p->cs = 1;
    p->rst = 1;
    regs_reset(p);
}

void sim_panel_set_dc(sim_panel_t *p, int level)
{
    p->dc = level != 0;
}

void sim_panel_set_cs(sim_panel_t *p, int level)
{
    p->cs = level != 0;
}

void sim_panel_set_rst(sim_panel_t *p, int level)
{
    level = level != 0;
    if (level && !p->rst) {
        regs_reset(p);
        p->st.resets++;
        p->ready_us = p->now_us + SIM_RESET_US;
    }
    p->rst = level;
}

void sim_panel_advance_us(sim_panel_t *p, uint64_t us)
{
    p->now_us += us;
}

uint64_t sim_panel_bus_us(uint64_t bytes, uint32_t hz)
{
    if (hz == 0)
        return 0;
    return (bytes * 8u * 1000000u + hz - 1u) / hz;
}

static void command(sim_panel_t *p, uint8_t c)
{
    p->st.commands++;
    p->have_half = 0;           /* a command ends the pixel data, an odd byte is dropped */
    p->cmd = c;
    p->nparam = 0;
    p->ignore = 0;
    if (p->timing && p->now_us < p->ready_us) {
        p->st.early++;
        p->ignore = 1;
        return;
    }
    switch (c) {
    case FX_DCS_SWRESET:
        regs_reset(p);
        p->ready_us = p->now_us + SIM_SWRESET_US;
        break;
    case FX_DCS_SLPOUT:
        p->asleep = 0;
        p->ready_us = p->now_us + SIM_SWRESET_US;
        break;
    case FX_DCS_SLPIN: p->asleep = 1; break;
    case FX_DCS_DISPON: p->display_on = 1; break;
    case FX_DCS_DISPOFF: p->display_on = 0; break;
    case FX_DCS_INVON: p->invon = 1; break;
    case FX_DCS_INVOFF: p->invon = 0; break;
    case FX_DCS_RAMWR:
        p->x = p->xs;
        p->y = p->ys;
        break;
    case FX_DCS_RAMWRC:         /* continues where the last write stopped */
    case FX_DCS_CASET:
    case FX_DCS_RASET:
    case FX_DCS_MADCTL:
    case FX_DCS_COLMOD:
        break;
    default:
        p->ignore = 1;          /* NORON, vendor registers, ...: nothing to model */
        break;
    }
}

static void store_pixel(sim_panel_t *p, uint16_t v)
{
    int mv = (p->madctl & FX_MADCTL_MV) != 0;
    unsigned lw = mv ? p->g.mem_height : p->g.mem_width;   /* logical columns */
    unsigned lh = mv ? p->g.mem_width : p->g.mem_height;
    if (p->x < lw && p->y < lh) {
        /* ST7789V datasheet 8.12 (address control): MV exchanges the
         * column and page counters, then MX and MY mirror them. */
        unsigned pc = mv ? p->y : p->x, pr = mv ? p->x : p->y;
        unsigned c = p->madctl & FX_MADCTL_MX ? p->g.mem_width - 1u - pc : pc;
        unsigned r = p->madctl & FX_MADCTL_MY ? p->g.mem_height - 1u - pr : pr;
        p->mem[(size_t)r * p->g.mem_width + c] = v;
        p->st.pixels++;
    } else {
        p->st.lost += 2;
    }
    if (p->x >= p->xe) {
        p->x = p->xs;
        p->y = p->y >= p->ye ? p->ys : (uint16_t)(p->y + 1u);
    } else {
        p->x++;
    }
}

static void data(sim_panel_t *p, uint8_t b)
{
    if (p->ignore) {
        p->st.params++;
        return;
    }
    switch (p->cmd) {
    case FX_DCS_CASET:
    case FX_DCS_RASET:
        p->st.params++;
        if (p->nparam < 4)
            p->param[p->nparam] = b;
        if (++p->nparam == 4) {
            uint16_t s = (uint16_t)(p->param[0] << 8 | p->param[1]);
            uint16_t e = (uint16_t)(p->param[2] << 8 | p->param[3]);
            if (p->cmd == FX_DCS_CASET)
                p->xs = s, p->xe = e;
            else
                p->ys = s, p->ye = e;
        }
        break;
    case FX_DCS_MADCTL:
    case FX_DCS_COLMOD:
        p->st.params++;
        if (p->nparam++ == 0) {
            if (p->cmd == FX_DCS_MADCTL)
                p->madctl = b;
            else
                p->colmod = b;
        }
        break;
    case FX_DCS_RAMWR:
    case FX_DCS_RAMWRC:
        p->st.pixel_bytes++;
        if (p->asleep || (p->colmod & 0x07u) != 5u) {
            p->st.lost++;
            break;
        }
        if (!p->have_half) {
            p->half = b;
            p->have_half = 1;
        } else {
            p->have_half = 0;
            store_pixel(p, (uint16_t)(p->half << 8 | b));   /* big-endian */
        }
        break;
    default:
        p->st.params++;
        break;
    }
}

void sim_panel_write(sim_panel_t *p, const uint8_t *d, size_t n)
{
    if (p->cs || !p->rst)
        return;                 /* not selected, or held in reset */
    p->st.bytes += n;
    for (size_t i = 0; i < n; i++) {
        if (p->dc)
            data(p, d[i]);
        else
            command(p, d[i]);
    }
}

static uint8_t expand5(unsigned v) { return (uint8_t)((v << 3) | (v >> 2)); }
static uint8_t expand6(unsigned v) { return (uint8_t)((v << 2) | (v >> 4)); }

void sim_panel_show(const sim_panel_t *p, uint8_t *rgb)
{
    size_t n = (size_t)p->g.width * p->g.height;
    if (p->asleep || !p->display_on) {
        memset(rgb, 0, n * 3);
        return;
    }
    /* The controller swaps R and B on the way out when MADCTL BGR is set;
     * BGR glass swaps them back. */
    int swap = ((p->madctl & FX_MADCTL_BGR) != 0) != (p->g.bgr != 0);
    int inv = p->invon != (p->g.inverted != 0);
    for (unsigned gy = 0; gy < p->g.height; gy++) {
        for (unsigned gx = 0; gx < p->g.width; gx++) {
            unsigned v = p->mem[(size_t)(p->g.y + gy) * p->g.mem_width + p->g.x + gx];
            if (inv)
                v = ~v & 0xFFFFu;
            unsigned r = v >> 11, g = (v >> 5) & 63u, b = v & 31u;
            uint8_t *o = rgb + 3 * ((size_t)gy * p->g.width + gx);
            o[0] = expand5(swap ? b : r);
            o[1] = expand6(g);
            o[2] = expand5(swap ? r : b);
        }
    }
}

/* ---- the io ---------------------------------------------------------- */

static int io_write(void *ctx, const uint8_t *data, size_t n, int pixels)
{
    sim_panel_io_t *io = ctx;
    (void)pixels;
    if (io->dma)
        return -EBUSY;          /* the driver must wait for its DMA first */
    sim_panel_write(io->panel, data, n);
    return 0;
}

static int io_write_start(void *ctx, const uint8_t *data, size_t n)
{
    sim_panel_io_t *io = ctx;
    if (io->dma)
        return -EBUSY;
    io->dma = data;
    io->dma_len = n;
    io->dma_starts++;
    return 0;
}

static int io_write_wait(void *ctx)
{
    sim_panel_io_t *io = ctx;
    if (io->dma) {
        sim_panel_write(io->panel, io->dma, io->dma_len);
        io->dma = NULL;
    }
    return 0;
}

static int io_set_line(void *ctx, fx_panel_line_t line, int level)
{
    sim_panel_io_t *io = ctx;
    if (io->dma)
        return -EBUSY;
    switch (line) {
    case FX_PANEL_DC: sim_panel_set_dc(io->panel, level); return 0;
    case FX_PANEL_RST: sim_panel_set_rst(io->panel, level); return 0;
    case FX_PANEL_CS: sim_panel_set_cs(io->panel, level); return 0;
    case FX_PANEL_BL: return 0;
    }
    return -EINVAL;
}

static void io_delay_ms(void *ctx, unsigned ms)
{
    sim_panel_io_t *io = ctx;
    sim_panel_advance_us(io->panel, (uint64_t)ms * 1000u);
}

const fx_panel_io_t sim_panel_io = {
    .write = io_write,
    .write_start = io_write_start,
    .write_wait = io_write_wait,
    .set_line = io_set_line,
    .delay_ms = io_delay_ms,
};

const fx_panel_io_t sim_panel_io_sync = {
    .write = io_write,
    .set_line = io_set_line,
    .delay_ms = io_delay_ms,
};
