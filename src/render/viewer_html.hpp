// The browser viewer (`normpack view`): one self-contained HTML page (no
// server, no network: the mesh, its codes and the decoder's words inline in
// base64) that draws the mesh with WebGL 2, its normals decoded from their
// codes in the vertex shader by normpack's GLSL ES decoder, with the same
// programs as the offline render (scene.hpp). Orbit with the mouse, zoom
// with the wheel, a switch between original, decoded and difference shading.
//
// The page reads settings from its URL's fragment, e.g.
// view.html#mode=decoded&size=512&azimuth=30&elevation=15&zoom=1 (the mode
// original, decoded or difference; size: a fixed square canvas in pixels),
// and sets window.normpackStatus to "ready" after its first frame or to
// "error: ..." (also on the console) when WebGL 2 or a program fails.
//
// Thread safety: a pure function; thread-safe.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "normpack/gpu.hpp"
#include "normpack/vec3.hpp"
#include "render/scene.hpp"

namespace normpack::render {

struct ViewerContent {
  std::string title;                    // the mesh's name
  std::string codec;                    // Codec::name()
  unsigned bits = 0;
  double bound_deg = 0;                 // certified, beside the codec
  double scale_deg = 1;                 // the top of the difference shading's ramp
  std::span<const Vec3> positions;
  std::span<const Float3> normals;      // the original ones, one per vertex
  std::span<const std::uint32_t> codes;  // one per vertex
  std::span<const std::uint32_t> indices;  // three a triangle
  const gpu::ShaderDecoder* decoder = nullptr;  // GLSL ES 3.00
  View view;                            // the initial camera
  std::string note;                     // a line under the codec (where the normals came from)
};

// The page. O(vertices + triangles + words).
std::string viewer_html(const ViewerContent& content);

// RFC 4648 base64 of bytes. O(n).
std::string base64(const void* data, std::size_t size);

}  // namespace normpack::render
