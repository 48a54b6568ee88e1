#!/bin/sh
# Tests of the fixel-sim command line: exit status, messages, and that no
# output file (not even a partial or temporary one) is left after a failure.
#
#   sh tests/cli.sh build/fixel-sim [ID-SIM]
#
# ID-SIM (optional): a fixel-sim built with CPPFLAGS=-DFX_TRACK_IDS=1, whose
# --ids output is then checked too; without it, a build that tracks no IDs
# must refuse --ids. (fixel-sim itself may be either kind: --stats tells.)
#
# Prints one line per failure and "N passed, N failed" last; exits 1 on any
# failure. The cases that render need the real parser and renderer.

SIM=$1
IDSIM=${2:-}
if [ -z "$SIM" ] || [ ! -x "$SIM" ] || { [ -n "$IDSIM" ] && [ ! -x "$IDSIM" ]; }; then
    echo "usage: $0 PATH-TO-fixel-sim [PATH-TO-ID-TRACKING-fixel-sim]" >&2
    echo "0 passed, 1 failed"
    exit 1
fi
case $SIM in
/*) ;;
*) SIM=$(pwd)/$SIM ;;
esac
ROOT_DIR=$(pwd)
case $IDSIM in
/* | '') ;;
*) IDSIM=$(pwd)/$IDSIM ;;
esac

passed=0
failed=0
tmp=$(mktemp -d "${TMPDIR:-/tmp}/fixel-cli-XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT INT TERM

# run ARGS...: runs fixel-sim from $tmp/cwd, output in $tmp/out, $tmp/err, $status
run() {
    (cd "$tmp/cwd" && "$SIM" "$@") >"$tmp/out" 2>"$tmp/err"
    status=$?
}

ok() { passed=$((passed + 1)); }
bad() {
    failed=$((failed + 1))
    echo "FAIL $1"
    echo "  status $status; stdout: $(head -c 300 "$tmp/out"); stderr: $(head -c 300 "$tmp/err")"
}

# expect NAME STATUS [STDERR-SUBSTRING]
expect() {
    if [ "$status" -ne "$2" ]; then
        bad "$1: exit status $status, wanted $2"
        return
    fi
    if [ -n "$3" ] && ! grep -qF -- "$3" "$tmp/err"; then
        bad "$1: stderr lacks '$3'"
        return
    fi
    ok
}

# no_output NAME PATH: neither PATH nor PATH.tmp exists
no_output() {
    if [ -e "$2" ] || [ -e "$2.tmp" ]; then
        bad "$1: left $2 behind"
    else
        ok
    fi
}

mkdir -p "$tmp/cwd" "$tmp/scenes/sub" || exit 1
S=$tmp/scenes/sub
cat >"$S/good.scene" <<'EOF'
fixel 1
size 40 30
camera eye 0 0 3 target 0 0 0 up 0 1 0 fov 60 near 0.1 far 10
light directional dir -1 -1 -1 diffuse 1 1 1 specular 1 1 1
material m ambient 0.2 0.2 0.2 diffuse 0.8 0.2 0.2 specular 0.5 0.5 0.5 shininess 16
mesh tri tri.obj
object tri material m
EOF
cat >"$S/tri.obj" <<'EOF'
v -1 -1 0
v 1 -1 0
v 0 1 0
f 1 2 3
EOF
cat >"$S/bad.scene" <<'EOF'
fixel 1
size 40 30
bogus 1 2 3
EOF
sed 's/tri\.obj/missing.obj/' "$S/good.scene" >"$S/nomesh.scene"

# --help / -h: usage on stdout, exit 0, nothing on stderr
for h in --help -h; do
    run $h
    if [ $status -eq 0 ] && grep -q '^usage: fixel-sim' "$tmp/out" && [ ! -s "$tmp/err" ]; then
        ok
    else
        bad "$h"
    fi
done

# usage errors: exit 2, a message, no file
O=$tmp/o.png
run;                                   expect "no arguments" 2 "no scene file"
run "$S/good.scene" --bogus -o "$O";   expect "unknown option" 2 "unknown option '--bogus'"
no_output "unknown option" "$O"
run "$S/good.scene" -x -o "$O";        expect "unknown short option" 2 "unknown option '-x'"
run "$S/good.scene" -o;                expect "-o without value" 2 "needs a value"
run "$S/good.scene" -o "$O" --band;    expect "--band without value" 2 "needs a value"
no_output "--band without value" "$O"
run "$S/good.scene" -o "$O" --band abc; expect "--band abc" 2 "bad number 'abc'"
run "$S/good.scene" -o "$O" --band 16x; expect "--band 16x" 2 "bad number"
run "$S/good.scene" -o "$O" --band -3;  expect "--band -3" 2 "bad number"
run "$S/good.scene" -o "$O" --band "";  expect "--band ''" 2 "bad number"
run "$S/good.scene" -o "$O" --band 99999999999; expect "--band huge" 2 "bad number"
run "$S/good.scene" -o "$O" --shading wire; expect "--shading wire" 2 "--shading must be"
run "$S/good.scene" -o "$O" --format bgr;   expect "--format bgr" 2 "--format must be"
run "$S/good.scene" -o "$O" --quiet=1;      expect "--quiet=1" 2 "takes no value"
run "$S/good.scene";                   expect "missing -o" 2 "no output file"
run "$S/good.scene" "$S/bad.scene" -o "$O"; expect "two scenes" 2 "more than one scene"
no_output "usage errors" "$O"

# errors: exit 1, "FILE: ..." or "FILE:LINE: ...", no file
run "$tmp/nope.scene" -o "$O"
expect "missing scene" 1 "$tmp/nope.scene: No such file or directory"
no_output "missing scene" "$O"
run "$S" -o "$O"
expect "scene is a directory" 1 "$S: "
run "$S/bad.scene" -o "$O"
expect "parse error" 1 "$S/bad.scene:3: "
no_output "parse error" "$O"
run "$S/nomesh.scene" -o "$O"
expect "missing mesh" 1 "missing.obj"
if grep -q 'No such file or directory' "$tmp/err"; then ok; else bad "missing mesh: no errno text"; fi
no_output "missing mesh" "$O"

# an existing output file survives a failed run untouched
echo old >"$O"
run "$S/bad.scene" -o "$O"
if [ $status -eq 1 ] && [ "$(cat "$O")" = old ] && [ ! -e "$O.tmp" ]; then ok; else bad "existing output kept"; fi
rm -f "$O"

# --band range needs the scene's height (30)
run "$S/good.scene" -o "$O" --band 0;  expect "--band 0" 2 "--band must be 1..30"
run "$S/good.scene" -o "$O" --band 31; expect "--band 31" 2 "--band must be 1..30"
no_output "--band range" "$O"

# writing into a missing directory or over a directory fails cleanly
run "$S/good.scene" -o "$tmp/no/such/dir/o.png"
expect "output dir missing" 1 "No such file or directory"
no_output "output dir missing" "$tmp/no/such/dir/o.png"
mkdir "$tmp/isdir.png"
run "$S/good.scene" -o "$tmp/isdir.png"
expect "output is a directory" 1 "isdir.png"
if [ -d "$tmp/isdir.png" ] && [ ! -e "$tmp/isdir.png.tmp" ]; then ok; else bad "output is a directory: left a file"; fi

# success: the summary line, a PNG, mesh found beside the scene from another cwd
run "$S/good.scene" -o "$O"
expect "render" 0
if grep -qxF "fixel-sim: wrote $O (40x30, 2 bands)" "$tmp/out"; then ok; else bad "summary line"; fi
if [ "$(head -c 4 "$O" 2>/dev/null | od -An -tx1 | tr -d ' \n')" = 89504e47 ]; then
    ok
else
    bad "render: not a PNG"
fi
[ -e "$O.tmp" ] && bad "render: left $O.tmp" || ok

run "$S/good.scene" -o "$tmp/o.ppm" --band=30 --format=rgb565 --quiet --shading phong
expect "render rgb565 ppm" 0
if [ ! -s "$tmp/out" ]; then ok; else bad "--quiet printed something"; fi
if [ "$(head -c 2 "$tmp/o.ppm" 2>/dev/null)" = P6 ]; then ok; else bad "not a PPM"; fi

run "$S/good.scene" -o "$tmp/o1.png" --band 1 --shading flat -q
expect "--band 1" 0

# --stats: one parsable line; without -o nothing is rendered or written
S_RE='^fixel-sim: ram line=[0-9][0-9]* depth=[0-9][0-9]* work=[0-9][0-9]* total=[0-9][0-9]*( ids=[0-9][0-9]*)?$'
run "$S/good.scene" --stats
expect "--stats" 0
if [ "$(wc -l <"$tmp/out")" -eq 1 ] && grep -qE "$S_RE" "$tmp/out"; then ok; else bad "--stats line"; fi
# stat_field NAME: the value of NAME=N in the stats line
stat_field() { sed -n "s/^fixel-sim: ram.* $1=\\([0-9]*\\).*$/\\1/p" "$tmp/out"; }
l=$(stat_field line) d=$(stat_field depth) wk=$(stat_field work) tot=$(stat_field total)
# 40x30, band 16: line buffer 40*16*3 bytes; depth band 2 or 4 bytes a pixel
if [ "$l" = 1920 ] && { [ "$d" = 1280 ] || [ "$d" = 2560 ]; } && [ "${wk:-0}" -gt 0 ] &&
    [ "$tot" = $((l + d + wk)) ]; then
    ok
else
    bad "--stats values: line=$l depth=$d work=$wk total=$tot"
fi
IDS_BUILD=0
grep -q ' ids=' "$tmp/out" && IDS_BUILD=1
# an ID build's id band: 40*16 pixels of 4 bytes, not in the total
if [ $IDS_BUILD -eq 0 ] || [ "$(stat_field ids)" = 2560 ]; then ok; else bad "--stats ids=: $(cat "$tmp/out")"; fi
run "$S/good.scene" --stats --band 30 --format rgb565 -q
expect "--stats rgb565 band 30" 0
l2=$(stat_field line)
wk2=$(stat_field work)
if [ "$l2" = 2400 ] && [ "$wk2" = "$wk" ]; then ok; else bad "--stats rgb565: line=$l2 work=$wk2"; fi
ls "$tmp/cwd" >"$tmp/ls"
if [ ! -s "$tmp/ls" ]; then ok; else bad "--stats without -o wrote $(cat "$tmp/ls")"; fi
run "$S/good.scene" --stats -o "$O"
expect "--stats with -o" 0
if grep -qE "$S_RE" "$tmp/out" && grep -qF "fixel-sim: wrote $O" "$tmp/out" && [ -s "$O" ]; then
    ok
else
    bad "--stats with -o: stats and summary"
fi
rm -f "$O"
run "$S/good.scene" --stats=yes;       expect "--stats=yes" 2 "takes no value"
run "$S/bad.scene" --stats;            expect "--stats bad scene" 1 "$S/bad.scene:3: "
run "$S/good.scene" --stats --band 31; expect "--stats --band 31" 2 "--band must be 1..30"

# --ids in a build without triangle IDs: exit 2, the fix named, no file
NOIDS='this build does not track triangle IDs; build with CPPFLAGS=-DFX_TRACK_IDS=1'
if [ $IDS_BUILD -eq 0 ]; then
    run "$S/good.scene" -o "$O" --ids "$tmp/o.ids"
    expect "--ids without ID tracking" 2 "$NOIDS"
    no_output "--ids without ID tracking" "$O"
    no_output "--ids without ID tracking (ids)" "$tmp/o.ids"
    run "$S/good.scene" --ids
    expect "--ids without value, no ID tracking" 2 "$NOIDS"
fi

# --ids in an ID-tracking build: an FXID file (tools/ref/ref_ids.h)
# le32 FILE OFFSET: the little-endian uint32 at OFFSET
le32() { od -An -v -tu1 -j"$2" -N4 "$1" | awk '{ print $1 + 256 * ($2 + 256 * ($3 + 256 * $4)) }'; }
ids_cases() {
    SIM=$1
    run "$S/good.scene" -o "$O" --ids "$tmp/o.ids"
    expect "--ids ($2)" 0
    if [ "$(head -c 4 "$tmp/o.ids" 2>/dev/null)" = FXID ] && [ "$(le32 "$tmp/o.ids" 4)" = 40 ] &&
        [ "$(le32 "$tmp/o.ids" 8)" = 30 ] && [ "$(wc -c <"$tmp/o.ids")" -eq $((12 + 4 * 40 * 30)) ]; then
        ok
    else
        bad "--ids ($2): not a 40x30 FXID file"
    fi
    # corner (0,0) is background, the centre (20,15) is the scene's only triangle
    if [ "$(le32 "$tmp/o.ids" 12)" = 0 ] && [ "$(le32 "$tmp/o.ids" $((12 + 4 * (15 * 40 + 20))))" = 1 ]; then
        ok
    else
        bad "--ids ($2): corner $(le32 "$tmp/o.ids" 12), centre $(le32 "$tmp/o.ids" $((12 + 4 * (15 * 40 + 20))))"
    fi
    [ -e "$tmp/o.ids.tmp" ] && bad "--ids ($2): left o.ids.tmp" || ok
    cp "$tmp/o.ids" "$tmp/b16.ids"
    run "$S/good.scene" -o "$O" --ids "$tmp/o.ids" --band 1 --format rgb565 -q
    if [ $status -eq 0 ] && cmp -s "$tmp/o.ids" "$tmp/b16.ids"; then ok; else bad "--ids ($2): band 1 gives other IDs"; fi
    rm -f "$O" "$tmp/o.ids"
    run "$S/good.scene" --ids "$tmp/o.ids"
    expect "--ids without -o ($2)" 2 "no output file"
    no_output "--ids without -o ($2)" "$tmp/o.ids"
    run "$S/good.scene" -o "$O" --ids ""
    expect "--ids '' ($2)" 2 "empty file name"
    run "$S/good.scene" -o "$O" --ids "$O"
    expect "--ids same as -o ($2)" 2 "same file"
    no_output "--ids same as -o ($2)" "$O"
    # all outputs or none
    run "$S/good.scene" -o "$O" --ids "$tmp/no/such/o.ids"
    expect "--ids into a missing dir ($2)" 1 "No such file or directory"
    no_output "--ids into a missing dir ($2): image" "$O"
    run "$S/good.scene" -o "$tmp/no/such/o.png" --ids "$tmp/o.ids"
    expect "-o into a missing dir with --ids ($2)" 1 "No such file or directory"
    no_output "-o into a missing dir with --ids ($2)" "$tmp/o.ids"
    run "$S/bad.scene" -o "$O" --ids "$tmp/o.ids"
    expect "--ids parse error ($2)" 1 "$S/bad.scene:3: "
    no_output "--ids parse error ($2)" "$tmp/o.ids"
}
# shadow options: --shadow-size N overrides `shadows buffer N`, --no-shadows
# renders as `shadows none` would
SH=$ROOT_DIR/scenes/shadow/spot.scene
mkdir -p "$tmp/scenes/shadow" "$tmp/scenes/meshes" &&
    cp "$ROOT_DIR"/scenes/meshes/sphere.obj "$ROOT_DIR"/scenes/meshes/torus.obj \
        "$ROOT_DIR"/scenes/meshes/plane.obj "$tmp/scenes/meshes/" &&
    sed 's/^shadows buffer 64$/shadows none/' "$SH" >"$tmp/scenes/shadow/none.scene"
run "$SH" --shadow-size 7 -o "$tmp/s.png"
expect "--shadow-size 7" 2 "--shadow-size must be 8..512"
no_output "--shadow-size 7" "$tmp/s.png"
run "$SH" --shadow-size 64x -o "$tmp/s.png"
expect "--shadow-size 64x" 2 "--shadow-size must be 8..512"
run "$SH" --no-shadows=1 -o "$tmp/s.png"
expect "--no-shadows=1" 2 "takes no value"
run "$SH" --stats
w64=$(sed -n 's/.* work=\([0-9]*\).*/\1/p' "$tmp/out")
run "$SH" --stats --shadow-size 128
w128=$(sed -n 's/.* work=\([0-9]*\).*/\1/p' "$tmp/out")
# one shadow light: 2 (128^2 - 64^2) more texel bytes
if [ -n "$w64" ] && [ -n "$w128" ] && [ $((w128 - w64)) -eq 24576 ]; then ok; else bad "--shadow-size 128: work $w64 -> $w128"; fi
run "$SH" -o "$tmp/sh.ppm" -q
run "$SH" -o "$tmp/ns.ppm" -q --no-shadows
run "$tmp/scenes/shadow/none.scene" -o "$tmp/none.ppm" -q
if [ $status -eq 0 ] && cmp -s "$tmp/ns.ppm" "$tmp/none.ppm" && ! cmp -s "$tmp/ns.ppm" "$tmp/sh.ppm"; then
    ok
else
    bad "--no-shadows: not the 'shadows none' frame"
fi
run "$SH" -o "$tmp/s16.ppm" -q --shadow-size 16
if [ $status -eq 0 ] && ! cmp -s "$tmp/s16.ppm" "$tmp/sh.ppm"; then ok; else bad "--shadow-size 16 changes nothing"; fi
rm -f "$tmp"/*.ppm

# --plan: what runs and what is skipped, without rendering unless -o
run "$S/good.scene" --plan
expect "--plan" 0
if grep -qx 'light 0 (directional): attenuation: skip (directional, or kc kl kq = 1 0 0)' "$tmp/out" &&
    grep -qx 'frame: shadow pass: skip (shadows none)' "$tmp/out" &&
    grep -qx 'object 0 (tri): back faces: skip (culled: cull back)' "$tmp/out"; then ok; else bad "--plan lines"; fi
run "$S/good.scene" --plan -o "$tmp/p.png" -q
expect "--plan -o" 0
if [ -f "$tmp/p.png" ] && grep -qx 'band: 2 bands, [0-9]* empty, [0-9]* without depth test' "$tmp/out"; then ok
else bad "--plan -o: image and band line"; fi
rm -f "$tmp/p.png"
run "$S/good.scene" --plan=yes;              expect "--plan with a value" 2 "takes no value"

# --frames: numbered frames, each equal to the full redraw
run "$S/good.scene" -o "$tmp/a.png" --frames 3 --spin 0 --step 30 --band 7
expect "--frames" 0
if grep -q '^fixel-sim: frame 1: wrote .*a-0001.png (5 bands: [0-9]* drawn, [0-9]* unchanged' "$tmp/out" &&
    grep -q '^fixel-sim: 3 frames: [0-9]* of 15 bands unchanged' "$tmp/out"; then ok; else bad "--frames summary lines"; fi
run "$S/good.scene" -o "$tmp/f.png" --frames 3 --spin 0 --step 30 --band 7 --full-redraw -q
expect "--frames --full-redraw" 0
same=1
for k in 0000 0001 0002; do cmp -s "$tmp/a-$k.png" "$tmp/f-$k.png" || same=0; done
if [ $same -eq 1 ] && [ ! -e "$tmp/a-0003.png" ] && [ ! -e "$tmp/a-0000.png.tmp" ]; then ok; else bad "--frames: frames differ from the full redraw"; fi
rm -f "$tmp"/a-*.png "$tmp"/f-*.png
# a still scene: every band after the first frame is unchanged
run "$S/good.scene" -o "$tmp/s.png" --frames 2 --orbit 0
if [ $status -eq 0 ] && grep -q '^fixel-sim: frame 1: .*(2 bands: 0 drawn, 2 unchanged' "$tmp/out"; then ok
else bad "--frames --orbit 0: bands not skipped"; fi
rm -f "$tmp"/s-*.png
run "$S/good.scene" -o "$O" --frames 0;       expect "--frames 0" 2 "--frames must be 1..100000"
run "$S/good.scene" -o "$O" --frames x;       expect "--frames x" 2 "bad number"
run "$S/good.scene" -o "$O" --spin 0;         expect "--spin without --frames" 2 "need --frames"
run "$S/good.scene" -o "$O" --frames 2 --spin 5; expect "--spin past the objects" 2 "has 1 objects"
no_output "--spin past the objects" "${O%.*}-0000.${O##*.}"
run "$S/good.scene" --frames 2;               expect "--frames without -o" 2 "no output file"
run "$S/good.scene" -o "$tmp/no/such/a.png" --frames 2
expect "--frames into a missing dir" 1 "No such file or directory"

MAIN_SIM=$SIM
[ $IDS_BUILD -eq 1 ] && ids_cases "$MAIN_SIM" fixel-sim
if [ -n "$IDSIM" ]; then
    # the ID build renders the same image as the build under test
    run "$S/good.scene" -o "$tmp/plain.ppm" --shading gouraud -q
    SIM=$IDSIM
    run "$S/good.scene" -o "$tmp/ids.ppm" --shading gouraud --ids "$tmp/x.ids" -q
    if [ $status -eq 0 ] && cmp -s "$tmp/plain.ppm" "$tmp/ids.ppm"; then ok; else bad "ID build renders another image"; fi
    rm -f "$tmp/plain.ppm" "$tmp/ids.ppm" "$tmp/x.ids"
    run "$S/good.scene" --stats
    if grep -q ' ids=2560$' "$tmp/out"; then ok; else bad "ID build: --stats lacks ids=2560"; fi
    ids_cases "$IDSIM" ID-SIM
    SIM=$MAIN_SIM
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
