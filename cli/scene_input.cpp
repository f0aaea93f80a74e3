#include "scene_input.hpp"

#include <stdexcept>

#include "exit_codes.hpp"
#include "file_io.hpp"
#include "input_files.hpp"
#include "normpack/mesh.hpp"
#include "progress.hpp"

namespace normpack::cli {

SceneInput load_scene(const std::string& path) {
  if (extension_of(path) == ".f32")
    throw input_error(path + ": raw normals have no surface to draw; give a mesh (.ply .off .obj)");
  Progress progress(true);
  LoadedInput in = load_input(path, NormalWeighting::area, progress);
  SceneInput s;
  s.path = path;
  s.positions = in.mesh->positions();
  s.computed = in.computed;
  if (in.normals.size() == s.positions.size()) {
    s.normals = std::move(in.normals);
  } else {
    // Normals per face corner (an OBJ's vn indices): one per vertex from the faces instead.
    s.normals = compute_vertex_normals(*in.mesh, NormalWeighting::area).normals;
    s.computed = true;
  }
  for (const Float3& n : s.normals) s.zero_normals += !(n.x != 0 || n.y != 0 || n.z != 0);
  for (const auto& t : in.mesh->triangles().vertices) s.indices.insert(s.indices.end(), t.begin(), t.end());
  if (s.indices.empty()) throw input_error(path + ": the mesh has no triangles to draw");
  return s;
}

void add_view_options(CLI::App* cmd, render::View& view) {
  cmd->add_option("--azimuth", view.azimuth_deg, "Camera's angle about +y, degrees from +z towards +x")
      ->capture_default_str()
      ->group("Camera");
  cmd->add_option("--elevation", view.elevation_deg, "Camera's angle above the xz plane, degrees")
      ->check(CLI::Range(-89.0, 89.0))
      ->capture_default_str()
      ->group("Camera");
  cmd->add_option("--zoom", view.zoom, "Magnification; 1 fits the mesh's bounding sphere")
      ->check(CLI::Range(0.05, 50.0))
      ->capture_default_str()
      ->group("Camera");
}

gpu::ShaderDecoder glsl_es_decoder(const Codec& codec) {
  if (!gpu::has_shader_decoder(codec))
    throw usage_error(codec.name() +
                      " has no shader decoder (methods with one: octahedral, octahedral-precise, barycentric, "
                      "dense-barycentric, subdivision, table, geodesic)");
  try {
    return gpu::make_shader_decoder(codec, gpu::ShaderLanguage::glsl_es300);
  } catch (const std::invalid_argument& e) {
    throw usage_error(e.what());
  }
}

}  // namespace normpack::cli
