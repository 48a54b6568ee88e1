#!/bin/sh
# Installs (as root, with apt-get) or checks for everything fixel's build,
# tests and benchmarks use. Safe to run again; prints what is missing and the
# line that installs it when it cannot install.
set -u
need=""
have() { command -v "$1" >/dev/null 2>&1; }
have gcc || need="$need build-essential"
have make || need="$need make"
have arm-none-eabi-gcc || need="$need gcc-arm-none-eabi libnewlib-arm-none-eabi"
[ -f /usr/lib/arm-none-eabi/newlib/libc.a ] || [ -d /usr/lib/arm-none-eabi/lib ] || need="$need libnewlib-arm-none-eabi"
have qemu-system-arm || need="$need qemu-system-arm"
have valgrind || need="$need valgrind"
pkg-config --exists libgpiod 2>/dev/null || need="$need libgpiod-dev pkg-config"
need=$(printf '%s\n' $need | sort -u | tr '\n' ' ')
if [ -z "$(printf '%s' "$need" | tr -d ' ')" ]; then
    echo "setup: everything is installed"
    exit 0
fi
if [ "$(id -u)" -eq 0 ] && have apt-get; then
    echo "setup: installing $need"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null && apt-get install -y -q --no-install-recommends $need >/dev/null || {
        echo "setup: apt-get failed; install by hand: apt-get install $need"
        exit 1
    }
    echo "setup: done"
else
    echo "setup: missing packages; install them with:"
    echo "  sudo apt-get install $need"
    exit 1
fi
