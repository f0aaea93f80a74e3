# Installs normpack from its build tree into a private prefix, then builds
# tests/consumer against that prefix twice:
# - with the shared normpack::normpack, every private dependency's package
#   disabled: it must configure, compile with no include directory but the
#   prefix's, link no library of those dependencies directly (readelf -d),
#   and run;
# - with normpack::normpack_static (COMPONENTS static), its dependencies
#   found: it must link and run.
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(rc)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

run("install" ${CMAKE_COMMAND} --install "${BINARY_DIR}" --prefix "${prefix}")

# ---- shared -------------------------------------------------------------------
set(build "${WORK_DIR}/shared")
run("configuring the consumer" ${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/consumer" -B "${build}"
    -G "${GENERATOR}" -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${prefix}
    -DNORMPACK_VERSION=${VERSION} -DCMAKE_EXPORT_COMPILE_COMMANDS=ON
    -DCMAKE_DISABLE_FIND_PACKAGE_Qhull=ON -DCMAKE_DISABLE_FIND_PACKAGE_TBB=ON
    -DCMAKE_DISABLE_FIND_PACKAGE_hwy=ON -DCMAKE_DISABLE_FIND_PACKAGE_tinyobjloader=ON
    -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON)
run("building the consumer" ${CMAKE_COMMAND} --build "${build}")

file(READ "${build}/compile_commands.json" commands)
string(JSON entries LENGTH "${commands}")
math(EXPR last "${entries} - 1")
foreach(i RANGE ${last})
  string(JSON command GET "${commands}" ${i} command)
  separate_arguments(args UNIX_COMMAND "${command}")
  set(next_is_dir FALSE)
  foreach(arg IN LISTS args)
    set(dir "")
    if(next_is_dir)
      set(dir "${arg}")
      set(next_is_dir FALSE)
    elseif(arg MATCHES "^-(I|isystem|iquote|idirafter)$")
      set(next_is_dir TRUE)
    elseif(arg MATCHES "^-(I|isystem|iquote|idirafter)(.+)$")
      set(dir "${CMAKE_MATCH_2}")
    endif()
    if(dir AND NOT dir MATCHES "^${prefix}/")
      message(FATAL_ERROR "the consumer compiles with an include directory outside the prefix: ${dir}")
    endif()
  endforeach()
  # The same command listing the headers it reads: none of a private
  # dependency's, though they sit in the system's include directories.
  list(FIND args "-o" o)
  math(EXPR object "${o} + 1")
  list(REMOVE_AT args ${o} ${object})
  list(REMOVE_ITEM args "-c")
  run("listing the consumer's headers" ${args} -M)
  string(REGEX MATCH "[^ \\\n]*(qhull|tbb|hwy|zstd|png|healpix|tinyobj)[^ \\\n]*" header "${output}")
  if(header)
    message(FATAL_ERROR "the consumer reads a header of a private dependency of normpack: ${header}")
  endif()
endforeach()

run("readelf" ${READELF} -d "${build}/consumer")
string(REGEX MATCHALL "\\(NEEDED\\)[^\n]*\\[[^]\n]*\\]" needed "${output}")
set(found_normpack FALSE)
foreach(line IN LISTS needed)
  string(REGEX REPLACE ".*\\[([^]]*)\\]" "\\1" lib "${line}")
  if(lib MATCHES "^libnormpack\\.so\\.${SOVERSION}$")
    set(found_normpack TRUE)
  endif()
  string(TOLOWER "${lib}" lower)
  if(lower MATCHES "qhull|tbb|hwy|zstd|png|healpix|tinyobjloader")
    message(FATAL_ERROR "the consumer links ${lib} directly: a private dependency of normpack")
  endif()
endforeach()
if(NOT found_normpack)
  message(FATAL_ERROR "the consumer does not link libnormpack.so.${SOVERSION}: ${needed}")
endif()
run("the shared consumer" "${build}/consumer")
message(STATUS "${output}")

# ---- static -------------------------------------------------------------------
set(build "${WORK_DIR}/static")
run("configuring the static consumer" ${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/consumer" -B "${build}"
    -G "${GENERATOR}" -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${prefix}
    -DNORMPACK_VERSION=${VERSION} -DNORMPACK_CONSUMER_STATIC=ON)
run("building the static consumer" ${CMAKE_COMMAND} --build "${build}")
run("the static consumer" "${build}/consumer")
message(STATUS "${output}")
