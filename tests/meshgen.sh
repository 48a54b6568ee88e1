#!/bin/sh
# Tests of fixel-meshgen:  sh tests/meshgen.sh path/to/fixel-meshgen
#
# - --help (program and each shape) exits 0
# - bad arguments exit non-zero, say why on stderr, and leave no output
#   file (and no FILE.tmp) behind
# - each shape's vertex, normal and triangle counts equal the formula, for
#   several parameter sets (counting v, vn and f lines)
# - every file is well formed, and an independent awk check finds every
#   triangle counter-clockwise seen from outside: cross(b - a, c - a) lies
#   on the side of each of its vertex normals
# - output is deterministic, does not depend on option order or on the
#   --opt=value spelling, has no negative zero, and the command in its
#   header regenerates it byte for byte
# - the 24 x 16 sphere equals the peer sphere, and scenes/meshes/ is what
#   tools/gen-meshes.sh writes
#
# Prints one line per failure and "N passed, N failed" last; exits 1 on
# any failure, 2 on a usage error.
set -u
set -f      # the argument lists below are split on spaces, never globbed

if [ $# -ne 1 ]; then
    echo "usage: $0 path/to/fixel-meshgen" >&2
    exit 2
fi
MG=$1
case $MG in
    /*) ;;
    *) MG=$(pwd)/$MG ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)

tmp=$(mktemp -d "${TMPDIR:-/tmp}/fixel-meshgen-test.XXXXXX") || exit 2
trap 'rm -rf "$tmp"' EXIT
trap 'exit 1' HUP INT TERM
OUT=$tmp/out.obj

passed=0
failed=0
pass() { passed=$((passed + 1)); }
fail() { failed=$((failed + 1)); echo "FAIL: $*"; }

if [ ! -x "$MG" ]; then
    fail "$MG is not an executable"
    echo "$passed passed, $failed failed"
    exit 1
fi

# ------------------------------------------------------------------ help

for args in "--help" "-h" "sphere --help" "torus --help" "cube --help" "plane --help" \
            "sphere --segments 8 --help"; do
    # shellcheck disable=SC2086
    if "$MG" $args >"$tmp/help.out" 2>"$tmp/help.err" && [ -s "$tmp/help.out" ] &&
       [ ! -s "$tmp/help.err" ] && grep -q usage "$tmp/help.out"; then
        pass
    else
        fail "'fixel-meshgen $args' should print usage on stdout and exit 0"
    fi
done

# ------------------------------------------------------------- bad input

# expect_error ARGS...: must exit non-zero, print "fixel-meshgen: ..." on
# stderr, and create neither $OUT nor $OUT.tmp.
expect_error() {
    rm -f "$OUT" "$OUT.tmp"
    if "$MG" "$@" >/dev/null 2>"$tmp/err"; then
        fail "'fixel-meshgen $*' should fail"
    elif [ -e "$OUT" ] || [ -e "$OUT.tmp" ]; then
        fail "'fixel-meshgen $*' failed but left an output file"
    elif ! grep -q '^fixel-meshgen: ' "$tmp/err"; then
        fail "'fixel-meshgen $*' failed without a 'fixel-meshgen: ...' message"
    else
        pass
    fi
}

expect_error
expect_error -o "$OUT"
expect_error bogus -o "$OUT"
expect_error --segments 8 sphere -o "$OUT"
expect_error sphere
expect_error sphere -o
expect_error sphere -o ""
expect_error sphere -o "$OUT" --segments
expect_error sphere --segments "" -o "$OUT"
while IFS= read -r args; do
    [ -n "$args" ] || continue
    # shellcheck disable=SC2086
    expect_error $args -o "$OUT"
done <<'EOF'
sphere --segments 2
sphere --segments 513
sphere --segments -3
sphere --rings 1
sphere --rings 0
sphere --segments abc
sphere --segments 3.5
sphere --segments 12x
sphere --segments 99999999999999999999999
sphere --radius 0
sphere --radius -1
sphere --radius 0.0001
sphere --radius 1001
sphere --radius nan
sphere --radius inf
sphere --radius 1e999
sphere --radius 2x
sphere --radius=
sphere --sides 8
sphere --bogus 1
sphere -x
sphere extra
torus --major 1 --minor 1
torus --minor 2
torus --sides 2
torus --segments 1
torus --rings 8
cube --size 0
cube --size abc
cube --divisions 4
plane --divisions 0
plane --divisions 513
plane --divisions 2.5
plane --size -3
plane --radius 1
EOF

# unwritable destinations
for dest in "$tmp/no/such/dir/out.obj" "$tmp/isdir"; do
    mkdir -p "$tmp/isdir"
    if "$MG" cube -o "$dest" >/dev/null 2>&1; then
        fail "writing to $dest should fail"
    elif [ -e "$dest.tmp" ] || [ ! -d "$tmp/isdir" ]; then
        fail "failed write to $dest left $dest.tmp or removed the directory"
    else
        pass
    fi
done

# ----------------------------------------------------- counts and checks

# check_obj FILE: well formed, unit normals, 9-decimal numbers, no negative
# zero, indices in range, every face wound counter-clockwise seen from the
# side its normals point to. Prints nothing if all is well.
check_obj() {
    awk '
    function num(s) {
        if (s !~ /^-?[0-9]+\.[0-9][0-9][0-9][0-9][0-9][0-9][0-9][0-9][0-9]$/) {
            err("bad number " s); return 0
        }
        if (s ~ /^-0\.0+$/) err("negative zero")
        return s + 0
    }
    function err(m) { if (nerr++ < 5) print FILENAME ":" NR ": " m }
    /^#/ || /^$/ { next }
    $1 == "v"  { if (NF != 4) err("v needs 3 numbers"); nv++
                 x[nv] = num($2); y[nv] = num($3); z[nv] = num($4); next }
    $1 == "vn" { if (NF != 4) err("vn needs 3 numbers"); nn++
                 a = num($2); b = num($3); c = num($4); nx[nn] = a; ny[nn] = b; nz[nn] = c
                 l = sqrt(a * a + b * b + c * c)
                 if (l < 1 - 1e-8 || l > 1 + 1e-8) err("normal not unit: " l)
                 next }
    $1 == "f"  {
        if (NF != 4) { err("face is not a triangle"); next }
        for (k = 1; k <= 3; k++) {
            if ($(k + 1) !~ /^[0-9]+\/\/[0-9]+$/) { err("face vertex not v//vn: " $(k + 1)); next }
            split($(k + 1), p, "/")
            vi[k] = p[1] + 0; ni[k] = p[3] + 0
            if (vi[k] < 1 || vi[k] > nv || ni[k] < 1 || ni[k] > nn) { err("index out of range"); next }
        }
        ux = x[vi[2]] - x[vi[1]]; uy = y[vi[2]] - y[vi[1]]; uz = z[vi[2]] - z[vi[1]]
        wx = x[vi[3]] - x[vi[1]]; wy = y[vi[3]] - y[vi[1]]; wz = z[vi[3]] - z[vi[1]]
        cx = uy * wz - uz * wy; cy = uz * wx - ux * wz; cz = ux * wy - uy * wx
        if (cx == 0 && cy == 0 && cz == 0) err("degenerate face")
        for (k = 1; k <= 3; k++)
            if (cx * nx[ni[k]] + cy * ny[ni[k]] + cz * nz[ni[k]] <= 0)
                err("face wound against normal " ni[k])
        next }
    { err("unexpected line: " $0) }
    ' "$1"
}

# counts FILE: "V N F", the number of v, vn and f lines.
counts() {
    awk '$1 == "v" { v++ } $1 == "vn" { n++ } $1 == "f" { f++ }
         END { printf "%d %d %d\n", v, n, f }' "$1"
}

# expect_counts "V N F" SHAPE ARGS...
expect_counts() {
    want=$1
    shift
    rm -f "$OUT"
    if ! "$MG" "$@" -o "$OUT" 2>"$tmp/err"; then
        fail "'fixel-meshgen $*' failed: $(cat "$tmp/err")"
        return
    fi
    got=$(counts "$OUT")
    if [ "$got" != "$want" ]; then
        fail "'fixel-meshgen $*': v vn f = $got, formula says $want"
    else
        pass
    fi
    problems=$(check_obj "$OUT")
    if [ -n "$problems" ]; then
        fail "'fixel-meshgen $*': $problems"
    else
        pass
    fi
    if [ -e "$OUT.tmp" ]; then
        fail "'fixel-meshgen $*' left $OUT.tmp"
    else
        pass
    fi
}

# sphere: V = N = 2 + S (R - 1), F = 2 S (R - 1)
for sr in "3 2" "4 3" "5 4" "7 5" "24 16" "32 16" "64 32"; do
    # shellcheck disable=SC2086
    set -- $sr
    v=$((2 + $1 * ($2 - 1)))
    expect_counts "$v $v $((2 * $1 * ($2 - 1)))" sphere --segments "$1" --rings "$2"
done
expect_counts "482 482 960" sphere
expect_counts "362 362 720" sphere --segments 24 --rings 16 --radius 2.5

# torus: V = N = S T, F = 2 S T
for st in "3 3" "4 5" "7 3" "48 24" "100 25"; do
    # shellcheck disable=SC2086
    set -- $st
    v=$(($1 * $2))
    expect_counts "$v $v $((2 * v))" torus --segments "$1" --sides "$2"
done
expect_counts "1152 1152 2304" torus
expect_counts "800 800 1600" torus --major 2 --minor 1.999 --segments 40 --sides 20

# cube: 24 6 12 whatever the size
expect_counts "24 6 12" cube
expect_counts "24 6 12" cube --size 0.001
expect_counts "24 6 12" cube --size 1000

# plane: V = (D + 1)^2, N = 1, F = 2 D^2
for d in 1 2 3 8 16 100; do
    expect_counts "$(((d + 1) * (d + 1))) 1 $((2 * d * d))" plane --divisions "$d"
done
expect_counts "81 1 128" plane
expect_counts "289 1 512" plane --size 40 --divisions 16

# ------------------------------------------------------------ determinism

# same_bytes DESCRIPTION "ARGS A" "ARGS B": both runs give identical files.
same_bytes() {
    # shellcheck disable=SC2086
    if "$MG" $2 -o "$tmp/a.obj" 2>/dev/null && "$MG" $3 -o "$tmp/b.obj" 2>/dev/null &&
       cmp -s "$tmp/a.obj" "$tmp/b.obj"; then
        pass
    else
        fail "$1: '$2' and '$3' differ"
    fi
}
same_bytes "repeat run" "torus --segments 100 --sides 25" "torus --segments 100 --sides 25"
same_bytes "option order" "torus --sides 25 --minor 0.4 --segments 100" \
                          "torus --segments 100 --minor 0.4 --sides 25"
same_bytes "--opt=value" "sphere --segments=12 --rings=6 --radius=0.5" \
                         "sphere --segments 12 --rings 6 --radius 0.5"
same_bytes "defaults spelled out" "sphere" "sphere --segments 32 --rings 16 --radius 1"
same_bytes "number spelling" "cube --size 2" "cube --size 2.000"

# the header's "generated by:" command reproduces the file
for args in "sphere --segments 9 --rings 5 --radius 0.35" "torus --minor 0.3 --sides 7" \
            "cube --size 1.5" "plane --divisions 3 --size 1e1"; do
    # shellcheck disable=SC2086
    "$MG" $args -o "$tmp/a.obj" 2>/dev/null
    cmd=$(sed -n 's/^# generated by: fixel-meshgen //p' "$tmp/a.obj")
    # shellcheck disable=SC2086
    if [ -n "$cmd" ] && "$MG" $cmd -o "$tmp/b.obj" 2>/dev/null && cmp -s "$tmp/a.obj" "$tmp/b.obj"; then
        pass
    else
        fail "'$args': the header command '$cmd' does not reproduce the file"
    fi
done

# an existing output file is replaced
echo stale >"$OUT"
if "$MG" cube -o "$OUT" 2>/dev/null && [ "$(counts "$OUT")" = "24 6 12" ]; then
    pass
else
    fail "an existing output file is not replaced"
fi

# the UV sphere has the peer sphere's layout: same vertices, normals and
# faces (the peer file writes some zeros as -0.000000000)
peer=$root/scenes/peer/sphere.obj
if [ -f "$peer" ]; then
    "$MG" sphere --segments 24 --rings 16 -o "$tmp/s.obj" 2>/dev/null
    grep -v '^#' "$tmp/s.obj" >"$tmp/mine"
    grep -v '^#' "$peer" | sed 's/-0\.000000000/0.000000000/g' >"$tmp/theirs"
    if cmp -s "$tmp/mine" "$tmp/theirs"; then
        pass
    else
        fail "sphere --segments 24 --rings 16 differs from $peer"
    fi
fi

# scenes/meshes/ is exactly what tools/gen-meshes.sh writes
if [ -f "$root/tools/gen-meshes.sh" ]; then
    if sh "$root/tools/gen-meshes.sh" --check "$MG" >"$tmp/gen.out" 2>&1; then
        pass
    else
        fail "tools/gen-meshes.sh --check: $(cat "$tmp/gen.out")"
    fi
    for f in "$root"/scenes/meshes/*.obj; do
        [ -f "$f" ] || continue
        problems=$(check_obj "$f")
        if [ -n "$problems" ]; then fail "$problems"; else pass; fi
    done
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
