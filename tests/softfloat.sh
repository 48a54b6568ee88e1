#!/bin/sh
# Builds libfixel.a for a Cortex-M CPU ($1, e.g. cortex-m0) and fails if any
# object references a soft-float routine (__aeabi_f*, __aeabi_d*, __*sf*, __*df*).
set -eu
cpu=$1
B=build/$cpu
make -s B=$B CC=arm-none-eabi-gcc AR=arm-none-eabi-ar \
    FX_CPPFLAGS= CFLAGS="-mcpu=$cpu -mthumb -Os -ffunction-sections -fdata-sections" $B/libfixel.a
undef=$(arm-none-eabi-nm -u $B/libfixel.a | awk '{print $NF}' | sort -u)
bad=$(printf '%s\n' "$undef" | grep -E '^__aeabi_[fd]|^__.*(sf|df)' || true)
echo "undefined symbols of $B/libfixel.a:"
printf '%s\n' "$undef" | sed 's/^/  /'
if [ -n "$bad" ]; then
    echo "soft-float routines referenced:"
    printf '%s\n' "$bad"
    exit 1
fi
arm-none-eabi-size -t $B/libfixel.a | tail -n 1
echo "no soft-float routine referenced ($cpu)"
