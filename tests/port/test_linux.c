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

/* Render `s` through the Linux board onto the panel `name` (rotation r);
 * compare with the direct render. Returns fx_render's or the open's rc. */
static int run_board(const fxl_board_cfg_t *cfg, const char *name, int r, const fx_scene_t *s,
                     int band, fxl_board_t *b, int compare)
{
    const fx_panel_desc_t *d = fx_panel_find(name);
    sim_glass_t g;
    fx_panel_t p;
    fx_target_t t;
    sim_glass_from_desc(&g, d);
    sim_panel_init(&model, &g, pmem);
    model.timing = 1;           /* delays arrive through the wrapped nanosleep */
    fake_reset(&model);
    fake.cmd_hz = cfg->cmd_hz;
    int rc = fxl_board_open(b, cfg);
    if (rc < 0)
        return rc;
    const fx_panel_io_t *io = fxl_board_io_for(b);
    int async = io->write_start != NULL;
    CHECK_EQ(async, cfg->spi && !cfg->sync);
    rc = fx_panel_open(&p, d, r, io, b);
    if (rc == 0)
        rc = fx_panel_fill(&p, 0);
    if (rc == 0)
        rc = fx_panel_set_frame(&p, 0, 0, s->width, s->height, async);
    size_t px = (size_t)band * (size_t)s->width, ws = fx_render_work_size(s);
    uint8_t *line = malloc(px * 4);
    fx_depth_t *depth = malloc(px * sizeof *depth);
    void *work = malloc(ws);
    if (rc == 0) {
        fx_panel_target(&p, &t, line, async ? line + px * 2 : NULL, depth, band);
        fx_render_opts_t opts;
        fx_render_opts_default(&opts);
        rc = fx_render(s, &opts, work, ws, &t);
    }
    if (rc == 0 && compare) {
        uint8_t *direct = malloc((size_t)s->width * s->height * 3);
        uint8_t *want = malloc((size_t)g.width * g.height * 3);
        uint8_t *got = malloc((size_t)g.width * g.height * 3);
        CHECK_EQ(pt_direct(s, direct), 0);
        CHECK_EQ(sim_panel_expect(direct, s->width, s->height, r, want, g.width, g.height), 0);
        sim_panel_show(&model, got);
        CHECK_MSG(memcmp(got, want, (size_t)g.width * g.height * 3) == 0,
                  "%s rotation %d: the picture differs from the direct render", name, r);
        CHECK_EQ(model.st.lost, 0);
        CHECK_EQ(model.st.early, 0);
        free(direct), free(want), free(got);
    }
    free(line), free(depth), free(work);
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
    CHECK_EQ(run_board(&c, "st7789", 1, &s, 16, &b, 1), 0);
    CHECK_EQ(fake.open_fds, 0);
    /* through the transfer thread, double-buffered */
    c.sync = 0;
    CHECK_EQ(run_board(&c, "st7789", 2, &s, 16, &b, 1), 0);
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
    static const char *const odd[] = {"777\n", "1\n"};
    for (int i = 0; i < 2; i++) {
        sim_glass_t g;
        sim_glass_from_desc(&g, fx_panel_find("st7735"));
        sim_panel_init(&model, &g, pmem);
        fake_reset(&model);
        size_t lim = (size_t)atoi(odd[i]);
        /* run_board resets the fake: set the limit through a wrapper run */
        fake.bufsiz = lim;
        snprintf(fake.bufsiz_text, sizeof fake.bufsiz_text, "%s", odd[i]);
        /* a copy of run_board's set-up that keeps bufsiz */
        const fx_panel_desc_t *d = fx_panel_find("st7735");
        fx_panel_t p;
        fx_target_t t;
        static uint8_t line[72 * 7 * 2];
        static fx_depth_t depth[72 * 7];
        static uint64_t work[8192];
        model.timing = 1;
        fake.cmd_hz = c.cmd_hz;
        CHECK_EQ(fxl_board_open(&b, &c), 0);
        CHECK_EQ(b.spi.bufsiz, lim);
        CHECK_EQ(fx_panel_open(&p, d, 1, &fxl_board_io, &b), 0);
        CHECK_EQ(fx_panel_fill(&p, 0), 0);
        CHECK_EQ(fx_panel_set_frame(&p, 0, 0, 72, 56, 0), 0);
        fx_panel_target(&p, &t, line, NULL, depth, 7);
        fx_render_opts_t opts;
        fx_render_opts_default(&opts);
        CHECK(fx_render_work_size(&s) <= sizeof work);
        CHECK_EQ(fx_render(&s, &opts, work, sizeof work, &t), 0);
        CHECK_EQ(fake.max_len, lim);
        uint8_t direct[72 * 56 * 3];
        static uint8_t want_img[128 * 160 * 3], got[128 * 160 * 3];
        CHECK_EQ(pt_direct(&s, direct), 0);
        CHECK_EQ(sim_panel_expect(direct, 72, 56, 1, want_img, 128, 160), 0);
        sim_panel_show(&model, got);
        CHECK_MSG(memcmp(got, want_img, sizeof got) == 0, "bufsiz %zu: picture differs", lim);
        fxl_board_close(&b);
    }
}

FX_TEST(linux_spidev_failed_transfer_reported)
{
    fx_scene_t s;
    fxl_board_t b;
    fxl_board_cfg_t c = spi_cfg();
    CHECK_EQ(pt_small_scene(&s, 72, 56), 0);
    /* fail the tenth message of the frame */
    sim_glass_t g;
    sim_glass_from_desc(&g, fx_panel_find("st7789"));
    sim_panel_init(&model, &g, pmem);
    fake_reset(&model);
    fx_panel_t p;
    CHECK_EQ(fxl_board_open(&b, &c), 0);
    CHECK(fxl_board_io_for(&b) == &fxl_board_io_async);
    CHECK_EQ(fx_panel_open(&p, fx_panel_find("st7789"), 0, fxl_board_io_for(&b), &b), 0);
    CHECK_EQ(fx_panel_fill(&p, 0), 0);
    CHECK_EQ(fx_panel_set_frame(&p, 0, 0, 72, 56, 1), 0);
    uint64_t before = fake.messages;
    fake.fail_message = (int)before + 10;
    static uint8_t line[2][72 * 2 * 2];
    static fx_depth_t depth[72 * 2];
    static uint64_t work[8192];
    fx_target_t t;
    fx_render_opts_t opts;
    fx_render_opts_default(&opts);
    fx_panel_target(&p, &t, line[0], line[1], depth, 2);
    CHECK_EQ(fx_render(&s, &opts, work, sizeof work, &t), -EIO);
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
    CHECK_EQ(run_board(&c, "st7735-80x160", 3, &s, 8, &b, 1), 0);
    /* about 8 x (1 + 2) line sets per byte: the bytes came from the toggles */
    CHECK(fake.line_sets > 80 * 160 * 2 * 8 * 2);
    CHECK_EQ(fake.spi_bytes, 0);
    CHECK_EQ(fake.open_fds, 0);
}
