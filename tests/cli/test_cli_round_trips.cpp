// The command-line tool on files that come back: every mesh of
// ../shared/data/meshes round-trips through `normpack encode` and `normpack
// decode` with positions and faces bit-identical and normals within the
// certified bound, and `verify --json` says so (the acceptance); raw normals
// and raw codes; the codec --max-error picks; what info, verify, bench and
// table2 report. Exit codes and error messages: test_cli_errors.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "mesh_test_util.hpp"
#include "normpack/frontier.hpp"
#include "normpack/research/frontier.hpp"
#include "normpack/mesh.hpp"
#include "test_support.hpp"

using namespace normpack;
using namespace cli_test;
namespace fs = std::filesystem;

namespace {

bool frontier_ready() { return best_codec(16, false).has_value(); }

// The shared meshes below or from `kLargeMesh` bytes on: the small ones are
// the quick check, the large ones a test of their own (still run).
constexpr std::uintmax_t kLargeMesh = 1 << 20;
std::vector<fs::path> shared_meshes(bool large) {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(normpack_test::shared_data() + "/meshes")) {
    const std::string ext = e.path().extension().string();
    if (ext != ".ply" && ext != ".off" && ext != ".obj") continue;
    if ((fs::file_size(e.path()) >= kLargeMesh) == large) v.push_back(e.path());
  }
  std::sort(v.begin(), v.end());
  return v;
}

// Positions and faces as bytes, exactly.
void expect_same_geometry(const Mesh& a, const Mesh& b, const std::string& what) {
  ASSERT_EQ(a.vertex_count(), b.vertex_count()) << what;
  const auto pa = a.positions(), pb = b.positions();
  ASSERT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Vec3)), 0) << what;
  const auto ta = a.triangles(), tb = b.triangles();
  EXPECT_EQ(ta.vertices, tb.vertices) << what;
  for (const MeshElement& e : a.elements) {
    const MeshElement* f = b.find(e.name);
    ASSERT_TRUE(f) << what << " element " << e.name;
    for (const MeshProperty& p : e.properties) {
      const MeshProperty* g = f->find(p.name);
      ASSERT_TRUE(g) << what << " " << e.name << "." << p.name;
      EXPECT_EQ(p.data, g->data) << what << " " << e.name << "." << p.name;
      EXPECT_EQ(p.offsets, g->offsets) << what << " " << e.name << "." << p.name;
    }
  }
}

// The acceptance check on `meshes`: encode, decode, compare; then verify --json.
void expect_meshes_round_trip(const std::vector<fs::path>& meshes) {
  ASSERT_FALSE(meshes.empty());
  for (const fs::path& m : meshes) {
    SCOPED_TRACE(m.filename().string());
    const fs::path npk = scratch() / (m.stem().string() + ".npk"), ply = scratch() / (m.stem().string() + ".ply");
    const CliRun e = run("encode " + q(m) + " -o " + q(npk) + " " + kMeshCodec + " --zstd --zstd-level 3 --json");
    ASSERT_EQ(e.code, 0) << e.err;
    const auto ej = nlohmann::json::parse(e.out);
    EXPECT_TRUE(ej["input"]["normals_computed"].get<bool>());
    EXPECT_LT(ej["sizes"]["file_bytes"].get<double>(), ej["input"]["bytes"].get<double>());
    const CliRun d = run("decode " + q(npk) + " -o " + q(ply) + " -q");
    ASSERT_EQ(d.code, 0) << d.err;
    const Mesh original = read_mesh(m), decoded = read_mesh(ply);
    expect_same_geometry(original, decoded, m.string());
    // Normals within the bound of the normals encode computed.
    const VertexNormals vn = compute_vertex_normals(original);
    const auto got = decoded.normals();
    ASSERT_EQ(got.size(), vn.normals.size());
    const double bound = ej["codec"]["eps_max_rad"].get<double>() + ej["codec"]["float_allowance_rad"].get<double>();
    for (std::size_t i = 0; i < got.size(); ++i) {
      if (!unit_direction(to_vec3(vn.normals[i]))) {
        EXPECT_EQ(got[i], vn.normals[i]);
        continue;
      }
      ASSERT_LE(angle_between(to_vec3(vn.normals[i]), to_vec3(got[i])), bound) << "vertex " << i;
    }
  }
  // verify --json over all of them at once.
  std::string args = "verify --json -q ";
  for (const fs::path& m : meshes) args += q(m) + " ";
  const CliRun v = run(args + "--method barycentric --base covering-34 --bits 24");
  ASSERT_EQ(v.code, 0) << v.err << v.out;
  const auto vj = nlohmann::json::parse(v.out);
  ASSERT_EQ(vj.size(), meshes.size());
  for (const auto& r : vj) {
    EXPECT_TRUE(r["ok"].get<bool>()) << r.dump();
    EXPECT_TRUE(r["mesh_identical"].get<bool>());
    EXPECT_LE(r["measured_max_error_deg"].get<double>(), r["eps_max_deg"].get<double>() + 1e-5);
    EXPECT_GT(r["measured_mean_error_deg"].get<double>(), 0.0);
    EXPECT_LT(r["bytes_after"].get<double>(), r["bytes_before"].get<double>());
  }
}

}  // namespace

TEST(CliTool, EverySmallSharedMeshRoundTripsThroughEncodeAndDecode) {
  NORMPACK_SKIP_WITHOUT_SHARED_MESHES();
  expect_meshes_round_trip(shared_meshes(false));
}

TEST(CliTool, EveryLargeSharedMeshRoundTripsThroughEncodeAndDecode) {
  NORMPACK_SKIP_WITHOUT_SHARED_MESHES();
  expect_meshes_round_trip(shared_meshes(true));
}

TEST(CliTool, MaxErrorPicksFewBits) {
  if (!frontier_ready()) GTEST_SKIP() << "the frontier table (src/codecs/frontier_table.inc) is empty in this build";
  const fs::path mesh = normpack_test::source_dir() + "/examples/bun_zipper_res4.ply";
  for (auto [deg, most] : {std::pair{0.6, 16u}, std::pair{0.05, 24u}}) {
    const fs::path out = scratch() / "pick.npk";
    const CliRun r = run("encode " + q(mesh) + " -o " + q(out) + " --max-error " + std::to_string(deg) + " --json --force");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_LE(j["codec"]["bits"].get<unsigned>(), most) << deg;
    EXPECT_LE(j["codec"]["eps_max_deg"].get<double>(), deg);
    const CliRun v = run("verify " + q(mesh) + " --max-error " + std::to_string(deg) + " --json");
    ASSERT_EQ(v.code, 0) << v.err;
    EXPECT_LE(nlohmann::json::parse(v.out)[0]["measured_max_error_deg"].get<double>(), deg);
  }
  // Out of reach: exit 3.
  const CliRun r = run("encode " + q(mesh) + " -o " + q(scratch() / "x.npk") + " --max-error 1e-9");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("Error: no codec"), std::string::npos) << r.err;
  // Default: the best codec at 16 bits.
  const CliRun d = run("encode " + q(mesh) + " -o " + q(scratch() / "d.npk") + " --json --force");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(nlohmann::json::parse(d.out)["codec"]["bits"].get<unsigned>(), 16u);
}

TEST(CliTool, NanNormalsInAFileComeBackAsTheyWere) {
  const fs::path ply = scratch() / "nan.ply";
  spit(ply,
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "property float nx\nproperty float ny\nproperty float nz\nelement face 1\nproperty list uchar int "
       "vertex_indices\nend_header\n0 0 0 0 0 1\n1 0 0 nan 0 0\n0 1 0 0 0 0\n3 0 1 2\n");
  const fs::path npk = scratch() / "nan.npk", back = scratch() / "nan-back.ply";
  CliRun r = run("encode " + q(ply) + " -o " + q(npk) + " " + kCodec);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("2 normal(s) without a direction"), std::string::npos) << r.err;
  r = run("info --json " + q(npk));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)[0]["invalid_normals"].get<int>(), 2);
  ASSERT_EQ(run("decode -q " + q(npk) + " -o " + q(back)).code, 0);
  const Mesh m = read_mesh(back);
  const auto n = m.normals();
  EXPECT_TRUE(std::isnan(n[1].x));
  EXPECT_EQ(n[2], (Float3{0, 0, 0}));
  EXPECT_NEAR(n[0].z, 1.0f, 1e-3);
}

TEST(CliTool, RawModeKeepsWorkingAndMatchesTheLibrary) {
  std::vector<Float3> normals{{0, 0, 1}, {0.6f, 0, 0.8f}, {0, -1, 0}};
  const fs::path f32 = scratch() / "raw.f32", u32 = scratch() / "raw.u32", back = scratch() / "raw-back.f32";
  spit(f32, std::string(reinterpret_cast<const char*>(normals.data()), normals.size() * 12));
  ASSERT_EQ(run("encode " + q(f32) + " -o " + q(u32)).code, 0);
  // Without codec flags, raw mode takes the frontier's 16-bit codec, as .npk output does.
  const auto codec = make_codec(best_codec(16, false)->spec);
  std::vector<std::uint32_t> codes(3);
  codec->encode(normals, codes);
  EXPECT_EQ(slurp(u32), std::string(reinterpret_cast<const char*>(codes.data()), 12));
  ASSERT_EQ(run("decode " + q(u32) + " -o " + q(back)).code, 0);
  std::vector<Float3> dec(3);
  codec->decode(codes, dec);
  EXPECT_EQ(slurp(back), std::string(reinterpret_cast<const char*>(dec.data()), 36));
  // .f32 to .npk and back to .f32.
  const fs::path npk = scratch() / "raw.npk", back2 = scratch() / "raw-back2.f32";
  ASSERT_EQ(run("encode -q " + q(f32) + " -o " + q(npk)).code, 0);
  ASSERT_EQ(run("decode -q " + q(npk) + " -o " + q(back2)).code, 0);
  EXPECT_EQ(slurp(back2), slurp(back));
  // A normals-only file cannot become a mesh.
  EXPECT_EQ(run("decode -q " + q(npk) + " -o " + q(scratch() / "raw.ply")).code, 1);
}

TEST(CliTool, InfoAndVerifyReportTheCodecAndSizes) {
  const fs::path mesh = normpack_test::source_dir() + "/examples/bun_zipper_res4.ply";
  const fs::path npk = scratch() / "info.npk";
  ASSERT_EQ(run("encode -q " + q(mesh) + " -o " + q(npk) + " " + kCodec + " --zstd --force").code, 0);
  CliRun r = run("info --json " + q(npk));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out)[0];
  EXPECT_EQ(j["codec"], "subdivision:covering-17:16");
  EXPECT_EQ(j["normals"].get<int>(), 453);
  EXPECT_TRUE(j["mesh_section"].get<bool>());
  EXPECT_NEAR(j["eps_max_deg"].get<double>(), degrees(make_codec({"subdivision", "covering-17", 16})->error_bound()),
              1e-12);
  r = run("info " + q(npk));
  EXPECT_NE(r.out.find("certified bound"), std::string::npos);
  r = run("verify " + q(npk));
  EXPECT_EQ(r.code, 0) << r.err;
  r = run("verify " + q(mesh) + " --angle-weighted --normals-only " + kCodec);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("OK"), std::string::npos) << r.out;
}

// `normpack bench --json`: one object per codec with the keys the issue
// names, positive speeds, the SIMD target that ran, meshoptimizer's and
// Draco's rows beside normpack's, and every normpack codec's measured error
// within its certified bound (plus the float round trip's allowance).
TEST(CliTool, BenchJsonHasEveryKeyAndErrorsWithinTheBounds) {
  const CliRun r = run("bench --bits 12 --count 20000 --reps 1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rows = nlohmann::json::parse(r.out);
  ASSERT_TRUE(rows.is_array());
  bool meshopt = false, draco = false, normpack_rows = false;
  for (const nlohmann::json& row : rows) {
    for (const char* key : {"codec", "bits", "threads", "encode_mps", "decode_mps", "max_error_deg", "simd_target"})
      ASSERT_TRUE(row.contains(key)) << key << " in " << row.dump();
    const std::string name = row["codec"];
    EXPECT_EQ(row["bits"].get<unsigned>(), 12u) << name;
    EXPECT_GE(row["threads"].get<unsigned>(), 1u) << name;
    EXPECT_GT(row["encode_mps"].get<double>(), 0) << name;
    EXPECT_GT(row["decode_mps"].get<double>(), 0) << name;
    EXPECT_FALSE(row["simd_target"].get<std::string>().empty()) << name;
    meshopt = meshopt || name.rfind("meshoptimizer", 0) == 0;
    draco = draco || name.rfind("draco", 0) == 0;
    const auto colon = name.find(':'), last = name.rfind(':');
    if (colon == std::string::npos || colon == last) continue;  // the comparison coders: method:bits
    normpack_rows = true;
    const auto codec = make_codec({name.substr(0, colon), name.substr(colon + 1, last - colon - 1),
                                   static_cast<unsigned>(std::stoul(name.substr(last + 1)))});
    EXPECT_LE(row["max_error_deg"].get<double>(), degrees(codec->error_bound() + codec->float_allowance()) + 1e-9)
        << name;
  }
  EXPECT_TRUE(meshopt);
  EXPECT_TRUE(draco);
  EXPECT_TRUE(normpack_rows);
}

// `normpack table2`: the paper's timings are one core's, so the command
// times one thread unless told otherwise, and says how many it used (it
// once printed "One core" while its batches ran on every core).
TEST(CliTool, Table2TimesOneThreadUnlessToldAndSaysSo) {
  const CliRun text = run("table2 --synthetic 5000");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("One thread;"), std::string::npos) << text.out;
  for (const unsigned threads : {1u, 2u}) {
    const CliRun r = run("table2 --synthetic 5000 --json" + std::string(threads == 1 ? "" : " --threads 2"));
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json rows = nlohmann::json::parse(r.out);
    ASSERT_EQ(rows.size(), 1u) << r.out;  // the synthetic row alone
    EXPECT_EQ(rows[0]["threads"].get<unsigned>(), threads);
    EXPECT_EQ(rows[0]["normals"].get<std::size_t>(), 5000u);
    for (const auto& [method, spec] : {std::pair{"subdivision", CodecSpec{"subdivision", "covering-17", 16}},
                                       std::pair{"barycentric", CodecSpec{"barycentric", "covering-34", 24}}}) {
      const auto codec = make_codec(spec);
      EXPECT_NEAR(rows[0][method]["eps_max_deg"].get<double>(), degrees(codec->error_bound()), 1e-12) << method;
      EXPECT_LE(rows[0][method]["max_error_deg"].get<double>(),
                degrees(codec->error_bound() + codec->float_allowance()) + 1e-9)
          << method;
    }
  }
}
