/*
 * port/linux, on the fake kernel of fakedev.c: the real libgpiod and the
 * port's spidev code make their system calls, the bytes reach the
 * simulated panel, and the picture must equal the direct render.
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "../../port/linux/board.h"
#include "../../sim/panelsim.h"
#include "../harness.h"
#include "fakedev.h"
#include "porttest.h"

static uint16_t pmem[240 * 320];
static sim_panel_t model;

static fxl_board_cfg_t spi_cfg(void)
{
    fxl_board_cfg_t c = {.spi = "/dev/spidev0.0", .chip = "gpiochip0", .dc = "25", .rst = "27",
                         .bl = "18", .hz = 40000000u, .cmd_hz = 10000000u};
    return c;
}

static fxl_board_cfg_t bitbang_cfg(void)
{
    fxl_board_cfg_t c = {.chip = "pinctrl-test", .dc = "GPIO25", .rst = "27", .cs = "8",
                         .sclk = "11", .mosi = "10", .hz = 1000000u};
    return c;
}

/* The model of panel `name` (reset, timing on), the board opened with
 * cfg, the panel opened (rotation r), cleared, a w x h frame at (0, 0),
 * asynchronous when the board has its transfer thread. The fake must be
 * set up already. 0 or the first negative value. */
static int open_panel(const fxl_board_cfg_t *cfg, const char *name, int r, int w, int h,
                      fxl_board_t *b, fx_panel_t *p, int *async)
{
    const fx_panel_desc_t *d = fx_panel_find(name);
    sim_glass_t g;
    sim_glass_from_desc(&g, d);
    sim_panel_init(&model, &g, pmem);
    model.timing = 1;           /* delays arrive through the wrapped nanosleep */
    fake.panel = &model;
    fake.cmd_hz = cfg->cmd_hz;
    int rc = fxl_board_open(b, cfg);
    if (rc < 0)
        return rc;
    const fx_panel_io_t *io = fxl_board_io_for(b);
    *async = io->write_start != NULL;
    CHECK_EQ(*async, cfg->spi && !cfg->sync);
    rc = fx_panel_open(p, d, r, io, b);
    if (rc == 0)
        rc = fx_panel_fill(p, 0);
    if (rc == 0)
        rc = fx_panel_set_frame(p, 0, 0, w, h, *async);
    return rc;
}

/* Render s onto the open panel, bands of `band` lines (two buffers when
 * async). fx_render's result. */
static int render(fx_panel_t *p, const fx_scene_t *s, int band, int async)
{
    size_t px = (size_t)band * (size_t)s->width, ws = fx_render_work_size(s);
    uint8_t *line = malloc(px * 4);
    fx_depth_t *depth = malloc(px * sizeof *depth);
    void *work = malloc(ws);
    fx_target_t t;
    fx_render_opts_t opts;
    fx_render_opts_default(&opts);
    fx_panel_target(p, &t, line, async ? line + px * 2 : NULL, depth, band);
    int rc = line && depth && work ? fx_render(s, &opts, work, ws, &t) : -ENOMEM;
    free(line), free(depth), free(work);
    return rc;
}

/* The model's glass against the direct render of s turned by r. */
static void check_picture(const fx_scene_t *s, int r, const char *what)
{
    int gw = model.g.width, gh = model.g.height;
    uint8_t *direct = malloc((size_t)s->width * s->height * 3);
    uint8_t *want = malloc((size_t)gw * gh * 3), *got = malloc((size_t)gw * gh * 3);
    CHECK(direct && want && got);
    if (direct && want && got) {
        CHECK_EQ(pt_direct(s, direct), 0);
        CHECK_EQ(sim_panel_expect(direct, s->width, s->height, r, want, gw, gh), 0);
        sim_panel_show(&model, got);
        CHECK_MSG(memcmp(got, want, (size_t)gw * gh * 3) == 0,
                  "%s, rotation %d: the picture differs from the direct render", what, r);
        CHECK_EQ(model.st.lost, 0);
        CHECK_EQ(model.st.early, 0);
    }
    free(direct), free(want), free(got);
}

/* The whole path on a fresh fake: open, render, compare, close. */
static int run_board(const fxl_board_cfg_t *cfg, const char *name, int r, const fx_scene_t *s,
                     int band, fxl_board_t *b)
{
    fx_panel_t p;
    int async;
    fake_reset(&model);
    int rc = open_panel(cfg, name, r, s->width, s->height, b, &p, &async);
    if (rc == 0)
        rc = render(&p, s, band, async);
    if (rc == 0)
        check_picture(s, r, name);
    fxl_board_close(b);
    return rc;
}

FX_TEST(linux_spidev_picture_equals_direct)
{
    fx_scene_t s;
    sim_scene_mem_t m;
    fxl_board_t b;
    fxl_board_cfg_t c = spi_cfg();
    if (pt_load("peer/sphere.scene", &s, &m) != 0)
        return;
    /* in the renderer's thread */
    c.sync = 1;
    CHECK_EQ(run_board(&c, "st7789", 1, &s, 16, &b), 0);
    CHECK_EQ(fake.open_fds, 0);
    /* through the transfer thread, double-buffered */
    c.sync = 0;
    CHECK_EQ(run_board(&c, "st7789", 2, &s, 16, &b), 0);
    CHECK(b.write_ns > 0);
    CHECK_EQ(fake.mode_set, 0);
    CHECK_EQ(fake.hz_set, 40000000u);
    CHECK(fake.max_len <= 4096 && fake.max_len == 4096);    /* 7680-byte bands: chunked */
    CHECK(fake.cmd_msgs_slow > 20);                          /* commands at --cmd-hz */
    CHECK_EQ(fake.cmd_msgs_fast, 0);
    CHECK_EQ(fake.level[18], 1);                             /* backlight on */
    CHECK_EQ(model.st.resets, 1);                            /* through the reset line */
    CHECK_EQ(fake.open_fds, 0);                              /* everything closed */
    CHECK_EQ(fake.requested, 0);                             /* every line released */
    sim_scene_free(&m);
}

FX_TEST(linux_spidev_chunks_at_odd_bufsiz)
{
    fx_scene_t s;
    fxl_board_t b;
    fxl_board_cfg_t c = spi_cfg();
    CHECK_EQ(pt_small_scene(&s, 72, 56), 0);
    static const char *const text[] = {"777\n", "1\n", "", "junk\n", "0\n"};
    static const size_t want[] = {777, 1, 4096, 4096, 4096};
    for (int i = 0; i < 5; i++) {
        sim_glass_t g;
        sim_glass_from_desc(&g, fx_panel_find("st7735"));
        sim_panel_init(&model, &g, pmem);
        fake_reset(&model);
        snprintf(fake.bufsiz_text, sizeof fake.bufsiz_text, "%s", text[i]);
        CHECK_EQ(fxl_spi_read_bufsiz(FXL_SPI_BUFSIZ_PATH), want[i]);
    }
    /* the whole frame through 777-byte and 1-byte messages */
    static const size_t odd[] = {777, 1};
    for (int i = 0; i < 2; i++) {
        fx_panel_t p;
        int async;
        fake_reset(&model);
        fake.bufsiz = odd[i];
        snprintf(fake.bufsiz_text, sizeof fake.bufsiz_text, "%zu\n", odd[i]);
        CHECK_EQ(open_panel(&c, "st7735", 1, 72, 56, &b, &p, &async), 0);
        CHECK_EQ(b.spi.bufsiz, odd[i]);
        CHECK_EQ(render(&p, &s, 7, async), 0);
        CHECK_EQ(fake.max_len, odd[i]);
        check_picture(&s, 1, "odd bufsiz");
        fxl_board_close(&b);
    }
}

FX_TEST(linux_spidev_failed_transfer_reported)
{
    fx_scene_t s;
    fxl_board_t b;
    fx_panel_t p;
    int async;
    fxl_board_cfg_t c = spi_cfg();
    CHECK_EQ(pt_small_scene(&s, 72, 56), 0);
    fake_reset(&model);
    CHECK_EQ(open_panel(&c, "st7789", 0, 72, 56, &b, &p, &async), 0);
    CHECK(async);               /* the failure comes back from the transfer thread */
    uint64_t before = fake.messages;
    fake.fail_message = (int)before + 10;   /* the tenth message of the frame */
    CHECK_EQ(render(&p, &s, 2, async), -EIO);
    CHECK(strstr(b.err, "/dev/spidev0.0") && strstr(b.err, "SPI transfer"));
    CHECK_EQ(fake.messages, before + 10);   /* the frame stopped at the failure */
    fxl_board_close(&b);
    CHECK_EQ(fake.open_fds, 0);
}

FX_TEST(linux_missing_devices)
{
    fxl_board_t b;
    fxl_board_cfg_t c = spi_cfg();
    fake_reset(NULL);
    fake.spi_present = 0;
    CHECK_EQ(fxl_board_open(&b, &c), -ENOENT);
    CHECK(strstr(b.err, "/dev/spidev0.0") && strstr(b.err, "dtparam=spi=on"));
    fake_reset(NULL);
    fake.spi_eacces = 1;
    CHECK_EQ(fxl_board_open(&b, &c), -EACCES);
    CHECK(strstr(b.err, "'spi' group") != NULL);
    fake_reset(NULL);
    c.chip = "gpiochip7";
    CHECK(fxl_board_open(&b, &c) < 0);
    CHECK(strstr(b.err, "gpiochip7") && strstr(b.err, "gpiodetect"));
    CHECK_EQ(fake.open_fds, 0);         /* the spidev opened first is closed again */
    c = spi_cfg();
    c.dc = "40";                        /* the chip has 32 lines */
    CHECK(fxl_board_open(&b, &c) < 0);
    CHECK(strstr(b.err, "40") && strstr(b.err, "32 lines"));
    c.dc = "NO_SUCH_LINE";
    CHECK(fxl_board_open(&b, &c) < 0);
    CHECK(strstr(b.err, "NO_SUCH_LINE") != NULL);
    CHECK_EQ(fake.open_fds, 0);
    CHECK_EQ(fake.requested, 0);
    /* a refused SPI mode is a warning */
    fake_reset(NULL);
    fake.spi_refuse_mode = 1;
    c = spi_cfg();
    c.mode = 3;
    CHECK_EQ(fxl_board_open(&b, &c), 0);
    CHECK(strstr(b.warn, "mode 3") != NULL);
    fxl_board_close(&b);
}

FX_TEST(linux_line_in_use)
{
    fxl_board_t b;
    fxl_board_cfg_t c = spi_cfg();
    fake_reset(NULL);
    fake.in_use = 1u << 27;             /* the reset line belongs to someone else */
    CHECK_EQ(fxl_board_open(&b, &c), -EBUSY);
    CHECK(strstr(b.err, "reset") && strstr(b.err, "27") && strstr(b.err, "in use") &&
          strstr(b.err, "spi0 CS0"));
    CHECK_EQ(fake.requested, 0);        /* D/C, requested before, is released again */
    CHECK_EQ(fake.open_fds, 0);
    /* the same line twice */
    fake_reset(NULL);
    c.bl = "25";
    CHECK_EQ(fxl_board_open(&b, &c), -EBUSY);
    CHECK(strstr(b.err, "backlight") != NULL);
    CHECK_EQ(fxl_gpio_api(), FXL_GPIOD_MAJOR >= 2 ? 2 : 1);
}

FX_TEST(linux_bitbang_picture_equals_direct)
{
    fx_scene_t s;
    fxl_board_t b;
    fxl_board_cfg_t c = bitbang_cfg();
    CHECK_EQ(pt_small_scene(&s, 72, 56), 0);
    CHECK_EQ(run_board(&c, "st7735-80x160", 3, &s, 8, &b), 0);
    /* about 8 x (1 + 2) line sets per byte: the bytes came from the toggles */
    CHECK(fake.line_sets > 80 * 160 * 2 * 8 * 2);
    CHECK_EQ(fake.spi_bytes, 0);
    CHECK_EQ(fake.open_fds, 0);
}
