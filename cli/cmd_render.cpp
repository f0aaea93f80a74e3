// normpack render: the paper's Figure 1 for any mesh (docs/render.md). The
// mesh drawn offscreen through OpenGL ES 3.0 (EGL, llvmpipe on a machine
// without a GPU) with its normals decoded from their codes in the vertex
// shader by normpack's GLSL ES decoders, beside its own normals and a
// per-pixel map of the angle between them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "codec_choice.hpp"
#include "exit_codes.hpp"
#include "file_io.hpp"
#include "json_output.hpp"
#include "render/figure.hpp"
#include "render/image.hpp"
#include "render/scene.hpp"
#include "scene_input.hpp"
#ifdef NORMPACK_HAVE_EGL
#include "render/gl_offscreen.hpp"
#include "render/scene_renderer.hpp"
#endif

namespace normpack::cli {

namespace {

constexpr double kDeg = 180 / std::numbers::pi;

struct Args {
  std::string input, output, panel, font;
  std::vector<unsigned> bits;
  std::vector<double> max_error;
  std::vector<std::string> codecs;
  std::optional<std::string> method, base;
  bool table_free = false, json = false;
  int width = 1280, size = 512;
  render::View view;
};

// The codecs asked for, in the order --codec, --bits, --max-error.
std::vector<std::unique_ptr<Codec>> chosen_codecs(const Args& a) {
  std::vector<std::unique_ptr<Codec>> out;
  if (!a.codecs.empty() && (a.method || a.base || a.table_free))
    throw usage_error("--codec names a codec whole: not with --method, --base or --table-free");
  for (const std::string& name : a.codecs) out.push_back(build_spec(parse_codec_name(name)));
  const auto request = [&](std::optional<unsigned> bits, std::optional<double> max_error) {
    CodecRequest r;
    r.bits = bits;
    r.max_error_deg = max_error;
    r.method = a.method;
    r.base = a.base;
    r.table_free = a.table_free;
    out.push_back(choose_codec(r).codec);
  };
  for (unsigned b : a.bits) request(b, std::nullopt);
  for (double e : a.max_error) request(std::nullopt, e);
  if (out.empty())
    for (unsigned b : {8u, 12u, 16u}) request(b, std::nullopt);
  return out;
}

std::string degrees_text(double deg) {
  char text[32];
  std::snprintf(text, sizeof text, deg >= 0.1 ? "%.3g" : "%.2g", deg);
  return std::string(text) + "\u00b0";
}

#ifdef NORMPACK_HAVE_EGL

struct Measured {
  double max_deg = 0, mean_deg = 0, p99_deg = 0;
  std::size_t pixels = 0;
};

// The angle per covered pixel, from an image of ShadeMode::angle. A pixel's
// normals are interpolated from its triangle's vertices and normalised, so
// where they nearly cancel (a fold, a thin ear) a small error at the
// vertices grows: the maximum may pass the bound, the 99th percentile
// rarely does.
Measured measure(const std::vector<std::uint8_t>& angle_rgba) {
  Measured m;
  std::vector<double> angles;
  for (std::size_t i = 0; i < angle_rgba.size(); i += 4)
    if (angle_rgba[i + 3] != 0) angles.push_back(render::unpack_angle_deg(&angle_rgba[i]));
  m.pixels = angles.size();
  if (angles.empty()) return m;
  double sum = 0;
  for (double a : angles) sum += a;
  m.mean_deg = sum / angles.size();
  const auto at = angles.begin() + static_cast<std::ptrdiff_t>(0.99 * (angles.size() - 1));
  std::nth_element(angles.begin(), at, angles.end());
  m.p99_deg = *at;
  m.max_deg = *std::max_element(angles.begin(), angles.end());
  return m;
}

// The largest angle between a vertex's normal and its CPU-decoded code
// (what the certified bound covers), degrees; normals without a direction
// are left out.
double vertex_max_deg(const Codec& codec, const std::vector<Float3>& normals, const std::vector<std::uint32_t>& codes) {
  std::vector<Float3> decoded(codes.size());
  codec.decode(codes, decoded);
  double worst = 0;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const Vec3 a = to_vec3(normals[i]), b = to_vec3(decoded[i]);
    if (norm(a) > 0 && norm(b) > 0) worst = std::max(worst, angle_between(a, b) * kDeg);
  }
  return worst;
}

void run(const Args& a) {
  if (a.width < 400) throw usage_error("--width " + std::to_string(a.width) + ": at least 400 pixels");
  if (a.size < 16 || a.size > 4096) throw usage_error("--size " + std::to_string(a.size) + ": 16 to 4096 pixels");
  const std::string font = a.font.empty() ? render::default_font_path() : a.font;
  if (a.panel.empty() && !std::filesystem::exists(font))
    throw unreachable_error("no font at " + font + " for the figure's text (Debian fonts-dejavu-core; or --font)");
  const std::vector<std::unique_ptr<Codec>> codecs = chosen_codecs(a);
  if (!a.panel.empty() && codecs.size() != 1)
    throw usage_error("--panel draws one codec's panel: name one codec (one --bits, --max-error or --codec)");
  std::vector<gpu::ShaderDecoder> decoders;
  for (const auto& c : codecs) decoders.push_back(glsl_es_decoder(*c));
  const SceneInput scene = load_scene(a.input);

  std::string why;
  const auto context = render::GlContext::open(why);
  if (!context) throw unreachable_error("normpack render needs OpenGL ES 3.0 through EGL: " + why);
  render::SceneRenderer renderer(scene.positions, scene.normals, scene.indices);
  const render::Camera cam = render::camera(render::frame(scene.positions), a.view);

  const std::size_t columns = codecs.size() + 1;
  const render::FigureLayout probe = render::figure_layout(columns, 1);
  // Panels narrower than kMinPanel would crop their titles: the figure grows past --width instead.
  constexpr int kMinPanel = 240;
  const int size = a.panel.empty() ? std::max(kMinPanel, (a.width - probe.width + static_cast<int>(columns)) /
                                                             static_cast<int>(columns))
                                   : a.size;
  std::vector<render::FigureColumn> figure(1);
  nlohmann::json panels = nlohmann::json::array();
  std::vector<std::uint32_t> codes(scene.normals.size());
  for (std::size_t i = 0; i < codecs.size(); ++i) {
    const Codec& codec = *codecs[i];
    codec.encode(std::span<const Float3>(scene.normals), codes);
    try {
      renderer.set_codes(decoders[i], codes);
    } catch (const std::runtime_error& e) {
      throw unreachable_error(codec.name() + ": " + e.what());
    }
    const double bound_deg = certified_bound(codec) * kDeg;
    const double allowance_deg = decoders[i].gpu_allowance * kDeg;
    const double scale = render::difference_scale(bound_deg, allowance_deg);
    if (!a.panel.empty()) {
      const render::ShadeMode mode = a.panel == "original"  ? render::ShadeMode::original
                                     : a.panel == "decoded" ? render::ShadeMode::decoded
                                                            : render::ShadeMode::difference;
      const auto rgba = renderer.draw(mode, cam, size, scale);
      render::Image img(size, size);
      img.paste_rgba(rgba, size, size, 0, 0);
      const auto png = render::encode_png(img);
      write_file_atomic(a.output, png.data(), png.size(), a.input);
      if (a.json)
        print_json({{"output", a.output}, {"width", size}, {"height", size}, {"panel", a.panel},
                    {"codec", codec.name()}, {"renderer", context->renderer()}});
      else
        std::printf("wrote %s (%dx%d): the %s panel of %s\n", a.output.c_str(), size, size, a.panel.c_str(),
                    codec.name().c_str());
      return;
    }
    if (i == 0) {
      figure[0].shaded = renderer.draw(render::ShadeMode::original, cam, size, scale);
      figure[0].title = "original normals";
      figure[0].lines = {scene.computed ? "computed from the faces" : "float, as the file holds them",
                         std::to_string(scene.positions.size()) + " vertices, " +
                             std::to_string(scene.indices.size() / 3) + " triangles"};
      figure[0].notes = {"Top: the mesh shaded with each",
                         "column's normals: a sharp highlight",
                         "and a studio's reflection, whose",
                         "edges bend where normals err.",
                         "Bottom: the angle, pixel by pixel,",
                         "between the original normal and",
                         "the one decoded from its code in",
                         "the vertex shader (GLSL ES 3.00)."};
    }
    const Measured m = measure(renderer.draw(render::ShadeMode::angle, cam, size, scale));
    render::FigureColumn col;
    col.title = std::to_string(codec.bits()) + " bits";
    const double vertex_deg = vertex_max_deg(codec, scene.normals, codes);
    col.lines = {codec.name(), "certified bound " + degrees_text(bound_deg) + "; vertices: max " +
                                   degrees_text(vertex_deg),
                 "pixels: 99% under " + degrees_text(m.p99_deg) + ", mean " + degrees_text(m.mean_deg)};
    col.shaded = renderer.draw(render::ShadeMode::decoded, cam, size, scale);
    col.difference = renderer.draw(render::ShadeMode::difference, cam, size, scale);
    col.scale_deg = scale;
    col.bound_deg = bound_deg;
    figure.push_back(std::move(col));
    panels.push_back({{"codec", codec.name()},
                      {"bits", codec.bits()},
                      {"bound_deg", bound_deg},
                      {"gpu_allowance_deg", allowance_deg},
                      {"scale_deg", scale},
                      {"max_vertex_angle_deg", vertex_deg},
                      {"max_pixel_angle_deg", m.max_deg},
                      {"p99_pixel_angle_deg", m.p99_deg},
                      {"mean_pixel_angle_deg", m.mean_deg},
                      {"pixels", m.pixels}});
  }
  const std::string name = std::filesystem::path(a.input).filename().string();
  const std::string heading = name + ": normals decoded in the vertex shader (OpenGL ES 3.0 on " +
                              context->renderer().substr(0, context->renderer().find(' ')) + ")";
  render::Image img(1, 1);
  try {
    img = render::compose_figure(figure, size, font, heading);
  } catch (const std::runtime_error& e) {
    throw unreachable_error(e.what());
  }
  const auto png = render::encode_png(img);
  write_file_atomic(a.output, png.data(), png.size(), a.input);
  const render::FigureLayout layout = render::figure_layout(columns, size);
  for (std::size_t i = 0; i < panels.size(); ++i) panels[i]["x"] = layout.column_x[i + 1];
  if (a.json) {
    print_json({{"output", a.output},
                {"width", img.width},
                {"height", img.height},
                {"panel_size", size},
                {"original_x", layout.column_x[0]},
                {"shaded_y", layout.shaded_y},
                {"difference_y", layout.difference_y},
                {"renderer", context->renderer()},
                {"panels", panels}});
    return;
  }
  std::printf("wrote %s (%dx%d), rendered by %s\n", a.output.c_str(), img.width, img.height,
              context->renderer().c_str());
  for (const auto& p : panels)
    std::printf("  %-36s bound %.4g deg, vertices up to %.4g deg; pixels: 99%% under %.4g deg, mean %.3g\n",
                p["codec"].get<std::string>().c_str(), p["bound_deg"].get<double>(),
                p["max_vertex_angle_deg"].get<double>(), p["p99_pixel_angle_deg"].get<double>(),
                p["mean_pixel_angle_deg"].get<double>());
}

#else

void run(const Args&) {
  throw unreachable_error(
      "normpack render needs OpenGL ES 3.0 through EGL, and this normpack was built without it (CMake found no "
      "egl and glesv2 through pkg-config: Debian libegl-dev, libgles-dev)");
}

#endif

}  // namespace

void setup_render(CLI::App* cmd) {
  auto a = std::make_shared<Args>();
  cmd->add_option("mesh", a->input, "The mesh (.ply .off .obj)")->required();
  cmd->add_option("-o,--output", a->output, "The PNG to write")->required();
  cmd->add_option("--bits", a->bits, "Bit budgets, one column each, e.g. 8,12,16 (default 8,12,16 when no codec "
                                     "is named): the frontier's best codec at each, or --method's")
      ->delimiter(',')
      ->check(CLI::Range(1u, 32u))
      ->group("Codec");
  cmd->add_option("--max-error", a->max_error,
                  "Target errors in degrees, one column each: the fewest bits whose certified bound meets each")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 180.0))
      ->group("Codec");
  cmd->add_option("--codec", a->codecs, "Codecs by full name (METHOD:BASE:BITS or METHOD:BITS), one column each")
      ->delimiter(',')
      ->group("Codec");
  cmd->add_option("--method", a->method, "Method for --bits and --max-error (see `normpack methods`)")->group("Codec");
  cmd->add_option("--base", a->base, "Base polyhedron of --method")->group("Codec");
  cmd->add_flag("--table-free", a->table_free, "Only codecs that need no table of codes")->group("Codec");
  cmd->add_option("--width", a->width, "Width of the figure in pixels (at least 400; more where each column would be under 240)")->capture_default_str();
  cmd->add_option("--panel", a->panel,
                  "Write one panel alone, --size pixels square, with no text: original, decoded or difference")
      ->check(CLI::IsMember({"original", "decoded", "difference"}));
  cmd->add_option("--size", a->size, "Side of the --panel image in pixels")->capture_default_str();
  cmd->add_option("--font", a->font, "TrueType font of the text (default " + render::default_font_path() + ")");
  add_view_options(cmd, a->view);
  cmd->add_flag("--json", a->json, "Machine output: the figure's layout and each codec's measured pixel angles");
  cmd->callback([a] { run(*a); });
}

}  // namespace normpack::cli
