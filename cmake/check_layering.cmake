# The layering check (CTest: layering): every quoted #include of src/, include/
# and cli/ must point to a file of its own layer or of a layer below it, and no
# two files may include each other. Fails naming each offending line.
#
#   cmake -DSOURCE_DIR=<repository root> [-DPLANT=<path>=<include>,...] -P check_layering.cmake
#
# PLANT adds files that do not exist (each with one quoted #include), so the
# tests can show that a bad include is caught without touching the tree.
#
# The layers, from the bottom up, and what each may include besides itself:
#   api        include/normpack/*.hpp: the user API, the contract every layer
#              may rely on; it includes only itself.
#   core       src/core: the implementation half of the codec contract
#              (CodecCore, the base every codec derives from: the cores, the
#              batch hooks and the batch tuning constants that the user
#              header leaves out), on the api only.
#   util       src/util: allocation, once-only and safe-file-writing helpers.
#   geometry   src/geometry, and the research headers of polyhedra, hulls,
#              solids, the catalogue, coverings and the criteria.
#   bounds     src/bounds, and the research headers of bounds and certificates.
#   kernels    src/kernels: the codecs' SIMD inner loops. They work on plain
#              arrays and tables handed to them, never on a codec class, so a
#              codec includes its kernel and a kernel includes no codec (not
#              even codecs/common): below codecs, above bounds.
#   codecs     src/codecs (common, paper, own, comparison, the registry and
#              the frontier), and research/dense.hpp.
#   gpu        src/gpu: the shader decoders' host side (normpack/gpu.hpp), on
#              the codecs' public and research API: above codecs.
#   vectors    src/vectors: the vector codec (normpack/vector_codec.hpp), a
#              direction codec and a magnitude quantizer: above codecs.
#   mesh       src/mesh: mesh I/O, on the api and util only.
#   container  src/container: the .npk format, on everything below.
#   render     src/render: the tool's pictures (Figure 1, the browser
#              viewer), on the public headers and util only; not part of
#              the library (it brings EGL and FreeType).
#   cli        cli/: everything.
cmake_minimum_required(VERSION 3.20)

if(NOT SOURCE_DIR)
  message(FATAL_ERROR "check_layering.cmake: pass -DSOURCE_DIR=<repository root>")
endif()

set(allowed_api api)
set(allowed_core api core)
set(allowed_util api util)
set(allowed_geometry api util geometry)
set(allowed_bounds api core util geometry bounds)
set(allowed_kernels api core util geometry bounds kernels)
set(allowed_codecs api core util geometry bounds kernels codecs)
set(allowed_gpu api core util geometry bounds kernels codecs gpu)
set(allowed_vectors api core util geometry bounds kernels codecs vectors)
set(allowed_mesh api util mesh)
set(allowed_container api core util geometry bounds kernels codecs vectors mesh container)
set(allowed_render api util render)
set(allowed_cli api core util geometry bounds kernels codecs gpu vectors mesh container render cli)

set(research_geometry polyhedron refine hull solids criteria covering catalogue)
set(research_bounds bounds certificate hull_certificate encoder_error)
set(research_codecs dense frontier)

function(layer_of path out)
  set(layer "")
  if(path MATCHES "^include/normpack/research/([^/]+)\\.hpp$")
    set(name ${CMAKE_MATCH_1})
    foreach(l geometry bounds codecs)
      if(name IN_LIST research_${l})
        set(layer ${l})
      endif()
    endforeach()
  elseif(path MATCHES "^include/normpack/[^/]+$")
    set(layer api)
  elseif(path MATCHES "^src/(core|util|geometry|bounds|kernels|codecs|gpu|vectors|mesh|container|render)/")
    set(layer ${CMAKE_MATCH_1})
  elseif(path MATCHES "^cli/")
    set(layer cli)
  endif()
  set(${out} "${layer}" PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE found RELATIVE ${SOURCE_DIR}
  ${SOURCE_DIR}/src/* ${SOURCE_DIR}/include/* ${SOURCE_DIR}/cli/*)
set(files "")
foreach(f IN LISTS found)
  if(f MATCHES "\\.(cpp|hpp|h|inc)$")
    list(APPEND files ${f})
  endif()
endforeach()
set(planted_files "")
string(REPLACE "," ";" plants "${PLANT}")
foreach(p IN LISTS plants)
  if(NOT p MATCHES "^([^=]+)=(.+)$")
    message(FATAL_ERROR "PLANT entries are <path>=<include>, not ${p}")
  endif()
  list(APPEND files ${CMAKE_MATCH_1})
  list(APPEND planted_files ${CMAKE_MATCH_1})
  set(planted_include_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
endforeach()

set(problems "")
set(edges "")
foreach(f IN LISTS files)
  layer_of(${f} from_layer)
  if(from_layer STREQUAL "")
    if(f MATCHES "^include/normpack/research/")
      list(APPEND problems
           "${f}: a research header with no layer: add it to research_<layer> in cmake/check_layering.cmake")
    endif()
    continue()
  endif()
  if(f IN_LIST planted_files)
    set(targets "${planted_include_${f}}")
  else()
    file(STRINGS ${SOURCE_DIR}/${f} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"[^\"]+\"")
    set(targets "")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*$" "\\1" t "${line}")
      list(APPEND targets ${t})
    endforeach()
  endif()
  get_filename_component(dir ${f} DIRECTORY)
  foreach(t IN LISTS targets)
    # The include path of the build: include/ for normpack/..., src/ for the
    # layers' private files; otherwise beside the including file.
    set(to "")
    foreach(candidate include/${t} src/${t} ${dir}/${t})
      if(to STREQUAL "" AND candidate IN_LIST files)
        set(to ${candidate})
      endif()
    endforeach()
    # normpack/version.hpp is generated into the build tree from
    # cmake/version.hpp.in (the version's one place is project()): api.
    if(to STREQUAL "" AND t STREQUAL "normpack/version.hpp" AND EXISTS ${SOURCE_DIR}/cmake/version.hpp.in)
      continue()
    endif()
    if(to STREQUAL "")
      list(APPEND problems "${f}: #include \"${t}\" names no file of src/, include/ or cli/")
      continue()
    endif()
    list(APPEND edges "${f}>${to}")
    layer_of(${to} to_layer)
    if(NOT to_layer IN_LIST allowed_${from_layer})
      list(APPEND problems "${f} (${from_layer}) includes ${to} (${to_layer}): a layer above it")
    endif()
  endforeach()
endforeach()

foreach(e IN LISTS edges)
  string(REPLACE ">" ";" pair "${e}")
  list(GET pair 0 a)
  list(GET pair 1 b)
  if(a STRLESS b AND "${b}>${a}" IN_LIST edges)
    list(APPEND problems "${a} and ${b} include each other")
  endif()
endforeach()

list(LENGTH files file_count)
list(LENGTH edges edge_count)
if(problems)
  list(JOIN problems "\n  " text)
  message(FATAL_ERROR "layering: ${file_count} files, ${edge_count} includes; broken:\n  ${text}")
endif()
message(STATUS "layering: ${file_count} files, ${edge_count} includes, each from its own layer or below; "
               "no two files include each other")
