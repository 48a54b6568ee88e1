/*
 * fixel shadow maps: an N x N, 16-bit depth map rendered from one light
 * (SCENE-FORMAT.md, `shadows buffer N [bias B]`), and the per-point test
 * against it. Self-contained: the band renderer builds one map per shadow
 * light before the first band and calls fx_shadow_lit per shaded point.
 *
 *   uint16_t texels[64 * 64];                      8 KB, the caller's
 *   fx_shadow_map_t sm;
 *   int rc = fx_shadow_build(&sm, &scene, light, texels, 64);
 *   ... 0: built; 1: no caster (sm answers "lit" everywhere); <0: -EINVAL
 *   q16_16_t lit = fx_shadow_lit(&sm, p_world, n_world, pcf);
 *
 * Nothing allocates; the texel buffer is the caller's (fx_shadow_texel_bytes).
 *
 * CONVENTIONS
 *   Light view space: origin `eye`, rows of `rot` (Q2.30, orthonormal) are
 *   the light's right, up and forward axes; forward points away from the
 *   light (along the light's travel). v = rot (p - eye), Q16.16 world units.
 *     directional: forward = normalise(dir), eye = centre of the casters'
 *                  world bounding box; orthographic.
 *     spot:        forward = normalise(dir), eye = pos; perspective, the
 *                  square frustum of half-angle min(cutoff, FX_SHADOW_MAX_HALF_FOV)
 *                  around forward (2 * cutoff, clamped below 180).
 *     point:       forward = toward the centre of the casters' bounding box
 *                  (straight down if the light is at that centre), eye = pos;
 *                  perspective, half-angle at most FX_SHADOW_MAX_HALF_FOV.
 *   Lateral coordinate a: ortho a = (v.x, v.y) in Q16.16 world units;
 *   perspective a = (v.x / v.z, v.y / v.z) in Q2.30 (tangents).
 *   Fit: the frustum is narrowed to the casters' bounds in a (every caster
 *   vertex in front of the near plane: exact enclosure, no clipping), padded
 *   by one texel on each side; depth is fitted to the casters' v.z range.
 *   Fallback (perspective, some caster vertex closer than zf / 256 or behind
 *   the light, i.e. the light is inside or at the casters' hull): near plane
 *   zn = zf / 256 and the whole FX_SHADOW_MAX_HALF_FOV square; triangles are
 *   clipped to that frustum (`clipped` = 1). Casters outside it, or nearer
 *   than zn, cast no shadow.
 *   Texels: texels[j * N + i]; column i grows with light-right, row j with
 *   light-down (row 0 at the light's "top"), texel (i, j) covers texel
 *   coordinates [i, i + 1) x [j, j + 1) and is sampled at its centre
 *   (i + 1/2, j + 1/2). Texel coordinates t = (a - a0) * k in Q16.16 texels.
 *   Depth (one LSB = one unit of the 16-bit texel), larger is farther:
 *     ortho:       d = (v.z - zn) * 65279 / (zf - zn), linear;
 *     perspective: d = 65279 * (1 - zn / v.z) / (1 - zn / zf), i.e. affine
 *                  in 1/w (so linear across a triangle in texel space).
 *   Casters lie in d = [0, 65279] (the fit pads zn and zf); a texel holds
 *   min d of the caster surfaces at its centre; 0xFFFF = no caster there.
 *   Rasterizer: every caster triangle, front and back faces alike (no
 *   culling: open meshes such as a single quad cast too; the nearer face
 *   wins). Vertices snapped to 1/16 texel, depth to 1/16 LSB; top-left fill
 *   rule (a centre on an edge belongs to the triangle on a top or left edge
 *   only), so a shared edge is covered once; span ends walked exactly
 *   (quotient + remainder); the depth at a texel centre is the exact plane
 *   value (a rational walked the same way, no drift, never outside the
 *   vertices' range), rounded to the nearest LSB; nearest wins. Objects are
 *   transformed by fx_mat4_object composed with the light rotation once per
 *   object (within 1 LSB of Q16.16 of the rotated world vertex).
 *
 * THE TEST (fx_shadow_lit), with p the receiver point, n its normal:
 *   1. Outside the map (laterally, behind the light, or nearer to the light
 *      than every caster: v.z < zn): lit, 65536.
 *   2. n facing away from the light (n . (toward light) <= 0): 0 (no direct
 *      light reaches that side; the shading term is 0 there anyway). A zero n
 *      skips this and the receiver plane.
 *   3. Receiver-plane depth: the plane through p with normal n is a plane
 *      in (texel x, texel y, d) for both projections (d is affine in 1/w),
 *      with gradient g = (dd/dtx, dd/dty) in LSB per texel:
 *        ortho  g = (G_x n_x, -G_y n_y) / (-n_z),           G = (dd/dv.z) / (dt/dv.x)
 *        persp  g = (G_x n_x, -G_y n_y) * (zn / v.z) / (-e), e = n . (v / v.z)
 *      (n in light view space, G per axis fixed by the fit, |g| clamped to
 *      65536 LSB per texel). Each texel is compared with the receiver's depth
 *      extrapolated to that texel's centre, d_p + g . (c - t): exact for a
 *      planar receiver, so the quantisation of the texel grid itself causes
 *      no acne at any angle.
 *   4. Bias, subtracted from that depth: constant + slope-scaled + normal
 *      tolerance,
 *        B = C + slope * (|g_x| + |g_y|) + tol * (G_x + G_y) * s
 *      (slope = FX_SHADOW_SLOPE_BIAS / 256 texel, tol = FX_SHADOW_NORMAL_TOL
 *      / 256, s = 1 ortho, zn / v.z perspective: G s is the depth one texel
 *      spans at unit slope). C = FX_SHADOW_BIAS_LSB depth LSB by default, or
 *      the scene's `bias` when scene->shadow_bias_set: world units along the
 *      light's forward axis, converted to LSB at the receiver, ortho
 *      * 65279 / (zf - zn), perspective * d'(v.z) (linearised: exact for a
 *      bias small against the distance, weaker for a large one).
 *      Derivation of the defaults: what the receiver plane does not cancel
 *      is the stored depth's rounding (0.5 LSB), the receiver's (0.5 LSB) and
 *      the rasterizer's (exact plane, rounded once): C = 2 LSB; the vertex
 *      snap (up to 1/32 texel along each axis, so 1/16 texel of slope) scales
 *      with g: 1/8 texel of slope; a normal that is not the surface's (interpolated
 *      across facets, up to half the facet angle) tilts the extrapolated
 *      plane: over <= 1 texel it errs by tan(error) G s, covered up to
 *      7 degrees. Peter-panning is at most B in depth, i.e. about 1/8 texel
 *      per unit of slope plus 1/4 texel, along the light.
 *   5. Shadowed by a texel when  texel + B < receiver depth at its centre.
 *      pcf == 0: the texel containing t, result 0 or 65536.
 *      pcf != 0 (FX_SHADOW_PCF): the 2 x 2 texels around t, each 0/1,
 *      weighted bilinearly (weights from t - 1/2, Q16): 0..65536, exactly
 *      65536 when all four are lit. Texels outside the map are lit.
 *
 * Q FORMATS
 *   inputs p, n: Q16.16 (n any non-zero length); result Q16 fraction lit.
 *   rot Q2.30; eye Q16.16; a0, a1: Q16.16 (ortho) / Q2.30 (perspective);
 *   k: texel Q16 per unit of a, as m * 2^-s (24-bit m); depth scale kz: LSB
 *   Q16 per Q16.16 world unit (ortho) / per Q2.30 unit of 1 - zn/v.z;
 *   G: LSB Q8 per texel; bias_q16: LSB Q16; slope_q8: texel Q8; normal_q8:
 *   slope Q8 (both clamped to 0..65536 where used).
 *
 * COST (instructions per call; the 720-triangle UV sphere, N = 64; QEMU
 * -icount for Cortex-M, callgrind for the host; all builds bit-identical)
 *                              Cortex-M0 -O2   Cortex-M3 -O2   x86-64 -O2
 *   fx_shadow_lit  ortho           1994             891            684
 *     (caster       ortho pcf      2646            1143            846
 *      texel)       persp          2380            1028            796
 *                   persp pcf      3032            1280            958
 *   fx_shadow_lit  ortho           1244             601            436
 *     (empty texel) persp          1598             730            540
 *   fx_shadow_build ortho         5.93 M          2.27 M         1.78 M
 *                   persp         6.60 M          2.57 M         2.00 M
 *   On the M0 a lookup is the world -> light transform (9 exact 32 x 32
 *   products, ~480), tangents and scales (~280 ortho, ~550 persp) and the
 *   receiver plane (~550, one table reciprocal); a build is ~1000 (ortho)
 *   to ~1300 (persp) per triangle corner (object -> light view ~640, then
 *   the projection) and ~4200 per triangle set-up and fill (9 divisions of
 *   ~150: the exact edge and depth walkers).
 *   Flash (Cortex-M0 -Os): 11.4 KB, 10.8 KB without PCF. RAM: the texels
 *   (2 N^2 bytes) and sizeof(fx_shadow_map_t) (152 bytes on a Cortex-M0) per map. Stack
 *   (Cortex-M0 -Os, -fstack-usage): fx_shadow_build ~1.3 KB deep (its own
 *   712-byte frame holds the clipper's polygons; raster_tri 456),
 *   fx_shadow_lit ~0.45 KB.
 *
 * INTEGRATION: per frame, fx_shadow_build per shadow light before the first
 * band (the texels are read-only afterwards); per shaded point, the world
 * position and the normal as the shading sees it (facing the side being
 * shaded: flipped toward the viewer for a two-sided surface), the pcf flag;
 * the result scales that light's diffuse and specular terms. Results are
 * identical on every target (no floating point, exact products).
 *
 * LIMITS: points and casters within 32767 world units of `eye` (view
 * coordinates saturate); lateral spans >= 2^-6 world units (ortho) or 2^-20
 * rad (perspective); depth ranges >= 1/64 of the lateral extent.
 */
#ifndef FIXEL_SHADOW_H
#define FIXEL_SHADOW_H

#include <stddef.h>
#include <stdint.h>
#include "fixel/scene.h"

/* FX_SHADOW_PCF (the 2 x 2 percentage-closer filter) is in fixel/config.h. */

/* Constant depth bias in depth LSB when the scene gives no `bias`: 0..4096.
 * Too small: acne from rounding; each LSB moves contact shadows by
 * (zf - zn) / 65279 along the light. */
#ifndef FX_SHADOW_BIAS_LSB
#define FX_SHADOW_BIAS_LSB 2
#endif

/* Slope-scaled bias in 1/256 texel of the receiver's depth slope: 0..256
 * (default 32 = 1/8 texel). Set at build time; sm->slope_q8 may be changed. */
#ifndef FX_SHADOW_SLOPE_BIAS
#define FX_SHADOW_SLOPE_BIAS 32
#endif

/* Normal tolerance in 1/256 of slope (tan of the angle between the normal
 * passed to fx_shadow_lit and the true surface): 0..256, default 32
 * (tan 7 degrees: the interpolated normals of a 24-segment sphere, whose
 * facets are 15 degrees apart, are within 7.5). Adds that slope's depth
 * over one texel to the bias. 0 is right for exact (facet) normals. */
#ifndef FX_SHADOW_NORMAL_TOL
#define FX_SHADOW_NORMAL_TOL 32
#endif

/* Largest half-angle of a perspective shadow frustum, degrees: 10..75
 * (tan <= 4 keeps the tangents' products in 64 bits). Spot lights use
 * min(cutoff, this); a point light inside its casters' hull uses this. */
#ifndef FX_SHADOW_MAX_HALF_FOV
#define FX_SHADOW_MAX_HALF_FOV 75
#endif

#if FX_SHADOW_PCF != 0 && FX_SHADOW_PCF != 1
#error "FX_SHADOW_PCF must be 0 or 1"
#endif
#if FX_SHADOW_BIAS_LSB < 0 || FX_SHADOW_BIAS_LSB > 4096
#error "FX_SHADOW_BIAS_LSB must be 0..4096"
#endif
#if FX_SHADOW_SLOPE_BIAS < 0 || FX_SHADOW_SLOPE_BIAS > 256
#error "FX_SHADOW_SLOPE_BIAS must be 0..256 (1/256 texel)"
#endif
#if FX_SHADOW_NORMAL_TOL < 0 || FX_SHADOW_NORMAL_TOL > 256
#error "FX_SHADOW_NORMAL_TOL must be 0..256 (1/256 of slope)"
#endif
#if FX_SHADOW_MAX_HALF_FOV < 10 || FX_SHADOW_MAX_HALF_FOV > 75
#error "FX_SHADOW_MAX_HALF_FOV must be 10..75 degrees"
#endif

#define FX_SHADOW_MIN_SIZE 8
#define FX_SHADOW_MAX_SIZE 512
#define FX_SHADOW_EMPTY 0xFFFFu     /* texel with no caster */
#define FX_SHADOW_DEPTH_MAX 65279   /* casters' depth range is [0, this] */

/* value = m * 2^-s, m < 2^24, s >= 0 */
typedef struct fx_shadow_scale {
    uint32_t m;
    uint32_t s;
} fx_shadow_scale_t;

/* Filled by fx_shadow_build; read-only except bias_q16, slope_q8 and
 * normal_q8, which a caller may tune after the build. 0 <= size: 0 is an empty map (all lit). */
typedef struct fx_shadow_map {
    int size;                   /* N, or 0: nothing casts, every point is lit */
    uint16_t *texels;           /* N * N, see CONVENTIONS */
    uint8_t ortho;              /* 1: directional light (orthographic) */
    uint8_t clipped;            /* 1: fallback frustum, triangles were clipped */
    uint8_t bias_per_t2;        /* 1: bias_q16 is the perspective world bias
                                   scale: C = bias_q16 * (zn / v.z)^2 */
    uint8_t light;              /* the light's index in the scene */
    int32_t slope_q8;           /* slope-scaled bias, texel Q8 */
    int32_t normal_q8;          /* normal tolerance, slope Q8 */
    int64_t bias_q16;           /* constant bias C, depth LSB Q16 (see above) */
    /* light space (private to src/shadow.c; formats in CONVENTIONS) */
    fx_vec3_t eye;
    q2_30_t rot[3][3];
    int64_t a0[2], a1[2];       /* map bounds in a: [a0, a1) */
    fx_shadow_scale_t k[2];     /* texel Q16 per unit of a */
    int32_t zn, zf;             /* fitted depth range, v.z (Q16.16) */
    fx_shadow_scale_t kz;       /* depth scale */
    int32_t g[2];               /* G_x, G_y: LSB Q8 per texel per unit slope */
} fx_shadow_map_t;

/* Bytes of texel buffer for an n x n map (2 n^2: 8192 for n = 64), or 0 for
 * n outside 8..512. */
size_t fx_shadow_texel_bytes(int n);

/* Build the map of scene->lights[light] into texels (n * n, n in 8..512):
 * fits the projection to the world-space bounds of the casters (objects
 * with cast on, transformed with fx_mat4_object), clears the map, draws the
 * depth of every caster triangle. The scene's shadow_mode is not consulted
 * (the caller decides); its bias is (shadow_bias when shadow_bias_set).
 * Returns 0 (also when every caster lies behind a perspective light or
 * outside a spot's cone: the map is then empty); 1 when no object casts
 * (sm is then an empty map, every point lit); -EINVAL for NULL arguments, an invalid scene, a light index out of
 * range or a light not flagged `shadow`, n outside 8..512 (sm is then an
 * empty map too). Cost: 3 vertex transforms per caster triangle plus 2 per
 * caster vertex, 9 divisions per triangle (32-bit for small triangles), the
 * texels covered; no division per texel or row. */
int fx_shadow_build(fx_shadow_map_t *sm, const fx_scene_t *scene, int light, uint16_t *texels,
                    int n);

/* Fraction of the map's light reaching world point p with normal n, Q16:
 * 65536 lit, 0 in shadow (see THE TEST). pcf != 0 selects the 2 x 2
 * percentage-closer filter (when FX_SHADOW_PCF). No division: one table
 * reciprocal (ortho) or two (perspective) from fx_recip_norm. A NULL or
 * empty map answers 65536. */
q16_16_t fx_shadow_lit(const fx_shadow_map_t *sm, fx_vec3_t p, fx_vec3_t n, int pcf);

#endif /* FIXEL_SHADOW_H */
