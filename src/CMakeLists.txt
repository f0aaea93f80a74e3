set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_coverings.cpp)
file(GLOB covering_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/coverings/*.txt)
add_custom_command(
  OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/data/coverings -DOUTPUT=${embedded}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_coverings.cmake
  DEPENDS ${covering_files} ${PROJECT_SOURCE_DIR}/cmake/embed_coverings.cmake
  COMMENT "Embedding data/coverings")

# Every .cpp under src/ is part of the library (one file per idea).
file(GLOB_RECURSE normpack_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(normpack ${normpack_sources} ${embedded})
add_library(normpack::normpack ALIAS normpack)
target_include_directories(normpack
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(normpack PUBLIC cxx_std_20)
target_compile_options(normpack PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(normpack PRIVATE Qhull::qhull_r TBB::tbb)
# SIMD batch paths (src/kernels/): Highway, one binary for every
# x86 target (dynamic dispatch). No FMA contraction anywhere in the library:
# every target and the scalar reference must round identically.
find_package(hwy CONFIG REQUIRED)
target_link_libraries(normpack PRIVATE hwy::hwy)
target_compile_options(normpack PRIVATE -ffp-contract=off)
# Targets left out of the SIMD kernels (a Highway target expression such as
# HWY_SSSE3|HWY_SSE4|HWY_AVX2): the sanitizer stage of scripts/test.sh builds
# only AVX-512 and the baseline, since instrumenting every target's copy of
# the kernels is most of its build time; the Release stage tests them all.
set(NORMPACK_SIMD_DISABLED_TARGETS "" CACHE STRING "Highway targets not to compile into the SIMD kernels")
# Every src/kernels/*.cpp is compiled once per target (foreach_target.h),
# targets.cpp too, so that the targets it reports are the kernels' own.
if(NORMPACK_SIMD_DISABLED_TARGETS)
  file(GLOB kernel_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cpp)
  set_source_files_properties(${kernel_sources} PROPERTIES
    COMPILE_DEFINITIONS "HWY_DISABLED_TARGETS=(${NORMPACK_SIMD_DISABLED_TARGETS})")
endif()
# OBJ input (src/mesh/obj_reader.cpp); the float64 build, for exact coordinates.
find_package(tinyobjloader CONFIG REQUIRED)
target_link_libraries(normpack PRIVATE tinyobjloader::tinyobjloader_double)
# HEALPix (src/codecs/comparison/healpix_codec.cpp): Debian's healpix_cxx, through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(healpix_cxx REQUIRED IMPORTED_TARGET healpix_cxx)
target_link_libraries(normpack PRIVATE PkgConfig::healpix_cxx)
set_target_properties(normpack PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS normpack EXPORT normpackTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The .npk format's optional zstd stage (src/container/): Debian's libzstd,
# through pkg-config (its CMake config is not packaged).
find_package(PkgConfig REQUIRED)
pkg_check_modules(zstd REQUIRED libzstd)
target_include_directories(normpack PRIVATE ${zstd_INCLUDE_DIRS})
target_link_libraries(normpack PRIVATE ${zstd_LINK_LIBRARIES})
