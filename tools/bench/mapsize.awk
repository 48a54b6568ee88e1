# mapsize.awk: code bytes from a GNU ld link map (-Wl,-Map): the .text*,
# .rodata* and .data* input sections.
#   awk -v by=fixel -f mapsize.awk FILE.map    bytes from libfixel.a (nothing when none)
#   awk -v by=object -f mapsize.awk FILE.map   "BYTES OBJECT" per input object
# Used by fixel-bench.sh (fixel_code_bytes) and configsize.sh (--by-object).
function hex(s,   i, v) {
    s = tolower(substr(s, 3)); v = 0
    for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
    return v
}
function add(sec, size, file) {
    if (sec !~ /^\.(text|rodata|data)/)
        return
    if (by == "object") {
        sub(/.*\//, "", file)
        per[file] += hex(size)
    } else if (file ~ /libfixel\.a\(/) {
        total += hex(size); found = 1
    }
}
/^Linker script and memory map/ { m = 1; next }
!m { next }
/^ [^ *]/ && NF == 1 { sec = $1; next }
/^ [^ *]/ && NF >= 4 && $2 ~ /^0x/ && $3 ~ /^0x/ { add($1, $3, $4); sec = ""; next }
/^  +0x[0-9a-f]+ +0x[0-9a-f]+ / && NF >= 3 && sec != "" { add(sec, $2, $3); sec = ""; next }
/^[^ ]/ { sec = "" }
END {
    if (by == "object") { for (f in per) if (per[f] > 0) print per[f], f }
    else if (found) print total
}
