# The render layer (src/render/, docs/render.md): Figure 1 and the browser
# viewer. Kept out of libnormpack, so that the library needs neither EGL nor
# FreeType: the tool and the examples link it.
#
# normpack_gl: an OpenGL ES 3.0 context through EGL with no window (Mesa's
# llvmpipe on a machine without a GPU), programs, offscreen targets and the
# decoder words' texture. It uses only types of the public headers, so the
# render example, which links the shared libnormpack, can link it too.
# Built where pkg-config finds egl and glesv2 (Debian libegl-dev, libgles-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(normpack_egl QUIET IMPORTED_TARGET egl glesv2)
if(normpack_egl_FOUND)
  add_library(normpack_gl STATIC gl_offscreen.cpp)
  target_include_directories(normpack_gl PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include
                                                ${NORMPACK_GENERATED_INCLUDE_DIR})
  target_link_libraries(normpack_gl PUBLIC PkgConfig::normpack_egl)
  target_compile_features(normpack_gl PUBLIC cxx_std_20)
  target_compile_options(normpack_gl PRIVATE -Wall -Wextra)
  target_compile_definitions(normpack_gl PUBLIC NORMPACK_HAVE_EGL=1)
endif()

# normpack_render: the scene (camera, shaders), images, text, the figure and
# the viewer page; the GL part only where normpack_gl is built. Text through
# FreeType (Debian libfreetype-dev) with a TrueType font found at run time
# (Debian fonts-dejavu-core by default, NORMPACK_FONT or --font otherwise).
find_package(Freetype REQUIRED)
find_package(PNG REQUIRED)
set(NORMPACK_FONT "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf" CACHE FILEPATH
    "The TrueType font of normpack render's text (Debian fonts-dejavu-core)")
set(render_sources scene.cpp image.cpp figure.cpp viewer_html.cpp)
if(normpack_egl_FOUND)
  list(APPEND render_sources scene_renderer.cpp)
endif()
add_library(normpack_render STATIC ${render_sources})
target_include_directories(normpack_render PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(normpack_render PUBLIC normpack::normpack_static PRIVATE Freetype::Freetype PNG::PNG)
target_compile_options(normpack_render PRIVATE -Wall -Wextra)
target_compile_definitions(normpack_render PRIVATE "NORMPACK_FONT=\"${NORMPACK_FONT}\"")
if(normpack_egl_FOUND)
  target_link_libraries(normpack_render PUBLIC normpack_gl)
endif()
