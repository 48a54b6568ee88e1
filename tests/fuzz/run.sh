#!/bin/sh
# Runs each libFuzzer harness (build/fuzz/fuzz-scene, -obj, -render) for
# SECONDS (default 60) on a working corpus in build/fuzz/corpus-NAME, seeded
# from tests/fuzz/seeds/. Any crash, leak, sanitizer report or timeout makes
# the harness exit non-zero: its reproducer is kept as build/fuzz/NAME-crash-*
# (run it again with build/fuzz/fuzz-NAME FILE). Prints the executions of each.
#
#   sh tests/fuzz/run.sh [SECONDS [BUILD_DIR]]
#
# The last line is "N passed, N failed" (one per harness).
T=${1:-60}
B=${2:-build/fuzz}
pass=0
fail=0
for name in scene obj render; do
    bin=$B/fuzz-$name
    seeds=tests/fuzz/seeds/$name
    [ "$name" = render ] && seeds=tests/fuzz/seeds/scene
    corpus=$B/corpus-$name
    mkdir -p "$corpus"
    if [ ! -x "$bin" ]; then
        echo "FAIL: $bin not built (make fuzz-build)"
        fail=$((fail + 1))
        continue
    fi
    ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        "$bin" -max_total_time="$T" -timeout=20 -rss_limit_mb=2048 -max_len=8192 \
        -print_final_stats=1 -artifact_prefix="$B/$name-" "$corpus" "$seeds" \
        >"$B/$name.log" 2>&1
    rc=$?
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$B/$name.log" | tail -n 1)
    if [ $rc -eq 0 ]; then
        pass=$((pass + 1))
        echo "fuzz $name: ${runs:-?} executions in ${T} s, no failure"
    else
        fail=$((fail + 1))
        echo "FAIL: fuzz $name (status $rc, log $B/$name.log):"
        grep -E 'ERROR|runtime error|SUMMARY|Test unit written' "$B/$name.log" | head -n 10
    fi
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
