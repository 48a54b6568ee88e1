#!/bin/sh
# Makes sure clang can build libFuzzer harnesses: installs clang (and, on
# Debian, the libclang-rt-NN-dev package that holds libFuzzer, which clang
# only recommends) with apt-get when run as root. Exit 0 when a trivial
# harness links.
set -u
probe() {
    d=$(mktemp -d "${TMPDIR:-/tmp}/fixel-fuzz-probe.XXXXXX") || return 1
    printf '#include <stddef.h>\n#include <stdint.h>\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n);\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n' > "$d/p.c"
    clang -fsanitize=fuzzer,address,undefined "$d/p.c" -o "$d/p" >/dev/null 2>&1
    rc=$?
    rm -rf "$d"
    return $rc
}
command -v clang >/dev/null 2>&1 && probe && { echo "fuzz setup: clang with libFuzzer found"; exit 0; }
if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null 2>&1; then
    echo "fuzz setup: need clang with libFuzzer: apt-get install clang libclang-rt-dev"
    exit 1
fi
export DEBIAN_FRONTEND=noninteractive
command -v clang >/dev/null 2>&1 || { apt-get update -q >/dev/null; apt-get install -y -q clang >/dev/null; }
major=$(clang -dumpversion 2>/dev/null | cut -d. -f1)
probe || apt-get install -y -q "libclang-rt-$major-dev" >/dev/null 2>&1 ||
    { apt-get update -q >/dev/null; apt-get install -y -q "libclang-rt-$major-dev" >/dev/null; }
probe && { echo "fuzz setup: installed clang $major with libFuzzer"; exit 0; }
echo "fuzz setup: clang cannot link -fsanitize=fuzzer (install libclang-rt-$major-dev)"
exit 1
