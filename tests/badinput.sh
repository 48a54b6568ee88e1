#!/bin/sh
# The bad-input corpus (tests/bad/MANIFEST): fixel-sim on each malformed
# scene or mesh must print exactly the expected "FILE:LINE: message", exit
# with status 1, and leave no output file (nor its temporary) behind, for
# PNG and PPM, with and without --ids (ID builds).
#
#   sh tests/badinput.sh [FIXEL_SIM [FIXEL_SIM_IDS [png]]]   (run from the top directory)
#
# With "png" only PNG outputs are tried (the slower ASan build in make test).
# The last line is "N passed, N failed"; the exit status is 1 on any failure.
SIM=${1:-build/fixel-sim}
SIM_IDS=${2:-}
ONLY=${3:-}
MANIFEST=tests/bad/MANIFEST
pass=0
fail=0
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

if [ ! -x "$SIM" ] || [ ! -f "$MANIFEST" ]; then
    echo "FAIL: $SIM or $MANIFEST missing"
    echo "0 passed, 1 failed"
    exit 1
fi
T=$(mktemp -d "${TMPDIR:-/tmp}/fixel-bad.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT INT TERM

# one CASE SIM OUT [ARGS...]
one() {
    _case=$1 _sim=$2 _out=$3
    shift 3
    "$_sim" "tests/bad/$_case" -o "$T/$_out" "$@" >"$T/stdout" 2>"$T/stderr"
    _st=$?
    _got=$(cat "$T/stderr")
    _left=$(ls -A "$T" | grep -v '^stdout$' | grep -v '^stderr$')
    if [ "$_st" -ne 1 ]; then
        bad "$_case ($_out): exit status $_st, want 1"
    elif [ "$_got" != "fixel-sim: $want" ]; then
        bad "$_case ($_out): got '$_got', want 'fixel-sim: $want'"
    elif [ -n "$_left" ]; then
        bad "$_case ($_out): left $(echo $_left) behind"
    else
        pass=$((pass + 1))
    fi
    rm -f "$T/$_out" "$T/$_out.tmp" "$T/o.ids" "$T/o.ids.tmp"
}

n=0
tab=$(printf '\t')
while IFS="$tab" read -r file want; do
    case $file in '#'*|'') continue ;; esac
    n=$((n + 1))
    one "$file" "$SIM" out.png
    [ "$ONLY" = png ] || one "$file" "$SIM" out.ppm
    [ -n "$SIM_IDS" ] && one "$file" "$SIM_IDS" out.png --ids "$T/o.ids"
done < "$MANIFEST"
# An interrupted run leaves nothing behind: the temporary output is a FIFO,
# so fixel-sim blocks opening it while writing; SIGTERM then must remove it
# (and create no output).
interrupted() {
    _name=$1 _sim=$2 _fifo=$3
    shift 3
    rm -f "$T"/*
    mkfifo "$T/$_fifo" || { bad "$_name: mkfifo"; return; }
    "$_sim" scenes/peer/sphere.scene -o "$T/out.png" "$@" >/dev/null 2>&1 &
    _pid=$!
    sleep 1
    kill -TERM "$_pid" 2>/dev/null
    { wait "$_pid"; } 2>/dev/null
    _st=$?
    _left=$(ls -A "$T")
    if [ "$_st" -ne 143 ]; then
        bad "$_name: status $_st after SIGTERM, want 143"
    elif [ -n "$_left" ]; then
        bad "$_name: left $(echo $_left) behind"
    else
        pass=$((pass + 1))
    fi
    rm -f "$T"/*
}
if command -v mkfifo >/dev/null 2>&1; then
    interrupted "interrupted while writing the image" "$SIM" out.png.tmp
    [ -n "$SIM_IDS" ] &&
        interrupted "interrupted while writing the IDs" "$SIM_IDS" o.ids.tmp --ids "$T/o.ids"
fi

if [ "$n" -lt 40 ]; then
    bad "only $n cases in $MANIFEST (want at least 40)"
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
