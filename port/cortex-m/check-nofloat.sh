#!/bin/sh
# Fails if any ELF given defines or references a floating-point routine:
# the software floating-point helpers of libgcc (__aeabi_f*, __aeabi_d*, __addsf3,
# __muldf3, __fixsfsi, __floatsidf, __extendsfdf2, __eqdf2, ...) or newlib's
# floating-point formatting and maths (_dtoa_r, __ieee754_*, _printf_float, ...).
# fixel is integer only; so is everything in port/cortex-m.
#
# The libgcc names are matched by their shape (sf/df followed by a digit or
# by the other operand's mode), not by a bare "sf" substring, which would
# also match newlib's integer stdio internals (__sflush_r, __sfp, ...).
#
#   sh port/cortex-m/check-nofloat.sh ELF...     (NM=arm-none-eabi-nm)
set -eu
NM=${NM:-arm-none-eabi-nm}
status=0
for elf in "$@"; do
    bad=$($NM "$elf" | awk '{print $NF}' | grep -E \
        '^__aeabi_[fd]|^__aeabi_u?[il]2[fd]$|^__[a-z]*(sf|df|tf)[0-9]$|^__[a-z]*(sf|df)(si|di|ti|sf|df)[0-9]?$|^__float(un)?(si|di|ti)(sf|df)$|^_dtoa_r$|^__ieee754|^_printf_float$|^_scanf_float$' |
        sort -u || true)
    if [ -n "$bad" ]; then
        echo "$elf: floating-point routines:" $bad
        status=1
    fi
done
exit $status
