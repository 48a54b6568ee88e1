/*
 * fixel rasterizer: exact edge walking, perspective-correct barycentrics,
 * depth band test, and one span loop per shading mode (chosen per triangle,
 * specialised at compile time: no per-pixel function pointer).
 */
#include <stddef.h>
#include <string.h>

#include "fixel/clip.h"
#include "fixel/pixel.h"
#include "fixel/quad.h"
#include "fixel/planeshadow.h"
#include "fixel/raster.h"
#include "fixel/shadow.h"


#define SUB_BITS FX_SUBPIXEL_BITS
#define SUB_ONE ((int64_t)1 << SUB_BITS)
#define SUB_HALF ((int64_t)1 << (SUB_BITS - 1))
#define SUB_ONE32 ((int32_t)1 << SUB_BITS) /* the same in 32-bit arithmetic */
#define SUB_HALF32 ((int32_t)1 << (SUB_BITS - 1))


/* Lights whose samples the Phong span evaluator interpolates over whole
 * triangles (more take runs along spans): each costs 7 quadratics of 48
 * bytes in the set-up and 7 x 24 bytes of stepping state on the stack. */
#define FX_SPAN_TRI_LIGHTS 2

/* The paths that interpolate quadratics (fixel/quad.h) are compiled in. */
#define FX_QUAD_PATHS ((FX_ENABLE_PHONG && FX_SHADE_SPAN) || (FX_ENABLE_GOURAUD && FX_GOURAUD_QUAD))

#if defined(__GNUC__)
#define FX_ALWAYS_INLINE inline __attribute__((always_inline))
#define FX_NOINLINE __attribute__((noinline))
#else
#define FX_ALWAYS_INLINE inline
#define FX_NOINLINE
#endif

/* Built for size (-Os) on ARMv6-M: the span loops' flags (depth test,
 * clamp, the colour shift's sign, Phong's 32-bit Newton) tested per pixel
 * in one copy instead of a copy each. The same pixels (tests/qemu.sh
 * compares the -Os firmware's frames with the host's); measured (README
 * "Build configurations"; with tri_band_any): the full configuration
 * 80,315 -> 73,307 bytes, the -Os peer sphere frame +2.2 % Cortex-M0
 * instructions (Cortex-M3 would pay +21 %: not there). */
#if FX_ARMV6M && defined(__OPTIMIZE_SIZE__)
#define SIZE_FIRST 1
#else
#define SIZE_FIRST 0
#endif

/* CALL(f) with f the pixel format fmt (BY_FORMAT: the band's) as a
 * constant: one copy of the loops it inlines per format compiled in
 * (FX_ENABLE_RGB888, _RGB565). */
#if FX_ENABLE_RGB888 && FX_ENABLE_RGB565
#define BY_FMT(fmt, CALL) ((fmt) == FX_FORMAT_RGB565 ? CALL(FX_FORMAT_RGB565) : CALL(FX_FORMAT_RGB888))
#else
#define BY_FMT(fmt, CALL) ((void)(fmt), CALL(FX_ENABLE_RGB565 ? FX_FORMAT_RGB565 : FX_FORMAT_RGB888))
#endif
#define BY_FORMAT(band, CALL) BY_FMT((band)->format, CALL)

/* One edge's span bound at a row, and its step to the next:
 * bound = floor(m / d) kept as quotient f and remainder r in [0, d). The
 * bound of a near-horizontal edge can lie far outside the image (64 bits:
 * row_bounds3 takes it so); the rows walk it in 32 bits within the edge's
 * own vertical extent (walk32_t). The rest fits 32: d = |A| 2^S and the
 * step |B| 2^S are below 2^30 (edge coefficients below 2^22, S <= 8:
 * plan.h's guard-band budget), so are r, dr in [0, d) and |dq| <= |B|
 * (d >= 2^S). */
typedef struct edge_walk {
    int64_t f;
    int32_t r, d, dq, dr;
} edge_walk_t;
_Static_assert(FX_SUBPIXEL_BITS <= 8, "edge walks: d = |A| 2^S must stay below 2^30");

/* bound = off + floor(m / d); m is kept small (relative to the edge's own
 * vertex) so the division usually fits in 32 bits. */
static void walk_init(edge_walk_t *w, int64_t off, int64_t m, int64_t d, int64_t step)
{
    int64_t r, dr, q = fx_floor_divmod(m, d, &r);
    w->d = (int32_t)d;
    w->r = (int32_t)r;
    w->f = off + q;
    w->dq = (int32_t)fx_floor_divmod(step, d, &dr);
    w->dr = (int32_t)dr;
}

static int bitlen64(uint64_t x) { return 64 - fx_clz64(x); }

#if FX_ENABLE_GOURAUD && FX_PERSPECTIVE
/* fx_clz32 out of line, for the Gouraud row set-up on Cortex-M0: the
 * inlined search there costs the row loop registers (+1.2 % a frame) */
static FX_NOINLINE int clz32_call(uint32_t x) { return fx_clz32(x); }
#endif

/*
 * Interpolated quantities. Each is an affine function of the screen
 * position, set up once per triangle as a plane: its value at vertex 0 and
 * its gradients per sub-pixel unit, all in Q.PLANE_F (int64; row starts are
 * evaluated with wrapping uint64 arithmetic, which is exact wherever the
 * true value fits, i.e. at every pixel centre inside the triangle). Along a
 * span they step in 32 bits: every quantity stays below 2^31 inside the
 * triangle and a step is rounded by at most 1/2, so a 2048-pixel span drifts
 * by at most 1024 units of values near 2^30 (2^-20 relative).
 *
 *   Z          depth, q * 2^31 with q = near / w (global: comparable between
 *              triangles); the depth band keeps its top FX_DEPTH_BITS bits
 *   P          q * 2^(30 - bitlen(q_max)): q normalised per triangle, max in [2^29, 2^30)
 *   A_j        v_j * P * 2^-sh (v_j the vertex attribute, sh its group's
 *              bit length, so |A_j| < 2^30)
 *
 * Perspective-correct attribute: v = A * 2^sh / P. 1/P comes from a
 * division at the span's first pixel and one or two Newton steps per pixel
 * after it (the relative error after a step is the square of the one before
 * plus the pixel's relative change of P: one step when P changes by less
 * than 1/64 per pixel, two otherwise; the error stays below 2^-24).
 */
#define PLANE_F 16
#define NQ (3 + FX_MAX_ATTR)       /* Z, P, attributes */

typedef struct plane {
    uint64_t v0;                /* value at vertex 0, Q.PLANE_F */
    int64_t gx, gy;             /* per sub-pixel unit, Q.PLANE_F */
} plane_t;

/* A plane's 32-bit values, the ones every span reads: kept apart from
 * plane_t, near the start of setup_t (a Cortex-M0 load reaches 124 bytes
 * past its base register in one instruction; the Gouraud planes' fit). */
typedef struct planev {
    int32_t step, ystep;        /* per pixel and per row, integer units (rounded, saturated) */
    uint32_t ref;               /* value at the reference pixel (rx, ry), integer units, mod 2^32 */
} planev_t;

/* An edge's walk in 32 bits, for rows within its own vertical extent: there
 * its bound lies between its end points (|x| < 2^13 pixels, guard band). */
typedef struct walk32 {
    int32_t f, r, d, dq, dr;
} walk32_t;

/* The small, often-read fields first: Cortex-M0 loads reach 1 KB above
 * the stack pointer in one instruction. */
typedef struct setup {
    int ztest;                  /* the band's depth-test flag (fx_band_t) */
    int nq;                     /* planes in use: Z, P and the attributes */
    int32_t x0, y0;             /* vertex 0, sub-pixel units */
    const uint8_t *rgb;
    const fx_shade_mat_t *mat;
    unsigned lights;            /* the lights that reach the object (fx_plan_object_lights) */
    const fx_plan_t *plan;
    int fast;                   /* phong: 1 or 2 Newton steps per normal with the span evaluator, 0 none */
    int tri_col;                /* gouraud, phong: the colour as quadratics over the triangle (lc) */
    int col_inside;             /* ... every node at least 1 LSB inside [0, 255]: no clamp */
#if FX_ENABLE_GOURAUD && FX_PERSPECTIVE && FX_GOURAUD_TOL
    int32_t run_lim;            /* gouraud: a straight run's largest channel change (Q16) times its length at most this (gouraud_run_lim), -1 none */
#endif
#if FX_ENABLE_PHONG && FX_SHADE_SPAN
    int tri_lit;                /* phong: samples as quadratics over the triangle (lq) */
#endif
#if FX_ENABLE_SHADOWS
    const fx_raster_shadow_t *shadow; /* NULL: the triangle takes no shadow test */
    fx_vec3_t face_n;           /* flat and gouraud: the receiver's normal for the test */
#endif
    int p32;                    /* every plane's steps fit 32 bits: plane32 holds */
    planev_t pv[NQ];            /* the planes' 32-bit values (pl: the rest) */
    uint16_t exact;             /* bit j: plane j's step and ystep not saturated */
#if FX_TRACK_IDS
    uint32_t *ids, id;          /* id band and this triangle's id */
    const fx_depth_t *zbase;    /* depth band start: pixel index = zb - zbase */
#endif
    int32_t rx, ry;             /* the planes' reference pixel (plane32) */
    /* the row walks where the last band left them (tri_band_mode): row
     * wrow (-1: none), the long edge, the short one (edge wsk, -1 none) and
     * the long edge's kind, for a kept set-up's next band */
    walk32_t wl, ws;
    int16_t wrow;
    int8_t wsk, wkl;
    uint8_t z_ready;            /* the depth plane is set up (z_setup: in the first band that tests depth) */
    uint8_t z32;                /* ... and its steps fit 32 bits (plane32) */
    int sh[FX_MAX_ATTR];        /* per attribute: its group's bit length (A = v P 2^-sh) */
    int32_t base[FX_MAX_ATTR];  /* phong: vertex 0's attribute (positions are deltas) */
    plane_t pl[NQ];
    fx_quad_frame_t qf;         /* the quadratics' pixel frame */
    int32_t lc[3][6];           /* 255 c: quad32 coefficients, units of 2^-COL_FRAC32 */
#if FX_ENABLE_PHONG && FX_SHADE_SPAN
    int32_t lq[FX_SHADE_SAMPLE_N * FX_SPAN_TRI_LIGHTS][6]; /* samples: quad32 coefficients, 2^-30 */
#endif
} setup_t;

enum { Q_Z = 0, Q_P = 1, Q_A = 2 };

#if FX_ENABLE_SHADOWS
#define SHADOWED(st) ((st)->shadow != NULL)
#else
#define SHADOWED(st) 0
#endif

/* 1 / area2 as m / 2^sh (m a 32-bit mantissa from the division-free
 * fx_recip_norm: relative error < 2^-30), once per triangle. */
typedef struct inv_area {
    uint32_t m;
    int sh;
} inv_area_t;

static inv_area_t inv_area(int64_t area2)
{
    inv_area_t r;
    int c = fx_clz64((uint64_t)area2);                         /* area2 < 2^45: c >= 19 */
    uint32_t top = (uint32_t)(((uint64_t)area2 << c) >> 32);   /* [2^31, 2^32) */
    r.m = fx_recip_norm(top);                                  /* ~ 2^63 / top */
    r.sh = 95 - c;                                             /* area2 ~ top 2^(32 - c) */
    return r;
}

/* g = num * 2^PLANE_F / area2 for |num| < 2^56, by multiplying with the
 * reciprocal (two 32x32->64 products, no 64-bit division). Saturates for
 * slivers whose gradient cannot be represented (they cover at most a pixel
 * or two, whose values are then clamped). */
static int64_t grad(int64_t num, const inv_area_t *ia)
{
    uint64_t u = num < 0 ? (uint64_t)-num : (uint64_t)num;
    /* (Cortex-M0 but -Os: no product for a zero high word) */
    uint64_t hi = FX_ARMV6M && !SIZE_FIRST && (u >> 32) == 0 ? 0u : fx_umul64((uint32_t)(u >> 32), ia->m),
             lo = fx_umul64((uint32_t)u, ia->m);
    int t = ia->sh - PLANE_F; /* 16 .. 60 */
    uint64_t g;

    if (t >= 32) {
        g = (hi + (lo >> 32)) >> (t - 32);
    } else {
        if (hi >> (29 + t) != 0) /* hi << (32 - t) would pass 2^61 */
            g = (uint64_t)1 << 61;  /* saturated */
        else
            g = (hi << (32 - t)) + (lo >> t);
    }
    if (g > ((uint64_t)1 << 61))
        g = (uint64_t)1 << 61;
    return num < 0 ? -(int64_t)g : (int64_t)g;
}

/* plane_init's budget: screen differences inside the guard band, in
 * sub-pixel units, below 2^23; values below 2^33 (Z < 2^32, P and the
 * attributes < 2^30): each product d x below 2^56, as grad() needs. */
_Static_assert(((int64_t)(FX_GUARD + 1) * FX_SCENE_MAX_SIZE << FX_SUBPIXEL_BITS) < ((int64_t)1 << 23),
               "plane_init: screen differences must stay below 2^23 sub-pixel units");
/* A span steps each value by its rounded per-pixel step: over the longest
 * span (the widest image) the drift is at most half a unit a pixel, 1024
 * units of values near 2^30 (2^-20), the bound the interpolation comments
 * assume. */
_Static_assert(FX_SCENE_MAX_SIZE <= 2048, "span drift budget assumes spans of at most 2048 pixels");

/* Returns 1 when its steps fit 32 bits (not saturated). */
static int plane_init(plane_t *pl, planev_t *pv, const fx_vert_t *const v[3], const inv_area_t *area2,
                      int64_t f0, int64_t f1, int64_t f2)
{
    int64_t d1 = f1 - f0, d2 = f2 - f0;
    int64_t x1 = (int64_t)v[1]->sx - v[0]->sx, y1 = (int64_t)v[1]->sy - v[0]->sy;
    int64_t x2 = (int64_t)v[2]->sx - v[0]->sx, y2 = (int64_t)v[2]->sy - v[0]->sy;
    const int64_t lim = INT64_MAX >> (FX_SUBPIXEL_BITS + 1);
    int64_t g;

    /* |d| < 2^33, |x|, |y| < 2^23: each product < 2^56. */
    pl->v0 = (uint64_t)f0 << PLANE_F;
#if FX_ARMV6M && !SIZE_FIRST
    if ((((uint64_t)d1 + 0x80000000u) | ((uint64_t)d2 + 0x80000000u)) >> 32 == 0) { /* both int32 */
        /* (the usual case, P and the attributes: 32 x 32 products, fewer
         * instructions on Cortex-M0 than 64 x 32 ones; -Os builds without
         * it, 136 bytes less) */
        pl->gx = grad(fx_smul64((int32_t)d1, (int32_t)y2) - fx_smul64((int32_t)d2, (int32_t)y1), area2);
        pl->gy = grad(fx_smul64((int32_t)d2, (int32_t)x1) - fx_smul64((int32_t)d1, (int32_t)x2), area2);
    } else
#endif
    {
        pl->gx = grad(fx_mul64x32(d1, (int32_t)y2) - fx_mul64x32(d2, (int32_t)y1), area2);
        pl->gy = grad(fx_mul64x32(d2, (int32_t)x1) - fx_mul64x32(d1, (int32_t)x2), area2);
    }
    g = pl->gx > lim ? lim : pl->gx < -lim ? -lim : pl->gx;
    g = fx_rshift_round64(g * ((int64_t)1 << FX_SUBPIXEL_BITS), PLANE_F);
    pv->step = fx_sat32(g);
    int exact = g == pv->step;
    g = pl->gy > lim ? lim : pl->gy < -lim ? -lim : pl->gy;
    g = fx_rshift_round64(g * ((int64_t)1 << FX_SUBPIXEL_BITS), PLANE_F);
    pv->ystep = fx_sat32(g);
    return exact && g == pv->ystep;
}

/* Record plane j's exactness (plane_init's result) in st->exact. */
static void plane_exact(setup_t *st, int j, int exact)
{
    st->exact = (uint16_t)(exact ? st->exact | 1u << j : st->exact & ~(1u << j));
}

/* A plane's raw value (Q.PLANE_F, wrapping) rounded to an integer. */
static inline int64_t plane_round(uint64_t v)
{
    return fx_asr64((int64_t)(v + ((uint64_t)1 << (PLANE_F - 1))), PLANE_F);
}

/* Raw value of a plane at sub-pixel position (x, y) from vertex 0. */
static inline uint64_t plane_raw(const plane_t *pl, int64_t dx, int64_t dy)
{
    /* offsets inside the guard band fit 32 bits (below 2^22): 64 x 32 products */
    return pl->v0 + fx_mul64_32((uint64_t)pl->gx, (int32_t)dx) + fx_mul64_32((uint64_t)pl->gy, (int32_t)dy);
}

/* Value of a plane at sub-pixel position (x, y), rounded to an integer. */
static inline int64_t plane_at(const plane_t *pl, int64_t dx, int64_t dy)
{
    return plane_round(plane_raw(pl, dx, dy));
}

/*
 * A plane where spans start, in 32 bits: the value at the reference pixel
 * (plane_at, once per set-up) plus the rounded per-pixel and per-row steps
 * times the offsets from it, mod 2^32 (the values inside the triangle fit
 * 32 bits). The reference is vertex 0's pixel clamped to the image, so it
 * depends on the triangle alone (the same bits in every band) and every
 * pixel of the image is within W, H of it: a value is off plane_at's by at
 * most (1 + W + H) / 2 < 2^11 units, the drift a span already had from its
 * rounded step (and P > 2^12 at the vertices keeps P positive). The span's
 * own steps continue the same linear function exactly. A triangle whose
 * steps do not fit 32 bits (st->p32 = 0) takes plane_at.
 */
typedef struct plane_xy {
    uint32_t X, Y;          /* the pixel's offsets from the reference */
    int64_t dx, dy;         /* ... and from vertex 0 in sub-pixel units (plane_at) */
} plane_xy_t;

/* The pixel column (row) whose centre is dx (dy) sub-pixel units from
 * vertex 0: offsets inside the guard band fit 32 bits. */
static FX_ALWAYS_INLINE int32_t pixel_of(int64_t d, int32_t v0)
{
    return fx_asr32((int32_t)d + v0 - SUB_HALF32, FX_SUBPIXEL_BITS);
}

static FX_ALWAYS_INLINE plane_xy_t plane_xy(const setup_t *st, int64_t dx, int64_t dy)
{
    plane_xy_t q;
    q.X = (uint32_t)(pixel_of(dx, st->x0) - st->rx);
    q.Y = (uint32_t)(pixel_of(dy, st->y0) - st->ry);
    q.dx = dx;
    q.dy = dy;
    return q;
}

/* (out of line: rare, and the span loops keep their registers) */
static FX_NOINLINE uint32_t plane_at32(const plane_t *pl, int64_t dx, int64_t dy)
{
    return (uint32_t)plane_at(pl, dx, dy);
}

static FX_ALWAYS_INLINE uint32_t plane32_at(const setup_t *st, int j, const plane_xy_t *q)
{
    if (!(j == Q_Z ? st->z32 : st->p32)) /* steps beyond 32 bits (slivers, tiny triangles): exact */
        return plane_at32(&st->pl[j], q->dx, q->dy);
    const planev_t *pl = &st->pv[j];
    return pl->ref + (uint32_t)pl->step * q->X + (uint32_t)pl->ystep * q->Y;
}

static FX_ALWAYS_INLINE uint32_t plane32(const setup_t *st, int j, int64_t dx, int64_t dy)
{
    const plane_xy_t q = plane_xy(st, dx, dy);
    return plane32_at(st, j, &q);
}


/* Depth band value of Z. Z >= 2^15 inside every triangle (vertex values
 * are clamped there at set-up), so the value is never 0, the cleared band's
 * "nothing drawn"; Z = 2^31 (a point on the near plane) maps to the top. */
/* Z <= 2^31 gives (Z >> 15) <= 2^16, one more than 16 bits hold: the top
 * value folds onto 65535 (d - (d >> 16)). */
_Static_assert((((uint64_t)1 << 31) >> 15) - ((((uint64_t)1 << 31) >> 15) >> 16) <= UINT16_MAX,
               "the depth of a point on the near plane must fit the 16-bit band");
static inline fx_depth_t depth_of(uint32_t z)
{
#if FX_DEPTH_BITS == 16
    uint32_t d = z >> 15;
    return (fx_depth_t)(d - (d >> 16));
#else
    return (fx_depth_t)z;
#endif
}
/* Vertex Z is clamped to at least Z_MIN: plane32 may put a pixel's Z up to
 * 2^11 below the exact plane, which must keep it above 2^15 (depth 0 is the
 * cleared band's "nothing drawn"). */
#define Z_MIN (((int64_t)1 << 15) + ((int64_t)1 << 12))

/* channel(v16) of v16 = v - 2^15: the rounding already added (a base
 * that holds it saves Cortex-M0, whose additions take 8-bit constants, a
 * constant and an addition per channel and pixel). */
static inline uint8_t channel_r(int32_t v)
{
    int32_t c = fx_asr32(v, 16);
    if ((uint32_t)c > 255u) /* one test in the common case (Cortex-M0: ~4 instructions less) */
        c = c < 0 ? 0 : 255;
    return (uint8_t)c;
}

/* v16: 255 c in Q16, off [0, 255 * 2^16] by rounding only */
static inline uint8_t channel(int32_t v16) { return channel_r(v16 + 32768); }

/* One Newton step of r ~ 2^60 / p: r (2 - p r / 2^60). */
static inline int64_t newton(int64_t r, int64_t p)
{
    int64_t u = ((int64_t)1 << 61) - p * r;  /* p r ~ 2^60 */
    return (r * fx_asr64(u, 30)) >> 30;      /* r < 2^32, u / 2^30 < 2^32: fits */
}

/* The depth test of one pixel: when z is nearer than the band's value,
 * store it (and the triangle's id) and return 1; in a band without the
 * test, just the id. */
static FX_ALWAYS_INLINE int depth_pass_zt(const int zt, const setup_t *st, fx_depth_t *zb, uint32_t z)
{
#if FX_ENABLE_DEPTH_SKIP
    if (zt)
#else
    (void)zt;
#endif
    {
        fx_depth_t d = depth_of(z);
        if (d <= *zb)
            return 0;
        *zb = d;
    }
#if FX_TRACK_IDS
    st->ids[zb - st->zbase] = st->id;
#else
    (void)st;
#endif
    return 1;
}

static FX_ALWAYS_INLINE int depth_pass(const setup_t *st, fx_depth_t *zb, uint32_t z)
{
    return depth_pass_zt(st->ztest, st, zb, z);
}

#if FX_THUMB1_ASM && FX_ENABLE_RGB888
/*
 * Straight lines of RGB888 pixels by hand (Cortex-M0; no depth test, no
 * clamp): name(px, v, m) writes m >= 1 pixels whose channel j is bits sh
 * .. sh + 7 of v[j] + t v[3 + j] (t = 0 .. m - 1, mod 2^32; v int32 or
 * uint32, the same bits). Instances:
 * fx_grun888 (the Gouraud runs, sh 16), fx_prun888 (the Phong colour runs,
 * sh 24). tests/fw/gspan.c checks them on QEMU against a C model.
 */
#define RUN888_ASM(name, sh)                                                                     \
    __asm__(".pushsection .text." #name ",\"ax\",%progbits\n"                                   \
            ".syntax unified\n"                                                                  \
            ".code 16\n"                                                                         \
            ".balign 2\n"                                                                        \
            ".global " #name "\n"                                                                \
            ".type " #name ", %function\n"                                                       \
            ".thumb_func\n" #name ":\n"                                                          \
            "    push {r4, r5, r6, r7, lr}\n"                                                    \
            "    lsls r3, r2, #1\n"                                                              \
            "    adds r2, r2, r3\n"                                                              \
            "    adds r2, r2, r0\n"               /* end = px + 3 m */                           \
            "    ldmia r1!, {r3, r4, r5}\n"       /* the channels */                             \
            "    ldmia r1, {r1, r6, r7}\n"        /* their steps (no write-back: r1 is loaded) */ \
            "    mov ip, r7\n"                                                                   \
            "1:  lsrs r7, r3, #" #sh "\n"                                                         \
            "    strb r7, [r0, #0]\n"                                                            \
            "    lsrs r7, r4, #" #sh "\n"                                                         \
            "    strb r7, [r0, #1]\n"                                                            \
            "    lsrs r7, r5, #" #sh "\n"                                                         \
            "    strb r7, [r0, #2]\n"                                                            \
            "    adds r0, r0, #3\n"                                                              \
            "    adds r3, r3, r1\n"                                                              \
            "    adds r4, r4, r6\n"                                                              \
            "    add r5, ip\n"                                                                   \
            "    cmp r0, r2\n"                                                                   \
            "    bne 1b\n"                                                                       \
            "    pop {r4, r5, r6, r7, pc}\n"                                                     \
            ".size " #name ", . - " #name "\n"                                                   \
            ".popsection\n");
#endif

/*
 * Gouraud span in 32-bit arithmetic only (Cortex-M0 has no 32x32->64
 * multiply), used when P stays within [2^29, 2^31) after scaling (changes
 * by less than 2x along the span) and by less than 1/64 per pixel, which
 * is all but extreme spans:
 *   P16 = P >> 15 in [2^14, 2^16), r ~ 2^30 / P16 in (2^14, 2^16],
 *   Newton: e = 2^30 - P16 r, r += r (e >> 12) >> 18 (a relative error
 *   below 1/32 keeps |e| < 2^25 and the product below 2^29); relative
 *   error ~2^-16 after a step;
 *   colour: A16 = A >> 15 (|A16| < 2^15), A16 r < 2^31, and
 *   v = base + A 2^sh / P = base + A16 r 2^(sh + k - 30).
 * The result is within 1/2^14 of the colour range of the 64-bit path.
 */
static FX_ALWAYS_INLINE int32_t shift_signed(int32_t v, int s)
{
    return s >= 0 ? fx_asr32(v, (unsigned)s) : v * (1 << -s);
}

/* The 32-bit reciprocal of the 32-bit spans: P in [2^29, 2^31) ->
 * r ~ 2^30 / (P >> 15) in (2^14, 2^16], and its Newton step. */
static FX_ALWAYS_INLINE int32_t recip30_16(int32_t p)
{
#if FX_ARMV6M && SIZE_FIRST
    return (int32_t)fx_udiv30((uint32_t)p >> 15); /* no divide instruction: the same quotient */
#elif FX_ARMV6M
    return (int32_t)fx_udiv30_in((uint32_t)p >> 15); /* (inline: P in [2^29, 2^31) here) */
#else
    return (int32_t)((1u << 30) / ((uint32_t)p >> 15));
#endif
}

static FX_ALWAYS_INLINE int32_t newton32(int32_t r, int32_t p)
{
    uint32_t p16 = (uint32_t)p >> 15;
    int32_t e = (int32_t)((1u << 30) - p16 * (uint32_t)r);
    return r + fx_asr32(r * fx_asr32(e, 12), 18);
}

#if FX_ENABLE_GOURAUD && FX_PERSPECTIVE
/* The same step for a relative error below 1/8 (the first of two steps
 * when P changes by 1/64 .. 1/8 per pixel): |e| < 2^27, so e >> 13 is
 * below 2^14 and r (e >> 13) below 2^31; after it the relative error is
 * below 2^-6 and a newton32 step brings it to newton32's. */
static FX_ALWAYS_INLINE int32_t newton32_wide(int32_t r, int32_t p)
{
    uint32_t p16 = (uint32_t)p >> 15;
    int32_t e = (int32_t)((1u << 30) - p16 * (uint32_t)r);
    return r + fx_asr32(r * fx_asr32(e, 13), 17);
}

/* gouraud_span32 for spans whose P changes by 1/64 of itself per pixel or
 * more (steps 2: two Newton steps a pixel; 0: a reciprocal a pixel), with
 * the depth test and the shift's sign tested per pixel: out of line, as
 * such spans are few (short spans at the silhouette, steep perspective)
 * and their loop then does not weigh on the common one's registers. */
static FX_NOINLINE void gouraud_span32_steep(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                             const fx_format_t fmt, uint32_t z, uint32_t dz, int32_t p,
                                             int32_t dp, int s, const int32_t *a0, const int32_t *da,
                                             int steps)
{
    const int bpp = fx_format_bpp(fmt);
    int32_t a[3] = {a0[0], a0[1], a0[2]};
    int32_t r = recip30_16(p);

    for (;;) {
        if (depth_pass(st, zb, z)) {
            int32_t t0 = shift_signed(fx_asr32(a[0], 15) * r, s), t1 = shift_signed(fx_asr32(a[1], 15) * r, s);
            int32_t t2 = shift_signed(fx_asr32(a[2], 15) * r, s);
            fx_pixel_put(px, fmt, channel(st->base[0] + t0), channel(st->base[1] + t1),
                         channel(st->base[2] + t2));
        }
        if (--n == 0)
            break;
        z += dz;
        p += dp;
        a[0] += da[0];
        a[1] += da[1];
        a[2] += da[2];
        r = steps ? newton32(newton32_wide(r, p), p) : recip30_16(p);
        px += bpp;
        zb++;
    }
}

/* The loop of gouraud_span32, one copy per depth-test flag (zt) and sign of
 * the colour shift (neg: a left shift by ush): the fewer live values the
 * better on Cortex-M0, which has eight low registers. */
static FX_ALWAYS_INLINE uint8_t channel_in(int32_t v, const int clamp)
{
    return clamp ? channel_r(v) : (uint8_t)((uint32_t)v >> 16); /* inside: v in [2^16, 255 2^16) */
}

static FX_ALWAYS_INLINE void gouraud_span32_loop(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                                 const fx_format_t fmt, uint32_t z, uint32_t dz,
                                                 int32_t p, int32_t dp, unsigned ush, const int32_t *a0,
                                                 const int32_t *da, const int zt, const int neg,
                                                 const int clamp)
{
    const int bpp = fx_format_bpp(fmt);
    /* the bases with channel()'s rounding in them (pixel stores may alias *st) */
    const int32_t b0 = st->base[0] + 32768, b1 = st->base[1] + 32768, b2 = st->base[2] + 32768;
    int32_t a[3] = {a0[0], a0[1], a0[2]};
    int32_t r = recip30_16(p);

    for (;;) {
        if (depth_pass_zt(zt, st, zb, z)) {
            int32_t t0 = fx_asr32(a[0], 15) * r, t1 = fx_asr32(a[1], 15) * r, t2 = fx_asr32(a[2], 15) * r;
            if (neg) {
                t0 *= 1 << ush;
                t1 *= 1 << ush;
                t2 *= 1 << ush;
            } else {
                t0 = fx_asr32(t0, ush);
                t1 = fx_asr32(t1, ush);
                t2 = fx_asr32(t2, ush);
            }
            fx_pixel_put(px, fmt, channel_in(b0 + t0, clamp), channel_in(b1 + t1, clamp),
                         channel_in(b2 + t2, clamp));
        }
        if (--n == 0)
            break;
        if (zt)
            z += dz;
        p += dp;
        a[0] += da[0];
        a[1] += da[1];
        a[2] += da[2];
        r = newton32(r, p);
        px += bpp;
        zb++;
    }
}

static FX_ALWAYS_INLINE void gouraud_span32(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                            const fx_format_t fmt, uint32_t z, uint32_t dz,
                                            int32_t p, int32_t dp, int k, const int32_t *a0,
                                            const int32_t *da)
{
    const int s = 30 - st->sh[0] - k;
    const unsigned ush = (unsigned)(s < 0 ? -s : s);

    if (SIZE_FIRST) {
        gouraud_span32_loop(st, px, zb, n, fmt, z, dz, p, dp, ush, a0, da, st->ztest, s < 0,
                            s < 0 || !st->col_inside);
        return;
    }
    /* the common right shift without a clamp (corners inside [1, 254]) */
    if (st->ztest) {
        if (s < 0)
            gouraud_span32_loop(st, px, zb, n, fmt, z, dz, p, dp, ush, a0, da, 1, 1, 1);
        else if (st->col_inside)
            gouraud_span32_loop(st, px, zb, n, fmt, z, dz, p, dp, ush, a0, da, 1, 0, 0);
        else
            gouraud_span32_loop(st, px, zb, n, fmt, z, dz, p, dp, ush, a0, da, 1, 0, 1);
    } else {
        if (s < 0)
            gouraud_span32_loop(st, px, zb, n, fmt, z, dz, p, dp, ush, a0, da, 0, 1, 1);
        else if (st->col_inside)
            gouraud_span32_loop(st, px, zb, n, fmt, z, dz, p, dp, ush, a0, da, 0, 0, 0);
        else
            gouraud_span32_loop(st, px, zb, n, fmt, z, dz, p, dp, ush, a0, da, 0, 0, 1);
    }
}
#endif

/* A plane's step times m (0 <= m < 2048, a span's length): with
 * FX_ROW_STEP (no fast 64-bit product) from two 32-bit products of the
 * step's 16-bit halves (each below 2^27), else one 64-bit product. */
static FX_ALWAYS_INLINE int64_t step_times(int32_t step, int m)
{
#if FX_ROW_STEP
    int32_t hi = fx_asr32(step, 16) * m;
    uint32_t lo = ((uint32_t)step & 0xffffu) * (uint32_t)m;
    return (int64_t)hi * 65536 + (int64_t)lo;
#else
    return (int64_t)step * m;
#endif
}

/* The perspective state of a span's first pixel: the attributes and their
 * steps, and P scaled by 2^k so that its smallest value on the span (n
 * pixels) is in [2^29, 2^30). Returns the scaled P's value on the last pixel. */
typedef struct span_persp {
    int32_t a[FX_MAX_ATTR], da[FX_MAX_ATTR];
    int64_t p, dp, pmin;
    int k;
} span_persp_t;

/* Newton steps per pixel for 1/P from the relative change of P per pixel:
 * < 1/64: one (error < 2^-12 squared), < 1/8: two, else a division. */
static FX_ALWAYS_INLINE int persp_steps(const span_persp_t *sp)
{
    int64_t adp = sp->dp < 0 ? -sp->dp : sp->dp;
    return adp * 64 < sp->pmin ? 1 : adp * 8 < sp->pmin ? 2 : 0;
}

/* ... of attributes j0 .. na - 1 (the others are left unset; plane32). */
static FX_ALWAYS_INLINE int64_t span_persp_init(const setup_t *st, span_persp_t *sp, int j0, int na, int n,
                                                int64_t dx, int64_t dy)
{
    const plane_xy_t q = plane_xy(st, dx, dy);
    int64_t p = (int32_t)plane32_at(st, Q_P, &q), dp = st->pv[Q_P].step;
    int64_t pend = p + step_times(st->pv[Q_P].step, n - 1), pmin = p < pend ? p : pend;
    int k;

    for (int j = j0; j < na; j++) {
        sp->a[j] = (int32_t)plane32_at(st, Q_A + j, &q);
        sp->da[j] = st->pv[Q_A + j].step;
    }
    if (pmin < 1)
        pmin = 1;
    k = 30 - bitlen64((uint64_t)pmin);
    if (k < 0)
        k = 0;
    sp->k = k;
#if FX_ARMV6M
    /* times 2^k as shifts of the two's complement (a product by a variable
     * power of two is a 64 x 64 library call on Cortex-M0) */
    sp->p = (int64_t)((uint64_t)(p < 1 ? 1 : p) << k);
    sp->dp = (int64_t)((uint64_t)dp << k);
    sp->pmin = pmin << k;
    return (int64_t)((uint64_t)pend << k);
#else
    /* (as products GCC's host code for the Gouraud rows is 3,426
     * instructions shorter on the peer sphere) */
    sp->p = (p < 1 ? 1 : p) * ((int64_t)1 << k);
    sp->dp = dp * ((int64_t)1 << k);
    sp->pmin = pmin << k;
    return pend * ((int64_t)1 << k);
#endif
}

#if FX_ENABLE_GOURAUD && FX_PERSPECTIVE
/* A Gouraud span's perspective state for the 32-bit loops: P scaled by 2^k
 * (its smallest value on the span in [2^29, 2^31)), its step, the
 * attributes and their steps, and the Newton steps a pixel (persp_steps). */
typedef struct span32 {
    int32_t da[3], b[3], dp, n, r, p, a[3];
    uint32_t ush;
    int k, steps;
} span32_t;
/* (the first fourteen words in the order fx_gspan888 loads them; b, n, r
 * and ush are set only for it; tests/fw/gspan.c calls it with them) */
_Static_assert(offsetof(span32_t, b) == 12 && offsetof(span32_t, dp) == 24 && offsetof(span32_t, r) == 32 &&
                   offsetof(span32_t, a) == 40 && offsetof(span32_t, ush) == 52,
               "fx_gspan888 loads span32_t's words in this order");

/* span_persp_init and persp_steps in 32 bits where the planes' steps fit
 * (st->p32): P < 2^30 at the vertices and within 2^11 of the exact plane
 * on the triangle's pixels, so P and its value on the span's last pixel fit
 * int32; gouraud_span32_fin from P and the attributes at the span's first
 * pixel (g->a and g->da set by the caller, gouraud_rows), gouraud_span32_init from
 * span_persp_init where they do not fit (the same values either way).
 * Both return 0 when the scaled P does not fit 31 bits (the 64-bit loop
 * then draws). */
static FX_ALWAYS_INLINE int gouraud_span32_fin(const setup_t *st, span32_t *g, int n, int32_t p)
{
    const int32_t step = st->pv[Q_P].step;
    const int32_t pend = (int32_t)((uint32_t)p + (uint32_t)step * (uint32_t)(n - 1));
    int32_t pmin = p < pend ? p : pend, pmax = p < pend ? pend : p;
    uint32_t adp;
    int k;

    if (pmin < 1)
        pmin = 1;
    if (p < 1)
        p = 1;
    k = (FX_ARMV6M ? clz32_call((uint32_t)pmin) : fx_clz32((uint32_t)pmin)) - 2;
    if (k < 0)
        k = 0;
    if (pmax > (INT32_MAX >> k))
        return 0;
    /* |step| (n - 1) = |pend - p| < 2^(31 - k); n = 1 never steps */
    g->dp = n > 1 ? step * (1 << k) : 0;
    g->p = p * (1 << k);
    g->k = k;
    /* persp_steps: |dp| 64 < pmin (both scaled by 2^k) */
    adp = step < 0 ? 0u - (uint32_t)step : (uint32_t)step;
    g->steps = adp <= (uint32_t)(pmin - 1) >> 6 ? 1 : adp <= (uint32_t)(pmin - 1) >> 3 ? 2 : 0;
    return 1;
}

static FX_ALWAYS_INLINE int gouraud_span32_init(const setup_t *st, span32_t *g, int n, int64_t dx,
                                                int64_t dy)
{
    span_persp_t sp;
    int64_t pe = span_persp_init(st, &sp, 0, 3, n, dx, dy);
    if (pe >= ((int64_t)1 << 31) || sp.p >= ((int64_t)1 << 31))
        return 0;
    g->p = (int32_t)sp.p;
    g->dp = n > 1 ? (int32_t)sp.dp : 0; /* |dp| (n - 1) = |pe - p| */
    FX_UNROLL
    for (int j = 0; j < 3; j++) {
        g->a[j] = sp.a[j];
        g->da[j] = sp.da[j];
    }
    g->k = sp.k;
    g->steps = persp_steps(&sp);
    return 1;
}
#endif

#if FX_ENABLE_GOURAUD && FX_PERSPECTIVE
#if FX_THUMB1_ASM && FX_ENABLE_RGB888
/* gouraud_span32_loop's common cases on Cortex-M0 (no depth test, right
 * shift, RGB888; fx_gspan888c with the clamp) by hand: GCC keeps only some
 * of its sixteen values in registers and reloads the rest every pixel (43
 * instructions a pixel against these 35, 41 with the clamp). The same
 * arithmetic to the bit:
 *   r0 px, r1 scratch, r2 r, r3 P, r4..r6 the attributes, r7 the shift;
 *   r8..r10 the bases (with channel()'s 2^15), r11, ip, lr the
 *   attributes' steps;
 *   [sp] P's step, [sp, #4] the end. n >= 1, P in [2^29, 2^31) on every
 *   pixel and |P's step| 64 below its smallest value (gouraud_span32_fin,
 *   _init: steps 1), r = 2^30 / (P >> 15) at the first pixel.
 * Newton (newton32): e = 2^30 - (P >> 15) r wraps to -4 ((P >> 15) r) when
 * scaled by 4 (exact while |e| < 2^29; newton32 needs |e| < 2^25), so
 * e >> 12 = (-4 (P >> 15) r) >> 14 and no register holds 2^30. */
void fx_gspan888(uint8_t *px, const span32_t *g);
void fx_gspan888c(uint8_t *px, const span32_t *g);
/* one channel: (a >> 15) r >> shift + base, its byte; clamped (channel_r)
 * in fx_gspan888c (a triangle with a corner outside [1, 254]) */
#define FX_GSPAN_V(a, b)                                                         \
    "    asrs r1, " a ", #15\n"                                                 \
    "    muls r1, r2, r1\n"                                                     \
    "    asrs r1, r1, r7\n"                                                     \
    "    add r1, " b "\n"
#define FX_GSPAN_CH(a, b, off)                                                   \
    FX_GSPAN_V(a, b)                                                            \
    "    lsrs r1, r1, #16\n"                                                    \
    "    strb r1, [r0, #" off "]\n"
#define FX_GSPAN_CHC(a, b, off)                                                  \
    FX_GSPAN_V(a, b)                                                            \
    "    asrs r1, r1, #16\n"                                                    \
    "    cmp r1, #255\n"                                                        \
    "    bls 3f\n"                                                              \
    "    mvns r1, r1\n"                 /* < 0: 0, > 255: 255 (the low byte) */ \
    "    asrs r1, r1, #31\n"                                                    \
    "3:  strb r1, [r0, #" off "]\n"
#define FX_GSPAN(name, CH)                                                       \
    ".global " name "\n"                                                        \
    ".type " name ", %function\n"                                               \
    ".thumb_func\n"                                                             \
    name ":\n"                                                                  \
    "    push {r4, r5, r6, r7, lr}\n"                                           \
    "    mov r4, r8\n"                                                          \
    "    mov r5, r9\n"                                                          \
    "    mov r6, r10\n"                                                         \
    "    mov r7, r11\n"                                                         \
    "    push {r4, r5, r6, r7}\n"                                               \
    "    ldmia r1!, {r2, r3, r4, r5, r6, r7}\n" /* da0..2, b0..2 */             \
    "    mov r11, r2\n"                                                         \
    "    mov ip, r3\n"                                                          \
    "    mov lr, r4\n"                                                          \
    "    mov r8, r5\n"                                                          \
    "    mov r9, r6\n"                                                          \
    "    mov r10, r7\n"                                                         \
    "    ldmia r1!, {r2, r3}\n"                 /* dp, n */                     \
    "    lsls r4, r3, #1\n"                                                     \
    "    adds r3, r3, r4\n"                                                     \
    "    adds r3, r3, r0\n"                     /* end = px + 3 n */            \
    "    push {r2, r3}\n"                                                       \
    "    ldmia r1!, {r2, r3, r4, r5, r6, r7}\n" /* r, P, a0..2, shift */        \
    "    b 2f\n"                                                                \
    "1:  add r4, r11\n"                                                         \
    "    add r5, ip\n"                                                          \
    "    add r6, lr\n"                                                          \
    "    ldr r1, [sp, #0]\n"                                                    \
    "    adds r3, r3, r1\n"                                                     \
    "    lsrs r1, r3, #15\n"                                                    \
    "    muls r1, r2, r1\n"                                                     \
    "    lsls r1, r1, #2\n"                                                     \
    "    rsbs r1, r1, #0\n"                                                     \
    "    asrs r1, r1, #14\n"                                                    \
    "    muls r1, r2, r1\n"                                                     \
    "    asrs r1, r1, #18\n"                                                    \
    "    adds r2, r2, r1\n"                                                     \
    "2:\n"                                                                      \
    CH("r4", "r8", "0") CH("r5", "r9", "1") CH("r6", "r10", "2")               \
    "    adds r0, r0, #3\n"                                                     \
    "    ldr r1, [sp, #4]\n"                                                    \
    "    cmp r0, r1\n"                                                          \
    "    bne 1b\n"                                                              \
    "    add sp, #8\n"                                                          \
    "    pop {r4, r5, r6, r7}\n"                                                \
    "    mov r8, r4\n"                                                          \
    "    mov r9, r5\n"                                                          \
    "    mov r10, r6\n"                                                         \
    "    mov r11, r7\n"                                                         \
    "    pop {r4, r5, r6, r7, pc}\n"                                            \
    ".size " name ", . - " name "\n"
__asm__(".pushsection .text.fx_gspan888,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".code 16\n"
        ".balign 2\n"
        FX_GSPAN("fx_gspan888", FX_GSPAN_CH)
        FX_GSPAN("fx_gspan888c", FX_GSPAN_CHC)
        ".popsection\n");
#undef FX_GSPAN
#undef FX_GSPAN_CH
#undef FX_GSPAN_CHC
#undef FX_GSPAN_V

/* Draw a span with fx_gspan888 or _c: g from gouraud_span32_fin or _init
 * (steps 1), its bases set, s = 30 - sh - k >= 0. */
static FX_ALWAYS_INLINE void gspan_draw(const setup_t *st, uint8_t *px, span32_t *g, int n, int s)
{
    g->n = n;
    g->r = recip30_16(g->p);
    g->ush = (uint32_t)s;
    (st->col_inside ? fx_gspan888 : fx_gspan888c)(px, g);
}
#endif

#if FX_GOURAUD_TOL
/*
 * Gouraud spans as straight runs between exact knots (FX_GOURAUD_TOL):
 * runs of at most FX_GOURAUD_RUN pixels, the colour at each run's ends
 * from its own reciprocal (recip30_16, as a span's first pixel), and the
 * pixels between two knots on the straight line between their colours
 * where it provably stays near the perspective-correct one. Between two
 * knots the perspective-correct colour is the two knots' colours
 * interpolated with the weights P, so the line is off by at most
 * |c1 - c0| |P1 - P0| / (4 min P) (at s(1 - s) = 1/4): a run of m <=
 * RUN pixels within the triangle, where P >= its vertices' smallest minus
 * the planes' drift, is within the tolerance when its largest channel
 * change times m is at most st->run_lim (gouraud_run_lim); otherwise it is
 * halved until it is (a run of one pixel is its own knot). The line's
 * steps: (c1 - c0) / m as ((c1 - c0) >> 8) round(2^15 / m) >> 7, within
 * m |c1 - c0| / 2^16 + 2^8 + 2m of the exact line at the run's end (units
 * of 2^-16 LSB; m |c1 - c0| <= 2^26 by the limit: below 1/32 LSB).
 */
/* Spans shorter than this keep the per-pixel reciprocal: a run's far knot
 * costs about as much as 8 pixels of it on Cortex-M0 (a division, three
 * products, the bound; make bench-quick with 8, 12 and 16: 12 the fewest
 * Cortex-M0 instructions, the host within 0.4 % of its best). The same on
 * every target, so that the images are. */
#define RUNS_MIN 12

/* The span of n pixels takes the straight runs (both Gouraud row paths;
 * a macro: as an inline function GCC placed the host's row loop otherwise,
 * +2,300 instructions on the sphere) */
#define RUNS_TAKE(st, n) ((st)->run_lim >= 0 && (n) >= RUNS_MIN)
#define RUN_RECIP(m) (uint16_t)((32768 + (m) / 2) / (m))
#define RUN_RECIP8(m)                                                                                     \
    RUN_RECIP(m), RUN_RECIP(m + 1), RUN_RECIP(m + 2), RUN_RECIP(m + 3), RUN_RECIP(m + 4), RUN_RECIP(m + 5), \
        RUN_RECIP(m + 6), RUN_RECIP(m + 7)
static const uint16_t run_recip[65] = {0,              RUN_RECIP8(1),  RUN_RECIP8(9),  RUN_RECIP8(17),
                                       RUN_RECIP8(25), RUN_RECIP8(33), RUN_RECIP8(41), RUN_RECIP8(49),
                                       RUN_RECIP8(57)};
#undef RUN_RECIP8
#undef RUN_RECIP

/* A knot's colour channel (with channel()'s rounding in b): as the 32-bit
 * spans' first pixel. */
static FX_ALWAYS_INLINE int32_t knot_col(int32_t a, int32_t r, int s, int32_t b)
{
    return b + shift_signed(fx_asr32(a, 15) * r, s);
}

/* (c1 - c0) / m, the run's step (wrapping, not overflowing, where the
 * run is one pixel and d any value: that step is not used) */
static FX_ALWAYS_INLINE int32_t run_step(int32_t d, int m)
{
    return fx_asr32((int32_t)((uint32_t)fx_asr32(d, 8) * run_recip[m]), 7);
}

#if FX_THUMB1_ASM && FX_ENABLE_RGB888
/* run_line's common case on Cortex-M0 (RGB888, no depth test, no clamp) by
 * hand: 12 instructions a pixel, where GCC's register choice varied
 * between 12 and 14 with the code around it. v: the three channels (with
 * channel()'s rounding), then their steps; m >= 1 pixels. */
void fx_grun888(uint8_t *px, const int32_t v[6], int m);
RUN888_ASM(fx_grun888, 16)
#endif

/* m pixels on the line from c with steps dc (depth-test flag zt, clamp as
 * gouraud_span32_loop's). */
static FX_ALWAYS_INLINE void run_line(const setup_t *st, uint8_t *px, fx_depth_t *zb, int m, const fx_format_t fmt,
                                      uint32_t z, uint32_t dz, const int32_t c[3], const int32_t dc[3],
                                      const int zt, const int clamp)
{
    const int bpp = fx_format_bpp(fmt);
#if FX_THUMB1_ASM && FX_ENABLE_RGB888
    if (fmt == FX_FORMAT_RGB888 && !zt && !clamp && !FX_TRACK_IDS) {
        const int32_t v[6] = {c[0], c[1], c[2], dc[0], dc[1], dc[2]};
        fx_grun888(px, v, m);
        return;
    }
#endif
    int32_t c0 = c[0], c1 = c[1], c2 = c[2];
    const int32_t d0 = dc[0], d1 = dc[1], d2 = dc[2];
    uint8_t *end = px + (size_t)m * (size_t)bpp;
    (void)st;
    do {
        if (depth_pass_zt(zt, st, zb, z))
            fx_pixel_put(px, fmt, channel_in(c0, clamp), channel_in(c1, clamp), channel_in(c2, clamp));
        if (zt)
            z += dz;
        c0 += d0;
        c1 += d1;
        c2 += d2;
        px += bpp;
        zb++;
    } while (px != end);
}

static FX_ALWAYS_INLINE void gouraud_runs_loop(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                               const fx_format_t fmt, uint32_t z, uint32_t dz, const span32_t *g,
                                               const int zt, const int clamp)
{
    const int bpp = fx_format_bpp(fmt);
    const int s = 30 - st->sh[0] - g->k;
    const int32_t lim = st->run_lim;
    int32_t p = g->p, a[3] = {g->a[0], g->a[1], g->a[2]}, c[3];
    int32_t r = recip30_16(p);
    int left = n - 1; /* pixels before the last knot */
    int m = FX_GOURAUD_RUN;

    FX_UNROLL
    for (int j = 0; j < 3; j++)
        c[j] = knot_col(a[j], r, s, g->b[j]);
    while (left > 0) {
        int32_t p1, a1[3], c1[3], dc[3];
        if (m > left)
            m = left;
        /* the run's far knot; halve the run until its line is within the
         * tolerance (one pixel always is: it is its own knot) */
        for (;;) {
            uint32_t dmax = 0;
            p1 = p + g->dp * m;
            r = recip30_16(p1);
            FX_UNROLL
            for (int j = 0; j < 3; j++) {
                uint32_t d;
                a1[j] = a[j] + g->da[j] * m;
                c1[j] = knot_col(a1[j], r, s, g->b[j]);
                d = (uint32_t)c1[j] - (uint32_t)c[j];
                dc[j] = (int32_t)d;
                d = d & 0x80000000u ? 0u - d : d;
                dmax = d > dmax ? d : dmax;
            }
            /* (colours beyond [0, 255] may differ by more than 2^24) */
            if ((dmax < (1u << 24) && dmax * (uint32_t)m <= (uint32_t)lim) || m == 1)
                break;
            m >>= 1;
        }
        FX_UNROLL
        for (int j = 0; j < 3; j++)
            dc[j] = run_step(dc[j], m); /* (unused for one pixel: its knot) */
        run_line(st, px, zb, m, fmt, z, dz, c, dc, zt, clamp);
        px += (size_t)m * (size_t)bpp;
        zb += m;
        if (zt)
            z += dz * (uint32_t)m;
        p = p1;
        FX_UNROLL
        for (int j = 0; j < 3; j++) {
            a[j] = a1[j];
            c[j] = c1[j];
        }
        left -= m;
        if (m < FX_GOURAUD_RUN) /* (a power of two: fixel/config.h) */
            m <<= 1;
    }
    if (depth_pass_zt(zt, st, zb, z))
        fx_pixel_put(px, fmt, channel_in(c[0], clamp), channel_in(c[1], clamp), channel_in(c[2], clamp));
}

/* ... one copy per depth-test flag and clamp (gouraud_span32's). */
static FX_ALWAYS_INLINE void gouraud_runs_fmt(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                              const fx_format_t fmt, uint32_t z, uint32_t dz, const span32_t *g)
{
    if (SIZE_FIRST)
        gouraud_runs_loop(st, px, zb, n, fmt, z, dz, g, st->ztest, st->ztest || !st->col_inside);
    else if (st->ztest)
        gouraud_runs_loop(st, px, zb, n, fmt, z, dz, g, 1, 1);
    else if (st->col_inside)
        gouraud_runs_loop(st, px, zb, n, fmt, z, dz, g, 0, 0);
    else
        gouraud_runs_loop(st, px, zb, n, fmt, z, dz, g, 0, 1);
}

/* A span from gouraud_span32_init or _fin (steps 1; g->b set) as runs. */
static FX_NOINLINE void gouraud_runs(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n, const fx_format_t fmt,
                                     uint32_t z, uint32_t dz, const span32_t *g)
{
#define CALL(f) gouraud_runs_fmt(st, px, zb, n, f, z, dz, g)
    BY_FMT(fmt, CALL);
#undef CALL
}
#endif


/* gouraud_span32 for a span from gouraud_span32_init or _fin (one Newton
 * step a pixel; g->b set by the caller: gouraud_rows). */
static FX_ALWAYS_INLINE void gouraud_span32_g(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                              const fx_format_t fmt, uint32_t z, uint32_t dz, span32_t *g)
{
#if FX_GOURAUD_TOL
    if (RUNS_TAKE(st, n)) {
        gouraud_runs(st, px, zb, n, fmt, z, dz, g);
        return;
    }
#endif
#if FX_THUMB1_ASM && FX_ENABLE_RGB888
    const int s = 30 - st->sh[0] - g->k;
    if (fmt == FX_FORMAT_RGB888 && FX_ENABLE_DEPTH_SKIP && !st->ztest && !FX_TRACK_IDS && s >= 0) {
        gspan_draw(st, px, g, n, s);
        return;
    }
#endif
    gouraud_span32(st, px, zb, n, fmt, z, dz, g->p, g->dp, g->k, g->a, g->da);
}
#endif

/* Attribute j at the pixel: base + A 2^sh / P with r ~ 2^(60 - k) / P. */
static inline int32_t attr_at(const setup_t *st, const int32_t *a, int j, int64_t r, int k)
{
    return st->base[j] + (int32_t)fx_asr64((int64_t)a[j] * r, (unsigned)(60 - st->sh[j] - k));
}

#if FX_QUAD_PATHS
/* The pixel frame of the triangle's quadratics (fixel/quad.h): reference
 * pixel, barycentric gradients per pixel and values at its centre in Q28
 * (grad: num 2^16 / area2 for num < 2^56, here num 2^12). 0 for slivers. */
static int quad_frame_setup(setup_t *st, const fx_vert_t *const v[3], const inv_area_t *ia)
{
    fx_quad_frame_t *g = &st->qf;
    int64_t x1 = (int64_t)v[1]->sx - v[0]->sx, y1 = (int64_t)v[1]->sy - v[0]->sy;
    int64_t x2 = (int64_t)v[2]->sx - v[0]->sx, y2 = (int64_t)v[2]->sy - v[0]->sy;
    int64_t ex, ey;

    g->qx = (int32_t)fx_asr64(v[0]->sx, FX_SUBPIXEL_BITS);
    g->qy = (int32_t)fx_asr64(v[0]->sy, FX_SUBPIXEL_BITS);
    ex = (int64_t)g->qx * SUB_ONE + SUB_HALF - v[0]->sx; /* [-S/2, S/2] */
    ey = (int64_t)g->qy * SUB_ONE + SUB_HALF - v[0]->sy;
    g->ux = grad(y2 * SUB_ONE * 4096, ia);
    g->uy = grad(-x2 * SUB_ONE * 4096, ia);
    g->vx = grad(-y1 * SUB_ONE * 4096, ia);
    g->vy = grad(x1 * SUB_ONE * 4096, ia);
    if (!fx_quad_frame_ok(g))
        return 0;
    /* |ex|, |ey| <= S / 2 <= 2^7 and the differences below 2^23
     * (plane_init's budget): each product below 2^30, a 32-bit one (not a
     * 64-bit library product on Cortex-M0) */
    {
        const int32_t e_x = (int32_t)ex, e_y = (int32_t)ey;
        g->u0 = grad(((int64_t)(e_x * (int32_t)y2) - (int64_t)(e_y * (int32_t)x2)) * 4096, ia);
        g->v0 = grad(((int64_t)(e_y * (int32_t)x1) - (int64_t)(e_x * (int32_t)y1)) * 4096, ia);
    }
    return 1;
}

/* 1 when the quadratic through the fit nodes' colours is within tol of
 * col[k] (255 c in Q16) on every channel. c32: the caller found every fit
 * node's colour below 2^24 in magnitude (col_small), so that on Cortex-M0
 * the sum is taken without 64-bit products (library calls there; on
 * 64-bit hosts and Cortex-M3 the 64-bit one is as cheap). */
static int col_fits(const int32_t col[][3], int k, int64_t tol, int c32)
{
    int32_t w[FX_QUAD_FIT];
    fx_quad_w36(k, w); /* 36 Q(k) = sum w_i col_i (fx_quad_at36) */
    FX_UNROLL
    for (int c = 0; c < 3; c++) {
        int64_t e;
        if (FX_ARMV6M && c32 && fx_mag32(col[k][c]) < (1u << 24)) {
            /* every term below 2^24 times at most 96 in all: the sum and
             * the test in 32 bits */
            const int32_t t36 = (int32_t)(36 * tol); /* (tol: COL_TOL, GOURAUD_TOL) */
            int32_t e32 = -36 * col[k][c];
            FX_UNROLL
            for (int i = 0; i < FX_QUAD_FIT; i++)
                e32 += w[i] * col[i][c];
            if (e32 > t36 || e32 < -t36)
                return 0;
            continue;
        }
        e = -36 * (int64_t)col[k][c];
        FX_UNROLL
        for (int i = 0; i < FX_QUAD_FIT; i++)
            e += fx_smul64(w[i], col[i][c]);
        if (e > 36 * tol || e < -36 * tol)
            return 0;
    }
    return 1;
}

/* st->col_inside from the fit nodes' colours (255 c in Q16, one channel):
 * the quadratic through six values stays within their range widened by a
 * third of it on either side (the six-node triangle's Lebesgue constant is
 * 5/3), so when that is within [0.5, 254.5] LSB the channel needs no clamp. */
static int col_inside(const int64_t f[FX_QUAD_FIT])
{
    int64_t lo = f[0], hi = f[0];
    for (int i = 1; i < FX_QUAD_FIT; i++) {
        lo = f[i] < lo ? f[i] : lo;
        hi = f[i] > hi ? f[i] : hi;
    }
    /* |f| < 2^24 (col_quads): on Cortex-M0 (hi - lo) / 3 from fx_udiv3,
     * without the 64-bit library division (~340 instructions) */
    const int64_t t = FX_ARMV6M ? (int64_t)fx_udiv3((uint32_t)(hi - lo)) : (hi - lo) / 3;
    return lo - t >= 32768 && hi + t <= 254 * 65536 + 32768;
}

#if FX_ENABLE_PHONG && FX_SHADE_SPAN /* (Phong's set-up alone uses them) */
/* Every fit node's colour below 2^24 in magnitude (col_fits' c32). */
static int col_small(const int32_t col[][3])
{
    int small = 1;
    for (int i = 0; i < FX_QUAD_FIT; i++)
        FX_UNROLL
        for (int c = 0; c < 3; c++)
            small &= col[i][c] > -(1 << 24) && col[i][c] < (1 << 24);
    return small;
}

/* The colours' second differences: each edge's middle within lim of the
 * mean of its ends, on every channel. A colour that bends more across the
 * triangle than that is not smooth at this scale, whatever the checks say. */
static int col_gentle(const int32_t col[][3], int64_t lim)
{
    static const uint8_t ends[3][2] = {{0, 1}, {1, 2}, {0, 2}}; /* nodes 3, 4, 5 */
    FX_UNROLL
    for (int e = 0; e < 3; e++)
        FX_UNROLL
        for (int c = 0; c < 3; c++) {
            int64_t d = 2 * (int64_t)col[3 + e][c] - col[ends[e][0]][c] - col[ends[e][1]][c];
            if (d > 2 * lim || d < -2 * lim)
                return 0;
        }
    return 1;
}
#endif

/*
 * The quadratics in 32 bits: fx_quad_coeffs's coefficients (in the pixel
 * offsets X, Y from the frame's reference pixel) rounded to units of 2^-sh
 * of theirs (quad32), a polynomial with integer coefficients that every
 * target evaluates and steps exactly, mod 2^32 (its values inside the
 * triangle are below 2^31), the same at any pixel whatever the band or the
 * path to it. Rounding moves a value by at most (1 + |X| + |Y| + X^2 + |X Y|
 * + Y^2) / 2 units: within QUAD32_EXTENT = 256 pixels of the reference,
 * below 98,560 units, i.e. 3 units of Q1.15 for the samples (2^-30 units)
 * and 0.024 LSB for the colours (2^-22 LSB units); larger triangles take
 * neither quadratic path (quad32_fits).
 */
#define QUAD32_EXTENT 256
#define COL_FRAC32 22
#define SAMPLE_SH32 (FX_SHADE_SAMPLE_FRAC - FX_SHADE_SAMPLE_FRAC32) /* Q1.55 -> Q1.30 */
#define COL_SH32 (40 - COL_FRAC32)                                  /* 2^-40 -> 2^-22 LSB */

/* c (fx_quad_coeffs, int64) rounded to 2^-sh of its units; 0 when a
 * coefficient does not fit int32 (the path is then not taken). */
static int quad32(const int64_t c[6], unsigned sh, int32_t out[6])
{
    for (int i = 0; i < 6; i++) {
        int64_t v = fx_asr64(c[i] + ((int64_t)1 << (sh - 1)), sh);
        if (v < INT32_MIN || v > INT32_MAX)
            return 0;
        out[i] = (int32_t)v;
    }
    return 1;
}

/* Every pixel of the triangle within QUAD32_EXTENT of the frame's
 * reference pixel (the vertices' pixels bound them). */
static int quad32_fits(const setup_t *st, const fx_vert_t *const v[3])
{
    for (int i = 0; i < 3; i++) {
        const int32_t x = fx_asr32(v[i]->sx, FX_SUBPIXEL_BITS) - st->qf.qx;
        const int32_t y = fx_asr32(v[i]->sy, FX_SUBPIXEL_BITS) - st->qf.qy;
        if (x < -(QUAD32_EXTENT - 1) || x > QUAD32_EXTENT - 1 || y < -(QUAD32_EXTENT - 1) ||
            y > QUAD32_EXTENT - 1)
            return 0;
    }
    return 1;
}

/* The colour as quadratics (st->lc, st->tri_col) through the fit nodes'
 * colours col (255 c in Q16, < 2^24: coefficients in units of 2^-24, so the
 * channel is val / 2^40, quad32: 2^-22), and st->col_inside; 0 when the
 * coefficients do not fit quad32. */
static int col_quads(setup_t *st, const int32_t col[][3])
{
    int64_t f[FX_QUAD_FIT], c64[6];
    st->col_inside = 1;
    for (int c = 0; c < 3; c++) {
        for (int i = 0; i < FX_QUAD_FIT; i++) {
            f[i] = col[i][c];
            if (f[i] <= -((int64_t)1 << 24) || f[i] >= ((int64_t)1 << 24))
                return 0; /* beyond fx_quad_coeffs's range (colours outside [0, 1]) */
        }
        st->col_inside &= col_inside(f);
        fx_quad_coeffs(f, &st->qf, 24, c64);
        if (!quad32(c64, COL_SH32, st->lc[c]))
            return 0;
    }
    st->tri_col = 1;
    return 1;
}

#endif

#if FX_GOURAUD_QUAD
/* Gouraud bound: the quadratic within 1/16 LSB of the exact
 * perspective-correct colour at the four check nodes. */
#define GOURAUD_TOL (65536 / 16)

/*
 * Gouraud with the colour as quadratics over the triangle (tri_col): the
 * perspective-correct colour sum q_i c_i l_i / sum q_i l_i is a rational
 * function whose cubic and higher terms scale with the square of the
 * relative change of q across the triangle; at the fit nodes and the check
 * nodes its value is exact (fx_quad_persp), so the check measures the fit
 * itself. c: the corners with attr 0..2 = 255 c in Q16 (< 2^24).
 */
static void gouraud_tri_setup(setup_t *st, const fx_vert_t *const c[3], const inv_area_t *ia)
{
    int32_t col[FX_QUAD_NODES][3];

    st->tri_col = 0;
    if (!quad_frame_setup(st, c, ia) || !quad32_fits(st, c))
        return;
    for (int k = 0; k < FX_QUAD_NODES; k++) {
        int32_t v[3];
        fx_quad_persp(c, fx_quad_node[k], 3, v);
        for (int ch = 0; ch < 3; ch++)
            col[k][ch] = v[ch];
    }
    for (int k = FX_QUAD_CENTRE; k < FX_QUAD_NODES; k++)
        if (!col_fits(col, k, GOURAUD_TOL, 0))
            return;
    (void)col_quads(st, col); /* else the per-pixel path */
}
#endif

#if FX_QUAD_PATHS
/* A quadratic on row y (yy = y^2) as e + x (f + c3 x) (mod 2^32). */
static FX_ALWAYS_INLINE void quad_row(const int32_t c[6], uint32_t y, uint32_t yy, uint32_t *e, uint32_t *f)
{
    *e = (uint32_t)c[0] + (uint32_t)c[2] * y + (uint32_t)c[5] * yy;
    *f = (uint32_t)c[1] + (uint32_t)c[4] * y;
}

/* The nqd quadratics' value, x-difference and second x-difference at the
 * span's first pixel, (dx, dy) in sub-pixel units from vertex 0, mod 2^32:
 * Q = c0 + c1 X + c2 Y + c3 X^2 + c4 X Y + c5 Y^2. */
static FX_NOINLINE void quads_at(const setup_t *st, const int32_t (*qc)[6], int nqd, int64_t dx, int64_t dy,
                                 uint32_t val[], uint32_t d[], uint32_t dd[])
{
    const uint32_t x = (uint32_t)(pixel_of(dx, st->x0) - st->qf.qx);
    const uint32_t y = (uint32_t)(pixel_of(dy, st->y0) - st->qf.qy);
    const uint32_t yy = y * y;
    for (int q = 0; q < nqd; q++) {
        /* d = f + c3 (2 x + 1) */
        const int32_t *c = qc[q];
        const uint32_t c3x = (uint32_t)c[3] * x;
        uint32_t e, f;
        quad_row(c, y, yy, &e, &f);
        val[q] = e + x * (f + c3x);
        d[q] = f + 2u * c3x + (uint32_t)c[3];
        dd[q] = (uint32_t)c[3] * 2u;
    }
}

/* Gouraud or Phong where the colour itself is a quadratic over the
 * triangle (st->tri_col): three forward-differenced channels, nothing else
 * per pixel (255 c in units of 2^-40). The channels are clamped to
 * [0, 255] unless the set-up found every node at least one LSB inside
 * (st->col_inside; the fit's error is far below one LSB). */
static FX_ALWAYS_INLINE void span_quad_col_loop(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                                const fx_format_t fmt, int64_t dx, int64_t dy,
                                                const int clamp, const int zt)
{
    const int bpp = fx_format_bpp(fmt);
    uint32_t z = plane32(st, Q_Z, dx, dy);
    const uint32_t dz = (uint32_t)st->pv[Q_Z].step;
    /* quad32: exact steps mod 2^32 (the rounding added to the value) */
    uint32_t val[3], d[3], dd[3];
    quads_at(st, (const int32_t (*)[6])st->lc, 3, dx, dy, val, d, dd);
    for (int c = 0; c < 3; c++)
        val[c] += (uint32_t)1 << (COL_FRAC32 - 1);
    for (;;) {
        /* (Cortex-M0: the band's flag read at each pixel, as before the
         * copies per flag elsewhere; zt in a register costs it 2,880
         * instructions of the peer sphere's Phong frame) */
        if (FX_ARMV6M ? depth_pass(st, zb, z) : depth_pass_zt(zt, st, zb, z)) {
            uint8_t ch[3];
            FX_UNROLL
            for (int c = 0; c < 3; c++) {
                int32_t v = fx_asr32((int32_t)val[c], COL_FRAC32);
                ch[c] = (uint8_t)(clamp ? (v < 0 ? 0 : v > 255 ? 255 : v) : v);
            }
            fx_pixel_put(px, fmt, ch[0], ch[1], ch[2]);
        }
        if (--n == 0)
            break;
        z += dz;
        FX_UNROLL
        for (int c = 0; c < 3; c++) {
            val[c] += d[c];
            d[c] += dd[c];
        }
        px += bpp;
        zb++;
    }
}

#if FX_THUMB1_ASM && FX_ENABLE_RGB888
/* span_quad_col_loop's common case on Cortex-M0 (RGB888, no depth test, no
 * clamp) by hand: n >= 1 pixels whose channel j is bits COL_FRAC32 ..
 * COL_FRAC32 + 7 of w[j], then w[j] += w[3 + j], w[3 + j] += w[6 + j]
 * (mod 2^32). 15 instructions a pixel against GCC's ~45 (the nine values
 * spill there); the steps and second steps in r5..r7 and r8..r10, the end
 * in r11. tests/fw/gspan.c checks it on QEMU against a C model. */
void fx_qrun888(uint8_t *px, const uint32_t w[9], int n);
_Static_assert(COL_FRAC32 == 22, "fx_qrun888 takes bits 22 .. 29 of each channel");
__asm__(".pushsection .text.fx_qrun888,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".code 16\n"
        ".balign 2\n"
        ".global fx_qrun888\n"
        ".type fx_qrun888, %function\n"
        ".thumb_func\n"
        "fx_qrun888:\n"
        "    push {r4, r5, r6, r7, lr}\n"
        "    mov r3, r8\n"
        "    mov r4, r9\n"
        "    mov r5, r10\n"
        "    mov r6, r11\n"
        "    push {r3, r4, r5, r6}\n"
        "    lsls r3, r2, #1\n"
        "    adds r2, r2, r3\n"
        "    adds r2, r2, r0\n"
        "    mov r11, r2\n"                     /* end = px + 3 n */
        "    ldr r2, [r1, #24]\n"
        "    ldr r3, [r1, #28]\n"
        "    ldr r4, [r1, #32]\n"
        "    mov r8, r2\n"
        "    mov r9, r3\n"
        "    mov r10, r4\n"                     /* the second steps */
        "    ldmia r1!, {r2, r3, r4}\n"         /* the channels */
        "    ldmia r1!, {r5, r6, r7}\n"         /* their steps */
        "1:  lsrs r1, r2, #22\n"
        "    strb r1, [r0, #0]\n"
        "    lsrs r1, r3, #22\n"
        "    strb r1, [r0, #1]\n"
        "    lsrs r1, r4, #22\n"
        "    strb r1, [r0, #2]\n"
        "    adds r0, r0, #3\n"
        "    adds r2, r2, r5\n"
        "    adds r3, r3, r6\n"
        "    adds r4, r4, r7\n"
        "    add r5, r8\n"
        "    add r6, r9\n"
        "    add r7, r10\n"
        "    cmp r0, r11\n"
        "    bne 1b\n"
        "    pop {r3, r4, r5, r6}\n"
        "    mov r8, r3\n"
        "    mov r9, r4\n"
        "    mov r10, r5\n"
        "    mov r11, r6\n"
        "    pop {r4, r5, r6, r7, pc}\n"
        ".size fx_qrun888, . - fx_qrun888\n"
        ".popsection\n");
#endif

/* (kept out of line: inlined into every mode's span loop it costs Cortex-M0
 * the low registers the flat and Gouraud loops need) */
static FX_NOINLINE void span_quad_col(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                           const fx_format_t fmt, int64_t dx, int64_t dy)
{
#if FX_THUMB1_ASM && FX_ENABLE_RGB888
    if (fmt == FX_FORMAT_RGB888 && FX_ENABLE_DEPTH_SKIP && st->col_inside && !st->ztest && !FX_TRACK_IDS) {
        uint32_t w[9];
        quads_at(st, (const int32_t (*)[6])st->lc, 3, dx, dy, w, w + 3, w + 6);
        for (int c = 0; c < 3; c++)
            w[c] += (uint32_t)1 << (COL_FRAC32 - 1);
        fx_qrun888(px, w, n);
        return;
    }
#endif
#if FX_ARMV6M
    if (SIZE_FIRST)
        span_quad_col_loop(st, px, zb, n, fmt, dx, dy, !st->col_inside, st->ztest);
    else if (st->col_inside)
        span_quad_col_loop(st, px, zb, n, fmt, dx, dy, 0, st->ztest);
    else
        span_quad_col_loop(st, px, zb, n, fmt, dx, dy, 1, st->ztest);
#else
    /* elsewhere one copy per format, clamp and depth-test flag (peer
     * sphere Phong, callgrind of fixel-sim: 7,877,654 -> 7,675,411
     * instructions); the clamp where col_inside is 0, as on Cortex-M0, so
     * that the host and Cortex-M0 take the same clamp decision */
#define CALL(f) (st->ztest ? (st->col_inside ? span_quad_col_loop(st, px, zb, n, f, dx, dy, 0, 1)     \
                                             : span_quad_col_loop(st, px, zb, n, f, dx, dy, 1, 1))    \
                 : st->col_inside ? span_quad_col_loop(st, px, zb, n, f, dx, dy, 0, 0)            \
                                  : span_quad_col_loop(st, px, zb, n, f, dx, dy, 1, 0))
    BY_FMT(fmt, CALL);
#undef CALL
#endif
}
#endif

#if FX_ENABLE_PHONG && FX_SHADE_SPAN
/* 2^60 / p for p in [2^12, 2^62) without a division: fx_recip_norm of the
 * top 32 bits (relative error < 2^-30). */
static int64_t recip60(int64_t p)
{
    int c = fx_clz64((uint64_t)p);
    uint32_t m = (uint32_t)(((uint64_t)p << c) >> 32);
    uint32_t r = fx_recip_norm(m); /* ~ 2^63 / m */
    /* 2^60 / p = 2^60 / (m 2^(32 - c)) = r 2^(c - 35) */
    return c >= 35 ? (int64_t)r << (c - 35) : (int64_t)(r >> (35 - c));
}

/* The world position at pixel i + dj of the span, from the state at pixel i:
 * attributes 0..2 and P stepped dj times. */
static fx_vec3_t span_pos_at(const setup_t *st, const span_persp_t *sp, const int32_t *a, int64_t p,
                             int64_t r, int dj)
{
    int32_t b[3];
    if (dj) {
        for (int j = 0; j < 3; j++)
            b[j] = a[j] + sp->da[j] * dj;
        r = recip60(p + sp->dp * dj);
        a = b;
    }
    return fx_vec3(attr_at(st, a, 0, r, sp->k), attr_at(st, a, 1, r, sp->k), attr_at(st, a, 2, r, sp->k));
}

#define SAMPLE_MAX (FX_SHADE_SAMPLE_N * FX_MAX_LIGHTS)
#define SAMPLE_TRI (FX_SHADE_SAMPLE_N * FX_SPAN_TRI_LIGHTS)
#define SF FX_SHADE_SAMPLE_FRAC

/* m (Q1.15, |m|^2 = nn in Q2.30 within 0.1 of 1) scaled to unit length:
 * one Newton step of 1/sqrt(nn) from 1, (3 - nn) / 2, and a second when
 * steps > 1 (phong_fast_steps). */
static FX_ALWAYS_INLINE void normal_renorm(int32_t m[3], int32_t nn, int steps)
{
    int32_t rn = 3 * (1 << 14) - fx_asr32(nn, 16); /* Q1.15 */
    if (steps > 1) {
        int32_t t = fx_asr32(fx_asr32(nn, 15) * rn, 15); /* nn r, Q15 */
        t = fx_asr32(t * rn, 15);                       /* nn r^2 */
        rn = (int32_t)(((uint32_t)rn * (uint32_t)(3 * (1 << 15) - t)) >> 16); /* < 2^32 */
    }
    FX_UNROLL
    for (int j = 0; j < 3; j++)
        m[j] = fx_asr32(m[j] * rn, 15);
}

/* The pixel's unit normal in Q1.15 from attributes 3..5 (one group: one
 * shift, shn = 61 - sh - k, see normal_shift): one or two Newton steps of
 * 1/sqrt(|n|^2) from 1 (st->fast; the set-up bounds |n|^2 so that the
 * length ends within 2^-11 of 1, phong_fast_steps). */
static FX_ALWAYS_INLINE unsigned normal_shift(const setup_t *st, int k)
{
    return (unsigned)(61 - st->sh[3] - k);
}

static FX_ALWAYS_INLINE void span_normal(const setup_t *st, const int32_t *a, int64_t r, unsigned shn,
                                         int32_t m[3])
{
    int32_t nn = 0;
    FX_UNROLL
    for (int j = 0; j < 3; j++) {
        /* attr_at with base 0 (normals are absolute), Q16.16 -> Q1.15 */
        m[j] = (int32_t)fx_asr64((int64_t)a[3 + j] * r, shn);
        nn += m[j] * m[j]; /* Q2.30, < 2^30 1.1 */
    }
    normal_renorm(m, nn, st->fast);
}


/* span_normal in 32-bit arithmetic: A >> 15 (< 2^15) times r (<= 2^16),
 * shifted by s = 31 - sh - k (the value v = A 2^sh / P in Q16.16 is
 * A16 r 2^(sh + k - 30), halved for Q1.15); within 2^-14 of the 64-bit
 * path's direction, as gouraud_span32's colours. */
static FX_ALWAYS_INLINE void span_normal32(const int32_t *a, int32_t r, int s, int32_t m[3], int fast)
{
    int32_t nn = 0;
    FX_UNROLL
    for (int j = 0; j < 3; j++) {
        m[j] = shift_signed(fx_asr32(a[3 + j], 15) * r, s);
        nn += m[j] * m[j];
    }
    normal_renorm(m, nn, fast);
}


static FX_ALWAYS_INLINE int64_t persp_next(int64_t r, int64_t p, int steps)
{
    if (steps == 0)
        return recip60(p);
    r = newton(r, p);
    return steps > 1 ? newton(r, p) : r;
}

/*
 * Phong with the span evaluator (fixel/shade.h), samples interpolated over
 * the whole triangle (st->tri_lit): each sample value is a quadratic in the
 * pixel position (phong_tri_setup), stepped along the span by forward
 * differences (value += d, d += dd; exact in wrapping 64-bit arithmetic up
 * to the coefficients' rounding). Per pixel only the normal and
 * fx_shade_span_pixel.
 */
static FX_ALWAYS_INLINE void span_phong_tri_loop(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                                 const fx_format_t fmt, int64_t dx, int64_t dy,
                                                 const int nl, span_persp_t *sp, const int w32,
                                                 const int zt)
{
    const int bpp = fx_format_bpp(fmt);
    const int ns = FX_SHADE_SAMPLE_N * nl;
    const int fast = st->fast; /* pixel stores may alias *st */
    uint32_t z = plane32(st, Q_Z, dx, dy);
    const uint32_t dz = (uint32_t)st->pv[Q_Z].step;
    int32_t *a = sp->a;
    uint32_t val[SAMPLE_TRI], d[SAMPLE_TRI], dd[SAMPLE_TRI]; /* quad32, Q1.30, exact steps mod 2^32 */
    int64_t p = sp->p, r = 0;
    int32_t p32 = 0, r32 = 0;
    const int steps = persp_steps(sp);
    const unsigned shn = normal_shift(st, sp->k);
    const int s32 = 31 - st->sh[3] - sp->k; /* the 32-bit reciprocal's shift, + 1 for Q1.15 */

    if (w32) {
        p32 = (int32_t)p;
        r32 = recip30_16(p32);
    } else {
        r = recip60(p);
    }
    quads_at(st, (const int32_t (*)[6])st->lq, ns, dx, dy, val, d, dd);
    for (;;) {
        if (depth_pass_zt(zt, st, zb, z)) {
            int32_t m[3];
            fx_rgb_t c;
            if (w32)
                span_normal32(a, r32, s32, m, fast);
            else
                span_normal(st, a, r, shn, m);
            c = fx_shade_span_pixel2(st->mat, nl, m, NULL, (const int32_t *)val);
            fx_pixel_put(px, fmt, fx_channel8(c.r), fx_channel8(c.g), fx_channel8(c.b));
        }
        if (--n == 0)
            break;
        if (zt)
            z += dz;
        FX_UNROLL
        for (int j = 3; j < 6; j++)
            a[j] += sp->da[j];
        FX_UNROLL
        for (int q = 0; q < ns; q++) {
            val[q] += d[q];
            d[q] += dd[q];
        }
        if (w32) {
            p32 += (int32_t)sp->dp;
            r32 = newton32(r32, p32);
        } else {
            p += sp->dp;
            r = persp_next(r, p, steps);
        }
        px += bpp;
        zb++;
    }
}

#if FX_PHONG_TOL
/*
 * Phong colour runs (FX_PHONG_TOL > 0; the 32-bit spans of tri_lit
 * triangles): the evaluator's colour (span_phong_tri_loop's, with each
 * knot's own reciprocal) only at knots, and straight lines between them.
 * A run of L pixels from knot S takes knots at its end E and its middle
 * M; if the line S..E passes within 4 FX_PHONG_TOL / 256 LSB of M's colour,
 * the three knots have the same kinks (a channel clamped at 1, which
 * lights light them) and no specular term changes faster than the run can
 * follow (phong_peak_ok), the halves S..M and M..E are drawn as lines,
 * else E moves to M and the run halves (runs of 2 are all knots). A colour
 * that is quadratic over the run is then within FX_PHONG_TOL / 256 LSB of
 * each half's line; the middle test cannot see a cubic part (zero at the
 * middle), which the specular check bounds only by a width rule: the
 * benchmark's error columns and tests/test_span.c measure the images. L:
 * at most FX_PHONG_RUN, at most twice the last run's.
 */

/* A span's state at its first pixel: attributes 3..5 (the normal's
 * numerators) and their steps, P and its step, the samples' quadratics
 * on its row: v(x) = e + x (f + c x) with x the column from the quadratics'
 * origin (st->qf.qx; x0 the span's first), e = c0 + c2 y + c5 y^2,
 * f = c1 + c4 y (mod 2^32, as quads_at). */
typedef struct phong_span {
    int32_t a[6], da[6], p, dp;
    uint32_t e[SAMPLE_TRI], f[SAMPLE_TRI], c[SAMPLE_TRI], x0;
} phong_span_t;

/* A knot: its colour (phong_knot) and, per light, m - h (the unit normal
 * minus the half vector) in Q3.12 (|.| <= 2 + 2^-10). */
typedef struct phong_col {
    uint32_t c8[3];
    int16_t d[FX_SPAN_TRI_LIGHTS][3];
} phong_col_t;

/* round(2^16 / L) for run lengths L = 2 .. 64: at most 2^15, so that a
 * colour difference (|.| <= 65280) times it stays below 2^31 (phong_steps);
 * phong_inv[L] (L - 1) < 2^16 and h phong_inv[L] <= 2^15 + L / 4 for
 * h <= L / 2 (a line's pixels stay between its knots' colours, up to the
 * rounding). */
#define PINV(L) (uint16_t)((65536u + (L) / 2u) / (L))
static const uint16_t phong_inv[65] = {
    0,         0,         PINV(2),  PINV(3),  PINV(4),  PINV(5),  PINV(6),  PINV(7),  PINV(8),  PINV(9),
    PINV(10),  PINV(11),  PINV(12), PINV(13), PINV(14), PINV(15), PINV(16), PINV(17), PINV(18), PINV(19),
    PINV(20),  PINV(21),  PINV(22), PINV(23), PINV(24), PINV(25), PINV(26), PINV(27), PINV(28), PINV(29),
    PINV(30),  PINV(31),  PINV(32), PINV(33), PINV(34), PINV(35), PINV(36), PINV(37), PINV(38), PINV(39),
    PINV(40),  PINV(41),  PINV(42), PINV(43), PINV(44), PINV(45), PINV(46), PINV(47), PINV(48), PINV(49),
    PINV(50),  PINV(51),  PINV(52), PINV(53), PINV(54), PINV(55), PINV(56), PINV(57), PINV(58), PINV(59),
    PINV(60),  PINV(61),  PINV(62), PINV(63), PINV(64)};
#undef PINV

/* (out of line when built for size on ARMv6-M: SIZE_FIRST) */
#if SIZE_FIRST
#define PHONG_INLINE FX_NOINLINE
#else
#define PHONG_INLINE FX_ALWAYS_INLINE
#endif
/* Shorter spans keep the per-pixel evaluator: a knot (its reciprocal, the
 * quadratics at it) costs more than a pixel's Newton step and steps, and
 * short spans have few pixels a knot. Host instructions a frame (callgrind
 * of fixel-sim, band 16, at 415f649) with 1, 4, 8 and 12: the peer sphere
 * 8.34 / 8.34 / 8.36 / 8.49 M, the dense scene 80.21 / 79.89 / 79.36 /
 * 79.26 M (79.45 M with FX_PHONG_TOL=0): of those, 8 the least that keeps
 * the dense scene from getting slower on the host. The same on every
 * target, so that the images are. */
#define PHONG_RUNS_MIN 8

/* The evaluator's colour at pixel k of the span, 255 c in units of 2^-8
 * (< 2^16): the 8-bit value (c8 + 128) >> 8 is fx_channel8's of the same
 * c. The quadratics there: e + x (f + c x), x = x0 + k, the values quads_at's
 * steps reach (exact mod 2^32); the attributes and P values of the span's
 * pixels (no overflow: each is one, the arithmetic unsigned only for the
 * intermediate product). Returns the knot's kinks, on which a run's knots
 * must agree: bit c for a channel clamped at 1, bits 3 + li and 11 + li
 * for a light that lights it and whose specular term is taken
 * (fx_shade_span_sum2's lit). (Lines between unclamped colours, clamped at
 * each pixel, were measured: across the highlight's edge the unclamped
 * colour is too far from quadratic: span_sphere_phong 3 LSB off.) */
static PHONG_INLINE unsigned phong_knot(const setup_t *st, const phong_span_t *ps, int k, int nl, int s32,
                                        phong_col_t *kc)
{
    uint32_t *c8 = kc->c8;
    const uint32_t uk = (uint32_t)k, x = ps->x0 + uk;
    const int ns = FX_SHADE_SAMPLE_N * nl;
    int32_t a[6], m[3];
    uint32_t val[SAMPLE_TRI], acc[3];
    unsigned lit, sat = 0;
    FX_UNROLL
    for (int j = 3; j < 6; j++)
        a[j] = (int32_t)((uint32_t)ps->a[j] + (uint32_t)ps->da[j] * uk);
#if FX_ARMV6M
    /* (unrolled as below, GCC's registers cost the Cortex-M0 Phong frame
     * +0.8 %) */
    for (int q = 0; q < ns; q++)
        val[q] = ps->e[q] + x * (ps->f[q] + ps->c[q] * x);
#else
    /* a light's seven unrolled (peer sphere Phong, callgrind of fixel-sim:
     * 7,703,293 -> 7,534,285 instructions) */
    for (int q0 = 0; q0 < ns; q0 += FX_SHADE_SAMPLE_N)
        FX_UNROLL
        for (int q = q0; q < q0 + FX_SHADE_SAMPLE_N; q++)
            val[q] = ps->e[q] + x * (ps->f[q] + ps->c[q] * x);
#endif
    span_normal32(a, recip30_16((int32_t)((uint32_t)ps->p + (uint32_t)ps->dp * uk)), s32, m, st->fast);
    fx_shade_span_sum2(st->mat, nl, m, NULL, (const int32_t *)val, acc, &lit);
    for (int li = 0; li < nl; li++)
        FX_UNROLL
        for (int j = 0; j < 3; j++)
            kc->d[li][j] = (int16_t)fx_asr32(m[j] - fx_shade_sample_q15(NULL, (const int32_t *)val,
                                                                         FX_SHADE_SAMPLE_N * li + 3 + j), 3);
#if FX_ARMV6M
    if ((acc[0] | acc[1] | acc[2]) <= (uint32_t)Q16_ONE) { /* (each at most the OR: none clamped) */
        FX_UNROLL
        for (int c = 0; c < 3; c++)
            c8[c] = (acc[c] * 255u) >> 8;
        return lit << 3;
    }
#endif
    FX_UNROLL
    for (int c = 0; c < 3; c++) {
        uint32_t v = acc[c]; /* fx_shade_span_pixel2's clamp */
        if (v > (uint32_t)Q16_ONE) {
            v = (uint32_t)Q16_ONE;
            sat |= 1u << c;
        }
        c8[c] = (v * 255u) >> 8;
    }
    return sat | lit << 3;
}

/* The line's steps from knot colour c0 to c1 over L >= 1 pixels (2^-24
 * LSB: |c1 - c0| <= 65280 times phong_inv[L] <= 2^15 is below 2^31; for
 * L = 1, phong_inv[1] = 0: no step). */
static FX_ALWAYS_INLINE void phong_steps(const uint32_t c0[3], const uint32_t c1[3], int L, uint32_t stp[3])
{
    FX_UNROLL
    for (int c = 0; c < 3; c++)
        stp[c] = (uint32_t)(((int32_t)c1[c] - (int32_t)c0[c]) * (int32_t)phong_inv[L]);
}

/* Whether the line from cs to ce over L pixels passes within 4 tol of the
 * knot colour cm at its pixel h (then each half's line, drawn, is within
 * ~tol of a colour that is quadratic over the run). */
/*
 * Bent runs: where the line over a run misses its middle knot by more than
 * 4 tol (its halves' lines would be off by more than tol) but by at most
 * 4 PHONG_BEND tol, the run is drawn as four chords of the parabola
 * through its three knots (each within 1/16 of the miss, tol, of the
 * parabola) if the parabola passes within PHONG_BEND_TOL of a fourth knot
 * at the first quarter (phong_bend_ok); else the run is halved as before,
 * that knot then its half's middle (no knot wasted). Measured (peer
 * sphere, callgrind of fixel-sim, 16-line bands): 8,154,518 host
 * instructions without, 8,003,562 with PHONG_BEND 4 and PHONG_BEND_TOL
 * tol / 2 (7,964,351 with tol, 8,118,825 with tol / 4, 8,070,910 with
 * PHONG_BEND 2 and tol / 2; the parabola's ratio then taken with one
 * division for three channels: 7,991,206). Over 252 scenes (240 random:
 * spheres and tori, shininess 1 .. 1000, one or two point or directional
 * lights, 320 x 240 to 800 x 600; 12 from an earlier review) the scenes
 * with pixels more than 1 LSB from the evaluator at every pixel
 * (FX_PHONG_TOL 0) are the same 6 as without (terminator steps, 11 to 128
 * LSB at single pixels); with tol instead of tol / 2 one more had a pixel
 * 2 LSB off. PHONG_BEND 1: no bent runs.
 */
#define PHONG_BEND 4
#define PHONG_BEND_TOL (FX_PHONG_TOL / 2)

/* 1: the line passes within 4 tol of cm; 2: within 4 PHONG_BEND tol (a
 * bent run, to be checked at a quarter: phong_bend_ok); 0: neither. e:
 * the line's miss per channel, stp: its steps (phong_steps over L). */
static FX_ALWAYS_INLINE int phong_mid_ok(const uint32_t cs[3], const uint32_t ce[3], const uint32_t cm[3], int h,
                                         int L, int32_t e[3], uint32_t stp[3])
{
    int ok = 1, bent = 1;
    phong_steps(cs, ce, L, stp);
    FX_UNROLL
    for (int c = 0; c < 3; c++) {
        /* the line at h: within (0, 65280 2^16 + 2^20) (phong_inv) */
        e[c] = (int32_t)(((cs[c] << 16) + stp[c] * (uint32_t)h + 32768u) >> 16) - (int32_t)cm[c];
        ok &= e[c] <= 4 * FX_PHONG_TOL && e[c] >= -4 * FX_PHONG_TOL;
        bent &= e[c] <= 4 * PHONG_BEND * FX_PHONG_TOL && e[c] >= -4 * PHONG_BEND * FX_PHONG_TOL;
    }
    return ok ? 1 : bent ? 2 : 0;
}

/* The parabola through cs (pixel 0), cm (h) and ce (L), stp and e its
 * line's steps and miss at h (phong_mid_ok), at pixel q, clamped to
 * [0, 65280]: the line at q less e q (L - q) / (h (L - h)). */
static PHONG_INLINE void phong_bend_at(const uint32_t cs[3], const uint32_t stp[3], const int32_t e[3], int h,
                                       int L, int q, uint32_t out[3])
{
    /* q (L - q) / (h (L - h)) < 1 in Q16, rounded: one division (a library
     * call on Cortex-M0) for the three channels; |e| <= 4 PHONG_BEND 128 =
     * 2^11, so e r below 2^27 */
    const uint32_t num = (uint32_t)(q * (L - q)), den = (uint32_t)(h * (L - h));
    /* (on Cortex-M0, where the division is a library call of ~130
     * instructions, the knots of a run of L = 2 h pixels, h even, at h / 2
     * and 3 h / 2 without it: 3 / 4 exactly) */
    const int32_t r = FX_ARMV6M && 4 * num == 3 * den ? 49152 : (int32_t)(((num << 17) / den + 1u) >> 1);
    FX_UNROLL
    for (int c = 0; c < 3; c++) {
        int32_t v = (int32_t)(((cs[c] << 16) + stp[c] * (uint32_t)q + 32768u) >> 16);
        v -= fx_asr32(e[c] * r + 32768, 16);
        out[c] = v < 0 ? 0u : v > 65280 ? 65280u : (uint32_t)v;
    }
}

/* A bent run's parabola within tol of the knot colour cq at pixel q. */
static FX_ALWAYS_INLINE int phong_bend_ok(const uint32_t cs[3], const uint32_t stp[3], const uint32_t cq[3],
                                          const int32_t e[3], int h, int L, int q)
{
    uint32_t p[3];
    int ok = 1;
    phong_bend_at(cs, stp, e, h, L, q, p);
    FX_UNROLL
    for (int c = 0; c < 3; c++) {
        int32_t d = (int32_t)p[c] - (int32_t)cq[c];
        ok &= d <= PHONG_BEND_TOL && d >= -PHONG_BEND_TOL;
    }
    return ok;
}

/* Whether the specular terms are wide enough for a line from knot s to
 * knot e: along a run m - h moves nearly on the straight line from d_s to
 * d_e, the term exp(-A |d|^2 / 2) changing on a scale of 1 / (sqrt(A)
 * |d_e - d_s|) runs. Where that is below sqrt(2) runs (|d_e - d_s|^2 >
 * 1 / (2 A)) and the term is not negligible on the run (e^-8 or more:
 * |d|^2 < 16 / A at a knot, or the line's point nearest 0 inside the run,
 * d_s.(d_e - d_s) < 0 < d_e.(d_e - d_s)), three knots can miss its shape:
 * the run is halved. Lights without a specular term or lighting neither
 * knot are left out. A width rule, not a bound: of 300 random scenes (one
 * or two lights, shininess 1 .. 1000, up to 2048 x 1536) 39 had pixels on
 * smooth rows 2 to 4 LSB off the per-pixel evaluator with 1 / A, 7 with
 * 1 / (2 A) (two of them a step of the evaluator one pixel off), 5 with
 * 1 / (4 A); the peer sphere's host instructions 8.37 / 8.50 / 8.94 M. */
static FX_ALWAYS_INLINE int phong_peak_ok(const setup_t *st, int nl, unsigned ks, const phong_col_t *s,
                                          const phong_col_t *e)
{
    const uint32_t w = st->mat->peak_d24;
    for (int li = 0; li < nl; li++) {
        const fx_rgb_t *sp = &st->mat->specular[li];
        int32_t dl[3], a = 0, b = 0;
        uint32_t d2 = 0, s2 = 0, e2 = 0;
        if (!(sp->r | sp->g | sp->b) || !(ks >> (3 + li) & 1u))
            continue;
        FX_UNROLL
        for (int j = 0; j < 3; j++) {
            dl[j] = e->d[li][j] - s->d[li][j]; /* |d| < 12,300 (Q3.12): sums below 2^31 */
            d2 += (uint32_t)(dl[j] * dl[j]);
            a += s->d[li][j] * dl[j];
            b += e->d[li][j] * dl[j];
            s2 += (uint32_t)(s->d[li][j] * s->d[li][j]);
            e2 += (uint32_t)(e->d[li][j] * e->d[li][j]);
        }
        if (d2 > w && ((a < 0 && b > 0) || s2 < 32 * w || e2 < 32 * w))
            return 0;
    }
    return 1;
}

#if FX_THUMB1_ASM && FX_ENABLE_RGB888
/* phong_draw's common case on Cortex-M0 (RGB888, no depth test): 12
 * instructions a pixel against GCC's ~24 (in -Os builds too: without it
 * and fx_qrun888 the -Os peer sphere's Phong frame took 15,379,640
 * instructions instead of 14,099,360, for ~500 bytes of code) */
void fx_prun888(uint8_t *px, const uint32_t v[6], int m);
RUN888_ASM(fx_prun888, 24)
#endif

/* phong_draw's loop: pixels [0, L) from a0..a2 (2^-24 LSB, rounding
 * included) with steps stp. */
static FX_ALWAYS_INLINE void phong_line(const setup_t *st, uint8_t **px, fx_depth_t **zb, uint32_t *z, uint32_t dz,
                                        int L, const fx_format_t fmt, const int zt, uint32_t a0, uint32_t a1,
                                        uint32_t a2, const uint32_t stp[3])
{
    const int bpp = fx_format_bpp(fmt);
    uint8_t *p = *px;
    fx_depth_t *zp = *zb;
    uint32_t zz = *z;
    for (int j = 0; j < L; j++) {
        if (depth_pass_zt(zt, st, zp, zz))
            fx_pixel_put(p, fmt, (uint8_t)(a0 >> 24), (uint8_t)(a1 >> 24), (uint8_t)(a2 >> 24));
        a0 += stp[0];
        a1 += stp[1];
        a2 += stp[2];
        if (zt)
            zz += dz;
        p += bpp;
        zp++;
    }
    *px = p;
    *zb = zp;
    *z = zz;
}

/* Pixels [0, L) of the line from knot colour c0 with steps stp. */
static PHONG_INLINE void phong_draw(const setup_t *st, uint8_t **px, fx_depth_t **zb, uint32_t *z, uint32_t dz,
                                    int L, const fx_format_t fmt, const int zt, const uint32_t c0[3],
                                    const uint32_t stp[3])
{
#if FX_ARMV6M
    /* (unused, but declared first: without it GCC's registers in
     * span_phong_tri cost the Cortex-M0 Phong frame +0.5 %) */
    const int bpp = fx_format_bpp(fmt);
#endif
    uint32_t a0 = (c0[0] << 16) + (1u << 23), a1 = (c0[1] << 16) + (1u << 23), a2 = (c0[2] << 16) + (1u << 23);
#if FX_THUMB1_ASM && FX_ENABLE_RGB888
    if (fmt == FX_FORMAT_RGB888 && FX_ENABLE_DEPTH_SKIP && !zt && !FX_TRACK_IDS) {
        if (L == 1) { /* (2,090 of the peer sphere's 6,025 draws: stored here, without the call) */
            (*px)[0] = (uint8_t)(a0 >> 24);
            (*px)[1] = (uint8_t)(a1 >> 24);
            (*px)[2] = (uint8_t)(a2 >> 24);
        } else {
            const uint32_t v[6] = {a0, a1, a2, stp[0], stp[1], stp[2]};
            fx_prun888(*px, v, L);
        }
        *px += (size_t)L * 3u;
        *zb += L;
        return;
    }
#endif
#if FX_ARMV6M
    (void)bpp;
    phong_line(st, px, zb, z, dz, L, fmt, zt, a0, a1, a2, stp); /* (RGB888 above) */
#else
    /* one loop per format: span_phong_tri takes the format as a value
     * (peer sphere Phong, callgrind of fixel-sim: 8,007,167 -> 7,877,654
     * instructions) */
#define CALL(f) phong_line(st, px, zb, z, dz, L, f, zt, a0, a1, a2, stp)
    BY_FMT(fmt, CALL);
#undef CALL
#endif
}

/* A span of n >= PHONG_RUNS_MIN pixels in colour runs (above). */
static FX_ALWAYS_INLINE void span_phong_tri_runs_loop(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                                      const fx_format_t fmt, int64_t dx, int64_t dy,
                                                      const int nl, const span_persp_t *sp, const int zt)
{
    const int s32 = 31 - st->sh[3] - sp->k; /* span_phong_tri_loop's */
    uint32_t z = plane32(st, Q_Z, dx, dy);
    const uint32_t dz = (uint32_t)st->pv[Q_Z].step;
    uint32_t stp[3];
    static const uint32_t still[3] = {0, 0, 0}; /* the steps of a one-pixel run */
    phong_col_t kbuf[4];
    phong_col_t *cs = &kbuf[0], *ce = &kbuf[1], *cm = &kbuf[2], *cq = &kbuf[3], *ct;
    phong_span_t ps;
    int i = 0, want = FX_PHONG_RUN;
    unsigned ks, ke, km, kq; /* the knots' kinks (phong_knot) */

    {
        const uint32_t y = (uint32_t)(pixel_of(dy, st->y0) - st->qf.qy), yy = y * y;
        ps.x0 = (uint32_t)(pixel_of(dx, st->x0) - st->qf.qx);
        for (int q = 0; q < FX_SHADE_SAMPLE_N * nl; q++) {
            quad_row(st->lq[q], y, yy, &ps.e[q], &ps.f[q]);
            ps.c[q] = (uint32_t)st->lq[q][3];
        }
    }
    FX_UNROLL
    for (int j = 3; j < 6; j++) {
        ps.a[j] = sp->a[j];
        ps.da[j] = sp->da[j];
    }
    ps.p = (int32_t)sp->p;
    ps.dp = (int32_t)sp->dp; /* 64 |dP| < P_min < 2^31 (persp_steps 1) */
    ks = phong_knot(st, &ps, 0, nl, s32, cs);
    for (;;) {
        int L = n - 1 - i, h;
        if (L == 0) {
            phong_draw(st, &px, &zb, &z, dz, 1, fmt, zt, cs->c8, still); /* the span's last pixel */
            break;
        }
        L = L < want ? L : want;
        ke = phong_knot(st, &ps, i + L, nl, s32, ce);
        want = 2 * L < FX_PHONG_RUN ? 2 * L : FX_PHONG_RUN;
        int have_q = 0, bend = 0; /* the knot at h / 2 kept from a failed bend check */
        int32_t dev[3];
        uint32_t lstp[3]; /* the line's steps over the run (phong_mid_ok) */
        for (;;) {
            int mid;
            h = L >> 1;
            if (h == 0)
                break;
            if (have_q) { /* the quarter knot of the run just halved is this one's middle */
                ct = cm, cm = cq, cq = ct;
                km = kq;
                have_q = 0;
            } else {
                km = phong_knot(st, &ps, i + h, nl, s32, cm);
            }
            if (L == 2)
                break;
            mid = ks == km && km == ke ? phong_mid_ok(cs->c8, ce->c8, cm->c8, h, L, dev, lstp) : 0;
            if (mid && phong_peak_ok(st, nl, ks, cs, ce)) {
                if (mid == 1)
                    break;
                if (PHONG_BEND > 1 && L >= 4) {
                    kq = phong_knot(st, &ps, i + (h >> 1), nl, s32, cq);
                    have_q = 1;
                    if (kq == ks && phong_bend_ok(cs->c8, lstp, cq->c8, dev, h, L, h >> 1)) {
                        bend = 1;
                        break;
                    }
                }
            }
            ct = ce, ce = cm, cm = ct; /* the middle is the new end */
            ke = km;
            L = want = h;
        }
        if (h == 0) {
            phong_draw(st, &px, &zb, &z, dz, 1, fmt, zt, cs->c8, still);
        } else if (bend) {
            /* four chords: the knots at 0, h / 2, h and L, the parabola at
             * h + (L - h) / 2 */
            const uint32_t *nd[5];
            uint32_t p3[3];
            const int q[5] = {0, h >> 1, h, h + ((L - h) >> 1), L};
            phong_bend_at(cs->c8, lstp, dev, h, L, q[3], p3);
            nd[0] = cs->c8, nd[1] = cq->c8, nd[2] = cm->c8, nd[3] = p3, nd[4] = ce->c8;
            for (int t = 0; t < 4; t++) {
                phong_steps(nd[t], nd[t + 1], q[t + 1] - q[t], stp);
                phong_draw(st, &px, &zb, &z, dz, q[t + 1] - q[t], fmt, zt, nd[t], stp);
            }
        } else {
            phong_steps(cs->c8, cm->c8, h, stp);
            phong_draw(st, &px, &zb, &z, dz, h, fmt, zt, cs->c8, stp);
            phong_steps(cm->c8, ce->c8, L - h, stp);
            phong_draw(st, &px, &zb, &z, dz, L - h, fmt, zt, cm->c8, stp);
        }
        i += L;
        ct = cs, cs = ce, ce = ct;
        ks = ke;
    }
}
#endif

/* The 32-bit loop where P fits (see gouraud_span32: one Newton step per
 * pixel, P after scaling below 2^31 on the whole span), else 64-bit;
 * with colour runs (above: FX_PHONG_TOL > 0) the 32-bit spans in runs. */
static FX_NOINLINE void span_phong_tri(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                       const fx_format_t fmt, int64_t dx, int64_t dy, const int nl)
{
    span_persp_t sp;
    int64_t pend = span_persp_init(st, &sp, 3, 6, n, dx, dy);
    const int w32 = persp_steps(&sp) == 1 && pend < ((int64_t)1 << 31) && sp.p < ((int64_t)1 << 31);
#if FX_PHONG_TOL
    if (w32 && n >= PHONG_RUNS_MIN) {
        if (SIZE_FIRST)
            span_phong_tri_runs_loop(st, px, zb, n, fmt, dx, dy, nl, &sp, st->ztest);
        else if (st->ztest)
            span_phong_tri_runs_loop(st, px, zb, n, fmt, dx, dy, nl, &sp, 1);
        else
            span_phong_tri_runs_loop(st, px, zb, n, fmt, dx, dy, nl, &sp, 0);
        return;
    }
#endif
    if (SIZE_FIRST)
        span_phong_tri_loop(st, px, zb, n, fmt, dx, dy, nl, &sp, w32, st->ztest);
    else if (w32 && st->ztest)
        span_phong_tri_loop(st, px, zb, n, fmt, dx, dy, nl, &sp, 1, 1);
    else if (w32)
        span_phong_tri_loop(st, px, zb, n, fmt, dx, dy, nl, &sp, 1, 0);
    else
        span_phong_tri_loop(st, px, zb, n, fmt, dx, dy, nl, &sp, 0, st->ztest); /* rare: not unswitched */
}

/*
 * Phong with the span evaluator, samples along the span: the span is cut
 * into runs of a power of two pixels between sample points, at most
 * FX_SHADE_SPAN_RUN, halved until the two samples are close enough
 * (fx_shade_samples_close); a run starts at the previous run's end when
 * that is the pixel before, so neighbouring runs share their sample.
 * Between samples the values step linearly (exact steps: the run length
 * divides 2^SF). Samples are taken only for pixels that pass the depth test.
 */
static FX_NOINLINE void span_phong_runs(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                             const fx_format_t fmt, int64_t dx, int64_t dy)
{
    const int bpp = fx_format_bpp(fmt);
    const fx_shade_frame_t *fr = &st->plan->shade;
    const int ns = FX_SHADE_SAMPLE_N * fr->nlights;
    uint32_t z = plane32(st, Q_Z, dx, dy);
    const uint32_t dz = (uint32_t)st->pv[Q_Z].step;
    span_persp_t sp;
    int32_t *a = sp.a;
    int64_t p, r;
    int steps, seg_end = -1;
    int32_t s0[SAMPLE_MAX], s1[SAMPLE_MAX];
    int64_t cur[SAMPLE_MAX], step[SAMPLE_MAX];
    unsigned shn;

    (void)span_persp_init(st, &sp, 0, 6, n, dx, dy);
    p = sp.p;
    steps = persp_steps(&sp);
    shn = normal_shift(st, sp.k);
    r = recip60(p);

    for (int i = 0;; i++) {
        if (depth_pass(st, zb, z)) {
            int32_t m[3];
            fx_rgb_t c;
            if (i > seg_end) {
                /* a new run [i0, i0 + len] holding pixel i */
                int i0 = i, len, lg = 0;
                if (seg_end >= 0 && seg_end == i - 1) {
                    i0 = seg_end; /* its sample is s1 */
                    for (int q = 0; q < ns; q++)
                        s0[q] = s1[q];
                } else {
                    fx_shade_sample(fr, span_pos_at(st, &sp, a, p, r, 0), s0);
                }
                /* i0 is i or i - 1, so every length >= 1 holds pixel i */
                len = FX_SHADE_SPAN_RUN;
                while (len > 0 && i0 + len > n - 1)
                    len >>= 1;
                while (len > 0) {
                    fx_shade_sample(fr, span_pos_at(st, &sp, a, p, r, i0 + len - i), s1);
                    if (len == 1 || fx_shade_samples_close(fr, st->mat, s0, s1, FX_SHADE_CLOSE_RUN))
                        break;
                    len >>= 1;
                }
                seg_end = i0 + len;
                while ((1 << lg) < len)
                    lg++;
                for (int q = 0; q < ns; q++) {
                    /* (s1 - s0) 2^SF / 2^lg: exact */
                    step[q] = len ? fx_asr64((int64_t)(s1[q] - s0[q]) * ((int64_t)1 << SF), (unsigned)lg) : 0;
                    cur[q] = (int64_t)s0[q] * ((int64_t)1 << SF) + step[q] * (i - i0);
                }
            }
            span_normal(st, a, r, shn, m);
            c = fx_shade_span_pixel(st->mat, fr->nlights, m, cur);
            fx_pixel_put(px, fmt, fx_channel8(c.r), fx_channel8(c.g), fx_channel8(c.b));
        }
        if (i + 1 == n)
            break;
        z += dz;
        p += sp.dp;
        for (int j = 0; j < 6; j++)
            a[j] += sp.da[j];
        if (i < seg_end)
            for (int q = 0; q < ns; q++)
                cur[q] += step[q];
        r = persp_next(r, p, steps);
        px += bpp;
        zb++;
    }
}

/* The span evaluator's per-triangle condition: Newton steps from 1 that
 * renormalise every interpolated normal of the triangle to within 2^-12.
 * Any normal inside is a convex combination of the vertex normals n_i, so
 * |n|^2 lies within [min n_i.n_j, max |n_i|^2] (i, j over all pairs,
 * equal included). From x = |n|^2 with |x - 1| = e, one step leaves
 * ~3/8 e^2: e <= 0.035 -> 4.6e-4; two steps e <= 0.1 -> 2e-5. */
static int phong_fast_steps(const fx_vert_t *const v[3])
{
    int64_t lo = INT64_MAX, hi = INT64_MIN;
    const int64_t one = (int64_t)1 << 32;
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        for (int j = i; j < 3; j++) {
            int64_t d = 0;
            FX_UNROLL
            for (int c = 0; c < 3; c++)
                d += fx_smul64(v[i]->attr[3 + c], v[j]->attr[3 + c]); /* Q32, < 2^63 / 3 */
            lo = d < lo ? d : lo;
            hi = d > hi ? d : hi;
        }
    if (lo >= one - one * 35 / 1000 && hi <= one + one * 35 / 1000)
        return 1;
    if (lo >= one - one / 10 && hi <= one + one / 10)
        return 2;
    return 0;
}

/* Colour fit bounds: 255 c in Q16; the quadratic must stay within 1/4 LSB
 * of the evaluator at the four check nodes, and every node below 1 - 1/4
 * LSB (no clamp inside). */
#define COL_TOL (65536 / 4)
#define COL_MAX (255 * 65536 - COL_TOL)
#define COL_SM_MIN (1 << 11) /* s.m >= 1/16 at every node, for every light */
#define COL_BEND (8 * 65536)  /* 8 LSB: see col_gentle */

/* |a - b|^2 of two Q1.15 vectors in Q2.30 (|d_i| <= 2^16 + 4: each square
 * below 2^32.1, so the sum is taken in 64 bits). On Cortex-M0 (3,423 calls
 * on the peer sphere's Phong frame) the whole sum in 32 bits where every
 * |d| < 2^15, not fx_smul64 calls; the same values. */
static uint64_t dist2q(const int32_t *a, const int32_t *b)
{
    uint64_t s = 0;
#if FX_ARMV6M
    {
        /* (all below 2^15, the near directions the fits compare: the three
         * squares' sum below 3 2^30 in 32 bits) */
        const int32_t d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
        if ((fx_mag32(d0) | fx_mag32(d1) | fx_mag32(d2)) < 32768u)
            return (uint32_t)(d0 * d0) + (uint32_t)(d1 * d1) + (uint32_t)(d2 * d2);
    }
#endif
    FX_UNROLL
    for (int i = 0; i < 3; i++) {
        int32_t d = a[i] - b[i]; /* |a_i|, |b_i| <= 2^15 + 2: no overflow */
        s += (uint64_t)fx_smul64(d, d);
    }
    return s;
}

/* The samples' quadratics through the fit nodes within the samples'
 * triangle bound (fx_shade_samples_close) of the sample at node k. */
static int samples_fit(const setup_t *st, const int32_t smp[][SAMPLE_TRI], int k)
{
    const fx_shade_frame_t *fr = &st->plan->shade;
    int32_t qc[SAMPLE_TRI], w[FX_QUAD_FIT];
    fx_quad_w36(k, w);
    for (int q = 0; q < FX_SHADE_SAMPLE_N * fr->nlights; q++) {
        /* |s| <= 2^15 + 2: fx_quad_at36_32's sum in 32 bits, below 2^21 */
        int32_t t = 0;
        FX_UNROLL
        for (int i = 0; i < FX_QUAD_FIT; i++)
            t += w[i] * smp[i][q];
        qc[q] = fx_quad_div36(t);
    }
    return fx_shade_samples_close(fr, st->mat, qc, smp[k], FX_SHADE_CLOSE_TRI);
}

/*
 * No highlight inside the triangle that its nodes could miss. A highlight
 * is narrow when its lobe, ~1/sqrt(A) radians wide, is narrower than the
 * angle m - h turns across the triangle (the spreads of the normal and of
 * the half vector): then every interior point must be provably outside it.
 * The unit normal anywhere inside lies within the corners' spread of every
 * corner (the spherical triangle's diameter is its longest side), the half
 * vector within the nodes' spread of every node; so |m - h| >= |m_k - h_k|
 * - spread_m - spread_h at each corner k, and where that is at least d_A,
 * with (1 - d_A^2 / 2)^A <= 2^-9 (d_A^2 = 2 (1 - 2^(-9/A)) < 12.5 / A), the
 * specular term stays below 1/512 of its full value (0.5 LSB) everywhere.
 * Distances are compared squared; one root per spread.
 */
static int col_no_highlight(const setup_t *st, const int32_t nrm[][3], const int32_t smp[][SAMPLE_TRI],
                            unsigned unlit)
{
    const fx_shade_frame_t *fr = &st->plan->shade;
    uint64_t m2 = 0;
    uint32_t spread_m;

    FX_UNROLL
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++) {
            uint64_t d = dist2q(nrm[i], nrm[j]);
            m2 = d > m2 ? d : m2;
        }
    spread_m = fx_isqrt64(m2);
    for (int li = 0; li < fr->nlights; li++) {
        const fx_rgb_t *ks = &st->mat->specular[li];
        const int o = FX_SHADE_SAMPLE_N * li + 3; /* the half vector */
        uint64_t h2 = 0, k2 = UINT64_MAX, sp;
        uint32_t spread_h, need;
        if (!(ks->r | ks->g | ks->b) || (unlit >> li & 1u))
            continue;
        for (int i = 0; i < FX_QUAD_NODES; i++)
            for (int j = i + 1; j < FX_QUAD_NODES; j++) {
                uint64_t d = dist2q(smp[i] + o, smp[j] + o);
                h2 = d > h2 ? d : h2;
            }
        spread_h = fx_isqrt64(h2);
        /* a wide lobe: sqrt(A) (spread_m + spread_h) / 2^15 <= FX_PHONG_COL_LOBE / 4
         * (A as 2^16 A, spreads Q1.15, each <= 2^16 + 4: sp^2 2^16 A < 2^60) */
        sp = (uint64_t)spread_m + spread_h;
        if (sp * sp * (uint32_t)st->mat->shininess <=
            (uint64_t)FX_PHONG_COL_LOBE * FX_PHONG_COL_LOBE * ((uint64_t)1 << 42))
            continue;
        FX_UNROLL
        for (int k = 0; k < 3; k++) {
            uint64_t d = dist2q(nrm[k], smp[k] + o);
            k2 = d < k2 ? d : k2;
        }
        /* d_A in Q1.15: sqrt(12.5 / A) 2^15 = sqrt(12.5 2^46 / (2^16 A)) */
        need = fx_isqrt64((uint64_t)(((uint64_t)25 << 45) / (uint32_t)st->mat->shininess));
        if ((int64_t)fx_isqrt64(k2) - spread_m - spread_h < (int64_t)need)
            return 0;
    }
    return 1;
}

/* The frame's vertex and edge samples (with the set-up cache,
 * FX_SETUP_CACHE): a vertex node's sample, unit normal and colour are the
 * vertex's own, whichever triangle around it asks (fx_quad_persp returns
 * the vertex's attributes there), so the triangles around a vertex share
 * them; an edge's middle node is sampled from the edge's two ends in a
 * fixed order (vert_after: by screen position), so the two triangles of an
 * edge share it too. VS_N vertex entries direct-mapped by the vertex's address, then
 * VE_N edge entries by both ends' (the peer sphere's Phong frame,
 * callgrind of fixel-sim with 16-line bands before vs_copy: 16 entries
 * 8,154,147 host instructions, 8 8,181,275, 32 8,132,242, none 8,260,290),
 * cleared each frame. */
#define VS_N 16
#ifndef VE_N
#define VE_N 16 /* a power of two, or 0 (no edge entries) */
#endif
_Static_assert((VE_N & (VE_N - 1)) == 0, "VE_N: a power of two, or 0");
struct vsample {
    const fx_vert_t *v, *v2; /* the vertex (v2 NULL), or an edge's ends in their order (vert_after) */
    int32_t smp[SAMPLE_TRI], nrm[3], col[3];
};

static FX_ALWAYS_INLINE struct vsample *vs_entry(struct vsample *vs, const fx_vert_t *v)
{
    const uintptr_t a = (uintptr_t)v;
    return &vs[((a >> 4) ^ (a >> 8)) & (VS_N - 1)];
}

/* A node's sample (its ns values), normal and colour: on Cortex-M0 word
 * by word (memcpy is a byte loop in newlib's nano library), elsewhere
 * memcpy (the C library's is fewer instructions than the loop). */
static void vs_copy(int32_t *smp, int32_t *nrm, int32_t *col, const int32_t *smp_s, const int32_t *nrm_s,
                    const int32_t *col_s, int ns)
{
#if FX_ARMV6M
    for (int q = 0; q < ns; q++)
        smp[q] = smp_s[q];
    FX_UNROLL
    for (int j = 0; j < 3; j++) {
        nrm[j] = nrm_s[j];
        col[j] = col_s[j];
    }
#else
    (void)ns;
    memcpy(smp, smp_s, SAMPLE_TRI * sizeof *smp); /* (a constant size: inline moves) */
    memcpy(nrm, nrm_s, 3 * sizeof *nrm);
    memcpy(col, col_s, 3 * sizeof *col);
#endif
}

/* Whether vertex a comes after b in an edge's canonical order: by screen
 * row, then column (a drawn triangle's corners differ there), then address.
 * By position rather than address, so that a scene's bits do not depend on
 * where its vertices are in memory (host and firmware, or callers of
 * fx_raster_vertices). */
static int vert_after(const fx_vert_t *a, const fx_vert_t *b)
{
    if (a->sy != b->sy)
        return a->sy > b->sy;
    if (a->sx != b->sx)
        return a->sx > b->sx;
    return (uintptr_t)a > (uintptr_t)b;
}

/* an edge's entry (after the VS_N vertex entries), a before b (vert_after) */
static FX_ALWAYS_INLINE struct vsample *ve_entry(struct vsample *vs, const fx_vert_t *a, const fx_vert_t *b)
{
    const uintptr_t h = (((uintptr_t)a + (uintptr_t)b) >> 4) ^ (((uintptr_t)a + (uintptr_t)b) >> 8);
    return &vs[VS_N + (h & (VE_N - 1))];
}

/*
 * Set-up of the span evaluator for a whole triangle (at most
 * FX_SPAN_TRI_LIGHTS lights). Samples (fx_shade_sample) at the six fit
 * nodes and the centroid, world points from persp_point, and there the
 * colour of the evaluator with the normal renormalised. Then, the first
 * that holds:
 *   - tri_col: the colour itself is a quadratic of the pixel position
 *     within COL_TOL of the evaluator at the seven check nodes (the cubic
 *     error terms that vanish at the fit nodes show there), gently bent
 *     (col_gentle), no node near a terminator (s.m >= COL_SM_MIN for each
 *     light) and no highlight the nodes could miss (col_no_highlight);
 *   - tri_lit: each sample value is a quadratic, within
 *     fx_shade_samples_close's triangle bound at the seven check nodes (the
 *     error of interpolating those smooth vectors is of third order);
 *   - neither: runs along each span (span_phong_runs).
 * Slivers (a barycentric changing by more than 1 per pixel) take runs.
 */
static void phong_tri_setup(setup_t *st, const fx_vert_t *const v[3], const inv_area_t *ia, struct vsample *vs)
{
    const fx_shade_frame_t *fr = &st->plan->shade;
    const int nl = fr->nlights, ns = FX_SHADE_SAMPLE_N * nl;
    int32_t smp[FX_QUAD_NODES][SAMPLE_TRI], nrm[FX_QUAD_NODES][3];
    int32_t col[FX_QUAD_NODES][3]; /* 255 c in Q16, below 2^29 */
    int64_t f[FX_QUAD_FIT];
    int ok = 1;
    int32_t sm_min[FX_SPAN_TRI_LIGHTS], sm_max[FX_SPAN_TRI_LIGHTS];
    unsigned unlit = 0; /* lights that light no node (s.m <= -COL_SM_MIN at each) */
    int c32 = 0;        /* col_fits' 32-bit arithmetic (col_small) */

    st->tri_lit = st->tri_col = 0;
    if (nl < 1 || nl > FX_SPAN_TRI_LIGHTS || !quad_frame_setup(st, v, ia) || !quad32_fits(st, v))
        return;
    for (int li = 0; li < nl; li++) {
        sm_min[li] = INT32_MAX;
        sm_max[li] = INT32_MIN;
    }
    for (int k = 0; k < FX_QUAD_NODES; k++) {
        int32_t pn[6];
        int32_t s32[SAMPLE_TRI];
        uint32_t acc[3];
        /* a vertex node (fx_quad_node: the first three) of a projected
         * vertex, or an edge's middle (3..5) of two: the edge's ends in
         * their fixed order (vert_after), so both triangles of an edge
         * sample the same point the same way */
        static const uint8_t ends[3][2] = {{0, 1}, {1, 2}, {0, 2}};
        static const uint8_t mid[3] = {3, 3, 0};
        const fx_vert_t *ea = NULL, *eb = NULL;
        struct vsample *e = NULL;
        if (k < 3) {
            e = vs && v[k]->q != 0 ? vs_entry(vs, v[k]) : NULL;
        } else if (k < 6) {
            ea = v[ends[k - 3][0]];
            eb = v[ends[k - 3][1]];
            if (vert_after(ea, eb)) {
                const fx_vert_t *t = ea;
                ea = eb;
                eb = t;
            }
            e = VE_N && vs ? ve_entry(vs, ea, eb) : NULL; /* (the middle depends on its two ends alone) */
        }
        if (e && e->v == (k < 3 ? v[k] : ea) && e->v2 == eb) {
            vs_copy(smp[k], nrm[k], col[k], e->smp, e->nrm, e->col, ns);
        } else {
            if (ea) {
                const fx_vert_t *ev[3] = {ea, eb, eb};
                fx_quad_persp(ev, mid, 6, pn);
            } else {
                fx_quad_persp(v, fx_quad_node[k], 6, pn);
            }
            fx_shade_sample(fr, fx_vec3(pn[0], pn[1], pn[2]), smp[k]);
            if (ok || e) { /* (once the colour fit has failed, its values are not needed) */
                (void)fx_shade_unit15(pn + 3, nrm[k]);
                /* the sample in the evaluator's 32-bit form (|s| <= 2^15 + 2:
                 * below 2^31 in Q1.30; the same Q1.15 values as from 64 bits) */
                for (int q = 0; q < ns; q++)
                    s32[q] = smp[k][q] * (1 << FX_SHADE_SAMPLE_FRAC32);
                fx_shade_span_sum2(st->mat, nl, nrm[k], NULL, s32, acc, NULL);
                FX_UNROLL
                for (int c = 0; c < 3; c++)
                    col[k][c] = (int32_t)(acc[c] * 255u); /* < 2^29 */
            }
            if (e) {
                e->v = k < 3 ? v[k] : ea;
                e->v2 = eb;
                vs_copy(e->smp, e->nrm, e->col, smp[k], nrm[k], col[k], ns);
            }
        }
        if (ok) {
            for (int li = 0; li < nl; li++) {
                /* s.m at the node (Q1.15), for the colour fit's terminator test */
                const int32_t *sl = smp[k] + FX_SHADE_SAMPLE_N * li;
                int32_t sm = fx_asr32(nrm[k][0] * sl[0] + nrm[k][1] * sl[1] + nrm[k][2] * sl[2], 15);
                if (sl[6]) /* the lit test: nodes the light reaches */
                    sm_min[li] = sm < sm_min[li] ? sm : sm_min[li];
                sm_max[li] = sm > sm_max[li] ? sm : sm_max[li]; /* the unlit test: every node */
                /* the terminator test below fails from here on (sm_max only
                 * grows, sm_min only shrinks) */
                if (sm_max[li] > -COL_SM_MIN && sm_min[li] < COL_SM_MIN)
                    ok = 0;
            }
            if (k == FX_QUAD_CENTRE && ok) /* (the fit nodes' colours are set while ok) */
                c32 = FX_ARMV6M && !SIZE_FIRST && col_small(col); /* (-Os: 380 bytes less) */
            if (k >= FX_QUAD_CENTRE && ok)
                ok = col_fits(col, k, COL_TOL, c32);
        }
        if (k == FX_QUAD_CENTRE && !ok && !samples_fit(st, smp, k))
            return; /* neither fit holds at the centre: runs, without the other six nodes */
    }
    /* the colour as quadratics: the checks hold, no node near a terminator
     * (where s.m crosses 0 the colour has a kink and the specular term a
     * step: each light lights every node by s.m >= COL_SM_MIN or none, by
     * s.m <= -COL_SM_MIN, the evaluator then leaving it out everywhere, its
     * highlight included; s.m is nearly linear over a triangle, whose
     * corners are nodes), no channel bent more than COL_BEND, none near
     * saturation, and no highlight the nodes might miss (col_no_highlight) */
    for (int li = 0; li < nl && ok; li++) {
        if (sm_max[li] <= -COL_SM_MIN)
            unlit |= 1u << li;
        else if (sm_min[li] < COL_SM_MIN)
            ok = 0;
    }
    ok = ok && col_gentle(col, COL_BEND) && col_no_highlight(st, nrm, smp, unlit);
    for (int k = 0; k < FX_QUAD_NODES && ok; k++)
        FX_UNROLL
        for (int c = 0; c < 3; c++)
            ok = ok && col[k][c] <= COL_MAX;
    if (ok && col_quads(st, col))
        return;
    /* the samples as quadratics: within the samples' triangle bound at
     * every check node */
    for (int k = FX_QUAD_CENTRE; k < FX_QUAD_NODES; k++)
        if (!samples_fit(st, smp, k))
            return;
    for (int q = 0; q < ns; q++) {
        int64_t c64[6];
        for (int i = 0; i < FX_QUAD_FIT; i++)
            f[i] = smp[i][q];
        fx_quad_coeffs(f, &st->qf, SF, c64);
        if (!quad32(c64, SAMPLE_SH32, st->lq[q]))
            return; /* runs */
    }
    st->tri_lit = 1;
}
#endif

#if FX_ENABLE_SHADOWS
/*
 * Spans of triangles that receive shadows: the world position is
 * interpolated (perspective-correct) and tested against each shadow map
 * per pixel, whatever the shading mode:
 *   flat     colour = clamp(rest + sum_j lit_j parts_j), rest and parts of
 *            the triangle's centroid (fx_shade_point_parts)
 *   gouraud  the same with rest and parts interpolated from the vertices
 *   phong    fx_shade_point_lit with each shadow light scaled by lit_j
 * lit_j in [0, 2^16] from fx_shadow_lit. Uses the 64-bit reciprocal of the
 * general path (a division per span, Newton steps per pixel).
 */
/* Flat receivers of the ground plane: the lit and the ambient-only colour
 * of the triangle, chosen per pixel by the casters' mask (the values of
 * the general span below for lit = 1 and 0). */
static void span_plane_flat(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n, fx_format_t fmt,
                            int64_t dx, int64_t dy)
{
    const fx_raster_shadow_t *sh = st->shadow;
    const int bpp = fx_format_bpp(fmt);
    uint32_t z = plane32(st, Q_Z, dx, dy);
    const uint32_t dz = (uint32_t)st->pv[Q_Z].step;
    uint8_t col[2][3]; /* [1]: in shadow */

    FX_UNROLL
    for (int c = 0; c < 3; c++) {
        int64_t rest = (int64_t)sh->rest[c] * 255, lit = rest + (int64_t)sh->parts[0][c] * 255;
        col[0][c] = channel(lit > 255 * 65536 ? 255 * 65536 : (int32_t)lit);
        col[1][c] = channel(rest > 255 * 65536 ? 255 * 65536 : (int32_t)rest);
    }
    for (;;) {
        if (depth_pass(st, zb, z)) {
            const int m = fx_pshadow_masked(sh->plane, (size_t)(zb - sh->pbase));
            fx_pixel_put(px, fmt, col[m][0], col[m][1], col[m][2]);
#if FX_TRACK_IDS
            st->ids[zb - st->zbase] |= FX_ID_SHADOW_TESTED | (m ? FX_ID_SHADOWED : 0u);
#endif
        }
        if (--n == 0)
            break;
        z += dz;
        px += bpp;
        zb++;
    }
}

static void span_shadowed(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n, fx_format_t fmt,
                          int64_t dx, int64_t dy, int mode)
{
    const fx_raster_shadow_t *sh = st->shadow;
    const int bpp = fx_format_bpp(fmt), na = st->nq - Q_A, ns = st->plan->nshadow;
    uint32_t z = plane32(st, Q_Z, dx, dy);
    const uint32_t dz = (uint32_t)st->pv[Q_Z].step;
    span_persp_t sp;
    int32_t *a = sp.a;
    const int32_t *da = sp.da;
    int64_t p, dp, r;
    int k;

    (void)span_persp_init(st, &sp, 0, na, n, dx, dy);
    p = sp.p;
    dp = sp.dp;
    k = sp.k;
    r = ((int64_t)1 << 60) / p;
    /* Two Newton steps per pixel converge only while P changes by less
     * than 1/8 per pixel (as in span()); steeper spans divide per pixel.
     * (Without this, a steep span diverged: r * p overflowed int64.) */
    int64_t adp = dp < 0 ? -dp : dp;
    const int divide = adp * 8 >= sp.pmin;

    for (;;) {
        if (depth_pass(st, zb, z)) {
            /* positions: flat attr 0..2, gouraud 3..5, phong 0..2 */
            const int jp = mode == FX_SHADE_GOURAUD ? 3 : 0;
            fx_vec3_t pos = fx_vec3(0, 0, 0), nrm = st->face_n;
            uint32_t lit[FX_MAX_SHADOW_LIGHTS];
            if (!st->plan->shadow_plane || mode == FX_SHADE_PHONG) /* the ground plane's test needs none */
                pos = fx_vec3(attr_at(st, a, jp, r, k), attr_at(st, a, jp + 1, r, k),
                              attr_at(st, a, jp + 2, r, k));
            if (mode == FX_SHADE_PHONG)
                nrm = fx_vec3(attr_at(st, a, 3, r, k), attr_at(st, a, 4, r, k), attr_at(st, a, 5, r, k));
            if (!st->plan->shadow_plane) {
                for (int j = 0; j < ns; j++)
                    lit[j] = (uint32_t)fx_shadow_lit(&sh->maps[j], pos, nrm, sh->pcf);
            } else {
                /* ground plane: a receiver under the casters' mask */
                lit[0] = sh->plane && fx_pshadow_masked(sh->plane, (size_t)(zb - sh->pbase)) ? 0u
                                                                                           : 1u << 16;
            }
#if FX_TRACK_IDS
            if (!st->plan->shadow_plane || sh->plane) {
                uint32_t flags = FX_ID_SHADOW_TESTED;
                for (int j = 0; j < ns; j++)
                    flags |= lit[j] < (1u << 15) ? FX_ID_SHADOWED : 0u;
                st->ids[zb - st->zbase] |= flags;
            }
#endif
            if (mode == FX_SHADE_PHONG) {
                uint32_t lights[FX_MAX_LIGHTS];
                fx_rgb_t c;
                for (int li = 0; li < FX_MAX_LIGHTS; li++)
                    lights[li] = 1u << 16;
                for (int j = 0; j < ns; j++)
                    lights[st->plan->shadow_light[j]] = lit[j];
                c = fx_shade_point_in(&st->plan->shade, st->mat, pos, nrm, lights, st->lights);
                fx_pixel_put(px, fmt, fx_channel8(c.r), fx_channel8(c.g), fx_channel8(c.b));
            } else {
                uint8_t ch[3];
                FX_UNROLL
                for (int c = 0; c < 3; c++) {
                    /* 255 c in Q16: rest + sum lit_j part_j; < 2^21 * 255 * 9 */
                    int64_t v = mode == FX_SHADE_FLAT ? (int64_t)sh->rest[c] * 255
                                                      : attr_at(st, a, c, r, k);
                    for (int j = 0; j < ns; j++) {
                        int64_t part = mode == FX_SHADE_FLAT ? (int64_t)sh->parts[j][c] * 255
                                                             : attr_at(st, a, 6 + 3 * j + c, r, k);
                        v += (part * lit[j] + (1 << 15)) >> 16;
                    }
                    ch[c] = channel(v > 255 * 65536 ? 255 * 65536 : (int32_t)v);
                }
                fx_pixel_put(px, fmt, ch[0], ch[1], ch[2]);
            }
        }
        if (--n == 0)
            break;
        z += dz;
        p += dp;
        for (int j = 0; j < na; j++)
            a[j] += da[j];
        r = divide ? ((int64_t)1 << 60) / p : newton(newton(r, p), p);
        px += bpp;
        zb++;
    }
}
#endif

/* The flat span, one copy per depth-test flag. */
static FX_ALWAYS_INLINE void flat_loop(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                       const fx_format_t fmt, uint32_t z, uint32_t dz, const int zt)
{
    const int bpp = fx_format_bpp(fmt);
    const uint8_t r = st->rgb[0], g = st->rgb[1], b = st->rgb[2]; /* px stores may alias */
    for (;;) {
        if (depth_pass_zt(zt, st, zb, z))
            fx_pixel_put(px, fmt, r, g, b);
        if (--n == 0)
            break;
        if (zt)
            z += dz;
        px += bpp;
        if (zt || FX_TRACK_IDS) /* zb is not a depth pointer otherwise (band_row) */
            zb++;
    }
}

/* Gouraud and Phong: perspective-correct attributes from the 64-bit planes
 * (span()'s general loop; gouraud_rows' where the 32-bit one cannot draw). */
static FX_ALWAYS_INLINE void span_persp64(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                          const fx_format_t fmt, uint32_t z, uint32_t dz, int64_t dx,
                                          int64_t dy, const int mode)
{
    const int bpp = fx_format_bpp(fmt);
    const int na = mode == FX_SHADE_GOURAUD ? 3 : 6;
    span_persp_t sp;
    int32_t *a = sp.a;
    const int32_t *da = sp.da;
    (void)span_persp_init(st, &sp, 0, na, n, dx, dy);
    int64_t p = sp.p, dp = sp.dp, r;
    int k = sp.k, steps = persp_steps(&sp);
    r = ((int64_t)1 << 60) / p;

    for (;;) {
        if (depth_pass(st, zb, z)) {
            if (mode == FX_SHADE_GOURAUD) {
                /* channel = round(v / 2^16) of v = 255 c in Q16; a constant
                 * colour has A = 0 and comes out exact. */
                fx_pixel_put(px, fmt, channel(attr_at(st, a, 0, r, k)), channel(attr_at(st, a, 1, r, k)),
                             channel(attr_at(st, a, 2, r, k)));
            } else {
                /* positions relative to vertex 0, normals absolute (base 0) */
                fx_vec3_t pos = fx_vec3(attr_at(st, a, 0, r, k), attr_at(st, a, 1, r, k),
                                        attr_at(st, a, 2, r, k));
                fx_vec3_t nrm = fx_vec3(attr_at(st, a, 3, r, k), attr_at(st, a, 4, r, k),
                                        attr_at(st, a, 5, r, k));
                fx_rgb_t c = fx_shade_point_in(&st->plan->shade, st->mat, pos, nrm, NULL, st->lights);
                fx_pixel_put(px, fmt, fx_channel8(c.r), fx_channel8(c.g), fx_channel8(c.b));
            }
        }
        if (--n == 0)
            break;
        z += dz;
        p += dp;
        for (int j = 0; j < na; j++)
            a[j] += da[j];
#if FX_PERSPECTIVE
        if (steps == 0) {
            r = ((int64_t)1 << 60) / p;
        } else {
            r = newton(r, p);
            if (steps > 1)
                r = newton(r, p);
        }
#else
        (void)steps;
#endif
        px += bpp;
        zb++;
    }
}

/* A span of n pixels from (dx, dy) (Gouraud's without shadows: gouraud_rows). */
static FX_ALWAYS_INLINE void span(const setup_t *st, uint8_t *px, fx_depth_t *zb, int n,
                                  const fx_format_t fmt, int64_t dx, int64_t dy, const int mode)
{
#define SPAN_Z() plane32(st, Q_Z, dx, dy)
    const uint32_t dz = (uint32_t)st->pv[Q_Z].step;

    if (mode == FX_SHADE_FLAT) {
        /* with the depth test: without it flat_rows or band_row draw it */
        flat_loop(st, px, zb, n, fmt, SPAN_Z(), dz, 1);
        return;
    }
    uint32_t z = SPAN_Z();
#undef SPAN_Z

#if FX_QUAD_PATHS
    if ((mode == FX_SHADE_PHONG || FX_GOURAUD_QUAD) && st->tri_col) {
        span_quad_col(st, px, zb, n, fmt, dx, dy);
        return;
    }
#endif
#if FX_ENABLE_PHONG && FX_SHADE_SPAN
    if (mode == FX_SHADE_PHONG && st->fast) {
        /* the triangle paths for one light or two, the count a constant */
        if (st->tri_lit && st->plan->shade.nlights == 1)
            span_phong_tri(st, px, zb, n, fmt, dx, dy, 1);
        else if (st->tri_lit)
            span_phong_tri(st, px, zb, n, fmt, dx, dy, 2);
        else
            span_phong_runs(st, px, zb, n, fmt, dx, dy);
        return;
    }
#endif
    span_persp64(st, px, zb, n, fmt, z, dz, dx, dy, mode);
}

/* Attribute group j0 .. j0+count-1: A = v * P * 2^-sh with sh the bit
 * length of the largest |v|; positions (phong) relative to vertex 0. */
static void setup_group(setup_t *st, const fx_vert_t *const v[3], const int64_t P[3],
                        const inv_area_t *area2, int j0, int count, int relative)
{
    int64_t val[3][3];
    uint64_t m = 1;
    int sh;

#if FX_ARMV6M && !SIZE_FIRST
    {
        /* the same values where every difference fits 32 bits (the usual
         * case): 32-bit differences and products (64-bit arithmetic is a
         * run of instructions and library calls on Cortex-M0; not in -Os
         * builds, where its 324 bytes of code weigh more) */
        int32_t d[3][3];
        uint32_t m32 = 1;
        int wide = 0;
        for (int i = 0; i < count; i++) {
            int j = j0 + i;
            st->base[j] = relative ? v[0]->attr[j] : 0;
            FX_UNROLL
            for (int k = 0; k < 3; k++) {
                wide |= __builtin_sub_overflow(v[k]->attr[j], st->base[j], &d[k][i]);
                m32 |= d[k][i] < 0 ? 0u - (uint32_t)d[k][i] : (uint32_t)d[k][i];
            }
        }
        if (!wide) {
            sh = 32 - fx_clz32(m32);
            for (int i = 0; i < count; i++) {
                int64_t A[3];
                st->sh[j0 + i] = sh;
                FX_UNROLL
                for (int k = 0; k < 3; k++)
                    A[k] = fx_asr64(fx_smul64(d[k][i], (int32_t)P[k]), (unsigned)sh);
                plane_exact(st, Q_A + j0 + i,
                            plane_init(&st->pl[Q_A + j0 + i], &st->pv[Q_A + j0 + i], v, area2, A[0], A[1], A[2]));
            }
            return;
        }
    }
#endif
    for (int i = 0; i < count; i++) {
        int j = j0 + i;
        st->base[j] = relative ? v[0]->attr[j] : 0;
        FX_UNROLL
        for (int k = 0; k < 3; k++) {
            val[k][i] = (int64_t)v[k]->attr[j] - st->base[j];
            m |= val[k][i] < 0 ? (uint64_t)-val[k][i] : (uint64_t)val[k][i];
        }
    }
    sh = bitlen64(m);
    for (int i = 0; i < count; i++)
        st->sh[j0 + i] = sh;
    for (int i = 0; i < count; i++) {
        /* |v| < 2^sh, P <= 2^30: |A| < 2^30; |v P| < 2^63 */
        int64_t A[3];
        FX_UNROLL
        for (int k = 0; k < 3; k++)
            A[k] = fx_asr64(FX_ARMV6M && val[k][i] >= INT32_MIN && val[k][i] <= INT32_MAX
                                ? fx_smul64((int32_t)val[k][i], (int32_t)P[k]) /* no 64 x 64 product */
                                : val[k][i] * P[k],
                            (unsigned)sh);
        plane_exact(st, Q_A + j0 + i, plane_init(&st->pl[Q_A + j0 + i], &st->pv[Q_A + j0 + i], v, area2, A[0], A[1], A[2]));
    }
}

/* Order a triangle's vertices counter-clockwise on screen; returns twice
 * its area in that order (> 0), 0 for a degenerate one (*swapped: v[1],
 * v[2] exchanged). */
/* fx_geometry_area2 from 32-bit differences (inside the guard band: below 2^22) */
static int64_t area2_of(const fx_vert_t *const v[3])
{
    return fx_cross64(v[1]->sx - v[0]->sx, v[2]->sy - v[0]->sy, v[2]->sx - v[0]->sx, v[1]->sy - v[0]->sy);
}

static int64_t tri_order(const fx_vert_t *v[3], int *swapped)
{
    int64_t area2 = area2_of(v);
    *swapped = 0;
    if (area2 < 0) {
        const fx_vert_t *t = v[1];
        v[1] = v[2];
        v[2] = t;
        *swapped = 1;
        area2 = -area2;
    }
    return area2;
}

/* The rows of the band whose centres the triangle's extent may cover:
 * [*r0, *r1], empty when *r0 > *r1. */
static void tri_rows(const fx_vert_t *const v[3], const fx_band_t *band, int64_t *r0, int64_t *r1)
{
    int32_t ymin = v[0]->sy < v[1]->sy ? v[0]->sy : v[1]->sy;
    int32_t ymax = v[0]->sy > v[1]->sy ? v[0]->sy : v[1]->sy;
    ymin = v[2]->sy < ymin ? v[2]->sy : ymin;
    ymax = v[2]->sy > ymax ? v[2]->sy : ymax;
    /* inside the guard band (tri_order): 32-bit ceil and floor */
    *r0 = -fx_asr32(SUB_HALF32 - ymin, FX_SUBPIXEL_BITS);
    *r1 = fx_asr32(ymax - SUB_HALF32, FX_SUBPIXEL_BITS);
    if (*r0 < band->y0)
        *r0 = band->y0;
    if (*r1 > band->y0 + band->lines - 1)
        *r1 = band->y0 + band->lines - 1;
}

/* Plane j's value at the reference pixel (st->rx, st->ry), for plane32. */
static void plane_ref(setup_t *st, int j)
{
    st->pv[j].ref = (uint32_t)plane_at(&st->pl[j], (int64_t)st->rx * SUB_ONE + SUB_HALF - st->x0,
                                       (int64_t)st->ry * SUB_ONE + SUB_HALF - st->y0);
}

/* The depth plane Z = 2 q (at least Z_MIN) and its reference value: the
 * same whichever band sets it up. */
static FX_NOINLINE void z_setup(setup_t *st, const fx_vert_t *const v[3])
{
    /* twice the area as tri_order gave it (v in its order: positive) */
    const inv_area_t ia = inv_area(area2_of(v));
    int64_t z[3];
    FX_UNROLL
    for (int i = 0; i < 3; i++)
        z[i] = (int64_t)v[i]->q << 1 < Z_MIN ? Z_MIN : (int64_t)v[i]->q << 1;
    plane_exact(st, Q_Z, plane_init(&st->pl[Q_Z], &st->pv[Q_Z], v, &ia, z[0], z[1], z[2]));
    /* as when p32 covered every plane: a triangle whose other planes need
     * plane_at takes it for Z too (one whose Z steps saturate while the
     * others fit keeps plane32 for those: its Z is not known before) */
    st->z32 = (uint8_t)((st->exact & 1u) && st->p32);
    plane_ref(st, Q_Z);
    st->z_ready = 1;
}

#if FX_ENABLE_GOURAUD && FX_PERSPECTIVE && FX_GOURAUD_TOL
/* The straight runs' limit (gouraud_runs_loop): a run of m pixels whose
 * channels change by at most d is within FX_GOURAUD_TOL / 256 LSB (2^8
 * FX_GOURAUD_TOL in Q16) when d m |dP| <= 4 tol P_min, P_min the
 * vertices' smallest P less 2^12 (plane32's drift is below 2^11, the
 * planes' rounded gradients add tens of units): the limit on d m is
 * 4 tol P_min / |dP|, and at most 2^26, which keeps the line's steps
 * within 2^10 + 2^8 + 2m units (1/2^16 LSB) of the exact line over the
 * run (run_step); -1 (no runs) when P_min is not positive (vertex P is at
 * least 2^12: a triangle at that floor). The spans scale
 * P and its step by the same 2^k, so the ratio holds for them. */
static int32_t gouraud_run_lim(const setup_t *st, const int64_t P[3])
{
    int64_t pmin = P[0] < P[1] ? P[0] : P[1];
    uint32_t adp = st->pv[Q_P].step < 0 ? 0u - (uint32_t)st->pv[Q_P].step : (uint32_t)st->pv[Q_P].step, q;
    pmin = (P[2] < pmin ? P[2] : pmin) - 4096;
    if (pmin <= 0)
        return -1;
    if (adp == 0)
        return (int32_t)1 << 26;
    /* P <= 2^30: a 32-bit division (a library call on Cortex-M0; 64 bits
     * cost ~300 instructions more a triangle there), floored first, so the
     * limit errs low */
    q = (uint32_t)pmin / adp;
    if (q >= ((uint32_t)1 << 26) / (1024u * FX_GOURAUD_TOL))
        return (int32_t)1 << 26;
    return (int32_t)(q * 1024u * FX_GOURAUD_TOL);
}
#endif

struct vsample; /* (the Phong set-up's vertex and edge samples) */

/* The triangle's set-up that does not depend on the band: its planes and
 * the shading path's data (v and area2 from tri_order; vs: the frame's
 * vertex and edge samples or NULL). */
static void tri_setup(setup_t *st_, const fx_plan_t *plan, const fx_vert_t *const v[3], int64_t area2,
                      int swapped, fx_shading_t shading, const uint8_t rgb[3], const fx_shade_mat_t *mat,
                      const fx_raster_shadow_t *shadow, struct vsample *vs)
{
#define st (*st_)
    inv_area_t ia;
    (void)swapped;              /* used by the shadow set-up only */
    (void)vs;                   /* used by the Phong set-up only */

    st.plan = plan;
    st.fast = 0;
    st.tri_col = 0;
#if FX_ENABLE_PHONG && FX_SHADE_SPAN
    st.tri_lit = 0;
#endif
    st.rgb = rgb;
    st.mat = mat;
#if FX_ENABLE_SHADOWS
    st.shadow = shadow;
#else
    (void)shadow;
#endif
    st.x0 = v[0]->sx;
    st.y0 = v[0]->sy;
    st.nq = 1;
    /* the depth plane when a band tests depth (z_setup; the shadow paths
     * and builds without the depth-test skip always do): until then its
     * span values are defined and unused */
    st.z_ready = 0;
    st.z32 = 1;
    st.pv[Q_Z].step = st.pv[Q_Z].ystep = 0;
    st.pv[Q_Z].ref = 0;
    /* flat on the ground plane needs only the depth (span_plane_flat) */
    if (shading != FX_SHADE_FLAT || (SHADOWED(&st) && !plan->shadow_plane)) {
        ia = inv_area(area2);
        uint32_t qmax = v[0]->q > v[1]->q ? v[0]->q : v[1]->q;
        int64_t P[3];
        int up;
        qmax = v[2]->q > qmax ? v[2]->q : qmax;
        /* q <= 2^30, so up >= -1 */
        up = 30 - bitlen64(qmax | 1u);
        for (int i = 0; i < 3; i++)
            P[i] = up >= 0 ? (int64_t)v[i]->q << up : (int64_t)(v[i]->q >> 1);
        /* P > 2^12 at the vertices keeps it positive on every span despite
         * rounding (< 2^11 units over 2048 pixels); q_max / q_min > 2^17
         * within one triangle is beyond the 16-bit depth band anyway. */
        for (int i = 0; i < 3; i++)
            P[i] = P[i] < 4096 ? 4096 : P[i];
#if !FX_PERSPECTIVE
        /* affine: the same weight at every vertex, so v = A 2^sh / P is
         * linear in screen space and 1/P a constant (no Newton steps) */
        for (int i = 0; i < 3; i++)
            P[i] = (int64_t)1 << 29;
#endif
        plane_exact(st_, Q_P, plane_init(&st.pl[Q_P], &st.pv[Q_P], v, &ia, P[0], P[1], P[2]));
        if (shading == FX_SHADE_GOURAUD) {
            /* colours scaled by 255: the channel is their rounded Q16 value */
            fx_vert_t c[3];
            const fx_vert_t *cv[3] = {&c[0], &c[1], &c[2]};
            for (int i = 0; i < 3; i++) {
                /* the fields the set-up reads (a whole-vertex copy is a
                 * memcpy call on Cortex-M0 -Os) */
                c[i].sx = v[i]->sx;
                c[i].sy = v[i]->sy;
                c[i].q = v[i]->q;
                for (int j = 0; j < 3; j++)
                    c[i].attr[j] = v[i]->attr[j] * 255;
            }
#if FX_GOURAUD_QUAD
            if (!SHADOWED(&st))
                gouraud_tri_setup(&st, cv, &ia);
#endif
            if (!st.tri_col) {
                setup_group(&st, cv, P, &ia, 0, 3, 1);
                /* every corner at least 1 LSB inside [0, 255] on every
                 * channel: the perspective-correct colour, a convex
                 * combination of them, stays inside within the 32-bit
                 * path's 2^-14 of the range: gouraud_span32 needs no clamp */
                st.col_inside = 1;
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        st.col_inside &= c[i].attr[j] >= 65536 && c[i].attr[j] <= 254 * 65536;
#if FX_ENABLE_GOURAUD && FX_PERSPECTIVE && FX_GOURAUD_TOL
                st.run_lim = gouraud_run_lim(&st, P);
#endif
            }
            st.nq = Q_A + 3;
#if FX_ENABLE_SHADOWS
            if (shadow) {
                /* rest (x255, above), world position, each light's part (x255) */
                int ns = plan->nshadow;
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3 * ns; j++)
                        c[i].attr[6 + j] = v[i]->attr[6 + j] * 255;
                setup_group(&st, v, P, &ia, 3, 3, 1);
                for (int j = 0; j < ns; j++)
                    setup_group(&st, cv, P, &ia, 6 + 3 * j, 3, 1);
                st.nq = Q_A + 6 + 3 * ns;
                st.face_n = fx_geometry_face_normal(
                    fx_vec3(v[0]->attr[3], v[0]->attr[4], v[0]->attr[5]),
                    fx_vec3(v[1 + swapped]->attr[3], v[1 + swapped]->attr[4], v[1 + swapped]->attr[5]),
                    fx_vec3(v[2 - swapped]->attr[3], v[2 - swapped]->attr[4], v[2 - swapped]->attr[5]));
            }
#endif
        } else if (shading == FX_SHADE_FLAT) {
            /* flat receiving shadows: only the world position */
            setup_group(&st, v, P, &ia, 0, 3, 1);
            st.nq = Q_A + 3;
#if FX_ENABLE_SHADOWS
            st.face_n = fx_geometry_face_normal(
                fx_vec3(v[0]->attr[0], v[0]->attr[1], v[0]->attr[2]),
                fx_vec3(v[1 + swapped]->attr[0], v[1 + swapped]->attr[1], v[1 + swapped]->attr[2]),
                fx_vec3(v[2 - swapped]->attr[0], v[2 - swapped]->attr[1], v[2 - swapped]->attr[2]));
#endif
        } else {
            setup_group(&st, v, P, &ia, 0, 3, 1);
            setup_group(&st, v, P, &ia, 3, 3, 0);
            st.nq = Q_A + 6;
#if FX_ENABLE_PHONG && FX_SHADE_SPAN
            if (!SHADOWED(&st) && fx_shade_span_ok(&plan->shade, mat))
                st.fast = phong_fast_steps(v);
            if (st.fast)
                phong_tri_setup(&st, v, &ia, vs);
#endif
        }
    }
    {
        /* plane32's reference: vertex 0's pixel clamped to the image */
        int32_t rx = fx_asr32(st.x0, FX_SUBPIXEL_BITS), ry = fx_asr32(st.y0, FX_SUBPIXEL_BITS);
        rx = rx < 0 ? 0 : rx >= plan->width ? plan->width - 1 : rx;
        ry = ry < 0 ? 0 : ry >= plan->height ? plan->height - 1 : ry;
        st.rx = rx;
        st.ry = ry;
        st.wrow = -1;
        st.p32 = 1;
        for (int j = Q_P; j < st.nq; j++) {
            st.p32 &= st.exact >> j & 1u;
            plane_ref(&st, j);
        }
    }
    if (SHADOWED(&st) || !FX_ENABLE_DEPTH_SKIP)
        z_setup(&st, v);
#undef st
}

/* The triangle's three edges as walks from row r0 (their span bounds per
 * row); kind[k]: 1 lower bound, -1 upper bound, 0 horizontal. */
static void edge_init(const fx_vert_t *const v[3], int k, int64_t r0, edge_walk_t *walk, int *kind)
{
    /* Edge k is opposite vertex k, from v[k+1] to v[k+2]:
     * E(P) = A Px + B Py + C, positive inside, E(v[k]) = area2. */
    const fx_vert_t *a = v[k == 2 ? 0 : k + 1], *b = v[k == 0 ? 2 : k - 1]; /* no division */
    int64_t yc = r0 * SUB_ONE + SUB_HALF;
    int64_t A, B, bias, K;
    /* |A|, |B| < 2^22 and the coordinates < 2^21 (guard band; rows
     * and row centres alike): every product below is int32 x int32 */
    A = (int64_t)a->sy - b->sy;
    B = (int64_t)b->sx - a->sx;
    /* Top-left rule: samples on a top or left edge are inside. */
    bias = (A > 0 || (A == 0 && B > 0)) ? 0 : 1;
    /* Inside when A Xc + K >= 0 with K = B yc + C - bias, i.e. with
     * Xc = px 2^S + h and xa - h = qx 2^S + rx (0 <= rx < 2^S):
     *   A 2^S (px - qx) >= A rx - B (yc - ya) + bias =: N,
     * whose terms are bounded by the triangle's own extent. */
    const int32_t xa = a->sx - SUB_HALF32, qx = fx_asr32(xa, FX_SUBPIXEL_BITS),
                  rx = xa & (SUB_ONE32 - 1);
    /* |A rx| < 2^30 (rx < 2^S <= 2^8): 32 bits; on ARMv6-M B (yc - ya)
     * too while both factors are in [-2^15, 2^15) */
    {
        const int32_t dy = (int32_t)(yc - a->sy), B32 = (int32_t)B;
        const int64_t Bdy = FX_ARMV6M && (fx_mag32(B32) | fx_mag32(dy)) < 32768u
                                ? (int64_t)(B32 * dy)
                                : fx_smul64(B32, dy);
        K = (int64_t)((int32_t)A * rx) - Bdy + bias;
    }
    if (A > 0) {
        /* px >= qx + ceil(N / (A 2^S)) */
        int64_t d = A * SUB_ONE;
        *kind = 1;
        walk_init(walk, qx, K + d - 1, d, -B * SUB_ONE);
    } else if (A < 0) {
        /* px <= qx + floor(-N / (-A 2^S)) */
        int64_t d = -A * SUB_ONE;
        *kind = -1;
        walk_init(walk, qx, -K, d, B * SUB_ONE);
    } else {
        /* horizontal (A = 0): inside when B (yc - ya) - bias = -K >= 0 */
        *kind = 0;
        walk->f = -K;
        walk->dq = (int32_t)B * SUB_ONE32;
    }
}

/* The three edges' walks at row r0 (rows on which all three bound the span). */
static void edges_init(const fx_vert_t *const v[3], int64_t r0, edge_walk_t walk[3], int kind[3])
{
    for (int k = 0; k < 3; k++)
        edge_init(v, k, r0, &walk[k], &kind[k]);
}

static FX_NOINLINE int walk32_init(const fx_vert_t *const v[3], int k, int32_t row, walk32_t *w)
{
    edge_walk_t e;
    int kind;
    edge_init(v, k, row, &e, &kind);
    FX_ASSERT(kind != 0 && e.f > -((int64_t)1 << 30) && e.f < ((int64_t)1 << 30));
    w->f = (int32_t)e.f;
    w->r = e.r;
    w->d = e.d;
    w->dq = e.dq;
    w->dr = e.dr;
    return kind;
}

/* The span bounds of row r from all three edges (64-bit walks), for the row
 * whose centre passes through the middle vertex (where both short edges
 * bound it). Returns 0 when the row is empty. */
static FX_NOINLINE int row_bounds3(const fx_vert_t *const v[3], int64_t r, int32_t width, int32_t *xl_,
                                   int32_t *xr_)
{
    edge_walk_t walk[3];
    int kind[3];
    int64_t xl = 0, xr = width - 1;

    edges_init(v, r, walk, kind);
    for (int k = 0; k < 3; k++) {
        if (kind[k] > 0) {
            if (walk[k].f > xl)
                xl = walk[k].f;
        } else if (kind[k] < 0) {
            if (walk[k].f < xr)
                xr = walk[k].f;
        } else if (walk[k].f < 0) {
            return 0;
        }
    }
    if (xl > xr)
        return 0;
    *xl_ = (int32_t)xl;
    *xr_ = (int32_t)xr;
    return 1;
}

/* Field by field: a struct assignment is a memcpy call on Cortex-M0 -Os. */
static FX_ALWAYS_INLINE void walk32_copy(walk32_t *d, const walk32_t *s)
{
    d->f = s->f;
    d->r = s->r;
    d->d = s->d;
    d->dq = s->dq;
    d->dr = s->dr;
}

static FX_ALWAYS_INLINE void walk32_step(walk32_t *w)
{
    w->f += w->dq;
    w->r += w->dr;
    if (w->r >= w->d) {
        w->f++;
        w->r -= w->d;
    }
}

/* Rows the row loop takes at once: their bounds come from one walk at a
 * time (its state in registers), then the spans. */
#define WALK_ROWS 16

/* The bounds of n rows (1 <= n <= WALK_ROWS) into out, the walk left at
 * the row after them: one step beyond the edge's own vertical extent at
 * most (the callers' stretches end there), within |dq| + 1 < 2^23 of its
 * end point, so f stays far inside int32. */
static FX_NOINLINE void walk32_rows(walk32_t *w, int32_t *out, int n)
{
    int32_t f = w->f, r = w->r;
    const int32_t d = w->d, dq = w->dq, dr = w->dr;
    for (int i = 0; i < n; i++) {
        out[i] = f;
        f += dq;
        r += dr;
        if (r >= d) {
            f++;
            r -= d;
        }
    }
    w->f = f;
    w->r = r;
}


#if !FX_ARMV6M && FX_ENABLE_FLAT && !FX_TRACK_IDS
/* Flat pixels xl..xr of a row where the target has unaligned wide stores
 * (on ARMv6-M a copy is a library call): copies of eight pixels (24 or 16
 * bytes; on 64-bit hosts: on 32-bit ones a 24-byte copy costs more than two
 * of 12) or four, and a last one that may overlap the copy before (the same
 * bytes at every pixel); fewer than four one by one. pat: flat_pattern's. */
#define FLAT_WIDE (UINTPTR_MAX > UINT32_MAX)
static FX_ALWAYS_INLINE void flat_pattern(uint8_t pat[24], const fx_format_t fmt, const uint8_t rgb[3])
{
    for (int k = 0; k < (FLAT_WIDE ? 8 : 4); k++)
        fx_pixel_put(pat + k * fx_format_bpp(fmt), fmt, rgb[0], rgb[1], rgb[2]);
}

static FX_ALWAYS_INLINE void flat_span(uint8_t *row, int32_t xl, int32_t xr, const uint8_t pat[24],
                                       const fx_format_t fmt)
{
    const int bpp = fx_format_bpp(fmt);
    uint8_t *p = row + (size_t)xl * (size_t)bpp;
    const uint32_t m = (uint32_t)(xr - xl + 1);
    if (FLAT_WIDE && m >= 8) {
        uint8_t *const last = row + (size_t)(xr - 7) * (size_t)bpp;
        for (; p < last; p += 8 * bpp)
            memcpy(p, pat, 8 * (size_t)bpp);
        memcpy(last, pat, 8 * (size_t)bpp);
    } else if (m >= 4) {
        uint8_t *const last = row + (size_t)(xr - 3) * (size_t)bpp;
        if (FLAT_WIDE) /* m < 8: the first four and the last four */
            memcpy(p, pat, 4 * (size_t)bpp);
        else
            for (; p < last; p += 4 * bpp)
                memcpy(p, pat, 4 * (size_t)bpp);
        memcpy(last, pat, 4 * (size_t)bpp);
    } else {
        for (uint32_t j = 0; j < m; j++, p += bpp)
            memcpy(p, pat, (size_t)bpp);
    }
}
#endif

/* Draw the band's rows of a triangle set up by tri_setup (st: its
 * band-dependent fields are set here). One copy per shading mode (tri_band
 * below): each mode's row loop gets its own registers (Cortex-M0 has eight low ones; the flat loop's code
 * reacted to the Gouraud loop's state when they shared a function). */
#if FX_ENABLE_FLAT && !FX_TRACK_IDS
/* Flat spans without the depth test (and without shadows) of n rows from
 * row py, bounds lx[i] .. rx[i] before the clamp to the row: the row
 * pointer stepped, the colour in registers, one copy per pixel format. */
static FX_ALWAYS_INLINE void flat_rows_fmt(const setup_t *st, const fx_band_t *band, int32_t py,
                                           const int32_t *lx, const int32_t *rx, int n, const fx_format_t fmt)
{
    const int bpp = fx_format_bpp(fmt);
    const int32_t wmax = band->width - 1;
    const size_t stride = (size_t)band->width * (size_t)bpp;
    uint8_t *row = band->pixels + (size_t)(py - band->y0) * stride;
#if !FX_ARMV6M
    uint8_t pat[24];
    flat_pattern(pat, fmt, st->rgb);
#else
    const uint8_t r = st->rgb[0], g = st->rgb[1], b = st->rgb[2];
#endif
    for (int i = 0; i < n; i++, row += stride) {
        const int32_t xl = lx[i] < 0 ? 0 : lx[i], xr = rx[i] > wmax ? wmax : rx[i];
        if (xl > xr)
            continue;
#if !FX_ARMV6M
        flat_span(row, xl, xr, pat, fmt);
#else
        uint8_t *p = row + (size_t)xl * (size_t)bpp;
        uint32_t pairs = (uint32_t)(xr - xl + 1);
        if (pairs & 1u) {
            fx_pixel_put(p, fmt, r, g, b);
            p += bpp;
        }
        /* two pixels an iteration */
        for (pairs >>= 1; pairs; pairs--, p += 2 * bpp) {
            fx_pixel_put(p, fmt, r, g, b);
            fx_pixel_put(p + bpp, fmt, r, g, b);
        }
#endif
    }
}

static FX_NOINLINE void flat_rows(const setup_t *st, const fx_band_t *band, int32_t py, const int32_t *lx,
                                  const int32_t *rx, int n)
{
#define CALL(fmt) flat_rows_fmt(st, band, py, lx, rx, n, fmt)
    BY_FORMAT(band, CALL);
#undef CALL
}
#define FLAT_ROWS 1
#if !FX_ARMV6M
/* flat_rows' spans with their bounds from the two walks (wl the left one),
 * stepped here row by row (walk32_rows' steps) and left at the row after
 * the n rows: where the registers hold both walks and the span loop
 * (Cortex-M0's eight low ones do not: it takes walk32_rows' arrays). */
static FX_ALWAYS_INLINE void flat_walks_fmt(const setup_t *st, const fx_band_t *band, int32_t py,
                                            walk32_t *wl, walk32_t *wr, int n, const fx_format_t fmt,
                                            const int clip)
{
    const int bpp = fx_format_bpp(fmt);
    const int32_t wmax = band->width - 1;
    const size_t stride = (size_t)band->width * (size_t)bpp;
    uint8_t *row = band->pixels + (size_t)(py - band->y0) * stride;
    int32_t fl = wl->f, rl = wl->r, fr = wr->f, rr = wr->r;
    const int32_t dl = wl->d, dql = wl->dq, drl = wl->dr, dr_ = wr->d, dqr = wr->dq, drr = wr->dr;
    uint8_t pat[24];

    flat_pattern(pat, fmt, st->rgb);
    for (int i = 0; i < n; i++, row += stride) {
        const int32_t xl = clip && fl < 0 ? 0 : fl, xr = clip && fr > wmax ? wmax : fr;
        fl += dql;
        rl += drl;
        if (rl >= dl) {
            fl++;
            rl -= dl;
        }
        fr += dqr;
        rr += drr;
        if (rr >= dr_) {
            fr++;
            rr -= dr_;
        }
        if (xl <= xr)
            flat_span(row, xl, xr, pat, fmt);
    }
    wl->f = fl;
    wl->r = rl;
    wr->f = fr;
    wr->r = rr;
}

/* clip: the triangle reaches beyond the row's ends (else its bounds lie
 * inside them: a bound is a pixel whose centre is on an edge's side, and
 * the edge at a row of its own is between its vertices) */
static FX_NOINLINE void flat_walks(const setup_t *st, const fx_band_t *band, int32_t py, walk32_t *wl,
                                   walk32_t *wr, int n, int clip)
{
#define CLIPPED(fmt) flat_walks_fmt(st, band, py, wl, wr, n, fmt, 1)
#define INSIDE(fmt) flat_walks_fmt(st, band, py, wl, wr, n, fmt, 0)
    if (clip)
        BY_FORMAT(band, CLIPPED);
    else
        BY_FORMAT(band, INSIDE);
#undef CLIPPED
#undef INSIDE
}
#define FLAT_WALKS 1
#else
#define FLAT_WALKS 0
#endif
#else
#define FLAT_ROWS 0
#define FLAT_WALKS 0
#endif

#if FX_ENABLE_GOURAUD && FX_PERSPECTIVE
/* gouraud_span32_fin for the span from column xl (n pixels) of a row whose
 * values at column rx are col (st->p32; gouraud_rows_fmt). */
static FX_ALWAYS_INLINE int gouraud_row_fin(const setup_t *st, const uint32_t col[4], int32_t xl, int n,
                                            span32_t *g)
{
    const uint32_t X = (uint32_t)(xl - st->rx);
    FX_UNROLL
    for (int j = 0; j < 3; j++)
        g->a[j] = (int32_t)(col[1 + j] + (uint32_t)st->pv[Q_A + j].step * X);
    return gouraud_span32_fin(st, g, n, (int32_t)(col[0] + (uint32_t)st->pv[Q_P].step * X));
}

/* One span xl..xr of row py (inside the row); col: P and the attributes at
 * column rx of the row where st->p32 (else the 64-bit planes), g: the steps
 * and bases (gouraud_rows_fmt). */
static FX_ALWAYS_INLINE void gouraud_row_span(const setup_t *st, const fx_band_t *band, int32_t py, int32_t xl,
                                              int32_t xr, const uint32_t col[4], span32_t *g,
                                              const fx_format_t fmt)
{
    const int bpp = fx_format_bpp(fmt);
    const uint32_t dz = (uint32_t)st->pv[Q_Z].step;
    const size_t off = (size_t)(py - band->y0) * (size_t)band->width + (size_t)xl;
    uint8_t *px = band->pixels + off * (size_t)bpp;
    fx_depth_t *zb = band->depth + off;
    const int n = (int)(xr - xl + 1);
#define DX() (xl * SUB_ONE32 + SUB_HALF32 - st->x0)
#define DY() (py * SUB_ONE32 + SUB_HALF32 - st->y0)
    const uint32_t z = st->ztest ? plane32(st, Q_Z, DX(), DY()) : 0;
    int ok;
#if FX_QUAD_PATHS
    if (FX_GOURAUD_QUAD && st->tri_col) {
        span_quad_col(st, px, zb, n, fmt, DX(), DY());
        return;
    }
#endif
    ok = st->p32 ? gouraud_row_fin(st, col, xl, n, g) : gouraud_span32_init(st, g, n, DX(), DY());
    if (!ok)
        span_persp64(st, px, zb, n, fmt, z, dz, DX(), DY(), FX_SHADE_GOURAUD);
    else if (g->steps == 1)
        gouraud_span32_g(st, px, zb, n, fmt, z, dz, g);
    else
        gouraud_span32_steep(st, px, zb, n, fmt, z, dz, g->p, g->dp, 30 - st->sh[0] - g->k, g->a, g->da,
                             g->steps);
#undef DX
#undef DY
}

#if FX_THUMB1_ASM && FX_ENABLE_RGB888
/* On Cortex-M0 the RGB888 span out of line (its one copy: the rows below
 * call it for what fx_gspan888 does not draw) ... */
static FX_NOINLINE void gouraud_row_span888(const setup_t *st, const fx_band_t *band, int32_t py, int32_t xl,
                                            int32_t xr, const uint32_t col[4], span32_t *g)
{
    gouraud_row_span(st, band, py, xl, xr, col, g, FX_FORMAT_RGB888);
}
#define GOURAUD_ROW_SPAN(fmt, st, band, py, xl, xr, col, g)                                   \
    ((fmt) == FX_FORMAT_RGB888 ? gouraud_row_span888(st, band, py, xl, xr, col, g)        \
                               : gouraud_row_span(st, band, py, xl, xr, col, g, fmt))

/* ... and the rows of a triangle whose spans fx_gspan888 or _c draw (no
 * depth test, p32) with only what they need
 * in the loop: a span whose P changes by 1/64 or more per pixel goes to
 * gouraud_span32_steep, one whose colour shift is a left shift or whose P
 * does not fit to gouraud_row_span888. */
static FX_NOINLINE void gouraud_rows_gspan(const setup_t *st, const fx_band_t *band, int32_t py,
                                           const int32_t *lx, const int32_t *rx, int nr, uint32_t col[4],
                                           span32_t *g)
{
    const int32_t wmax = band->width - 1;
    const int s0 = 30 - st->sh[0];
    const size_t stride = (size_t)band->width * 3;
    uint8_t *row = band->pixels + (size_t)(py - band->y0) * stride;

    for (int i = 0; i < nr; i++, py++, row += stride) {
        const int32_t xl = lx[i] < 0 ? 0 : lx[i], xr = rx[i] > wmax ? wmax : rx[i];
        if (xl <= xr) {
            const int n = (int)(xr - xl + 1);
            if (!gouraud_row_fin(st, col, xl, n, g) || s0 < g->k) {
                gouraud_row_span888(st, band, py, xl, xr, col, g);
            } else if (g->steps != 1) {
                /* (no depth test, no ids: the depth band is not touched) */
                gouraud_span32_steep(st, row + (size_t)xl * 3, band->depth, n, FX_FORMAT_RGB888, 0, 0, g->p,
                                     g->dp, s0 - g->k, g->a, g->da, g->steps);
#if FX_GOURAUD_TOL
            } else if (RUNS_TAKE(st, n)) {
                gouraud_runs(st, row + (size_t)xl * 3, band->depth, n, FX_FORMAT_RGB888, 0, 0, g);
#endif
            } else {
                gspan_draw(st, row + (size_t)xl * 3, g, n, s0 - g->k);
            }
        }
        FX_UNROLL
        for (int j = 0; j < 4; j++)
            col[j] += (uint32_t)st->pv[Q_P + j].ystep;
    }
}
#else
#define GOURAUD_ROW_SPAN(fmt, st, band, py, xl, xr, col, g) gouraud_row_span(st, band, py, xl, xr, col, g, fmt)
#endif

/* Gouraud spans without shadows of n rows from row py, bounds lx[i] ..
 * rx[i] before the clamp to the row. Where the planes' steps fit 32 bits
 * (st->p32), P's and the attributes' values at the reference column are
 * carried from row to row: one product a plane and span instead of two
 * (the same values mod 2^32 as plane32). One copy per pixel format. */
static FX_ALWAYS_INLINE void gouraud_rows_fmt(const setup_t *st, const fx_band_t *band, int32_t py,
                                              const int32_t *lx, const int32_t *rx, int nr,
                                              const fx_format_t fmt)
{
    const int32_t wmax = band->width - 1;
    const uint32_t Y = (uint32_t)(py - st->ry);
    uint32_t col[4]; /* P, A0..A2 at column rx of row py */
    span32_t g;      /* the steps and the bases (with channel()'s 2^15) once */

    FX_UNROLL
    for (int j = 0; j < 4; j++)
        col[j] = st->pv[Q_P + j].ref + (uint32_t)st->pv[Q_P + j].ystep * Y;
    FX_UNROLL
    for (int j = 0; j < 3; j++) {
        g.da[j] = st->pv[Q_A + j].step;
        g.b[j] = st->base[j] + 32768;
    }
#if FX_THUMB1_ASM && FX_ENABLE_RGB888
    if (fmt == FX_FORMAT_RGB888 && FX_ENABLE_DEPTH_SKIP && !st->ztest && !FX_TRACK_IDS && st->p32 &&
        !(FX_QUAD_PATHS && FX_GOURAUD_QUAD && st->tri_col)) {
        gouraud_rows_gspan(st, band, py, lx, rx, nr, col, &g);
        return;
    }
#endif
    for (int i = 0; i < nr; i++, py++) {
        const int32_t xl = lx[i] < 0 ? 0 : lx[i], xr = rx[i] > wmax ? wmax : rx[i];
        if (xl <= xr)
            GOURAUD_ROW_SPAN(fmt, st, band, py, xl, xr, col, &g);
        FX_UNROLL
        for (int j = 0; j < 4; j++)
            col[j] += (uint32_t)st->pv[Q_P + j].ystep;
    }
}

static FX_NOINLINE void gouraud_rows(const setup_t *st, const fx_band_t *band, int32_t py, const int32_t *lx,
                                     const int32_t *rx, int n)
{
#define CALL(fmt) gouraud_rows_fmt(st, band, py, lx, rx, n, fmt)
    BY_FORMAT(band, CALL);
#undef CALL
}
#define GOURAUD_ROWS 1
#else
#define GOURAUD_ROWS 0
#endif

/* One row's span of a triangle, xl..xr inside the row. */
static FX_ALWAYS_INLINE void band_row(setup_t *stp, const fx_band_t *band, const fx_shading_t shading,
                                      int32_t py, int32_t xl, int32_t xr, const int bpp)
{
#define st (*stp)
    const fx_plan_t *plan = stp->plan;
    (void)plan;
    size_t off = (size_t)(py - band->y0) * (size_t)band->width + (size_t)xl;
    uint8_t *px = band->pixels + off * (size_t)bpp;
    int n = (int)(xr - xl + 1);

#if !FLAT_ROWS /* else flat_rows draws these (tri_band_mode) */
    if (shading == FX_SHADE_FLAT && !SHADOWED(&st) && !st.ztest) {
        /* span()'s flat span without the depth test, before the offsets
         * (the depth band is not touched: its start stands for zb) */
        fx_depth_t *zb = FX_TRACK_IDS ? band->depth + off : band->depth;
#define CALL(fmt) flat_loop(&st, px, zb, n, fmt, 0, 0, 0)
        BY_FORMAT(band, CALL);
#undef CALL
        return;
    }
#endif
    fx_depth_t *zb = band->depth + off;
    /* xl..xr inside the row: 32 bits */
    int32_t dx = xl * SUB_ONE32 + SUB_HALF32 - st.x0, dy = py * SUB_ONE32 + SUB_HALF32 - st.y0;

#if FX_ENABLE_SHADOWS
    if (SHADOWED(&st)) {
        if (shading == FX_SHADE_FLAT && plan->shadow_plane)
            span_plane_flat(&st, px, zb, n, band->format, dx, dy);
        else
            span_shadowed(&st, px, zb, n, band->format, dx, dy, shading);
        return;
    }
#endif
#if GOURAUD_ROWS
    if (shading == FX_SHADE_GOURAUD)
        return; /* without shadows gouraud_rows draws them (tri_band_mode) */
#endif
    /* One specialised span loop per shading mode (this copy's) and
     * pixel format compiled in (FX_ENABLE_RGB888, FX_ENABLE_RGB565). */
#define CALL(fmt) span(&st, px, zb, n, fmt, dx, dy, shading)
    BY_FORMAT(band, CALL);
#undef CALL
#undef st
}

static FX_ALWAYS_INLINE void tri_band_mode(setup_t *stp, const fx_vert_t *const v[3], const fx_band_t *band,
                                           int64_t r0, int64_t r1, const fx_shading_t shading, uint32_t id)
{
#define st (*stp)
    const int bpp = fx_format_bpp(band->format);
    const int32_t wmax = band->width - 1;

    /* without the skip compiled in, every span tests depth whatever the band says */
    st.ztest = band->ztest || !FX_ENABLE_DEPTH_SKIP;
    if (!st.z_ready && st.ztest)
        z_setup(stp, v);
#if FX_TRACK_IDS
    st.ids = band->ids;
    st.id = id;
    st.zbase = band->depth;
#else
    (void)id;
#endif

    /* Rows above the middle vertex are bounded by the two edges from the top
     * vertex, rows below it by the two to the bottom vertex: the long edge
     * (opposite the middle vertex) and one short edge, walked in 32 bits
     * within their own vertical extent (walk32_t). A row whose centre passes
     * through the middle vertex takes all three (row_bounds3). Rows and
     * columns below 2^11, offsets inside the guard band below 2^22: 32 bits. */
    int t = 0, bt = 0;
    for (int k = 1; k < 3; k++) {
        if (v[k]->sy < v[t]->sy)
            t = k;
        if (v[k]->sy >= v[bt]->sy)
            bt = k;
    }
    const int m = 3 - t - bt;
    const int32_t ymid = v[m]->sy;
#if FLAT_WALKS
    /* a vertex left of column 0's left side or right of the last one's right side */
    const int hclip = v[0]->sx < 0 || v[1]->sx < 0 || v[2]->sx < 0 || v[0]->sx >= band->width * SUB_ONE32 ||
                      v[1]->sx >= band->width * SUB_ONE32 || v[2]->sx >= band->width * SUB_ONE32;
#endif
    const int32_t rm = -fx_asr32(SUB_HALF32 - ymid, FX_SUBPIXEL_BITS); /* first row at or below */
    const int exact = (((uint32_t)ymid - (uint32_t)SUB_HALF32) & (uint32_t)(SUB_ONE32 - 1)) == 0;
    walk32_t L, S;
    int32_t py = (int32_t)r0;
    int sk = -1; /* S's edge: bt above the middle vertex, t below, -1 none (row_bounds3) */
    int kl;
    /* the triangle's rows go on below the band: keep the walks for its next */
    const int cont = (int32_t)r1 < fx_asr32(v[bt]->sy - SUB_HALF32, FX_SUBPIXEL_BITS);

    S.f = S.r = S.d = S.dq = S.dr = 0; /* unused while sk < 0 (no memset call) */
    if (st.wrow == py) { /* where the band above left them */
        walk32_copy(&L, &st.wl);
        walk32_copy(&S, &st.ws);
        sk = st.wsk;
        kl = st.wkl;
    } else {
        kl = walk32_init(v, m, py, &L);
        if (py < rm) {
            walk32_init(v, bt, py, &S);
            sk = bt;
        } else if (py > rm || !exact) {
            walk32_init(v, t, py, &S);
            sk = t;
        }
    }
    const int32_t end = (int32_t)r1;
    for (;;) {
        /* the rows up to the end of this stretch (above the middle vertex,
         * below it, or the one row through it) take the same bounds */
        const int32_t last = sk == bt ? (rm - 1 < end ? rm - 1 : end) : sk >= 0 ? end : py;
        /* up to WALK_ROWS rows at a time: both walks' bounds, then the
         * spans (the walks end at the row after the stretch); the row
         * through the middle vertex alone from all three edges. One call
         * of band_row: the span loops are inlined there (flat without the
         * depth test: flat_rows or flat_walks; Gouraud without shadows:
         * gouraud_rows). */
        int32_t xs[2][WALK_ROWS];
        for (;;) {
            const int32_t *lx = xs[0], *rx = xs[1];
            int n = 1;
            if (sk >= 0) {
#if FLAT_WALKS
                if (shading == FX_SHADE_FLAT && !SHADOWED(&st) && !st.ztest) {
                    /* the whole stretch at once */
                    flat_walks(stp, band, py, kl > 0 ? &L : &S, kl > 0 ? &S : &L, (int)(last - py + 1), hclip);
                    py = last + 1;
                    break;
                }
#endif
                n = last - py + 1 < WALK_ROWS ? (int)(last - py + 1) : WALK_ROWS;
                walk32_rows(&L, xs[0], n);
                walk32_rows(&S, xs[1], n);
                if (kl <= 0) {
                    lx = xs[1];
                    rx = xs[0];
                }
            } else {
                if (!row_bounds3(v, py, band->width, &xs[0][0], &xs[1][0])) {
                    xs[0][0] = 1; /* empty */
                    xs[1][0] = 0;
                }
                walk32_step(&L);
            }
#if FLAT_ROWS
            if (shading == FX_SHADE_FLAT && !SHADOWED(&st) && !st.ztest) {
                flat_rows(stp, band, py, lx, rx, n);
                py += n;
            } else
#endif
#if GOURAUD_ROWS
            if (shading == FX_SHADE_GOURAUD && !SHADOWED(&st)) {
                gouraud_rows(stp, band, py, lx, rx, n);
                py += n;
            } else
#endif
            {
                const int32_t pend = py + n;
                for (; py < pend; py++, lx++, rx++) {
                    const int32_t xl = *lx < 0 ? 0 : *lx, xr = *rx > wmax ? wmax : *rx;
                    if (xl <= xr)
                        band_row(stp, band, shading, py, xl, xr, bpp);
                }
            }
            if (py > last)
                break;
        }
        /* py: the row after the stretch, L walked to it (S too if it goes on) */
        if (py > end && !cont)
            break;
        if (sk == t || (sk >= 0 && py < rm)) {
            /* S goes on: walked with L */
        } else if (py > rm || !exact) {
            walk32_init(v, t, py, &S);
            sk = t;
        } else {
            sk = -1;
        }
        if (py > end) { /* cont: the next band's first row */
            walk32_copy(&st.wl, &L);
            walk32_copy(&st.ws, &S);
            st.wsk = (int8_t)sk;
            st.wkl = (int8_t)kl;
            st.wrow = (int16_t)py;
            break;
        }
    }
#undef st
}

/* Size first (ARMv6-M -Os) with several shading modes: one copy of the
 * rows for the modes compiled in (tri_band_any), else one per mode. */
#define ONE_TRI_BAND (SIZE_FIRST && FX_ENABLE_FLAT + FX_ENABLE_GOURAUD + FX_ENABLE_PHONG > 1)
#if ONE_TRI_BAND
static FX_NOINLINE void tri_band_any(setup_t *st, const fx_vert_t *const v[3], const fx_band_t *band,
                                     int64_t r0, int64_t r1, fx_shading_t shading, uint32_t id)
{
    tri_band_mode(st, v, band, r0, r1, shading, id);
}
#else
#if FX_ENABLE_FLAT
static FX_NOINLINE void tri_band_flat(setup_t *st, const fx_vert_t *const v[3], const fx_band_t *band,
                                      int64_t r0, int64_t r1, uint32_t id)
{
    tri_band_mode(st, v, band, r0, r1, FX_SHADE_FLAT, id);
}
#endif
#if FX_ENABLE_GOURAUD
static FX_NOINLINE void tri_band_gouraud(setup_t *st, const fx_vert_t *const v[3], const fx_band_t *band,
                                         int64_t r0, int64_t r1, uint32_t id)
{
    tri_band_mode(st, v, band, r0, r1, FX_SHADE_GOURAUD, id);
}
#endif
#if FX_ENABLE_PHONG
static FX_NOINLINE void tri_band_phong(setup_t *st, const fx_vert_t *const v[3], const fx_band_t *band,
                                       int64_t r0, int64_t r1, uint32_t id)
{
    tri_band_mode(st, v, band, r0, r1, FX_SHADE_PHONG, id);
}
#endif
#endif

/* Edges and spans of one triangle in rows r0 .. r1 of the band. */
static void tri_band(setup_t *st, const fx_vert_t *const v[3], const fx_band_t *band, int64_t r0,
                     int64_t r1, fx_shading_t shading, uint32_t id)
{
#if ONE_TRI_BAND
    tri_band_any(st, v, band, r0, r1, shading, id);
#else
    switch (shading) {
#if FX_ENABLE_FLAT
    case FX_SHADE_FLAT:
        tri_band_flat(st, v, band, r0, r1, id);
        break;
#endif
#if FX_ENABLE_GOURAUD
    case FX_SHADE_GOURAUD:
        tri_band_gouraud(st, v, band, r0, r1, id);
        break;
#endif
#if FX_ENABLE_PHONG
    case FX_SHADE_PHONG:
        tri_band_phong(st, v, band, r0, r1, id);
        break;
#endif
    default:
        break;
    }
#endif
}

#if FX_SETUP_CACHE
/* Set-ups kept from band to band: a slot holds the set-up of triangle
 * tag - 1 (0: empty). A triangle that continues below its band takes a slot
 * that is empty (emptied after its triangle's last band) or whose triangle
 * ended above this band (bands are drawn top to bottom: not needed again);
 * when every slot is in use it is set up again in the next band.
 * A slot holds as much of a setup_t as the frame's shading modes write:
 * the quadratics (qf, lc, lq: the struct's last members) only with Phong
 * or FX_GOURAUD_QUAD, so a Gouraud or flat frame's slots end before them
 * (Cortex-M0: 656 bytes instead of 1,528). Set-ups are written and read
 * member by member, never copied whole. */
typedef struct cache_slot {
    setup_t st;
} cache_slot_t;

struct fx_raster_cache {
    struct vsample *vs;         /* after the slots where the frame has Phong, else NULL */
    size_t stride;              /* bytes from one slot to the next */
    uint32_t tag[FX_SETUP_CACHE]; /* each slot's tag, apart from the slots: one scan of words */
    int16_t last[FX_SETUP_CACHE]; /* the last row of each slot's triangle */
    cache_slot_t slot0;         /* the first of FX_SETUP_CACHE */
};

static size_t slot_stride(const fx_plan_t *plan)
{
    /* plan NULL: the largest any plan of this build needs */
    size_t n = offsetof(cache_slot_t, st) + offsetof(setup_t, qf);
    if ((FX_ENABLE_PHONG || FX_GOURAUD_QUAD) &&
        (!plan || (FX_ENABLE_PHONG && plan->uses[FX_SHADE_PHONG]) ||
         (FX_GOURAUD_QUAD && plan->uses[FX_SHADE_GOURAUD])))
        n = sizeof(cache_slot_t);
    return (n + _Alignof(cache_slot_t) - 1) / _Alignof(cache_slot_t) * _Alignof(cache_slot_t);
}

static cache_slot_t *cache_slot(struct fx_raster_cache *c, int i)
{
    return (cache_slot_t *)(void *)((unsigned char *)&c->slot0 + (size_t)i * c->stride);
}

#if FX_ENABLE_PHONG && FX_SHADE_SPAN
_Static_assert(_Alignof(struct vsample) <= _Alignof(cache_slot_t), "the vertex and edge samples follow the slots");

/* The vertex and edge samples' entries the plan needs (plan NULL: the most). */
static int vs_count(const fx_plan_t *plan)
{
    return !plan || plan->uses[FX_SHADE_PHONG] ? VS_N + VE_N : 0;
}
#endif

size_t fx_raster_cache_size(const fx_plan_t *plan)
{
    size_t n = offsetof(fx_raster_cache_t, slot0) + (size_t)FX_SETUP_CACHE * slot_stride(plan);
#if FX_ENABLE_PHONG && FX_SHADE_SPAN
    n += (size_t)vs_count(plan) * sizeof(struct vsample); /* the slots end aligned for it */
#endif
    return n;
}

void fx_raster_cache_init(fx_raster_cache_t *c, const fx_plan_t *plan)
{
    c->stride = slot_stride(plan);
    for (int i = 0; i < FX_SETUP_CACHE; i++)
        c->tag[i] = 0;
    c->vs = NULL;
#if FX_ENABLE_PHONG && FX_SHADE_SPAN
    if (vs_count(plan)) {
        c->vs = (struct vsample *)(void *)cache_slot(c, FX_SETUP_CACHE);
        for (int i = 0; i < VS_N + VE_N; i++)
            c->vs[i].v = NULL;
    }
#endif
}
#else
size_t fx_raster_cache_size(const fx_plan_t *plan)
{
    (void)plan;
    return 0;
}
void fx_raster_cache_init(fx_raster_cache_t *c, const fx_plan_t *plan)
{
    (void)c;
    (void)plan;
}
#endif

/* Rasterize a triangle's rows in the band. With a recorded triangle (tri)
 * of a frame with a set-up cache (f->rcache), unclipped and without
 * shadows: its set-up from the cache when an earlier band left it there,
 * else made (and kept when the triangle continues below this band). */
static void raster_tri(const fx_plan_t *plan, const fx_band_t *band, const fx_vert_t *v0,
                       const fx_vert_t *v1, const fx_vert_t *v2, fx_shading_t shading,
                       const uint8_t rgb[3], const fx_shade_mat_t *mat,
                       const fx_raster_shadow_t *shadow, uint32_t id, const fx_frame_t *f,
                       const fx_tri_t *tri)
{
    const fx_vert_t *v[3] = {v0, v1, v2};
    int swapped;
    int64_t r0, r1, area2;
    setup_t local, *stp = &local;
    struct vsample *vs = NULL;

    area2 = tri_order(v, &swapped);
    if (area2 == 0)
        return;
    tri_rows(v, band, &r0, &r1);
    if (r0 > r1)
        return;
#if FX_SETUP_CACHE
    if (f && f->rcache && tri && !shadow) {
        const uint32_t t = (uint32_t)(tri - f->tris) + 1;
        const int32_t next = band->y0 + band->lines;
        struct fx_raster_cache *rc = f->rcache;
        /* the slot tried first: t's low bits when the slot count is a power
         * of two (the triangles kept at once mostly differ there), then all */
        const int home = (FX_SETUP_CACHE & (FX_SETUP_CACHE - 1)) == 0 ? (int)(t & (FX_SETUP_CACHE - 1)) : 0;
        int i;
        vs = rc->vs; /* (f and tri: an unclipped triangle's own vertices) */
        if (tri->row_min < band->y0) {
            /* begun above this band: perhaps kept */
            i = home;
            if (rc->tag[i] != t)
                for (i = 0; i < FX_SETUP_CACHE && rc->tag[i] != t; i++) {
                }
            if (i < FX_SETUP_CACHE) {
                tri_band(&cache_slot(rc, i)->st, v, band, r0, r1, shading, id);
                if (tri->row_max < next)
                    rc->tag[i] = 0; /* its last band */
                return;
            }
        }
        if (tri->row_max >= next) {
            /* continues below: a slot that is empty or whose triangle ended above this band */
#define FREE_SLOT(i) (rc->tag[i] == 0 || rc->last[i] < band->y0)
            i = home;
            if (!FREE_SLOT(i))
                for (i = 0; i < FX_SETUP_CACHE && !FREE_SLOT(i); i++) {
                }
#undef FREE_SLOT
            if (i < FX_SETUP_CACHE) {
                rc->tag[i] = t;
                rc->last[i] = tri->row_max;
                stp = &cache_slot(rc, i)->st;
            }
        }
    }
#else
    (void)f;
    (void)tri;
#endif
    tri_setup(stp, plan, v, area2, swapped, shading, rgb, mat, shadow, vs);
    stp->lights = f && tri ? f->lights[tri->object] : FX_SHADE_ALL_LIGHTS;
    tri_band(stp, v, band, r0, r1, shading, id);
}

void fx_raster_vertices(const fx_plan_t *plan, const fx_band_t *band, const fx_vert_t *v0,
                        const fx_vert_t *v1, const fx_vert_t *v2, fx_shading_t shading,
                        const uint8_t rgb[3], const fx_shade_mat_t *mat)
{
    /* the rasterizer's 32-bit arithmetic holds inside the guard band
     * (|X|, |Y| < 2^21, fixel/plan.h), where the geometry stage clips the
     * frame's triangles; a triangle beyond it passed here is not drawn */
    const int32_t g = (int32_t)1 << 21;
    const fx_vert_t *const v[3] = {v0, v1, v2};
    /* a pixel format not compiled in: nothing (fx_render refuses it) */
    if ((band->format == FX_FORMAT_RGB888 && !FX_ENABLE_RGB888) ||
        (band->format == FX_FORMAT_RGB565 && !FX_ENABLE_RGB565))
        return;
    for (int i = 0; i < 3; i++)
        if (v[i]->sx <= -g || v[i]->sx >= g || v[i]->sy <= -g || v[i]->sy >= g)
            return;
    raster_tri(plan, band, v0, v1, v2, shading, rgb, mat, NULL, 0, NULL, NULL);
}

void fx_raster_triangle(const fx_frame_t *f, const fx_band_t *band, const fx_tri_t *tri)
{
    const fx_vert_t *a = &f->verts[tri->v[0]], *b = &f->verts[tri->v[1]], *c = &f->verts[tri->v[2]];
    const fx_object_t *obj = &f->scene->objects[tri->object];
    const fx_shade_mat_t *mat = &f->mats[obj->material];
    fx_shading_t shading = (fx_shading_t)tri->shading;

    if (tri->row_max < band->y0 || tri->row_min >= band->y0 + band->lines)
        return;
#if FX_TRACK_IDS
    const uint32_t id = tri->id;
#else
    const uint32_t id = 0;
#endif
    const fx_raster_shadow_t *shadow = NULL;
#if FX_ENABLE_SHADOWS
    fx_raster_shadow_t sh;
    fx_vert_t unshadowed[3];
    int receives = f->plan->nshadow != 0;
    sh.plane = NULL;
    if (FX_ENABLE_PLANE_SHADOWS && receives && f->plan->shadow_plane) {
        /* ground plane: a receiver when its three world positions lie on
         * the plane (gouraud keeps them in attr[3..5], flat and phong in 0..2) */
        const int j = shading == FX_SHADE_GOURAUD ? 3 : 0;
        receives = f->pshadow->active &&
                   fx_pshadow_coplanar(f->pshadow, fx_vec3(a->attr[j], a->attr[j + 1], a->attr[j + 2]),
                                       fx_vec3(b->attr[j], b->attr[j + 1], b->attr[j + 2]),
                                       fx_vec3(c->attr[j], c->attr[j + 1], c->attr[j + 2]));
        sh.plane = f->pshadow;
        if (!receives && shading == FX_SHADE_GOURAUD) {
            /* every light reaches it: the vertex colours without shadows
             * (the rest plus the light's terms, clamped as the lighting
             * clamps them), drawn by the plain span */
            const fx_vert_t *src[3] = {a, b, c};
            for (int i = 0; i < 3; i++) {
                unshadowed[i] = *src[i];
                for (int k = 0; k < 3; k++) {
                    int64_t v = (int64_t)src[i]->attr[k] + src[i]->attr[6 + k];
                    unshadowed[i].attr[k] = (int32_t)(v < 0 ? 0 : v > 65536 ? 65536 : v);
                }
            }
            a = &unshadowed[0], b = &unshadowed[1], c = &unshadowed[2];
        }
    }
    if (receives) {
        sh.maps = f->maps;
        sh.pcf = f->shadow_pcf;
        sh.pbase = band->depth;
        if (FX_ENABLE_FLAT && shading == FX_SHADE_FLAT) {
            /* the illumination of the whole triangle, split by shadow light */
            fx_vec3_t w[3] = {fx_vec3(a->attr[0], a->attr[1], a->attr[2]),
                              fx_vec3(b->attr[0], b->attr[1], b->attr[2]),
                              fx_vec3(c->attr[0], c->attr[1], c->attr[2])};
            fx_geometry_flat_parts(f, obj, w, sh.rest, sh.parts);
        }
        shadow = &sh;
    }
#endif
    if (tri->flags & FX_TRI_CLIP) {
        fx_vert_t poly[FX_CLIP_MAX_VERTS];
        int n = fx_clip_triangle(f->plan, a, b, c, fx_attr_count(shading, f->plan->nshadow), poly);
        for (int i = 1; i + 1 < n; i++)
            raster_tri(f->plan, band, &poly[0], &poly[i], &poly[i + 1], shading, tri->flat_rgb, mat,
                       shadow, id, NULL, NULL);
        return;
    }
    raster_tri(f->plan, band, a, b, c, shading, tri->flat_rgb, mat, shadow, id, f, tri);
}
