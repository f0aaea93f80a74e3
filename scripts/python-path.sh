#!/usr/bin/env bash
# Makes the Python package built in <build>/python (default build/) importable
# from any new shell: a normpack.pth (one folder per line, read by Python's
# site module at start-up) in the site-packages of the interpreter the package
# was built for (CMake writes its path to <build>/python/PYTHON; Debian's
# /usr/bin/python3 where it exists), and, when the `python3` first on PATH is
# another interpreter of the same version (pyenv, a venv: the same ABI), one
# in its site-packages too that also adds the folders NumPy and the other
# Debian packages live in. Writes to the system site-packages as root (or with
# sudo), else to the user's. Idempotent. Undo: delete the normpack.pth files
# it names.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
pkg="$build/python"
if [ ! -f "$pkg/PYTHON" ]; then
  echo "python-path.sh: no Python package in $pkg (CMake did not find pybind11 and NumPy): nothing to do" >&2
  exit 0
fi
built_for="$(cat "$pkg/PYTHON")"
SUDO=""
if [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null; then SUDO="sudo"; fi

# write_pth PYTHON LINES...: normpack.pth in PYTHON's first site-packages
# folder (its user one when that cannot be written).
write_pth() {
  local py="$1"
  shift
  local dir
  dir="$("$py" -c 'import site; print(site.getsitepackages()[0])')"
  if [ "$(id -u)" -ne 0 ] && [ -z "$SUDO" ] && ! { mkdir -p "$dir" 2>/dev/null && [ -w "$dir" ]; }; then
    dir="$("$py" -m site --user-site)"
    mkdir -p "$dir"
    printf '%s\n' "$@" >"$dir/normpack.pth"
  else
    $SUDO mkdir -p "$dir"
    printf '%s\n' "$@" | $SUDO tee "$dir/normpack.pth" >/dev/null
  fi
  echo "python-path.sh: $dir/normpack.pth makes 'import normpack' work for $py"
}

write_pth "$built_for" "$pkg"

on_path="$(command -v python3 || true)"
if [ -n "$on_path" ]; then
  exe_on_path="$("$on_path" -c 'import sys; print(sys.executable)' 2>/dev/null || true)"
  exe_built="$("$built_for" -c 'import sys; print(sys.executable)')"
  ver() { "$1" -c 'import sys; print("%d.%d" % sys.version_info[:2])'; }
  if [ -n "$exe_on_path" ] && [ "$(readlink -f "$exe_on_path")" != "$(readlink -f "$exe_built")" ]; then
    if [ "$(ver "$on_path")" = "$(ver "$built_for")" ]; then
      deps="$("$built_for" -c 'import numpy, os; print(os.path.dirname(os.path.dirname(numpy.__file__)))')"
      write_pth "$on_path" "$pkg" "$deps"
    else
      echo "python-path.sh: python3 on PATH ($exe_on_path) is Python $(ver "$on_path"), the package is built for" \
           "$(ver "$built_for") ($built_for): use that one, or rebuild with -DPython3_EXECUTABLE=$exe_on_path" >&2
    fi
  fi
fi
