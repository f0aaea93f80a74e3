#!/usr/bin/env bash
# The whole test suite on a fresh machine: installs the Debian packages,
# builds, runs every test; then the same under AddressSanitizer and
# UndefinedBehaviorSanitizer (a second build folder, heavy tests scaled down,
# at -O1, which builds a third faster than -O2 with the same checks, with line
# tables only (-g1: the reports' file:line, a third less build time than -g),
# and the SIMD kernels compiled for AVX-512 and the baseline only: the Release
# stage checks every target bit for bit). The pytest suite runs after the
# Release stage's ctest; the sanitizer stage leaves the Python package out.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
jobs="$(nproc)"
"$root/scripts/setup.sh"

echo "== Release build and tests"
"$root/scripts/build.sh" "$root/build"
ctest --test-dir "$root/build" --output-on-failure --parallel "$jobs"

echo "== Python tests (pytest, with the interpreter the package was built for)"
if [ -f "$root/build/python/PYTHON" ]; then
  PYTHONPATH="$root/build/python${PYTHONPATH:+:$PYTHONPATH}" PYTHONDONTWRITEBYTECODE=1 \
    "$(cat "$root/build/python/PYTHON")" -m pytest -q -p no:cacheprovider "$root/python/tests"
else
  echo "SKIPPED: the Python package was not built (CMake found no pybind11 or NumPy; its configure output says which)"
fi

echo "== AddressSanitizer + UndefinedBehaviorSanitizer build and tests"
"$root/scripts/build.sh" "$root/build-sanitize" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO='-O1 -g1 -DNDEBUG' \
  -DNORMPACK_SANITIZE=address,undefined -DNORMPACK_BUILD_BENCH=OFF -DNORMPACK_BUILD_PYTHON=OFF \
  -DNORMPACK_SIMD_DISABLED_TARGETS='HWY_SSSE3|HWY_SSE4|HWY_AVX2'
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$root/build-sanitize" --output-on-failure --parallel "$jobs" -E find_package_consumer
