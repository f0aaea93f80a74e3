# The example programs (README.md): each includes only <normpack/normpack.hpp>
# and links only normpack::normpack, as an application would. CTest runs
# every one (example_*); an example checks its own result and exits non-zero
# when it is wrong.
set(normpack_examples encode_mesh_normals decode_vertex_buffer pick_codec_by_error)
foreach(name IN LISTS normpack_examples)
  add_executable(example_${name} ${name}.cpp)
  target_link_libraries(example_${name} PRIVATE normpack::normpack)
  target_compile_options(example_${name} PRIVATE -Wall -Wextra)
endforeach()

add_test(NAME example_encode_mesh_normals
         COMMAND example_encode_mesh_normals ${CMAKE_CURRENT_SOURCE_DIR}/bun_zipper_res4.ply)
add_test(NAME example_decode_vertex_buffer COMMAND example_decode_vertex_buffer)
add_test(NAME example_pick_codec_by_error COMMAND example_pick_codec_by_error 0.6)

# The offscreen render of the bunny with normals decoded in the vertex shader
# (GLSL ES 3.00) against CPU-decoded normals: OpenGL ES 3.0 through EGL
# (Debian libegl-dev, libgles-dev; Mesa's llvmpipe renders it on the CPU),
# its context, programs and offscreen target from normpack_gl (src/render/,
# which `normpack render` uses too). Built where that is; the test skips
# (exit 77) without a display.
if(TARGET normpack_gl)
  add_executable(example_render_bunny_gpu render_bunny_gpu.cpp)
  target_link_libraries(example_render_bunny_gpu PRIVATE normpack::normpack normpack_gl)
  target_compile_options(example_render_bunny_gpu PRIVATE -Wall -Wextra)
  add_test(NAME example_render_bunny_gpu
           COMMAND example_render_bunny_gpu ${CMAKE_CURRENT_SOURCE_DIR}/bun_zipper_res4.ply)
  set_tests_properties(example_render_bunny_gpu PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The paper's use case through HDF5, in C (docs/hdf5.md): a time-dependent
# normal field written through the normpack filter, one step and one subset
# across steps read back within the stored bound. Where the plugin is built.
if(TARGET h5z_normpack)
  enable_language(C)
  add_executable(example_hdf5_time_series hdf5_time_series.c)
  target_link_libraries(example_hdf5_time_series PRIVATE h5z_normpack m)
  target_compile_options(example_hdf5_time_series PRIVATE -Wall -Wextra)
  add_test(NAME example_hdf5_time_series
           COMMAND example_hdf5_time_series ${CMAKE_CURRENT_BINARY_DIR}/normals_time_series.h5 16 20000 4096 0.1)
endif()
