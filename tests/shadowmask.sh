#!/bin/sh
# Shadow masks: fixel-sim --shadow-mask (ID builds), fixel-diff --shadow-test/
# --shadow-ref, and the shadow agreement of a bundled scene with fixel-ref's
# exact ray-cast shadows (>= 99 %, the shadow issue's target at N = 64), and
# of the ground-plane scene (>= 99.5 % on the plane, the same at every band
# height and in every shading mode; no receiver off the plane).
#   sh tests/shadowmask.sh BUILD_DIR ID_BUILD_DIR
# Last line "N passed, N failed"; exit 1 on any failure.
B=${1:-build}
IB=${2:-build/ids}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL $*"; }

S=scenes/shadow/grazing.scene
if "$IB/fixel-sim" "$S" -o "$T/a.png" --shadow-mask "$T/a.pgm" -q; then ok; else no "fixel-sim --shadow-mask failed"; fi
if [ "$(head -c 15 "$T/a.pgm" | tr '\n' ' ')" = "P5 240 240 2 " ]; then ok; else no "mask header: $(head -c 15 "$T/a.pgm" | od -c | head -2)"; fi
out=$("$B/fixel-diff" "$T/a.png" "$T/a.png" --shadow-test "$T/a.pgm" --shadow-ref "$T/a.pgm")
case $out in *"shadow agreement: 100.00%"*) ok ;; *) no "self agreement: $out" ;; esac
if "$B/fixel-diff" "$T/a.png" "$T/a.png" --shadow-test "$T/a.pgm" >/dev/null 2>&1; then no "--shadow-test alone accepted"; else ok; fi
printf 'P5\n2 2\n255\n\0\0\0\0' >"$T/bad.pgm"
if "$B/fixel-diff" "$T/a.png" "$T/a.png" --shadow-test "$T/bad.pgm" --shadow-ref "$T/a.pgm" >/dev/null 2>&1; then no "bad mask accepted"; else ok; fi
if "$B/fixel-sim" "$S" -o "$T/b.png" --shadow-mask "$T/b.pgm" -q 2>/dev/null; then no "non-ID build accepted --shadow-mask"; else ok; fi
if [ ! -e "$T/b.png" ] && [ ! -e "$T/b.pgm" ]; then ok; else no "output left by a refused run"; fi
"$B/fixel-ref" "$S" -o "$T/r.png" --shadow-mask "$T/r.pgm" >/dev/null 2>&1
agree=$("$B/fixel-diff" "$T/a.png" "$T/r.png" --shadow-test "$T/a.pgm" --shadow-ref "$T/r.pgm" | sed -n 's/^shadow agreement: \([0-9.]*\)%.*/\1/p')
if [ -n "$agree" ] && awk -v a="$agree" 'BEGIN { exit !(a >= 99.0) }'; then ok; else no "agreement with fixel-ref ${agree:-?} % < 99 %"; fi
echo "shadow agreement with fixel-ref on $S: $agree %"

# Ground-plane mode: only the plane receives.
P=scenes/shadow/plane.scene
for sh in flat gouraud phong; do
    "$B/fixel-ref" "$P" -o "$T/pr-$sh.png" --shadow-mask "$T/pr-$sh.pgm" --shading $sh >/dev/null 2>&1
    for band in 1 16 240; do
        "$IB/fixel-sim" "$P" -o "$T/p-$sh-$band.png" --shadow-mask "$T/p-$sh-$band.pgm" --shading $sh --band $band -q
    done
    if cmp -s "$T/p-$sh-1.png" "$T/p-$sh-240.png" && cmp -s "$T/p-$sh-16.png" "$T/p-$sh-240.png" &&
        cmp -s "$T/p-$sh-1.pgm" "$T/p-$sh-240.pgm"; then ok; else no "plane $sh: frames differ between band heights"; fi
    pa=$("$B/fixel-diff" "$T/p-$sh-16.png" "$T/pr-$sh.png" --shadow-test "$T/p-$sh-16.pgm" --shadow-ref "$T/pr-$sh.pgm" | sed -n 's/^shadow agreement: \([0-9.]*\)%.*/\1/p')
    if [ -n "$pa" ] && awk -v a="$pa" 'BEGIN { exit !(a >= 99.5) }'; then ok; else no "plane $sh: agreement ${pa:-?} % < 99.5 %"; fi
    echo "shadow agreement with fixel-ref on $P ($sh): $pa %"
done
# a lit plane with no caster but itself: no pixel in shadow (no acne)
mkdir -p "$T/scenes/shadow" && cp -r scenes/meshes "$T/scenes/" &&
    sed -e 's/^\(object \(sphere\|cube\|torus\) .*\)$/\1 cast off/' "$P" >"$T/scenes/shadow/nocast.scene"
"$IB/fixel-sim" "$T/scenes/shadow/nocast.scene" -o "$T/nc.png" --shadow-mask "$T/nc.pgm" -q
nc=$(tail -c 57600 "$T/nc.pgm" | od -An -v -tu1 | tr -s ' ' '\n' | grep -c '^2$')
nt=$(tail -c 57600 "$T/nc.pgm" | od -An -v -tu1 | tr -s ' ' '\n' | grep -c '^1$')
if [ "$nc" -eq 0 ] && [ "$nt" -gt 10000 ]; then ok; else no "lit plane without casters: $nc shadowed of $((nc + nt))"; fi
# the receivers (mask value 1 or 2) of both are the same pixels: the plane's
tested=$(tail -c 57600 "$T/p-phong-16.pgm" | od -An -v -tu1 | tr -s ' ' '\n' | grep -c '^[12]$')
reft=$(tail -c 57600 "$T/pr-phong.pgm" | od -An -v -tu1 | tr -s ' ' '\n' | grep -c '^[12]$')
if [ "$tested" -gt 10000 ] && [ $((tested - reft)) -le 100 ] && [ $((reft - tested)) -le 100 ]; then ok; else no "plane receivers: $tested vs fixel-ref $reft"; fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
