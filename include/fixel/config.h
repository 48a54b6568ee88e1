/*
 * fixel compile-time configuration.
 *
 * Every option is defaulted with #ifndef; override with -DNAME=VALUE.
 * Each lists its legal values and what it costs.
 */
#ifndef FIXEL_CONFIG_H
#define FIXEL_CONFIG_H

/* Sub-pixel bits of the snapped screen vertex positions: 4..8.
 * More bits = vertices closer to their exact position, same cost per pixel
 * (make bench: the peer sphere's coverage differs from the exact
 * reference on 0.092 % of pixels at 4 bits, 0.010 % at 8).
 * Bound: the edge-function setup works in 64-bit, so any value 4..8 is safe. */
#ifndef FX_SUBPIXEL_BITS
#define FX_SUBPIXEL_BITS 8
#endif

/* Maximum number of lights in a scene: 1..8 (SCENE-FORMAT allows 8).
 * RAM: ~100 bytes per light in the scene and the frame plan. */
#ifndef FX_MAX_LIGHTS
#define FX_MAX_LIGHTS 8
#endif

/* Depth band element width: 16 or 32 bits. Depth is stored as near/w
 * (larger = nearer). 16 bits: 2 bytes per pixel of the band. */
#ifndef FX_DEPTH_BITS
#define FX_DEPTH_BITS 16
#endif

/* Perspective-correct interpolation: 1 = exact per pixel (a reciprocal per
 * pixel, table + Newton, no divide), 0 = affine in screen space (cheaper,
 * wrong on large slanted triangles). */
#ifndef FX_PERSPECTIVE
#define FX_PERSPECTIVE 1
#endif

/* Gouraud colours in straight runs between exact knots (FX_PERSPECTIVE 1,
 * spans of 12 pixels or more): a span is cut into runs of at most
 * FX_GOURAUD_RUN pixels whose end colours are perspective-correct (a
 * reciprocal each), and the pixels between take the straight line between
 * them wherever that line provably stays within FX_GOURAUD_TOL / 256 LSB
 * of the perspective-correct colour (the bound |colour change| |P change|
 * / (4 P_min) over the run, P = 1/w); a run where it does not is halved
 * until it does. FX_GOURAUD_TOL 0..192: 0 = the per-pixel reciprocal
 * everywhere (the images before this option); with the knots', the line
 * steps' and the vertex colours' errors (below 1/8 LSB) a pixel's colour
 * stays within tol / 256 + 1/8 < 1 LSB of the exact one before rounding,
 * so its 8-bit value within one step of the exact colour rounded.
 * Default 128 (1/2 LSB). FX_GOURAUD_RUN a power of two in 2..64, default
 * 64. Cost: Cortex-M0 -Os code
 * +3.8 KB in the full configuration, +2.5 KB with every other option off
 * (tools/bench/configsize.sh; its min-gouraud sets 0); the peer sphere's
 * Gouraud frame -12.5 % host, -1.3 % Cortex-M0 (README "Benchmark"). */
#ifndef FX_GOURAUD_TOL
#define FX_GOURAUD_TOL 128
#endif

/* Phong colour runs (FX_SHADE_SPAN; triangles whose samples the set-up
 * interpolates, their spans where P fits 32 bits; src/raster.c
 * span_phong_tri_runs_loop): the evaluator's colour only at knots at most
 * FX_PHONG_RUN pixels apart (2..64), straight lines between them. A run's
 * two halves are lines where the line over the whole run passes within
 * 4 FX_PHONG_TOL / 256 LSB of the colour at its middle (a quadratic colour
 * is then within FX_PHONG_TOL / 256 of each half's line), its three
 * knots agree on clamping and on which lights light them and no specular
 * lobe is narrower than the run where it matters; else the run is halved
 * (a heuristic, not a bound: tests/test_span.c keeps its scenes within
 * 1 LSB of the evaluator at every pixel). FX_PHONG_TOL 0..128: 0 = the evaluator at every pixel (the
 * images before this option). Default 64 (1/4 LSB), run 32. Cost:
 * Cortex-M0 -Os code +2.4 KB in the full configuration (at 57d0609:
 * 75,783 against 73,383 bytes); the peer sphere's Phong frame -10 % host,
 * -13 % Cortex-M0 instructions against FX_PHONG_TOL=0 (README
 * "Benchmark"). */
#ifndef FX_PHONG_TOL
#define FX_PHONG_TOL 64
#endif
#ifndef FX_PHONG_RUN
#define FX_PHONG_RUN 32
#endif
#ifndef FX_GOURAUD_RUN
#define FX_GOURAUD_RUN 64
#endif

/* Shadow buffers (`shadows buffer N`): 1 = compiled in, 0 = removed
 * (fx_render then refuses such a scene with -ENOTSUP). Code: the largest
 * optional part (README "Build configurations"). FX_MAX_SHADOW_LIGHTS: lights flagged `shadow` a
 * frame can honour, 1..8; each costs 12 bytes per vertex of Gouraud
 * objects' vertex record (all vertices: 4 * (6 + 3 * this) bytes of
 * attributes) and N * N * 2 bytes of workspace for its map. */
#ifndef FX_ENABLE_SHADOWS
#define FX_ENABLE_SHADOWS 1
#endif
#ifndef FX_MAX_SHADOW_LIGHTS
#define FX_MAX_SHADOW_LIGHTS 2
#endif

/* Triangle IDs per pixel, for measuring coverage against a reference:
 * 1 = the target carries an id band (4 bytes per pixel of the band) that
 * receives 1 + the global triangle index of each pixel written (0 where
 * only background is). Costs a store per pixel; off in products. */
#ifndef FX_TRACK_IDS
#define FX_TRACK_IDS 0
#endif

/*
 * Optional features: 1 = compiled in (default), 0 = removed. A scene that
 * needs a removed feature is refused by fx_render with -ENOTSUP (shading
 * modes: -EINVAL), except specular, which is then left out of the
 * illumination. Cost: Cortex-M0 -Os code bytes of the render path, the
 * full configuration's minus that of the full one with only this switch at
 * 0, is what `sh tools/bench/configsize.sh no-NAME` prints (NAME: flat,
 * gouraud, phong, shadows, pcf, plane-shadows, spot, specular, rgb888,
 * rgb565, depth-skip, framestate); README "Build configurations" has the
 * figures. Switches interact (spot and specular share the power
 * function), so the savings of several together differ from the sum.
 */

/* Shading models (FX_SHADE_*). At least one. Code: each its span loops and
 * set-up; Phong also the span evaluator (FX_SHADE_SPAN). */
#ifndef FX_ENABLE_FLAT
#define FX_ENABLE_FLAT 1
#endif
#ifndef FX_ENABLE_GOURAUD
#define FX_ENABLE_GOURAUD 1
#endif
#ifndef FX_ENABLE_PHONG
#define FX_ENABLE_PHONG 1
#endif

/* Per-pixel Phong by the span evaluator (fixel/shade.h): 1 = the light and
 * half vectors are evaluated at sample points (a triangle's quadratic
 * nodes, or runs along a span) and interpolated where the checks find that
 * within 0.5 LSB of the colour, the colour itself a quadratic where it is
 * smooth; per pixel only the normal is renormalised. 0 = the general
 * evaluator at every pixel (fx_shade_point, ~3x the instructions on the
 * peer sphere). Scenes it does not cover (spot lights, the Phong
 * reflection-vector model, attenuation that can exceed 1, no light) take the
 * general evaluator either way. */
#ifndef FX_SHADE_SPAN
#define FX_SHADE_SPAN 1
#endif

/* Gouraud colours as quadratics over each triangle (fixel/quad.h): 1 = the
 * perspective-correct colour is fitted by a quadratic of the pixel position
 * where that stays within 1/16 LSB of it at four check points, then stepped
 * with two 32-bit additions per channel and pixel (quad32); 0 = a
 * reciprocal and three products per pixel (gouraud_span32). The fit's
 * set-up outweighs that on the peer sphere (~100 pixels per triangle and
 * band): 1 costs 24 % more on the host and 47 % more on Cortex-M0 (make
 * bench, configuration gquad at 0ea7aa5: 3,547,558 / 7,934,120 against
 * 2,856,220 / 5,397,080). */
#ifndef FX_GOURAUD_QUAD
#define FX_GOURAUD_QUAD 0
#endif

/* Triangle set-ups kept from band to band: a triangle that spans several
 * bands is set up (its planes, and for Phong the span evaluator's samples
 * and quadratics) once instead of once per band, and its row walks go on
 * from where the band above left them. Slots of one set-up each (in a
 * frame with Phong 1,296 bytes on Cortex-M0, 1,312 on a 64-bit host;
 * without, 832 / 848): the render workspace grows by FX_SETUP_CACHE times
 * that; a triangle that finds every slot taken is set up again in its next
 * band. 0 = no cache. On the peer sphere (16-line bands; make bench,
 * configurations default, cache8, cache0 at 0ea7aa5; host / Cortex-M0
 * instructions per frame): Phong 10.57 M / 19.4 M with 16 slots, 12.98 M /
 * 24.7 M with 8, 16.05 M / 31.8 M with none; Gouraud 2.86 M / 5.40 M
 * against 3.09 M / 6.30 M without; flat 1.28 M / 2.55 M against 1.31 M /
 * 2.68 M. Images are the same. With it a Phong frame also keeps 16
 * vertex samples and 16 edge samples (96 bytes each on a 64-bit host,
 * 88 on Cortex-M0: the triangles around a vertex share its sample, the
 * two of an edge its middle's; src/raster.c struct vsample): the peer
 * sphere's Phong 8,498,398 -> 8,306,249 host, 14,642,520 -> 14,406,600
 * Cortex-M0 instructions with the vertex samples (make bench-quick), the
 * edge samples then 8,267,140 -> 8,168,122 and 13,403,000 -> 13,247,080
 * (and 1,920 bytes more workspace on the host: 74,312 with both; 73,800
 * since the colours are kept in 32 bits). */
#ifndef FX_SETUP_CACHE
#define FX_SETUP_CACHE 16
#endif

/* The arithmetic for targets whose 64-bit products are library calls
 * (Cortex-M0: ~50 instructions each): a span's length times a step from
 * 32-bit halves instead of one 64-bit product; 0 where the product is one
 * instruction. Same bits either way. Default: 1 where pointers are 32 bits.
 * (The planes and quadratics a span starts from are 32-bit on every target
 * since the planes' reference pixel (plane32) and quad32; this switch used
 * to step them from row to row in 64 bits.) */
#ifndef FX_ROW_STEP
#if defined(__SIZEOF_POINTER__) && __SIZEOF_POINTER__ <= 4
#define FX_ROW_STEP 1
#else
#define FX_ROW_STEP 0
#endif
#endif

/* Phong triangles whose colour may be one quadratic (the span evaluator's
 * tri_col path, ~5x cheaper per pixel than the per-pixel sum): besides the
 * fit holding within 1/4 LSB at seven check nodes, a specular lobe must be
 * wide against the triangle: sqrt(shininess) times the spread of its normals
 * and half vectors (radians) at most FX_PHONG_COL_LOBE / 4, or its peak far
 * from the triangle. 4 = a lobe at least as wide as the triangle; the
 * default 11 (2.75) lets the check nodes judge lobes down to about a third
 * of it, measured by the benchmark (configuration lobe4). 1..64. */
#ifndef FX_PHONG_COL_LOBE
#define FX_PHONG_COL_LOBE 11
#endif

/* Longest run of pixels between two sample points of the span evaluator:
 * 1..64, a power of two. Longer = fewer sample points where the light and
 * half vectors turn slowly (the adaptive test splits a run that turns
 * faster); the benchmark compares 4, 8 and 16. */
#ifndef FX_SHADE_SPAN_RUN
#define FX_SHADE_SPAN_RUN 8
#endif

/* Specular power table of the span evaluator: 2^FX_POW_TABLE_BITS + 1
 * entries of 16 bits per material (514 bytes at 8), interpolated linearly in
 * t = A (1 - h.m), steps of t <= 16 / 2^bits: error <= 2^(5 - 2 bits) of full
 * intensity (0.12 LSB at 8 bits, 0.03 at 9). 6..10. */
#ifndef FX_POW_TABLE_BITS
#define FX_POW_TABLE_BITS 8
#endif

/* Ground-plane shadows (`shadows plane A B C D`, fixel/planeshadow.h),
 * built on the shadow code: needs FX_ENABLE_SHADOWS, defaults to it. 0: such
 * a scene is refused. */
#ifndef FX_ENABLE_PLANE_SHADOWS
#define FX_ENABLE_PLANE_SHADOWS FX_ENABLE_SHADOWS
#endif

/* Spot lights (`light spot`): the cone and exponent factor. 0: a scene
 * with a spot light is refused. Code: the cone and exponent terms. */
#ifndef FX_ENABLE_SPOT
#define FX_ENABLE_SPOT 1
#endif

/* Specular highlights (blinn and phong terms, the power function).
 * 0: only ambient and diffuse are computed (scenes still render, without
 * highlights). Code: the specular terms (with spot lights also off, the
 * power function goes too). */
#ifndef FX_ENABLE_SPECULAR
#define FX_ENABLE_SPECULAR 1
#endif

/* Line-buffer pixel formats (fx_format_t). At least one; with only one,
 * the format is a compile-time constant in every span loop. 0: a target of
 * that format is refused. Code: a copy of every span loop per format. */
#ifndef FX_ENABLE_RGB888
#define FX_ENABLE_RGB888 1
#endif
#ifndef FX_ENABLE_RGB565
#define FX_ENABLE_RGB565 1
#endif

/* The 2 x 2 percentage-closer filter of shadow buffers (fx_render_opts_t
 * shadow_pcf). Needs FX_ENABLE_SHADOWS; defaults to it. 0: the shadow_pcf
 * option is ignored (hard test). Code: the filtered test. */
#ifndef FX_SHADOW_PCF
#define FX_SHADOW_PCF FX_ENABLE_SHADOWS
#endif

/* Band-level depth-test skip (fixel/bin.h): bands where no pixel can be
 * covered twice skip the depth test and the depth clear. Costs a test per
 * pixel of the span loops; 0 = the depth test everywhere. Code: the
 * per-band decision (fx_bins_depth_needed). */
#ifndef FX_ENABLE_DEPTH_SKIP
#define FX_ENABLE_DEPTH_SKIP 1
#endif

/* Changed-band skipping between frames (fixel/framestate.h): per-band
 * hashes. 0: fx_render_opts_t.state is refused. Code: src/framestate.c;
 * RAM: the caller's state, 24 + 8 bytes per band. */
#ifndef FX_ENABLE_FRAMESTATE
#define FX_ENABLE_FRAMESTATE 1
#endif

/* Assertion handler for caller programming errors (never for bad input,
 * which gets a negative return). Define FX_ASSERT(x) to your own handler,
 * or FX_NO_ASSERT to compile them out. */
#ifndef FX_ASSERT
#ifdef FX_NO_ASSERT
#define FX_ASSERT(x) ((void)0)
#else
#include <assert.h>
#define FX_ASSERT(x) assert(x)
#endif
#endif

#if FX_SUBPIXEL_BITS < 4 || FX_SUBPIXEL_BITS > 8
#error "FX_SUBPIXEL_BITS must be 4..8"
#endif
#if FX_MAX_LIGHTS < 1 || FX_MAX_LIGHTS > 8
#error "FX_MAX_LIGHTS must be 1..8"
#endif
#if FX_MAX_SHADOW_LIGHTS < 1 || FX_MAX_SHADOW_LIGHTS > FX_MAX_LIGHTS
#error "FX_MAX_SHADOW_LIGHTS must be 1..FX_MAX_LIGHTS"
#endif
#if FX_DEPTH_BITS != 16 && FX_DEPTH_BITS != 32
#error "FX_DEPTH_BITS must be 16 or 32"
#endif
#if FX_POW_TABLE_BITS < 6 || FX_POW_TABLE_BITS > 10
#error "FX_POW_TABLE_BITS must be 6..10"
#endif
#if FX_SETUP_CACHE < 0 || FX_SETUP_CACHE > 1024
#error "FX_SETUP_CACHE must be in 0..1024 (slots; 0 = no cache)"
#endif
#if FX_PHONG_COL_LOBE < 1 || FX_PHONG_COL_LOBE > 64
#error "FX_PHONG_COL_LOBE must be 1..64 (in quarters: how narrow a lobe may be against the triangle)"
#endif
#if FX_SHADE_SPAN_RUN < 1 || FX_SHADE_SPAN_RUN > 64 || (FX_SHADE_SPAN_RUN & (FX_SHADE_SPAN_RUN - 1))
#error "FX_SHADE_SPAN_RUN must be a power of two in 1..64"
#endif
#if FX_GOURAUD_TOL < 0 || FX_GOURAUD_TOL > 192
#error "FX_GOURAUD_TOL must be 0..192 (1/256 LSB: the straight runs' error bound; 0 = per pixel)"
#endif
#if FX_PHONG_TOL < 0 || FX_PHONG_TOL > 128
#error "FX_PHONG_TOL must be 0..128 (1/256 LSB: the colour runs' tolerance at a run's middle; 0 = per pixel)"
#endif
#if FX_PHONG_RUN < 2 || FX_PHONG_RUN > 64
#error "FX_PHONG_RUN must be 2..64 (the most pixels between two Phong colour knots)"
#endif
#if FX_GOURAUD_RUN < 2 || FX_GOURAUD_RUN > 64 || (FX_GOURAUD_RUN & (FX_GOURAUD_RUN - 1))
#error "FX_GOURAUD_RUN must be a power of two in 2..64 (the most pixels between two knots)"
#endif
#if !FX_ENABLE_FLAT && !FX_ENABLE_GOURAUD && !FX_ENABLE_PHONG
#error "enable at least one of FX_ENABLE_FLAT, FX_ENABLE_GOURAUD, FX_ENABLE_PHONG"
#endif
#if !FX_ENABLE_RGB888 && !FX_ENABLE_RGB565
#error "enable at least one pixel format: FX_ENABLE_RGB888=1 or FX_ENABLE_RGB565=1"
#endif
#if FX_ENABLE_PLANE_SHADOWS && !FX_ENABLE_SHADOWS
#error "ground-plane shadows are built on the shadow code: set FX_ENABLE_SHADOWS=1 or FX_ENABLE_PLANE_SHADOWS=0"
#endif
#if FX_SHADOW_PCF && !FX_ENABLE_SHADOWS
#error "FX_SHADOW_PCF filters shadow buffers: set FX_ENABLE_SHADOWS=1 or FX_SHADOW_PCF=0"
#endif
#if (FX_ENABLE_FLAT | FX_ENABLE_GOURAUD | FX_ENABLE_PHONG | FX_ENABLE_PLANE_SHADOWS | FX_ENABLE_SPOT | \
     FX_ENABLE_SPECULAR | FX_ENABLE_RGB888 | FX_ENABLE_RGB565 | FX_SHADOW_PCF |            \
     FX_ENABLE_DEPTH_SKIP | FX_ENABLE_FRAMESTATE | FX_ENABLE_SHADOWS) & ~1
#error "FX_ENABLE_* switches take 0 or 1"
#endif

#endif /* FIXEL_CONFIG_H */
