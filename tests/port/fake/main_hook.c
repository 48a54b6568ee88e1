/*
 * Linked into build/fixel-panel-fake: fixel-panel's own main on the fake
 * kernel of tests/port/fakedev.c, for tests/port.sh. Before main, the
 * environment sets the board up; at exit, what the panel's glass shows is
 * written to FIXEL_FAKE_OUT (PNG or PPM).
 *
 *   FIXEL_FAKE_PANEL   the module wired (default st7789)
 *   FIXEL_FAKE_OUT     where the picture goes (none when unset)
 *   FIXEL_FAKE_INUSE   a GPIO line offset held by someone else
 *   FIXEL_FAKE_FAIL    the SPI message (1-based) that fails with EIO
 *   FIXEL_FAKE_BUFSIZ  the spidev bufsiz module parameter
 *   FIXEL_FAKE_STATS   set: print the GPIO line sets and SPI messages at exit
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../../sim/png.h"
#include "../fakedev.h"

static uint16_t mem[240 * 320];
static sim_panel_t model;

static void write_picture(void)
{
    const char *out = getenv("FIXEL_FAKE_OUT");
    if (getenv("FIXEL_FAKE_STATS"))
        fprintf(stderr, "fixel-panel-fake: %llu GPIO line sets, %llu SPI messages, %llu bytes\n",
                (unsigned long long)fake.line_sets, (unsigned long long)fake.messages,
                (unsigned long long)fake.spi_bytes);
    if (!out)
        return;
    uint8_t *rgb = malloc((size_t)model.g.width * model.g.height * 3);
    img_error_t err;
    if (!rgb)
        return;
    sim_panel_show(&model, rgb);
    fake.active = 0;            /* the real file system from here */
    if (img_write(out, rgb, model.g.width, model.g.height, &err) != 0)
        fprintf(stderr, "fixel-panel-fake: %s\n", err.message);
    free(rgb);
}

__attribute__((constructor)) static void fake_board(void)
{
    const char *name = getenv("FIXEL_FAKE_PANEL");
    const fx_panel_desc_t *d = fx_panel_find(name ? name : "st7789");
    sim_glass_t g;
    if (!d) {
        fprintf(stderr, "fixel-panel-fake: unknown FIXEL_FAKE_PANEL\n");
        exit(2);
    }
    sim_glass_from_desc(&g, d);
    sim_panel_init(&model, &g, mem);
    model.timing = 1;
    fake_reset(&model);
    const char *v = getenv("FIXEL_FAKE_INUSE");
    if (v)
        fake.in_use = 1u << (atoi(v) & 31);
    v = getenv("FIXEL_FAKE_FAIL");
    if (v)
        fake.fail_message = atoi(v);
    v = getenv("FIXEL_FAKE_BUFSIZ");
    if (v) {
        snprintf(fake.bufsiz_text, sizeof fake.bufsiz_text, "%s\n", v);
        fake.bufsiz = (size_t)atoi(v);
    }
    fake.cmd_hz = 10000000u;
    atexit(write_picture);
}
