#!/bin/sh
# Measures fixel's depth resolution: the smallest distance d between two
# parallel quads (the farther drawn first, in another colour) at which the
# nearer one wins every pixel, for several near planes and depths w.
# (depths chosen off the values where near / w * 2^16 is an integer, where
# the quantisation step falls exactly between the two)
# Prints "near W: d (predicted w^2 / (near 2^16))". README "Ranges" quotes it.
#
#   sh tools/depth-resolution.sh [FIXEL_SIM]      (default build/fixel-sim)
SIM=${1:-build/fixel-sim}
T=$(mktemp -d "${TMPDIR:-/tmp}/fixel-depth.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT INT TERM
printf 'v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n' > "$T/quad.obj"
# 8 x 8 pixels, all (255, 0, 0)
{ printf 'P6\n8 8\n255\n'; i=0; while [ $i -lt 64 ]; do printf '\377\000\000'; i=$((i + 1)); done; } > "$T/red.ppm"

# resolved NEAR W DRAW: 1 when the quad at W wins over the one at W + DRAW/65536
resolved() {
    far=$(awk -v n="$1" -v w="$2" 'BEGIN { f = 4 * w; if (f > 65536 * n) f = 65536 * n; print f }')
    cat > "$T/s.scene" <<EOS
fixel 1
size 8 8
camera eye 0 0 0 target 0 0 -1 up 0 1 0 fov 10 near $1 far $far
ambient 1 1 1
material green ambient 0 1 0 diffuse 0 0 0 specular 0 0 0 shininess 1
material red ambient 1 0 0 diffuse 0 0 0 specular 0 0 0 shininess 1
mesh q quad.obj
object q material green shading flat scale $2 translate 0 0 -$(awk -v w="$2" -v d="$3" 'BEGIN { printf "%.10f", w + d / 65536 }')
object q material red shading flat scale $2 translate 0 0 -$2
EOS
    "$SIM" "$T/s.scene" -o "$T/o.ppm" -q || exit 1
    cmp -s "$T/o.ppm" "$T/red.ppm"
}

for near in 0.25 0.01; do
    for w in 1.3 10.7 103 1030; do
        awk -v n=$near -v w=$w 'BEGIN { exit !(w <= 65536 * n / 4 && w <= 8000) }' || continue
        lo=0
        hi=1
        while ! resolved $near $w $hi; do
            hi=$((hi * 2))
            [ $hi -gt 1073741824 ] && break
        done
        while [ $((hi - lo)) -gt 1 ]; do
            mid=$(((lo + hi) / 2))
            if resolved $near $w $mid; then hi=$mid; else lo=$mid; fi
        done
        awk -v n=$near -v w=$w -v d=$hi 'BEGIN { printf "near %s w %s: d = %.6g (predicted w^2 / (near 2^16) = %.6g)\n", n, w, d / 65536, w * w / (n * 65536) }'
    done
done
