#!/usr/bin/env bash
# Regenerates every picture in docs/figures/ from normpack's own codecs, with a
# build tree that has the Python package (default: build/, as scripts/build.sh
# makes it) and Debian's matplotlib (python3-matplotlib, scripts/setup.sh).
# Usage: scripts/make-figures.sh [BUILD_DIR]. About a minute on 2 cores.
# The renders need OpenGL ES 3.0 through EGL (llvmpipe) and DejaVu Sans.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
fig="$root/docs/figures"
py="$(cat "$build/python/PYTHON" 2>/dev/null || echo /usr/bin/python3)"
if [ ! -d "$build/python/normpack" ]; then
  echo "Error: no Python package in $build/python: build first (scripts/build.sh $build)" >&2
  exit 2
fi
mkdir -p "$fig"
plots() { PYTHONPATH="$build/python" PYTHONDONTWRITEBYTECODE=1 "$py" -m normpack.plots "$@"; }

# The frontier: certified bound over Fejes Toth's floor, 8 to 32 bits (README, docs/bounds.md).
plots frontier -o "$fig/frontier.png"
# The paper's Figure 13: where the codes lie, for the paper's two methods and normpack's (docs/methods.md).
plots codes --codec barycentric --base octahedron --bits 7,9,11 -o "$fig/codes-barycentric.png"
plots codes --codec subdivision --base icosahedron --bits 8,10,12 -o "$fig/codes-subdivision.png"
plots codes --codec dense-barycentric --base covering-34 --bits 8,10,12 -o "$fig/codes-dense-barycentric.png"
plots codes --codec fibonacci --bits 8,10,12 -o "$fig/codes-fibonacci.png"
plots codes --codec octahedral --bits 8,10,12 -o "$fig/codes-octahedral.png"
# Where each method errs, and how its error is distributed, at 12 bits (docs/bounds.md, docs/methods.md).
plots errormap --bits 12 -o "$fig/errormap-12.png"
plots histogram --bits 12 -o "$fig/histogram-12.png"

# The paper's Figure 1 for the bunny at 8, 12 and 16 bits (README, docs/render.md).
"$root/scripts/figures-render.sh" "$build"
# The vector codec against zfp (docs/vectors.md), replotted from the committed run; rerun the
# run itself with build/bench/normpack_bench_vectors_zfp --csv docs/figures/vectors_zfp.csv.
"$py" "$root/bench/plot_vectors_zfp.py" "$fig/vectors_zfp.csv"

ls -l "$fig"
