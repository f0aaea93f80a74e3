// Encode and decode throughput of normpack's codecs beside meshoptimizer's
// and Draco's octahedral coders, in one run, on the same random unit normals.
//
//   build/bench/normpack_bench --benchmark_counters_tabular=true
//
// items_per_second is normals per second, on one thread (normpack's batch
// calls are kept on the calling thread: set_batch_threads(1)) except the
// *_threads benchmarks, which use every core. Compare ratios within one run
// only: the machines are shared. `normpack bench` measures the same at 10 M
// normals with any thread count.
//
// NORMPACK_BENCH_COUNT=N sets how many normals each benchmark takes (default
// 2^20, whose float3 output fits in most last-level caches); 10000000 gives
// the yardstick, where a decode's 120 MB output goes to memory
// (streamed: kStreamingDecodeBytes) and bandwidth joins the arithmetic.
//
// The OnTarget/ benchmarks run the same batch calls with each SIMD target
// this binary holds and the CPU runs forced in turn (Highway's
// SetSupportedTargetsForTest), so one run compares AVX-512, AVX2, SSE4 and
// the scalar fallback:
//
//   build/bench/normpack_bench --benchmark_filter=OnTarget
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "codecs/common/nearest_grid.hpp"
#include "kernels/targets.hpp"
#include "normpack/codec.hpp"
#include "normpack/vector_codec.hpp"

#ifdef NORMPACK_HAVE_MESHOPTIMIZER
#include <meshoptimizer.h>
#endif
#ifdef NORMPACK_HAVE_DRACO
#include <draco/compression/attributes/normal_compression_utils.h>
#endif

namespace {

std::size_t bench_count() {
  const char* set = std::getenv("NORMPACK_BENCH_COUNT");
  if (set == nullptr) return std::size_t{1} << 20;
  char* end = nullptr;
  const unsigned long long n = std::strtoull(set, &end, 10);
  if (end == set || *end != '\0' || n == 0 || n > (1ull << 30)) {
    std::fprintf(stderr, "NORMPACK_BENCH_COUNT=%s: not a count from 1 to 2^30\n", set);
    std::exit(1);
  }
  return static_cast<std::size_t>(n);
}
const std::size_t kCount = bench_count();

const std::vector<normpack::Float3>& normals() {
  static const std::vector<normpack::Float3> n = [] {
    std::vector<normpack::Float3> v(kCount);
    std::mt19937_64 rng(42);
    std::normal_distribution<double> g;
    for (auto& f : v) {
      normpack::Vec3 x;
      do x = {g(rng), g(rng), g(rng)};
      while (normpack::norm(x) < 1e-6);
      f = normpack::to_float3(normpack::normalized(x));
    }
    return v;
  }();
  return n;
}

const normpack::Codec& codec(const char* method, const char* base, unsigned bits) {
  static std::vector<std::unique_ptr<normpack::Codec>> cache;
  for (const auto& c : cache)
    if (c->method() == method && c->base() == base && c->bits() == bits) return *c;
  cache.push_back(normpack::make_codec({method, base, bits}));
  // The lattice codecs switch to their nearest grid once they have
  // batch-encoded kLabelledGridAfter normals (nearest_grid.hpp); measured
  // here after the switch, as a codec in steady use runs.
  const std::string m = method;
  if ((m == "barycentric" || m == "dense-barycentric") && bits <= 16) {
    std::vector<std::uint32_t> codes(kCount);
    for (std::uint64_t done = 0; done < normpack::kLabelledGridAfter; done += kCount) cache.back()->encode(normals(), codes);
  }
  return *cache.back();
}

struct Threads {
  explicit Threads(unsigned n) { normpack::set_batch_threads(n); }
  ~Threads() { normpack::set_batch_threads(1); }
};

void BM_Encode(benchmark::State& state, const char* method, const char* base, unsigned bits) {
  const Threads threads(static_cast<unsigned>(state.range(0)));
  const auto& c = codec(method, base, bits);
  std::vector<std::uint32_t> codes(kCount);
  for (auto _ : state) {
    c.encode(normals(), codes);
    benchmark::DoNotOptimize(codes.data());
  }
  state.SetItemsProcessed(state.iterations() * kCount);
}

void BM_Decode(benchmark::State& state, const char* method, const char* base, unsigned bits) {
  const Threads threads(static_cast<unsigned>(state.range(0)));
  const auto& c = codec(method, base, bits);
  std::vector<std::uint32_t> codes(kCount);
  c.encode(normals(), codes);
  std::vector<normpack::Float3> out(kCount);
  for (auto _ : state) {
    c.decode(codes, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kCount);
}

void BM_DecodeSnorm16(benchmark::State& state, const char* method, const char* base, unsigned bits) {
  const Threads threads(static_cast<unsigned>(state.range(0)));
  const auto& c = codec(method, base, bits);
  std::vector<std::uint32_t> codes(kCount);
  c.encode(normals(), codes);
  std::vector<normpack::Snorm16x3> out(kCount);
  for (auto _ : state) {
    c.decode(codes, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kCount);
}

// Arg: threads (1: the calling thread; 0: every core).
#define NORMPACK_BENCH(name, method, base, bits)                                                               \
  BENCHMARK_CAPTURE(BM_Encode, name, method, base, bits)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime(); \
  BENCHMARK_CAPTURE(BM_Decode, name, method, base, bits)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
NORMPACK_BENCH(subdivision_covering17_16, "subdivision", "covering-17", 16)
NORMPACK_BENCH(subdivision_covering17_22, "subdivision", "covering-17", 22)
NORMPACK_BENCH(subdivision_covering17_24, "subdivision", "covering-17", 24)
NORMPACK_BENCH(barycentric_covering34_16, "barycentric", "covering-34", 16)
NORMPACK_BENCH(barycentric_covering34_24, "barycentric", "covering-34", 24)
NORMPACK_BENCH(barycentric_covering34_32, "barycentric", "covering-34", 32)
NORMPACK_BENCH(dense_barycentric_covering130_32, "dense-barycentric", "covering-130", 32)
BENCHMARK_CAPTURE(BM_DecodeSnorm16, barycentric_covering34_24, "barycentric", "covering-34", 24)->Arg(1)->Unit(benchmark::kMillisecond);

#ifdef NORMPACK_HAVE_MESHOPTIMIZER
// meshoptimizer's octahedral filter: bits/2 bits for each of two components,
// in 8-bit (stride 4) or 16-bit (stride 8) snorm slots; decode in place.
void BM_MeshoptEncode(benchmark::State& state, int total_bits) {
  const int k = total_bits / 2;
  const std::size_t stride = k <= 8 ? 4 : 8;
  std::vector<float> in(kCount * 4);
  for (std::size_t i = 0; i < kCount; ++i) std::memcpy(&in[4 * i], &normals()[i], 12);
  std::vector<unsigned char> out(kCount * stride);
  for (auto _ : state) {
    meshopt_encodeFilterOct(out.data(), kCount, stride, k, in.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kCount);
}

void BM_MeshoptDecode(benchmark::State& state, int total_bits) {
  const int k = total_bits / 2;
  const std::size_t stride = k <= 8 ? 4 : 8;
  std::vector<float> in(kCount * 4);
  for (std::size_t i = 0; i < kCount; ++i) std::memcpy(&in[4 * i], &normals()[i], 12);
  std::vector<unsigned char> encoded(kCount * stride);
  meshopt_encodeFilterOct(encoded.data(), kCount, stride, k, in.data());
  std::vector<unsigned char> buffer = encoded;
  for (auto _ : state) {
    meshopt_decodeFilterOct(buffer.data(), kCount, stride);
    benchmark::DoNotOptimize(buffer.data());
  }
  state.SetItemsProcessed(state.iterations() * kCount);
}
BENCHMARK_CAPTURE(BM_MeshoptEncode, oct16, 16)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MeshoptDecode, oct16, 16)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MeshoptEncode, oct24, 24)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MeshoptDecode, oct24, 24)->Unit(benchmark::kMillisecond);
#endif

#ifdef NORMPACK_HAVE_DRACO
// Draco's octahedral toolbox with bits/2 quantization bits per coordinate.
void BM_DracoEncode(benchmark::State& state, int total_bits) {
  draco::OctahedronToolBox box;
  box.SetQuantizationBits(total_bits / 2);
  std::vector<std::int32_t> st(kCount * 2);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kCount; ++i)
      box.FloatVectorToQuantizedOctahedralCoords(&normals()[i].x, &st[2 * i], &st[2 * i + 1]);
    benchmark::DoNotOptimize(st.data());
  }
  state.SetItemsProcessed(state.iterations() * kCount);
}

void BM_DracoDecode(benchmark::State& state, int total_bits) {
  draco::OctahedronToolBox box;
  box.SetQuantizationBits(total_bits / 2);
  std::vector<std::int32_t> st(kCount * 2);
  for (std::size_t i = 0; i < kCount; ++i)
    box.FloatVectorToQuantizedOctahedralCoords(&normals()[i].x, &st[2 * i], &st[2 * i + 1]);
  std::vector<float> out(kCount * 3);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kCount; ++i) box.QuantizedOctahedralCoordsToUnitVector(st[2 * i], st[2 * i + 1], &out[3 * i]);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kCount);
}
BENCHMARK_CAPTURE(BM_DracoEncode, oct16, 16)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DracoDecode, oct16, 16)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DracoEncode, oct24, 24)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DracoDecode, oct24, 24)->Unit(benchmark::kMillisecond);
#endif

// A batch encode or decode with one SIMD target forced, one thread.
void BM_OnTarget(benchmark::State& state, std::int64_t target, bool encode, const char* method, const char* base,
                 unsigned bits) {
  const Threads threads(1);
  const auto& c = codec(method, base, bits);
  std::vector<std::uint32_t> codes(kCount);
  c.encode(normals(), codes);
  std::vector<normpack::Float3> out(kCount);
  normpack::simd::force_target(target);
  for (auto _ : state) {
    if (encode) c.encode(normals(), codes);
    else c.decode(codes, out);
    benchmark::DoNotOptimize(codes.data());
    benchmark::DoNotOptimize(out.data());
  }
  normpack::simd::force_target(0);  // back to the best the CPU runs
  state.SetItemsProcessed(state.iterations() * kCount);
}

// Registered at run time: the targets are the CPU's.
void register_on_target() {
  struct Config {
    const char *name, *method, *base;
    unsigned bits;
  };
  static const Config configs[] = {{"subdivision_covering17_16", "subdivision", "covering-17", 16},
                                   {"barycentric_covering34_16", "barycentric", "covering-34", 16},
                                   {"barycentric_covering34_24", "barycentric", "covering-34", 24},
                                   {"dense_barycentric_lattice115_16", "dense-barycentric", "lattice-115", 16},
                                   {"dense_barycentric_covering130_24", "dense-barycentric", "covering-130", 24},
                                   {"dense_barycentric_covering130_32", "dense-barycentric", "covering-130", 32},
                                   {"table_lattice115_16", "table", "lattice-115", 16},
                                   {"octahedral_16", "octahedral", "", 16},
                                   {"octahedral_precise_16", "octahedral-precise", "", 16},
                                   {"octahedral_24", "octahedral", "", 24}};
  for (const Config& c : configs)
    for (const bool encode : {true, false})
      for (const std::int64_t target : normpack::simd::compiled_targets()) {
        const std::string name = std::string("OnTarget/") + (encode ? "Encode/" : "Decode/") + c.name + "/" +
                                 normpack::simd::target_name(target);
        benchmark::RegisterBenchmark(name.c_str(), BM_OnTarget, target, encode, c.method, c.base, c.bits)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
      }
}

// ---- vectors: what the magnitude adds to the direction path -----------------
// The same direction codec as BM_Encode/BM_Decode of the same name, on the
// same directions scaled by magnitudes spread over 1e-2..1e2 (log) or 0..100
// (linear): the difference is the magnitude's work (|v|, its bin, the
// multiply), measured side by side in one run.
const std::vector<normpack::Float3>& scaled() {
  static const std::vector<normpack::Float3> v = [] {
    std::vector<normpack::Float3> out(normals());
    std::mt19937_64 rng(43);
    std::uniform_real_distribution<double> u(-2, 2);
    for (auto& f : out) {
      const float m = static_cast<float>(std::pow(10.0, u(rng)));
      f = {f.x * m, f.y * m, f.z * m};
    }
    return out;
  }();
  return v;
}

const normpack::VectorCodec& vector_codec(const char* method, const char* base, unsigned bits, bool log_scale) {
  static std::vector<std::unique_ptr<normpack::VectorCodec>> cache;
  for (const auto& c : cache)
    if (c->direction().method() == method && c->direction().bits() == bits &&
        (c->spec().scale == normpack::MagnitudeScale::logarithmic) == log_scale)
      return *c;
  normpack::VectorCodecSpec s;
  s.direction = {method, base, bits};
  s.scale = log_scale ? normpack::MagnitudeScale::logarithmic : normpack::MagnitudeScale::linear;
  s.magnitude_bits = 12;
  s.min_magnitude = log_scale ? 0.0099 : 0.0;
  s.max_magnitude = 101;
  cache.push_back(std::make_unique<normpack::VectorCodec>(s));
  codec(method, base, bits);  // warms the direction codec's grid as BM_Encode's is
  std::vector<std::uint64_t> codes(kCount);
  for (std::uint64_t done = 0; done < normpack::kLabelledGridAfter; done += kCount) cache.back()->encode(scaled(), codes);
  return *cache.back();
}

void BM_VectorEncode(benchmark::State& state, const char* method, const char* base, unsigned bits, bool log_scale) {
  const Threads threads(static_cast<unsigned>(state.range(0)));
  const auto& c = vector_codec(method, base, bits, log_scale);
  std::vector<std::uint64_t> codes(kCount);
  for (auto _ : state) {
    c.encode(scaled(), codes);
    benchmark::DoNotOptimize(codes.data());
  }
  state.SetItemsProcessed(state.iterations() * kCount);
}

void BM_VectorDecode(benchmark::State& state, const char* method, const char* base, unsigned bits, bool log_scale) {
  const Threads threads(static_cast<unsigned>(state.range(0)));
  const auto& c = vector_codec(method, base, bits, log_scale);
  std::vector<std::uint64_t> codes(kCount);
  c.encode(scaled(), codes);
  std::vector<normpack::Float3> out(kCount);
  for (auto _ : state) {
    c.decode(codes, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kCount);
}

#define NORMPACK_VECTOR_BENCH(name, method, base, bits)                                                          \
  BENCHMARK_CAPTURE(BM_Encode, name, method, base, bits)->Arg(1)->Unit(benchmark::kMillisecond);                 \
  BENCHMARK_CAPTURE(BM_VectorEncode, name##_log, method, base, bits, true)->Arg(1)->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(BM_VectorEncode, name##_linear, method, base, bits, false)                                   \
      ->Arg(1)                                                                                                   \
      ->Unit(benchmark::kMillisecond);                                                                           \
  BENCHMARK_CAPTURE(BM_Decode, name, method, base, bits)->Arg(1)->Unit(benchmark::kMillisecond);                 \
  BENCHMARK_CAPTURE(BM_VectorDecode, name##_log, method, base, bits, true)->Arg(1)->Unit(benchmark::kMillisecond);

NORMPACK_VECTOR_BENCH(vectors_dense_barycentric_lattice115_16, "dense-barycentric", "lattice-115", 16)
NORMPACK_VECTOR_BENCH(vectors_dense_barycentric_covering130_24, "dense-barycentric", "covering-130", 24)

}  // namespace

int main(int argc, char** argv) {
  register_on_target();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
