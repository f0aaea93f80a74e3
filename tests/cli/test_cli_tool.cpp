// The command-line tool on files: encode / decode / info / verify, their
// exit codes and error messages, and the acceptance: every mesh of
// ../shared/data/meshes round-trips through `normpack encode` and `normpack
// decode` with positions and faces bit-identical and normals within the
// certified bound, and `verify --json` says so.
#include <gtest/gtest.h>

#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "normpack/container.hpp"
#include "normpack/frontier.hpp"
#include "mesh_test_util.hpp"
#include "normpack/mesh.hpp"
#include "test_support.hpp"

using namespace normpack;
namespace fs = std::filesystem;

namespace {

struct CliRun {
  int code = -1;
  std::string out, err;
};

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("normpack-cli-tool-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {(std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()};
}

void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

// Runs `normpack ARGS`, capturing stdout and stderr.
CliRun run(const std::string& args) {
  static int n = 0;
  const fs::path err = scratch() / ("stderr-" + std::to_string(n++));
  const std::string cmd = "'" + normpack_test::cli_path() + "' " + args + " 2>'" + err.string() + "'";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  std::size_t k;
  while ((k = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, k);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err);
  return r;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

const char* kCodec = "--method subdivision --base covering-17 --bits 16";
// Table-free, so that building it takes no time beside the meshes' own work.
const char* kMeshCodec = "--method dense-barycentric --base lattice-115 --bits 16";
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
  if (!frontier_ready()) GTEST_SKIP() << "the frontier table (src/frontier_table.inc) is empty in this build";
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

TEST(CliTool, UsageErrorsExitOneAndNeverClamp) {
  const fs::path mesh = normpack_test::source_dir() + "/examples/bun_zipper_res4.ply";
  const std::string out = q(scratch() / "u.npk");
  for (const std::string& bad :
       {std::string("--bits 0"), std::string("--bits 33"), std::string("--max-error 0"), std::string("--max-error -1"),
        std::string("--max-error 200"), std::string("--max-error nan"), std::string("--bits 16 --max-error 1"),
        std::string("--zstd --zstd-level 23"), std::string("--method nosuch --bits 16"),
        std::string("--method subdivision --base covering-17 --bits 3")}) {
    const CliRun r = run("encode " + q(mesh) + " -o " + out + " " + bad);
    EXPECT_EQ(r.code, 1) << bad << ": " << r.err;
  }
  EXPECT_EQ(run("encode").code, 1);
  EXPECT_EQ(run("encode " + q(mesh) + " -o " + q(scratch() / "u.txt") + " " + kCodec).code, 1);
}

TEST(CliTool, BadInputExitsTwoWithTheReason) {
  const fs::path bad_ply = scratch() / "bad.ply";
  spit(bad_ply, "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_heade\n");
  CliRun r = run("encode " + q(bad_ply) + " -o " + q(scratch() / "b.npk") + " " + kCodec);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("Error: "), std::string::npos);
  EXPECT_NE(r.err.find("bad.ply"), std::string::npos) << r.err;
  // A face index out of range.
  const fs::path bad_off = scratch() / "bad.off";
  spit(bad_off, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  r = run("encode " + q(bad_off) + " -o " + q(scratch() / "b.npk") + " " + kCodec);
  EXPECT_EQ(r.code, 2) << r.err;
  // A missing file.
  EXPECT_EQ(run("encode " + q(scratch() / "none.ply") + " -o " + q(scratch() / "b.npk") + " " + kCodec).code, 2);
  // Truncated and corrupted .npk files: decode, info and verify all say so.
  const fs::path mesh = normpack_test::source_dir() + "/examples/bun_zipper_res4.ply";
  const fs::path good = scratch() / "good.npk";
  ASSERT_EQ(run("encode " + q(mesh) + " -o " + q(good) + " " + kCodec + " -q --force").code, 0);
  const std::string bytes = slurp(good);
  spit(scratch() / "cut.npk", bytes.substr(0, bytes.size() / 2));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  spit(scratch() / "flip.npk", flipped);
  spit(scratch() / "magic.npk", "GIF89a" + bytes.substr(6));
  for (const char* f : {"cut.npk", "flip.npk", "magic.npk"}) {
    for (const std::string& cmd : {"decode " + q(scratch() / f) + " -o " + q(scratch() / "o.ply"),
                                   "info " + q(scratch() / f), "verify " + q(scratch() / f)}) {
      r = run(cmd);
      EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
      EXPECT_NE(r.err.find("byte "), std::string::npos) << r.err;
    }
  }
  EXPECT_FALSE(fs::exists(scratch() / "o.ply"));
}

TEST(CliTool, OutputFailuresExitFourAndInputIsNeverOverwritten) {
  // Standard output that cannot be written is a failed output too.
  if (fs::exists("/dev/full")) {
    const CliRun full = run("methods --json >/dev/full");
    EXPECT_EQ(full.code, 4) << full.err;
    EXPECT_NE(full.err.find("Error: writing to standard output failed"), std::string::npos) << full.err;
  }
  const fs::path mesh = normpack_test::source_dir() + "/examples/bun_zipper_res4.ply";
  CliRun r = run("encode " + q(mesh) + " -o " + q(scratch() / "no-such-dir" / "x.npk") + " " + kCodec);
  EXPECT_EQ(r.code, 4) << r.err;
  const fs::path npk = scratch() / "same.npk";
  ASSERT_EQ(run("encode " + q(mesh) + " -o " + q(npk) + " " + kCodec + " -q --force").code, 0);
  const std::string before = slurp(npk);
  r = run("decode " + q(npk) + " -o " + q(npk));
  EXPECT_EQ(r.code, 1) << r.err;  // .npk is no decode output
  EXPECT_EQ(slurp(npk), before);
  // The input itself as the output, under another name (a hard link):
  // refused without --force, and the input is untouched.
  const fs::path copy = scratch() / "copy.ply", link = scratch() / "copy-link.npk";
  fs::copy_file(mesh, copy, fs::copy_options::overwrite_existing);
  fs::remove(link);
  fs::create_hard_link(copy, link);
  r = run("encode " + q(copy) + " -o " + q(link) + " " + kCodec);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("is the input file; refusing to overwrite it (pass --force to allow)"), std::string::npos)
      << r.err;
  EXPECT_EQ(slurp(copy), slurp(mesh));
  r = run("encode " + q(copy) + " -o " + q(link) + " " + kCodec + " -q --force");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(link).substr(1, 3), "NPK");
  // A failed run leaves an existing output as it was.
  const fs::path old = scratch() / "old.ply";
  spit(old, "old contents");
  spit(scratch() / "half.npk", before.substr(0, before.size() / 2));
  r = run("decode " + q(scratch() / "half.npk") + " -o " + q(old));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(slurp(old), "old contents");
  // No temporary files left beside the outputs.
  for (const auto& e : fs::directory_iterator(scratch()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

namespace {

struct TtyRun {
  int code = -1;
  std::string tty;  // what the terminal received (stdout and stderr)
  double seconds = 0;
};

// Runs `normpack ARGS` with stdout and stderr on a pseudo-terminal.
TtyRun run_on_tty(const std::vector<std::string>& args) {
  std::vector<std::string> a{normpack_test::cli_path()};
  a.insert(a.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  TtyRun r;
  const auto start = std::chrono::steady_clock::now();
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  if (pid < 0) return r;
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  char buf[4096];
  for (;;) {
    const ssize_t k = read(master, buf, sizeof buf);
    if (k > 0) {
      r.tty.append(buf, static_cast<std::size_t>(k));
    } else if (k < 0 && errno == EINTR) {
      continue;
    } else {
      break;  // EIO: the child closed the terminal
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  close(master);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace

TEST(CliTool, ProgressBarOnATerminalOnlyAndNotWithQuiet) {
  // Enough normals that encoding them (with zstd) takes over a second on a
  // typical machine; where it took less, no bar is due and none is asked for.
  constexpr std::size_t kCount = 1500000;
  std::vector<Float3> normals(kCount);
  for (std::size_t i = 0; i < kCount; ++i) {
    const double z = 2.0 * (static_cast<double>(i) + 0.5) / kCount - 1, t = 2.399963 * static_cast<double>(i);
    const double r = std::sqrt(1 - z * z);
    normals[i] = {static_cast<float>(r * std::cos(t)), static_cast<float>(r * std::sin(t)), static_cast<float>(z)};
  }
  const fs::path f32 = scratch() / "progress.f32", npk = scratch() / "progress.npk";
  spit(f32, std::string(reinterpret_cast<const char*>(normals.data()), normals.size() * sizeof(Float3)));
  const std::vector<std::string> job{"encode", f32.string(), "-o", npk.string(), "--method", "dense-barycentric",
                                     "--base", "lattice-115", "--bits", "16", "--zstd", "--force"};
  const std::string kBarEnd = "\033[K";  // each bar line ends by clearing the rest of the line

  const TtyRun shown = run_on_tty(job);
  ASSERT_EQ(shown.code, 0) << shown.tty;
  if (shown.seconds > 1.5) {
    // A stage's line ("encoding [###   ] 40%", "writing ... ..."), then cleared.
    const std::size_t bar = shown.tty.find("\r");
    ASSERT_NE(bar, std::string::npos) << shown.tty;
    EXPECT_NE(shown.tty.find(kBarEnd, bar), std::string::npos) << shown.tty;
    EXPECT_NE(shown.tty.find("\r" + kBarEnd + f32.string() + ": 1500000 raw normals"), std::string::npos)
        << "the bar is cleared before the summary: " << shown.tty;
  }
  std::vector<std::string> quiet = job;
  quiet.push_back("-q");
  const TtyRun q = run_on_tty(quiet);
  ASSERT_EQ(q.code, 0) << q.tty;
  EXPECT_EQ(q.tty, "") << "took " << q.seconds << " s";
  // stderr not a terminal: the messages, no bar.
  std::string cmd = "encode";
  for (std::size_t i = 1; i < job.size(); ++i) cmd += " '" + job[i] + "'";
  const auto start = std::chrono::steady_clock::now();
  const CliRun piped = run(cmd);
  ASSERT_EQ(piped.code, 0) << piped.err;
  EXPECT_EQ(piped.err.find(kBarEnd), std::string::npos)
      << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s: " << piped.err;
  EXPECT_NE(piped.err.find("1500000 raw normals"), std::string::npos) << piped.err;
  fs::remove(f32);
}

TEST(CliTool, DecodingToObjWhatObjCannotHoldExitsTwo) {
  // PLY may declare x as a list; an OBJ vertex is one point.
  const fs::path ply = scratch() / "listx.ply", npk = scratch() / "listx.npk", obj = scratch() / "listx.obj";
  spit(ply,
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty list uchar float x\nproperty float y\nproperty float z\n"
       "property float nx\nproperty float ny\nproperty float nz\nend_header\n1 0 0 0 0 0 1\n2 1 5 0 0 0 0 1\n"
       "0 1 0 0 1 0\n");
  CliRun r = run("encode -q " + q(ply) + " -o " + q(npk) + " " + kMeshCodec);
  ASSERT_EQ(r.code, 0) << r.err;
  fs::remove(obj);
  r = run("decode " + q(npk) + " -o " + q(obj));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("as OBJ: vertex property 'x' is a list, not a number"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(obj));
  // As PLY it comes back whole.
  r = run("decode -q " + q(npk) + " -o " + q(scratch() / "listx-back.ply"));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_mesh(scratch() / "listx-back.ply").find("vertex")->find("x")->offsets,
            (std::vector<std::uint64_t>{0, 1, 3, 3}));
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

// What a review found encoding files that would not decode, or reading
// files as what they are not: each is refused, naming the file.
TEST(CliTool, RefusesWhatItCouldNotGiveBack) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string rows = "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n";
  const std::string faces = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  // Normals of an integer type, and normals missing a component.
  const fs::path uchar_ply = scratch() / "uchar-normals.ply", partial = scratch() / "partial-normals.ply";
  spit(uchar_ply, head + "property uchar nx\nproperty uchar ny\nproperty uchar nz\n" + faces + rows + "3 0 1 2\n");
  spit(partial, head + "property float nx\nproperty float ny\n" + faces +
                    "0 0 0 0 0\n1 0 0 0 0\n0 1 0 0 0\n3 0 1 2\n");
  for (const fs::path& in : {uchar_ply, partial}) {
    const CliRun r = run("encode " + q(in) + " -o " + q(scratch() / "refused.npk") + " " + kCodec);
    EXPECT_EQ(r.code, 2) << in << ": " << r.err;
    EXPECT_NE(r.err.find(in.string() + ": vertex normals must be scalar nx, ny and nz"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(scratch() / "refused.npk"));
  // Raw codes come from raw normals and decode to raw normals only.
  const fs::path mesh = scratch() / "mesh-as-raw.ply";
  spit(mesh, head + "property float nx\nproperty float ny\nproperty float nz\n" + faces + rows + "3 0 1 2\n");
  EXPECT_EQ(run("encode -q " + q(mesh) + " -o " + q(scratch() / "mesh.u32")).code, 1);
  const fs::path f32 = scratch() / "one.f32", u32 = scratch() / "one.u32";
  const Float3 up{0, 0, 1};
  spit(f32, std::string(reinterpret_cast<const char*>(&up), 12));
  ASSERT_EQ(run("encode -q " + q(f32) + " -o " + q(u32)).code, 0);
  EXPECT_EQ(run("decode -q " + q(u32) + " -o " + q(scratch() / "codes.ply")).code, 1);
  const fs::path bytes = scratch() / "zeros.bin";
  spit(bytes, std::string(16, '\0'));
  const CliRun not_codes = run("decode -q " + q(bytes) + " -o " + q(scratch() / "zeros.f32"));
  EXPECT_EQ(not_codes.code, 2);
  EXPECT_NE(not_codes.err.find("not an .npk file"), std::string::npos) << not_codes.err;
  // A mesh given to info is named as one, with what to run instead.
  const CliRun info_mesh = run("info " + q(mesh));
  EXPECT_EQ(info_mesh.code, 2);
  EXPECT_NE(info_mesh.err.find("wrong magic"), std::string::npos) << info_mesh.err;
  EXPECT_NE(info_mesh.err.find("`normpack encode` makes an .npk of it"), std::string::npos) << info_mesh.err;
  EXPECT_EQ(run("info " + q(scratch() / "zeros.bin")).err.find("normpack encode"), std::string::npos);
  // A directory is not a file to decode or inspect.
  for (const char* cmd : {"decode ", "info "}) {
    const CliRun r = run(std::string(cmd) + q(scratch()) + (cmd[0] == 'd' ? " -o " + q(scratch() / "d.f32") : ""));
    EXPECT_EQ(r.code, 2) << cmd << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << cmd << r.err;
  }
  // Decoding to OBJ says what OBJ has no place for.
  const fs::path alpha = scratch() / "alpha.ply", alpha_npk = scratch() / "alpha.npk";
  spit(alpha, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
              "property uchar alpha\n" + faces + "0 0 0 7\n1 0 0 7\n0 1 0 7\n3 0 1 2\n");
  ASSERT_EQ(run("encode -q " + q(alpha) + " -o " + q(alpha_npk) + " " + kCodec).code, 0);
  const CliRun to_obj = run("decode " + q(alpha_npk) + " -o " + q(scratch() / "alpha.obj"));
  EXPECT_EQ(to_obj.code, 0);
  EXPECT_NE(to_obj.err.find("has no place in OBJ for vertex.alpha"), std::string::npos) << to_obj.err;
  EXPECT_EQ(run("decode " + q(alpha_npk) + " -o " + q(scratch() / "alpha-back.ply")).err.find("no place"),
            std::string::npos);
  // A base for a method that takes none is a usage error, not dropped.
  const CliRun baseless = run("encode -q " + q(mesh) + " -o " + q(scratch() / "oct.npk") +
                              " --method octahedron --base covering-17");
  EXPECT_EQ(baseless.code, 1);
  EXPECT_NE(baseless.err.find("takes no base polyhedron"), std::string::npos) << baseless.err;
  EXPECT_EQ(run("encode -q " + q(mesh) + " -o " + q(scratch() / "oct.npk") + " --method octahedron").code, 0);
  // Thread counts past what TBB takes are a usage error, not a crash.
  EXPECT_EQ(run("bench --count 1000 --reps 1 --threads 100000").code, 1);
}

// What the OBJ reader reads past is said at encode and verify, and listed
// in the JSON; --zstd-level asks for zstd, it is not ignored without --zstd.
TEST(CliTool, SaysWhatTheInputLostAndTakesZstdLevelAsZstd) {
  const fs::path obj = scratch() / "grouped.obj", npk = scratch() / "grouped.npk";
  spit(obj, "g side\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nusemtl red\nf 1//1 2//1 3//1\ng other\n");
  const CliRun e = run("encode " + q(obj) + " -o " + q(npk) + " " + kCodec + " --force");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.err.find("warning: " + obj.string() + ": read past, not kept in the output: 'g' lines (2 lines, the "
                       "first on line 1); 'usemtl' lines (1 line, the first on line 6)"),
            std::string::npos)
      << e.err;
  const CliRun quiet = run("encode -q " + q(obj) + " -o " + q(npk) + " " + kCodec + " --force");
  EXPECT_TRUE(quiet.err.empty()) << quiet.err;
  const CliRun v = run("verify " + q(obj) + " " + kCodec);
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.out.find("  not kept: 'usemtl' lines (1 line, the first on line 6)"), std::string::npos) << v.out;
  const CliRun j = run("encode --json " + q(obj) + " -o " + q(npk) + " " + kCodec + " --force");
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_EQ(nlohmann::json::parse(j.out)["input"]["not_kept"].size(), 2u);
  // A PLY loses nothing: the list is there, and empty. (Faces enough for
  // zstd to shrink them.)
  const fs::path ply = scratch() / "plain.ply";
  std::string faces;
  for (int f = 0; f < 200; ++f) faces += "3 0 1 2\n";
  spit(ply, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 200\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n" + faces);
  const CliRun p = run("encode --json " + q(ply) + " -o " + q(npk) + " " + kCodec + " --force");
  ASSERT_EQ(p.code, 0) << p.err;
  const auto pj = nlohmann::json::parse(p.out);
  EXPECT_TRUE(pj["input"]["not_kept"].empty());
  const auto zstd_sections = [&](const std::string& flags) {
    const CliRun r = run("encode --json " + q(ply) + " -o " + q(npk) + " " + kCodec + " --force " + flags);
    EXPECT_EQ(r.code, 0) << r.err;
    int n = 0;
    const auto sizes = nlohmann::json::parse(r.out)["sizes"];
    for (const auto& sec : sizes["sections"]) n += sec["zstd"].get<bool>();
    return n;
  };
  EXPECT_EQ(zstd_sections(""), 0);
  EXPECT_GT(zstd_sections("--zstd-level 3"), 0);
  EXPECT_EQ(zstd_sections("--zstd-level 3"), zstd_sections("--zstd --zstd-level 3"));
}

// verify goes on past an input it cannot read, says which and why, and
// exits 2; its JSON holds whatever bytes a file quoted.
TEST(CliTool, VerifySaysEveryInputItCannotReadAndGoesOn) {
  const fs::path good = scratch() / "good.obj", missing = scratch() / "missing.ply", cut = scratch() / "cut.npk";
  spit(good, "\xffg a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  spit(cut, "\x89NPK\r\n\x1a\n");
  const CliRun t = run("verify " + q(good) + " " + q(missing) + " " + q(cut) + " " + q(good) + " " + kCodec);
  EXPECT_EQ(t.code, 2) << t.err;
  EXPECT_EQ(std::count(t.out.begin(), t.out.end(), '\n'), 4) << t.out;  // two OK lines, each with its not-kept line
  EXPECT_NE(t.out.find(good.string() + ": OK"), std::string::npos) << t.out;
  EXPECT_NE(t.err.find("Error: cannot read " + missing.string() + ": no such file\n"), std::string::npos) << t.err;
  EXPECT_NE(t.err.find("Error: " + cut.string() + ": byte "), std::string::npos) << t.err;
  EXPECT_NE(t.err.find("Error: 2 of 4 inputs could not be verified (the errors above)"), std::string::npos) << t.err;
  // One input: its error, once.
  const CliRun one = run("verify " + q(missing) + " " + kCodec);
  EXPECT_EQ(one.code, 2);
  EXPECT_EQ(one.err, "Error: cannot read " + missing.string() + ": no such file\n");
  const CliRun j = run("verify --json " + q(missing) + " " + q(good) + " " + kCodec);
  EXPECT_EQ(j.code, 2) << j.err;
  const auto all = nlohmann::json::parse(j.out);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0]["kind"], "unreadable");
  EXPECT_FALSE(all[0]["ok"].get<bool>());
  EXPECT_EQ(all[0]["error"], "cannot read " + missing.string() + ": no such file");
  EXPECT_TRUE(all[1]["ok"].get<bool>());
  EXPECT_EQ(all[1]["input"]["not_kept"][0], "'\\xffg' lines (1 line, the first on line 1)");
  // A bad codec request is still a usage error for the whole command.
  EXPECT_EQ(run("verify " + q(good) + " --method nosuch --bits 16").code, 1);
}

TEST(CliTool, RawModeKeepsWorkingAndMatchesTheLibrary) {
  std::vector<Float3> normals{{0, 0, 1}, {0.6f, 0, 0.8f}, {0, -1, 0}};
  const fs::path f32 = scratch() / "raw.f32", u32 = scratch() / "raw.u32", back = scratch() / "raw-back.f32";
  spit(f32, std::string(reinterpret_cast<const char*>(normals.data()), normals.size() * 12));
  ASSERT_EQ(run("encode " + q(f32) + " -o " + q(u32)).code, 0);
  const auto codec = make_codec({"subdivision", "covering-17", 16});
  std::vector<std::uint32_t> codes(3);
  codec->encode(normals, codes);
  EXPECT_EQ(slurp(u32), std::string(reinterpret_cast<const char*>(codes.data()), 12));
  ASSERT_EQ(run("decode " + q(u32) + " -o " + q(back)).code, 0);
  std::vector<Float3> dec(3);
  codec->decode(codes, dec);
  EXPECT_EQ(slurp(back), std::string(reinterpret_cast<const char*>(dec.data()), 36));
  // .f32 to .npk and back to .f32.
  const fs::path npk = scratch() / "raw.npk", back2 = scratch() / "raw-back2.f32";
  ASSERT_EQ(run("encode -q " + q(f32) + " -o " + q(npk) + " " + kCodec).code, 0);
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
