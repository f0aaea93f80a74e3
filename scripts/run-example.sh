#!/usr/bin/env bash
# The main job on a fresh machine: installs the Debian packages, builds, and
# runs normpack on the example mesh that ships with the project: compresses
# its normals to a certified 0.6 degrees, shows the file, verifies the round
# trip and decodes it back to a PLY mesh; then makes the Python package
# importable from any new shell (scripts/python-path.sh) and runs it once.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh" "$root/build"
np="$root/build/cli/normpack"
mesh="$root/examples/bun_zipper_res4.ply"
out="$root/build/example"
mkdir -p "$out"
"$np" encode "$mesh" -o "$out/bunny.npk" --max-error 0.6 --zstd --force
"$np" info "$out/bunny.npk"
"$np" verify "$mesh" --max-error 0.6 --zstd
"$np" decode "$out/bunny.npk" -o "$out/bunny-decoded.ply" --force
"$root/scripts/python-path.sh" "$root/build"
if [ -f "$root/build/python/PYTHON" ]; then
  (cd / && python3 -c "import normpack; c = normpack.for_max_error(0.6); print('Python: import normpack works;', repr(c))")
fi
