// encode --vectors, decode, info --json and verify --vectors: the spellings
// outside scripts rely on, each mode's bounds on what comes back, and the
// errors (a magnitude outside a declared range, a missing property).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "normpack/vec3.hpp"

namespace {

using namespace cli_test;
using normpack::Float3;

std::vector<Float3> field(std::size_t n) {
  std::mt19937_64 rng(9);
  std::normal_distribution<float> g;
  std::vector<Float3> v(n);
  for (auto& x : v) x = {3 * g(rng), 3 * g(rng), 3 * g(rng)};
  v[1] = {0, 0, 0};
  return v;
}

fs::path write_field(const std::string& name, const std::vector<Float3>& v) {
  const fs::path p = scratch() / name;
  spit(p, std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(Float3)));
  return p;
}

std::vector<Float3> read_field(const fs::path& p) {
  const std::string s = slurp(p);
  std::vector<Float3> v(s.size() / sizeof(Float3));
  std::memcpy(v.data(), s.data(), v.size() * sizeof(Float3));
  return v;
}

struct Errors {
  double angle = 0, abs_error = 0, rel_magnitude = 0, rel_error = 0;
};

Errors errors(const std::vector<Float3>& a, const std::vector<Float3>& b) {
  Errors e;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const normpack::Vec3 x = normpack::to_vec3(a[i]), y = normpack::to_vec3(b[i]);
    const double m = normpack::norm(x);
    if (m == 0) {
      EXPECT_EQ(b[i], (Float3{0, 0, 0})) << i;
      continue;
    }
    e.angle = std::max(e.angle, normpack::degrees(normpack::angle_between(x, y)));
    e.abs_error = std::max(e.abs_error, normpack::norm(x - y));
    e.rel_error = std::max(e.rel_error, normpack::norm(x - y) / m);
    e.rel_magnitude = std::max(e.rel_magnitude, std::abs(normpack::norm(y) - m) / m);
  }
  return e;
}

TEST(CliVectors, EachModeEncodesDecodesAndReportsItsBoundsUnderTheFixedKeys) {
  const std::vector<Float3> v = field(20000);
  const fs::path in = write_field("field.f32", v);
  const fs::path npk = scratch() / "f.npk", back = scratch() / "back.f32";
  const std::string modes[] = {"--max-angle 0.5 --max-rel-magnitude 1e-3", "--max-abs-error 1e-3",
                               "--max-rel-error 1e-3"};
  for (const std::string& m : modes) {
    CliRun r = run("encode " + q(in) + " --vectors " + m + " -o " + q(npk) + " --force -q");
    ASSERT_EQ(r.code, 0) << m << r.err;
    r = run("decode " + q(npk) + " -o " + q(back) + " --force -q");
    ASSERT_EQ(r.code, 0) << r.err;
    r = run("info " + q(npk) + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out).at(0);
    EXPECT_EQ(j.at("format_version"), 3);
    EXPECT_EQ(j.at("bound_checked"), true);
    const unsigned bits = j.at("bits");
    EXPECT_EQ(bits, j.at("direction_bits").get<unsigned>() + j.at("magnitude_bits").get<unsigned>());
    EXPECT_GE(std::filesystem::file_size(npk), v.size() * bits / 8);
    const Errors e = errors(v, read_field(back));
    EXPECT_LE(e.angle, j.at("max_angle_deg").get<double>()) << m;
    EXPECT_LE(e.abs_error, j.at("max_abs_error").get<double>()) << m;
    if (m.find("rel") != std::string::npos) {
      EXPECT_LE(e.rel_magnitude, j.at("max_rel_magnitude").get<double>()) << m;
      EXPECT_LE(e.rel_error, j.at("max_rel_error").get<double>()) << m;
    } else {
      EXPECT_FALSE(j.contains("max_rel_error")) << "a linear scale bounds no relative error";
    }
    if (m.find("--max-angle 0.5") != std::string::npos) {
      EXPECT_LE(j.at("max_angle_deg").get<double>(), 0.5);
      EXPECT_LE(j.at("max_rel_magnitude").get<double>(), 1e-3);
    }
    if (m == "--max-abs-error 1e-3") EXPECT_LE(j.at("max_abs_error").get<double>(), 1e-3);
    if (m == "--max-rel-error 1e-3") EXPECT_LE(j.at("max_rel_error").get<double>(), 1e-3);
    // verify of the file: decoded whole, its vector bounds reported.
    r = run("verify " + q(npk) + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json fj = nlohmann::json::parse(r.out).at(0);
    EXPECT_EQ(fj.at("max_angle_deg"), j.at("max_angle_deg"));
    EXPECT_EQ(fj.at("bits"), j.at("bits"));
    // verify measures the largest errors and prints them beside the bounds.
    r = run("verify " + q(in) + " --vectors " + m + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json vj = nlohmann::json::parse(r.out).at(0);
    EXPECT_EQ(vj.at("ok"), true);
    EXPECT_LE(vj.at("measured").at("max_angle_deg").get<double>(), vj.at("max_angle_deg").get<double>());
    EXPECT_NEAR(vj.at("measured").at("max_angle_deg").get<double>(), e.angle, 1e-9);
  }
}

// More than one chunk of raw vectors (2^20 a chunk): the range pass sees
// the smallest and largest magnitudes wherever they are, and every vector
// of the later chunk is coded.
TEST(CliVectors, RawVectorsStreamAcrossChunks) {
  if (normpack_test::scale() > 1) GTEST_SKIP() << "a million vectors through the instrumented tool: left to the plain build";
  std::vector<Float3> v = field((std::size_t{1} << 20) + 4321);
  v[(std::size_t{1} << 20) + 17] = {0, 0, 1e-3f};  // the smallest, in the second chunk
  v[(std::size_t{1} << 20) + 18] = {0, 90, 0};     // the largest
  const fs::path in = write_field("big.f32", v), npk = scratch() / "big.npk", back = scratch() / "big.back.f32";
  ASSERT_EQ(run("encode " + q(in) + " --vectors --max-rel-error 1e-2 -o " + q(npk) + " --force -q").code, 0);
  const CliRun r = run("info " + q(npk) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out).at(0);
  EXPECT_EQ(j.at("magnitude_range").at(0).get<double>(), 1e-3f);
  EXPECT_EQ(j.at("magnitude_range").at(1).get<double>(), 90.0);
  ASSERT_EQ(run("decode " + q(npk) + " -o " + q(back) + " --force -q").code, 0);
  const std::vector<Float3> got = read_field(back);
  ASSERT_EQ(got.size(), v.size());
  EXPECT_LE(errors(v, got).rel_error, j.at("max_rel_error").get<double>());
  fs::remove(in);
  fs::remove(back);
}

TEST(CliVectors, AMagnitudeOutsideTheDeclaredRangeIsAnErrorNamingTheVector) {
  std::vector<Float3> v = field(1000);
  v[700] = {100, 0, 0};
  const fs::path in = write_field("outside.f32", v);
  const CliRun r = run("encode " + q(in) + " --vectors --max-rel-error 1e-2 --magnitude-range 0.01,20 -o " +
                       q(scratch() / "o.npk"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("vector 700 (byte 8400) has magnitude 100"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(scratch() / "o.npk"));
}

TEST(CliVectors, UsageErrorsSayWhatIsMissing) {
  const fs::path in = write_field("u.f32", field(10));
  CliRun r = run("encode " + q(in) + " --max-rel-error 1e-2 -o " + q(scratch() / "u.npk"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("add --vectors"), std::string::npos) << r.err;
  r = run("encode " + q(in) + " --vectors --max-angle 1 -o " + q(scratch() / "u.npk"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("magnitude target"), std::string::npos) << r.err;
  r = run("encode " + q(in) + " --vectors --max-rel-error 1e-30 -o " + q(scratch() / "u.npk"));
  EXPECT_EQ(r.code, 3) << r.err;
  r = run("encode " + q(in) + " --vectors --max-abs-error 1e-2 --bits 16 -o " + q(scratch() / "u.npk"));
  EXPECT_EQ(r.code, 1);
}

// A per-vertex velocity of a PLY, named with --vector-property.
TEST(CliVectors, AMeshPropertyIsEncodedAndAMissingOneIsNamed) {
  std::string ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                    "property float vx\nproperty float vy\nproperty float vz\nend_header\n"
                    "0 0 0 1 2 3\n1 0 0 0 0 0\n0 1 0 -4 0.5 2\n0 0 1 0.25 0.25 -0.125\n";
  const fs::path in = scratch() / "vel.ply";
  spit(in, ply);
  const fs::path npk = scratch() / "vel.npk", back = scratch() / "vel.f32";
  CliRun r = run("encode " + q(in) + " --vectors --vector-property vx,vy,vz --max-rel-error 1e-3 -o " + q(npk) +
                 " --force -q");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(run("decode " + q(npk) + " -o " + q(back) + " --force -q").code, 0);
  const std::vector<Float3> want = {{1, 2, 3}, {0, 0, 0}, {-4, 0.5f, 2}, {0.25f, 0.25f, -0.125f}};
  const std::vector<Float3> got = read_field(back);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_LE(errors(want, got).rel_error, 1e-3);
  r = run("encode " + q(in) + " --vectors --vector-property vx,vy,speed --max-rel-error 1e-3 -o " + q(npk) +
          " --force");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no scalar property 'speed'"), std::string::npos) << r.err;
  r = run("encode " + q(in) + " --vectors --max-rel-error 1e-3 -o " + q(npk) + " --force");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--vector-property"), std::string::npos) << r.err;
}

}  // namespace
