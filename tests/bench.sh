#!/bin/sh
# Tests of the benchmark's report writer (fixel-benchplot) on small
# hand-written CSVs: the Pareto frontier, empty columns, the targets table,
# the plots, and bad CSVs rejected with FILE:LINE and no output. The
# benchmark itself (make bench) is not run: it is a measurement, not a test.
#
#   sh tests/bench.sh [BUILD_DIR]      (default: build; needs BUILD_DIR/fixel-benchplot)
#
# The last line is "N passed, N failed"; the exit status is 1 on any failure.

B=${1:-build}
PLOT=$B/fixel-benchplot
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() {
    fail=$((fail + 1))
    echo "FAIL: $*"
}

if [ ! -x "$PLOT" ]; then
    echo "FAIL: $PLOT not built (make $PLOT)"
    echo "0 passed, 1 failed"
    exit 1
fi
T=$(mktemp -d "${TMPDIR:-/tmp}/fixel-bench-test.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT INT TERM

HEAD=scene,config,shading,host_ir,m0_insn,m3_insn,ram_bytes,code_bytes,psnr_db,max_err,pct_le1,coverage_diff_pct,pct_le2

# plot NAME CSV-FILE [ARGS]: run into a fresh directory $T/NAME; $out, $err, $status
plot() {
    _n=$1
    _csv=$2
    shift 2
    rm -rf "${T:?}/$_n"
    mkdir -p "$T/$_n"
    "$PLOT" "$_csv" --outdir "$T/$_n" "$@" >"$T/$_n.out" 2>"$T/$_n.err"
    status=$?
}
# has NAME PATTERN FILE: grep -E, one pass or one failure
has() {
    if grep -qE -- "$2" "$3"; then ok; else bad "$1: no line matching '$2' in $3"; fi
}

# ---- a good CSV ----------------------------------------------------------------
# Scene s1, flat: a (100, 99.0) and b (200, 99.5) are on the frontier; d ties
# with b exactly (neither dominates) so it is on it too; c (150, 98.0) is
# dominated by a, e (300, 99.5) by b (same share, more instructions), h
# (100, 98.5) by a (same instructions, lower share); f has no pct_le1 and is
# not ranked. gouraud is its own group: g is on its frontier although flat's a
# has fewer instructions and a higher share.
# Scene peer/s2 has no host_ir at all: its frontier uses m0_insn.
# Scene s3 has no instruction counts: no frontier, a plot that says so.
# sphere/default rows feed the targets table.
cat >"$T/good.csv" <<EOF
$HEAD,fw_frame_ok,band,flags
s1,a,flat,100,1000,900,5000,20000,60.5,1,99.0,0.01,99.9,,16,
s1,b,flat,200,,,5000,,inf,0,99.5,0.02,100,same,16,-DX=1
s1,c,flat,150,,,,,50,3,98.0,,,,16,
s1,d,flat,200,,,,,,,99.5,,,,16,
s1,e,flat,300,,,,,,,99.5,,,,16,
s1,h,flat,100,,,,,,,98.5,,,,16,
s1,f,flat,50,,,,,,,,,,,16,
s1,g,gouraud,1000,,,,,,,90,,,,16,
peer/s2,x,phong,,5000,,,,,,99,,,,16,
peer/s2,y,phong,,4000,,,,,,99.5,,,,16,
peer/s2,z,phong,,6000,,,,,,99.7,,,,16,
s3,only,flat,,,,,,,,99,,,,1,
peer/sphere,default,flat,700000,1600000,,,,,,99.95,,,,16,
peer/sphere,default,gouraud,1000000,1800000,,,,,,99.9,0.05,,,16,
peer/sphere,default,phong,3000001,,,,,,,99.6,0.06,99.89,,16,
EOF
plot good "$T/good.csv"
R=$T/good/report.md
if [ $status -eq 0 ] && [ ! -s "$T/good.err" ]; then ok; else bad "good CSV: status $status, $(cat "$T/good.err")"; fi
# pareto NAME CONFIG SHADING yes|no|-: the report row's last cell
pareto() {
    if grep -qE "^\| $2 \| $3 \|.*\| $4 \|\$" "$R"; then ok; else bad "pareto: $2 $3 should be '$4'"; fi
}
pareto frontier a flat yes
pareto frontier b flat yes
pareto "exact tie" d flat yes
pareto "dominated" c flat no
pareto "same share, more instructions" e flat no
pareto "same instructions, lower share" h flat no
pareto "no pct_le1" f flat -
pareto "own group per shading" g gouraud yes
pareto "m0 fallback" y phong yes
pareto "m0 fallback" z phong yes
pareto "m0 fallback dominated" x phong no
pareto "no instructions" only flat -
has "m0 fallback named" "Pareto frontier on Cortex-M0 instructions" "$R"
has "no instructions" "No instruction counts: no frontier" "$R"
# empty columns are '-', present ones formatted
has "empty cells" '^\| c \| flat \| 150 \| - \| - \| - \| - \| 50\.00 \| 3 \| 98\.000 \| - \| - \|' "$R"
has "thousands, inf" '^\| a \| flat \| 100 \| 1,000 \| 900 \| 5,000 \| 20,000 \| 60\.50 \| 1 \| 99\.000 \| 99\.900 \| 0\.010 \|' "$R"
has "inf psnr" '^\| b \| flat \| 200 \| - \| - \| 5,000 \| - \| inf \| 0 \| 99\.500 \| 100 \|' "$R"
has "optional text columns" '^\| b \| flat \|.*\| same \| 16 \| -DX=1 \| yes \|$' "$R"
# plots: one per scene, named after the part behind the last '/'
for s in s1 s2 s3 sphere; do
    f=$T/good/$s.svg
    if [ -s "$f" ] && head -n 1 "$f" | grep -q '^<?xml' && tail -n 1 "$f" | grep -q '^</svg>$'; then
        ok
    else
        bad "plot $s.svg missing or incomplete"
    fi
done
has "report links plot" '^!\[s2\.svg\]\(s2\.svg\)$' "$R"
# s1: two frontier paths (flat, gouraud), every ranked point labelled; b
# and d coincide and share one label
n=$(grep -c 'stroke-dasharray="5 3" d="M' "$T/good/s1.svg")
if [ "$n" -eq 2 ]; then ok; else bad "s1.svg: $n frontier paths, wanted 2"; fi
for c in a c e g h "b, d"; do
    has "label $c" ">$c</text>" "$T/good/s1.svg"
done
has "unplotted named" 'not plotted.*f flat' "$T/good/s1.svg"
has "log axis" 'log scale' "$T/good/s1.svg"
has "s3 empty plot" 'no row has both' "$T/good/s3.svg"
if command -v xmllint >/dev/null 2>&1; then
    for s in s1 s2 s3 sphere; do
        if xmllint --noout "$T/good/$s.svg" 2>/dev/null; then ok; else bad "$s.svg is not well-formed XML"; fi
    done
fi
# targets: stdout and report
O=$T/good.out
has "targets header" '^Targets: scene sphere, configuration default$' "$O"
has "host met" '^  flat +host instructions per frame +<= 800,000 +700,000  MET$' "$O"
has "m0 not met" '^  flat +Cortex-M0 instructions per frame +<= 1,500,000 +1,600,000  NOT MET$' "$O"
has "coverage not measured" '^  flat +pixels whose coverage differs, % +<= 0\.05 +-  NOT MEASURED$' "$O"
has "limit inclusive (<=)" '^  gouraud +host instructions per frame +<= 1,000,000 +1,000,000  MET$' "$O"
has "limit inclusive (>=)" '^  gouraud +same-coverage pixels within 1 LSB, % +>= 99\.9 +99\.900  MET$' "$O"
has "phong within 2" '^  phong +same-coverage pixels within 2 LSB, % +>= 99\.9 +99\.890  NOT MET$' "$O"
has "phong host over by 1" '^  phong +host instructions per frame +<= 3,000,000 +3,000,001  NOT MET$' "$O"
has "totals" '^Targets: 7 met, 4 not met, 2 not measured$' "$O"
has "targets in report" '^\| flat \| Cortex-M0 instructions per frame \| <= 1,500,000 \| 1,600,000 \| \*\*NOT MET\*\* \|$' "$R"
# --notes: lines become a list; --no-svg; another target scene
printf 'valgrind not found: install it\n\nsecond note\n' >"$T/notes.txt"
plot notes "$T/good.csv" --notes "$T/notes.txt" --no-svg --target-scene s1 --target-config a
has "notes" '^- valgrind not found: install it$' "$T/notes/report.md"
has "notes 2" '^- second note$' "$T/notes/report.md"
svgs=0
for f in "$T"/notes/*.svg; do [ -e "$f" ] && svgs=$((svgs + 1)); done
if [ $svgs -eq 0 ]; then ok; else bad "--no-svg wrote $svgs plot(s)"; fi
has "other target scene" '^Targets: scene s1, configuration a$' "$T/notes.out"
has "other target row" '^  flat +host instructions per frame +<= 800,000 +100  MET$' "$T/notes.out"

# quoted fields, CRLF, columns in another order, unknown columns ignored
printf 'extra,shading,config,scene,host_ir,m0_insn,m3_insn,ram_bytes,code_bytes,psnr_db,max_err,pct_le1,coverage_diff_pct\r\n"x,""y",flat,"p,q",q1,10,,,,,,,99,\r\n' >"$T/quoted.csv"
plot quoted "$T/quoted.csv"
if [ $status -eq 0 ]; then ok; else bad "quoted CSV: $(cat "$T/quoted.err")"; fi
has "quoted names" '^\| p,q \| flat \| 10 \|' "$T/quoted/report.md"
has "scene with odd characters" '^!\[q1\.svg\]' "$T/quoted/report.md"

# ---- shadow agreement --------------------------------------------------------------
# A scene with shadow_agree_pct ranks and plots on it instead of pct_le1: n64
# (more instructions, higher agreement) and n16 are on the frontier although
# n16's pct_le1 is the lower; n32 (more than n16, lower agreement) is not.
cat >"$T/shadow.csv" <<EOF
$HEAD,shadow_agree_pct
shadow/spot,n16,phong,100,,,,,,,99.9,,,97.5
shadow/spot,n32,phong,200,,,,,,,99.0,,,97.0
shadow/spot,n64,phong,400,,,,,,,98.0,,,99.5
s1,a,flat,100,,,,,,,99.0,,,
EOF
plot shadow "$T/shadow.csv"
R=$T/shadow/report.md
if [ $status -eq 0 ]; then ok; else bad "shadow CSV: status $status, $(cat "$T/shadow.err")"; fi
pareto "shadow frontier" n16 phong yes
pareto "shadow frontier" n64 phong yes
pareto "shadow dominated" n32 phong no
pareto "no shadow column: pct_le1" a flat yes
has "shadow column" '^\| n64 \| phong \|.*\| 99\.500 \| yes \|$' "$R"
has "shadow y axis" "shadow agreement with fixel-ref" "$T/shadow/spot.svg"
if grep -q "shadow agreement" "$T/shadow/s1.svg"; then bad "s1 plotted on shadow agreement"; else ok; fi

# ---- bad CSVs: exit 1, FILE:LINE message, nothing written -----------------------
# reject NAME MESSAGE-PATTERN: $T/bad.csv must be refused
reject() {
    plot bad "$T/bad.csv"
    if [ $status -eq 1 ] && grep -qE -- "$2" "$T/bad.err" && [ -z "$(ls "$T/bad")" ] &&
        [ ! -s "$T/bad.out" ]; then
        ok
    else
        bad "$1: status $status, stderr '$(cat "$T/bad.err")', wrote '$(ls "$T/bad")'"
    fi
}
R1="s1,a,flat,100,,,,,,,99,"
printf '%s\n' "scene,config,shading,host_ir,m0_insn,m3_insn,ram_bytes,code_bytes,psnr_db,max_err,coverage_diff_pct" "$R1" >"$T/bad.csv"
reject "missing column" "bad\.csv:1: no column 'pct_le1'"
printf '%s\n' "$HEAD" "$R1," "s1,b,flat,100" >"$T/bad.csv"
reject "short row" 'bad\.csv:3: 4 fields, the header has 13'
printf '%s\n' "$HEAD" "s1,a,flat,12x,,,,,,,99,,"  >"$T/bad.csv"
reject "not a number" "bad\.csv:2: column host_ir: '12x' is not a number"
printf '%s\n' "$HEAD" "s1,a,flat,1,,,,,,,100.5,,"  >"$T/bad.csv"
reject "share over 100" "bad\.csv:2: column pct_le1: '100\.5' is not a percentage"
printf '%s\n' "$HEAD" "s1,a,flat,-5,,,,,,,99,,"  >"$T/bad.csv"
reject "negative count" "bad\.csv:2: column host_ir: '-5' is negative"
printf '%s\n' "$HEAD" "s1,a,flat,1,,,,,nan,,99,,"  >"$T/bad.csv"
reject "nan" "bad\.csv:2: column psnr_db: 'nan' is not a number"
printf '%s\n' "$HEAD" "s1,a,flat,1,,,,,,,99,," "" "s1,a,flat,2,,,,,,,98,," >"$T/bad.csv"
reject "duplicate row" 'bad\.csv:4: scene s1, config a, shading flat already on line 2'
printf '%s\n' "$HEAD" ',a,flat,1,,,,,,,99,,' >"$T/bad.csv"
reject "empty scene" 'bad\.csv:2: column scene: empty name'
printf '%s\n' "$HEAD" '"s1,a,flat,1,,,,,,,99,,' >"$T/bad.csv"
reject "unterminated quote" 'bad\.csv:2: unterminated quoted field 1'
printf '%s\n' "$HEAD" 's"1,a,flat,1,,,,,,,99,,' >"$T/bad.csv"
reject "stray quote" 'bad\.csv:2: quote inside unquoted field 1'
printf '%s\n' "$HEAD,host_ir" >"$T/bad.csv"
reject "column twice" "bad\.csv:1: column 'host_ir' given twice"
: >"$T/bad.csv"
reject "empty file" 'bad\.csv: empty file'
printf 's1,a\0b\n' >"$T/bad.csv"
reject "binary" 'bad\.csv:1: line too long or not text'
plot missing "$T/nope.csv"
if [ $status -eq 1 ] && grep -q 'nope.csv: No such file' "$T/missing.err"; then ok; else bad "missing CSV"; fi

# ---- command line ----------------------------------------------------------------
"$PLOT" --help >"$T/help" 2>&1
if [ $? -eq 0 ] && grep -q '^usage: fixel-benchplot' "$T/help"; then ok; else bad "--help"; fi
"$PLOT" "$T/good.csv" --bogus >/dev/null 2>"$T/e"
if [ $? -eq 1 ] && grep -q "unknown option '--bogus'" "$T/e"; then ok; else bad "unknown option"; fi
"$PLOT" >/dev/null 2>"$T/e"
if [ $? -eq 1 ] && grep -q 'no CSV given' "$T/e"; then ok; else bad "no CSV"; fi
"$PLOT" "$T/good.csv" --outdir >/dev/null 2>"$T/e"
if [ $? -eq 1 ] && grep -q -- '--outdir needs a value' "$T/e"; then ok; else bad "--outdir without value"; fi
plot nodir "$T/good.csv" --report "$T/no/such/report.md" --no-svg
if [ $status -eq 1 ] && grep -q 'No such file or directory' "$T/nodir.err"; then ok; else bad "unwritable report"; fi

# ---- skipping and code-size sections (--skip, --size) ------------------------------
printf '%s\n' 'test,scene,variant,host_ir,bands,bands_skipped,bytes,bytes_skipped,bands_no_depth' \
    'anim,peer/trio,state,123,120,84,1382400,967680,' 'depth,peer/sphere,skip,456,15,,,,13' >"$T/skip.csv"
printf '%s\n' 'config,code_bytes,static_ram_bytes,frame_ram_bytes,flags' 'full,42900,0,65320,' >"$T/size.csv"
plot skipsec "$T/good.csv" --no-svg --skip "$T/skip.csv" --size "$T/size.csv"
if [ $status -eq 0 ] && grep -qx '## Skipping: changed bands, band-level depth test, lights' "$T/skipsec/report.md" &&
    grep -qx '| anim | peer/trio | state | 123 | 120 | 84 | 1382400 | 967680 |  |' "$T/skipsec/report.md" &&
    grep -qx '| full | 42900 | 0 | 65320 |  |' "$T/skipsec/report.md"; then ok; else bad "--skip/--size sections"; fi
printf '%s\n' 'a,b' '1' >"$T/skipbad.csv"
plot skipbad "$T/good.csv" --no-svg --skip "$T/skipbad.csv"
if [ $status -eq 1 ] && grep -q 'skipbad.csv:2: field count differs' "$T/skipbad.err"; then ok; else bad "--skip bad CSV"; fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
