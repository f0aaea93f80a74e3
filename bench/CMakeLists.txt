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
