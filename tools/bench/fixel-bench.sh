#!/bin/sh
# fixel-bench: instructions per frame against error, for every bundled
# benchmark scene x configuration x shading mode (make bench).
#
#   build/fixel-bench [--quick] [--scenes "peer/sphere dense"] [--configs "default sub4"]
#                     [--jobs N] [--out DIR] [--dry-run]
#
# Run from the top of the fixel source tree. For each row it measures
#   host_ir      instructions of fx_render on the host: valgrind callgrind with
#                --toggle-collect=fx_render, and --toggle-collect=flush_band
#                too, which switches counting off inside the simulator's flush
#                callback (the panel), as the firmware's count leaves it out;
#   m0_insn, m3_insn   the port/cortex-m firmware (-O2) on QEMU mps2-an385
#                with -icount shift=0: "fixel: frame instructions N";
#   ram_bytes    fixel-sim --stats: line buffer + depth band + workspace, for
#                the row's band height and shading mode; m0_ram_bytes the same with the
#                workspace the M0 firmware reports it needs;
#   code_bytes   text + data of the Cortex-M0 -Os firmware minus the scene's
#                data; fixel_code_bytes only the sections from libfixel.a in
#                its link map;
#   psnr_db, max_err, pct_le1, pct_le2   fixel-diff against fixel-ref over
#                the same-coverage pixels (triangle IDs from both renderers;
#                the IDs come from a -DFX_TRACK_IDS=1 twin of the build, the
#                instructions from the build without);
#   coverage_diff_pct   share of pixels whose triangle ID differs;
#   shadow_agree_pct    on the shadow scenes: the share of receiver pixels
#                that fixel (fixel-sim --shadow-mask, ID build) and
#                fixel-ref's exact ray cast both call lit or both shadowed.
# The shadow scenes (scenes/shadow) have their own configurations: shadow
# buffers of N = 16, 32, 64, 128 texels with and without the 2 x 2 PCF
# (nN, nN-pcf; fixel-sim --shadow-size N [--pcf], firmware
# FX_FW_SHADOW_SIZE, FX_FW_PCF), the ground plane as the scene has it
# (default) and the cost without shadows (noshadow: --no-shadows,
# FX_FW_NO_SHADOWS); the other configurations run on the other scenes.
# A tool that is missing (valgrind, qemu-system-arm, arm-none-eabi-gcc) is
# reported with the apt-get line that installs it and its columns stay
# empty; so do the columns of anything that failed, with the reason in the
# report's notes. Nothing is guessed.
#
# Every configuration is built in its own directory, $OUT/cfg-NAME (and
# $OUT/cfg-NAME-ids), with the top-level Makefile and port/cortex-m/firmware.mk.
# Output: $OUT/results.csv, $OUT/report.md, $OUT/SCENE.svg (fixel-benchplot),
# logs in $OUT/log, per-row files in $OUT/run. Progress goes to stderr, the
# targets table to stdout. Exit status: 0 when the results were written
# (targets met or not), 1 when the benchmark could not run, 2 usage error.
#
# Environment: B (the build directory of the host tools, default build),
# MAKE, FIXEL_CC, FIXEL_CFLAGS, FIXEL_CPPFLAGS (passed on to every build;
# FIXEL_CPPFLAGS comes before the configuration's -D options), ARM_CC,
# ARM_SIZE, QEMU, VALGRIND.
set -u

ME=fixel-bench
ALL_SCENES="peer/sphere peer/trio demo dense shadow/spot shadow/point shadow/grazing shadow/plane"
SHADOW_CONFIGS="n16 n32 n64 n128 n16-pcf n32-pcf n64-pcf n128-pcf"
ALL_CONFIGS="default sub4 affine depth32 sub4-depth32 band1 bandfull general run4 run16 pow6 pow10 lobe4 gquad cache0 cache8 rowstep0 gtol0 gtol64 gtol192 grun8 grun32 ptol0 ptol32 ptol128 prun16 prun64 noshadow $SHADOW_CONFIGS"
SHADINGS="flat gouraud phong"
QUICK_SCENES="peer/sphere"
QUICK_CONFIGS="default"

# ---- configurations ------------------------------------------------------
# cfg_flags NAME: the -D options (compile time); cfg_band NAME: lines per
# band (run time for fixel-sim, FW_BAND for the firmware); cfg_host NAME: the
# host build whose fixel-sim it uses (band heights share the default's).
cfg_flags() {
    case $1 in
    default | band1 | bandfull | noshadow | n16 | n32 | n64 | n128 | n16-pcf | n32-pcf | n64-pcf | n128-pcf) echo "" ;;
    sub4) echo "-DFX_SUBPIXEL_BITS=4" ;;
    affine) echo "-DFX_PERSPECTIVE=0" ;;
    depth32) echo "-DFX_DEPTH_BITS=32" ;;
    sub4-depth32) echo "-DFX_SUBPIXEL_BITS=4 -DFX_DEPTH_BITS=32" ;;
    general) echo "-DFX_SHADE_SPAN=0" ;;
    run4) echo "-DFX_SHADE_SPAN_RUN=4" ;;
    run16) echo "-DFX_SHADE_SPAN_RUN=16" ;;
    pow6) echo "-DFX_POW_TABLE_BITS=6" ;;
    pow10) echo "-DFX_POW_TABLE_BITS=10" ;;
    lobe4) echo "-DFX_PHONG_COL_LOBE=4" ;;
    gquad) echo "-DFX_GOURAUD_QUAD=1" ;;
    cache0) echo "-DFX_SETUP_CACHE=0" ;;
    cache8) echo "-DFX_SETUP_CACHE=8" ;;
    rowstep0) echo "-DFX_ROW_STEP=0" ;;
    gtol0) echo "-DFX_GOURAUD_TOL=0" ;;
    gtol64) echo "-DFX_GOURAUD_TOL=64" ;;
    gtol192) echo "-DFX_GOURAUD_TOL=192" ;;
    grun8) echo "-DFX_GOURAUD_RUN=8" ;;
    grun32) echo "-DFX_GOURAUD_RUN=32" ;;
    ptol0) echo "-DFX_PHONG_TOL=0" ;;
    ptol32) echo "-DFX_PHONG_TOL=32" ;;
    ptol128) echo "-DFX_PHONG_TOL=128" ;;
    prun16) echo "-DFX_PHONG_RUN=16" ;;
    prun64) echo "-DFX_PHONG_RUN=64" ;;
    *) return 1 ;;
    esac
}
cfg_band() {
    case $1 in
    band1) echo 1 ;;
    bandfull) echo full ;;
    *) echo 16 ;;
    esac
}
cfg_host() {
    case $1 in
    band1 | bandfull | noshadow | n*) echo default ;;
    *) echo "$1" ;;
    esac
}
# cfg_simargs NAME: fixel-sim options of the row (run time); cfg_fwflags
# NAME: the firmware's main.c options that do the same
cfg_simargs() {
    case $1 in
    noshadow) echo "--no-shadows" ;;
    n*-pcf) _n=${1%-pcf}; echo "--shadow-size ${_n#n} --pcf" ;;
    n*) echo "--shadow-size ${1#n}" ;;
    *) echo "" ;;
    esac
}
cfg_fwflags() {
    case $1 in
    noshadow) echo "-DFX_FW_NO_SHADOWS=1" ;;
    n*-pcf) _n=${1%-pcf}; echo "-DFX_FW_SHADOW_SIZE=${_n#n} -DFX_FW_PCF=1" ;;
    n*) echo "-DFX_FW_SHADOW_SIZE=${1#n}" ;;
    *) echo "" ;;
    esac
}
# applies CONFIG SCENE: whether the row is measured. Shadow-buffer scenes
# get the shadow configurations and noshadow; the ground-plane scene
# default and noshadow; the other scenes the other configurations.
applies() {
    case $2 in
    shadow/plane) case $1 in default | noshadow) return 0 ;; esac; return 1 ;;
    shadow/*) case " noshadow $SHADOW_CONFIGS " in *" $1 "*) return 0 ;; esac; return 1 ;;
    *) case " noshadow $SHADOW_CONFIGS " in *" $1 "*) return 1 ;; esac; return 0 ;;
    esac
}
cfg_what() {
    case $1 in
    default) echo "FX_SUBPIXEL_BITS=8, FX_PERSPECTIVE=1, FX_DEPTH_BITS=16, band 16 lines" ;;
    sub4) echo "4 sub-pixel bits" ;;
    affine) echo "affine spans (FX_PERSPECTIVE=0)" ;;
    depth32) echo "32-bit depth band" ;;
    sub4-depth32) echo "4 sub-pixel bits and a 32-bit depth band" ;;
    band1) echo "band of 1 line" ;;
    bandfull) echo "one band of the full image height" ;;
    general) echo "per-pixel Phong by the general evaluator everywhere (FX_SHADE_SPAN=0)" ;;
    run4) echo "span evaluator runs of at most 4 pixels" ;;
    run16) echo "span evaluator runs of at most 16 pixels" ;;
    pow6) echo "specular power table of 65 entries" ;;
    pow10) echo "specular power table of 1025 entries" ;;
    lobe4) echo "Phong colour quadratics only for lobes as wide as the triangle (FX_PHONG_COL_LOBE=4)" ;;
    gquad) echo "Gouraud colours as quadratics over triangles (FX_GOURAUD_QUAD=1)" ;;
    cache0) echo "every triangle set up again in each band (FX_SETUP_CACHE=0)" ;;
    cache8) echo "8 triangle set-ups kept between bands (FX_SETUP_CACHE=8)" ;;
    rowstep0) echo "a span's length times a step as one 64-bit product on Cortex-M too (FX_ROW_STEP=0)" ;;
    gtol0) echo "Gouraud: the per-pixel reciprocal everywhere (FX_GOURAUD_TOL=0)" ;;
    gtol64 | gtol192) echo "Gouraud: straight runs within ${1#gtol}/256 LSB (FX_GOURAUD_TOL=${1#gtol})" ;;
    grun8 | grun32) echo "Gouraud: runs of at most ${1#grun} pixels (FX_GOURAUD_RUN=${1#grun})" ;;
    ptol0) echo "Phong: the span evaluator at every pixel (FX_PHONG_TOL=0)" ;;
    ptol32 | ptol128) echo "Phong: colour runs within ${1#ptol}/256 LSB (FX_PHONG_TOL=${1#ptol})" ;;
    prun16 | prun64) echo "Phong: colour runs of at most ${1#prun} pixels (FX_PHONG_RUN=${1#prun})" ;;
    noshadow) echo "shadow scenes rendered without shadows (the cost baseline)" ;;
    n*-pcf) _n=${1%-pcf}; echo "shadow buffers of ${_n#n} x ${_n#n} texels, 2 x 2 PCF" ;;
    n*) echo "shadow buffers of ${1#n} x ${1#n} texels, no PCF" ;;
    esac
}

usage() {
    cat <<EOF
usage: fixel-bench [options]      (from the top of the fixel source tree)
Measure instructions per frame (host callgrind, Cortex-M0/M3 in QEMU), RAM,
code size and the error against fixel-ref for every benchmark scene x
configuration x shading mode; write results.csv, report.md and one SVG per
scene, and print the targets.
  --quick            only peer/sphere in the default configuration
  --scenes "LIST"    scenes below scenes/ without .scene
                     (default: $ALL_SCENES)
  --configs "LIST"   configurations (default: $ALL_CONFIGS;
                     the shadow scenes take noshadow and $SHADOW_CONFIGS,
                     shadow/plane default and noshadow, the others the rest)
  --jobs N, -j N     parallel builds and measurements (default 2)
  --out DIR          output directory (default \$B/bench, B=build); cleaned
                     at the start, so it must be new, empty or an earlier run's
  --dry-run          check the arguments, print what would run, stop
  --help             this text
EOF
}

die() {
    echo "$ME: $*" >&2
    exit 1
}
usage_die() {
    echo "$ME: $*" >&2
    echo "Try 'fixel-bench --help'." >&2
    exit 2
}

B=${B:-build}
MAKE=${MAKE:-make}
JOBS=2
SCENES=$ALL_SCENES
CONFIGS=$ALL_CONFIGS
OUT=
QUICK=0
DRY=0
while [ $# -gt 0 ]; do
    case $1 in
    --help | -h) usage; exit 0 ;;
    --dry-run) DRY=1 ;;
    --quick) QUICK=1; SCENES=$QUICK_SCENES; CONFIGS=$QUICK_CONFIGS ;;
    --scenes | --configs | --jobs | -j | --out)
        [ $# -ge 2 ] && [ -n "$2" ] || usage_die "$1 needs a value"
        case $1 in
        --scenes) SCENES=$2 ;;
        --configs) CONFIGS=$2 ;;
        --out) OUT=$2 ;;
        *) JOBS=$2 ;;
        esac
        shift ;;
    *) usage_die "unknown argument '$1'" ;;
    esac
    shift
done
case $JOBS in
'' | *[!0-9]* | 0) usage_die "--jobs must be a positive number, not '$JOBS'" ;;
esac
[ -f Makefile ] && [ -f src/render.c ] && [ -d scenes ] ||
    usage_die "run from the top of the fixel source tree (where the Makefile is)"
for c in $CONFIGS; do
    cfg_flags "$c" >/dev/null || usage_die "unknown configuration '$c' (known: $ALL_CONFIGS)"
done
for s in $SCENES; do
    [ -f "scenes/$s.scene" ] || usage_die "no scene scenes/$s.scene"
done
[ -n "$CONFIGS" ] && [ -n "$SCENES" ] || usage_die "no scene or no configuration selected"
NROWS=0
for _s in $SCENES; do for _c in $CONFIGS; do applies "$_c" "$_s" && for _sh in $SHADINGS; do
    NROWS=$((NROWS + 1))
done; done; done
[ "$NROWS" -gt 0 ] || usage_die "no selected configuration applies to the selected scenes (see --help)"
# only the configurations some selected scene takes
USED=
for c in $CONFIGS; do
    for s in $SCENES; do
        if applies "$c" "$s"; then USED="$USED $c"; break; fi
    done
done
CONFIGS=${USED# }

ROOT=$(pwd -P)
abs() { case $1 in /*) echo "$1" ;; *) echo "$ROOT/$1" ;; esac; }
B=$(abs "$B")
OUT_GIVEN=${OUT:+1}
OUT=$(abs "${OUT:-$B/bench}")
while :; do case $OUT in ?*/) OUT=${OUT%/} ;; *) break ;; esac; done
# $OUT is cleaned at the start of a run and gets a copy of the sources: it
# must be a directory of its own, outside the sources, and an existing one
# must be empty or carry the mark of an earlier run (the default $B/bench of
# a run from before the mark is taken as it is).
case $OUT/ in
// | "$ROOT"/ | "$ROOT"/src/* | "$ROOT"/include/* | "$ROOT"/sim/* | "$ROOT"/tools/* | \
    "$ROOT"/port/* | "$ROOT"/scenes/* | "$ROOT"/tests/*)
    usage_die "--out '$OUT': give a directory of its own, outside the sources (default \$B/bench)" ;;
esac
case $ROOT/ in
"$OUT"/*) usage_die "--out '$OUT' holds the source tree: give a directory of its own" ;;
esac
if [ -n "$OUT_GIVEN" ] && [ -d "$OUT" ] && [ ! -f "$OUT/.fixel-bench" ] &&
    [ -n "$(ls -A "$OUT" 2>/dev/null)" ]; then
    usage_die "--out '$OUT' is not empty and holds no earlier benchmark (.fixel-bench): not cleaning it"
fi
if [ $DRY -eq 1 ]; then
    echo "$ME: would measure $NROWS rows (scenes: $SCENES; configurations: $CONFIGS; $SHADINGS) into $OUT"
    exit 0
fi
ARM_CC=${ARM_CC:-arm-none-eabi-gcc}
ARM_SIZE=${ARM_SIZE:-arm-none-eabi-size}
QEMU=${QEMU:-qemu-system-arm}
VALGRIND=${VALGRIND:-valgrind}
FIXEL_CC=${FIXEL_CC:-}
FIXEL_CFLAGS=${FIXEL_CFLAGS:-}
FIXEL_CPPFLAGS=${FIXEL_CPPFLAGS:-}
# The sub-makes are ours, not the caller's: no jobserver or flags of a parent make.
unset MAKEFLAGS MFLAGS GNUMAKEFLAGS MAKEOVERRIDES MAKELEVEL 2>/dev/null

LOG=$OUT/log
ST=$OUT/state
rm -rf "$ST" "$OUT/rows" "$OUT/run"
rm -f "$OUT"/*.svg "$OUT/report.md" "$OUT/results.csv"   # no plot of an earlier run left
mkdir -p "$LOG" "$ST" "$OUT/rows" "$OUT/run" "$OUT/ref" || die "cannot create $OUT"
echo "fixel-bench output directory: cleaned and rewritten by every run" >"$OUT/.fixel-bench"
NOTES=$OUT/notes.txt
: >"$NOTES"
T_START=$(date +%s)

progress() { echo "$*" >&2; }
note() {
    echo "$*" >>"$NOTES"
    echo "$ME: $*" >&2
}
have() { command -v "$1" >/dev/null 2>&1; }
# with_timeout SECONDS CMD...: CMD, killed after SECONDS when timeout(1) exists
with_timeout() {
    _t=$1
    shift
    if have timeout; then timeout "$_t" "$@"; else "$@"; fi
}
# mk ARGS...: make in the snapshot of the sources ($TREE) with the caller's
# compiler and flags, stopped after MK_TIMEOUT seconds
MK_TIMEOUT=1800
mk() {
    with_timeout "$MK_TIMEOUT" "$MAKE" -C "$TREE" --no-print-directory ${FIXEL_CC:+"CC=$FIXEL_CC"} \
        ${FIXEL_CFLAGS:+"CFLAGS=$FIXEL_CFLAGS"} "ARM_CC=$ARM_CC" "ARM_SIZE=$ARM_SIZE" "QEMU=$QEMU" "$@"
}
# first_error LOG: the first line of a build log that looks like the cause
first_error() {
    { grep -E ': (fatal )?error:' "$1"; grep -E 'error|Error|No rule|Stop\.' "$1"; } 2>/dev/null |
        head -n 1 | cut -c 1-200
}
# src_sum DIR: a checksum of the library's and the port's sources below DIR
src_sum() { (cd "$1" && cat src/*.c include/fixel/*.h port/cortex-m/*.[ch] port/cortex-m/*.mk 2>/dev/null | cksum); }

# ---- tools -----------------------------------------------------------------
HAVE_VG=0
HAVE_ARM=0
HAVE_QEMU=0
if have "$VALGRIND"; then
    HAVE_VG=1
else
    note "valgrind not found: host_ir left empty. Install: apt-get install -y valgrind"
fi
if have "$ARM_CC" && have "$ARM_SIZE" &&
    case $("$ARM_CC" -print-file-name=rdimon.specs 2>/dev/null) in /*) true ;; *) false ;; esac; then
    HAVE_ARM=1
else
    note "$ARM_CC not found, or without newlib: m0_insn, m3_insn, m0_ram_bytes, code_bytes, fixel_code_bytes left empty. Install: apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi"
fi
if [ ! -f port/cortex-m/firmware.mk ]; then
    HAVE_ARM=0
    note "port/cortex-m/firmware.mk missing: no firmware, Cortex-M columns left empty"
fi
if have "$QEMU"; then
    HAVE_QEMU=1
else
    note "$QEMU not found: m0_insn, m3_insn, m0_ram_bytes left empty. Install: apt-get install -y qemu-system-arm"
fi
have cmp || note "cmp not found: frames are not compared (fw_frame_ok empty). Install: apt-get install -y diffutils"
[ "$QUICK" -eq 1 ] && note "quick run (--quick): $SCENES, configuration $CONFIGS only"
{
    printf 'tools: %s' "$(${FIXEL_CC:-cc} --version 2>/dev/null | head -n 1)"
    [ $HAVE_ARM -eq 1 ] && printf '; %s' "$("$ARM_CC" --version | head -n 1)"
    [ $HAVE_QEMU -eq 1 ] && printf '; %s' "$("$QEMU" --version | head -n 1)"
    [ $HAVE_VG -eq 1 ] && printf '; %s' "$("$VALGRIND" --version)"
    echo
} >>"$NOTES"
for c in $CONFIGS; do
    f=$(cfg_flags "$c")
    a=$(cfg_simargs "$c")
    echo "config $c: $(cfg_what "$c")${f:+ ($f)}${a:+ (fixel-sim $a, firmware $(cfg_fwflags "$c"))}" >>"$NOTES"
done

# ---- host tools --------------------------------------------------------------
# The yardstick and the report writer come from the source tree as it is.
progress "[setup] host tools: fixel-ref, fixel-diff, fixel-benchplot"
TREE=$ROOT mk -j"$JOBS" B="$B" "$B/fixel-ref" "$B/fixel-diff" "$B/fixel-benchplot" \
    >"$LOG/tools.log" 2>&1 ||
    die "could not build the host tools (see $LOG/tools.log): $(first_error "$LOG/tools.log")"

# ---- snapshot ------------------------------------------------------------------
# Everything measured is built from one copy of the sources taken now, so that
# an edit during the run (someone is always working on src/) cannot give the
# configurations different versions. cp -p keeps the times: make rebuilds in
# $OUT/cfg-* only what changed since the last run.
TREE=$OUT/tree
progress "[setup] snapshot of the sources in $TREE"
mkdir -p "$TREE" || die "cannot create $TREE"
for d in Makefile src include sim tools port scenes; do
    rm -rf "${TREE:?}/$d"
    cp -pR "$d" "$TREE/$d" || die "cannot copy $d to $TREE"
done
SUM0=$(src_sum "$TREE")
echo "sources: snapshot of $(git -C "$ROOT" describe --always --dirty 2>/dev/null || echo "the tree") taken at the start, checksum $(echo "$SUM0" | cut -d' ' -f1)" >>"$NOTES"
REF=$B/fixel-ref
DIFF=$B/fixel-diff
PLOT=$B/fixel-benchplot

# ---- builds ------------------------------------------------------------------
HOSTS=
for c in $CONFIGS; do
    h=$(cfg_host "$c")
    case " $HOSTS " in *" $h "*) ;; *) HOSTS="$HOSTS $h" ;; esac
done
nb=0
for _ in $HOSTS; do nb=$((nb + 1)); done
[ $HAVE_ARM -eq 1 ] && for _ in $CONFIGS; do nb=$((nb + 1)); done
ib=0
for h in $HOSTS; do
    flags=$(cfg_flags "$h")
    d=$OUT/cfg-$h
    ib=$((ib + 1))
    progress "[build $ib/$nb] $h: fixel-sim and its -DFX_TRACK_IDS=1 twin"
    if mk -j"$JOBS" B="$d" CPPFLAGS="$FIXEL_CPPFLAGS $flags" "$d/fixel-sim" >"$LOG/host-$h.log" 2>&1; then
        touch "$ST/host-$h.ok"
    else
        note "config $h: fixel-sim did not build, host_ir, ram_bytes and the error columns are empty ($LOG/host-$h.log: $(first_error "$LOG/host-$h.log"))"
    fi
    if mk -j"$JOBS" B="$d-ids" CPPFLAGS="$FIXEL_CPPFLAGS $flags -DFX_TRACK_IDS=1" "$d-ids/fixel-sim" \
        >"$LOG/ids-$h.log" 2>&1; then
        touch "$ST/ids-$h.ok"
    else
        note "config $h: the ID-tracking fixel-sim did not build, coverage and same-coverage errors are empty ($LOG/ids-$h.log: $(first_error "$LOG/ids-$h.log"))"
    fi
done

# fw_band NAME: FW_BAND for the firmware (the firmware clamps to the height)
fw_band() {
    _b=$(cfg_band "$1")
    [ "$_b" = full ] && _b=2048
    echo "$_b"
}
# fw_make NAME ARGS...: make in the configuration's firmware build directory
fw_make() {
    _c=$1
    shift
    _f=$(cfg_flags "$_c")
    mk B="$OUT/cfg-$_c" CPPFLAGS="$FIXEL_CPPFLAGS $_f" ARM_CPPFLAGS="$_f $(cfg_fwflags "$_c")" \
        FW_BAND="$(fw_band "$_c")" "$@"
}
if [ $HAVE_ARM -eq 1 ]; then
    for c in $CONFIGS; do
        ib=$((ib + 1))
        fwd=$OUT/cfg-$c/fw
        elfs=
        for s in $SCENES; do
            applies "$c" "$s" || continue
            for cpu in cortex-m0 cortex-m3; do
                for sh in $SHADINGS; do elfs="$elfs $fwd/$cpu/$s-$sh.elf"; done
            done
            elfs="$elfs $fwd/cortex-m0-Os/$s.elf"
        done
        [ -n "$elfs" ] || continue
        progress "[build $ib/$nb] $c: firmware for cortex-m0, cortex-m3 (-O2) and cortex-m0 -Os"
        # shellcheck disable=SC2086
        if fw_make "$c" -k -j"$JOBS" $elfs >"$LOG/fw-$c.log" 2>&1; then
            for e in $elfs; do echo "$e"; done >"$ST/fw-$c.ok"
        else
            # keep going: the ELFs that are up to date are good, the rest failed
            : >"$ST/fw-$c.ok"
            nbad=0
            for e in $elfs; do
                if fw_make "$c" -q "$e" >/dev/null 2>&1; then
                    echo "$e" >>"$ST/fw-$c.ok"
                else
                    nbad=$((nbad + 1))
                fi
            done
            note "config $c: $nbad firmware image(s) did not build, their Cortex-M columns are empty ($LOG/fw-$c.log: $(first_error "$LOG/fw-$c.log"))"
        fi
    done
fi
fw_ok() { grep -qxF "$2" "$ST/fw-$1.ok" 2>/dev/null; }

# ---- references --------------------------------------------------------------
# is_shadow SCENE: a scene whose rows measure the shadow agreement
is_shadow() { case $1 in shadow/*) return 0 ;; esac; return 1; }
for s in $SCENES; do
    n=${s##*/}
    for sh in $SHADINGS; do
        progress "[reference] $n $sh: fixel-ref"
        # shellcheck disable=SC2046
        if "$REF" "$TREE/scenes/$s.scene" -o "$OUT/ref/$n-$sh.ppm" --ids "$OUT/ref/$n-$sh.ids" \
            $(is_shadow "$s" && echo --shadow-mask "$OUT/ref/$n-$sh.pgm") \
            --shading "$sh" >"$LOG/ref-$n-$sh.log" 2>&1; then
            touch "$ST/ref-$n-$sh.ok"
        else
            note "$n $sh: fixel-ref failed, the error columns are empty ($(head -n 1 "$LOG/ref-$n-$sh.log"))"
        fi
    done
done

# ---- measurements --------------------------------------------------------------
# csv_get FILE NAME: field NAME of the second line of a CSV with a header
csv_get() {
    awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) k = i; next }
        NR == 2 && k { print $k; exit }' "$1"
}
# map_fixel_code MAP: bytes of .text/.rodata/.data input sections from libfixel.a
map_fixel_code() { awk -v by=fixel -f "$ROOT/tools/bench/mapsize.awk" "$1"; }
# size_td FILE: text + data of an object or ELF
size_td() { "$ARM_SIZE" -B "$1" 2>/dev/null | awk 'NR == 2 { print $1 + $2 }'; }

# measure_row I SCENE CONFIG SHADING: writes $OUT/rows/I.csv (one line) and
# $OUT/rows/I.notes
measure_row() {
    i=$1 s=$2 c=$3 sh=$4
    n=${s##*/}
    tag="[$i/$NROWS] $n $sh $c"
    R=$OUT/run/$n-$sh-$c
    rn=$OUT/rows/$(printf '%04d' "$i").notes
    mkdir -p "$R"
    : >"$rn"
    rnote() { echo "$n $sh $c: $*" >>"$rn"; }
    h=$(cfg_host "$c")
    flags=$(cfg_flags "$c")
    band=$(cfg_band "$c")
    simargs=$(cfg_simargs "$c")
    [ -n "$simargs" ] && flags="$simargs / $(cfg_fwflags "$c")"
    scene=$TREE/scenes/$s.scene
    [ "$band" = full ] && band=$(awk '$1 == "size" { print $3; exit }' "$scene")
    sim=$OUT/cfg-$h/fixel-sim
    simids=$OUT/cfg-$h-ids/fixel-sim
    host_ir='' m0='' m3='' ram='' code='' psnr='' maxe='' le1='' cov='' le2=''
    psnr_all='' maxe_all='' le1_all='' m0_ram='' fixel_code='' fw_frame= shadow=''
    frame_ok=0

    if [ -f "$ST/host-$h.ok" ]; then
        # shellcheck disable=SC2086
        ram=$("$sim" "$scene" --stats --band "$band" --shading "$sh" $simargs 2>"$R/stats.err" |
            sed -n 's/^fixel-sim: ram .* total=\([0-9][0-9]*\).*$/\1/p')
        [ -n "$ram" ] || rnote "fixel-sim --stats failed: $(head -n 1 "$R/stats.err")"
        rm -f "$R/test.ppm"
        if [ $HAVE_VG -eq 1 ]; then
            progress "$tag: callgrind"
            rm -f "$R/callgrind.out"
            if with_timeout 900 "$VALGRIND" --tool=callgrind --toggle-collect=fx_render \
                --toggle-collect=flush_band --callgrind-out-file="$R/callgrind.out" \
                "$sim" "$scene" -o "$R/test.ppm" --band "$band" --shading "$sh" $simargs -q \
                >"$R/callgrind.log" 2>&1; then
                frame_ok=1
                host_ir=$(awk '$1 == "summary:" { print $2; exit }' "$R/callgrind.out")
                case $host_ir in
                '' | 0) rnote "callgrind counted nothing in fx_render"; host_ir= ;;
                esac
            else
                rnote "fixel-sim under callgrind failed: $(grep -v '^==' "$R/callgrind.log" | head -n 1)"
            fi
        else
            progress "$tag: render"
            if "$sim" "$scene" -o "$R/test.ppm" --band "$band" --shading "$sh" $simargs -q \
                >"$R/render.log" 2>&1; then
                frame_ok=1
            else
                rnote "fixel-sim failed: $(head -n 1 "$R/render.log")"
            fi
        fi
    fi

    if [ $frame_ok -eq 1 ] && [ -f "$ST/ref-$n-$sh.ok" ]; then
        ids=0
        if [ -f "$ST/ids-$h.ok" ]; then
            progress "$tag: triangle IDs and fixel-diff"
            # shellcheck disable=SC2046
            if "$simids" "$scene" -o "$R/twin.ppm" --ids "$R/test.ids" --band "$band" \
                --shading "$sh" $simargs $(is_shadow "$s" && echo --shadow-mask "$R/test.pgm") \
                -q >"$R/ids.log" 2>&1; then
                ids=1
                cmp -s "$R/twin.ppm" "$R/test.ppm" &&
                    rm -f "$R/twin.ppm" ||
                    rnote "the -DFX_TRACK_IDS=1 build renders another image than the measured build (coverage measured on the ID build's IDs)"
            else
                rnote "the ID-tracking fixel-sim failed: $(head -n 1 "$R/ids.log")"
            fi
        fi
        # names relative to $R: fixel-diff's CSV quotes names with commas
        if [ $ids -eq 1 ]; then
            (cd "$R" && "$DIFF" test.ppm "../../ref/$n-$sh.ppm" --ids-test test.ids \
                --ids-ref "../../ref/$n-$sh.ids" --csv-header) >"$R/diff.csv" 2>"$R/diff.err"
        else
            (cd "$R" && "$DIFF" test.ppm "../../ref/$n-$sh.ppm" --csv-header) \
                >"$R/diff.csv" 2>"$R/diff.err"
        fi
        drc=$?
        if [ $drc -eq 0 ]; then
            psnr_all=$(csv_get "$R/diff.csv" psnr_db)
            maxe_all=$(csv_get "$R/diff.csv" max_lsb)
            le1_all=$(csv_get "$R/diff.csv" within1_pct)
            psnr=$(csv_get "$R/diff.csv" same_psnr_db)
            maxe=$(csv_get "$R/diff.csv" same_max_lsb)
            le1=$(csv_get "$R/diff.csv" same_within1_pct)
            le2=$(csv_get "$R/diff.csv" same_within2_pct)
            cov=$(csv_get "$R/diff.csv" coverage_diff_pct)
        else
            rnote "fixel-diff failed: $(head -n 1 "$R/diff.err")"
        fi
        if [ $ids -eq 1 ] && is_shadow "$s" && [ -f "$OUT/ref/$n-$sh.pgm" ]; then
            # receivers both renderers tested; none without shadows (left empty)
            shadow=$( (cd "$R" && "$DIFF" test.ppm "../../ref/$n-$sh.ppm" --shadow-test test.pgm \
                --shadow-ref "../../ref/$n-$sh.pgm") 2>"$R/shadow.err" |
                sed -n 's/^shadow agreement: \([0-9.]*\)% of \([1-9][0-9]*\) receiver.*/\1/p')
            [ -n "$shadow" ] || [ "$c" = noshadow ] ||
                rnote "no shadow agreement measured: $(head -n 1 "$R/shadow.err")"
        fi
    fi

    if [ $HAVE_ARM -eq 1 ]; then
        fwd=$OUT/cfg-$c/fw
        for cpu in cortex-m0 cortex-m3; do
            elf=$fwd/$cpu/$s-$sh.elf
            [ $HAVE_QEMU -eq 1 ] && fw_ok "$c" "$elf" || continue
            progress "$tag: qemu $cpu"
            rm -f "${elf%/*}/$n-$sh.ppm"
            # -o ELF: run the image built above, never rebuild it here
            MK_TIMEOUT=600
            fw_make "$c" -s fw-run FW_ELF="$elf" -o "$elf" >"$R/$cpu.log" 2>&1 ||
                { rnote "$cpu firmware failed in QEMU: $(grep -m 1 -v '^fixel: scene' "$R/$cpu.log")"; continue; }
            v=$(sed -n 's/^fixel: frame instructions \([0-9][0-9]*\)$/\1/p' "$R/$cpu.log")
            [ -n "$v" ] || rnote "$cpu firmware printed no frame instructions"
            if [ $cpu = cortex-m0 ]; then
                m0=$v
                m0_ram=$(sed -n 's/^fixel: ram line buffer \([0-9]*\) + depth band \([0-9]*\) + workspace [0-9]* (needs \([0-9]*\)).*$/\1 \2 \3/p' \
                    "$R/$cpu.log" | awk 'NF == 3 { print $1 + $2 + $3 }')
            else
                m3=$v
            fi
            if [ $frame_ok -eq 1 ] && have cmp; then
                if cmp -s "${elf%/*}/$n-$sh.ppm" "$R/test.ppm"; then
                    [ "$fw_frame" = DIFFERS ] || fw_frame=same
                else
                    fw_frame=DIFFERS
                    rnote "the $cpu firmware's frame differs from fixel-sim's"
                fi
            fi
        done
        elf=$fwd/cortex-m0-Os/$s.elf
        if fw_ok "$c" "$elf"; then
            t_elf=$(size_td "$elf")
            t_scene=$(size_td "$fwd/cortex-m0-Os/scene/$s.o")
            [ -n "$t_elf" ] && [ -n "$t_scene" ] && code=$((t_elf - t_scene))
            fixel_code=$(map_fixel_code "${elf%.elf}.map")
        fi
    fi
    echo "$n,$c,$sh,$host_ir,$m0,$m3,$ram,$code,$psnr,$maxe,$le1,$cov,$le2,$psnr_all,$maxe_all,$le1_all,$m0_ram,$fixel_code,$fw_frame,$band,$flags,$shadow" \
        >"$OUT/rows/$(printf '%04d' "$i").csv"
}

# lane K: the rows I with I mod JOBS = K, one after the other
lane() {
    _i=0
    for _s in $SCENES; do for _c in $CONFIGS; do applies "$_c" "$_s" && for _sh in $SHADINGS; do
        _i=$((_i + 1))
        [ $((_i % JOBS)) -eq "$1" ] && measure_row "$_i" "$_s" "$_c" "$_sh"
    done; done; done
    return 0
}
k=0
while [ $k -lt "$JOBS" ]; do
    lane "$k" &
    k=$((k + 1))
done
wait

# ---- skipping: changed bands, band-level depth test; code per configuration ----
# skip_rows: $OUT/skip.csv, host instructions of fx_render (callgrind, flush
# excluded) of the default build for
#   anim      peer/trio, the cube (object 1) turning 15 degrees a frame, 8
#             frames, 16-line bands: with the frame state (unchanged bands
#             neither drawn nor flushed) and with --full-redraw;
#   depth     one frame of each scene, gouraud, with the band-level
#             depth-test skip and with --no-depth-skip;
#   light     one frame of the demo and shadow/spot, each object's own
#             shading, with the spot lights left out for the objects their
#             cones miss and with --no-light-skip.
skip_rows() {
    _sim=$OUT/cfg-default/fixel-sim
    _csv=$OUT/skip.csv
    if [ ! -x "$_sim" ] || [ $HAVE_VG -eq 0 ]; then
        note "skip rows: need valgrind and the default configuration's fixel-sim; skip.csv not written"
        return 0
    fi
    mkdir -p "$OUT/run/skip"
    echo "test,scene,variant,host_ir,bands,bands_skipped,bytes,bytes_skipped,bands_no_depth" >"$_csv.tmp"
    for _v in state full; do
        progress "[skip] trio animation, $_v"
        _o=$OUT/run/skip/anim-$_v
        if "$VALGRIND" --tool=callgrind --toggle-collect=fx_render --toggle-collect=flush_band \
            --callgrind-out-file="$_o.cg" "$_sim" "$TREE/scenes/peer/trio.scene" -o "$_o.png" \
            --frames 8 --spin 1 --step 15 --band 16 $([ $_v = full ] && echo --full-redraw) \
            >"$_o.log" 2>&1; then
            _ir=$(awk '$1 == "summary:" { print $2; exit }' "$_o.cg")
            # "fixel-sim: 8 frames: U of T bands unchanged, S of X bytes skipped"
            _l=$(grep '^fixel-sim: [0-9]* frames:' "$_o.log" | sed 's/[^0-9 ]/ /g')
            set -- $_l
            echo "anim,peer/trio,$_v,$_ir,$3,$2,$5,$4," >>"$_csv.tmp"
        else
            note "skip rows: the trio animation ($_v) failed: $(grep -v '^==' "$_o.log" | head -n 1)"
        fi
    done
    for _s in $SCENES; do
        for _v in skip noskip; do
            progress "[skip] $_s, depth test $_v"
            _o=$OUT/run/skip/depth-${_s##*/}-$_v
            if "$VALGRIND" --tool=callgrind --toggle-collect=fx_render --toggle-collect=flush_band \
                --callgrind-out-file="$_o.cg" "$_sim" "$TREE/scenes/$_s.scene" -o "$_o.ppm" --plan \
                --shading gouraud --band 16 $([ $_v = noskip ] && echo --no-depth-skip) >"$_o.log" 2>&1; then
                _ir=$(awk '$1 == "summary:" { print $2; exit }' "$_o.cg")
                # "band: B bands, E empty, Z without depth test"
                set -- $(grep '^band:' "$_o.log" | sed 's/[^0-9 ]/ /g')
                echo "depth,$_s,$_v,$_ir,$1,,,,$3" >>"$_csv.tmp"
            else
                note "skip rows: $_s ($_v) failed: $(grep -v '^==' "$_o.log" | head -n 1)"
            fi
        done
    done
    for _s in demo shadow/spot; do
        for _v in skip noskip; do
            progress "[skip] $_s, light $_v"
            _o=$OUT/run/skip/light-${_s##*/}-$_v
            if "$VALGRIND" --tool=callgrind --toggle-collect=fx_render --toggle-collect=flush_band \
                --callgrind-out-file="$_o.cg" "$_sim" "$TREE/scenes/$_s.scene" -o "$_o.ppm" --band 16 -q \
                $([ $_v = noskip ] && echo --no-light-skip) >"$_o.log" 2>&1; then
                _ir=$(awk '$1 == "summary:" { print $2; exit }' "$_o.cg")
                echo "light,$_s,$_v,$_ir,,,,," >>"$_csv.tmp"
            else
                note "skip rows: $_s (light $_v) failed: $(grep -v '^==' "$_o.log" | head -n 1)"
            fi
        done
    done
    mv "$_csv.tmp" "$_csv"
}
# size_rows: $OUT/size.csv, tools/bench/configsize.sh on the snapshot
# (--quick: the three configurations make test runs).
size_rows() {
    if [ $HAVE_ARM -eq 0 ]; then
        note "size rows: $ARM_CC missing; size.csv not written"
        return 0
    fi
    progress "[size] code per configuration (tools/bench/configsize.sh)"
    _cfgs=
    [ $QUICK -eq 1 ] && _cfgs="full gouraud-shadows min-gouraud"
    if (cd "$TREE" && OUT="$OUT/size" MAKE="$MAKE" ARM_CC="$ARM_CC" ARM_SIZE="$ARM_SIZE" \
        sh tools/bench/configsize.sh --csv $_cfgs) >"$OUT/size.csv.tmp" 2>"$LOG/size.log"; then
        mv "$OUT/size.csv.tmp" "$OUT/size.csv"
    else
        rm -f "$OUT/size.csv.tmp"
        note "size rows: configsize.sh failed ($LOG/size.log: $(tail -n 1 "$LOG/size.log"))"
    fi
}
skip_rows
size_rows

# ---- results -------------------------------------------------------------------
[ "$(src_sum "$ROOT")" = "$SUM0" ] ||
    note "the sources (src/, include/fixel/, port/cortex-m/) changed while the benchmark ran; the results are those of the snapshot taken at the start"
CSV=$OUT/results.csv
{
    echo "scene,config,shading,host_ir,m0_insn,m3_insn,ram_bytes,code_bytes,psnr_db,max_err,pct_le1,coverage_diff_pct,pct_le2,psnr_all_db,max_err_all,pct_le1_all,m0_ram_bytes,fixel_code_bytes,fw_frame_ok,band,flags,shadow_agree_pct"
    i=1
    while [ $i -le $NROWS ]; do
        f=$OUT/rows/$(printf '%04d' "$i").csv
        [ -f "$f" ] && cat "$f"
        i=$((i + 1))
    done
} >"$CSV.tmp" && mv "$CSV.tmp" "$CSV" || die "cannot write $CSV"
i=1
while [ $i -le $NROWS ]; do
    f=$OUT/rows/$(printf '%04d' "$i").notes
    [ -f "$f" ] && cat "$f" >>"$NOTES"
    i=$((i + 1))
done
T_END=$(date +%s)
echo "run time: $((T_END - T_START)) s ($NROWS rows, $JOBS jobs)" >>"$NOTES"
progress "[report] $OUT/report.md, $(for s in $SCENES; do printf '%s.svg ' "${s##*/}"; done)"
"$PLOT" "$CSV" --outdir "$OUT" --notes "$NOTES" \
    $([ -f "$OUT/skip.csv" ] && echo "--skip $OUT/skip.csv") \
    $([ -f "$OUT/size.csv" ] && echo "--size $OUT/size.csv") || die "fixel-benchplot failed"
progress "$ME: wrote $CSV, $OUT/report.md in $((T_END - T_START)) s"
exit 0
