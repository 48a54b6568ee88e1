#!/bin/sh
# The panel firmware under QEMU (make panelfw-check; a stage of make test):
# port/cortex-m/panel_main.c drives the ST7789 driver through the board
# interface; on the QEMU board the SPI bytes go into the simulated panel
# compiled into the firmware, whose picture comes back over semihosting
# and must equal `fixel-sim SCENE --panel st7789` byte for byte, with DMA
# (two line buffers) and without. Also: .elf, .bin, .hex built, no
# floating-point routine in any of the ELFs.
#
#   B=build sh tests/panelfw.sh
set -u
cd "$(dirname "$0")/.."
B=${B:-build}
MAKE=${MAKE:-make}
QEMU=${QEMU:-qemu-system-arm}
ARM_CC=${ARM_CC:-arm-none-eabi-gcc}
ARM_NM=${ARM_NM:-arm-none-eabi-nm}
CFG=cortex-m0-Os
D=$B/fw/panel/$CFG
QEMU_FLAGS="-M mps2-an385 -cpu cortex-m3 -nographic -semihosting-config enable=on,target=native -icount shift=0,align=off,sleep=off"
pass=0
fail=0
ok() { pass=$((pass + 1)); printf 'ok   %s\n' "$*"; }
bad() { fail=$((fail + 1)); printf 'FAIL %s\n' "$*"; }
finish() {
    printf '%s passed, %s failed\n' "$pass" "$fail"
    [ "$fail" -eq 0 ]
    exit $?
}
for t in "$QEMU" "$ARM_CC" timeout; do
    command -v "$t" >/dev/null 2>&1 || {
        bad "missing $t: apt-get install qemu-system-arm gcc-arm-none-eabi libnewlib-arm-none-eabi"
        finish
    }
done
T=$(mktemp -d "${TMPDIR:-/tmp}/fixel-panelfw.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT INT TERM

if $MAKE B="$B" CFLAGS=-Werror ARM_CFLAGS=-Werror FWP_CFG=$CFG firmware "$B/fixel-sim" \
    >"$T/build.log" 2>&1; then
    ok "build firmware (.elf .bin .hex) and fixel-sim"
else
    bad "build (log below)"
    tail -n 30 "$T/build.log"
    finish
fi
for f in sphere-st7789-qemu sphere-st7789-qemu-nodma sphere-st7789-template; do
    if [ -s "$D/$f.elf" ] && [ -s "$D/$f.bin" ] && [ -s "$D/$f.hex" ] && head -c 1 "$D/$f.hex" | grep -q ':'; then
        ok "$f: .elf .bin .hex"
    else
        bad "$f: .elf .bin .hex missing or empty"
    fi
done
if out=$(NM=$ARM_NM sh port/cortex-m/check-nofloat.sh "$D"/*.elf 2>&1); then
    ok "no floating-point routine in the panel firmware"
else
    bad "floating point in the panel firmware: $out"
fi

"$B/fixel-sim" tests/data/peer/sphere.scene -o "$T/ref.ppm" --panel st7789 --band 16 -q ||
    bad "fixel-sim --panel failed"
for f in sphere-st7789-qemu sphere-st7789-qemu-nodma; do
    mkdir -p "$T/$f"
    case $D in /*) elf=$D/$f.elf ;; *) elf=$(pwd)/$D/$f.elf ;; esac
    # shellcheck disable=SC2086
    (cd "$T/$f" && timeout 120 "$QEMU" $QEMU_FLAGS -kernel "$elf") >"$T/$f/out.txt" 2>&1 </dev/null
    rc=$?
    n=$(sed -n 's/^fixel: frame instructions \([0-9]*\).*/\1/p' "$T/$f/out.txt")
    if [ $rc -eq 0 ] && cmp -s "$T/$f/panel.ppm" "$T/ref.ppm"; then
        ok "$f: the panel's picture = fixel-sim --panel st7789 ($n instructions)"
    else
        bad "$f: status $rc, picture $( [ -f "$T/$f/panel.ppm" ] && echo differs || echo missing)"
        head -n 5 "$T/$f/out.txt"
    fi
done
finish
