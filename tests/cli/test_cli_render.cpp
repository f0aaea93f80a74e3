// normpack render and normpack view (docs/render.md): the figure is written,
// wide enough, its codec columns differ from the original where the codec
// errs and not where it does not; bad input is refused with the tool's exit
// codes; the viewer page is self-contained and carries the GLSL ES decoder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/cli_run.hpp"
#include "render/image.hpp"

namespace {

using namespace cli_test;

const std::string kBunny = std::string(NORMPACK_SOURCE_DIR) + "/examples/bun_zipper_res4.ply";

// Runs render; skips the test, naming what is missing, where the tool has
// no EGL or no font (exit 3 and a message naming it).
#define RUN_RENDER(result, args)                                                          \
  const CliRun result = run("render " + std::string(args));                              \
  if (result.code == 3 && (result.err.find("EGL") != std::string::npos ||                \
                           result.err.find("no font") != std::string::npos))             \
  GTEST_SKIP() << result.err

std::vector<std::uint8_t> bytes_of(const fs::path& p) {
  const std::string s = slurp(p);
  return {s.begin(), s.end()};
}

// Pixels of two panels whose largest channel difference exceeds `threshold`,
// and the largest difference.
std::pair<std::size_t, int> compare_panels(const normpack::render::Image& img, int ax, int bx, int y, int size,
                                           int threshold) {
  std::size_t over = 0;
  int worst = 0;
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int{img.at(ax + i, y + j)[c]} - int{img.at(bx + i, y + j)[c]}));
      worst = std::max(worst, d);
      over += d > threshold;
    }
  return {over, worst};
}

TEST(CliRender, figure_one_at_8_12_16_bits_is_written_wide_with_its_bounds) {
  const fs::path out = scratch() / "fig1.png";
  RUN_RENDER(r, q(kBunny) + " --bits 8,12,16 -o " + q(out) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto img = normpack::render::decode_png(bytes_of(out));
  EXPECT_GE(img.width, 800);
  EXPECT_EQ(img.width, j["width"].get<int>());
  EXPECT_EQ(img.height, j["height"].get<int>());
  ASSERT_EQ(j["panels"].size(), 3u);
  double previous = 1e9;
  for (const auto& p : j["panels"]) {
    EXPECT_GT(p["pixels"].get<std::size_t>(), 10000u) << "the mesh covers too little of its panel";
    const double bound = p["bound_deg"].get<double>(), allowance = p["gpu_allowance_deg"].get<double>();
    // The vertices' normals are within the bound (the float decode's
    // allowance aside); pixels interpolate them and renormalise, which can
    // enlarge an error where they nearly cancel, but 99% stay within it.
    EXPECT_LE(p["max_vertex_angle_deg"].get<double>(), bound + 1e-5) << p.dump();
    EXPECT_LE(p["p99_pixel_angle_deg"].get<double>(), bound + allowance) << p.dump();
    EXPECT_GT(p["p99_pixel_angle_deg"].get<double>(), 0) << p.dump();
    EXPECT_LT(p["p99_pixel_angle_deg"].get<double>(), previous) << "more bits, smaller error";
    previous = p["p99_pixel_angle_deg"].get<double>();
  }
}

TEST(CliRender, columns_differ_where_the_codec_errs_and_24_bits_match_the_original) {
  const fs::path out = scratch() / "fig-8-24.png";
  RUN_RENDER(r, q(kBunny) + " --codec dense-barycentric:covering-34:8,dense-barycentric:covering-34:24 --width 900 -o " +
                    q(out) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto img = normpack::render::decode_png(bytes_of(out));
  const int size = j["panel_size"], y = j["shaded_y"], x0 = j["original_x"];
  const int x8 = j["panels"][0]["x"], x24 = j["panels"][1]["x"];
  const auto [over8, worst8] = compare_panels(img, x0, x8, y, size, 8);
  const auto [over24, worst24] = compare_panels(img, x0, x24, y, size, 8);
  const double mesh_pixels = j["panels"][0]["pixels"].get<double>();
  // 8 bits moves highlights and reflections visibly (more than 8 of 255)
  // over much of the mesh; 24 bits only at a few pixels on the sharp edges
  // of the reflection, where interpolation enlarges its tiny error.
  EXPECT_GT(over8 / mesh_pixels, 0.10) << "8 bits: worst " << worst8;
  EXPECT_LT(over24 / mesh_pixels, 0.01) << "24 bits: worst " << worst24;
  std::printf("pixels of the mesh off by more than 8 of 255: 8 bits %.2f%%, 24 bits %.3f%%\n",
              100 * over8 / mesh_pixels, 100 * over24 / mesh_pixels);
  EXPECT_GT(j["panels"][0]["p99_pixel_angle_deg"].get<double>(),
            100 * j["panels"][1]["p99_pixel_angle_deg"].get<double>());
}

TEST(CliRender, one_panel_alone) {
  const fs::path out = scratch() / "panel.png";
  RUN_RENDER(r, q(kBunny) + " --bits 12 --panel decoded --size 200 -o " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto img = normpack::render::decode_png(bytes_of(out));
  EXPECT_EQ(img.width, 200);
  EXPECT_EQ(img.height, 200);
}

TEST(CliRender, bad_input_is_refused_by_name_with_the_tools_exit_codes) {
  const fs::path out = scratch() / "never.png";
  const CliRun missing = run("render " + q(scratch() / "no-such-mesh.ply") + " -o " + q(out));
  EXPECT_EQ(missing.code, 2) << missing.err;
  EXPECT_NE(missing.err.find("no-such-mesh.ply"), std::string::npos) << missing.err;
  for (const char* bits : {"0", "33", "8,x", "abc"}) {
    const CliRun bad = run("render " + q(kBunny) + " --bits " + bits + " -o " + q(out));
    EXPECT_EQ(bad.code, 1) << bits << ": " << bad.err;
    EXPECT_NE(bad.err.find("--bits"), std::string::npos) << bits << ": " << bad.err;
  }
  const CliRun healpix = run("render " + q(kBunny) + " --codec healpix:16 -o " + q(out));
  EXPECT_EQ(healpix.code, 1) << healpix.err;
  EXPECT_NE(healpix.err.find("no shader decoder"), std::string::npos) << healpix.err;
  const CliRun two = run("render " + q(kBunny) + " --bits 8,12 --panel decoded -o " + q(out));
  EXPECT_EQ(two.code, 1) << two.err;
  const fs::path raw = scratch() / "normals.f32";
  spit(raw, std::string(12, '\0'));
  const CliRun f32 = run("render " + q(raw) + " --bits 8 -o " + q(out));
  EXPECT_EQ(f32.code, 2) << f32.err;
  EXPECT_NE(f32.err.find("normals.f32"), std::string::npos) << f32.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliView, the_page_is_self_contained_and_decodes_in_its_vertex_shader) {
  const fs::path out = scratch() / "view.html";
  const CliRun r = run("view " + q(kBunny) + " --bits 12 -o " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = slurp(out);
  EXPECT_NE(html.find("#version 300 es"), std::string::npos);
  EXPECT_NE(html.find("normpack_decode(scene_code)"), std::string::npos);
  EXPECT_NE(html.find("webgl2"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find(" src="), std::string::npos);
}

TEST(CliView, an_npk_with_its_mesh_is_drawn_with_its_own_codec) {
  const fs::path npk = scratch() / "bunny-view.npk", out = scratch() / "view-npk.html";
  ASSERT_EQ(run("encode " + q(kBunny) + " -o " + q(npk) + " --codec dense-barycentric:covering-34:14").code, 0);
  const CliRun r = run("view " + q(npk) + " -o " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(out).find("dense-barycentric:covering-34:14"), std::string::npos);
  const CliRun with_codec = run("view " + q(npk) + " --bits 8 -o " + q(out));
  EXPECT_EQ(with_codec.code, 1) << with_codec.err;
  const fs::path bare = scratch() / "bunny-normals-only.npk";
  ASSERT_EQ(run("encode " + q(kBunny) + " -o " + q(bare) + " --bits 12 --normals-only").code, 0);
  const CliRun no_mesh = run("view " + q(bare) + " -o " + q(out));
  EXPECT_EQ(no_mesh.code, 2) << no_mesh.err;
  EXPECT_NE(no_mesh.err.find("no MESH section"), std::string::npos) << no_mesh.err;
}

}  // namespace
