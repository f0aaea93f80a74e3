#!/usr/bin/env bash
# Installs every Debian package that normpack's build, tests and benchmarks need.
# Idempotent: safe to run on every build. Needs root (or sudo) on Debian 12.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  clang libclang-rt-14-dev
  libqhull-dev          # convex hulls (base polyhedra, coverings, hull certification)
  libcli11-dev          # command line
  nlohmann-json3-dev    # --json output of the command line
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libmeshoptimizer-dev  # octahedral reference coder (bench, comparison)
  libdraco-dev          # octahedral reference coder (bench, comparison)
  libhwy-dev            # portable SIMD with runtime dispatch
  libtbb-dev            # parallel batches and certification
  libhealpix-cxx-dev    # HEALPix codec
  libzstd-dev           # optional entropy stage of the file format
  libxxhash-dev         # the file format's checksums (XXH3-64, format version 2)
  zlib1g-dev            # CRC-32 of format version 1 files
  libtinyobjloader-dev  # OBJ reader
  libpng-dev            # frontier plot
  libzfp-dev            # bench/bench_vectors_zfp: the vector codec beside zfp (skipped, naming it, without)
  python3-matplotlib    # bench/plot_vectors_zfp.py: docs/figures/vectors_zfp.png
  python3-dev pybind11-dev python3-pybind11 python3-numpy  # the Python package (python/): headers, bindings, arrays
  python3-numcodecs python3-zarr python3-entrypoints       # its zarr filter, and the numcodecs.codecs entry point lookup
  python3-dask python3-distributed                         # python/tests: chunked encode on a dask LocalCluster
  python3-pytest                                           # the Python test suite (scripts/test.sh)
  libhdf5-dev           # the HDF5 filter plugin (hdf5/, docs/hdf5.md): HDF5's C library and headers
  hdf5-tools            # tests/hdf5: h5dump -pH and h5repack -f UD= with the plugin on HDF5_PLUGIN_PATH
  python3-h5py          # normpack.h5, the h5py filter class, and its tests
  hdf5-filter-plugin-zfp-serial    # bench/hdf5_bench.py: H5Z-ZFP itself, the filter that normpack's is measured against
  python3-hdf5plugin python3-zfpy  # bench/hdf5_bench.py: ZFP at equal bits (hdf5plugin.Zfp; zfpy where H5Z-ZFP is absent)
  python3-matplotlib    # normpack.plots: the readable frontier plot, code points, error maps (docs/figures/)
  python3-scipy         # normpack.fibonacci_bound: Qhull of the polar codes, certifying Fibonacci past 24 bits
  strace                # tests/cli/test_cli_safe_writes: the order of fsync and rename (skipped without it)
  # The shader decoders' tests (tests/gpu/; each skips, naming it, without its package):
  glslang-tools spirv-tools          # compile every shader variant to SPIR-V and validate it
  libvulkan-dev mesa-vulkan-drivers  # Vulkan loader and headers; lavapipe, a Vulkan device on the CPU
  ocl-icd-opencl-dev opencl-c-headers pocl-opencl-icd  # OpenCL loader and headers; pocl, an OpenCL device on the CPU
  libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri  # normpack render, examples/render_bunny_gpu: OpenGL ES 3.0 offscreen on llvmpipe
  libfreetype-dev fonts-dejavu-core  # normpack render: the figure's text (titles, tick labels), in DejaVu Sans
  chromium chromium-driver python3-selenium python3-pil  # tests/render/viewer_browser.py: the viewer page in headless Chromium
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
