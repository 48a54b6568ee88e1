/*
 * Geometry stage helpers: the face direction and normal against a double
 * cross product, in the 32-bit range (world coordinates) and beyond it.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "fixel/geometry.h"
#include "harness.h"

static uint64_t rng_s = 0x2545F4914F6CDD1Dull;
static uint32_t rng32(void)
{
    rng_s ^= rng_s << 13;
    rng_s ^= rng_s >> 7;
    rng_s ^= rng_s << 17;
    return (uint32_t)(rng_s >> 32);
}

/* a value with a random bit length up to 31 and a random sign */
static int32_t rnd_coord(void)
{
    int32_t v = (int32_t)(rng32() >> (1 + rng32() % 31));
    return rng32() & 1u ? -v : v;
}

/* fx_geometry_face_dir: parallel to the exact cross product (the scaled
 * one keeps 30 significant bits: within 2^-28 of it relative to its
 * length), its largest component in [2^29, 2^30), zero exactly for a
 * degenerate triangle; fx_geometry_face_normal its normalisation. */
FX_TEST(geometry_face_dir_parallel_to_cross)
{
    long bad = 0, n = 0, big = 0;
    for (int i = 0; i < 200000; i++) {
        fx_vec3_t p[3];
        const int small = i % 2; /* half within the world's 2^29, half anywhere */
        for (int k = 0; k < 3; k++) {
            int32_t c[3];
            for (int j = 0; j < 3; j++)
                c[j] = small ? (int32_t)(rnd_coord() / 4) : rnd_coord();
            p[k] = fx_vec3(c[0], c[1], c[2]);
        }
        if (i % 1000 == 7)
            p[2] = p[0]; /* degenerate */
        const double u[3] = {(double)p[1].x - p[0].x, (double)p[1].y - p[0].y, (double)p[1].z - p[0].z};
        const double w[3] = {(double)p[2].x - p[0].x, (double)p[2].y - p[0].y, (double)p[2].z - p[0].z};
        const double x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
        const double xl = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        const fx_vec3_t d = fx_geometry_face_dir(p[0], p[1], p[2]);
        const fx_vec3_t nn = fx_geometry_face_normal(p[0], p[1], p[2]);
        const fx_vec3_t nd = fx_vec3_normalize(d);
        n++;
        if (nn.x != nd.x || nn.y != nd.y || nn.z != nd.z)
            bad++;
        if (xl == 0) {
            bad += d.x != 0 || d.y != 0 || d.z != 0;
            continue;
        }
        const double dl = sqrt((double)d.x * d.x + (double)d.y * d.y + (double)d.z * d.z);
        /* the sine of the angle between them; the 64-bit path halves the
         * edges first (each coordinate then within 1 of the exact half) */
        const double c[3] = {x[1] * d.z - x[2] * d.y, x[2] * d.x - x[0] * d.z, x[0] * d.y - x[1] * d.x};
        const double s = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) / (xl * dl);
        const double el = fmax(fabs(u[0]), fmax(fabs(u[1]), fmax(fabs(u[2]), fmax(fabs(w[0]), fmax(fabs(w[1]), fabs(w[2]))))));
        big += el > 1073741824.0;
        /* tolerance: 2^-28 for the rounding to 30 bits, plus for edges
         * halved k times (2^k ~ el / 2^30; each component then within 1
         * of u / 2^k) 2^k (|u| + |w|) sqrt(3) / |u x w| < 8 el 2^k / |u x w| */
        const double tol = ldexp(1.0, -28) + (el > 1073741824.0 ? 8.0 * el * (el / 1073741824.0) / xl : 0.0);
        int32_t m = abs(d.x) > abs(d.y) ? abs(d.x) : abs(d.y);
        m = abs(d.z) > m ? abs(d.z) : m;
        if (s > tol || m < (1 << 29) || m >= (1 << 30) || x[0] * d.x + x[1] * d.y + x[2] * d.z <= 0) {
            if (bad++ < 4)
                CHECK_MSG(0, "case %d: sine %.3g, largest component %d", i, s, m);
        }
    }
    CHECK_MSG(bad == 0, "fx_geometry_face_dir: %ld of %ld wrong", bad, n);
    CHECK(big > 1000); /* the 64-bit path was taken */
    /* an exact case: a right triangle in the xy plane, counter-clockwise */
    const fx_vec3_t d = fx_geometry_face_dir(fx_vec3(0, 0, 0), fx_vec3(Q16_ONE, 0, 0), fx_vec3(0, Q16_ONE, 0));
    CHECK_EQ(d.x, 0);
    CHECK_EQ(d.y, 0);
    CHECK_EQ(d.z, 1 << 29);
}
