#!/bin/sh
# Integer only: the port layer's host code (port/linux, port/panel, the
# simulated panel) compiled with -mgeneral-regs-only, which makes any
# floating-point value an error on x86-64 and AArch64. The Cortex-M side
# is checked on its ELFs (port/cortex-m/check-nofloat.sh, tests/panelfw.sh).
#
#   sh tests/port-nofloat.sh          (CC, PKG_CONFIG from the environment)
set -u
cd "$(dirname "$0")/.."
CC=${CC:-cc}
PKG_CONFIG=${PKG_CONFIG:-pkg-config}
major=$($PKG_CONFIG --modversion libgpiod 2>/dev/null | cut -d. -f1)
if [ -z "$major" ]; then
    echo "libgpiod not found: apt-get install libgpiod-dev pkg-config"
    exit 1
fi
[ "$major" -ge 2 ] && skip=gpio_v1.c || skip=gpio_v2.c
T=$(mktemp -d "${TMPDIR:-/tmp}/fixel-nofloat.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT INT TERM
status=0
for f in port/linux/*.c port/panel/*.c sim/panel.c sim/panelsim.c; do
    [ "$(basename "$f")" = "$skip" ] && continue
    # shellcheck disable=SC2046
    if ! $CC -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Iinclude -mgeneral-regs-only \
        -DFXL_GPIOD_MAJOR="$major" $($PKG_CONFIG --cflags libgpiod) -c "$f" -o "$T/x.o"; then
        echo "$f: floating point (or it does not compile)"
        status=1
    fi
done
# with libgpiod 1.x installed, gpio_v2.c must at least compile against the
# 2.x declarations of tests/port/gpiod2 (written from the 2.x API docs)
extra=""
if [ "$major" -lt 2 ]; then
    if $CC -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Wconversion -Werror -Iinclude \
        -mgeneral-regs-only -Itests/port/gpiod2 -c port/linux/gpio_v2.c -o "$T/v2.o"; then
        extra="; port/linux/gpio_v2.c compiles against the libgpiod 2.x declarations"
    else
        echo "port/linux/gpio_v2.c does not compile against tests/port/gpiod2/gpiod.h"
        status=1
    fi
fi
[ $status -eq 0 ] && echo "port layer: integer only$extra"
exit $status
