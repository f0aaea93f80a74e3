#!/usr/bin/env bash
# The rendered figures of docs/figures/ (docs/render.md): the paper's Figure 1
# for the Stanford bunny at 8, 12 and 16 bits, shown in README.md. Run from a
# build (./scripts/build.sh, or cmake as README says); it needs OpenGL ES 3.0
# through EGL (llvmpipe does) and DejaVu Sans (fonts-dejavu-core).
#
#   scripts/figures-render.sh [BUILD_DIR]   # default: build
#
# The mesh is the full bunny (35 947 vertices) from ../shared/data/meshes when
# it is there, else the example's 453-vertex one.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
normpack=$build/cli/normpack
mesh=$root/../shared/data/meshes/bun_zipper.ply
[ -f "$mesh" ] || mesh=$root/examples/bun_zipper_res4.ply
mkdir -p "$root/docs/figures"
"$normpack" render "$mesh" --bits 8,12,16 --width 1280 -o "$root/docs/figures/figure1-bunny.png"
