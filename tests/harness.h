/*
 * fixel's own small test harness.
 *
 * A test is a function declared with FX_TEST(name); it registers itself
 * before main runs. Checks record failures and go on; a test passes when
 * none of its checks failed. The runner (tests/runner.c) prints one line
 * per failure and ends with "N passed, N failed", exiting 1 on any failure.
 *
 *   FX_TEST(fixed_mul_exact) {
 *       CHECK_EQ(fx_mul(Q16_ONE, 5), 5);
 *       CHECK_NEAR(value, expected, 0.5);
 *   }
 *
 * Floating point is allowed in tests (they compare against double).
 */
#ifndef FIXEL_TESTS_HARNESS_H
#define FIXEL_TESTS_HARNESS_H

#include <stdio.h>

typedef void (*fx_test_fn)(void);

void fx_test_register(const char *name, const char *file, fx_test_fn fn);
/* Records a failed check of the running test and prints it. */
void fx_test_fail(const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Number of checks that ran (all tests), to catch tests that check nothing. */
extern long fx_test_checks;

#define FX_TEST(name)                                                          \
    static void name(void);                                                    \
    __attribute__((constructor)) static void name##_register(void)             \
    {                                                                          \
        fx_test_register(#name, __FILE__, name);                               \
    }                                                                          \
    static void name(void)

#define CHECK(cond)                                                            \
    do {                                                                       \
        fx_test_checks++;                                                      \
        if (!(cond))                                                           \
            fx_test_fail(__FILE__, __LINE__, "CHECK(%s)", #cond);              \
    } while (0)

#define CHECK_MSG(cond, ...)                                                   \
    do {                                                                       \
        fx_test_checks++;                                                      \
        if (!(cond))                                                           \
            fx_test_fail(__FILE__, __LINE__, __VA_ARGS__);                     \
    } while (0)

#define CHECK_EQ(a, b)                                                         \
    do {                                                                       \
        long long fx_a_ = (long long)(a), fx_b_ = (long long)(b);              \
        fx_test_checks++;                                                      \
        if (fx_a_ != fx_b_)                                                    \
            fx_test_fail(__FILE__, __LINE__, "%s == %s: %lld != %lld", #a, #b, \
                         fx_a_, fx_b_);                                        \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                  \
    do {                                                                       \
        double fx_a_ = (double)(a), fx_b_ = (double)(b);                       \
        fx_test_checks++;                                                      \
        if (!(fx_a_ - fx_b_ <= (tol) && fx_b_ - fx_a_ <= (tol)))               \
            fx_test_fail(__FILE__, __LINE__, "%s ~ %s: %.9g vs %.9g (tol %g)", \
                         #a, #b, fx_a_, fx_b_, (double)(tol));                 \
    } while (0)

#define CHECK_STR(a, b)                                                        \
    do {                                                                       \
        const char *fx_a_ = (a), *fx_b_ = (b);                                 \
        fx_test_checks++;                                                      \
        if (!fx_a_ || !fx_b_ || strcmp(fx_a_, fx_b_) != 0)                     \
            fx_test_fail(__FILE__, __LINE__, "%s == %s: \"%s\" != \"%s\"", #a, \
                         #b, fx_a_ ? fx_a_ : "(null)", fx_b_ ? fx_b_ : "(null)"); \
    } while (0)

/* Directory of the source tree's tests/ (for data files), set by the runner
 * from FIXEL_TEST_DIR or argv. */
extern const char *fx_test_dir;

#endif /* FIXEL_TESTS_HARNESS_H */
