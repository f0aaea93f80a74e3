cmake_minimum_required(VERSION 3.22)
project(normpack VERSION 0.7.0 LANGUAGES CXX
        DESCRIPTION "Unit-vector compression with certified maximum angular error")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(NORMPACK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NORMPACK_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(NORMPACK_BUILD_CLI "Build the normpack command-line tool" ON)
set(NORMPACK_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
# The Python package (python/) is built wherever pybind11 and NumPy are found;
# OFF leaves it out (the sanitizer stage: an instrumented module does not load
# into an uninstrumented interpreter).
option(NORMPACK_BUILD_PYTHON "Build the Python package where pybind11 and NumPy are found" ON)
# The HDF5 filter plugin (hdf5/, docs/hdf5.md) is built wherever CMake finds
# HDF5's C library (Debian: libhdf5-dev); OFF leaves it out.
option(NORMPACK_BUILD_HDF5 "Build the HDF5 filter plugin where HDF5 is found" ON)
option(NORMPACK_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only; instruments everything)" OFF)

# The tests drive the command-line tool too (NORMPACK_CLI in tests/).
if(NORMPACK_BUILD_TESTS AND NOT NORMPACK_BUILD_CLI)
  message(FATAL_ERROR "NORMPACK_BUILD_TESTS needs NORMPACK_BUILD_CLI=ON: the tests run the normpack tool; "
                      "turn the tests off (-DNORMPACK_BUILD_TESTS=OFF) to build without it")
endif()

if(NORMPACK_SANITIZE)
  add_compile_options(-fsanitize=${NORMPACK_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${NORMPACK_SANITIZE})
endif()

if(NORMPACK_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "NORMPACK_BUILD_FUZZERS needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Qhull CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)

# normpack/version.hpp, from project()'s version: generated into the build
# tree, found there by everything that links normpack, installed with the
# other public headers.
set(NORMPACK_GENERATED_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
configure_file(cmake/version.hpp.in ${NORMPACK_GENERATED_INCLUDE_DIR}/normpack/version.hpp @ONLY)

add_subdirectory(src)
foreach(lib normpack_objects normpack_shared normpack_static)
  target_include_directories(${lib} PUBLIC $<BUILD_INTERFACE:${NORMPACK_GENERATED_INCLUDE_DIR}>)
endforeach()
if(NORMPACK_BUILD_CLI)
  add_subdirectory(cli)
endif()
add_subdirectory(hdf5)  # before tests/, fuzz/ and python/, which use its targets
if(NORMPACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()
if(NORMPACK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(NORMPACK_BUILD_TESTS OR NORMPACK_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(NORMPACK_BUILD_PYTHON)
  add_subdirectory(python ${PROJECT_BINARY_DIR}/python-build)  # build/python: the package alone
endif()

# ---- install and package config ---------------------------------------------
install(DIRECTORY include/normpack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${NORMPACK_GENERATED_INCLUDE_DIR}/normpack/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/normpack)
install(EXPORT normpackTargets NAMESPACE normpack:: FILE normpackTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/normpack)
install(EXPORT normpackStaticTargets NAMESPACE normpack:: FILE normpackStaticTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/normpack)
configure_package_config_file(cmake/normpackConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/normpackConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/normpack)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/normpackConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/normpackConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/normpackConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/normpack)
