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

/* Shadow buffers (`shadows buffer N`): 1 = compiled in, 0 = removed
 * (fx_render then refuses such a scene with -ENOTSUP). FX_MAX_SHADOW_LIGHTS: lights flagged `shadow` a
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

/* Shading models compiled in (1 = present, 0 = removed). At least one. */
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
 * with two 64-bit additions per channel and pixel; 0 = a reciprocal and
 * three products per pixel (gouraud_span32). The fit costs ~5,000
 * instructions per triangle and band: on the peer sphere (~100 pixels per
 * triangle and band) 1 saves 6 % on the host but costs 43 % more on
 * Cortex-M0, where the 64-bit products are library calls (make bench). */
#ifndef FX_GOURAUD_QUAD
#define FX_GOURAUD_QUAD 0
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
#if FX_SHADE_SPAN_RUN < 1 || FX_SHADE_SPAN_RUN > 64 || (FX_SHADE_SPAN_RUN & (FX_SHADE_SPAN_RUN - 1))
#error "FX_SHADE_SPAN_RUN must be a power of two in 1..64"
#endif
#if !FX_ENABLE_FLAT && !FX_ENABLE_GOURAUD && !FX_ENABLE_PHONG
#error "enable at least one of FX_ENABLE_FLAT, FX_ENABLE_GOURAUD, FX_ENABLE_PHONG"
#endif

#endif /* FIXEL_CONFIG_H */
