// normpack table2: the paper's Table 2 (timings and errors on real meshes),
// on the meshes given, plus a synthetic row the size of the paper's Lucy.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include <CLI/CLI.hpp>

#include "exit_codes.hpp"
#include "json_output.hpp"
#include "normpack/codec.hpp"
#include "normpack/mesh.hpp"

namespace normpack::cli {
namespace {

struct PaperRow {
  const char* model;
  std::uint64_t normals;
  double sub_com, sub_dec, sub_max, sub_mean, bary_com, bary_dec, bary_max, bary_mean;
};

// Griffith et al. 2007, Table 2 (3.0 GHz Pentium 4), as re-typed in
// ../shared/paper/TABLES.md (the Armadillo's barycentric max is printed 0.458
// there, read as 0.0458).
constexpr PaperRow kPaper[] = {
    {"Stanford Bunny", 35947, 0.798, 0.0002, 0.548, 0.312, 0.180, 0.008, 0.0458, 0.0267},
    {"Armadillo", 172974, 1.60, 0.0012, 0.557, 0.312, 0.92, 0.042, 0.0458, 0.0266},
    {"Happy Buddha", 543652, 3.43, 0.0036, 0.556, 0.312, 2.80, 0.131, 0.0459, 0.0267},
    {"Phlegmatic Dragon", 703018, 3.53, 0.0040, 0.554, 0.310, 3.56, 0.169, 0.0448, 0.0267},
    {"David (2 mm)", 6924951, 30.3, 0.042, 0.560, 0.311, 34.0, 1.64, 0.0460, 0.0267},
    {"Lucy", 14027872, 60.8, 0.086, 0.556, 0.311, 70.0, 3.36, 0.0460, 0.0267},
};

// The paper's model for a mesh file, when it is the same scan.
const PaperRow* paper_row_for(const std::string& file, std::size_t normals) {
  if (file.rfind("bun_zipper", 0) == 0 && normals >= 34000) return &kPaper[0];
  if (file == "synthetic-lucy") return &kPaper[5];
  return nullptr;
}

struct Measured {
  double t_com = 0, t_dec = 0, max_deg = 0, mean_deg = 0, bound_deg = 0;
};

Measured measure(const Codec& codec, const std::vector<Float3>& normals) {
  using clock = std::chrono::steady_clock;
  std::vector<std::uint32_t> codes(normals.size());
  std::vector<Float3> back(normals.size());
  // Codecs build their search structures on first use: do that outside the timing.
  if (!normals.empty()) (void)codec.encode(normals.front());
  const auto t0 = clock::now();
  const EncodeReport er = codec.encode(normals, codes);
  const auto t1 = clock::now();
  const DecodeReport dr = codec.decode(codes, back);
  const auto t2 = clock::now();
  if (!er.ok() || !dr.ok()) throw input_error("unexpected invalid normal or code while measuring");
  Measured m;
  m.t_com = std::chrono::duration<double>(t1 - t0).count();
  m.t_dec = std::chrono::duration<double>(t2 - t1).count();
  double sum = 0;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const double e = degrees(angle_between(to_vec3(normals[i]), to_vec3(back[i])));
    m.max_deg = std::max(m.max_deg, e);
    sum += e;
  }
  m.mean_deg = normals.empty() ? 0 : sum / static_cast<double>(normals.size());
  m.bound_deg = degrees(codec.error_bound());
  return m;
}

}  // namespace

void setup_table2(CLI::App* cmd) {
  static std::vector<std::string> meshes;
  static bool json = false, no_synthetic = false;
  static std::size_t synthetic = 14'027'872;
  cmd->add_option("meshes", meshes, "Mesh files (PLY, OFF, OBJ)");
  cmd->add_flag("--json", json, "One JSON object per mesh");
  // 12 bytes in, 4 out and the decoded 12 a normal: 2^28 is 7.5 GB already.
  cmd->add_option("--synthetic", synthetic, "Size of the synthetic random row (the paper's Lucy)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1} << 28))
      ->capture_default_str();
  cmd->add_flag("--no-synthetic", no_synthetic, "Leave out the synthetic row");
  // One thread by default, as the paper's timings (one Pentium 4 core).
  static unsigned threads = 1;
  cmd->add_option("--threads", threads, "Threads (0: every core)")->check(CLI::Range(0u, 4096u))->capture_default_str();
  cmd->callback([] {
    set_batch_threads(threads);
    const auto sub = make_codec({"subdivision", "covering-17", 16});
    const auto bary = make_codec({"barycentric", "covering-34", 24});
    struct Input { std::string name; std::vector<Float3> normals; std::size_t skipped = 0; };
    std::vector<Input> inputs;
    for (const std::string& path : meshes) {
      const Mesh mesh = read_mesh(path);
      Input in{std::filesystem::path(path).filename().string(), {}, 0};
      std::vector<Float3> all;
      if (mesh.has_normals() && mesh.normal_element() == mesh.find("vertex")) {
        all = mesh.normals();
      } else {
        all = compute_vertex_normals(mesh).normals;  // area-weighted, degenerate faces skipped
      }
      for (const Float3& n : all)
        if (unit_direction(to_vec3(n))) in.normals.push_back(n);
        else ++in.skipped;  // vertices without a normal (unused, degenerate): ignored, as the paper did
      inputs.push_back(std::move(in));
    }
    if (!no_synthetic && synthetic > 0) {
      Input in{"synthetic-lucy", std::vector<Float3>(synthetic), 0};
      std::mt19937_64 rng(2007);
      std::normal_distribution<double> g;
      for (Float3& f : in.normals) {
        Vec3 v;
        do v = {g(rng), g(rng), g(rng)};
        while (norm(v) < 1e-6);
        f = to_float3(normalized(v));
      }
      inputs.push_back(std::move(in));
    }
    nlohmann::json rows = nlohmann::json::array();
    if (!json) {
      const std::string cores = threads == 1 ? "One thread" : threads == 0 ? "Every core" : std::to_string(threads) + " threads";
      std::printf("Subdivision on covering-17 at 16 bits (certified %.4f deg); barycentric on covering-34 at 24 bits "
                  "(certified %.5f deg).\n%s; times exclude reading files and building the codec. "
                  "[paper: 3.0 GHz Pentium 4, one core]\n\n",
                  degrees(sub->error_bound()), degrees(bary->error_bound()), cores.c_str());
      std::printf("%-24s %10s | %9s %9s %7s %7s | %9s %9s %8s %8s\n", "model", "normals", "sub t_com", "t_dec",
                  "max", "mean", "bary t_com", "t_dec", "max", "mean");
    }
    for (const Input& in : inputs) {
      const Measured s = measure(*sub, in.normals), b = measure(*bary, in.normals);
      const PaperRow* paper = paper_row_for(in.name, in.normals.size());
      if (json) {
        auto part = [](const Measured& m) {
          return nlohmann::json{{"t_com_s", m.t_com}, {"t_dec_s", m.t_dec}, {"max_error_deg", m.max_deg},
                                {"mean_error_deg", m.mean_deg}, {"eps_max_deg", m.bound_deg}};
        };
        nlohmann::json row{{"mesh", in.name}, {"normals", in.normals.size()}, {"threads", threads},
                           {"skipped_zero_normals", in.skipped},
                           {"subdivision", part(s)}, {"barycentric", part(b)}};
        const double n = static_cast<double>(in.normals.size());
        row["subdivision"]["com_mnps"] = s.t_com > 0 ? n / s.t_com * 1e-6 : 0.0;
        row["subdivision"]["dec_mnps"] = s.t_dec > 0 ? n / s.t_dec * 1e-6 : 0.0;
        row["barycentric"]["com_mnps"] = b.t_com > 0 ? n / b.t_com * 1e-6 : 0.0;
        row["barycentric"]["dec_mnps"] = b.t_dec > 0 ? n / b.t_dec * 1e-6 : 0.0;
        if (paper) {
          row["paper"] = {{"model", paper->model}, {"normals", paper->normals},
                          {"subdivision", {{"t_com_s", paper->sub_com}, {"t_dec_s", paper->sub_dec},
                                           {"max_error_deg", paper->sub_max}, {"mean_error_deg", paper->sub_mean}}},
                          {"barycentric", {{"t_com_s", paper->bary_com}, {"t_dec_s", paper->bary_dec},
                                           {"max_error_deg", paper->bary_max}, {"mean_error_deg", paper->bary_mean}}}};
        }
        rows.push_back(row);
        continue;
      }
      std::printf("%-24s %10zu | %8.4fs %8.5fs %7.4f %7.4f | %8.4fs %8.5fs %8.5f %8.5f\n", in.name.c_str(),
                  in.normals.size(), s.t_com, s.t_dec, s.max_deg, s.mean_deg, b.t_com, b.t_dec, b.max_deg, b.mean_deg);
      if (paper)
        std::printf("%-24s %10llu | %8.4fs %8.5fs %7.3f %7.3f | %8.4fs %8.5fs %8.4f %8.4f\n",
                    (std::string("  paper: ") + paper->model).c_str(), static_cast<unsigned long long>(paper->normals),
                    paper->sub_com, paper->sub_dec, paper->sub_max, paper->sub_mean, paper->bary_com, paper->bary_dec,
                    paper->bary_max, paper->bary_mean);
      if (in.skipped) std::printf("%-24s (%zu vertices without a normal ignored)\n", "", in.skipped);
    }
    if (json) print_json(rows);
  });
}

}  // namespace normpack::cli
