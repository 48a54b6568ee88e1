/*
 * sim/panel: the model decodes the byte stream as a controller does, and
 * for every panel and rotation the picture that arrives through the
 * driver equals the direct render, turned as the rotation says.
 */
#include <stdlib.h>
#include <string.h>

#include "../../sim/panelsim.h"
#include "../harness.h"
#include "porttest.h"

static const sim_glass_t small_glass = {.mem_width = 8, .mem_height = 6, .x = 0, .y = 0,
                                        .width = 8, .height = 6};
static uint16_t mem[8 * 6];

static void cmd(sim_panel_t *p, uint8_t c, const uint8_t *d, size_t n)
{
    sim_panel_set_dc(p, 0);
    sim_panel_write(p, &c, 1);
    sim_panel_set_dc(p, 1);
    if (n)
        sim_panel_write(p, d, n);
}

static void ready(sim_panel_t *p)
{
    static const uint8_t colmod = 0x55;
    sim_panel_init(p, &small_glass, mem);
    sim_panel_set_cs(p, 0);
    cmd(p, FX_DCS_SLPOUT, NULL, 0);
    cmd(p, FX_DCS_COLMOD, &colmod, 1);
    cmd(p, FX_DCS_DISPON, NULL, 0);
}

static void window(sim_panel_t *p, int x0, int x1, int y0, int y1)
{
    uint8_t c[4] = {0, (uint8_t)x0, 0, (uint8_t)x1}, r[4] = {0, (uint8_t)y0, 0, (uint8_t)y1};
    cmd(p, FX_DCS_CASET, c, 4);
    cmd(p, FX_DCS_RASET, r, 4);
}

FX_TEST(simpanel_window_wrap_ramwr_ramwrc)
{
    sim_panel_t p;
    ready(&p);
    window(&p, 2, 4, 1, 2);     /* 3 x 2, inclusive */
    uint8_t px[16];
    for (int i = 0; i < 8; i++)
        px[2 * i] = 0, px[2 * i + 1] = (uint8_t)(i + 1);
    cmd(&p, FX_DCS_RAMWR, px, 16);      /* 8 pixels into 6: wraps to the origin */
    CHECK_EQ(mem[1 * 8 + 2], 7);        /* pixel 7 overwrote pixel 1 */
    CHECK_EQ(mem[1 * 8 + 3], 8);
    CHECK_EQ(mem[1 * 8 + 4], 3);
    CHECK_EQ(mem[2 * 8 + 2], 4);
    CHECK_EQ(mem[2 * 8 + 4], 6);
    CHECK_EQ(mem[1 * 8 + 5], 0);        /* outside the window: untouched */
    CHECK_EQ(mem[0 * 8 + 2], 0);
    /* RAMWRC continues after pixel 8 (at column 4, row 1) */
    uint8_t nine[2] = {0, 9};
    cmd(&p, FX_DCS_RAMWRC, nine, 2);
    CHECK_EQ(mem[1 * 8 + 4], 9);
    /* RAMWR restarts at the origin */
    uint8_t ten[2] = {0, 10};
    cmd(&p, FX_DCS_RAMWR, ten, 2);
    CHECK_EQ(mem[1 * 8 + 2], 10);
    CHECK_EQ(p.st.pixels, 10);
}

FX_TEST(simpanel_odd_bytes_and_cs_do_not_end_ramwr)
{
    sim_panel_t p;
    ready(&p);
    window(&p, 0, 7, 0, 5);
    cmd(&p, FX_DCS_RAMWR, NULL, 0);
    static const uint8_t a[3] = {0xAB, 0xCD, 0x12}, b[1] = {0x34};
    sim_panel_write(&p, a, 3);
    sim_panel_set_cs(&p, 1);            /* chip select toggles between chunks */
    sim_panel_write(&p, b, 1);          /* CS high: not received */
    sim_panel_set_cs(&p, 0);
    sim_panel_write(&p, b, 1);
    CHECK_EQ(mem[0], 0xABCD);
    CHECK_EQ(mem[1], 0x1234);
    CHECK_EQ(p.st.pixels, 2);
}

FX_TEST(simpanel_unknown_commands_and_sleep)
{
    sim_panel_t p;
    static const uint8_t colmod = 0x55, px[2] = {0xFF, 0xFF};
    sim_panel_init(&p, &small_glass, mem);
    sim_panel_set_cs(&p, 0);
    cmd(&p, FX_DCS_COLMOD, &colmod, 1);
    window(&p, 0, 0, 0, 0);
    cmd(&p, FX_DCS_RAMWR, px, 2);       /* asleep: lost */
    CHECK_EQ(mem[0], 0);
    CHECK_EQ(p.st.lost, 2);
    cmd(&p, FX_DCS_SLPOUT, NULL, 0);
    uint8_t vendor[4] = {0, 5, 0, 5};   /* looks like a CASET, is not one */
    cmd(&p, 0xE0, vendor, 4);
    cmd(&p, FX_DCS_RAMWR, px, 2);
    CHECK_EQ(mem[0], 0xFFFF);           /* the window is still (0, 0) */
    uint8_t rgb[8 * 6 * 3];
    sim_panel_show(&p, rgb);
    CHECK_EQ(rgb[0], 0);                /* nothing shows before DISPON */
    cmd(&p, FX_DCS_DISPON, NULL, 0);
    sim_panel_show(&p, rgb);
    CHECK_EQ(rgb[0], 255);
    /* 18-bit COLMOD (the reset value): pixel bytes are not decoded */
    cmd(&p, FX_DCS_SWRESET, NULL, 0);
    cmd(&p, FX_DCS_SLPOUT, NULL, 0);
    static const uint8_t zero[2] = {0, 0};
    cmd(&p, FX_DCS_RAMWR, zero, 2);
    CHECK_EQ(mem[0], 0xFFFF);
}

FX_TEST(simpanel_madctl_bgr_inversion)
{
    sim_panel_t p;
    sim_glass_t g = small_glass;
    ready(&p);
    uint8_t m = FX_MADCTL_MX | FX_MADCTL_MY;
    cmd(&p, FX_DCS_MADCTL, &m, 1);
    window(&p, 0, 0, 0, 0);
    static const uint8_t red[2] = {0xF8, 0x00};
    cmd(&p, FX_DCS_RAMWR, red, 2);
    CHECK_EQ(mem[5 * 8 + 7], 0xF800);   /* logical (0, 0) mirrored both ways */
    m = FX_MADCTL_MV;                   /* exchange: logical x walks the rows */
    cmd(&p, FX_DCS_MADCTL, &m, 1);
    window(&p, 3, 3, 1, 1);
    cmd(&p, FX_DCS_RAMWR, red, 2);
    CHECK_EQ(mem[3 * 8 + 1], 0xF800);
    uint8_t rgb[8 * 6 * 3];
    /* BGR glass without the MADCTL BGR bit: red shows blue */
    g.bgr = 1;
    g.inverted = 1;
    p.g = g;
    sim_panel_show(&p, rgb);
    size_t at = 3 * (5 * 8 + 7);
    CHECK(rgb[at] == 255 - 0 && rgb[at + 1] == 255 && rgb[at + 2] == 0);  /* inverted blue */
    cmd(&p, FX_DCS_INVON, NULL, 0);
    m = FX_MADCTL_BGR;
    cmd(&p, FX_DCS_MADCTL, &m, 1);
    sim_panel_show(&p, rgb);
    CHECK(rgb[at] == 255 && rgb[at + 1] == 0 && rgb[at + 2] == 0);
}

FX_TEST(simpanel_timing_and_bus_time)
{
    sim_panel_t p;
    sim_panel_init(&p, &small_glass, mem);
    p.timing = 1;
    sim_panel_set_cs(&p, 0);
    sim_panel_set_rst(&p, 0);
    sim_panel_set_rst(&p, 1);
    cmd(&p, FX_DCS_SLPOUT, NULL, 0);    /* too soon after the reset */
    CHECK_EQ(p.st.early, 1);
    CHECK_EQ(p.asleep, 1);
    sim_panel_advance_us(&p, 120000);
    cmd(&p, FX_DCS_SLPOUT, NULL, 0);
    CHECK_EQ(p.asleep, 0);
    cmd(&p, FX_DCS_DISPON, NULL, 0);    /* less than 5 ms after SLPOUT */
    CHECK_EQ(p.st.early, 2);
    CHECK_EQ(p.display_on, 0);
    /* 240 x 240 RGB565 at 40 MHz: 115200 x 8 / 40e6 s = 23.04 ms */
    CHECK_EQ(sim_panel_bus_us(115200, 40000000), 23040);
    CHECK_EQ(sim_panel_bus_us(1, 3), 2666667);
    CHECK_EQ(sim_panel_bus_us(5, 0), 0);
}

/* Every panel, every rotation, one and two line buffers. */
FX_TEST(simpanel_every_panel_rotation_equals_direct)
{
    fx_scene_t s;
    fx_render_opts_t opts;
    CHECK_EQ(pt_small_scene(&s, 72, 56), 0);
    static uint8_t direct[72 * 56 * 3];
    static uint8_t want[320 * 240 * 3];
    CHECK_EQ(pt_direct(&s, direct), 0);
    fx_render_opts_default(&opts);
    for (int i = 0; fx_panel_list[i]; i++) {
        for (int r = 0; r < 4; r++) {
            for (int async = 0; async < 2; async++) {
                sim_panel_run_t run = {.desc = fx_panel_list[i], .rotation = r,
                                       .band_lines = 5 + 6 * async, .async = async, .opts = &opts};
                char err[200];
                int rc = sim_panel_render(&s, &run, err, sizeof err);
                CHECK_MSG(rc == 0, "%s: %s", fx_panel_list[i]->name, err);
                if (rc)
                    continue;
                CHECK_EQ(sim_panel_expect(direct, 72, 56, r, want, run.width, run.height), 0);
                CHECK_MSG(memcmp(run.rgb, want, (size_t)run.width * run.height * 3) == 0,
                          "%s rotation %d async %d: picture differs", fx_panel_list[i]->name, r,
                          async);
                CHECK_EQ(run.frame.lost, 0);
                CHECK_EQ(run.init.early + run.frame.early, 0);
                CHECK_EQ(run.frame.pixels, 72 * 56);
                CHECK_EQ(run.async_writes, async ? run.windows : 0);
                free(run.rgb);
            }
        }
    }
}

FX_TEST(simpanel_st7789_sphere_bytes_per_frame)
{
    fx_scene_t s;
    sim_scene_mem_t m;
    fx_render_opts_t opts;
    static uint8_t direct[240 * 240 * 3], want[240 * 240 * 3];
    if (pt_load("peer/sphere.scene", &s, &m) != 0)
        return;
    CHECK_EQ(pt_direct(&s, direct), 0);
    fx_render_opts_default(&opts);
    for (int r = 0; r < 4; r++) {
        sim_panel_run_t run = {.desc = fx_panel_find("st7789"), .rotation = r, .band_lines = 16,
                               .async = 1, .opts = &opts};
        char err[200];
        CHECK_EQ(sim_panel_render(&s, &run, err, sizeof err), 0);
        CHECK_EQ(sim_panel_expect(direct, 240, 240, r, want, 240, 240), 0);
        CHECK_MSG(run.rgb && memcmp(run.rgb, want, sizeof want) == 0, "rotation %d differs", r);
        /* 15 bands: CASET + 4, RASET + 4, RAMWR, 240 x 16 x 2 pixel bytes each */
        CHECK_EQ(run.windows, 15);
        CHECK_EQ(run.frame.bytes, 15 * (5 + 5 + 1) + 240 * 240 * 2);
        free(run.rgb);
    }
    /* a scene larger than the panel is refused, nothing allocated */
    sim_panel_run_t run = {.desc = fx_panel_find("st7735-80x160"), .band_lines = 16, .opts = &opts};
    char err[200];
    CHECK_EQ(sim_panel_render(&s, &run, err, sizeof err), -1);
    CHECK(strstr(err, "80x160") != NULL);
    CHECK(run.rgb == NULL);
    sim_scene_free(&m);
}
