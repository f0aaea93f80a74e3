find_package(benchmark CONFIG REQUIRED)
find_package(meshoptimizer CONFIG)
find_package(draco CONFIG)

add_executable(normpack_bench bench_codecs.cpp bench_lookup_ceiling.cpp)
target_link_libraries(normpack_bench PRIVATE normpack::normpack_static benchmark::benchmark)
# The OnTarget benchmarks force SIMD targets through the library's own
# (src/kernels/) compiled_targets and force_target.
target_include_directories(normpack_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
if(meshoptimizer_FOUND)
  target_link_libraries(normpack_bench PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(normpack_bench PRIVATE NORMPACK_HAVE_MESHOPTIMIZER=1)
endif()
if(draco_FOUND)
  # Only the header-only octahedral toolbox is used.
  target_include_directories(normpack_bench PRIVATE ${draco_INCLUDE_DIRS} /usr/include)
  target_compile_definitions(normpack_bench PRIVATE NORMPACK_HAVE_DRACO=1)
endif()

# The large mesh of bench/tool-vs-cat.sh (the command line against cat).
add_executable(make_big_mesh make_big_mesh.cpp)

# The shader decoders' throughput through Vulkan (lavapipe on a machine
# without a GPU: labelled CPU emulation). Built where the Vulkan loader and
# glslangValidator are found; it shares the test's compute runner.
find_package(Vulkan QUIET)
find_program(NORMPACK_GLSLANG glslangValidator)
if(Vulkan_FOUND AND NORMPACK_GLSLANG)
  add_executable(normpack_gpu_bench bench_gpu_decode.cpp)
  target_link_libraries(normpack_gpu_bench PRIVATE normpack::normpack_static Vulkan::Vulkan)
  target_include_directories(normpack_gpu_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(normpack_gpu_bench PRIVATE "NORMPACK_GLSLANG=\"${NORMPACK_GLSLANG}\"" "NORMPACK_SPIRV_VAL=\"\"")
endif()

# normpack's vector codec beside zfp (Debian libzfp-dev) at equal bits per
# vector (docs/vectors.md), and its smoke test: a tiny run whose CSV
# bench/check_vectors_zfp.py reads, every row present and normpack's measured
# errors within its certified bounds. Without zfp the test skips, naming it.

# By header and library, not find_package(zfp CONFIG): Debian's zfp-config
# asks for OpenMP's C component, which a C++-only project cannot give (its
# configure fails, QUIET or not).
find_path(NORMPACK_ZFP_INCLUDE zfp.h)
find_library(NORMPACK_ZFP_LIBRARY zfp)
set(zfp_FOUND FALSE)
if(NORMPACK_ZFP_INCLUDE AND NORMPACK_ZFP_LIBRARY)
  set(zfp_FOUND TRUE)
endif()
set(NORMPACK_BUNNY ${PROJECT_SOURCE_DIR}/../shared/data/meshes/bun_zipper.ply)
# The checker needs only Python's standard library. Debian's interpreter
# first, as for the Python package; find_program rather than FindPython3,
# whose cached result would come before python/'s choice of interpreter.
find_program(NORMPACK_CHECK_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(NORMPACK_CHECK_PYTHON python3)
if(zfp_FOUND)
  add_executable(normpack_bench_vectors_zfp bench_vectors_zfp.cpp)
  target_link_libraries(normpack_bench_vectors_zfp PRIVATE normpack::normpack_static ${NORMPACK_ZFP_LIBRARY})
  target_include_directories(normpack_bench_vectors_zfp PRIVATE ${NORMPACK_ZFP_INCLUDE})
  target_compile_definitions(normpack_bench_vectors_zfp PRIVATE "NORMPACK_DEFAULT_MESH=\"${NORMPACK_BUNNY}\"")
else()
  message(STATUS "zfp not found (Debian libzfp-dev): normpack_bench_vectors_zfp is not built")
endif()
if(NORMPACK_BUILD_TESTS)
  if(NOT zfp_FOUND)
    add_test(NAME vectors_zfp_smoke COMMAND sh -c "echo 'SKIPPED: zfp was not found (Debian libzfp-dev)'; exit 77")
  elseif(NOT NORMPACK_CHECK_PYTHON)
    add_test(NAME vectors_zfp_smoke COMMAND sh -c "echo 'SKIPPED: no Python 3 interpreter to read the CSV'; exit 77")
  else()
    add_test(NAME vectors_zfp_smoke
      COMMAND ${NORMPACK_CHECK_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_vectors_zfp.py
              $<TARGET_FILE:normpack_bench_vectors_zfp> ${NORMPACK_BUNNY} ${CMAKE_CURRENT_BINARY_DIR}/vectors_zfp_smoke)
  endif()
  set_tests_properties(vectors_zfp_smoke PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
