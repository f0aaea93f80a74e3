// What the picture commands (render, view) draw: a mesh's positions,
// triangles and one normal per vertex, the camera's options, and the codecs
// that have a GLSL ES decoder.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "normpack/codec.hpp"
#include "normpack/gpu.hpp"
#include "normpack/vec3.hpp"
#include "render/scene.hpp"

namespace normpack::cli {

struct SceneInput {
  std::string path;
  std::vector<Vec3> positions;
  std::vector<Float3> normals;          // one per vertex
  std::vector<std::uint32_t> indices;   // three a triangle
  bool computed = false;                // normals computed from the faces (area-weighted)
  std::size_t zero_normals = 0;         // normals with no direction (drawn black)
};

// A mesh (.ply .off .obj, by content) with at least one triangle; throws
// input_error naming the file otherwise (raw .f32 normals have no surface).
SceneInput load_scene(const std::string& path);

// --azimuth, --elevation, --zoom.
void add_view_options(CLI::App* cmd, render::View& view);

// The GLSL ES 3.00 decoder of a codec; usage_error naming the codec when it
// has none (or its table would not fit the texture).
gpu::ShaderDecoder glsl_es_decoder(const Codec& codec);

}  // namespace normpack::cli
