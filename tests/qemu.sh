#!/bin/sh
# fixel on Cortex-M, bit for bit (make qemu-check).
#
# 1. fixel-scene2c: deterministic output, warning-free C for the host and
#    arm-none-eabi-gcc, errors (missing scene, bad flag, parse error as
#    FILE:LINE: message) exit 1 and leave no output file.
# 2. Host equivalence: the firmware's main.c built for the host with the
#    compiled-in scene writes the same bytes as fixel-sim rendering the
#    scene file loaded at run time.
# 3. No floating-point routine in any firmware ELF.
# 4. QEMU: every scene x cortex-m0, cortex-m3 (x -O2, -Os; x shading
#    override at -O2) runs on mps2-an385 with -icount shift=0 and writes a
#    frame over semihosting that must be byte-identical to
#    `fixel-sim SCENE -o X.ppm --band 16 [--shading S]`; the frame's
#    instruction count is printed per case. A firmware built with too small
#    a workspace must exit non-zero.
# 5. The Cortex-M arithmetic routines (tests/fw/arith.c: fx_smul64,
#    fx_umul64)
#    equal the compiler's products on QEMU, per CPU.
# 6. The Thumb-1 Gouraud span loops (tests/fw/gspan.c: fx_gspan888 and
#    fx_gspan888c, Cortex-M0) equal a C model of the loop they replace,
#    fx_grun888 (the straight runs' line) a model of run_line, fx_prun888
#    (the Phong colour runs' line) one of phong_draw and fx_qrun888 (the
#    colour quadratics' span) one of span_quad_col_loop.
# One line per case, then "N passed, N failed"; exit status 1 on any failure.
#
# Environment: B (build dir, default build), MAKE, JOBS, QEMU, ARM_CC,
# ARM_NM, QEMU_TIMEOUT (s per run, default 600), QEMU_SCENES (default
# "peer/sphere peer/trio demo dense"), QEMU_SHADINGS (default
# "own flat gouraud phong"; own = each object's), QEMU_OPTS (default
# "O2 Os"; the shading overrides run at O2 only, but for phong on the first
# scene at -Os too), FW_BAND (default 16).
set -u
cd "$(dirname "$0")/.."
B=${B:-build}
# the build directory as an absolute path, for the runs from their own directories
case $B in /*) BABS=$B ;; *) BABS=$(pwd)/$B ;; esac
MAKE=${MAKE:-make}
JOBS=${JOBS:--j$(nproc 2>/dev/null || echo 2)}
QEMU=${QEMU:-qemu-system-arm}
ARM_CC=${ARM_CC:-arm-none-eabi-gcc}
ARM_NM=${ARM_NM:-arm-none-eabi-nm}
TIMEOUT=${QEMU_TIMEOUT:-600}
SCENES=${QEMU_SCENES:-"peer/sphere peer/trio demo dense"}
SHADINGS=${QEMU_SHADINGS:-"own flat gouraud phong"}
OPTS=${QEMU_OPTS:-"O2 Os"}
# the -Os runs: each scene's own shading, the first scene's also phong
# (the size-first Phong loops: no bundled scene draws them in its own
# shading); the reference frames: the shadings and those
FIRST_SCENE=$(echo $SCENES | awk '{print $1}')
os_shadings() { [ "$1" = "$FIRST_SCENE" ] && echo "own phong" || echo own; }
REF_SHADINGS=$SHADINGS
case " $OPTS " in
*" Os "*)
    for sh in own phong; do
        case " $REF_SHADINGS " in *" $sh "*) ;; *) REF_SHADINGS="$REF_SHADINGS $sh" ;; esac
    done
    ;;
esac
BAND=${FW_BAND:-16}
CPUS="cortex-m0 cortex-m3"
QEMU_FLAGS="-M mps2-an385 -cpu cortex-m3 -nographic -semihosting-config enable=on,target=native -icount shift=0,align=off,sleep=off"

pass=0
fail=0
ok() { pass=$((pass + 1)); printf '%s\n' "$*"; }
bad() { fail=$((fail + 1)); printf '%s\n' "$*"; }
finish() {
    printf '%s passed, %s failed\n' "$pass" "$fail"
    [ "$fail" -eq 0 ]
    exit $?
}

# ---- tools -------------------------------------------------------------
need=""
command -v "$QEMU" >/dev/null 2>&1 || need="$need qemu-system-arm"
if ! command -v "$ARM_CC" >/dev/null 2>&1; then
    need="$need gcc-arm-none-eabi libnewlib-arm-none-eabi"
else
    # -print-file-name echoes the bare name when the library is not found
    case $("$ARM_CC" -mcpu=cortex-m0 -mthumb -print-file-name=librdimon_nano.a) in
    /*) ;;
    *) need="$need libnewlib-arm-none-eabi" ;;
    esac
fi
command -v timeout >/dev/null 2>&1 || need="$need coreutils"
if [ -n "$need" ]; then
    echo "qemu: missing tools; install them with:"
    echo "  apt-get install$need"
    echo "0 passed, 1 failed"
    exit 1
fi

T=$(mktemp -d "${TMPDIR:-/tmp}/fixel-qemu.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT INT TERM
LOG=$B/fw/qemu-logs
mkdir -p "$LOG"

# ---- build: host tools, host firmware, Cortex-M firmware ----------------
suffix() { [ "$1" = own ] && echo "" || echo "-$1"; }
shade_flag() { [ "$1" = own ] && echo "" || echo "--shading $1"; }

targets="$B/fixel-sim $B/fixel-scene2c"
for cpu in $CPUS; do # the arithmetic check below links these
    targets="$targets $B/fw/$cpu/libfixel.a $B/fw/$cpu/port/startup.o"
done
# ... and the workspace check the first scene's -O2 Cortex-M0 objects (also
# when QEMU_OPTS has no O2)
targets="$targets $B/fw/cortex-m0/scene/$FIRST_SCENE.o $B/fw/cortex-m0/port/systick.o"
for s in $SCENES; do
    for sh in $SHADINGS; do
        targets="$targets $B/fw/host/$s$(suffix "$sh").elf"
    done
    for cpu in $CPUS; do
        for o in $OPTS; do
            cfg=$cpu
            [ "$o" = Os ] && cfg=$cpu-Os
            if [ "$o" = O2 ]; then
                for sh in $SHADINGS; do
                    targets="$targets $B/fw/$cfg/$s$(suffix "$sh").elf"
                done
            else
                for sh in $(os_shadings "$s"); do
                    targets="$targets $B/fw/$cfg/$s$(suffix "$sh").elf"
                done
            fi
        done
    done
done
if $MAKE $JOBS B="$B" CFLAGS=-Werror ARM_CFLAGS=-Werror FW_BAND="$BAND" ARM_CC="$ARM_CC" \
    $targets >"$LOG/build.log" 2>&1; then
    ok "build      host tools, host firmware, Cortex-M firmware: ok"
else
    bad "build      FAILED (log: $LOG/build.log)"
    tail -n 30 "$LOG/build.log"
    finish
fi
SIM=$B/fixel-sim
S2C=$B/fixel-scene2c

# ---- 1. fixel-scene2c ---------------------------------------------------
# deterministic: two runs, same bytes
d1=$T/det1
d2=$T/det2
mkdir -p "$d1" "$d2"
if $S2C scenes/demo.scene -o "$d1/s.c" --header "$d1/s.h" --depfile "$d1/s.d" &&
    $S2C scenes/demo.scene -o "$d2/s.c" --header "$d2/s.h" --depfile "$d2/s.d" &&
    sed "s|$d2|$d1|g" "$d2/s.d" | cmp -s - "$d1/s.d" &&
    cmp -s "$d1/s.c" "$d2/s.c" && cmp -s "$d1/s.h" "$d2/s.h"; then
    ok "scene2c    deterministic output: ok"
else
    bad "scene2c    deterministic output: DIFFERENT"
fi

# the output compiles without a warning, strictly, for both compilers,
# under another --name
STRICT="-std=c11 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wstrict-prototypes -Wmissing-prototypes -Wdouble-promotion -Werror -Iinclude"
if $S2C scenes/peer/trio.scene -o "$T/trio.c" --header "$T/trio.h" --name my_trio >"$T/s2c.log" 2>&1 &&
    grep -q 'const fx_scene_t my_trio = {' "$T/trio.c" &&
    grep -q '#define MY_TRIO_WIDTH 240' "$T/trio.h" &&
    ${CC:-cc} $STRICT -c "$T/trio.c" -o "$T/trio-host.o" >>"$T/s2c.log" 2>&1 &&
    "$ARM_CC" -mcpu=cortex-m0 -mthumb -O2 $STRICT -c "$T/trio.c" -o "$T/trio-m0.o" >>"$T/s2c.log" 2>&1; then
    ok "scene2c    --name, warning-free for host cc and $ARM_CC: ok"
else
    bad "scene2c    --name, warning-free for host cc and $ARM_CC: FAILED"
    cat "$T/s2c.log"
fi

# two meshes from the same file: the arrays are stored once
mkdir -p "$T/dup"
cp scenes/peer/cube.obj "$T/dup/"
cat >"$T/dup/dup.scene" <<'EOF'
fixel 1
size 32 24
camera eye 0 2 4 target 0 0 0 up 0 1 0 fov 60 near 0.5 far 20
light directional dir 0 -1 -1 diffuse 1 1 1 specular 0 0 0
material m ambient 0.2 0.2 0.2 diffuse 0.8 0.8 0.8 specular 0 0 0 shininess 1
mesh a cube.obj
mesh b cube.obj
object a material m translate -1 0 0
object b material m translate 1 0 0
EOF
if $S2C "$T/dup/dup.scene" -o "$T/dup/dup.c" >/dev/null 2>&1 &&
    [ "$(grep -c 'static const fx_vec3_t fixel_scene_pos_' "$T/dup/dup.c")" = 1 ] &&
    grep -q '\.pos = fixel_scene_pos_0,' "$T/dup/dup.c" &&
    [ "$(grep -c '\.pos = fixel_scene_pos_0,' "$T/dup/dup.c")" = 2 ]; then
    ok "scene2c    identical mesh arrays stored once: ok"
else
    bad "scene2c    identical mesh arrays stored once: FAILED"
fi

# errors: exit 1, message, no output (nor temporary) left behind
s2c_error() { # NAME EXPECTED-STDERR-REGEX ARGS...
    name=$1
    re=$2
    shift 2
    rm -f "$T/err.c" "$T/err.c.tmp" "$T/err.h" "$T/err.h.tmp"
    $S2C "$@" >"$T/err.out" 2>"$T/err.txt"
    rc=$?
    if [ $rc -eq 1 ] && grep -Eq "$re" "$T/err.txt" && [ ! -e "$T/err.c" ] &&
        [ ! -e "$T/err.c.tmp" ] && [ ! -e "$T/err.h" ] && [ ! -e "$T/err.h.tmp" ]; then
        ok "scene2c    $name: exit 1, no output: ok"
    else
        bad "scene2c    $name: FAILED (status $rc: $(head -n 1 "$T/err.txt"))"
    fi
}
printf 'fixel 1\nsize 8 8\ncolour 1 0 0\n' >"$T/bad.scene"
s2c_error "missing scene" "^fixel-scene2c: $T/none.scene: No such file" "$T/none.scene" -o "$T/err.c"
s2c_error "parse error" "^fixel-scene2c: $T/bad.scene:3: " "$T/bad.scene" -o "$T/err.c" --header "$T/err.h"
s2c_error "unknown flag" "unknown option '--frobnicate'" scenes/demo.scene -o "$T/err.c" --frobnicate
s2c_error "bad --name" "not a C identifier" scenes/demo.scene -o "$T/err.c" --name 9lives
s2c_error "no -o" "no output file" scenes/demo.scene
if $S2C --help | grep -q '^usage: fixel-scene2c SCENE -o OUT.c'; then
    ok "scene2c    --help: ok"
else
    bad "scene2c    --help: FAILED"
fi

# ---- reference frames: the scene file loaded at run time ----------------
for s in $SCENES; do
    for sh in $REF_SHADINGS; do
        ref=$T/ref/$s$(suffix "$sh").ppm
        mkdir -p "$(dirname "$ref")"
        # shellcheck disable=SC2046
        $SIM "scenes/$s.scene" -o "$ref" --band "$BAND" -q $(shade_flag "$sh") \
            >"$T/sim.log" 2>&1 || { echo "fixel-sim failed on $s $sh:"; cat "$T/sim.log"; }
    done
done

# ---- 2. host equivalence -------------------------------------------------
for s in $SCENES; do
    for sh in $SHADINGS; do
        name=$s$(suffix "$sh")
        base=$(basename "$name")
        ref=$T/ref/$name.ppm
        dir=$T/host/$name
        mkdir -p "$dir"
        elf=$BABS/fw/host/$name.elf
        (cd "$dir" && "$elf") >"$dir/out.txt" 2>&1
        rc=$?
        if [ $rc -eq 0 ] && [ -f "$ref" ] && cmp -s "$dir/$base.ppm" "$ref"; then
            ok "$(printf 'host       %-12s %-8s compiled-in scene = loaded scene: identical' "$s" "$sh")"
        else
            bad "$(printf 'host       %-12s %-8s compiled-in scene = loaded scene: DIFFERENT (status %s)' "$s" "$sh" "$rc")"
            head -n 5 "$dir/out.txt"
        fi
    done
done

# ---- 3. integer only ------------------------------------------------------
for cfg in cortex-m0 cortex-m3 cortex-m0-Os cortex-m3-Os; do
    elfs=$(ls $B/fw/$cfg/*.elf $B/fw/$cfg/*/*.elf 2>/dev/null)
    [ -n "$elfs" ] || continue
    # shellcheck disable=SC2086
    if out=$(NM=$ARM_NM sh port/cortex-m/check-nofloat.sh $elfs 2>&1); then
        ok "$(printf 'nofloat    %-12s %s ELFs, no floating-point routine: ok' "$cfg" "$(echo $elfs | wc -w)")"
    else
        bad "$(printf 'nofloat    %-12s FAILED' "$cfg")"
        printf '%s\n' "$out"
    fi
done

# ---- 4. QEMU ---------------------------------------------------------------
RESULTS=$B/fw/qemu-results.txt
: >"$RESULTS"
run_case() { # SCENE CPU OPT SHADING
    s=$1 cpu=$2 o=$3 sh=$4
    cfg=$cpu
    [ "$o" = Os ] && cfg=$cpu-Os
    name=$s$(suffix "$sh")
    base=$(basename "$name")
    elf=$BABS/fw/$cfg/$name.elf
    ref=$T/ref/$name.ppm
    dir=$T/qemu/$cfg/$name
    mkdir -p "$dir"
    # shellcheck disable=SC2086
    (cd "$dir" && timeout "$TIMEOUT" "$QEMU" $QEMU_FLAGS -kernel "$elf") \
        >"$dir/out.txt" 2>"$dir/err.txt" </dev/null
    rc=$?
    n=$(sed -n 's/^fixel: frame instructions \([0-9]*\).*/\1/p' "$dir/out.txt")
    [ -n "$n" ] || n="?"
    verdict=DIFFERENT
    if [ $rc -eq 124 ]; then
        verdict="TIMEOUT after ${TIMEOUT}s"
    elif [ $rc -ne 0 ]; then
        verdict="FAILED (exit status $rc)"
    elif [ -f "$dir/$base.ppm" ] && [ -f "$ref" ] && cmp -s "$dir/$base.ppm" "$ref"; then
        verdict=identical
    fi
    line=$(printf 'qemu       %-12s %-9s -%-2s %-8s %12s instructions  %s' "$s" "$cpu" "$o" "$sh" "$n" "$verdict")
    printf '%s\n' "$line" >>"$RESULTS"
    cp "$dir/out.txt" "$LOG/$cfg-$(echo "$name" | tr / _).txt" 2>/dev/null
    if [ "$verdict" = identical ]; then
        ok "$line"
    else
        bad "$line"
        cat "$dir/err.txt" "$dir/out.txt" | head -n 10
    fi
}
for s in $SCENES; do
    for cpu in $CPUS; do
        for o in $OPTS; do
            if [ "$o" = O2 ]; then
                for sh in $SHADINGS; do run_case "$s" "$cpu" "$o" "$sh"; done
            else
                for sh in $(os_shadings "$s"); do run_case "$s" "$cpu" "$o" "$sh"; done
            fi
        done
    done
done

# the arithmetic routines written for Cortex-M (fx_smul64: Thumb-1 on
# ARMv6-M, and fx_umul64) against the compiler's own products, fx_cross64
# against them, fx_floor_divmod against its definition,
# fx_mat4_apply_rows (its Thumb-1 row routine) against fx_mat4_apply, fx_udiv30
# against the division, fx_clz32 against a bit count, fx_pixel_fill
# against fx_pixel_put, fx_quad_persp against its 64-bit value
# (tests/fw/arith.c)
# fw_check NAME SRC CPU PATTERN: SRC (tests/fw) built for CPU against its
# libfixel, run on QEMU; its output must match the grep PATTERN
fw_check() {
    _f_name=$1 _f_src=$2 _f_cpu=$3 _f_want=$4
    _f_d=$T/$(basename "$_f_src" .c)-$_f_cpu
    mkdir -p "$_f_d"
    if "$ARM_CC" -mcpu=$_f_cpu -mthumb -O2 -std=c11 -Wall -Wextra -Werror -Iinclude -Iport/cortex-m \
        -c "$_f_src" -o "$_f_d/t.o" >"$_f_d/link.log" 2>&1 &&
        "$ARM_CC" -mcpu=$_f_cpu -mthumb -nostartfiles -T port/cortex-m/mps2-an385.ld \
            --specs=nano.specs --specs=rdimon.specs -Wl,--gc-sections "$_f_d/t.o" \
            "$B/fw/$_f_cpu/port/startup.o" "$B/fw/$_f_cpu/libfixel.a" -o "$_f_d/t.elf" >>"$_f_d/link.log" 2>&1; then
        # shellcheck disable=SC2086
        (cd "$_f_d" && timeout "$TIMEOUT" "$QEMU" $QEMU_FLAGS -kernel t.elf) >"$_f_d/out.txt" 2>&1
        _f_rc=$?
        if [ $_f_rc -eq 0 ] && grep -q "$_f_want" "$_f_d/out.txt"; then
            ok "qemu       $_f_name $_f_cpu: $(cat "$_f_d/out.txt")"
        else
            bad "qemu       $_f_name $_f_cpu: FAILED (status $_f_rc)"
            head -n 8 "$_f_d/out.txt"
        fi
    else
        bad "qemu       $_f_name $_f_cpu: could not build"
        cat "$_f_d/link.log"
    fi
}
for cfg in $CPUS; do
    fw_check arithmetic tests/fw/arith.c $cfg '^fx_smul64, fx_umul64, fx_mul64_32: [0-9]* products each, 0 differ; fx_cross64, fx_floor_divmod, fx_mat4_apply_rows: 78641 cases, 0 differ; fx_udiv30: 49152 quotients, 0 differ; fx_clz32: 2112 values, 0 differ; fx_pixel_fill: 1288 runs, 0 differ; fx_quad_persp: 5200 nodes, 0 differ$'
done

# the Thumb-1 Gouraud span loops and the runs' line (Cortex-M0 only)
# against C models of the loops they replace (tests/fw/gspan.c)
fw_check "gouraud spans" tests/fw/gspan.c cortex-m0 '^fx_gspan888, fx_gspan888c: 20000 spans each, 0 differ; fx_grun888: 20000 runs, 0 differ; fx_prun888: 20000 runs, 0 differ; fx_qrun888: 20000 spans, 0 differ$'

# a render error (workspace too small) must end QEMU with a non-zero status
first=$FIRST_SCENE
cfg=cortex-m0
small=$T/small
mkdir -p "$small"
if "$ARM_CC" -mcpu=cortex-m0 -mthumb -O2 -std=c11 -Iinclude -Iport/cortex-m -DFX_FW_WORK_BYTES=64 \
    -include "$B/fw/scene/$first.h" -c port/cortex-m/main.c -o "$small/main.o" &&
    "$ARM_CC" -mcpu=cortex-m0 -mthumb -nostartfiles -T port/cortex-m/mps2-an385.ld \
        --specs=nano.specs --specs=rdimon.specs -Wl,--gc-sections "$small/main.o" \
        "$B/fw/$cfg/scene/$first.o" "$B/fw/$cfg/port/startup.o" "$B/fw/$cfg/port/systick.o" \
        "$B/fw/$cfg/libfixel.a" -o "$small/small.elf" >"$small/link.log" 2>&1; then
    # shellcheck disable=SC2086
    (cd "$small" && timeout "$TIMEOUT" "$QEMU" $QEMU_FLAGS -kernel small.elf) >"$small/out.txt" 2>&1
    rc=$?
    if [ $rc -ne 0 ] && [ $rc -ne 124 ] && grep -q 'workspace too small' "$small/out.txt"; then
        ok "qemu       workspace too small: exit status $rc, message: ok"
    else
        bad "qemu       workspace too small: FAILED (status $rc)"
        head -n 5 "$small/out.txt"
    fi
else
    bad "qemu       workspace too small: could not build"
    cat "$small/link.log"
fi

finish
