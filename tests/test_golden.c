/*
 * Golden images: bundled scenes rendered and compared byte for byte with
 * the PNG files in tests/golden/. They change only through `make update-golden`
 * (FIXEL_UPDATE_GOLDEN=1), which rewrites them; review the new images
 * before committing them. The images are RGB888; a build without it
 * (FX_ENABLE_RGB888=0) renders RGB565 and compares with the golden image
 * truncated to 5/6/5 bits (fixel/pixel.h), and cannot update them.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../sim/load.h"
#include "../sim/png.h"
#include "harness.h"
#include "testutil.h"

static void golden(const char *scene_rel, int shading, const char *name)
{
    char path[512], gpath[512], err[512];
    fx_scene_t s;
    sim_scene_mem_t mem;
    uint8_t *rgb, *want = NULL;
    int w = 0, h = 0;
    img_error_t ierr;

    memset(&mem, 0, sizeof mem);
    snprintf(path, sizeof path, "%s/../scenes/%s", fx_test_dir, scene_rel);
    snprintf(gpath, sizeof gpath, "%s/golden/%s.png", fx_test_dir, name);
    if (sim_load_scene(path, &s, &mem, err, sizeof err) < 0) {
        CHECK_MSG(0, "%s", err);
        return;
    }
    rgb = calloc((size_t)s.width * (size_t)s.height, 3);
    CHECK_EQ(tu_render(&s, shading, 16, TU_FORMAT, rgb, NULL), 0);
    if (getenv("FIXEL_UPDATE_GOLDEN") && !FX_ENABLE_RGB888) {
        CHECK_MSG(0, "%s: golden images are RGB888: update them from a build with FX_ENABLE_RGB888", name);
    } else if (getenv("FIXEL_UPDATE_GOLDEN")) {
        CHECK_MSG(img_write(gpath, rgb, s.width, s.height, &ierr) == 0, "%s", ierr.message);
        printf("updated %s\n", gpath);
    } else if (img_read(gpath, &want, &w, &h, &ierr) < 0) {
        CHECK_MSG(0, "%s (run make update-golden to create it)", ierr.message);
    } else {
        size_t n = (size_t)s.width * (size_t)s.height * 3, diff = 0;
        CHECK_EQ(w, s.width);
        CHECK_EQ(h, s.height);
        if (w == s.width && h == s.height)
            for (size_t i = 0; i < n; i++)
                diff += rgb[i] != tu_chan(want[i], (int)(i % 3));
        CHECK_MSG(diff == 0, "%s: %zu bytes differ from %s", name, diff, gpath);
    }
    free(want);
    free(rgb);
    sim_scene_free(&mem);
}

FX_TEST(golden_sphere_flat) { golden("peer/sphere.scene", FX_SHADE_FLAT, "sphere-flat"); }
FX_TEST(golden_sphere_gouraud) { golden("peer/sphere.scene", FX_SHADE_GOURAUD, "sphere-gouraud"); }
FX_TEST(golden_sphere_phong) { golden("peer/sphere.scene", FX_SHADE_PHONG, "sphere-phong"); }
FX_TEST(golden_trio) { golden("peer/trio.scene", -1, "trio"); }
FX_TEST(golden_demo) { golden("demo.scene", -1, "demo"); }
/* every object flat: the face colours of several objects and lights */
FX_TEST(golden_demo_flat) { golden("demo.scene", FX_SHADE_FLAT, "demo-flat"); }
FX_TEST(golden_shadow_plane) { golden("shadow/plane.scene", -1, "shadow-plane"); }

/* A scene in each mode, drawn in bands of 1, 3, 16 and 17 lines
 * (triangles set up once and kept from band to band in the set-up cache,
 * FX_SETUP_CACHE: more of them straddle a band edge than there are slots at
 * 1-3 lines; their row walks and, from the first band that tests depth,
 * their depth plane carried over) equals the one-band image (nothing kept)
 * byte for byte, and in RGB565 that image truncated to 5/6/5 bits (in a
 * build without RGB888 the image is RGB565's, and golden() checks it
 * against the RGB888 golden images). */
static void bands_equal_one_band(const char *scene)
{
    char path[512], err[512];
    fx_scene_t s;
    sim_scene_mem_t mem;
    static const int bands[] = {1, 3, 16, 17};

    memset(&mem, 0, sizeof mem);
    snprintf(path, sizeof path, "%s/../scenes/%s", fx_test_dir, scene);
    if (sim_load_scene(path, &s, &mem, err, sizeof err) < 0) {
        CHECK_MSG(0, "%s", err);
        return;
    }
    size_t n = (size_t)s.width * (size_t)s.height * 3;
    uint8_t *one = calloc(n, 1), *img = calloc(n, 1);
    for (int mode = FX_SHADE_FLAT; mode <= FX_SHADE_PHONG; mode++) {
        if (!tu_mode_enabled(mode))
            continue;
        CHECK_EQ(tu_render(&s, mode, s.height, TU_FORMAT, one, NULL), 0);
        for (size_t i = 0; i < sizeof bands / sizeof bands[0]; i++) {
            memset(img, 0, n);
            CHECK_EQ(tu_render(&s, mode, bands[i], TU_FORMAT, img, NULL), 0);
            CHECK_MSG(memcmp(one, img, n) == 0, "%s: mode %d, band %d differs from one band", scene, mode,
                      bands[i]);
        }
        if (FX_ENABLE_RGB565 && FX_ENABLE_RGB888) { /* RGB565: the RGB888 image truncated to 5/6/5 bits (its own span loops) */
            size_t bad = 0;
            CHECK_EQ(tu_render(&s, mode, 16, FX_FORMAT_RGB565, img, NULL), 0);
            for (size_t i = 0; i < n; i++)
                bad += img[i] != (one[i] & (i % 3 == 1 ? 0xFC : 0xF8));
            CHECK_MSG(bad == 0, "%s: mode %d, RGB565: %zu bytes differ from the RGB888 image", scene, mode, bad);
        }
    }
    free(one);
    free(img);
    sim_scene_free(&mem);
}

FX_TEST(golden_sphere_bands_equal_one_band) { bands_equal_one_band("peer/sphere.scene"); }
/* three objects: bands with and without the depth test */
FX_TEST(golden_trio_bands_equal_one_band) { bands_equal_one_band("peer/trio.scene"); }
