#!/bin/sh
# fixel's whole test suite (make test). Each stage reports "N passed, N failed";
# this script adds them up and ends with the total on its last line, exiting
# non-zero on any failure.
#
# Stages: build; unit tests; program tests (fixel-sim, fixel-meshgen,
# fixel-ref/diff, the port layer: tests/port.sh); the unit tests again under ASan+UBSan; the library built
# for Cortex-M0 and M3 with no soft-float routine referenced; the bundled
# scenes under QEMU bit-exact with the host; a matrix of configurations
# (4 sub-pixel bits, 32-bit depth, affine spans, minimal Gouraud, Gouraud
# with shadow buffers, triangle IDs, each optional feature off alone); the
# bad-input corpus (tests/bad/); the library and unit tests built with
# clang; a bounded stress run; the Cortex-M0 arithmetic paths on the
# host (FX_ARMV6M=1) under the sanitizers, their stress frames compared with
# the host paths'. The fuzzers are not
# part of it: .ci/run runs them after it (make fuzz).
set -u
MAKE=${MAKE:-make}
JOBS=${JOBS:--j2}
LOG=build/test-logs
mkdir -p "$LOG"
total_pass=0
total_fail=0

note() { printf '%s\n' "$*"; }

# add_counts NAME LOGFILE: read the stage's last "N passed, N failed" line.
add_counts() {
    _a_line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$2" | tail -n 1)
    if [ -z "$_a_line" ]; then
        note "[$1] no result line (see $2)"
        total_fail=$((total_fail + 1))
        return
    fi
    _a_p=${_a_line%% passed*}
    _a_f=${_a_line#*passed, }
    _a_f=${_a_f%% failed*}
    note "[$1] $_a_line"
    total_pass=$((total_pass + _a_p))
    total_fail=$((total_fail + _a_f))
}

# check NAME CMD...: one pass or one failure.
# (function variables are global in sh: they carry a _c_/_s_ prefix)
check() {
    _c_name=$1
    shift
    if "$@" >"$LOG/$_c_name.log" 2>&1; then
        total_pass=$((total_pass + 1))
        note "[$_c_name] ok"
    else
        total_fail=$((total_fail + 1))
        note "[$_c_name] FAILED (log: $LOG/$_c_name.log)"
        tail -n 20 "$LOG/$_c_name.log"
    fi
}

# stage NAME CMD...: run a command that prints its own counts.
stage() {
    _s_name=$1
    shift
    "$@" >"$LOG/$_s_name.log" 2>&1
    _s_rc=$?
    grep -E '^FAIL' "$LOG/$_s_name.log" | head -n 20
    add_counts "$_s_name" "$LOG/$_s_name.log"
    if [ $_s_rc -ne 0 ] && ! grep -qE '^[0-9]+ passed, [1-9][0-9]* failed' "$LOG/$_s_name.log"; then
        # exited non-zero without counting a failure (crash, sanitizer report)
        total_fail=$((total_fail + 1))
        note "[$_s_name] exited with status $_s_rc"
        tail -n 20 "$LOG/$_s_name.log"
    fi
}

for tool in cc make; do
    command -v $tool >/dev/null 2>&1 || { note "missing $tool: apt-get install build-essential"; exit 1; }
done

# 1. Build everything (warnings are errors here).
check build $MAKE $JOBS B=build CFLAGS="-Werror" all build/fixel-tests
if [ ! -x build/fixel-tests ]; then
    note "0 passed, $((total_fail)) failed"
    exit 1
fi

# 2. Unit tests.
stage unit env FIXEL_TEST_DIR=tests build/fixel-tests

# 3. Program tests.
# (fixel-sim's --ids needs a build that tracks triangle IDs: build/ids)
check ids-build $MAKE $JOBS B=build/ids CPPFLAGS=-DFX_TRACK_IDS=1 build/ids/fixel-sim
stage cli sh tests/cli.sh build/fixel-sim build/ids/fixel-sim
stage meshgen sh tests/meshgen.sh build/fixel-meshgen
stage ref sh tests/ref.sh build
stage bench sh tests/bench.sh build
stage shadowmask sh tests/shadowmask.sh build build/ids
# the port layer: panel tables, simulated panel, Linux port on a fake
# kernel, fixel-sim --panel and fixel-panel command lines
check port-build $MAKE $JOBS B=build CFLAGS="-Werror" build/fixel-port-tests build/fixel-panel \
    build/fixel-panel-fake
stage port env B=build sh tests/port.sh
check port-nofloat sh tests/port-nofloat.sh
stage badinput sh tests/badinput.sh build/fixel-sim build/ids/fixel-sim

# 4. Sanitizers: the unit tests and the simulator built with ASan+UBSan.
check asan-build $MAKE $JOBS B=build/asan SAN=1 build/asan/fixel-tests build/asan/fixel-sim
if [ -x build/asan/fixel-tests ]; then
    stage asan env FIXEL_TEST_DIR=tests ASAN_OPTIONS=detect_leaks=1 \
        UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 build/asan/fixel-tests
    [ -f tests/cli.sh ] && stage asan-cli sh tests/cli.sh build/asan/fixel-sim
    stage asan-badinput sh tests/badinput.sh build/asan/fixel-sim "" png
fi
check asan-port-build $MAKE $JOBS B=build/asan SAN=1 build/asan/fixel-port-tests
[ -x build/asan/fixel-port-tests ] &&
    stage asan-port env FIXEL_TEST_DIR=tests ASAN_OPTIONS=detect_leaks=1 \
        UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 build/asan/fixel-port-tests

# 5. Integer only: the library for Cortex-M0 (and M3) references no soft-float routine.
if command -v arm-none-eabi-gcc >/dev/null 2>&1; then
    for cpu in cortex-m0 cortex-m3; do
        check "softfloat-$cpu" sh tests/softfloat.sh "$cpu"
    done
else
    note "[softfloat] arm-none-eabi-gcc not found: apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi"
    total_fail=$((total_fail + 1))
fi

# 6. Bit-exact everywhere: the bundled scenes compiled into Cortex-M0/M3
#    firmware, run under QEMU, must give fixel-sim's bytes exactly.
stage qemu sh tests/qemu.sh
# the panel firmware: ST7789 driver through the board interface, its bytes
# decoded by the simulated panel inside the firmware under QEMU
stage panelfw env B=build sh tests/panelfw.sh

# 7. Configuration matrix: the unit tests in other configurations (golden
#    images are for the default configuration only, and no-rgb888's
#    RGB565: the golden images truncated to 5/6/5 bits). The default build
#    (stages 1-4) is the full configuration; min-gouraud is Gouraud alone
#    with every optional feature compiled out (the straight runs too, one
#    pixel format, RGB888, the tests' reference format), gouraud-shadows the
#    same plus shadow buffers
#    (README "Build configurations"; tools/bench/configsize.sh measures them).
#    cache1 and nocache keep one triangle set-up between bands or none
#    (FX_SETUP_CACHE), rowstep takes a span's length times a step from
#    32-bit halves as 32-bit targets do (FX_ROW_STEP), nodepthskip tests
#    depth in every band (FX_ENABLE_DEPTH_SKIP=0): their images are the
#    default's, golden images included.
#    Every configuration builds with -Werror, as the default one does. no-NAME is the full configuration
#    with one switch off (FX_ENABLE_NAME=0, no-pcf FX_SHADOW_PCF=0; the
#    names of tools/bench/configsize.sh): the tests of a feature compiled
#    out check that it is refused (fixel/config.h). no-rgb888's tests draw in
#    RGB565, their reference format without RGB888 (TU_FORMAT,
#    tests/testutil.h): hand-computed pixels truncated to 5/6/5 bits, its
#    golden images checked. gquad-nophong draws Gouraud through the
#    colour quadratics (FX_GOURAUD_QUAD, the bench's gquad) without the
#    Phong path they share code with. gtol0 draws Gouraud with the
#    per-pixel reciprocal everywhere (FX_GOURAUD_TOL=0, the bench's gtol0:
#    no straight runs; other images than the golden ones); ptol0 Phong with
#    the span evaluator at every pixel (FX_PHONG_TOL=0, the bench's ptol0:
#    no colour runs).
MIN_GOURAUD="-DFX_ENABLE_FLAT=0 -DFX_ENABLE_PHONG=0 -DFX_ENABLE_PLANE_SHADOWS=0 -DFX_ENABLE_SPOT=0 \
-DFX_ENABLE_SPECULAR=0 -DFX_ENABLE_RGB565=0 -DFX_ENABLE_FRAMESTATE=0 -DFX_GOURAUD_TOL=0"
for cfg in "sub4:-DFX_SUBPIXEL_BITS=4" "depth32:-DFX_DEPTH_BITS=32" "affine:-DFX_PERSPECTIVE=0" \
           "min-gouraud:$MIN_GOURAUD -DFX_ENABLE_SHADOWS=0" "gouraud-shadows:$MIN_GOURAUD" \
           "ids:-DFX_TRACK_IDS=1" "cache1:-DFX_SETUP_CACHE=1" "nocache:-DFX_SETUP_CACHE=0" "rowstep:-DFX_ROW_STEP=1" \
           "nodepthskip:-DFX_ENABLE_DEPTH_SKIP=0" "no-flat:-DFX_ENABLE_FLAT=0" "no-gouraud:-DFX_ENABLE_GOURAUD=0" \
           "no-phong:-DFX_ENABLE_PHONG=0" "no-shadows:-DFX_ENABLE_SHADOWS=0" "no-pcf:-DFX_SHADOW_PCF=0" \
           "no-plane-shadows:-DFX_ENABLE_PLANE_SHADOWS=0" "no-spot:-DFX_ENABLE_SPOT=0" \
           "no-specular:-DFX_ENABLE_SPECULAR=0" "no-rgb888:-DFX_ENABLE_RGB888=0" \
           "no-rgb565:-DFX_ENABLE_RGB565=0" "no-framestate:-DFX_ENABLE_FRAMESTATE=0" \
           "gquad-nophong:-DFX_GOURAUD_QUAD=1 -DFX_ENABLE_PHONG=0" "gtol0:-DFX_GOURAUD_TOL=0" \
           "ptol0:-DFX_PHONG_TOL=0"; do
    name=${cfg%%:*}
    flags=${cfg#*:}
    check "cfg-$name-build" $MAKE $JOBS B=build/cfg-$name CFLAGS="-Werror" CPPFLAGS="$flags" build/cfg-$name/fixel-tests
    [ -x build/cfg-$name/fixel-tests ] &&
        stage "cfg-$name" env FIXEL_TEST_DIR=tests FIXEL_CONFIG="$name" build/cfg-$name/fixel-tests \
            $(case $name in cache1 | nocache | rowstep | nodepthskip | no-rgb888) ;; *) echo "--skip golden" ;; esac)
done

# 8. A second compiler: the library, the simulator and the unit tests built
#    with clang and -Werror, in the default configuration and with triangle
#    IDs (its warnings differ from GCC's, e.g. unused static inline
#    functions), the unit tests run. Skipped, with the line that installs
#    it, where clang is missing (.ci/run installs it before make test).
if command -v clang >/dev/null 2>&1; then
    for cfg in "clang:" "clang-ids:-DFX_TRACK_IDS=1"; do
        name=${cfg%%:*}
        flags=${cfg#*:}
        check "$name-build" $MAKE $JOBS B=build/$name CC=clang CFLAGS="-Werror" CPPFLAGS="$flags" \
            build/$name/fixel-sim build/$name/fixel-tests
        [ -x build/$name/fixel-tests ] &&
            stage "$name" env FIXEL_TEST_DIR=tests FIXEL_CONFIG="$name" build/$name/fixel-tests \
                $(case $name in clang) ;; *) echo "--skip golden" ;; esac)
    done
else
    note "[clang] skipped: clang not found (apt-get install clang)"
fi

# 9. Stress: STRESS_CASES (default 3000) random scenes from seed 1
#    (tests/stress/stress.c, built with ASan+UBSan and triangle IDs); one
#    check, its summary printed here. make stress N=... runs more.
check stress-build $MAKE $JOBS B=build/stress SAN=1 CPPFLAGS=-DFX_TRACK_IDS=1 build/stress/fixel-stress
rm -f build/stress/digest.txt build/armv6m-stress/digest.txt
if [ -x build/stress/fixel-stress ]; then
    check stress build/stress/fixel-stress --cases "${STRESS_CASES:-3000}" --seed 1 --no-progress \
        --out build/stress-fail --digest build/stress/digest.txt
    grep '^stress:' "$LOG/stress.log"
fi

# 10. The Cortex-M0 arithmetic on the host: FX_ARMV6M=1 selects the paths
#     chosen for targets without a 64-bit product or a divide instruction
#     (32-bit products where the ranges allow them, fx_udiv3, ...; the
#     Thumb-1 assembly loops stay Cortex-M0 only: tests/qemu.sh and
#     tests/fw check those). Built with ASan+UBSan: the unit tests, golden
#     images included, and the stress cases, whose frames (return codes,
#     pixels, triangle IDs) must hash the same as the host paths' above:
#     a range assumption that fails on some scene shows as a different
#     frame or a sanitizer report.
check armv6m-build $MAKE $JOBS B=build/armv6m SAN=1 CPPFLAGS="-DFX_ARMV6M=1" build/armv6m/fixel-tests
[ -x build/armv6m/fixel-tests ] &&
    stage armv6m env FIXEL_TEST_DIR=tests ASAN_OPTIONS=detect_leaks=1 \
        UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 build/armv6m/fixel-tests
check armv6m-stress-build $MAKE $JOBS B=build/armv6m-stress SAN=1 CPPFLAGS="-DFX_TRACK_IDS=1 -DFX_ARMV6M=1" \
    build/armv6m-stress/fixel-stress
if [ -x build/armv6m-stress/fixel-stress ]; then
    check armv6m-stress build/armv6m-stress/fixel-stress --cases "${STRESS_CASES:-3000}" --seed 1 \
        --no-progress --out build/stress-fail-armv6m --digest build/armv6m-stress/digest.txt
    # (a digest is written only by a run that finished: a missing one fails)
    check armv6m-stress-same sh -c 'n=$(wc -l <build/stress/digest.txt) &&
        cmp build/stress/digest.txt build/armv6m-stress/digest.txt &&
        echo "the Cortex-M0 arithmetic: $n stress frames the same as the host paths"'
    tail -n 1 "$LOG/armv6m-stress-same.log"
fi

note "$total_pass passed, $total_fail failed"
[ "$total_fail" -eq 0 ]
