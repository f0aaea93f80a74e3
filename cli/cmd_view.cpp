// normpack view: one self-contained HTML page that draws a mesh with WebGL
// 2, its normals decoded from their codes in the vertex shader by
// normpack's GLSL ES decoder (render/viewer_html.hpp, docs/render.md).
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "codec_choice.hpp"
#include "exit_codes.hpp"
#include "file_io.hpp"
#include "json_output.hpp"
#include "normpack/container.hpp"
#include "npk_files.hpp"
#include "render/viewer_html.hpp"
#include "scene_input.hpp"

namespace normpack::cli {

namespace {

constexpr double kDeg = 180 / std::numbers::pi;

struct Args {
  std::string input, output;
  CodecRequest request;
  render::View view;
  bool json = false;
};

bool bit_equal(const Float3& a, const Float3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void run(const Args& a) {
  SceneInput scene;
  std::unique_ptr<Codec> codec;
  std::vector<std::uint32_t> codes;
  std::string note;
  if (extension_of(a.input) == ".npk") {
    const CodecRequest& r = a.request;
    if (r.name || r.bits || r.max_error_deg || r.method || r.base || r.table_free)
      throw usage_error(a.input + ": an .npk file's codes are drawn with its own codec; give no codec options");
    const NpkContent c = read_npk_file(a.input, read_file(a.input));
    if (!c.mesh) throw input_error(a.input + ": holds normals only (no MESH section), nothing to draw");
    scene.path = a.input;
    scene.positions = c.mesh->positions();
    for (const auto& t : c.mesh->triangles().vertices) scene.indices.insert(scene.indices.end(), t.begin(), t.end());
    if (scene.indices.empty()) throw input_error(a.input + ": the mesh has no triangles to draw");
    if (c.normals.size() != scene.positions.size())
      throw input_error(a.input + ": " + std::to_string(c.normals.size()) + " normals for " +
                        std::to_string(scene.positions.size()) + " vertices");
    codec = make_codec(c.info.spec);
    // The file keeps decoded directions, not codes: each direction encodes
    // back to its own code (checked), so the shader decodes the file's codes.
    scene.normals = c.normals;
    codes.resize(scene.normals.size());
    std::vector<bool> invalid(scene.normals.size());
    for (std::size_t i : c.invalid) invalid[i] = true;
    for (std::size_t i : c.invalid) scene.normals[i] = {0, 0, 0};
    codec->encode(std::span<const Float3>(scene.normals), codes);
    std::vector<Float3> back(codes.size());
    codec->decode(codes, back);
    for (std::size_t i = 0; i < codes.size(); ++i)
      if (!invalid[i] && !bit_equal(back[i], scene.normals[i]))
        throw input_error(a.input + ": normal " + std::to_string(i) + " is not a direction of " + codec->name());
    note = "From " + std::filesystem::path(a.input).filename().string() +
           ": the original normals are the file's decoded ones (the .npk keeps no others), so the difference is the "
           "shader's decode against the CPU's.";
  } else {
    scene = load_scene(a.input);
    codec = choose_codec(a.request).codec;
    codes.resize(scene.normals.size());
    codec->encode(std::span<const Float3>(scene.normals), codes);
    note = scene.computed ? "Original normals computed from the faces (area-weighted)."
                          : "Original normals as the file holds them.";
  }
  const gpu::ShaderDecoder decoder = glsl_es_decoder(*codec);
  render::ViewerContent v;
  v.title = std::filesystem::path(a.input).filename().string();
  v.codec = codec->name();
  v.bits = codec->bits();
  v.bound_deg = certified_bound(*codec) * kDeg;
  v.scale_deg = render::difference_scale(v.bound_deg, decoder.gpu_allowance * kDeg);
  v.positions = scene.positions;
  v.normals = scene.normals;
  v.codes = codes;
  v.indices = scene.indices;
  v.decoder = &decoder;
  v.view = a.view;
  v.note = note;
  const std::string html = render::viewer_html(v);
  write_file_atomic(a.output, html.data(), html.size(), a.input);
  if (a.json)
    print_json({{"output", a.output},
                {"bytes", html.size()},
                {"codec", codec->name()},
                {"bits", codec->bits()},
                {"bound_deg", v.bound_deg},
                {"vertices", scene.positions.size()},
                {"triangles", scene.indices.size() / 3}});
  else
    std::printf("wrote %s (%zu bytes): %s, %zu vertices, codes decoded by the page's vertex shader\n",
                a.output.c_str(), html.size(), codec->name().c_str(), scene.positions.size());
}

}  // namespace

void setup_view(CLI::App* cmd) {
  auto a = std::make_shared<Args>();
  cmd->add_option("input", a->input, "The mesh (.ply .off .obj) or an .npk file with a mesh section")->required();
  cmd->add_option("-o,--output", a->output, "The HTML page to write")->required();
  add_codec_request_options(cmd, a->request);
  add_view_options(cmd, a->view);
  cmd->add_flag("--json", a->json, "Machine output");
  cmd->callback([a] { run(*a); });
}

}  // namespace normpack::cli
