# Fuzz targets (one fuzz_<target>.cpp each, defining LLVMFuzzerTestOneInput)
# and their corpora (corpus/<target>/). Always: a replayer per target (any
# compiler) that runs the corpus once, registered with CTest, so the plain
# and sanitizer builds replay it. With NORMPACK_BUILD_FUZZERS (clang): the
# libFuzzer binaries, fuzz_<target>. See fuzz/README.md.
set(fuzz_targets container ply off obj h5chunk)
foreach(t IN LISTS fuzz_targets)
  if(NORMPACK_BUILD_TESTS)
    add_executable(replay_${t} fuzz_${t}.cpp replay_main.cpp)
    target_link_libraries(replay_${t} PRIVATE normpack::normpack_static)
    add_test(NAME fuzz_replay_${t} COMMAND replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 300)
  endif()
  if(NORMPACK_BUILD_FUZZERS)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_libraries(fuzz_${t} PRIVATE normpack::normpack_static)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
# The HDF5 filter's chunk decoder (hdf5/chunk_codec.hpp; needs no HDF5).
foreach(prefix replay_ fuzz_)
  if(TARGET ${prefix}h5chunk)
    target_link_libraries(${prefix}h5chunk PRIVATE normpack_h5_chunk)
  endif()
endforeach()
