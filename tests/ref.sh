#!/bin/sh
# Checks of the yardstick renderer (fixel-ref) and the metrics tool
# (fixel-diff): command line, parse errors, exact pixel values of tiny
# hand-made scenes, the top-left fill rule and watertight shared edges,
# near/far clipping, exact shadows, and the metrics of identical images.
#
#   sh tests/ref.sh [BUILD_DIR]      (default: build)
#
# The last line is "N passed, N failed"; the exit status is 1 on any failure.

B=${1:-build}
REF=$B/fixel-ref
DIFF=$B/fixel-diff
pass=0
fail=0

ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
# check DESCRIPTION COMMAND...: passes when COMMAND succeeds
check() {
    d=$1
    shift
    if "$@"; then ok; else bad "$d"; fi
}

for p in "$REF" "$DIFF"; do
    if [ ! -x "$p" ]; then
        echo "FAIL: $p not built"
        echo "0 passed, 1 failed"
        exit 1
    fi
done

T=$(mktemp -d "${TMPDIR:-/tmp}/fixel-ref-test.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT INT TERM

# map_values FILE: the uint32 LE values of an FXID/FXCN file, one per line
map_values() {
    od -An -v -tu1 "$1" | awk '{
        for (i = 1; i <= NF; i++) {
            n++
            if (n <= 12) continue
            k = (n - 13) % 4
            v += $i * (k == 0 ? 1 : k == 1 ? 256 : k == 2 ? 65536 : 16777216)
            if (k == 3) { print v; v = 0 }
        }
    }'
}
# pgm_values FILE HEADER_BYTES: the bytes of a P5 file after its header
pgm_values() { od -An -v -tu1 -j"$2" "$1" | awk '{ for (i = 1; i <= NF; i++) print $i }'; }
# ppm_pixel FILE SIDE X Y: "R G B" of pixel (X, Y) of a SIDE x SIDE P6 file
ppm_pixel() {
    hl=$(printf 'P6\n%s %s\n255\n' "$2" "$2" | wc -c)
    od -An -v -tu1 -j$((hl + 3 * ($4 * $2 + $3))) -N3 "$1" | awk '{ print $1, $2, $3 }'
}
# diff_exact A B: fixel-diff reports psnr inf and max error 0
diff_exact() {
    out=$("$DIFF" "$1" "$2" 2>&1) || { echo "$out"; return 1; }
    echo "$out" | grep -q '^psnr: inf$' && echo "$out" | grep -q '^max abs error: 0 LSB$' ||
        { echo "$out"; return 1; }
}

# ---------------------------------------------------------------- CLI ----
check "fixel-ref --help exits 0" sh -c "'$REF' --help | grep -q usage"
check "fixel-diff --help exits 0" sh -c "'$DIFF' --help | grep -q usage"

cat > "$T/left.obj" <<'EOF'
# one quad, counter-clockwise seen from +z: world x in [-2, 0]
v -2 -2 0
v 0 -2 0
v 0 2 0
v -2 2 0
f 1 2 3 4
EOF
cat > "$T/ambient.scene" <<'EOF'
fixel 1
size 8 8
background 0 0 1
# fov 90 at distance 1: world x = -1..1 maps exactly to pixels 0..8
camera eye 0 0 1 target 0 0 0 up 0 1 0 fov 90 near 0.5 far 10
ambient 1 1 1
material m ambient 0.2 0.4 0.6 diffuse 0 0 0 specular 0 0 0 shininess 1
mesh quad left.obj
object quad material m
EOF

expect_fail() { # DESCRIPTION COMMAND... : non-zero exit, no $T/o.* left behind
    d=$1
    shift
    rm -f "$T"/o.*
    if "$@" > "$T/stdout" 2> "$T/stderr"; then
        bad "$d: exit 0"
    elif ls "$T"/o.* > /dev/null 2>&1; then
        bad "$d: an output file was written"
    else
        ok
    fi
}
expect_fail "fixel-ref unknown flag" "$REF" "$T/ambient.scene" -o "$T/o.ppm" --bogus
expect_fail "fixel-ref without -o" "$REF" "$T/ambient.scene"
expect_fail "fixel-ref -o without a file" "$REF" "$T/ambient.scene" -o
expect_fail "fixel-ref without a scene" "$REF" -o "$T/o.ppm"
expect_fail "fixel-ref bad --shading" "$REF" "$T/ambient.scene" -o "$T/o.ppm" --shading smooth
expect_fail "fixel-ref missing scene file" "$REF" "$T/none.scene" -o "$T/o.ppm"
expect_fail "fixel-diff unknown flag" "$DIFF" a.ppm b.ppm --bogus
expect_fail "fixel-diff one image" "$DIFF" "$T/ambient.scene"
expect_fail "fixel-diff unreadable images" "$DIFF" "$T/none1.ppm" "$T/none2.ppm"

# --------------------------------------------------------- parse errors ----
# broken NAME LINE TEXT: the scene TEXT must fail with "NAME.scene:LINE:" on
# stderr and write neither the image nor the ID file.
broken() {
    name=$1
    line=$2
    printf '%s\n' "$3" > "$T/$name.scene"
    rm -f "$T"/o.*
    if "$REF" "$T/$name.scene" -o "$T/o.ppm" --ids "$T/o.ids" 2> "$T/stderr"; then
        bad "broken scene $name: exit 0"
    elif ! grep -q "^$T/$name.scene:$line: " "$T/stderr"; then
        bad "broken scene $name: expected '$name.scene:$line: ...', got: $(cat "$T/stderr")"
    elif ls "$T"/o.* > /dev/null 2>&1; then
        bad "broken scene $name: an output file was written"
    else
        ok
    fi
}
HEAD='fixel 1
size 8 8
camera eye 0 0 1 target 0 0 0 up 0 1 0 fov 90 near 0.5 far 10'
broken unknown_statement 4 "$HEAD
bogus 1 2 3"
broken bad_number 2 'fixel 1
size 8 x'
broken out_of_range 2 'fixel 1
size 0 8'
broken not_integer 2 'fixel 1
size 8.5 8'
broken no_header 1 'size 8 8'
broken bad_version 2 '# comment first
fixel 2'
broken missing_camera 3 'fixel 1
size 8 8
background 0 0 0'
broken fov_range 3 'fixel 1
size 8 8
camera eye 0 0 1 target 0 0 0 up 0 1 0 fov 180 near 0.5 far 10'
broken camera_missing_far 2 'fixel 1
camera eye 0 0 1 target 0 0 0 up 0 1 0 fov 60 near 0.5'
broken near_far 2 'fixel 1
camera eye 0 0 1 target 0 0 0 up 0 1 0 fov 60 near 2 far 1'
broken colour_range 4 "$HEAD
ambient 0.5 1.5 0"
broken missing_value 4 "$HEAD
light point pos 0 0 1 diffuse 1 1 1 specular 1 1"
broken light_keyword 4 "$HEAD
light directional dir 0 0 -1 diffuse 1 1 1 specular 1 1 1 atten 1 0 0"
broken atten_zero 4 "$HEAD
light point pos 0 0 1 diffuse 1 1 1 specular 1 1 1 atten 0 0 0"
broken cutoff_range 4 "$HEAD
light spot pos 0 0 1 dir 0 0 -1 cutoff 91 exponent 1 diffuse 1 1 1 specular 1 1 1"
broken shininess_range 4 "$HEAD
material m ambient 0 0 0 diffuse 0 0 0 specular 0 0 0 shininess 0.5"
broken unknown_mesh 5 "$HEAD
material m ambient 0 0 0 diffuse 0 0 0 specular 0 0 0 shininess 1
object nomesh material m"
broken unknown_material 5 "$HEAD
mesh quad left.obj
object quad material none"
broken missing_mesh_file 4 "$HEAD
mesh quad does-not-exist.obj"
broken shadow_n 4 "$HEAD
shadows buffer 4"
broken duplicate_size 4 "$HEAD
size 4 4"
broken nan 4 "$HEAD
ambient nan 0 0"
# an OBJ error is reported at the OBJ's own line
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n' > "$T/bad.obj"
printf '%s\nmesh bad bad.obj\n' "$HEAD" > "$T/badobj.scene"
rm -f "$T"/o.*
if "$REF" "$T/badobj.scene" -o "$T/o.ppm" 2> "$T/stderr"; then
    bad "OBJ error: exit 0"
elif ! grep -q "^$T/bad.obj:5: " "$T/stderr"; then
    bad "OBJ error: expected 'bad.obj:5: ...', got: $(cat "$T/stderr")"
elif [ -e "$T/o.ppm" ]; then
    bad "OBJ error: output written"
else
    ok
fi

# ---------------------------------------------------- exact pixel values ----
# expected_left R G B: 8x8 PPM, columns 0-3 (octal R G B), 4-7 blue (0,0,255)
expected_left() {
    {
        printf 'P6\n8 8\n255\n'
        y=0
        while [ $y -lt 8 ]; do
            x=0
            while [ $x -lt 8 ]; do
                if [ $x -lt 4 ]; then printf "\\$1\\$2\\$3"; else printf '\000\000\377'; fi
                x=$((x + 1))
            done
            y=$((y + 1))
        done
    } > "$T/expected.ppm"
}
expected_left 063 146 231 # 51 102 153 = round(255 * (0.2 0.4 0.6))
for fmt in ppm png; do
    if "$REF" "$T/ambient.scene" -o "$T/ambient.$fmt"; then
        check "ambient quad, $fmt output, exact" diff_exact "$T/ambient.$fmt" "$T/expected.ppm"
    else
        bad "ambient quad, $fmt: fixel-ref failed"
    fi
done

# the same colours from a directional light along the view axis (s.m = 1),
# for each shading mode; the specular material is black
sed -e 's/^ambient 1 1 1$/light directional dir 0 0 -1 diffuse 1 1 1 specular 1 1 1/' \
    -e 's/ambient 0.2 0.4 0.6 diffuse 0 0 0/ambient 0 0 0 diffuse 0.2 0.4 0.6/' \
    "$T/ambient.scene" > "$T/diffuse.scene"
for sh in flat gouraud phong; do
    if "$REF" "$T/diffuse.scene" -o "$T/diffuse-$sh.ppm" --shading $sh; then
        check "diffuse quad, $sh, exact" diff_exact "$T/diffuse-$sh.ppm" "$T/expected.ppm"
    else
        bad "diffuse quad, $sh: fixel-ref failed"
    fi
done

# back-face culling: the same quad wound clockwise is dropped with cull back
# (all background) and drawn with cull none
sed 's/^f 1 2 3 4$/f 1 4 3 2/' "$T/left.obj" > "$T/leftcw.obj"
sed 's/left.obj/leftcw.obj/' "$T/ambient.scene" > "$T/cw.scene"
sed 's/^object quad material m$/object quad material m cull none/' "$T/cw.scene" > "$T/cwnone.scene"
expected_left 000 000 377
"$REF" "$T/cw.scene" -o "$T/cw.ppm" && check "clockwise quad culled" diff_exact "$T/cw.ppm" "$T/expected.ppm"
expected_left 063 146 231
"$REF" "$T/cwnone.scene" -o "$T/cwnone.ppm" &&
    check "clockwise quad drawn with cull none" diff_exact "$T/cwnone.ppm" "$T/expected.ppm"

# ------------------------------------------- fill rule and shared edges ----
# A square with corners exactly on pixel centres (0.5, 0.5) .. (6.5, 6.5),
# split by its diagonal. Top-left rule: the left (x = 0.5) and top (y = 0.5)
# edges are in, the right and bottom ones out: pixels 0..5 x 0..5, each
# covered once. The diagonal is the left edge of triangle 1 (upper right)
# and the right edge of triangle 2: pixels on it belong to triangle 1.
cat > "$T/split.obj" <<'EOF'
# screen x = 4 (X + 1), y = 4 (1 - Y): -0.875 -> 0.5, 0.625 -> 6.5
v -0.875 0.875 0
v 0.625 0.875 0
v 0.625 -0.625 0
v -0.875 -0.625 0
f 1 3 2
f 1 4 3
EOF
sed 's/left.obj/split.obj/' "$T/ambient.scene" > "$T/split.scene"
# check_square NAME EXPR: ids/coverage of $T/NAME against the exact square;
# EXPR is the awk expression of the expected ID at (x, y) inside it
check_square() {
    map_values "$T/$1.ids" > "$T/ids.txt"
    map_values "$T/$1.cnt" > "$T/cnt.txt"
    paste "$T/ids.txt" "$T/cnt.txt" | awk -v name="$1" '
        {
            p = NR - 1; x = p % 8; y = int(p / 8); id = $1; cnt = $2
            in_sq = x <= 5 && y <= 5
            want = in_sq ? ('"$2"') : 0
            if (cnt != (in_sq ? 1 : 0) || id != want) {
                printf "%s: pixel (%d,%d): id %d (want %d), covered %d times\n", name, x, y, id, want, cnt
                bad++
            }
        }
        END { if (NR != 64) { print name ": " NR " values"; bad++ } exit bad ? 1 : 0 }'
}
if "$REF" "$T/split.scene" -o "$T/split.ppm" --ids "$T/split.ids" --coverage "$T/split.cnt"; then
    check "split square: top-left rule, diagonal covered once" check_square split 'x >= y ? 1 : 2'
else
    bad "split square: fixel-ref failed"
fi

# A fan of 8 triangles around a vertex exactly on the pixel centre (3.5, 3.5),
# ring vertices on pixel centres too: every pixel of the square once.
cat > "$T/fan.obj" <<'EOF'
v -0.125 0.125 0
v 0.625 0.125 0
v 0.625 0.875 0
v -0.125 0.875 0
v -0.875 0.875 0
v -0.875 0.125 0
v -0.875 -0.625 0
v -0.125 -0.625 0
v 0.625 -0.625 0
f 1 2 3
f 1 3 4
f 1 4 5
f 1 5 6
f 1 6 7
f 1 7 8
f 1 8 9
f 1 9 2
EOF
sed 's/left.obj/fan.obj/' "$T/ambient.scene" > "$T/fan.scene"
if "$REF" "$T/fan.scene" -o "$T/fan.ppm" --ids "$T/fan.ids" --coverage "$T/fan.cnt"; then
    check "fan around a pixel centre: each pixel once" check_square fan 'id >= 1 && id <= 8 ? id : -1'
else
    bad "fan: fixel-ref failed"
fi

# A flat mesh of many small triangles at arbitrary (non-pixel-aligned)
# positions, rotated and viewed in perspective: no pixel is covered twice,
# no row of the (convex) silhouette has a hole, and exactly the covered
# pixels carry an ID.
awk 'BEGIN {
    n = 12
    for (j = 0; j <= n; j++) for (i = 0; i <= n; i++)
        printf "v %.6f %.6f 0\n", -1.1 + 2.2 * i / n + 0.013 * (j % 3), -1.1 + 2.2 * j / n
    for (j = 0; j < n; j++) for (i = 0; i < n; i++) {
        a = j * (n + 1) + i + 1; b = a + 1; c = a + n + 2; d = a + n + 1
        if ((i + j) % 2) { printf "f %d %d %d\nf %d %d %d\n", a, b, c, a, c, d }
        else { printf "f %d %d %d\nf %d %d %d\n", a, b, d, b, c, d }
    }
}' > "$T/mesh.obj"
cat > "$T/mesh.scene" <<'EOF'
fixel 1
size 40 32
camera eye 0.3 -0.2 2.2 target 0 0 0 up 0.1 1 0 fov 70 near 0.5 far 10
ambient 1 1 1
material m ambient 0.5 0.5 0.5 diffuse 0 0 0 specular 0 0 0 shininess 1
mesh m mesh.obj
object m material m rotate 10 -20 33 scale 1.3 0.9 1
EOF
if "$REF" "$T/mesh.scene" -o "$T/mesh.ppm" --ids "$T/mesh.ids" --coverage "$T/mesh.cnt"; then
    map_values "$T/mesh.ids" > "$T/ids.txt"
    map_values "$T/mesh.cnt" > "$T/cnt.txt"
    check "perspective mesh: every pixel covered at most once, ID iff covered" sh -c "paste '$T/ids.txt' '$T/cnt.txt' | awk '
        { if (\$2 > 1 || (\$2 == 1) != (\$1 > 0)) bad++; if (\$2) cov++ }
        END { if (NR != 1280 || cov < 300) bad++; exit bad ? 1 : 0 }'"
    # the silhouette is convex, so no hole: every covered row is one run
    check "perspective mesh: no holes inside" sh -c "awk '{ r = int((NR - 1) / 40); c = (NR - 1) % 40
        if (\$1 > 0) { if ((r in last) && c != last[r] + 1) gap = 1; last[r] = c } }
        END { exit gap ? 1 : 0 }' '$T/ids.txt'"
else
    bad "perspective mesh: fixel-ref failed"
fi

# Depth ties: equal depth keeps the first drawn. Two objects with the very
# same quad: every pixel shows object 1's triangles (IDs 1, 2), never
# object 2's (3, 4); a mesh repeating each triangle shows the first copy
# (IDs 5 and 7 of 5..8, never 6 or 8).
cat > "$T/twice.obj" <<'EOF'
v -2 -2 0
v 0 -2 0
v 0 2 0
v -2 2 0
f 1 2 3
f 1 2 3
f 1 3 4
f 1 3 4
EOF
cat > "$T/ties.scene" <<'EOF'
fixel 1
size 8 8
camera eye 0.1 0.2 1 target 0 0 0 up 0 1 0 fov 90 near 0.25 far 10
ambient 1 1 1
material m ambient 0.2 0.4 0.6 diffuse 0 0 0 specular 0 0 0 shininess 1
material n ambient 0.6 0.4 0.2 diffuse 0 0 0 specular 0 0 0 shininess 1
mesh quad left.obj
mesh twice twice.obj
object quad material m rotate 5 10 15
object quad material n rotate 5 10 15
object twice material m translate 2.2 0 -0.5
EOF
if "$REF" "$T/ties.scene" -o "$T/ties.ppm" --ids "$T/ties.ids"; then
    map_values "$T/ties.ids" | awk '{ if ($1 == 3 || $1 == 4 || $1 == 6 || $1 == 8) bad++
            if ($1 == 1 || $1 == 2) a++; if ($1 == 5 || $1 == 7) b++ }
        END { exit (bad || !a || !b || NR != 64) ? 1 : 0 }' && ok ||
        bad "depth ties: a later surface of equal depth won"
else
    bad "depth ties: fixel-ref failed"
fi

# ------------------------------------------------------------- clipping ----
# A floor y = -0.5 from z = -10 to z = +10 crosses the near plane (it runs
# behind the eye) and the far plane: clipped, not dropped. Rows 4..7 (below
# the horizon) show it, rows 0..3 do not.
cat > "$T/floor.obj" <<'EOF'
v -10 -0.5 -10
v 10 -0.5 -10
v 10 -0.5 10
v -10 -0.5 10
f 1 4 3 2
EOF
sed 's/left.obj/floor.obj/' "$T/ambient.scene" > "$T/floor.scene"
if "$REF" "$T/floor.scene" -o "$T/floor.ppm" --ids "$T/floor.ids"; then
    map_values "$T/floor.ids" | awk '{ p = NR - 1; y = int(p / 8)
        if ((y >= 4) != ($1 > 0)) bad++ } END { exit (bad || NR != 64) ? 1 : 0 }' && ok ||
        bad "floor through near and far planes: not clipped to the lower half"
else
    bad "floor: fixel-ref failed"
fi

# With far 3 the floor under row 4 (depth 4) is beyond the far plane, row 5
# (depth 4/3) is not: rows 5..7 only.
sed 's/far 10$/far 3/' "$T/floor.scene" > "$T/floorfar.scene"
if "$REF" "$T/floorfar.scene" -o "$T/floorfar.ppm" --ids "$T/floorfar.ids"; then
    map_values "$T/floorfar.ids" | awk '{ p = NR - 1; y = int(p / 8)
        if ((y >= 5) != ($1 > 0)) bad++ } END { exit (bad || NR != 64) ? 1 : 0 }' && ok ||
        bad "floor through the far plane at 3: not clipped to rows 5..7"
else
    bad "floor, far 3: fixel-ref failed"
fi

# -------------------------------------------------------------- shadows ----
# Ground z = 0 filling the view, a square occluder x, y in [-0.25, 0.25] at
# z = 0.5, a directional light along (1, 0, -1): the occluder's shadow on the
# ground spans x in [0.25, 0.75], y in [-0.25, 0.25], i.e. pixel columns 5-6,
# rows 3-4; column 5 is hidden behind the occluder itself.
cat > "$T/ground.obj" <<'EOF'
v -2 -2 0
v 2 -2 0
v 2 2 0
v -2 2 0
f 1 2 3 4
EOF
cat > "$T/occ.obj" <<'EOF'
v -0.25 -0.25 0.5
v 0.25 -0.25 0.5
v 0.25 0.25 0.5
v -0.25 0.25 0.5
f 1 2 3 4
EOF
cat > "$T/shadow.scene" <<'EOF'
fixel 1
size 8 8
camera eye 0 0 1 target 0 0 0 up 0 1 0 fov 90 near 0.25 far 10
ambient 0.2 0.2 0.2
light directional dir 1 0 -1 diffuse 1 1 1 specular 0 0 0 shadow
material m ambient 1 1 1 diffuse 0.4 0.4 0.4 specular 0 0 0 shininess 1
mesh ground ground.obj
mesh occ occ.obj
object ground material m
object occ material m
shadows buffer 64
EOF
sed 's/^shadows buffer 64$/shadows plane 0 0 1 0/' "$T/shadow.scene" > "$T/shadowp.scene"
for mode in buffer plane; do
    s=$T/shadow.scene
    [ $mode = plane ] && s=$T/shadowp.scene
    if "$REF" "$s" -o "$T/sh-$mode.ppm" --shadow-mask "$T/sh-$mode.pgm"; then
        pgm_values "$T/sh-$mode.pgm" 9 | awk -v mode=$mode '{ p = NR - 1; x = p % 8; y = int(p / 8)
            occ = x >= 2 && x <= 5 && y >= 2 && y <= 5
            want = (x == 6 && (y == 3 || y == 4)) ? 2 : (occ && mode == "plane") ? 0 : 1
            if ($1 != want) { printf "%s: mask (%d,%d) = %d, want %d\n", mode, x, y, $1, want; bad++ } }
            END { exit (bad || NR != 64) ? 1 : 0 }' && ok || bad "shadow mask, $mode"
        # in shadow: ambient only, 0.2 -> 51; lit ground: 0.2 + 0.4 cos 45
        check "shadowed pixel is ambient only ($mode)" test "$(ppm_pixel "$T/sh-$mode.ppm" 8 6 3)" = "51 51 51"
        check "lit pixel is lit ($mode)" test "$(ppm_pixel "$T/sh-$mode.ppm" 8 7 3)" = "123 123 123"
    else
        bad "shadow scene ($mode): fixel-ref failed"
    fi
done

# No self-shadowing: the rotated, perspective mesh lit from the front by two
# shadow lights with nothing in between: every covered pixel is lit.
sed -e 's/^ambient 1 1 1$/light point pos 0.5 0.4 3 diffuse 1 1 1 specular 1 1 1 shadow\
light directional dir -0.2 0.1 -1 diffuse 1 1 1 specular 1 1 1 shadow\
shadows buffer 128/' -e 's/^object m material m /object m material m shading phong /' \
    "$T/mesh.scene" > "$T/acne.scene"
if "$REF" "$T/acne.scene" -o "$T/acne.ppm" --shadow-mask "$T/acne.pgm" --ids "$T/acne.ids"; then
    map_values "$T/acne.ids" > "$T/ids.txt"
    pgm_values "$T/acne.pgm" 11 | paste "$T/ids.txt" - | awk '{ if (($1 > 0 ? 1 : 0) != $2) bad++ }
        END { exit (bad || NR != 1280) ? 1 : 0 }' && ok || bad "self-shadowing on an unoccluded surface"
else
    bad "self-shadowing scene: fixel-ref failed"
fi

# ---------------------------------------------------------- fixel-diff ----
"$REF" "$T/mesh.scene" -o "$T/mesh.png" > /dev/null 2>&1
self=$("$DIFF" "$T/mesh.png" "$T/mesh.png")
check "fixel-diff self: exit 0" test $? -eq 0
check "fixel-diff self: psnr inf" sh -c "echo '$self' | grep -q '^psnr: inf$'"
check "fixel-diff self: 100% within 1 LSB" sh -c "echo '$self' | grep -q '^within 1 LSB: 100.00% of pixels$'"
check "fixel-diff self: 100% within 2 LSB" sh -c "echo '$self' | grep -q '^within 2 LSB: 100.00% of pixels$'"
check "fixel-diff self: coverage not measured" sh -c "echo '$self' | grep -q '^coverage: not measured$'"
self=$("$DIFF" "$T/mesh.png" "$T/mesh.ppm" --ids-test "$T/mesh.ids" --ids-ref "$T/mesh.ids" --heatmap "$T/heat.ppm")
check "fixel-diff png vs ppm of one render: identical" sh -c "echo '$self' | grep -q '^psnr: inf$'"
check "fixel-diff same IDs: no coverage difference" sh -c "echo '$self' | grep -q '^coverage differs: 0.00% of pixels (0)$'"
check "fixel-diff heat map of identical images is black" sh -c "od -An -v -tu1 -j$(printf 'P6\n40 32\n255\n' | wc -c) '$T/heat.ppm' | awk '{ for (i = 1; i <= NF; i++) { n++; if (\$i) bad++ } } END { exit (bad || n != 3840) ? 1 : 0 }'"
csv=$("$DIFF" "$T/mesh.png" "$T/mesh.png" --csv-header)
check "fixel-diff --csv-header: header and one line of 22 fields" sh -c "echo '$csv' | awk -F, '{ if (NF != 22) bad++ } END { exit (bad || NR != 2) ? 1 : 0 }'"
check "fixel-diff --csv: psnr inf, 100%" sh -c "echo '$csv' | sed -n 2p | grep -q ',40,32,inf,0.000000,0,100.000000,100.000000,'"
# a known difference: the ambient quad against its blue-only version
expected_left 000 000 377
out=$("$DIFF" "$T/ambient.ppm" "$T/expected.ppm" --ids-test "$T/split.ids" --ids-ref "$T/fan.ids")
check "fixel-diff known error: max 102 LSB" sh -c "echo '$out' | grep -q '^max abs error: 102 LSB$'"
check "fixel-diff known error: half the pixels within 1 LSB" sh -c "echo '$out' | grep -q '^within 1 LSB: 50.00% of pixels$'"
expect_fail "fixel-diff different sizes" "$DIFF" "$T/ambient.ppm" "$T/mesh.ppm"
expect_fail "fixel-diff ID file of another size" "$DIFF" "$T/ambient.ppm" "$T/ambient.ppm" --ids-test "$T/mesh.ids" --ids-ref "$T/mesh.ids"
expect_fail "fixel-diff only one ID file" "$DIFF" "$T/ambient.ppm" "$T/ambient.ppm" --ids-test "$T/split.ids"
expect_fail "fixel-diff ID file that is not one" "$DIFF" "$T/ambient.ppm" "$T/ambient.ppm" --ids-test "$T/split.cnt" --ids-ref "$T/split.ids"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
