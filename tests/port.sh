#!/bin/sh
# The port layer's program tests (make port-check; a stage of make test):
# the unit tests of build/fixel-port-tests (panel tables, simulated panel,
# the Linux port on a fake kernel), then the command lines of
# fixel-sim --panel and fixel-panel: exit status, messages, no output file
# after a failure.
#
#   B=build sh tests/port.sh
#
# One line per failure, "N passed, N failed" last; exit status 1 on failure.
set -u
cd "$(dirname "$0")/.."
B=${B:-build}
SIM=$(pwd)/$B/fixel-sim
PANEL=$(pwd)/$B/fixel-panel
TESTS=$(pwd)/$B/fixel-port-tests
FAKE=$(pwd)/$B/fixel-panel-fake
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); printf 'FAIL %s\n' "$*"; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/fixel-port-XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT INT TERM
SCENE=$(pwd)/tests/data/peer/sphere.scene

for p in "$SIM" "$PANEL" "$TESTS" "$FAKE"; do
    if [ ! -x "$p" ]; then
        echo "missing $p (make $B/fixel-sim $B/fixel-panel $B/fixel-port-tests $B/fixel-panel-fake)"
        echo "0 passed, 1 failed"
        exit 1
    fi
done

# ---- unit tests ------------------------------------------------------------
FIXEL_TEST_DIR=tests "$TESTS" >"$tmp/unit.txt" 2>&1
rc=$?
cat "$tmp/unit.txt" | grep '^FAIL'
line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$tmp/unit.txt" | tail -n 1)
if [ -n "$line" ]; then
    pass=$((pass + ${line%% passed*}))
    f=${line#*passed, }
    fail=$((fail + ${f%% failed*}))
fi
[ $rc -eq 0 ] || [ -n "$line" ] || bad "fixel-port-tests exited with status $rc"

# expect NAME STATUS CMD...: exit status STATUS
expect() {
    name=$1 want=$2
    shift 2
    "$@" >"$tmp/out" 2>"$tmp/err"
    got=$?
    if [ "$got" -eq "$want" ]; then ok; else bad "$name: status $got, wanted $want: $(head -n 2 "$tmp/err")"; fi
}
# has NAME FILE REGEX
has() {
    if grep -Eq "$3" "$2"; then ok; else bad "$1: no /$3/ in: $(head -n 3 "$2")"; fi
}

# ---- fixel-sim --panel ---------------------------------------------------
# rotation 0 of a 240x240 scene on the 240x240 ST7789 shows exactly the
# direct RGB565 render
expect "sim panel" 0 "$SIM" "$SCENE" -o "$tmp/panel.ppm" --panel st7789 --bus-stats --hz 62500000
has "sim bus-stats bytes" "$tmp/out" 'frame 115365 bytes: 15 windows, 45 command and 120 parameter bytes, 115200 pixel bytes'
has "sim bus-stats time" "$tmp/out" 'at 62500000 Hz: frame 14\.767 ms \(67\.7 fps\)'
expect "sim direct" 0 "$SIM" "$SCENE" -o "$tmp/direct.ppm" --format rgb565 -q
if cmp -s "$tmp/panel.ppm" "$tmp/direct.ppm"; then ok; else bad "sim panel rotation 0 differs from the direct render"; fi
expect "sim panel rotate 3" 0 "$SIM" "$SCENE" -o "$tmp/r3.png" --panel gc9a01 --rotate 3 -q
[ -s "$tmp/r3.png" ] && ok || bad "sim panel rotate 3: no image"
expect "sim panel list" 0 "$SIM" --panel list
[ "$(wc -l <"$tmp/out")" -eq 7 ] && ok || bad "sim panel list: $(wc -l <"$tmp/out") lines"
expect "sim unknown panel" 2 "$SIM" "$SCENE" -o "$tmp/x.png" --panel st9999
has "sim unknown panel message" "$tmp/err" "unknown panel 'st9999'"
expect "sim bad rotate" 2 "$SIM" "$SCENE" -o "$tmp/x.png" --panel st7789 --rotate 4
expect "sim rotate without panel" 2 "$SIM" "$SCENE" -o "$tmp/x.png" --rotate 1
expect "sim bad hz" 2 "$SIM" "$SCENE" -o "$tmp/x.png" --panel st7789 --bus-stats --hz 0
expect "sim panel with stats" 2 "$SIM" "$SCENE" -o "$tmp/x.png" --panel st7789 --stats
expect "sim panel with format" 2 "$SIM" "$SCENE" -o "$tmp/x.png" --panel st7789 --format rgb888
expect "sim scene larger than panel" 1 "$SIM" "$SCENE" -o "$tmp/x.png" --panel st7735-80x160
has "sim larger message" "$tmp/err" 'the scene is 240x240; panel st7735-80x160 at rotation 0 shows 80x160'
[ ! -e "$tmp/x.png" ] && [ ! -e "$tmp/x.png.tmp" ] && ok || bad "sim: output left after a failure"
"$SIM" --help | grep -q -- '--panel NAME' && ok || bad "sim --help lacks --panel"

# ---- fixel-panel (no hardware here: the errors) ---------------------------
expect "panel help" 0 "$PANEL" --help
has "panel help text" "$tmp/out" '^usage: fixel-panel --panel NAME'
expect "panel list" 0 "$PANEL" --panel list
has "panel list st7789" "$tmp/out" '^st7789 '
expect "panel no args" 2 "$PANEL"
expect "panel unknown" 2 "$PANEL" --panel nope --spi /dev/spidev0.0 --gpiochip 0 --dc 25 "$SCENE"
expect "panel spi and bitbang" 2 "$PANEL" --panel st7789 --spi /dev/spidev0.0 --bitbang --gpiochip 0 --dc 25 "$SCENE"
expect "panel bitbang lines" 2 "$PANEL" --panel st7789 --bitbang --gpiochip 0 --dc 25 "$SCENE"
expect "panel bad hz" 2 "$PANEL" --panel st7789 --spi /dev/spidev0.0 --gpiochip 0 --dc 25 --hz 12x "$SCENE"
expect "panel unknown option" 2 "$PANEL" --panel st7789 --frobnicate "$SCENE"
expect "panel missing spidev" 1 "$PANEL" --panel st7789 --spi "$tmp/spidev9.9" --gpiochip 0 --dc 25 "$SCENE"
has "panel missing spidev message" "$tmp/err" "spidev9\\.9: No such file or directory \\(enable SPI: dtparam=spi=on"
expect "panel missing scene" 1 "$PANEL" --panel st7789 --spi /dev/spidev0.0 --gpiochip 0 --dc 25 "$tmp/none.scene"
expect "panel scene too large" 1 "$PANEL" --panel st7735 --spi /dev/spidev0.0 --gpiochip 0 --dc 25 "$SCENE"
has "panel too large message" "$tmp/err" 'the scene is 240x240; st7735 at rotation 0 shows 128x160'

# ---- fixel-panel's own main on the fake kernel (build/fixel-panel-fake):
# the picture that reaches the simulated panel = fixel-sim --panel
WIRING="--gpiochip gpiochip0 --dc 25 --rst 27 --bl 18"
for r in 0 1; do
    expect "sim ref rotate $r" 0 "$SIM" "$SCENE" -o "$tmp/ref$r.ppm" --panel st7789 --rotate $r -q
    # shellcheck disable=SC2086
    expect "fake spidev rotate $r" 0 env FIXEL_FAKE_OUT="$tmp/fake$r.ppm" "$FAKE" --panel st7789 \
        --spi /dev/spidev0.0 $WIRING --rotate $r "$SCENE"
    has "fake spidev rotate $r rate" "$tmp/out" '1 frame: [0-9]+\.[0-9]+ fps; per frame .* render .* transfer .*\(overlapped; .*\(115365 bytes per frame\)'
    cmp -s "$tmp/fake$r.ppm" "$tmp/ref$r.ppm" && ok || bad "fake spidev rotate $r: picture differs from fixel-sim --panel"
done
# shellcheck disable=SC2086
expect "fake spidev sync, odd bufsiz" 0 env FIXEL_FAKE_OUT="$tmp/sync.ppm" FIXEL_FAKE_BUFSIZ=999 \
    "$FAKE" --panel st7789 --spi /dev/spidev0.0 $WIRING --sync "$SCENE"
cmp -s "$tmp/sync.ppm" "$tmp/ref0.ppm" && ok || bad "fake spidev --sync: picture differs"
# an animation with the frame state and with --full-redraw: the same final
# picture; with the state, the sphere's spin leaves the bands above and
# below it (background only) unchanged, and those are not sent
# shellcheck disable=SC2086
expect "fake spin" 0 env FIXEL_FAKE_OUT="$tmp/spin.ppm" "$FAKE" --panel st7789 --spi /dev/spidev0.0 \
    $WIRING --spin --frames 12 "$SCENE"
has "fake spin frames" "$tmp/out" '12 frames: '
has "fake spin skipped" "$tmp/out" \
    '\(([0-9]+) bytes per frame\); [0-9]+ of 180 bands unchanged, [0-9]+ of 1382400 bytes skipped$'
cp "$tmp/out" "$tmp/spin.txt"
# shellcheck disable=SC2086
expect "fake spin full redraw" 0 env FIXEL_FAKE_OUT="$tmp/spin-full.ppm" "$FAKE" --panel st7789 \
    --spi /dev/spidev0.0 $WIRING --spin --frames 12 --full-redraw "$SCENE"
has "fake spin full redraw figures" "$tmp/out" \
    '\(115365 bytes per frame\); 0 of 180 bands unchanged, 0 of 1382400 bytes skipped$'
cmp -s "$tmp/spin.ppm" "$tmp/spin-full.ppm" && ok || bad "fake spin: the frame state changes the final picture"
# "... (B bytes per frame); U of T bands unchanged, S of A bytes skipped" -> "B U S"
figures() {
    sed -n 's/.*(\([0-9]*\) bytes per frame); \([0-9]*\) of [0-9]* bands unchanged, \([0-9]*\) of.*/\1 \2 \3/p' "$1"
}
# shellcheck disable=SC2046
set -- $(figures "$tmp/spin.txt") $(figures "$tmp/out")
if [ $# -eq 6 ] && [ "$2" -gt 0 ] && [ "$3" -gt 0 ] && [ "$1" -lt "$4" ]; then ok; else
    bad "fake spin: no bands or bytes skipped, or no fewer SPI bytes than --full-redraw: $(cat "$tmp/spin.txt")"
fi
# shellcheck disable=SC2086
expect "fake full redraw, one frame" 0 env FIXEL_FAKE_OUT="$tmp/full1.ppm" "$FAKE" --panel st7789 \
    --spi /dev/spidev0.0 $WIRING --full-redraw "$SCENE"
has "fake full redraw, one frame rate" "$tmp/out" '1 frame: [0-9]+\.[0-9]+ fps; .*\(115365 bytes per frame\)$'
cmp -s "$tmp/full1.ppm" "$tmp/ref0.ppm" && ok || bad "fake --full-redraw: picture differs"
"$PANEL" --help | grep -q -- '--full-redraw' && ok || bad "panel --help lacks --full-redraw"
expect "fake bitbang" 0 env FIXEL_FAKE_OUT="$tmp/bb.ppm" "$FAKE" --panel st7789 --bitbang \
    --sclk 11 --mosi 10 --cs 8 --gpiochip pinctrl-test --dc GPIO25 --rst 27 "$SCENE"
cmp -s "$tmp/bb.ppm" "$tmp/ref0.ppm" && ok || bad "fake bitbang: picture differs"
# shellcheck disable=SC2086
expect "fake line in use" 1 env FIXEL_FAKE_INUSE=27 "$FAKE" --panel st7789 --spi /dev/spidev0.0 $WIRING "$SCENE"
has "fake line in use message" "$tmp/err" "reset: GPIO line 27 on gpiochip0 is in use by 'spi0 CS0'"
# shellcheck disable=SC2086
expect "fake failed transfer" 1 env FIXEL_FAKE_FAIL=1000 "$FAKE" --panel st7789 --spi /dev/spidev0.0 $WIRING "$SCENE"
has "fake failed transfer message" "$tmp/err" 'frame 0: /dev/spidev0\.0: SPI transfer of [0-9]+ bytes failed: Input/output error'
# a transfer fails in a later frame of an animation with the frame state:
# the run ends there (exit 1, no summary), as in frame 0
# shellcheck disable=SC2086
expect "fake failed transfer, later frame" 1 env FIXEL_FAKE_FAIL=1500 "$FAKE" --panel st7789 \
    --spi /dev/spidev0.0 $WIRING --spin --frames 12 "$SCENE"
has "fake failed transfer, later frame message" "$tmp/err" \
    'frame [1-9][0-9]*: /dev/spidev0\.0: SPI transfer of [0-9]+ bytes failed: Input/output error'
[ ! -s "$tmp/out" ] && ok || bad "fake failed transfer, later frame: summary printed: $(head -n 1 "$tmp/out")"
# shellcheck disable=SC2086
expect "fake missing chip" 1 "$FAKE" --panel st7789 --spi /dev/spidev0.0 --gpiochip gpiochip4 --dc 25 "$SCENE"
has "fake missing chip message" "$tmp/err" "GPIO chip 'gpiochip4'"

printf '%s passed, %s failed\n' "$pass" "$fail"
[ "$fail" -eq 0 ]
