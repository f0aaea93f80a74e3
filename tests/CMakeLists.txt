find_package(GTest REQUIRED)
include(GoogleTest)

# The sanitizer build runs the heavy randomized tests at a reduced size; the
# plain build runs them at full size. Tests read this through
# normpack_test::scale().
if(NORMPACK_SANITIZE)
  set(test_scale 20)
else()
  set(test_scale 1)
endif()

# One executable per tests/<layer>/test_*.cpp, each test registered with CTest.
# A file named here gets its own TIMEOUT (seconds): its tests prove a bound
# on time (linear parsing of huge headers), and fail by running past it.
set(test_timeout_test_mesh_large_headers 20)
set(test_timeout_test_cli_choices 60)
set(test_timeout_test_cli_streaming 240)
file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src IN LISTS test_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE normpack::normpack_static GTest::gtest GTest::gtest_main TBB::tbb)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE
    NORMPACK_TEST_SCALE=${test_scale}
    NORMPACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    NORMPACK_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
    NORMPACK_CLI="$<TARGET_FILE:normpack_cli>")
  add_dependencies(${name} normpack_cli)
  if(DEFINED test_timeout_${name})
    set(timeout ${test_timeout_${name}})
    # The sanitizer build runs several times slower: its limit proves nothing
    # about time (the plain build's does), it only keeps a hang from lasting.
    if(NORMPACK_SANITIZE)
      math(EXPR timeout "${timeout} * 10")
    endif()
  else()
    set(timeout 900)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${timeout})
endforeach()

# The layers include only from below (cmake/check_layering.cmake), and the
# check fails on a planted include from above and on a planted pair of files
# that include each other.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
add_test(NAME layering_catches_include_from_above COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  "-DPLANT=src/geometry/planted.cpp=normpack/research/certificate.hpp"
  -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(layering_catches_include_from_above PROPERTIES PASS_REGULAR_EXPRESSION
  "src/geometry/planted.cpp \\(geometry\\) includes include/normpack/research/certificate.hpp \\(bounds\\): a layer above it")
add_test(NAME layering_catches_mutual_include COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  "-DPLANT=src/bounds/planted_a.hpp=bounds/planted_b.hpp,src/bounds/planted_b.hpp=bounds/planted_a.hpp"
  -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(layering_catches_mutual_include PROPERTIES PASS_REGULAR_EXPRESSION
  "src/bounds/planted_a.hpp and src/bounds/planted_b.hpp include each other")

# An outside project finds the installed package and links it.
add_test(NAME find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX=${CMAKE_CXX_COMPILER} -DREADELF=${CMAKE_READELF} -DVERSION=${PROJECT_VERSION}
    -DSOVERSION=${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(find_package_consumer PROPERTIES TIMEOUT 120)

# tests/codecs/test_methods.cpp checks the octahedral codes bit for bit against
# meshoptimizer's meshopt_encodeFilterOct (Debian libmeshoptimizer-dev).
find_package(meshoptimizer CONFIG REQUIRED)
target_link_libraries(test_methods PRIVATE meshoptimizer::meshoptimizer)

# The version's one place is project(); CITATION.cff repeats it for citers, so
# a test keeps the two equal.
add_test(NAME citation_version
  COMMAND ${CMAKE_COMMAND} -DFILE=${PROJECT_SOURCE_DIR}/CITATION.cff -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/citation_version.cmake)

# The shader decoders' tests (tests/gpu/): the shader tools and the Vulkan
# and OpenCL loaders where CMake finds them; each test skips, naming what is
# missing, where one is not found (Debian glslang-tools, spirv-tools,
# libvulkan-dev with mesa-vulkan-drivers' lavapipe, ocl-icd-opencl-dev and
# opencl-c-headers with pocl-opencl-icd).
find_program(NORMPACK_GLSLANG glslangValidator)
find_program(NORMPACK_SPIRV_VAL spirv-val)
foreach(t test_gpu_shader_compile test_gpu_vulkan test_gpu_opencl)
  target_compile_definitions(${t} PRIVATE
    "NORMPACK_GLSLANG=\"$<$<BOOL:${NORMPACK_GLSLANG}>:${NORMPACK_GLSLANG}>\""
    "NORMPACK_SPIRV_VAL=\"$<$<BOOL:${NORMPACK_SPIRV_VAL}>:${NORMPACK_SPIRV_VAL}>\"")
endforeach()
find_package(Vulkan QUIET)
if(Vulkan_FOUND)
  target_link_libraries(test_gpu_vulkan PRIVATE Vulkan::Vulkan)
  target_compile_definitions(test_gpu_vulkan PRIVATE NORMPACK_HAVE_VULKAN=1)
endif()
find_package(OpenCL QUIET)
if(OpenCL_FOUND)
  target_link_libraries(test_gpu_opencl PRIVATE OpenCL::OpenCL)
  target_compile_definitions(test_gpu_opencl PRIVATE NORMPACK_HAVE_OPENCL=1)
endif()

# The HDF5 filter (hdf5/, docs/hdf5.md), where HDF5 was found: the plugin
# linked and registered, and HDF5's tools loading it from HDF5_PLUGIN_PATH
# (those tests skip, naming them, without Debian's hdf5-tools, and under the
# sanitizers, whose plugin the uninstrumented tools cannot load).
if(TARGET h5z_normpack)
  find_program(NORMPACK_H5DUMP h5dump)
  find_program(NORMPACK_H5REPACK h5repack)
  add_executable(hdf5_filter_tests hdf5/hdf5_filter_tests.cpp)
  target_link_libraries(hdf5_filter_tests PRIVATE h5z_normpack normpack_h5_chunk GTest::gtest GTest::gtest_main)
  foreach(tool H5DUMP H5REPACK)
    if(NOT NORMPACK_${tool})
      set(NORMPACK_${tool} "")  # the tests skip, naming it
    endif()
  endforeach()
  target_compile_definitions(hdf5_filter_tests PRIVATE
    NORMPACK_H5DUMP="${NORMPACK_H5DUMP}" NORMPACK_H5REPACK="${NORMPACK_H5REPACK}"
    NORMPACK_HDF5_PLUGIN_DIR="${NORMPACK_HDF5_PLUGIN_DIR}")
  if(NORMPACK_SANITIZE)
    target_compile_definitions(hdf5_filter_tests PRIVATE NORMPACK_SANITIZED_BUILD)
  endif()
  gtest_discover_tests(hdf5_filter_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
# The pictures (docs/render.md). test_cli_render reads the figure's PNG back
# through the render layer; it skips, naming EGL, where the tool has none.
target_link_libraries(test_cli_render PRIVATE normpack_render)
# The viewer page in headless Chromium against the offline render, and a
# corrupted decoder caught (tests/render/viewer_browser.py); skips (77),
# naming what is missing, without chromium, chromedriver, selenium or PIL.
add_test(NAME viewer_browser
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/render/viewer_browser.py $<TARGET_FILE:normpack_cli>
          ${PROJECT_SOURCE_DIR}/examples/bun_zipper_res4.ply ${CMAKE_CURRENT_BINARY_DIR}/viewer_browser)
set_tests_properties(viewer_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
