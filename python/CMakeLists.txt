# The Python package normpack: the C++ extension normpack._normpack (pybind11)
# and the pure-Python modules beside it, assembled in <build>/python/normpack so
# that PYTHONPATH=<build>/python imports it from the build tree. Built wherever
# pybind11 and NumPy are found, with a message saying what is missing elsewhere.

# An instrumented module does not load into an uninstrumented interpreter.
if(NORMPACK_SANITIZE OR NORMPACK_BUILD_FUZZERS)
  message(STATUS "normpack Python package not built: sanitizers or fuzzers instrument every object, and an "
                 "instrumented module does not load into Python")
  return()
endif()

# Debian's interpreter first: python3-numpy, python3-pybind11 and the rest are
# installed for /usr/bin/python3, while a python3 earlier on PATH (pyenv, a
# venv) may lack them. -DPython3_EXECUTABLE=... picks another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "normpack Python package not built: needs Python 3 with its headers, NumPy and pybind11 "
                 "(Debian: python3-dev python3-numpy pybind11-dev; Python3_FOUND=${Python3_FOUND}, "
                 "pybind11_FOUND=${pybind11_FOUND})")
  return()
endif()
message(STATUS "normpack Python package: for ${Python3_EXECUTABLE} (${Python3_VERSION}), in ${PROJECT_BINARY_DIR}/python")

set(package_dir ${PROJECT_BINARY_DIR}/python/normpack)
# NO_EXTRAS: no link-time optimisation of the whole static library into the
# module (minutes of build for nothing: the hot loops are the library's).
pybind11_add_module(normpack_python_ext MODULE NO_EXTRAS src/module.cpp src/vector_bindings.cpp)
target_link_libraries(normpack_python_ext PRIVATE normpack::normpack_static TBB::tbb)
target_compile_options(normpack_python_ext PRIVATE -Wall -Wextra)
set_target_properties(normpack_python_ext PROPERTIES OUTPUT_NAME _normpack LIBRARY_OUTPUT_DIRECTORY ${package_dir})

file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/normpack/*.py)
set(copied "")
foreach(src IN LISTS python_sources)
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${package_dir}/${name}
    DEPENDS ${src})
  list(APPEND copied ${package_dir}/${name})
endforeach()
# Package metadata, so that the numcodecs.codecs entry point finds the codec
# (numcodecs looks entry points up on sys.path) from the build tree too.
set(dist_info ${PROJECT_BINARY_DIR}/python/normpack-${PROJECT_VERSION}.dist-info)
file(WRITE ${dist_info}/METADATA "Metadata-Version: 2.1\nName: normpack\nVersion: ${PROJECT_VERSION}\n"
  "Summary: ${PROJECT_DESCRIPTION}\nLicense: MIT\n")
file(WRITE ${dist_info}/entry_points.txt "[numcodecs.codecs]\nnormpack = normpack.numcodecs:NormPack\nnormpack_vectors = normpack.numcodecs:NormPackVectors\n")
# The interpreter the module was built for: scripts/test.sh runs pytest with it.
file(WRITE ${PROJECT_BINARY_DIR}/python/PYTHON "${Python3_EXECUTABLE}\n")
add_custom_target(normpack_python ALL DEPENDS ${copied} normpack_python_ext)
# normpack.h5 loads the HDF5 filter plugin from the package's plugins/ folder,
# in the build tree and where the package is installed.
if(TARGET h5z_normpack)
  add_custom_target(normpack_python_h5_plugin ALL
    COMMAND ${CMAKE_COMMAND} -E make_directory ${package_dir}/plugins
    COMMAND ${CMAKE_COMMAND} -E copy_if_different $<TARGET_FILE:h5z_normpack> ${package_dir}/plugins/
    DEPENDS h5z_normpack
    COMMENT "normpack.h5: the HDF5 filter plugin into ${package_dir}/plugins")
endif()

# `cmake --install`: the package and its metadata (the numcodecs.codecs entry
# point with it) into a folder on the interpreter's path under the prefix,
# Debian's layout by default (/usr/local/lib/python3.11/dist-packages).
set(NORMPACK_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the Python package, relative to the prefix (or absolute)")
install(DIRECTORY ${package_dir} ${dist_info} DESTINATION ${NORMPACK_PYTHON_INSTALL_DIR}
        PATTERN "__pycache__" EXCLUDE)
