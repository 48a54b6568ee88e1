/*
 * Test runner: runs every registered test (or those whose name contains
 * an argument), prints failures, ends with "N passed, N failed".
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"

#define MAX_TESTS 1024

struct test_entry {
    const char *name;
    const char *file;
    fx_test_fn fn;
};

static struct test_entry tests[MAX_TESTS];
static int ntests;
static int current_failures;
static const char *current_name;
long fx_test_checks;
const char *fx_test_dir = "tests";

void fx_test_register(const char *name, const char *file, fx_test_fn fn)
{
    if (ntests >= MAX_TESTS) {
        fprintf(stderr, "runner: more than %d tests\n", MAX_TESTS);
        exit(2);
    }
    tests[ntests].name = name;
    tests[ntests].file = file;
    tests[ntests].fn = fn;
    ntests++;
}

void fx_test_fail(const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    current_failures++;
    if (current_failures > 20)
        return; /* one broken loop should not flood the log */
    fprintf(stdout, "FAIL %s (%s:%d): ", current_name, file, line);
    va_start(ap, fmt);
    vfprintf(stdout, fmt, ap);
    va_end(ap);
    fputc('\n', stdout);
}

static int cmp_entry(const void *a, const void *b)
{
    const struct test_entry *x = a, *y = b;
    int c = strcmp(x->file, y->file);
    return c ? c : strcmp(x->name, y->name);
}

int main(int argc, char **argv)
{
    int passed = 0, failed = 0, verbose = 0;
    const char *env = getenv("FIXEL_TEST_DIR");
    if (env && *env)
        fx_test_dir = env;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            printf("usage: %s [-v] [--skip SUBSTRING]... [NAME-SUBSTRING...]\n"
                   "Runs fixel's tests (those whose name contains one of the substrings,\n"
                   "all by default, less those matching a --skip); FIXEL_TEST_DIR names\n"
                   "the tests/ directory.\n",
                   argv[0]);
            return 0;
        }
        if (!strcmp(argv[i], "-v"))
            verbose = 1;
    }
    qsort(tests, (size_t)ntests, sizeof tests[0], cmp_entry);
    for (int t = 0; t < ntests; t++) {
        int selected = 1, wanted = 0, named = 0;
        for (int i = 1; i < argc; i++) {
            if (!strcmp(argv[i], "--skip") && i + 1 < argc) {
                if (strstr(tests[t].name, argv[++i]))
                    selected = 0;
                continue;
            }
            if (argv[i][0] == '-')
                continue;
            named = 1;
            if (strstr(tests[t].name, argv[i]))
                wanted = 1;
        }
        if (!selected || (named && !wanted))
            continue;
        long checks_before = fx_test_checks;
        current_name = tests[t].name;
        current_failures = 0;
        tests[t].fn();
        if (fx_test_checks == checks_before) {
            fprintf(stdout, "FAIL %s: checked nothing\n", current_name);
            current_failures++;
        }
        if (current_failures) {
            failed++;
        } else {
            passed++;
            if (verbose)
                printf("ok   %s\n", current_name);
        }
        fflush(stdout);
    }
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
