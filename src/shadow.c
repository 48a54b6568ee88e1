/*
 * fixel shadow maps: fitting, an integer depth rasterizer, the per-point
 * test (include/fixel/shadow.h has the conventions and the method).
 *
 * OVERFLOW BUDGET (each bound is restated next to its arithmetic)
 *   view:      |p - eye| saturated to int32 (Q16.16), rot entries <= 2^30:
 *              each product < 2^61, a row sum < 1.5 * 2^62.
 *   tangents:  x / z = x * r * 2^(k - 33) with r = fx_recip_norm(z 2^k) < 2^32
 *              and |x| <= 2^31: |x r| < 2^63.
 *   scales:    m < 2^24 times |x| < 2^39 (clamped where not evident) < 2^63.
 *   raster:    sub-texel coordinates clamped to [-N, 2N] * 2^6, |X| <= 2^16;
 *              depth Q8 <= 2^24; plane numerators < 2^43; the exact depth
 *              numerator z0 * area + nx * dx + ny * dy < 3 * 2^59.
 *   lookup:    normal in light space |n| < 2^16, G <= 2^27, t <= 2^16:
 *              numerators < 2^59; gradients clamped to 2^24 (Q8).
 */
#include <errno.h>
#include <string.h>

#include "fixel/shadow.h"

#define SUB_BITS 6                      /* rasterizer sub-texel bits */
#define SUB_ONE ((int64_t)1 << SUB_BITS)
#define SUB_HALF ((int64_t)1 << (SUB_BITS - 1))
#define Q30 ((int64_t)1 << 30)
#define GRAD_MAX ((int64_t)1 << 24)     /* |g| clamp, LSB Q8 per texel (65536 LSB) */
#define G_MAX ((int64_t)1 << 27)        /* G clamp, LSB Q8 per texel */
#define MIN_SPAN_ORTHO ((int64_t)1 << 10)   /* 2^-6 world units */
#define MIN_SPAN_PERSP ((int64_t)1 << 10)   /* 2^-20 in tangent */
#define MIN_ZN ((int64_t)1 << 8)        /* perspective near plane >= 2^-8 world */
#define NEAR_RATIO 256                  /* fallback near plane zf / 256 */
#define SAT39 ((int64_t)1 << 38)        /* clamp for scale_apply inputs */

_Static_assert(FX_SHADOW_MAX_SIZE * 3 * (1 << SUB_BITS) <= (1 << 17),
               "raster coordinate budget: |X| <= 2^16 after clamping to [-N, 2N]");

/* ------------------------------------------------------------------ */
/* Integer helpers                                                     */

static inline int32_t sat32(int64_t v) { return fx_sat32(v); }

/* round(v / 2^s) half up for any int64 v, s >= 1 (no overflow near the ends) */
static inline int64_t rsh_round(int64_t v, unsigned s)
{
    return fx_asr64(fx_asr64(v, s - 1) + 1, 1);
}

static inline int bitlen64(uint64_t x) { return 64 - fx_clz64(x); }

static inline int64_t clamp64(int64_t v, int64_t lo, int64_t hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

static inline uint64_t abs64(int64_t v) { return v < 0 ? 0u - (uint64_t)v : (uint64_t)v; }

/* floor(n / d), d > 0 */
static int64_t floor_div(int64_t n, int64_t d)
{
    int64_t q = n / d;
    if (n % d != 0 && n < 0)
        q--;
    return q;
}

/* num / den as m * 2^-s, m in [2^23, 2^24) (floor), s >= 0; num, den > 0.
 * Values >= 2^24 saturate to 2^24 - 1 (the fit's minimum spans keep every
 * scale below that). Binary long division: build time only. */
static fx_shadow_scale_t scale_make(uint64_t num, uint64_t den)
{
    fx_shadow_scale_t sc = {0, 0};
    uint64_t q = num / den, r = num % den;
    if (num == 0)
        return sc;
    if (q >= ((uint64_t)1 << 24)) {
        sc.m = (1u << 24) - 1;
        return sc;
    }
    while (q < ((uint64_t)1 << 23) && sc.s < 62) {
        /* r < den < 2^63: 2r fits */
        r <<= 1;
        q <<= 1;
        if (r >= den) {
            r -= den;
            q |= 1;
        }
        sc.s++;
    }
    sc.m = (uint32_t)q;
    return sc;
}

/* round(x * value), |x| < 2^39: |x m| < 2^63 */
static inline int64_t scale_apply(int64_t x, fx_shadow_scale_t sc)
{
    int64_t p = x * (int64_t)sc.m;
    return sc.s ? rsh_round(p, sc.s) : p;
}

/* 256 * a / b for two scales (LSB Q8 per texel from depth and texel scales),
 * clamped to [0, G_MAX]. */
static int32_t scale_ratio_q8(fx_shadow_scale_t a, fx_shadow_scale_t b)
{
    /* a/b = (ma / mb) 2^(sb - sa); (ma << 32) / mb < 2^34 */
    int64_t q, e;
    if (b.m == 0)
        return (int32_t)G_MAX;
    q = (int64_t)(((uint64_t)a.m << 32) / b.m);
    e = 8 + (int64_t)b.s - (int64_t)a.s - 32;
    if (e >= 0) {
        if (e > 30 || q > (G_MAX >> e))
            return (int32_t)G_MAX;
        return (int32_t)(q << e);
    }
    if (e < -62)
        return 0;
    q = rsh_round(q, (unsigned)-e);
    return (int32_t)(q > G_MAX ? G_MAX : q);
}

/* 1 / z for z > 0 as r * 2^(k - 63), r = fx_recip_norm(z 2^k) ~ 2^63 / (z 2^k) */
static inline uint32_t recip_of(int32_t z, unsigned *k)
{
    unsigned s = (unsigned)fx_clz32((uint32_t)z);
    *k = s;
    return fx_recip_norm((uint32_t)z << s);
}

/* x / z in Q2.30 from recip_of(z): x 2^30 / z = x r 2^(k - 33); k <= 31. */
static inline int64_t ratio30(int32_t x, uint32_t r, unsigned k)
{
    return rsh_round((int64_t)x * (int64_t)r, 33u - k);
}

/* Unit vector in Q2.30 of a non-zero int64 vector: scaled so that its
 * largest component is in [2^29, 2^30), S = sum of squares < 3 * 2^60 is
 * shifted by an even 2j into [2^62, 2^64), r = fx_rsqrt_norm(top word)
 * ~ 2^63 / (sqrt(S) 2^j), so w 2^30 / sqrt(S) = w r 2^(j - 33). */
static void unit30(const int64_t v[3], int32_t out[3])
{
    uint64_t mx = 0, S = 0;
    int64_t w[3];
    int b;
    unsigned j;
    uint32_t r;

    for (int i = 0; i < 3; i++)
        if (abs64(v[i]) > mx)
            mx = abs64(v[i]);
    b = bitlen64(mx);
    for (int i = 0; i < 3; i++)
        w[i] = b > 30 ? fx_asr64(v[i], (unsigned)(b - 30)) : v[i] * ((int64_t)1 << (30 - b));
    for (int i = 0; i < 3; i++)
        S += (uint64_t)(w[i] * w[i]);
    j = (unsigned)fx_clz64(S) >> 1;
    r = fx_rsqrt_norm((uint32_t)((S << (2 * j)) >> 32));
    for (int i = 0; i < 3; i++)
        out[i] = (int32_t)rsh_round(w[i] * (int64_t)r, 33u - j);
}

/* ------------------------------------------------------------------ */
/* Light space                                                         */

/* rot = rows (right, up, forward) for a unit forward f (Q2.30). The helper
 * axis is world y, or world z when f is within ~25 degrees of y. */
static void basis(const int32_t f[3], q2_30_t rot[3][3])
{
    int64_t s[3];
    int32_t r[3];
    if (abs64(f[1]) < (uint64_t)(Q30 * 9 / 10)) {
        s[0] = -(int64_t)f[2]; /* f x (0, 1, 0) */
        s[1] = 0;
        s[2] = f[0];
    } else {
        s[0] = f[1]; /* f x (0, 0, 1) */
        s[1] = -(int64_t)f[0];
        s[2] = 0;
    }
    unit30(s, r);
    for (int i = 0; i < 3; i++) {
        rot[0][i] = r[i];
        rot[2][i] = f[i];
    }
    /* up = right x forward: unit, as right is orthogonal to forward */
    rot[1][0] = (int32_t)rsh_round((int64_t)r[1] * f[2] - (int64_t)r[2] * f[1], 30);
    rot[1][1] = (int32_t)rsh_round((int64_t)r[2] * f[0] - (int64_t)r[0] * f[2], 30);
    rot[1][2] = (int32_t)rsh_round((int64_t)r[0] * f[1] - (int64_t)r[1] * f[0], 30);
}

/* v = rot (p - eye), Q16.16, saturated */
static void to_view(const fx_shadow_map_t *sm, fx_vec3_t p, int32_t v[3])
{
    const int32_t d[3] = {sat32((int64_t)p.x - sm->eye.x), sat32((int64_t)p.y - sm->eye.y),
                          sat32((int64_t)p.z - sm->eye.z)};
    for (int j = 0; j < 3; j++) {
        /* each product < 2^61, the sum < 1.5 * 2^62 */
        int64_t acc = (int64_t)sm->rot[j][0] * d[0] + (int64_t)sm->rot[j][1] * d[1] +
                      (int64_t)sm->rot[j][2] * d[2];
        v[j] = sat32(rsh_round(acc, 30));
    }
}

/* A view point in map space. */
typedef struct mpt {
    int64_t a[2];   /* lateral coordinate */
    int64_t t[2];   /* texel coordinates, Q16.16 texels */
    int64_t d;      /* depth, LSB Q16 */
    int32_t t30;    /* perspective zn / v.z in Q2.30 (v.z >= zn: <= 2^30) */
} mpt_t;

/* Map space of a view point; perspective needs v.z > 0. Results for points
 * far outside the map are clamped (never overflow), not meaningful. */
static void to_map(const fx_shadow_map_t *sm, const int32_t v[3], mpt_t *o)
{
    if (sm->ortho) {
        o->a[0] = v[0];
        o->a[1] = v[1];
        o->t30 = (int32_t)Q30;
        o->d = scale_apply((int64_t)v[2] - sm->zn, sm->kz); /* |.| < 2^33 */
    } else {
        unsigned k;
        uint32_t r = recip_of(v[2], &k);
        int64_t t30 = ratio30(sm->zn, r, k);
        o->a[0] = ratio30(v[0], r, k);
        o->a[1] = ratio30(v[1], r, k);
        o->t30 = (int32_t)(t30 > Q30 ? Q30 : t30);
        o->d = scale_apply(clamp64(Q30 - t30, -SAT39, SAT39), sm->kz);
    }
    o->t[0] = scale_apply(clamp64(o->a[0] - sm->a0[0], -SAT39, SAT39), sm->k[0]);
    o->t[1] = scale_apply(clamp64(sm->a1[1] - o->a[1], -SAT39, SAT39), sm->k[1]);
}

/* ------------------------------------------------------------------ */
/* Rasterizer                                                          */

typedef struct rvert {
    int32_t x, y;   /* sub-texel units, 2^-SUB_BITS texel */
    int32_t z;      /* depth, LSB Q8, [0, 0xFFFE * 256] */
} rvert_t;

/* floor(m / d) kept as quotient f and remainder r in [0, d), stepped by
 * a constant numerator increment. */
typedef struct walk {
    int64_t f, r, d, dq, dr;
} walk_t;

static void walk_init(walk_t *w, int64_t m, int64_t d, int64_t step)
{
    w->d = d;
    w->f = floor_div(m, d);
    w->r = m - w->f * d;
    w->dq = floor_div(step, d);
    w->dr = step - w->dq * d;
}

static inline void walk_step(walk_t *w)
{
    w->f += w->dq;
    w->r += w->dr;
    if (w->r >= w->d) {
        w->f++;
        w->r -= w->d;
    }
}

/*
 * Depth of one triangle into the map, nearest wins. Either winding.
 * Texel (i, j) is sampled at X = i S + S/2, Y = j S + S/2 (S = 2^SUB_BITS).
 * With the vertices ordered so that the doubled area
 * (X1 - X0)(Y2 - Y0) - (X2 - X0)(Y1 - Y0) is positive, the edge function of
 * the edge from a to b, E = A X + B Y + C with A = a.y - b.y, B = b.x - a.x,
 * is positive inside; a sample with E == 0 is inside only on a left edge
 * (A > 0) or a top edge (A == 0, B > 0). The depth at a sample is the exact
 * plane value z0 + (nx dx + ny dy) / area, walked as quotient + remainder
 * (no rounding drift, inside the vertices' range by convexity), rounded to
 * the nearest LSB.
 */
static void raster_tri(uint16_t *tex, int n, const rvert_t *p0, const rvert_t *p1,
                       const rvert_t *p2)
{
    const rvert_t *v[3] = {p0, p1, p2};
    int64_t area, nx, ny, ymin, ymax, r0, r1;
    walk_t ew[3];
    int kind[3];
    int64_t hk[3], hstep[3];

    area = ((int64_t)v[1]->x - v[0]->x) * ((int64_t)v[2]->y - v[0]->y) -
           ((int64_t)v[2]->x - v[0]->x) * ((int64_t)v[1]->y - v[0]->y);
    if (area == 0)
        return;
    if (area < 0) {
        const rvert_t *t = v[1];
        v[1] = v[2];
        v[2] = t;
        area = -area;
    }
    ymin = v[0]->y < v[1]->y ? v[0]->y : v[1]->y;
    ymin = v[2]->y < ymin ? v[2]->y : ymin;
    ymax = v[0]->y > v[1]->y ? v[0]->y : v[1]->y;
    ymax = v[2]->y > ymax ? v[2]->y : ymax;
    r0 = -floor_div(-(ymin - SUB_HALF), SUB_ONE); /* first row with Yc >= ymin */
    r1 = floor_div(ymax - SUB_HALF, SUB_ONE);
    if (r0 < 0)
        r0 = 0;
    if (r1 > n - 1)
        r1 = n - 1;
    if (r0 > r1)
        return;

    {
        /* |dz| < 2^24, |dx|, |dy| < 2^17: each product < 2^41 */
        int64_t dz1 = (int64_t)v[1]->z - v[0]->z, dz2 = (int64_t)v[2]->z - v[0]->z;
        int64_t dx1 = (int64_t)v[1]->x - v[0]->x, dy1 = (int64_t)v[1]->y - v[0]->y;
        int64_t dx2 = (int64_t)v[2]->x - v[0]->x, dy2 = (int64_t)v[2]->y - v[0]->y;
        nx = dz1 * dy2 - dz2 * dy1;
        ny = dz2 * dx1 - dz1 * dx2;
    }

    for (int k = 0; k < 3; k++) {
        static const uint8_t next[3] = {1, 2, 0}, prev[3] = {2, 0, 1};
        const rvert_t *a = v[next[k]], *b = v[prev[k]];
        int64_t A = (int64_t)a->y - b->y, B = (int64_t)b->x - a->x;
        int64_t C = -(A * a->x + B * a->y);
        int64_t bias = (A > 0 || (A == 0 && B > 0)) ? 0 : 1;
        int64_t yc = r0 * SUB_ONE + SUB_HALF;
        /* inside: A S i >= R with R = bias - A S/2 - B Yc - C; per row R -= B S */
        int64_t R = bias - A * SUB_HALF - B * yc - C;
        if (A > 0) {
            kind[k] = 1; /* i >= ceil(R / (A S)) */
            walk_init(&ew[k], R + A * SUB_ONE - 1, A * SUB_ONE, -B * SUB_ONE);
        } else if (A < 0) {
            kind[k] = -1; /* i <= floor(-R / (-A S)) */
            walk_init(&ew[k], -R, -A * SUB_ONE, B * SUB_ONE);
        } else {
            kind[k] = 0; /* the row is inside when R <= 0 */
            hk[k] = R;
            hstep[k] = -B * SUB_ONE;
        }
    }

    for (int64_t j = r0; j <= r1; j++) {
        int64_t xl = 0, xr = n - 1;
        int ok = 1;
        for (int k = 0; k < 3; k++) {
            if (kind[k] > 0) {
                if (ew[k].f > xl)
                    xl = ew[k].f;
            } else if (kind[k] < 0) {
                if (ew[k].f < xr)
                    xr = ew[k].f;
            } else if (hk[k] > 0) {
                ok = 0;
            }
        }
        if (ok && xl <= xr) {
            /* (z0 + 1/2 LSB) area + nx dx + ny dy, each term < 2^59 */
            int64_t dx = xl * SUB_ONE + SUB_HALF - v[0]->x;
            int64_t dy = j * SUB_ONE + SUB_HALF - v[0]->y;
            int64_t m = ((int64_t)v[0]->z + 128) * area + nx * dx + ny * dy;
            uint16_t *row = tex + (size_t)j * (size_t)n;
            walk_t zw;
            walk_init(&zw, m, area, nx * SUB_ONE);
            for (int64_t i = xl;; i++) {
                uint16_t d = (uint16_t)(zw.f >> 8); /* in [0, 0xFFFE] by convexity */
                if (d < row[i])
                    row[i] = d;
                if (i == xr)
                    break;
                walk_step(&zw);
            }
        }
        for (int k = 0; k < 3; k++) {
            if (kind[k])
                walk_step(&ew[k]);
            else
                hk[k] += hstep[k];
        }
    }
}

/* View point -> rasterizer vertex (perspective: v.z > 0). */
static rvert_t raster_vert(const fx_shadow_map_t *sm, const int32_t v[3])
{
    mpt_t m;
    rvert_t o;
    const int64_t lo = -(int64_t)sm->size * SUB_ONE, hi = 2 * (int64_t)sm->size * SUB_ONE;
    to_map(sm, v, &m);
    o.x = (int32_t)clamp64(rsh_round(m.t[0], 16 - SUB_BITS), lo, hi);
    o.y = (int32_t)clamp64(rsh_round(m.t[1], 16 - SUB_BITS), lo, hi);
    o.z = (int32_t)clamp64(rsh_round(m.d, 8), 0, (int64_t)0xFFFE * 256);
    return o;
}

/* ------------------------------------------------------------------ */
/* Perspective clipping (fallback frustum only), in view space          */

#define NPLANES 5
#define CLIP_MAX (3 + NPLANES)

/* Signed distance to plane q (>= 0 inside), scale 2^28 per Q16.16 unit:
 * z >= zn, a0 <= x/z < a1 for x and y. |a| <= 4.2 * 2^30, so a/4 * z < 2^61. */
static int64_t plane_dist(const fx_shadow_map_t *sm, const int32_t v[3], int q)
{
    switch (q) {
    case 0:
        return ((int64_t)v[2] - sm->zn) * ((int64_t)1 << 28);
    case 1:
        return (int64_t)v[0] * ((int64_t)1 << 28) - fx_asr64(sm->a0[0], 2) * v[2];
    case 2:
        return fx_asr64(sm->a1[0], 2) * v[2] - (int64_t)v[0] * ((int64_t)1 << 28);
    case 3:
        return (int64_t)v[1] * ((int64_t)1 << 28) - fx_asr64(sm->a0[1], 2) * v[2];
    default:
        return fx_asr64(sm->a1[1], 2) * v[2] - (int64_t)v[1] * ((int64_t)1 << 28);
    }
}

/* Sutherland-Hodgman against the five planes; returns the vertex count. */
static int clip_poly(const fx_shadow_map_t *sm, int32_t poly[CLIP_MAX][3], int cnt)
{
    int32_t tmp[CLIP_MAX][3];
    for (int q = 0; q < NPLANES && cnt >= 3; q++) {
        int m = 0;
        for (int i = 0; i < cnt; i++) {
            const int32_t *a = poly[i], *b = poly[i + 1 < cnt ? i + 1 : 0];
            int64_t da = plane_dist(sm, a, q), db = plane_dist(sm, b, q);
            if (da >= 0 && m < CLIP_MAX)
                memcpy(tmp[m++], a, sizeof tmp[0]);
            if ((da >= 0) != (db >= 0) && m < CLIP_MAX) {
                /* a + (b - a) da / (da - db), da and da - db scaled to
                 * < 2^31 (|da| <= |da - db|): each product < 2^63 */
                int64_t den = da - db;
                int sh = bitlen64(abs64(den)) - 31;
                if (sh > 0) {
                    da = fx_asr64(da, (unsigned)sh);
                    den = fx_asr64(den, (unsigned)sh);
                }
                if (den == 0)
                    den = da < 0 ? -1 : 1;
                for (int c = 0; c < 3; c++)
                    tmp[m][c] = sat32(a[c] + ((int64_t)b[c] - a[c]) * da / den);
                m++;
            }
        }
        cnt = m;
        memcpy(poly, tmp, (size_t)m * sizeof tmp[0]);
    }
    return cnt;
}

/* Draw one caster triangle given its three view-space vertices. */
static void draw_view_tri(const fx_shadow_map_t *sm, int32_t t[3][3])
{
    if (sm->clipped) {
        int out_all[NPLANES] = {0}, any_out = 0;
        for (int q = 0; q < NPLANES; q++) {
            int outs = 0;
            for (int i = 0; i < 3; i++)
                outs += plane_dist(sm, t[i], q) < 0;
            out_all[q] = outs == 3;
            any_out |= outs > 0;
            if (out_all[q])
                return;
        }
        if (any_out) {
            int32_t poly[CLIP_MAX][3];
            rvert_t rv[CLIP_MAX];
            int cnt;
            memcpy(poly, t, 3 * sizeof poly[0]);
            cnt = clip_poly(sm, poly, 3);
            for (int i = 0; i < cnt; i++) {
                if (poly[i][2] < 1)
                    poly[i][2] = 1; /* rounding at the near plane (zn >= 2^8) */
                rv[i] = raster_vert(sm, poly[i]);
            }
            for (int i = 1; i + 1 < cnt; i++)
                raster_tri(sm->texels, sm->size, &rv[0], &rv[i], &rv[i + 1]);
            return;
        }
    }
    {
        rvert_t a = raster_vert(sm, t[0]), b = raster_vert(sm, t[1]), c = raster_vert(sm, t[2]);
        raster_tri(sm->texels, sm->size, &a, &b, &c);
    }
}

/* ------------------------------------------------------------------ */
/* Build                                                               */

size_t fx_shadow_texel_bytes(int n)
{
    if (n < FX_SHADOW_MIN_SIZE || n > FX_SHADOW_MAX_SIZE)
        return 0;
    return (size_t)n * (size_t)n * sizeof(uint16_t);
}

static fx_vec3_t world_vertex(const fx_mat4_t *m, fx_vec3_t p)
{
    fx_vec4_t w = fx_mat4_apply(m, p);
    return fx_vec3(w.x, w.y, w.z);
}

static void object_matrix(const fx_object_t *o, fx_mat4_t *m)
{
    fx_mat4_object(m, o->scale, o->rotate_deg, o->translate);
}

/* Pad [lo, hi] to at least `min` and by one texel of n on each side. */
static void fit_span(int64_t lo, int64_t hi, int64_t min, int n, int64_t *a0, int64_t *a1)
{
    int64_t span = hi - lo, pad;
    if (span < min) {
        lo -= (min - span) / 2;
        hi = lo + min;
        span = min;
    }
    pad = (span + n - 3) / (n - 2); /* ceil(span / (n - 2)) */
    *a0 = lo - pad;
    *a1 = hi + pad;
}

int fx_shadow_build(fx_shadow_map_t *sm, const fx_scene_t *scene, int light, uint16_t *texels,
                    int n)
{
    const fx_light_t *L;
    fx_mat4_t M;
    int64_t bmin[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, bmax[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    int64_t vmin[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, vmax[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    int64_t umin[2] = {INT64_MAX, INT64_MAX}, umax[2] = {INT64_MIN, INT64_MIN};
    int64_t fwd[3];
    int32_t f30[3];
    int casters = 0, behind = 0;

    if (!sm)
        return -EINVAL;
    memset(sm, 0, sizeof *sm);
    if (!scene || !texels || n < FX_SHADOW_MIN_SIZE || n > FX_SHADOW_MAX_SIZE)
        return -EINVAL;
    if (fx_scene_validate(scene) < 0 || light < 0 || light >= scene->nlights)
        return -EINVAL;
    L = &scene->lights[light];
    if (!L->shadow)
        return -EINVAL;

    /* Pass 1: world bounds of the casters' vertices. */
    for (int o = 0; o < scene->nobjects; o++) {
        const fx_object_t *obj = &scene->objects[o];
        const fx_mesh_t *mesh = &scene->meshes[obj->mesh];
        if (!obj->cast)
            continue;
        casters++;
        object_matrix(obj, &M);
        for (uint32_t i = 0; i < mesh->nverts; i++) {
            fx_vec3_t w = world_vertex(&M, mesh->pos[i]);
            const int32_t c[3] = {w.x, w.y, w.z};
            for (int a = 0; a < 3; a++) {
                bmin[a] = c[a] < bmin[a] ? c[a] : bmin[a];
                bmax[a] = c[a] > bmax[a] ? c[a] : bmax[a];
            }
        }
    }
    if (!casters)
        return 1;

    /* Light basis. */
    sm->ortho = L->type == FX_LIGHT_DIRECTIONAL;
    if (sm->ortho) {
        sm->eye = fx_vec3((int32_t)((bmin[0] + bmax[0]) / 2), (int32_t)((bmin[1] + bmax[1]) / 2),
                          (int32_t)((bmin[2] + bmax[2]) / 2));
        fwd[0] = L->dir.x, fwd[1] = L->dir.y, fwd[2] = L->dir.z;
    } else {
        sm->eye = L->pos;
        if (L->type == FX_LIGHT_SPOT) {
            fwd[0] = L->dir.x, fwd[1] = L->dir.y, fwd[2] = L->dir.z;
        } else {
            const int32_t lp[3] = {L->pos.x, L->pos.y, L->pos.z};
            for (int a = 0; a < 3; a++)
                fwd[a] = (bmin[a] + bmax[a]) / 2 - lp[a];
            if (!fwd[0] && !fwd[1] && !fwd[2])
                fwd[1] = -1; /* light at the casters' centre: look down */
        }
    }
    unit30(fwd, f30);
    basis(f30, sm->rot);

    /* Pass 2: the casters in light view space. */
    for (int o = 0; o < scene->nobjects; o++) {
        const fx_object_t *obj = &scene->objects[o];
        const fx_mesh_t *mesh = &scene->meshes[obj->mesh];
        if (!obj->cast)
            continue;
        object_matrix(obj, &M);
        for (uint32_t i = 0; i < mesh->nverts; i++) {
            int32_t v[3];
            to_view(sm, world_vertex(&M, mesh->pos[i]), v);
            for (int a = 0; a < 3; a++) {
                vmin[a] = v[a] < vmin[a] ? v[a] : vmin[a];
                vmax[a] = v[a] > vmax[a] ? v[a] : vmax[a];
            }
            if (!sm->ortho) {
                if (v[2] > 0) {
                    unsigned k;
                    uint32_t r = recip_of(v[2], &k);
                    for (int a = 0; a < 2; a++) {
                        int64_t u = ratio30(v[a], r, k);
                        umin[a] = u < umin[a] ? u : umin[a];
                        umax[a] = u > umax[a] ? u : umax[a];
                    }
                } else {
                    behind = 1;
                }
            }
        }
    }

    if (sm->ortho) {
        int64_t lat, range, zmin = vmin[2], zmax = vmax[2], pad;
        fit_span(vmin[0], vmax[0], MIN_SPAN_ORTHO, n, &sm->a0[0], &sm->a1[0]);
        fit_span(vmin[1], vmax[1], MIN_SPAN_ORTHO, n, &sm->a0[1], &sm->a1[1]);
        lat = sm->a1[0] - sm->a0[0] > sm->a1[1] - sm->a0[1] ? sm->a1[0] - sm->a0[0]
                                                           : sm->a1[1] - sm->a0[1];
        range = zmax - zmin;
        if (range < lat / 64 || range < MIN_SPAN_ORTHO) {
            int64_t want = lat / 64 > MIN_SPAN_ORTHO ? lat / 64 : MIN_SPAN_ORTHO;
            zmin -= (want - range) / 2;
            zmax = zmin + want;
            range = want;
        }
        pad = range / 256 + 1;
        sm->zn = sat32(zmin - pad);
        sm->zf = sat32(zmax + pad);
        sm->kz = scale_make((uint64_t)FX_SHADOW_DEPTH_MAX << 16, (uint64_t)((int64_t)sm->zf - sm->zn));
    } else {
        int64_t zmax = vmax[2], zmin = vmin[2], pad, zf, zn, floor_zn, T, minr, span;
        q2_30_t s30, c30;
        q16_16_t half = Q16_INT(FX_SHADOW_MAX_HALF_FOV);
        if (zmax <= 0) {
            sm->size = 0; /* every caster behind the light: nothing to shadow */
            return 0;
        }
        if (L->type == FX_LIGHT_SPOT && L->cutoff_deg < half)
            half = L->cutoff_deg;
        fx_sincos_deg(half, &s30, &c30);
        T = (int64_t)s30 * Q30 / c30; /* tan(half) in Q2.30, <= 4 * 2^30 */
        pad = (zmax - (zmin > 0 ? zmin : 0)) / 256 + 1;
        zf = zmax + pad;
        floor_zn = zf / NEAR_RATIO > MIN_ZN ? zf / NEAR_RATIO : MIN_ZN;
        if (!behind && zmin - pad >= floor_zn) {
            zn = zmin - pad;
            for (int a = 0; a < 2; a++) {
                if (umin[a] < -T || umax[a] > T)
                    sm->clipped = 1;
                fit_span(umin[a] > -T ? umin[a] : -T, umax[a] < T ? umax[a] : T, MIN_SPAN_PERSP, n,
                         &sm->a0[a], &sm->a1[a]);
            }
        } else {
            zn = floor_zn;
            sm->clipped = 1;
            for (int a = 0; a < 2; a++)
                fit_span(-T, T, MIN_SPAN_PERSP, n, &sm->a0[a], &sm->a1[a]);
        }
        /* depth range >= zf * (lateral tangent span) / 64 and zf / 4096 */
        span = sm->a1[0] - sm->a0[0] > sm->a1[1] - sm->a0[1] ? sm->a1[0] - sm->a0[0]
                                                            : sm->a1[1] - sm->a0[1];
        minr = ((span >> 6) * zf) >> 30; /* zf span / 64, span < 2^33.2: < 2^58.2 */
        if (minr < zf / 4096)
            minr = zf / 4096;
        if (minr < MIN_ZN)
            minr = MIN_ZN;
        if (zf - zn < minr)
            zn = zf - minr;
        if (zn < MIN_ZN) {
            zn = MIN_ZN;
            if (zf - zn < minr)
                zf = zn + minr;
        }
        sm->zn = sat32(zn);
        sm->zf = sat32(zf);
        /* d16 = (2^30 - t30) * 65279 zf / ((zf - zn) 2^14) */
        sm->kz = scale_make((uint64_t)FX_SHADOW_DEPTH_MAX * (uint64_t)sm->zf,
                            (uint64_t)((int64_t)sm->zf - sm->zn) << 14);
    }
    for (int a = 0; a < 2; a++) {
        sm->k[a] = scale_make((uint64_t)n << 16, (uint64_t)(sm->a1[a] - sm->a0[a]));
        sm->g[a] = scale_ratio_q8(sm->kz, sm->k[a]);
    }

    /* Bias. */
    sm->slope_q8 = FX_SHADOW_SLOPE_BIAS;
    sm->normal_q8 = FX_SHADOW_NORMAL_TOL;
    sm->bias_q16 = (int64_t)FX_SHADOW_BIAS_LSB << 16;
    if (scene->shadow_bias_set) {
        int64_t b = scene->shadow_bias > 0 ? scene->shadow_bias : 0;
        if (sm->ortho) {
            sm->bias_q16 = scale_apply(b, sm->kz);
        } else {
            /* d'(z) b = 65279 zf zn / ((zf - zn) z^2) b = kz 2^30 (b / zn) t^2 */
            int64_t x = (b << 30) / sm->zn;
            sm->bias_q16 = clamp64(scale_apply(x < SAT39 ? x : SAT39, sm->kz), 0, (int64_t)1 << 47);
            sm->bias_per_t2 = 1;
        }
    }

    /* Draw. */
    sm->size = n;
    sm->texels = texels;
    sm->light = (uint8_t)light;
    for (size_t i = 0; i < (size_t)n * (size_t)n; i++)
        texels[i] = FX_SHADOW_EMPTY;
    for (int o = 0; o < scene->nobjects; o++) {
        const fx_object_t *obj = &scene->objects[o];
        const fx_mesh_t *mesh = &scene->meshes[obj->mesh];
        if (!obj->cast)
            continue;
        object_matrix(obj, &M);
        for (uint32_t t = 0; t < mesh->ntris; t++) {
            int32_t tv[3][3];
            int front = 1;
            for (int c = 0; c < 3; c++) {
                to_view(sm, world_vertex(&M, mesh->pos[mesh->tris[3 * (size_t)t + c]]), tv[c]);
                front &= tv[c][2] > 0;
            }
            if (!sm->clipped && !sm->ortho && !front)
                continue; /* cannot happen with a tight fit; kept as a guard */
            draw_view_tri(sm, tv);
        }
    }
    return 0;
}

/* ------------------------------------------------------------------ */
/* Lookup                                                              */

/* 1 / den for 0 < den < 2^37, to divide several numerators by: den is
 * normalised into [2^31, 2^32) by a shift sh (applied to each numerator
 * too), r = fx_recip_norm(den 2^sh) ~ 2^63 / (den 2^sh). */
typedef struct rdiv {
    uint64_t d;     /* den */
    uint32_t r;
    int sh;         /* left shift (negative: right) */
} rdiv_t;

static rdiv_t rdiv_init(int64_t den)
{
    rdiv_t q;
    q.d = (uint64_t)den;
    q.sh = 32 - bitlen64(q.d);
    q.r = fx_recip_norm((uint32_t)(q.sh >= 0 ? q.d << q.sh : q.d >> -q.sh));
    return q;
}

/* num / den in LSB Q8 per texel, clamped to +-GRAD_MAX. Past the clamp
 * test |num| < den 2^24, so < 2^56 after the shift, (num >> 25) r < 2^63,
 * and num / den = (num >> 25) r 2^-38 (truncation < 2^-6 of a unit). */
static int64_t rdiv_apply(const rdiv_t *q, int64_t num)
{
    uint64_t un = abs64(num), g;
    if (un >= q->d << 24)
        return num < 0 ? -GRAD_MAX : GRAD_MAX;
    un = q->sh >= 0 ? un << q->sh : un >> -q->sh;
    g = ((un >> 25) * q->r) >> 38;
    return num < 0 ? -(int64_t)g : (int64_t)g;
}

/* The texel (i, j), FX_SHADOW_EMPTY outside the map. */
static inline uint16_t texel_at(const fx_shadow_map_t *sm, int64_t i, int64_t j)
{
    if (i < 0 || j < 0 || i >= sm->size || j >= sm->size)
        return FX_SHADOW_EMPTY;
    return sm->texels[(size_t)j * (size_t)sm->size + (size_t)i];
}

/* 1 when texel value t does not shadow a receiver whose depth extrapolated
 * to the texel's centre is `recv` (LSB Q16), with bias B (LSB Q16). */
static inline int texel_lit(uint16_t t, int64_t recv, int64_t B)
{
    return t == FX_SHADOW_EMPTY || ((int64_t)t << 16) + B >= recv;
}

q16_16_t fx_shadow_lit(const fx_shadow_map_t *sm, fx_vec3_t p, fx_vec3_t n, int pcf)
{
    int32_t v[3], nv[3] = {0, 0, 0};
    mpt_t m;
    int64_t gx = 0, gy = 0, B, den = 0, s, i0, j0, wx = 0, wy = 0, lim;
    uint16_t tex[2][2];
    int nt = 1, any = 0;

    FX_ASSERT(sm != NULL);
    if (!sm || sm->size <= 0 || !sm->texels)
        return Q16_ONE;
    lim = (int64_t)sm->size << 16;
    to_view(sm, p, v);
    if (v[2] < sm->zn)
        return Q16_ONE; /* nearer than every caster, or behind a perspective light */
    to_map(sm, v, &m);
    if (m.a[0] < sm->a0[0] || m.a[0] >= sm->a1[0] || m.a[1] <= sm->a0[1] || m.a[1] > sm->a1[1])
        return Q16_ONE;
    if (m.t[0] < 0 || m.t[1] < 0 || m.t[0] >= lim || m.t[1] >= lim)
        return Q16_ONE;
    s = sm->ortho ? 65536 : fx_asr32(m.t30, 14); /* 1 or zn / v.z, Q16 */

    if (n.x || n.y || n.z) {
        /* n scaled by a power of two to |largest| in [2^14, 2^15), turned into
         * light space with 14-bit rotation entries (32-bit products < 2^29,
         * |nv| < 2^16) */
        uint32_t mx = 0;
        int32_t ns[3] = {n.x, n.y, n.z};
        int b;
        for (int i = 0; i < 3; i++) {
            uint32_t u = ns[i] < 0 ? 0u - (uint32_t)ns[i] : (uint32_t)ns[i];
            mx = u > mx ? u : mx;
        }
        b = 32 - fx_clz32(mx);
        for (int i = 0; i < 3; i++)
            ns[i] = b > 15 ? fx_asr32(ns[i], (unsigned)(b - 15)) : ns[i] * (1 << (15 - b));
        for (int j = 0; j < 3; j++)
            nv[j] = fx_asr32(fx_asr32(sm->rot[j][0], 16) * ns[0] + fx_asr32(sm->rot[j][1], 16) * ns[1] +
                                 fx_asr32(sm->rot[j][2], 16) * ns[2],
                             14);
        if (sm->ortho)
            den = -(int64_t)nv[2];
        else /* -e / z = -(n_x u + n_y w + n_z), in n * 2^16; |u|, |w| < 2^32.1 */
            den = -(fx_asr64((int64_t)nv[0] * m.a[0] + (int64_t)nv[1] * m.a[1], 14) +
                    (int64_t)nv[2] * 65536);
        if (den <= 0)
            return 0; /* the surface faces away from the light */
    }

#if FX_SHADOW_PCF
    if (pcf) {
        /* the 2 x 2 texels whose centres surround t; weights from t - 1/2 */
        int64_t sx = m.t[0] - 32768, sy = m.t[1] - 32768;
        i0 = fx_asr64(sx, 16), j0 = fx_asr64(sy, 16);
        wx = sx - i0 * 65536, wy = sy - j0 * 65536; /* [0, 65536) */
        nt = 2;
    } else
#else
    (void)pcf;
#endif
    {
        i0 = m.t[0] >> 16, j0 = m.t[1] >> 16; /* t >= 0 */
    }
    for (int dj = 0; dj < nt; dj++)
        for (int di = 0; di < nt; di++) {
            tex[dj][di] = texel_at(sm, i0 + di, j0 + dj);
            any |= tex[dj][di] != FX_SHADOW_EMPTY;
        }
    if (!any)
        return Q16_ONE; /* no caster there: no need for the receiver plane */

    if (den > 0) {
        /* G <= 2^27, |nv| < 2^16, s <= 2^16: < 2^59 */
        rdiv_t q = rdiv_init(den);
        int64_t f = sm->ortho ? 1 : s;
        gx = rdiv_apply(&q, (int64_t)sm->g[0] * nv[0] * f);
        gy = rdiv_apply(&q, -(int64_t)sm->g[1] * nv[1] * f);
    }
    B = sm->bias_q16;
    if (sm->bias_per_t2) {
        int64_t t15 = m.t30 >> 15; /* <= 2^15 */
        B = ((B >> 15) * (t15 * t15)) >> 15; /* B <= 2^47: < 2^62 */
    }
    B += (int64_t)sm->slope_q8 * (int64_t)(abs64(gx) + abs64(gy));
    /* normal tolerance: tan(error) * (G_x + G_y) * s, the depth a plane
     * tilted by that error gains over one texel; < 2^8 * 2^28 * 2^16 */
    B += fx_asr64((int64_t)sm->normal_q8 * ((int64_t)sm->g[0] + sm->g[1]) * s, 16);

    {
        int64_t lit[2][2] = {{0, 0}, {0, 0}};
        for (int dj = 0; dj < nt; dj++)
            for (int di = 0; di < nt; di++) {
                /* texel centre - t, Q16 texels -> Q8: in [-256, 256];
                 * |g| <= 2^24: the extrapolation is < 2^33 */
                int64_t ex = fx_asr64((i0 + di) * 65536 + 32768 - m.t[0], 8);
                int64_t ey = fx_asr64((j0 + dj) * 65536 + 32768 - m.t[1], 8);
                lit[dj][di] = texel_lit(tex[dj][di], m.d + gx * ex + gy * ey, B);
            }
        if (nt == 1)
            return lit[0][0] ? Q16_ONE : 0;
        {
            int64_t top = lit[0][0] * (65536 - wx) + lit[0][1] * wx;
            int64_t bot = lit[1][0] * (65536 - wx) + lit[1][1] * wx;
            return (q16_16_t)((top * (65536 - wy) + bot * wy) >> 16);
        }
    }
}
