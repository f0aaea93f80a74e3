// normpack bench: encode and decode throughput of every codec at one budget,
// beside meshoptimizer's and Draco's octahedral coders, in one run, on the
// same random unit normals (float3 in, float3 out; meshoptimizer decodes its
// snorm buffer in place, as it is used).
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>

#include <CLI/CLI.hpp>

#include "json_output.hpp"
#include "kernels/targets.hpp"
#include "normpack/codec.hpp"
#include "normpack/frontier.hpp"

#ifdef NORMPACK_HAVE_MESHOPTIMIZER
#include <meshoptimizer.h>
#endif
#ifdef NORMPACK_HAVE_DRACO
#include <draco/compression/attributes/normal_compression_utils.h>
#endif

namespace normpack::cli {
namespace {

struct Row {
  std::string codec;
  double encode_mps = 0, decode_mps = 0, max_error_deg = 0;
};

using Clock = std::chrono::steady_clock;

// The processor, as the kernel names it (Linux; "unknown" elsewhere): the
// figures mean little without it, and the SIMD target beside it.
std::string cpu_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model = "unknown", family, number;
  const auto value = [&] { return line.substr(line.find(':') + 2); };
  while (std::getline(in, line) && line.find(':') != std::string::npos) {
    if (line.rfind("model name", 0) == 0) model = value();
    else if (line.rfind("cpu family", 0) == 0) family = value();
    else if (line.rfind("model\t", 0) == 0) number = value();
  }
  if (!family.empty() && !number.empty()) model += " (family " + family + ", model " + number + ")";
  return model;
}

// Best of `reps` timings of f(), in seconds.
template <class F>
double best_time(int reps, F f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

// Runs body(begin, end) over [0, n) on `threads` threads (1: this one).
template <class F>
void split(std::size_t n, unsigned threads, F body) {
  if (threads <= 1) {
    body(std::size_t{0}, n);
    return;
  }
  tbb::task_arena arena(static_cast<int>(threads));
  arena.execute([&] {
    const std::size_t chunk = std::size_t{1} << 15;
    tbb::parallel_for(std::size_t{0}, (n + chunk - 1) / chunk, [&](std::size_t c) {
      body(c * chunk, std::min(n, (c + 1) * chunk));
    });
  });
}

double worst_degrees(const std::vector<Float3>& in, const float* out, std::size_t stride_floats) {
  double worst = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const float* o = out + i * stride_floats;
    worst = std::max(worst, angle_between(to_vec3(in[i]), Vec3{o[0], o[1], o[2]}));
  }
  return degrees(worst);
}

Row bench_codec(const Codec& codec, const std::vector<Float3>& normals, int reps) {
  std::vector<std::uint32_t> codes(normals.size());
  std::vector<Float3> back(normals.size());
  codec.encode(std::span<const Float3>(normals.data(), std::min<std::size_t>(normals.size(), 1024)),
               std::span<std::uint32_t>(codes.data(), std::min<std::size_t>(normals.size(), 1024)));  // lazy tables
  Row r;
  r.codec = codec.name();
  const double te = best_time(reps, [&] { codec.encode(normals, codes); });
  const double td = best_time(reps, [&] { codec.decode(codes, back); });
  r.encode_mps = normals.size() / te / 1e6;
  r.decode_mps = normals.size() / td / 1e6;
  r.max_error_deg = worst_degrees(normals, &back[0].x, 3);
  return r;
}

#ifdef NORMPACK_HAVE_MESHOPTIMIZER
// bits/2 bits for each octahedral coordinate, in 8- or 16-bit snorm slots.
Row bench_meshopt(unsigned bits, const std::vector<Float3>& normals, unsigned threads, int reps) {
  const int k = static_cast<int>(bits / 2);
  const std::size_t stride = k <= 8 ? 4 : 8, n = normals.size();
  std::vector<float> in(n * 4);
  for (std::size_t i = 0; i < n; ++i) std::memcpy(&in[4 * i], &normals[i], 12);
  std::vector<unsigned char> enc(n * stride), buf(n * stride);
  Row r;
  r.codec = "meshoptimizer-oct:" + std::to_string(bits);
  const double te = best_time(reps, [&] {
    split(n, threads, [&](std::size_t b, std::size_t e) {
      meshopt_encodeFilterOct(enc.data() + b * stride, e - b, stride, k, in.data() + 4 * b);
    });
  });
  double td = 1e300;
  for (int rep = 0; rep < reps; ++rep) {
    buf = enc;
    td = std::min(td, best_time(1, [&] {
                    split(n, threads, [&](std::size_t b, std::size_t e) {
                      meshopt_decodeFilterOct(buf.data() + b * stride, e - b, stride);
                    });
                  }));
  }
  r.encode_mps = n / te / 1e6;
  r.decode_mps = n / td / 1e6;
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 v;
    if (stride == 4) {
      const auto* p = reinterpret_cast<const std::int8_t*>(&buf[4 * i]);
      v = {double(p[0]), double(p[1]), double(p[2])};
    } else {
      std::int16_t p[4];
      std::memcpy(p, &buf[8 * i], 8);
      v = {double(p[0]), double(p[1]), double(p[2])};
    }
    worst = std::max(worst, angle_between(to_vec3(normals[i]), v));
  }
  r.max_error_deg = degrees(worst);
  return r;
}
#endif

#ifdef NORMPACK_HAVE_DRACO
Row bench_draco(unsigned bits, const std::vector<Float3>& normals, unsigned threads, int reps) {
  draco::OctahedronToolBox box;
  box.SetQuantizationBits(static_cast<int>(bits / 2));
  const std::size_t n = normals.size();
  std::vector<std::int32_t> st(n * 2);
  std::vector<float> out(n * 3);
  Row r;
  r.codec = "draco-oct:" + std::to_string(bits);
  const double te = best_time(reps, [&] {
    split(n, threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        box.FloatVectorToQuantizedOctahedralCoords(&normals[i].x, &st[2 * i], &st[2 * i + 1]);
    });
  });
  const double td = best_time(reps, [&] {
    split(n, threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) box.QuantizedOctahedralCoordsToUnitVector(st[2 * i], st[2 * i + 1], &out[3 * i]);
    });
  });
  r.encode_mps = n / te / 1e6;
  r.decode_mps = n / td / 1e6;
  r.max_error_deg = worst_degrees(normals, out.data(), 3);
  return r;
}
#endif

}  // namespace

void setup_bench(CLI::App* cmd) {
  static unsigned bits = 16, threads = 1;
  static std::size_t count = 10'000'000;
  static int reps = 3;
  static bool json = false, all = false;
  cmd->add_option("--bits", bits, "Bits per normal (the paper's two codecs: subdivision on covering-17 up to 24, "
                                  "barycentric on covering-34 up to 32)")
      ->check(CLI::Range(8u, 32u))
      ->capture_default_str();
  // TBB takes at most 2^16 threads; beyond this no machine here has cores.
  cmd->add_option("--threads", threads, "Threads (0: every core)")->check(CLI::Range(0u, 4096u))->capture_default_str();
  cmd->add_option("--count", count, "Random unit normals")->check(CLI::Range(std::size_t{1}, std::size_t{1} << 30))
      ->capture_default_str();
  cmd->add_option("--reps", reps, "Timed repetitions, best kept")->check(CLI::Range(1, 100))->capture_default_str();
  cmd->add_flag("--all", all, "Also every other registered method that builds at these bits (on 1M normals)");
  cmd->add_flag("--json", json, "One JSON object per codec");
  cmd->callback([] {
    std::vector<Float3> normals(count);
    std::mt19937_64 rng(42);
    std::normal_distribution<double> g;
    for (Float3& f : normals) {
      Vec3 x;
      do x = {g(rng), g(rng), g(rng)};
      while (norm(x) < 1e-6);
      f = to_float3(normalized(x));
    }
    set_batch_threads(threads);
    const unsigned effective = threads == 0 ? static_cast<unsigned>(tbb::this_task_arena::max_concurrency()) : threads;
    std::vector<Row> rows;
    const auto add = [&](const CodecSpec& spec, const std::vector<Float3>& in) {
      try {
        const auto codec = make_codec(spec);
        rows.push_back(bench_codec(*codec, in, reps));
      } catch (const std::invalid_argument& e) {
        if (!json) std::fprintf(stderr, "skipped %s at %u bits: %s\n", spec.method.c_str(), bits, e.what());
      }
    };
    // The paper's two codecs, then normpack's own choices at these bits
    // (normpack best: the smallest certified bound, table-free and overall),
    // each once, then normpack's octahedral (meshoptimizer's codes, on
    // normpack's kernels) for the same method side by side.
    std::vector<CodecSpec> specs;
    if (bits <= 24) specs.push_back({"subdivision", "covering-17", bits});
    specs.push_back({"barycentric", "covering-34", bits});
    for (const bool table_free : {true, false})
      if (const auto choice = best_codec(bits, table_free)) {
        const CodecSpec& c = choice->spec;
        if (std::none_of(specs.begin(), specs.end(), [&](const CodecSpec& s) {
              return s.method == c.method && s.base == c.base && s.bits == c.bits;
            }))
          specs.push_back(c);
      }
    specs.push_back({"octahedral", "", bits});
    for (const CodecSpec& spec : specs) add(spec, normals);
#ifdef NORMPACK_HAVE_MESHOPTIMIZER
    if (bits <= 32) rows.push_back(bench_meshopt(bits, normals, effective, reps));
#endif
#ifdef NORMPACK_HAVE_DRACO
    if (bits <= 60) rows.push_back(bench_draco(bits, normals, effective, reps));
#endif
    if (all) {
      const std::vector<Float3> some(normals.begin(), normals.begin() + std::min<std::size_t>(count, 1'000'000));
      for (const MethodInfo& m : codec_methods()) {
        if (m.name == "subdivision" || m.name == "barycentric" || m.name == "octahedral") continue;
        add({m.name, m.takes_base ? "icosahedron" : "", bits}, some);
      }
    }
    set_batch_threads(0);
    double mo_enc = 0, mo_dec = 0;
    for (const Row& r : rows)
      if (r.codec.rfind("meshoptimizer", 0) == 0) mo_enc = r.encode_mps, mo_dec = r.decode_mps;
    if (json) {
      nlohmann::json out = nlohmann::json::array();
      for (const Row& r : rows)
        out.push_back({{"codec", r.codec},
                       {"bits", bits},
                       {"threads", effective},
                       {"encode_mps", r.encode_mps},
                       {"decode_mps", r.decode_mps},
                       {"max_error_deg", r.max_error_deg},
                       {"simd_target", simd::current_target_name()}});
      print_json(out);
      return;
    }
    std::printf("%zu random unit normals, %u bits, %u thread%s (M normals/s; x = ratio to meshoptimizer)\n", count,
                bits, effective, effective == 1 ? "" : "s");
    std::printf("CPU: %s; SIMD target: %s\n", cpu_name().c_str(), simd::current_target_name().c_str());
    std::printf("%-34s %10s %7s %10s %7s %12s\n", "codec", "encode", "x", "decode", "x", "max err deg");
    for (const Row& r : rows) {
      std::printf("%-34s %10.1f %7.2f %10.1f %7.2f %12.5f\n", r.codec.c_str(), r.encode_mps,
                  mo_enc > 0 ? r.encode_mps / mo_enc : 0.0, r.decode_mps, mo_dec > 0 ? r.decode_mps / mo_dec : 0.0,
                  r.max_error_deg);
    }
  });
}

}  // namespace normpack::cli
