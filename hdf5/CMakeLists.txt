# The HDF5 filter (docs/hdf5.md). The chunk codec (chunk_codec.cpp) needs no
# HDF5 and is always built: the fuzz target and the tests drive it. The plugin
# (libh5z_normpack.so) is built by default wherever HDF5's C library is found,
# into <build>/hdf5-plugin, the folder to put on HDF5_PLUGIN_PATH.
add_library(normpack_h5_chunk STATIC chunk_codec.cpp)
set_target_properties(normpack_h5_chunk PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                   VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(normpack_h5_chunk PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(normpack_h5_chunk PUBLIC normpack::normpack_static)
target_compile_options(normpack_h5_chunk PRIVATE -Wall -Wextra)

set(NORMPACK_HDF5_PLUGIN_DIR ${PROJECT_BINARY_DIR}/hdf5-plugin CACHE INTERNAL "")
if(NOT NORMPACK_BUILD_HDF5)
  message(STATUS "normpack HDF5 filter not built: NORMPACK_BUILD_HDF5=OFF")
  return()
endif()
enable_language(C)  # FindHDF5 compiles a C test program
find_package(HDF5 COMPONENTS C)
if(NOT HDF5_FOUND)
  message(STATUS "normpack HDF5 filter not built: CMake found no HDF5 C library (Debian: libhdf5-dev)")
  return()
endif()
message(STATUS "normpack HDF5 filter: HDF5 ${HDF5_VERSION}, plugin in ${NORMPACK_HDF5_PLUGIN_DIR}")

# SHARED, not MODULE: HDF5 dlopens it from HDF5_PLUGIN_PATH, and programs may
# also link it and call H5Z_normpack_register. Only the C API is exported, and
# the static libraries' symbols stay inside (--exclude-libs), so that a
# process holding another copy of normpack (the Python module) keeps its own.
add_library(h5z_normpack SHARED h5z_normpack.cpp)
set_target_properties(h5z_normpack PROPERTIES OUTPUT_NAME h5z_normpack
  LIBRARY_OUTPUT_DIRECTORY ${NORMPACK_HDF5_PLUGIN_DIR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(h5z_normpack PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> ${HDF5_INCLUDE_DIRS})
target_compile_definitions(h5z_normpack PUBLIC ${HDF5_DEFINITIONS})
target_link_libraries(h5z_normpack PUBLIC ${HDF5_C_LIBRARIES} PRIVATE normpack_h5_chunk)
target_link_options(h5z_normpack PRIVATE -Wl,--exclude-libs,ALL)
target_compile_options(h5z_normpack PRIVATE -Wall -Wextra)

set(NORMPACK_HDF5_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/hdf5/plugins"
    CACHE STRING "Where cmake --install puts libh5z_normpack.so (a folder for HDF5_PLUGIN_PATH)")
install(TARGETS h5z_normpack LIBRARY DESTINATION ${NORMPACK_HDF5_PLUGIN_INSTALL_DIR})
install(FILES include/normpack/h5z_normpack.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/normpack)
