/*
 * fixel panel driver: reset, init table, rotation, address windows and
 * pixel data over an fx_panel_io_t (see panel.h).
 */
#include <errno.h>
#include <string.h>

#include "panel.h"

const fx_panel_desc_t *fx_panel_find(const char *name)
{
    if (!name)
        return NULL;
    for (int i = 0; fx_panel_list[i]; i++)
        if (strcmp(fx_panel_list[i]->name, name) == 0)
            return fx_panel_list[i];
    return NULL;
}

int fx_panel_init_walk(const uint8_t *table, size_t len,
                       int (*fn)(void *ctx, uint8_t cmd, const uint8_t *params, uint8_t n,
                                 uint8_t delay_ms),
                       void *ctx)
{
    size_t i = 0;
    if (!table && len)
        return -EINVAL;
    while (i < len) {
        if (len - i < 3)
            return -EINVAL;
        uint8_t cmd = table[i], n = table[i + 1];
        if (len - i - 2 < (size_t)n + 1u)
            return -EINVAL;
        if (fn) {
            int rc = fn(ctx, cmd, table + i + 2, n, table[i + 2 + n]);
            if (rc < 0)
                return rc;
        }
        i += 3u + n;
    }
    return 0;
}

static int set_line(fx_panel_t *p, fx_panel_line_t line, int level)
{
    int rc = p->io->set_line(p->io_ctx, line, level);
    return rc == -ENODEV && line != FX_PANEL_DC ? 0 : rc;
}

int fx_panel_sync(fx_panel_t *p)
{
    if (!p->pending)
        return 0;
    p->pending = 0;
    int rc = p->io->write_wait(p->io_ctx);
    if (p->has_cs) {
        int rc2 = set_line(p, FX_PANEL_CS, 1);
        if (rc == 0)
            rc = rc2;
    }
    return rc;
}

int fx_panel_command(fx_panel_t *p, uint8_t cmd, const uint8_t *params, size_t n)
{
    int rc = fx_panel_sync(p);
    if (rc == 0 && p->has_cs)
        rc = set_line(p, FX_PANEL_CS, 0);
    if (rc == 0)
        rc = set_line(p, FX_PANEL_DC, 0);
    if (rc == 0)
        rc = p->io->write(p->io_ctx, &cmd, 1, 0);
    if (rc == 0)
        rc = set_line(p, FX_PANEL_DC, 1);
    if (rc == 0 && n)
        rc = p->io->write(p->io_ctx, params, n, 0);
    if (rc == 0 && p->has_cs && cmd != FX_DCS_RAMWR && cmd != FX_DCS_RAMWRC)
        rc = set_line(p, FX_PANEL_CS, 1);
    return rc;
}

int fx_panel_pixels(fx_panel_t *p, const uint8_t *data, size_t n)
{
    int rc;
    if (p->async) {
        rc = p->io->write_start(p->io_ctx, data, n);
        if (rc == 0) {
            p->pending = 1;
            p->pending_buf = data;
        }
        return rc;
    }
    rc = p->io->write(p->io_ctx, data, n, 1);
    if (p->has_cs) {
        int rc2 = set_line(p, FX_PANEL_CS, 1);
        if (rc == 0)
            rc = rc2;
    }
    return rc;
}

static void put16(uint8_t *b, unsigned v)
{
    b[0] = (uint8_t)(v >> 8);
    b[1] = (uint8_t)v;
}

int fx_panel_window(fx_panel_t *p, int x, int y, int w, int h)
{
    uint8_t b[4];
    int rc;
    if (w < 1 || h < 1 || x < 0 || y < 0 || x > p->width - w || y > p->height - h)
        return -EINVAL;
    unsigned x0 = (unsigned)x + p->desc->xoff[p->rotation];
    unsigned y0 = (unsigned)y + p->desc->yoff[p->rotation];
    put16(b, x0);
    put16(b + 2, x0 + (unsigned)w - 1u);    /* inclusive */
    rc = fx_panel_command(p, FX_DCS_CASET, b, 4);
    if (rc == 0) {
        put16(b, y0);
        put16(b + 2, y0 + (unsigned)h - 1u);
        rc = fx_panel_command(p, FX_DCS_RASET, b, 4);
    }
    if (rc == 0)
        rc = fx_panel_command(p, FX_DCS_RAMWR, NULL, 0);
    return rc;
}

static int send_entry(void *ctx, uint8_t cmd, const uint8_t *params, uint8_t n, uint8_t delay_ms)
{
    fx_panel_t *p = ctx;
    int rc = fx_panel_command(p, cmd, params, n);
    if (rc == 0 && delay_ms)
        p->io->delay_ms(p->io_ctx, delay_ms);
    return rc;
}

int fx_panel_open(fx_panel_t *p, const fx_panel_desc_t *d, int rotation, const fx_panel_io_t *io,
                  void *io_ctx)
{
    int rc;
    if (!p || !d || !io || !io->write || !io->set_line || !io->delay_ms || rotation < 0 ||
        rotation > 3 || (!io->write_start != !io->write_wait))
        return -EINVAL;
    if (fx_panel_init_walk(d->init, d->init_len, NULL, NULL) < 0)
        return -EINVAL;
    memset(p, 0, sizeof *p);
    p->desc = d;
    p->io = io;
    p->io_ctx = io_ctx;
    p->rotation = rotation;
    p->width = rotation & 1 ? d->height : d->width;
    p->height = rotation & 1 ? d->width : d->height;
    p->frame_w = p->width;
    p->frame_h = p->height;

    /* CS idle high when the board drives it; -ENODEV: the port does */
    rc = io->set_line(io_ctx, FX_PANEL_CS, 1);
    if (rc == 0)
        p->has_cs = 1;
    else if (rc != -ENODEV)
        return rc;
    rc = set_line(p, FX_PANEL_BL, 0);
    if (rc == 0)
        rc = set_line(p, FX_PANEL_DC, 1);
    if (rc < 0)
        return rc;
    /* Hardware reset: low for >= 10 us, then 120 ms before the first
     * command (ST7789 datasheet 7.4.5, "reset timing"). Without a reset
     * line: SWRESET, and 150 ms (120 ms when sleeping, plus margin). */
    rc = io->set_line(io_ctx, FX_PANEL_RST, 0);
    if (rc == 0) {
        io->delay_ms(io_ctx, 1);
        rc = io->set_line(io_ctx, FX_PANEL_RST, 1);
        if (rc < 0)
            return rc;
        io->delay_ms(io_ctx, 120);
    } else if (rc == -ENODEV) {
        rc = fx_panel_command(p, FX_DCS_SWRESET, NULL, 0);
        if (rc < 0)
            return rc;
        io->delay_ms(io_ctx, 150);
    } else {
        return rc;
    }
    rc = fx_panel_init_walk(d->init, d->init_len, send_entry, p);
    uint8_t madctl = d->madctl[rotation];
    if (rc == 0)
        rc = fx_panel_command(p, FX_DCS_MADCTL, &madctl, 1);
    if (rc == 0)
        rc = fx_panel_command(p, d->invert ? FX_DCS_INVON : FX_DCS_INVOFF, NULL, 0);
    if (rc == 0)
        rc = fx_panel_command(p, FX_DCS_NORON, NULL, 0);
    if (rc == 0)
        rc = fx_panel_command(p, FX_DCS_DISPON, NULL, 0);
    if (rc == 0) {
        io->delay_ms(io_ctx, 20);
        rc = set_line(p, FX_PANEL_BL, 1);
    }
    return rc;
}

int fx_panel_fill(fx_panel_t *p, uint16_t rgb565)
{
    uint8_t buf[128];
    int rc = fx_panel_window(p, 0, 0, p->width, p->height);
    if (rc < 0)
        return rc;
    for (size_t i = 0; i < sizeof buf; i += 2)
        put16(buf + i, rgb565);
    size_t left = (size_t)p->width * (size_t)p->height * 2u;
    int async = p->async;
    p->async = 0;           /* buf lives on this stack frame */
    while (left && rc == 0) {
        size_t n = left < sizeof buf ? left : sizeof buf;
        rc = p->io->write(p->io_ctx, buf, n, 1);
        left -= n;
    }
    if (p->has_cs) {
        int rc2 = set_line(p, FX_PANEL_CS, 1);
        if (rc == 0)
            rc = rc2;
    }
    p->async = async;
    return rc;
}

int fx_panel_set_frame(fx_panel_t *p, int x, int y, int w, int h, int async)
{
    if (!p || w < 1 || h < 1 || x < 0 || y < 0 || x > p->width - w || y > p->height - h)
        return -EINVAL;
    int rc = fx_panel_sync(p);
    p->frame_x = x;
    p->frame_y = y;
    p->frame_w = w;
    p->frame_h = h;
    p->async = async && p->io->write_start;
    return rc;
}

int fx_panel_flush(void *ctx, int y0, int lines, const uint8_t *pixels)
{
    fx_panel_t *p = ctx;
    if (!pixels || y0 < 0 || lines < 1 || y0 > p->frame_h - lines)
        return -EINVAL;
    int rc = fx_panel_window(p, p->frame_x, p->frame_y + y0, p->frame_w, lines);
    if (rc == 0)
        rc = fx_panel_pixels(p, pixels, (size_t)lines * (size_t)p->frame_w * 2u);
    return rc;
}

/* One write is in flight at most (the next command waits for it), so a
 * buffer other than the pending one is free already. */
int fx_panel_wait(void *ctx, const uint8_t *pixels)
{
    fx_panel_t *p = ctx;
    return p->pending && p->pending_buf == pixels ? fx_panel_sync(p) : 0;
}

void fx_panel_target(fx_panel_t *p, fx_target_t *t, uint8_t *line_buf, uint8_t *line_buf2,
                     fx_depth_t *depth_buf, int band_lines)
{
    memset(t, 0, sizeof *t);
    t->line_buf = line_buf;
    t->line_buf2 = line_buf2;
    t->depth_buf = depth_buf;
    t->band_lines = band_lines;
    t->format = FX_FORMAT_RGB565;
    t->flush = fx_panel_flush;
    t->wait = fx_panel_wait;
    t->flush_ctx = p;
}
