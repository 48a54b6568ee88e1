#!/bin/sh
# Regenerate every mesh of scenes/meshes/ with fixel-meshgen.
#
#   tools/gen-meshes.sh [MESHGEN [OUTDIR]]   write the meshes into OUTDIR
#   tools/gen-meshes.sh --check [MESHGEN]    regenerate into a temporary
#                                            directory and compare, byte for
#                                            byte, with scenes/meshes/
#
# MESHGEN defaults to build/fixel-meshgen and OUTDIR to scenes/meshes, both
# under the repository root (the parent of this script's directory); paths
# given on the command line are taken as they are. fixel-meshgen's output
# depends only on its arguments, so a run reproduces the committed files
# exactly. The commands below are the ones scenes/README.md lists: change
# both together.
set -eu

root=$(cd "$(dirname "$0")/.." && pwd)

check=0
if [ "${1:-}" = "--check" ]; then
    check=1
    shift
fi
meshgen=${1:-$root/build/fixel-meshgen}
if [ "$check" = 1 ]; then
    [ $# -le 1 ] || { echo "usage: $0 --check [MESHGEN]" >&2; exit 2; }
    outdir=$(mktemp -d "${TMPDIR:-/tmp}/fixel-meshes.XXXXXX")
    trap 'rm -rf "$outdir"' EXIT
    trap 'exit 1' HUP INT TERM
else
    [ $# -le 2 ] || { echo "usage: $0 [MESHGEN [OUTDIR]]" >&2; exit 2; }
    outdir=${2:-$root/scenes/meshes}
fi

if [ ! -x "$meshgen" ]; then
    echo "$0: $meshgen: not found or not executable (make build/fixel-meshgen)" >&2
    exit 1
fi
mkdir -p "$outdir"

# name: file under OUTDIR; the rest: fixel-meshgen arguments.
# Each comment gives the counts (vertices / normals / triangles).
meshes() {
    # 482 / 482 / 960: the smooth sphere of demo.scene
    gen sphere.obj  sphere --segments 32 --rings 16 --radius 1
    # 800 / 800 / 1600
    gen torus.obj   torus --major 1 --minor 0.35 --segments 40 --sides 20
    # 24 / 6 / 12: flat faces
    gen cube.obj    cube --size 1
    # 289 / 1 / 512: scaled up to the ground of demo.scene
    gen plane.obj   plane --size 1 --divisions 16
    # 2500 / 2500 / 5000: the benchmark mesh of dense.scene
    gen torus5k.obj torus --major 1 --minor 0.4 --segments 100 --sides 25
}

names=""
gen() {
    name=$1
    shift
    [ "$check" = 1 ] || echo "fixel-meshgen $* -o scenes/meshes/$name"
    "$meshgen" "$@" -o "$outdir/$name"
    names="$names $name"
}
meshes

if [ "$check" = 1 ]; then
    bad=0
    for name in $names; do
        if ! cmp -s "$outdir/$name" "$root/scenes/meshes/$name"; then
            echo "$0: scenes/meshes/$name differs from what fixel-meshgen writes" >&2
            bad=1
        fi
    done
    if [ "$bad" = 0 ]; then
        echo "scenes/meshes: all$names match"
    else
        echo "$0: regenerate with tools/gen-meshes.sh" >&2
    fi
    exit "$bad"
fi
