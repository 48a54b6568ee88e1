/*
 * Tests for src/vecmat.c: vector helpers against exact (128-bit) integer
 * references, matrix identities, and the transforms of SCENE-FORMAT.md
 * (object T*Rz*Ry*Rx*S, gluLookAt, gluPerspective) against the same
 * computation in double, with the bounds of include/fixel/vecmat.h.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fixel/vecmat.h"
#include "harness.h"

static const double PI = 3.14159265358979323846;

/* xorshift64*, fixed seed per test */
static uint64_t rng_s;
static void rng_seed(uint64_t seed) { rng_s = seed ? seed : 1; }
static uint64_t rng64(void)
{
    rng_s ^= rng_s >> 12;
    rng_s ^= rng_s << 25;
    rng_s ^= rng_s >> 27;
    return rng_s * 0x2545F4914F6CDD1Dull;
}
static uint32_t rng32(void) { return (uint32_t)(rng64() >> 32); }
/* any int32, with a random number of significant bits */
static int32_t rng_i32(void)
{
    int32_t v = (int32_t)(rng32() >> (rng32() % 32));
    return (rng32() & 1) ? v : -v - (int32_t)(rng32() & 1);
}
/* uniform double in [lo, hi] as Q16.16 */
static q16_16_t rng_q16(double lo, double hi)
{
    return (q16_16_t)lround((lo + (hi - lo) * (rng32() / 4294967295.0)) * 65536.0);
}
static double dq(q16_16_t v) { return v / 65536.0; }

/* exact reference: round(n / 2^s) half up, saturated to int32 */
typedef __int128 i128;
static int32_t ref_round(i128 n, unsigned s)
{
    i128 d = (i128)1 << s, q;
    n += d / 2;
    q = n / d;
    if (n % d != 0 && n < 0)
        q--;
    return q > INT32_MAX ? INT32_MAX : q < INT32_MIN ? INT32_MIN : (int32_t)q;
}

typedef struct { double m[4][4]; } dmat_t;

static dmat_t dmat_mul(const dmat_t *a, const dmat_t *b)
{
    dmat_t r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += a->m[i][k] * b->m[k][j];
            r.m[i][j] = s;
        }
    return r;
}
static dmat_t dmat_ident(void)
{
    dmat_t r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            r.m[i][j] = i == j;
    return r;
}
static dmat_t dmat_from(const fx_mat4_t *m)
{
    dmat_t r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            r.m[i][j] = dq(m->m[i][j]);
    return r;
}
static dmat_t drot(int axis, double deg)
{
    double t = fmod(deg, 360.0) * PI / 180.0, c = cos(t), s = sin(t);
    dmat_t r = dmat_ident();
    int a = (axis + 1) % 3, b = (axis + 2) % 3;
    r.m[a][a] = c;
    r.m[a][b] = -s;
    r.m[b][a] = s;
    r.m[b][b] = c;
    return r;
}
static fx_mat4_t rand_mat(double lo, double hi)
{
    fx_mat4_t m;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            m.m[i][j] = rng_q16(lo, hi);
    return m;
}

/* ------------------------------------------------------------------ */
/* Vectors                                                             */

FX_TEST(vecmat_vec3_add_sub_scale)
{
    fx_vec3_t a = fx_vec3(1, 2, 3), b = fx_vec3(4, -5, 6);
    CHECK(a.x == 1 && a.y == 2 && a.z == 3);
    fx_vec3_t s = fx_vec3_add(a, b), d = fx_vec3_sub(a, b);
    CHECK(s.x == 5 && s.y == -3 && s.z == 9);
    CHECK(d.x == -3 && d.y == 7 && d.z == -3);
    /* saturated, not wrapped */
    fx_vec3_t big = fx_vec3(INT32_MAX, INT32_MIN, INT32_MIN);
    s = fx_vec3_add(big, fx_vec3(1, -1, INT32_MIN));
    CHECK(s.x == INT32_MAX && s.y == INT32_MIN && s.z == INT32_MIN);
    d = fx_vec3_sub(big, fx_vec3(-1, 1, INT32_MIN));
    CHECK(d.x == INT32_MAX && d.y == INT32_MIN && d.z == 0);
    fx_vec3_t c = fx_vec3_scale(fx_vec3(Q16_INT(2), Q16_INT(-3), Q16_HALF), Q16_INT(3) / 2);
    CHECK(c.x == Q16_INT(3) && c.y == -Q16_INT(9) / 2 && c.z == Q16_INT(3) / 4);
    rng_seed(20);
    int bad = 0;
    for (int k = 0; k < 100000; k++) {
        fx_vec3_t v = fx_vec3(rng_i32(), rng_i32(), rng_i32());
        q16_16_t f = rng_i32();
        fx_vec3_t r = fx_vec3_scale(v, f);
        if (r.x != fx_mul(v.x, f) || r.y != fx_mul(v.y, f) || r.z != fx_mul(v.z, f))
            bad++;
    }
    CHECK_EQ(bad, 0);
}

FX_TEST(vecmat_vec3_dot_cross_exact)
{
    rng_seed(21);
    int bad_dot = 0, bad_cross = 0;
    for (int k = 0; k < 300000; k++) {
        fx_vec3_t a = fx_vec3(rng_i32(), rng_i32(), rng_i32());
        fx_vec3_t b = fx_vec3(rng_i32(), rng_i32(), rng_i32());
        i128 dot = (i128)a.x * b.x + (i128)a.y * b.y + (i128)a.z * b.z;
        if (fx_vec3_dot(a, b) != ref_round(dot, 16))
            bad_dot++;
        fx_vec3_t c = fx_vec3_cross(a, b);
        if (c.x != ref_round((i128)a.y * b.z - (i128)a.z * b.y, 16) ||
            c.y != ref_round((i128)a.z * b.x - (i128)a.x * b.z, 16) ||
            c.z != ref_round((i128)a.x * b.y - (i128)a.y * b.x, 16))
            bad_cross++;
    }
    CHECK_EQ(bad_dot, 0);
    CHECK_EQ(bad_cross, 0);
    /* the extreme sum 3 * 2^62 does not overflow */
    fx_vec3_t m = fx_vec3(INT32_MIN, INT32_MIN, INT32_MIN);
    CHECK_EQ(fx_vec3_dot(m, m), INT32_MAX);
    CHECK_EQ(fx_vec3_dot(m, fx_vec3(INT32_MAX, INT32_MAX, INT32_MAX)), INT32_MIN);
    fx_vec3_t x = fx_vec3(Q16_ONE, 0, 0), y = fx_vec3(0, Q16_ONE, 0);
    fx_vec3_t z = fx_vec3_cross(x, y);
    CHECK(z.x == 0 && z.y == 0 && z.z == Q16_ONE);
    CHECK_EQ(fx_vec3_dot(fx_vec3(Q16_INT(1), Q16_INT(2), Q16_INT(3)),
                         fx_vec3(Q16_INT(4), Q16_INT(-5), Q16_INT(6))),
             Q16_INT(12));
    CHECK_EQ(fx_vec3_dot(fx_vec3(1, 0, 0), fx_vec3(Q16_HALF, 0, 0)), 1); /* 0.5 LSB: half up */
    CHECK_EQ(fx_vec3_dot(fx_vec3(-1, 0, 0), fx_vec3(Q16_HALF, 0, 0)), 0);
}

FX_TEST(vecmat_vec3_length)
{
    rng_seed(22);
    int bad = 0;
    for (int k = 0; k < 300000; k++) {
        fx_vec3_t a = fx_vec3(rng_i32(), rng_i32(), rng_i32());
        unsigned __int128 s = (unsigned __int128)((i128)a.x * a.x + (i128)a.y * a.y +
                                                  (i128)a.z * a.z);
        q16_16_t r = fx_vec3_length(a);
        unsigned __int128 r0 = (unsigned __int128)r, r1 = r0 + 1;
        if (r == INT32_MAX) {
            if (r0 * r0 > s)
                bad++; /* saturated: the root is >= INT32_MAX */
        } else if (!(r0 * r0 <= s && s < r1 * r1)) {
            bad++;
        }
    }
    CHECK_EQ(bad, 0);
    CHECK_EQ(fx_vec3_length(fx_vec3(Q16_INT(3), Q16_INT(4), 0)), Q16_INT(5));
    CHECK_EQ(fx_vec3_length(fx_vec3(0, 0, 0)), 0);
    CHECK_EQ(fx_vec3_length(fx_vec3(INT32_MIN, 0, 0)), INT32_MAX); /* 2^31 saturates */
    CHECK_EQ(fx_vec3_length(fx_vec3(INT32_MIN, INT32_MIN, INT32_MIN)), INT32_MAX);
    CHECK_EQ(fx_vec3_length(fx_vec3(-1, 1, -1)), 1); /* floor(sqrt 3) */
}

#define NORMALIZE_BOUND 0.5001 /* LSB, include/fixel/vecmat.h */

FX_TEST(vecmat_vec3_normalize)
{
    rng_seed(23);
    double worst = 0;
    fx_vec3_t worst_v = {0, 0, 0};
    for (int k = 0; k < 300000; k++) {
        fx_vec3_t a = fx_vec3(rng_i32(), rng_i32(), rng_i32());
        if (k % 3 == 0) /* tiny vectors too */
            a = fx_vec3((int32_t)(rng32() % 9) - 4, (int32_t)(rng32() % 9) - 4,
                        (int32_t)(rng32() % 9) - 4);
        if (a.x == 0 && a.y == 0 && a.z == 0)
            continue;
        long double n = sqrtl((long double)a.x * a.x + (long double)a.y * a.y +
                              (long double)a.z * a.z);
        fx_vec3_t u = fx_vec3_normalize(a);
        const q16_16_t in[3] = {a.x, a.y, a.z}, out[3] = {u.x, u.y, u.z};
        for (int i = 0; i < 3; i++) {
            double e = (double)fabsl(out[i] - in[i] * 65536.0L / n);
            if (e > worst) {
                worst = e;
                worst_v = a;
            }
        }
    }
    CHECK_MSG(worst <= NORMALIZE_BOUND, "fx_vec3_normalize(%d, %d, %d): error %.4f LSB",
              worst_v.x, worst_v.y, worst_v.z, worst);
    fx_vec3_t z = fx_vec3_normalize(fx_vec3(0, 0, 0));
    CHECK(z.x == 0 && z.y == 0 && z.z == 0);
    fx_vec3_t u = fx_vec3_normalize(fx_vec3(5, 0, 0));
    CHECK(u.x == Q16_ONE && u.y == 0 && u.z == 0);
    u = fx_vec3_normalize(fx_vec3(0, INT32_MIN, 0));
    CHECK(u.x == 0 && u.y == -Q16_ONE && u.z == 0);
    u = fx_vec3_normalize(fx_vec3(0, 0, INT32_MAX));
    CHECK(u.z == Q16_ONE);
    u = fx_vec3_normalize(fx_vec3(Q16_INT(3), 0, Q16_INT(-4)));
    CHECK(u.x == Q16_INT(3) / 5 + 1 && u.y == 0 && u.z == -(Q16_INT(4) / 5 + 1));
}

/* ------------------------------------------------------------------ */
/* Matrices                                                            */

FX_TEST(vecmat_mat4_identity_and_mul)
{
    fx_mat4_t id, a, b, c, t;
    fx_mat4_identity(&id);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            CHECK_EQ(id.m[i][j], i == j ? Q16_ONE : 0);
    rng_seed(24);
    int bad_id = 0, bad_exact = 0, bad_alias = 0;
    for (int k = 0; k < 20000; k++) {
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                a.m[i][j] = rng_i32();
                b.m[i][j] = rng_i32();
            }
        fx_mat4_mul(&t, &a, &id); /* M * I = M, I * M = M, exactly */
        if (memcmp(&t, &a, sizeof t))
            bad_id++;
        fx_mat4_mul(&t, &id, &a);
        if (memcmp(&t, &a, sizeof t))
            bad_id++;
        fx_mat4_mul(&c, &a, &b); /* one rounding per entry, saturated */
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                i128 s = 0;
                for (int m = 0; m < 4; m++)
                    s += (i128)a.m[i][m] * b.m[m][j];
                if (c.m[i][j] != ref_round(s, 16))
                    bad_exact++;
            }
        t = a; /* out may alias a or b */
        fx_mat4_mul(&t, &t, &b);
        if (memcmp(&t, &c, sizeof t))
            bad_alias++;
        t = b;
        fx_mat4_mul(&t, &a, &t);
        if (memcmp(&t, &c, sizeof t))
            bad_alias++;
    }
    CHECK_EQ(bad_id, 0);
    CHECK_EQ(bad_exact, 0);
    CHECK_EQ(bad_alias, 0);

    /* associativity within rounding: each side is within
     * 0.5 + 0.5 * sum_k |C_kj| (resp. 0.5 + 0.5 * sum_k |A_ik|) LSB of the
     * exact product of the Q16 inputs */
    double worst = 0;
    for (int k = 0; k < 20000; k++) {
        a = rand_mat(-2, 2);
        b = rand_mat(-2, 2);
        c = rand_mat(-2, 2);
        fx_mat4_t ab, bc, l, r;
        fx_mat4_mul(&ab, &a, &b);
        fx_mat4_mul(&l, &ab, &c);
        fx_mat4_mul(&bc, &b, &c);
        fx_mat4_mul(&r, &a, &bc);
        dmat_t da = dmat_from(&a), db = dmat_from(&b), dc = dmat_from(&c);
        dmat_t dab = dmat_mul(&da, &db), ex = dmat_mul(&dab, &dc);
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double sc = 0, sa = 0;
                for (int m = 0; m < 4; m++) {
                    sc += fabs(dc.m[m][j]);
                    sa += fabs(da.m[i][m]);
                }
                double el = fabs(l.m[i][j] - ex.m[i][j] * 65536) / (0.5 + 0.5 * sc);
                double er = fabs(r.m[i][j] - ex.m[i][j] * 65536) / (0.5 + 0.5 * sa);
                worst = fmax(worst, fmax(el, er));
            }
    }
    CHECK_MSG(worst <= 1.0, "associativity: error %.3f of the rounding bound", worst);
}

FX_TEST(vecmat_translate_scale_rotate)
{
    fx_mat4_t m;
    fx_vec3_t p = fx_vec3(Q16_INT(1), Q16_INT(2), Q16_INT(3));
    fx_mat4_translate(&m, fx_vec3(Q16_INT(10), Q16_INT(-20), Q16_HALF));
    fx_vec4_t q = fx_mat4_apply(&m, p);
    CHECK(q.x == Q16_INT(11) && q.y == Q16_INT(-18) && q.z == Q16_INT(3) + Q16_HALF &&
          q.w == Q16_ONE);
    fx_vec3_t d = fx_mat4_apply_dir(&m, p); /* directions ignore translation */
    CHECK(d.x == p.x && d.y == p.y && d.z == p.z);
    fx_mat4_scale(&m, fx_vec3(Q16_INT(2), Q16_HALF, Q16_INT(-1)));
    q = fx_mat4_apply(&m, p);
    CHECK(q.x == Q16_INT(2) && q.y == Q16_INT(1) && q.z == Q16_INT(-3) && q.w == Q16_ONE);

    const fx_vec3_t X = {Q16_ONE, 0, 0}, Y = {0, Q16_ONE, 0}, Z = {0, 0, Q16_ONE};
    fx_vec3_t r;
    /* right-handed quarter turns: x: y -> z, y: z -> x, z: x -> y (exact) */
    fx_mat4_rotate_x(&m, Q16_INT(90));
    r = fx_mat4_apply_dir(&m, Y);
    CHECK(r.x == 0 && r.y == 0 && r.z == Q16_ONE);
    r = fx_mat4_apply_dir(&m, Z);
    CHECK(r.x == 0 && r.y == -Q16_ONE && r.z == 0);
    fx_mat4_rotate_y(&m, Q16_INT(90));
    r = fx_mat4_apply_dir(&m, Z);
    CHECK(r.x == Q16_ONE && r.y == 0 && r.z == 0);
    r = fx_mat4_apply_dir(&m, X);
    CHECK(r.x == 0 && r.y == 0 && r.z == -Q16_ONE);
    fx_mat4_rotate_z(&m, Q16_INT(90));
    r = fx_mat4_apply_dir(&m, X);
    CHECK(r.x == 0 && r.y == Q16_ONE && r.z == 0);
    r = fx_mat4_apply_dir(&m, Y);
    CHECK(r.x == -Q16_ONE && r.y == 0 && r.z == 0);
    fx_mat4_rotate_z(&m, Q16_INT(-450)); /* -450 = -90 */
    r = fx_mat4_apply_dir(&m, X);
    CHECK(r.x == 0 && r.y == -Q16_ONE && r.z == 0);

    /* zero rotation is the identity; entries within 0.5 LSB (+ the 1 LSB
     * of Q2.30 of sin/cos) of the exact rotation */
    fx_mat4_t id;
    fx_mat4_identity(&id);
    fx_mat4_rotate_x(&m, 0);
    CHECK(!memcmp(&m, &id, sizeof m));
    fx_mat4_rotate_y(&m, Q16_INT(720));
    CHECK(!memcmp(&m, &id, sizeof m));
    rng_seed(25);
    double worst = 0, worst_inv = 0;
    for (int k = 0; k < 30000; k++) {
        q16_16_t deg = rng_i32();
        int axis = (int)(rng32() % 3);
        fx_mat4_t fm, fi, prod;
        void (*rot[3])(fx_mat4_t *, q16_16_t) = {fx_mat4_rotate_x, fx_mat4_rotate_y,
                                                 fx_mat4_rotate_z};
        rot[axis](&fm, deg);
        dmat_t dm = drot(axis, dq(deg));
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++)
                worst = fmax(worst, fabs(fm.m[i][j] - dm.m[i][j] * 65536));
        if (deg != INT32_MIN) { /* R(a) R(-a) = I within 2 LSB */
            rot[axis](&fi, -deg);
            fx_mat4_mul(&prod, &fm, &fi);
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++)
                    worst_inv = fmax(worst_inv, fabs((double)(prod.m[i][j] - id.m[i][j])));
        }
    }
    CHECK_MSG(worst <= 0.5 + 1.0 / 16384, "rotation entry error %.5f LSB", worst);
    CHECK_MSG(worst_inv <= 2, "R(a) R(-a) - I: %.0f LSB", worst_inv);
}

/* T * Rz * Ry * Rx * S in double from the Q16 inputs */
static dmat_t dobject(fx_vec3_t s, fx_vec3_t r, fx_vec3_t t)
{
    dmat_t T = dmat_ident(), S = dmat_ident();
    T.m[0][3] = dq(t.x);
    T.m[1][3] = dq(t.y);
    T.m[2][3] = dq(t.z);
    S.m[0][0] = dq(s.x);
    S.m[1][1] = dq(s.y);
    S.m[2][2] = dq(s.z);
    dmat_t rz = drot(2, dq(r.z)), ry = drot(1, dq(r.y)), rx = drot(0, dq(r.x));
    dmat_t a = dmat_mul(&T, &rz), b = dmat_mul(&a, &ry), c = dmat_mul(&b, &rx);
    return dmat_mul(&c, &S);
}

static fx_vec3_t rand_scale(void)
{
    /* |s| in [1/64, 128], either sign */
    double v = ldexp(1.0 + rng32() / 4294967296.0, (int)(rng32() % 13) - 7);
    return fx_vec3((q16_16_t)lround(v * 65536) * ((rng32() & 1) ? 1 : -1),
                   rng_q16(1.0 / 64, 128), rng_q16(-128, -1.0 / 64));
}

#define OBJECT_BOUND_ABS 0.5
#define OBJECT_BOUND_REL 4.0 /* times |s_j| * 2^-14 LSB */

FX_TEST(vecmat_object_transform)
{
    rng_seed(26);
    double worst = 0, worst_compose = 0, worst_pt = 0;
    for (int k = 0; k < 30000; k++) {
        fx_vec3_t s = rand_scale();
        fx_vec3_t r = fx_vec3(rng_q16(-720, 720), rng_q16(-720, 720), rng_q16(-720, 720));
        fx_vec3_t t = fx_vec3(rng_q16(-1000, 1000), rng_q16(-1000, 1000), rng_q16(-1000, 1000));
        fx_mat4_t m;
        fx_mat4_object(&m, s, r, t);
        dmat_t d = dobject(s, r, t);
        const double sc[4] = {fabs(dq(s.x)), fabs(dq(s.y)), fabs(dq(s.z)), 0};
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double bound = OBJECT_BOUND_ABS + OBJECT_BOUND_REL * sc[j] / 16384;
                worst = fmax(worst, fabs(m.m[i][j] - d.m[i][j] * 65536) / bound);
            }
        /* the same as composing the single transforms, within their roundings */
        fx_mat4_t mt, mz, my, mx, ms, p;
        fx_mat4_translate(&mt, t);
        fx_mat4_rotate_z(&mz, r.z);
        fx_mat4_rotate_y(&my, r.y);
        fx_mat4_rotate_x(&mx, r.x);
        fx_mat4_scale(&ms, s);
        fx_mat4_mul(&p, &mt, &mz);
        fx_mat4_mul(&p, &p, &my);
        fx_mat4_mul(&p, &p, &mx);
        fx_mat4_mul(&p, &p, &ms);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 4; j++)
                worst_compose = fmax(worst_compose,
                                     fabs((double)(p.m[i][j] - m.m[i][j])) / (4 + 4 * sc[j]));
        /* applied to a point */
        fx_vec3_t pt = fx_vec3(rng_q16(-10, 10), rng_q16(-10, 10), rng_q16(-10, 10));
        fx_vec4_t q = fx_mat4_apply(&m, pt);
        const double in[4] = {dq(pt.x), dq(pt.y), dq(pt.z), 1};
        const q16_16_t out[4] = {q.x, q.y, q.z, q.w};
        for (int i = 0; i < 4; i++) {
            double e = 0, tol = 0.5;
            for (int j = 0; j < 4; j++) {
                e += d.m[i][j] * in[j];
                tol += fabs(in[j]) * (OBJECT_BOUND_ABS + OBJECT_BOUND_REL * sc[j] / 16384);
            }
            worst_pt = fmax(worst_pt, fabs(out[i] - e * 65536) / tol);
        }
    }
    CHECK_MSG(worst <= 1.0, "object matrix: error %.3f of its bound", worst);
    CHECK_MSG(worst_compose <= 1.0, "object vs composed: %.3f of the bound", worst_compose);
    CHECK_MSG(worst_pt <= 1.0, "object applied to a point: %.3f of the bound", worst_pt);

    /* exact: quarter turns and integer scales */
    fx_mat4_t m;
    fx_mat4_object(&m, fx_vec3(Q16_INT(2), Q16_INT(3), Q16_INT(4)),
                   fx_vec3(0, 0, Q16_INT(90)), fx_vec3(Q16_INT(1), 0, 0));
    fx_vec4_t q = fx_mat4_apply(&m, fx_vec3(Q16_ONE, 0, 0)); /* x*2 -> y, then +x */
    CHECK(q.x == Q16_INT(1) && q.y == Q16_INT(2) && q.z == 0 && q.w == Q16_ONE);
    fx_mat4_object(&m, fx_vec3(Q16_ONE, Q16_ONE, Q16_ONE), fx_vec3(Q16_INT(90), Q16_INT(90), 0),
                   fx_vec3(0, 0, 0));
    /* Rx first: y -> z; then Ry: z -> x */
    fx_vec3_t v = fx_mat4_apply_dir(&m, fx_vec3(0, Q16_ONE, 0));
    CHECK(v.x == Q16_ONE && v.y == 0 && v.z == 0);
}

#define NORMAL_BOUND_ABS 0.5
#define NORMAL_BOUND_REL 16.0 /* / |s_raw| LSB */

FX_TEST(vecmat_normal_matrix)
{
    rng_seed(27);
    double worst = 0, worst_id = 0;
    for (int k = 0; k < 30000; k++) {
        fx_vec3_t s = rand_scale();
        fx_vec3_t r = fx_vec3(rng_q16(-720, 720), rng_q16(-720, 720), rng_q16(-720, 720));
        fx_mat4_t n, m;
        CHECK_EQ(fx_mat4_normal(&n, s, r), 0);
        fx_mat4_object(&m, s, r, fx_vec3(0, 0, 0));
        /* against R S^-1 in double */
        dmat_t inv = dobject(fx_vec3(1 << 16, 1 << 16, 1 << 16), r, fx_vec3(0, 0, 0));
        const q16_16_t sr[3] = {s.x, s.y, s.z};
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double want = inv.m[i][j] / dq(sr[j]) * 65536;
                double bound = NORMAL_BOUND_ABS + NORMAL_BOUND_REL / fabs((double)sr[j]);
                worst = fmax(worst, fabs(n.m[i][j] - want) / bound);
            }
        for (int i = 0; i < 4; i++) /* rest identity */
            for (int j = 0; j < 4; j++)
                if (i == 3 || j == 3)
                    CHECK_EQ(n.m[i][j], i == j ? Q16_ONE : 0);
        /* N * (upper 3x3 of M)^T = I within the roundings of both */
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double e = 0, tol = 0;
                for (int l = 0; l < 3; l++) {
                    e += dq(n.m[i][l]) * dq(m.m[j][l]);
                    tol += 0.5 * (fabs(dq(n.m[i][l])) + fabs(dq(m.m[j][l]))) / 65536 +
                           1e-9 * fabs(dq(n.m[i][l]) * dq(m.m[j][l]));
                }
                worst_id = fmax(worst_id, fabs(e - (i == j)) / (tol + 1e-12));
            }
    }
    CHECK_MSG(worst <= 1.0, "normal matrix: error %.3f of its bound", worst);
    CHECK_MSG(worst_id <= 1.0, "N * M^T - I: %.3f of the rounding bound", worst_id);

    /* unit scale: the rotation itself (same entries within 1 LSB) */
    fx_mat4_t n, m;
    fx_vec3_t one = fx_vec3(Q16_ONE, Q16_ONE, Q16_ONE), rot = fx_vec3(Q16_INT(10), Q16_INT(20), Q16_INT(30));
    CHECK_EQ(fx_mat4_normal(&n, one, rot), 0);
    fx_mat4_object(&m, one, rot, fx_vec3(0, 0, 0));
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            CHECK_NEAR(n.m[i][j], m.m[i][j], 1);
    /* zero scale components are rejected and leave out untouched */
    fx_mat4_identity(&n);
    n.m[0][0] = 1234;
    fx_mat4_t before = n;
    CHECK_EQ(fx_mat4_normal(&n, fx_vec3(0, Q16_ONE, Q16_ONE), rot), -EINVAL);
    CHECK_EQ(fx_mat4_normal(&n, fx_vec3(Q16_ONE, 0, Q16_ONE), rot), -EINVAL);
    CHECK_EQ(fx_mat4_normal(&n, fx_vec3(Q16_ONE, Q16_ONE, 0), rot), -EINVAL);
    CHECK(!memcmp(&n, &before, sizeof n));
    /* S = diag(2, 1, 1): N scales x by 1/2 */
    CHECK_EQ(fx_mat4_normal(&n, fx_vec3(Q16_INT(2), Q16_ONE, Q16_ONE), fx_vec3(0, 0, 0)), 0);
    CHECK(n.m[0][0] == Q16_HALF && n.m[1][1] == Q16_ONE && n.m[2][2] == Q16_ONE);
}

/* gluLookAt in double */
static dmat_t dlook_at(const double e[3], const double c[3], const double u[3])
{
    double f[3] = {c[0] - e[0], c[1] - e[1], c[2] - e[2]};
    double fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int i = 0; i < 3; i++)
        f[i] /= fl;
    double s[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
    double sl = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (int i = 0; i < 3; i++)
        s[i] /= sl;
    double v[3] = {s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]};
    dmat_t m = dmat_ident();
    for (int j = 0; j < 3; j++) {
        m.m[0][j] = s[j];
        m.m[1][j] = v[j];
        m.m[2][j] = -f[j];
    }
    for (int i = 0; i < 3; i++)
        m.m[i][3] = -(m.m[i][0] * e[0] + m.m[i][1] * e[1] + m.m[i][2] * e[2]);
    return m;
}

FX_TEST(vecmat_look_at)
{
    rng_seed(28);
    double w_rot = 0, w_tr = 0, w_eye = 0, w_tgt = 0, w_up = 0, w_orth = 0;
    int up_bad = 0, n = 0;
    for (int k = 0; k < 30000; k++) {
        fx_vec3_t eye = fx_vec3(rng_q16(-200, 200), rng_q16(-200, 200), rng_q16(-200, 200));
        fx_vec3_t tgt = fx_vec3(rng_q16(-200, 200), rng_q16(-200, 200), rng_q16(-200, 200));
        fx_vec3_t up = fx_vec3(rng_q16(-2, 2), rng_q16(-2, 2), rng_q16(-2, 2));
        double e[3] = {dq(eye.x), dq(eye.y), dq(eye.z)}, c[3] = {dq(tgt.x), dq(tgt.y), dq(tgt.z)};
        double u[3] = {dq(up.x), dq(up.y), dq(up.z)};
        double d[3] = {c[0] - e[0], c[1] - e[1], c[2] - e[2]};
        double dl = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        double ul = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        double cr[3] = {d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0]};
        double sinang = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]) / (dl * ul);
        if (dl < 0.01 || ul < 0.01 || sinang < 0.01)
            continue; /* well-conditioned cameras only; degenerate ones below */
        fx_mat4_t m;
        CHECK_EQ(fx_mat4_look_at(&m, eye, tgt, up), 0);
        n++;
        dmat_t dm = dlook_at(e, c, u);
        /* rotation entries: 0.5 LSB + the Q2.30 basis error amplified by
         * 1/sin(angle(f, up)) for s and v */
        double rot_tol = 0.5 + 4.0 / 16384 / sinang; /* 0.5 + 2^-12 / sin */
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                w_rot = fmax(w_rot, fabs(m.m[i][j] - dm.m[i][j] * 65536) / rot_tol);
        /* translation = -R eye rounded once: within rot_tol * |eye|_1 + 0.5 */
        double e1 = fabs(e[0]) + fabs(e[1]) + fabs(e[2]);
        for (int i = 0; i < 3; i++)
            w_tr = fmax(w_tr, fabs(m.m[i][3] - dm.m[i][3] * 65536) / (rot_tol * e1 + 0.5));
        for (int j = 0; j < 4; j++)
            CHECK_EQ(m.m[3][j], j == 3 ? Q16_ONE : 0);
        /* eye -> origin exactly (the translation is -R eye of the stored R) */
        fx_vec4_t pe = fx_mat4_apply(&m, eye);
        w_eye = fmax(w_eye, fmax(fabs((double)pe.x), fmax(fabs((double)pe.y), fabs((double)pe.z))));
        CHECK_EQ(pe.w, Q16_ONE);
        /* target -> (0, 0, -|target - eye|) */
        fx_vec4_t pt = fx_mat4_apply(&m, tgt);
        double d1 = fabs(d[0]) + fabs(d[1]) + fabs(d[2]);
        double tol = 0.5 * d1 + 1.5 + 4.0 / 16384 * d1 / sinang;
        w_tgt = fmax(w_tgt, fmax(fabs((double)pt.x), fabs((double)pt.y)) / tol);
        w_tgt = fmax(w_tgt, fabs(pt.z + dl * 65536) / tol);
        /* up -> the upper half of the y-z plane (x = 0, y > 0) */
        fx_vec3_t pu = fx_mat4_apply_dir(&m, up);
        w_up = fmax(w_up, fabs((double)pu.x) / (0.5 * (fabs(u[0]) + fabs(u[1]) + fabs(u[2])) + 0.5 +
                                                 4.0 / 16384 / sinang * ul));
        if (pu.y <= 0)
            up_bad++;
        /* orthonormal rows */
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double dot = 0;
                for (int l = 0; l < 3; l++)
                    dot += dq(m.m[i][l]) * dq(m.m[j][l]);
                w_orth = fmax(w_orth, fabs(dot - (i == j)) * 65536 / (4 * rot_tol));
            }
    }
    CHECK(n > 20000);
    CHECK_MSG(w_rot <= 1.0, "look_at rotation: %.3f of the bound", w_rot);
    CHECK_MSG(w_tr <= 1.0, "look_at translation: %.3f of the bound", w_tr);
    CHECK_MSG(w_eye == 0, "look_at: eye maps %.0f LSB from the origin", w_eye);
    CHECK_MSG(w_tgt <= 1.0, "look_at: target off the -z axis by %.3f of the bound", w_tgt);
    CHECK_MSG(w_up <= 1.0, "look_at: up off the y-z plane by %.3f of the bound", w_up);
    CHECK_MSG(w_orth <= 1.0, "look_at rows not orthonormal: %.3f of the bound", w_orth);
    CHECK_EQ(up_bad, 0);

    /* the usual camera, exactly */
    fx_mat4_t m;
    CHECK_EQ(fx_mat4_look_at(&m, fx_vec3(0, 0, Q16_INT(5)), fx_vec3(0, 0, 0),
                             fx_vec3(0, Q16_ONE, 0)), 0);
    fx_mat4_t want;
    fx_mat4_translate(&want, fx_vec3(0, 0, Q16_INT(-5)));
    CHECK(!memcmp(&m, &want, sizeof m));
    /* far apart: target - eye exceeds the Q16.16 range */
    CHECK_EQ(fx_mat4_look_at(&m, fx_vec3(Q16_INT(-30000), 0, 0), fx_vec3(Q16_INT(30000), 0, 0),
                             fx_vec3(0, Q16_ONE, 0)), 0);
    CHECK(m.m[2][0] == -Q16_ONE && m.m[0][2] == Q16_ONE && m.m[1][1] == Q16_ONE);
    CHECK_EQ(m.m[2][3], Q16_INT(-30000));

    /* errors leave out untouched */
    fx_mat4_identity(&m);
    m.m[1][2] = 77;
    fx_mat4_t before = m;
    fx_vec3_t e = fx_vec3(Q16_INT(1), Q16_INT(2), Q16_INT(3));
    CHECK_EQ(fx_mat4_look_at(&m, e, e, fx_vec3(0, Q16_ONE, 0)), -EINVAL);
    CHECK_EQ(fx_mat4_look_at(&m, e, fx_vec3(0, 0, 0), fx_vec3(0, 0, 0)), -EINVAL);
    CHECK_EQ(fx_mat4_look_at(&m, fx_vec3(0, Q16_INT(10), 0), fx_vec3(0, 0, 0),
                             fx_vec3(0, Q16_ONE, 0)), -EINVAL);
    CHECK_EQ(fx_mat4_look_at(&m, fx_vec3(0, Q16_INT(10), 0), fx_vec3(0, 0, 0),
                             fx_vec3(0, -Q16_INT(3), 0)), -EINVAL);
    CHECK_EQ(fx_mat4_look_at(&m, fx_vec3(Q16_INT(1), Q16_INT(1), Q16_INT(1)), fx_vec3(0, 0, 0),
                             fx_vec3(Q16_INT(2), Q16_INT(2), Q16_INT(2))), -EINVAL);
    CHECK_EQ(fx_mat4_look_at(&m, fx_vec3(0, 0, 0), fx_vec3(Q16_INT(7), Q16_INT(-3), Q16_INT(5)),
                             fx_vec3(Q16_INT(-14), Q16_INT(6), Q16_INT(-10))), -EINVAL);
    CHECK(!memcmp(&m, &before, sizeof m));
    /* nearly parallel but resolvable (1e-3 rad) is accepted */
    CHECK_EQ(fx_mat4_look_at(&m, fx_vec3(0, Q16_INT(10), 0), fx_vec3(0, 0, 0),
                             fx_vec3(66, Q16_ONE, 0)), 0);
}

/* gluPerspective in double */
static dmat_t dperspective(double fovy, double aspect, double zn, double zf)
{
    double f = 1.0 / tan(fovy * PI / 360.0);
    dmat_t m;
    memset(&m, 0, sizeof m);
    m.m[0][0] = f / aspect;
    m.m[1][1] = f;
    m.m[2][2] = (zf + zn) / (zn - zf);
    m.m[2][3] = 2 * zf * zn / (zn - zf);
    m.m[3][2] = -1;
    return m;
}

FX_TEST(vecmat_perspective)
{
    static const double fovs[] = {1, 30, 45, 60, 90, 120, 170, 179.5};
    static const int sizes[][2] = {{320, 240}, {640, 480}, {100, 100}, {1, 2048}, {2048, 1},
                                   {200000, 3}, {7, 300000}};
    static const double nf[][2] = {{0.1, 100}, {1, 1000}, {0.01, 30000}, {5, 6}, {0.5, 0.5001}};
    double worst = 0, worst_clip = 0;
    for (size_t a = 0; a < sizeof fovs / sizeof fovs[0]; a++)
        for (size_t b = 0; b < sizeof sizes / sizeof sizes[0]; b++)
            for (size_t c = 0; c < sizeof nf / sizeof nf[0]; c++) {
                q16_16_t fov = (q16_16_t)lround(fovs[a] * 65536);
                q16_16_t zn = (q16_16_t)lround(nf[c][0] * 65536);
                q16_16_t zf = (q16_16_t)lround(nf[c][1] * 65536);
                int w = sizes[b][0], h = sizes[b][1];
                fx_mat4_t m;
                CHECK_EQ(fx_mat4_perspective(&m, fov, w, h, zn, zf), 0);
                dmat_t d = dperspective(dq(fov), (double)w / h, dq(zn), dq(zf));
                /* f = cos/sin of the half angle, each within 1 LSB of Q2.30 */
                double half = dq(fov) * PI / 360.0;
                double rel = (1.0 / cos(half) + 1.0 / sin(half)) / 1073741824.0;
                for (int i = 0; i < 4; i++)
                    for (int j = 0; j < 4; j++) {
                        double want = d.m[i][j] * 65536, tol = 0.5;
                        if ((i == 0 && j == 0) || (i == 1 && j == 1))
                            tol += fabs(want) * rel;
                        if (i == 0 && j == 0 && h >= (1 << 17)) /* f rounded first */
                            tol += 0.5 * h / w;
                        if (want > INT32_MAX)
                            want = INT32_MAX;
                        if (want < INT32_MIN)
                            want = INT32_MIN;
                        worst = fmax(worst, fabs(m.m[i][j] - want) / tol);
                    }
                /* the near and far planes map to z_ndc = -1 and +1: z_clip is
                 * off by 0.5 LSB of m22 times the depth, 0.5 of m23 and the
                 * final rounding; w_clip = depth exactly */
                fx_vec4_t pn = fx_mat4_apply(&m, fx_vec3(0, 0, -zn));
                fx_vec4_t pf = fx_mat4_apply(&m, fx_vec3(0, 0, -zf));
                CHECK(pn.w == zn && pf.w == zf);
                double tn = (0.5 * dq(zn) + 1) / pn.w, tf = (0.5 * dq(zf) + 1) / pf.w;
                worst_clip = fmax(worst_clip, fabs((double)pn.z / pn.w + 1) / tn);
                worst_clip = fmax(worst_clip, fabs((double)pf.z / pf.w - 1) / tf);
            }
    CHECK_MSG(worst <= 1.0, "perspective entries: %.3f of the bound", worst);
    CHECK_MSG(worst_clip <= 1.0, "perspective clip planes: %.3f of the bound", worst_clip);

    fx_mat4_t m;
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(90), 100, 100, Q16_ONE, Q16_INT(3)), 0);
    CHECK(m.m[0][0] == Q16_ONE && m.m[1][1] == Q16_ONE && m.m[2][2] == -Q16_INT(2) &&
          m.m[2][3] == -Q16_INT(3) && m.m[3][2] == -Q16_ONE && m.m[3][3] == 0);
    /* invalid arguments, out untouched */
    fx_mat4_identity(&m);
    fx_mat4_t before = m;
    CHECK_EQ(fx_mat4_perspective(&m, 0, 10, 10, Q16_ONE, Q16_INT(10)), -EINVAL);
    CHECK_EQ(fx_mat4_perspective(&m, -Q16_ONE, 10, 10, Q16_ONE, Q16_INT(10)), -EINVAL);
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(180), 10, 10, Q16_ONE, Q16_INT(10)), -EINVAL);
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(200), 10, 10, Q16_ONE, Q16_INT(10)), -EINVAL);
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(60), 0, 10, Q16_ONE, Q16_INT(10)), -EINVAL);
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(60), 10, 0, Q16_ONE, Q16_INT(10)), -EINVAL);
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(60), -4, 10, Q16_ONE, Q16_INT(10)), -EINVAL);
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(60), 10, 10, 0, Q16_INT(10)), -EINVAL);
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(60), 10, 10, -Q16_ONE, Q16_INT(10)), -EINVAL);
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(60), 10, 10, Q16_ONE, Q16_ONE), -EINVAL);
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(60), 10, 10, Q16_INT(2), Q16_ONE), -EINVAL);
    CHECK(!memcmp(&m, &before, sizeof m));
    /* extremes are valid and saturate instead of overflowing */
    CHECK_EQ(fx_mat4_perspective(&m, 1, INT32_MAX, 1, 1, INT32_MAX), 0);
    CHECK_EQ(m.m[1][1], INT32_MAX);
    CHECK_EQ(fx_mat4_perspective(&m, Q16_INT(180) - 1, 1, INT32_MAX, INT32_MAX - 1, INT32_MAX), 0);
    CHECK_EQ(m.m[2][2], INT32_MIN);
}

FX_TEST(vecmat_apply_exact)
{
    rng_seed(29);
    int bad = 0;
    for (int k = 0; k < 100000; k++) {
        fx_mat4_t m;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++)
                m.m[i][j] = rng_i32();
        fx_vec3_t p = fx_vec3(rng_i32(), rng_i32(), rng_i32());
        fx_vec4_t q = fx_mat4_apply(&m, p);
        fx_vec3_t d = fx_mat4_apply_dir(&m, p);
        const q16_16_t qo[4] = {q.x, q.y, q.z, q.w}, dout[3] = {d.x, d.y, d.z};
        for (int i = 0; i < 4; i++) {
            i128 s = (i128)m.m[i][0] * p.x + (i128)m.m[i][1] * p.y + (i128)m.m[i][2] * p.z;
            if (qo[i] != ref_round(s + (i128)m.m[i][3] * 65536, 16))
                bad++;
            if (i < 3 && dout[i] != ref_round(s, 16))
                bad++;
        }
    }
    CHECK_EQ(bad, 0);
}

/* fx_mat4_apply_world gives fx_mat4_apply's bits: any int32 matrix entries
 * (saturating rows among them), points within the world bound 2^29 (its
 * one-sum path, the ends included) and beyond it (its fallback). */
/* Case it of the tests below: any int32 matrix entries; a point within
 * the world bound 2^29, at its ends, or anywhere (one case in four each). */
static fx_vec3_t apply_case(int it, fx_mat4_t *m)
{
    const int32_t lim = (int32_t)1 << 29;
    int32_t c[3];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            m->m[i][j] = rng_i32();
    for (int k = 0; k < 3; k++) {
        int32_t v = rng_i32();
        c[k] = it % 4 == 3 ? v : it % 4 == 2 ? (rng32() & 1 ? lim : -lim) : v % (lim + 1);
    }
    return fx_vec3(c[0], c[1], c[2]);
}

FX_TEST(vecmat_apply_world_equals_apply)
{
    int bad = 0;
    for (int it = 0; it < 200000; it++) {
        fx_mat4_t m;
        fx_vec3_t p = apply_case(it, &m);
        fx_vec4_t a = fx_mat4_apply(&m, p), b = fx_mat4_apply_world(&m, p);
        bad += a.x != b.x || a.y != b.y || a.z != b.z || a.w != b.w;
    }
    CHECK_EQ(bad, 0);
}

/* fx_mat4_apply_rows gives fx_mat4_apply's bits on the rows it is asked
 * for and 0 on the others, inside and beyond the world. */
FX_TEST(vecmat_apply_rows_equals_apply)
{
    int bad = 0;
    for (int it = 0; it < 100000; it++) {
        fx_mat4_t m;
        fx_vec3_t p = apply_case(it, &m);
        const unsigned rows = (unsigned)(it >> 2) & 15u;
        fx_vec4_t a = fx_mat4_apply(&m, p), b = fx_mat4_apply_rows(&m, p, rows);
        bad += b.x != (rows & 1u ? a.x : 0) || b.y != (rows & 2u ? a.y : 0) || b.z != (rows & 4u ? a.z : 0) ||
               b.w != (rows & 8u ? a.w : 0);
    }
    CHECK_EQ(bad, 0);
}

/* fx_mat4_move_point and fx_mat4_apply_dir for matrices whose upper 3x3 is
 * the identity give fx_mat4_apply's bits (saturation included) and v. */
FX_TEST(vecmat_translate_equals_apply)
{
    int bad = 0, dirs = 0, flagged = 0;
    for (int it = 0; it < 100000; it++) {
        fx_mat4_t m;
        fx_vec3_t p = apply_case(it, &m);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                m.m[i][j] = i == j ? Q16_ONE : 0;
        if (it % 5 == 0) /* off by one in one entry: not a translation */
            m.m[it % 3][(it / 3) % 3] += 1;
        const int is_t = fx_mat4_is_translation(&m);
        flagged += is_t;
        if (it % 5 == 0) {
            bad += is_t;
            continue;
        }
        fx_vec4_t a = fx_mat4_apply(&m, p);
        fx_vec3_t b = fx_mat4_move_point(&m, p), d = fx_mat4_apply_dir(&m, p);
        bad += !is_t || a.x != b.x || a.y != b.y || a.z != b.z;
        dirs += d.x != p.x || d.y != p.y || d.z != p.z;
    }
    CHECK_EQ(bad, 0);
    CHECK_EQ(dirs, 0);
    CHECK_EQ(flagged, 80000);
}
