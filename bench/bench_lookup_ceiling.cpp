// The memory system's ceiling for a decode that is one table lookup (the
// subdivision, table and geodesic codecs, and the comparison methods up to
// 16 bits): random 16-byte reads from a table of `entries` 12-byte rows,
// each copied to a float3 output, and nothing else: no validity test, no
// SIMD packing. What a lookup decode cannot beat on this machine, whatever
// its kernel; set beside Decode/ and OnTarget/Decode/ in the same run:
//
//   build/bench/normpack_bench --benchmark_filter='LookupCeiling|Decode/subdivision'
//
// Arguments: table entries (2^16 is a 16-bit code space, 2^24 a 24-bit
// one), and the prefetch distance in codes (0: none).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace {

void BM_LookupCeiling(benchmark::State& state) {
  const auto entries = static_cast<std::size_t>(state.range(0));
  const auto ahead = static_cast<std::size_t>(state.range(1));
  constexpr std::size_t kCodes = 1 << 20;  // as the codec benchmarks
  std::vector<float> table(3 * entries + 1, 0.5f);  // + 1: the last row's 16-byte read
  std::vector<std::uint32_t> codes(kCodes);
  std::mt19937 rng(7);
  for (auto& c : codes) c = static_cast<std::uint32_t>(rng() % entries);
  std::vector<float> out(3 * kCodes + 1);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kCodes; ++i) {
      if (ahead != 0 && i + ahead < kCodes) __builtin_prefetch(table.data() + 3 * std::size_t{codes[i + ahead]});
      std::memcpy(out.data() + 3 * i, table.data() + 3 * std::size_t{codes[i]}, 4 * sizeof(float));
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kCodes);
  state.SetBytesProcessed(state.iterations() * kCodes * 12);
}
BENCHMARK(BM_LookupCeiling)
    ->ArgNames({"entries", "ahead"})
    ->Args({1 << 13, 0})
    ->Args({1 << 16, 0})
    ->Args({1 << 16, 128})
    ->Args({1 << 24, 0})
    ->Args({1 << 24, 128})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
