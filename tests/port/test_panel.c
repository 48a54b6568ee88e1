/*
 * port/panel: every description and init table is valid and agrees with
 * its module's geometry; the driver sends the bytes the datasheets ask.
 */
#include <errno.h>
#include <string.h>

#include "../../port/panel/panel.h"
#include "../harness.h"

typedef struct table_check {
    int slpout, slpout_delay, colmod, colmod_value, forbidden, entries, after_slpout_vendor;
} table_check_t;

static int check_entry(void *ctx, uint8_t cmd, const uint8_t *params, uint8_t n, uint8_t delay)
{
    table_check_t *c = ctx;
    c->entries++;
    switch (cmd) {
    case FX_DCS_SLPOUT:
        c->slpout++;
        c->slpout_delay = delay;
        break;
    case FX_DCS_COLMOD:
        c->colmod++;
        c->colmod_value = n == 1 ? params[0] : -1;
        break;
    /* the driver's own: a table holding them would fight the rotation,
     * the inversion and the windows */
    case FX_DCS_MADCTL: case FX_DCS_DISPON: case FX_DCS_DISPOFF: case FX_DCS_CASET:
    case FX_DCS_RASET: case FX_DCS_RAMWR: case FX_DCS_RAMWRC: case FX_DCS_INVON:
    case FX_DCS_INVOFF: case FX_DCS_SWRESET: case FX_DCS_SLPIN:
        c->forbidden++;
        break;
    default:
        break;
    }
    return 0;
}

FX_TEST(panel_every_table_valid)
{
    int count = 0;
    for (int i = 0; fx_panel_list[i]; i++) {
        const fx_panel_desc_t *d = fx_panel_list[i];
        table_check_t c;
        memset(&c, 0, sizeof c);
        count++;
        CHECK_MSG(fx_panel_init_walk(d->init, d->init_len, check_entry, &c) == 0, "%s: table",
                  d->name);
        CHECK_MSG(c.entries > 0, "%s: empty table", d->name);
        CHECK_MSG(c.slpout == 1, "%s: %d SLPOUT", d->name, c.slpout);
        /* 5 ms before the next command, at least (ST7789V 9.1.12, ILI9341 8.2.12) */
        CHECK_MSG(c.slpout_delay >= 5, "%s: SLPOUT delay %d ms", d->name, c.slpout_delay);
        CHECK_MSG(c.colmod == 1 && (c.colmod_value & 0x07) == 5, "%s: COLMOD %d x, value 0x%x",
                  d->name, c.colmod, c.colmod_value);
        CHECK_MSG(c.forbidden == 0, "%s: %d driver-owned commands in the table", d->name,
                  c.forbidden);
        /* names unique, found */
        CHECK(fx_panel_find(d->name) == d);
        for (int j = 0; j < i; j++)
            CHECK_MSG(strcmp(fx_panel_list[j]->name, d->name) != 0, "%s twice", d->name);
    }
    CHECK_EQ(count, 7);
    CHECK(fx_panel_find("st7789x") == NULL);
    CHECK(fx_panel_find(NULL) == NULL);
}

/* The MADCTL of rotation r turns the picture r x 90 degrees clockwise, the
 * BGR bit is the glass's, and the offsets land the rotated window exactly
 * on the glass: for MV = 0, columns come from x (mirrored by MX), rows
 * from y (mirrored by MY); MV exchanges them (datasheet "address control"). */
FX_TEST(panel_offsets_match_glass)
{
    static const uint8_t rot[4] = {0, FX_MADCTL_MX | FX_MADCTL_MV, FX_MADCTL_MX | FX_MADCTL_MY,
                                   FX_MADCTL_MY | FX_MADCTL_MV};
    for (int i = 0; fx_panel_list[i]; i++) {
        const fx_panel_desc_t *d = fx_panel_list[i];
        CHECK_MSG(d->width > 0 && d->height > 0 && d->glass_x + d->width <= d->mem_width &&
                      d->glass_y + d->height <= d->mem_height,
                  "%s: glass outside the frame memory", d->name);
        for (int r = 0; r < 4; r++) {
            uint8_t m = d->madctl[r];
            CHECK_MSG((m & (FX_MADCTL_MX | FX_MADCTL_MY | FX_MADCTL_MV)) == rot[r],
                      "%s rotation %d: MADCTL 0x%02x", d->name, r, m);
            CHECK_MSG(!!(m & FX_MADCTL_BGR) == !!d->bgr, "%s rotation %d: BGR bit", d->name, r);
            int mx = !!(m & FX_MADCTL_MX), my = !!(m & FX_MADCTL_MY), mv = !!(m & FX_MADCTL_MV);
            int col_off = mx ? d->mem_width - d->width - d->glass_x : d->glass_x;
            int row_off = my ? d->mem_height - d->height - d->glass_y : d->glass_y;
            int want_x = mv ? row_off : col_off, want_y = mv ? col_off : row_off;
            CHECK_MSG(d->xoff[r] == want_x && d->yoff[r] == want_y,
                      "%s rotation %d: offsets %d/%d, the glass needs %d/%d", d->name, r,
                      d->xoff[r], d->yoff[r], want_x, want_y);
        }
    }
}

FX_TEST(panel_init_walk_rejects_truncated)
{
    static const uint8_t ok[] = {0x11, 0, 5, 0x3A, 1, 0x55, 0};
    static const uint8_t short_params[] = {0x3A, 2, 0x55, 0};
    static const uint8_t no_delay[] = {0x11, 0};
    CHECK_EQ(fx_panel_init_walk(ok, sizeof ok, NULL, NULL), 0);
    CHECK_EQ(fx_panel_init_walk(ok, sizeof ok - 1, NULL, NULL), -EINVAL);
    CHECK_EQ(fx_panel_init_walk(short_params, sizeof short_params, NULL, NULL), -EINVAL);
    CHECK_EQ(fx_panel_init_walk(no_delay, sizeof no_delay, NULL, NULL), -EINVAL);
    CHECK_EQ(fx_panel_init_walk(NULL, 0, NULL, NULL), 0);
    CHECK_EQ(fx_panel_init_walk(NULL, 3, NULL, NULL), -EINVAL);
}

/* ---- the driver's bytes, recorded --------------------------------------- */

typedef struct rec {
    uint8_t bytes[2048];
    uint8_t dc[2048];           /* the D/C level each byte went out with */
    int fast[2048];
    size_t n;
    int dc_level, cs_level, rst_low, cs_toggles, has_rst;
    unsigned delay_total;
    int fail_after;             /* > 0: the write after that many bytes fails */
} rec_t;

static int rec_write(void *ctx, const uint8_t *d, size_t n, int fast)
{
    rec_t *r = ctx;
    if (r->fail_after && r->n + n > (size_t)r->fail_after)
        return -EIO;
    for (size_t i = 0; i < n && r->n < sizeof r->bytes; i++, r->n++) {
        r->bytes[r->n] = d[i];
        r->dc[r->n] = (uint8_t)r->dc_level;
        r->fast[r->n] = fast;
    }
    return 0;
}

static int rec_line(void *ctx, fx_panel_line_t line, int level)
{
    rec_t *r = ctx;
    switch (line) {
    case FX_PANEL_DC: r->dc_level = level; return 0;
    case FX_PANEL_CS: r->cs_toggles += r->cs_level != level; r->cs_level = level; return 0;
    case FX_PANEL_RST:
        if (!r->has_rst)
            return -ENODEV;
        r->rst_low += !level;
        return 0;
    case FX_PANEL_BL: return -ENODEV;
    }
    return -EINVAL;
}

static int rec_start(void *ctx, const uint8_t *d, size_t n)
{
    return rec_write(ctx, d, n, 1);
}

static void rec_delay(void *ctx, unsigned ms)
{
    ((rec_t *)ctx)->delay_total += ms;
}

static const fx_panel_io_t rec_io = {.write = rec_write, .set_line = rec_line,
                                     .delay_ms = rec_delay};

FX_TEST(panel_band_is_one_window_and_ramwr)
{
    static rec_t r;
    fx_panel_t p;
    memset(&r, 0, sizeof r);
    r.has_rst = 1;
    CHECK_EQ(fx_panel_open(&p, fx_panel_find("st7789-135x240"), 1, &rec_io, &r), 0);
    CHECK_EQ(r.rst_low, 1);     /* hardware reset, no SWRESET */
    CHECK(r.delay_total >= 120 + 10);
    CHECK_EQ(p.width, 240);
    CHECK_EQ(p.height, 135);
    CHECK_EQ(r.cs_level, 1);
    /* a 3-line band of a 200-wide frame at (0, 0): rows 10..12 */
    static const uint8_t px[200 * 3 * 2] = {0x12, 0x34};
    CHECK_EQ(fx_panel_set_frame(&p, 0, 0, 200, 100, 1), 0);    /* no write_start: sync */
    r.n = 0;
    CHECK_EQ(fx_panel_flush(&p, 10, 3, px), 0);
    /* rotation 1 of the 135x240 module: column offset 40, row offset 53 */
    static const uint8_t want[] = {FX_DCS_CASET, 0, 40, 0, 40 + 199, FX_DCS_RASET, 0, 63, 0, 65,
                                   FX_DCS_RAMWR, 0x12, 0x34};
    static const uint8_t want_dc[] = {0, 1, 1, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
    CHECK_EQ(r.n, sizeof want - 2 + sizeof px);
    CHECK(memcmp(r.bytes, want, sizeof want) == 0);
    CHECK(memcmp(r.dc, want_dc, sizeof want_dc) == 0);
    CHECK(!r.fast[0] && !r.fast[1] && r.fast[11]);  /* commands slow, pixels fast */
    CHECK_EQ(r.cs_level, 1);
    /* out of the frame, out of the panel */
    CHECK_EQ(fx_panel_flush(&p, 98, 3, px), -EINVAL);
    CHECK_EQ(fx_panel_window(&p, 200, 0, 41, 1), -EINVAL);
    CHECK_EQ(fx_panel_set_frame(&p, 1, 0, 240, 10, 0), -EINVAL);
}

FX_TEST(panel_open_without_reset_line_sends_swreset)
{
    static rec_t r;
    fx_panel_t p;
    memset(&r, 0, sizeof r);
    CHECK_EQ(fx_panel_open(&p, fx_panel_find("ili9341"), 0, &rec_io, &r), 0);
    CHECK(r.n > 10);
    CHECK_EQ(r.bytes[0], FX_DCS_SWRESET);
    CHECK_EQ(r.dc[0], 0);
    CHECK(r.delay_total >= 150 + 120);
    /* the last commands: MADCTL (BGR), INVOFF, NORON, DISPON */
    CHECK_EQ(r.bytes[r.n - 1], FX_DCS_DISPON);
    CHECK_EQ(r.bytes[r.n - 2], FX_DCS_NORON);
    CHECK_EQ(r.bytes[r.n - 3], FX_DCS_INVOFF);
    CHECK_EQ(r.bytes[r.n - 4], FX_MADCTL_BGR);
    CHECK_EQ(r.bytes[r.n - 5], FX_DCS_MADCTL);
}

FX_TEST(panel_errors)
{
    static rec_t r;
    fx_panel_t p;
    fx_panel_io_t no_write = rec_io;
    fx_panel_io_t half_async = rec_io;
    memset(&r, 0, sizeof r);
    no_write.write = NULL;
    half_async.write_start = rec_start;     /* without write_wait */
    const fx_panel_desc_t *d = fx_panel_find("st7789");
    CHECK_EQ(fx_panel_open(&p, d, 4, &rec_io, &r), -EINVAL);
    CHECK_EQ(fx_panel_open(&p, d, -1, &rec_io, &r), -EINVAL);
    CHECK_EQ(fx_panel_open(&p, NULL, 0, &rec_io, &r), -EINVAL);
    CHECK_EQ(fx_panel_open(&p, d, 0, &no_write, &r), -EINVAL);
    CHECK_EQ(fx_panel_open(&p, d, 0, &half_async, &r), -EINVAL);
    /* a failing bus: the error comes back */
    r.fail_after = 20;
    CHECK_EQ(fx_panel_open(&p, d, 0, &rec_io, &r), -EIO);
    fx_panel_desc_t bad = *d;
    bad.init_len = (uint16_t)(d->init_len - 1);
    r.fail_after = 0;
    CHECK_EQ(fx_panel_open(&p, &bad, 0, &rec_io, &r), -EINVAL);
}
