set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_coverings.cpp)
file(GLOB covering_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/coverings/*.txt)
add_custom_command(
  OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/data/coverings -DOUTPUT=${embedded}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_coverings.cmake
  DEPENDS ${covering_files} ${PROJECT_SOURCE_DIR}/cmake/embed_coverings.cmake
  COMMENT "Embedding data/coverings")
# The shader decoders (shaders/), embedded for normpack::gpu and installed
# as files for applications that assemble them themselves.
set(embedded_shaders ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
file(GLOB shader_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl ${PROJECT_SOURCE_DIR}/shaders/*.cl)
add_custom_command(
  OUTPUT ${embedded_shaders}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/shaders -DOUTPUT=${embedded_shaders}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${shader_files} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding shaders")
install(FILES ${shader_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/normpack/shaders)

# Every .cpp under src/ is part of the library (one file per idea), compiled
# once, position-independent, into the objects of both libraries: the shared
# normpack::normpack, which applications link without any of the private
# dependencies below, and the static normpack::normpack_static, which the
# CLI, tests, bench and fuzzers link (they use internals under src/).
file(GLOB_RECURSE normpack_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# src/render/ is not the library's: the tool's pictures, with their own
# dependencies (EGL, FreeType), built by render/CMakeLists.txt.
list(FILTER normpack_sources EXCLUDE REGEX "^${CMAKE_CURRENT_SOURCE_DIR}/render/")
add_library(normpack_objects OBJECT ${normpack_sources} ${embedded} ${embedded_shaders})
set_target_properties(normpack_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(normpack_objects
  PUBLIC ${PROJECT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(normpack_objects PUBLIC cxx_std_20)
target_compile_options(normpack_objects PRIVATE -Wall -Wextra -Wpedantic)
# The private dependencies, linked PRIVATE into both libraries (the static
# one's users get them as link-only dependencies).
set(normpack_private_deps Qhull::qhull_r TBB::tbb)
# SIMD batch paths (src/kernels/): Highway, one binary for every
# x86 target (dynamic dispatch). No FMA contraction anywhere in the library:
# every target and the scalar reference must round identically.
find_package(hwy CONFIG REQUIRED)
list(APPEND normpack_private_deps hwy::hwy)
target_compile_options(normpack_objects PRIVATE -ffp-contract=off)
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
list(APPEND normpack_private_deps tinyobjloader::tinyobjloader_double)
# HEALPix (src/codecs/comparison/healpix_codec.cpp): Debian's healpix_cxx, through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(healpix_cxx REQUIRED IMPORTED_TARGET healpix_cxx)
list(APPEND normpack_private_deps PkgConfig::healpix_cxx)
# The .npk format's optional zstd stage (src/container/): Debian's libzstd,
# through pkg-config (its CMake config is not packaged).
pkg_check_modules(zstd REQUIRED libzstd)
target_include_directories(normpack_objects PRIVATE ${zstd_INCLUDE_DIRS})
list(APPEND normpack_private_deps ${zstd_LINK_LIBRARIES})
# The .npk checksums: XXH3-64 (format version 2) from Debian's libxxhash, and
# CRC-32 (version 1) from zlib, both through pkg-config.
pkg_check_modules(xxhash REQUIRED libxxhash)
pkg_check_modules(zlib REQUIRED zlib)
target_include_directories(normpack_objects PRIVATE ${xxhash_INCLUDE_DIRS} ${zlib_INCLUDE_DIRS})
list(APPEND normpack_private_deps ${xxhash_LINK_LIBRARIES} ${zlib_LINK_LIBRARIES})
target_link_libraries(normpack_objects PRIVATE ${normpack_private_deps})

# Both named libnormpack; the shared one's SONAME carries major.minor, the
# compatibility that normpackConfigVersion.cmake promises (SameMinorVersion).
add_library(normpack_shared SHARED $<TARGET_OBJECTS:normpack_objects>)
add_library(normpack_static STATIC $<TARGET_OBJECTS:normpack_objects>)
set_target_properties(normpack_shared PROPERTIES OUTPUT_NAME normpack EXPORT_NAME normpack
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
set_target_properties(normpack_static PROPERTIES OUTPUT_NAME normpack EXPORT_NAME normpack_static)
foreach(lib normpack_shared normpack_static)
  target_include_directories(${lib}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${lib} PUBLIC cxx_std_20)
  target_link_libraries(${lib} PRIVATE ${normpack_private_deps})
endforeach()
add_library(normpack::normpack ALIAS normpack_shared)
add_library(normpack::normpack_static ALIAS normpack_static)
install(TARGETS normpack_shared EXPORT normpackTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS normpack_static EXPORT normpackStaticTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The pictures of `normpack render` and `normpack view` (docs/render.md).
add_subdirectory(render)
