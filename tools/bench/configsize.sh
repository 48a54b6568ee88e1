#!/bin/sh
# configsize: code and RAM of libfixel per build configuration, Cortex-M0 -Os.
#
#   sh tools/bench/configsize.sh [--csv] [CONFIG...]     (from the top of the tree)
#   sh tools/bench/configsize.sh --by-object CONFIG      where its code goes
#
# The configurations: full (the defaults); min-gouraud and gouraud-shadows,
# the two that make test runs besides the full one (tests/run.sh: Gouraud
# alone, every optional feature off, the straight runs too (FX_GOURAUD_TOL
# 0), RGB888 the one pixel format, and the same with shadow buffers); min-gouraud-rgb565, the minimal one with RGB565
# instead (what an SPI panel takes); gouraud-only, Gouraud without shadow
# buffers but every other feature on; no-X, the full one with one switch off
# (the cost of that feature).
#
# For each configuration (default: all below) it builds libfixel.a for
# -mcpu=cortex-m0 -mthumb -Os -ffunction-sections -fdata-sections with the
# configuration's -D options and -DFX_NO_ASSERT (a product's assert handler is
# its own; the default one pulls in newlib's stdio), in build/size/NAME, links
# tools/bench/sizeprobe.c against it with --gc-sections, and reports
#   code   text + data of the probe ELF (arm-none-eabi-size): the render path
#          and the libgcc/libc routines it calls, without the probe's own
#          line buffer (bss) and without the text parser (compiled-in scenes
#          need none);
#   static data + bss of the library's objects (arm-none-eabi-size -t): RAM
#          the library itself holds;
#   frame  line buffer + depth band + fx_render_work_size for
#          scenes/peer/sphere.scene at 240x240, 16-line bands, in that
#          configuration's pixel format (RGB565 when compiled in): the
#          host build of the configuration (build/size/NAME-host/fixel-sim
#          --stats), 64-bit pointers, so an upper bound for the M0.
# Output: a Markdown table (or CSV with --csv) on stdout, progress on stderr.
# Exit status: 0, 1 when a tool is missing or a build failed.
set -u
ARM_CC=${ARM_CC:-arm-none-eabi-gcc}
ARM_AR=${ARM_AR:-arm-none-eabi-ar}
ARM_SIZE=${ARM_SIZE:-arm-none-eabi-size}
MAKE=${MAKE:-make}
OUT=${OUT:-build/size}

MIN="-DFX_ENABLE_FLAT=0 -DFX_ENABLE_PHONG=0 -DFX_ENABLE_PLANE_SHADOWS=0 -DFX_ENABLE_SPOT=0 \
-DFX_ENABLE_SPECULAR=0 -DFX_ENABLE_FRAMESTATE=0 -DFX_GOURAUD_TOL=0"
# cfg_flags NAME: the -D options of a configuration
cfg_flags() {
    case $1 in
    full) echo "" ;;
    gouraud-shadows) echo "$MIN -DFX_ENABLE_RGB565=0" ;;
    min-gouraud) echo "$MIN -DFX_ENABLE_RGB565=0 -DFX_ENABLE_SHADOWS=0" ;;
    min-gouraud-rgb565) echo "$MIN -DFX_ENABLE_RGB888=0 -DFX_ENABLE_SHADOWS=0" ;;
    gouraud-only) echo "-DFX_ENABLE_FLAT=0 -DFX_ENABLE_PHONG=0 -DFX_ENABLE_SHADOWS=0" ;;
    no-pcf) echo "-DFX_SHADOW_PCF=0" ;;
    no-flat | no-gouraud | no-phong | no-shadows | no-plane-shadows | no-spot | no-specular | \
        no-rgb888 | no-rgb565 | no-depth-skip | no-framestate)
        # no-NAME: FX_ENABLE_NAME=0 (NAME upper case, - as _)
        echo "-DFX_ENABLE_$(echo "${1#no-}" | tr 'a-z-' 'A-Z_')=0" ;;
    *) return 1 ;;
    esac
}
ALL="full gouraud-shadows min-gouraud min-gouraud-rgb565 gouraud-only no-flat no-gouraud no-phong no-shadows no-pcf no-plane-shadows
no-spot no-specular no-rgb888 no-rgb565 no-depth-skip no-framestate"

csv=0
byobj=0
if [ "${1:-}" = "--csv" ]; then csv=1; shift; fi
if [ "${1:-}" = "--by-object" ]; then byobj=1; shift; fi
case ${1:-} in -h | --help) sed -n '2,34p' "$0"; exit 0 ;; esac
if [ $byobj -eq 1 ] && [ $# -ne 1 ]; then
    echo "configsize: --by-object takes one configuration" >&2
    exit 2
fi
configs=${*:-$ALL}
for tool in "$ARM_CC" "$ARM_SIZE"; do
    command -v "$tool" >/dev/null 2>&1 || {
        echo "configsize: $tool not found: apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi" >&2
        exit 1
    }
done
ARCH="-mcpu=cortex-m0 -mthumb -Os"
if [ $byobj -eq 0 ] && [ $csv -eq 1 ]; then
    echo "config,code_bytes,static_ram_bytes,frame_ram_bytes,flags"
elif [ $byobj -eq 0 ]; then
    echo "| configuration | code (bytes) | library static RAM | frame RAM, sphere 240x240, 16 lines | -D options |"
    echo "|---|---:|---:|---:|---|"
fi
for c in $configs; do
    flags=$(cfg_flags "$c") || { echo "configsize: unknown configuration '$c'" >&2; exit 1; }
    d=$OUT/$c
    echo "configsize: $c" >&2
    mkdir -p "$d"
    # a fresh build when the options changed (make does not see CPPFLAGS)
    if [ "$(cat "$d/flags" 2>/dev/null)" != "$flags" ]; then rm -rf "$d" "$d-host"; mkdir -p "$d"; fi
    echo "$flags" >"$d/flags"
    $MAKE -s B="$d" CC="$ARM_CC" AR="$ARM_AR" FX_CPPFLAGS="-DFX_NO_ASSERT $flags" \
        CFLAGS="$ARCH -ffunction-sections -fdata-sections" "$d/libfixel.a" >"$d/build.log" 2>&1 &&
        $ARM_CC $ARCH -ffunction-sections -Iinclude -DFX_NO_ASSERT $flags -c tools/bench/sizeprobe.c \
            -o "$d/probe.o" >>"$d/build.log" 2>&1 &&
        $ARM_CC $ARCH -nostartfiles --specs=nano.specs -Wl,--gc-sections -Wl,-e,probe_main \
            -Wl,-Map="$d/probe.map" "$d/probe.o" "$d/libfixel.a" -o "$d/probe.elf" >>"$d/build.log" 2>&1 &&
        $MAKE -s B="$d-host" CPPFLAGS="$flags" "$d-host/fixel-sim" >>"$d/build.log" 2>&1 || {
        echo "configsize: $c: build failed (see $d/build.log)" >&2
        exit 1
    }
    code=$($ARM_SIZE -B "$d/probe.elf" | awk 'NR == 2 { print $1 + $2 }')
    stat=$($ARM_SIZE -t "$d/libfixel.a" | awk 'END { print $2 + $3 }')
    fmt=rgb565
    case $flags in *RGB565=0*) fmt=rgb888 ;; esac
    sh=gouraud
    case $flags in *GOURAUD=0*) sh=phong ;; esac
    if [ $byobj -eq 1 ]; then
        # bytes of .text/.rodata/.data input sections per object file in the link map
        awk -v by=object -f tools/bench/mapsize.awk "$d/probe.map" | sort -rn
        exit 0
    fi
    frame=$("$d-host/fixel-sim" scenes/peer/sphere.scene --stats --shading $sh --format $fmt |
        sed -n 's/.*total=\([0-9]*\).*/\1/p')
    if [ $csv -eq 1 ]; then
        echo "$c,$code,$stat,$frame,$flags"
    else
        echo "| $c | $code | $stat | $frame | \`${flags:-(defaults)}\` |"
    fi
done
