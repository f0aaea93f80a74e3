// The frontier of certified bounds: a compiled table (src/codecs/frontier_table.inc,
// written by `normpack frontier --recompute`) and two lookups over it.
#include "normpack/frontier.hpp"
#include "normpack/research/frontier.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <span>
#include <stdexcept>

#include <tbb/task_arena.h>

#include "normpack/research/catalogue.hpp"
#include "normpack/codec.hpp"
#include "normpack/research/covering.hpp"

namespace normpack {
namespace {

// The compiled rows, in increasing bits, then a sentinel (bits 0).
constexpr FrontierEntry kRows[] = {
#include "codecs/frontier_table.inc"
    {0, "", "", 0.0, false},
};
constexpr std::span<const FrontierEntry> kTable(kRows, std::size(kRows) - 1);

constexpr FrontierEntry kReferenceRows[] = {
#include "codecs/frontier_reference.inc"
    {0, "", "", 0.0, false},
};

// The compiled table holds every budget to 32 bits; this is the fallback for
// a budget it lacks (a table regenerated over a narrower range): a few
// table-free candidates, certified on first use (the codec's own
// error_bound(), a full enumeration: well under a second to 24 bits, about a
// second at 26), then cached; none past 26 bits.
std::optional<CodecChoice> certified_on_demand(unsigned bits) {
  static std::mutex mutex;
  static std::map<unsigned, std::optional<CodecChoice>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(bits); it != cache.end()) return it->second;
  // Isolated: the certification's TBB loops must not hand this thread a
  // task of its caller's, which could come back here for the lock it holds
  // (once_isolated.hpp).
  return tbb::this_task_arena::isolate([&]() -> std::optional<CodecChoice> {
    // Certification past 26 bits takes from seconds to a minute: those budgets
    // are left to the compiled table (and to `normpack bound`).
    constexpr unsigned kOnDemandMaxBits = 26;
    if (bits > kOnDemandMaxBits) return std::nullopt;
    static const char* const kBases[] = {"covering-34", "lattice-115", "dodecahedron"};
    std::optional<CodecChoice> best;
    for (const char* base : kBases) {
      if (bits > 22 && best) break;  // one candidate where certification takes a second or more
      try {
        const CodecSpec spec{"dense-barycentric", base, bits};
        const double bound = make_codec(spec)->error_bound();
        if (!best || bound < best->error_bound) best = CodecChoice{spec, bound, true};
      } catch (const std::invalid_argument&) {
        // the base is not in this build, or the budget does not fit it
      }
    }
    cache[bits] = best;
    return best;
  });
}

}  // namespace

const std::vector<FrontierEntry>& frontier_reference() {
  static const std::vector<FrontierEntry> t(std::begin(kReferenceRows), std::end(kReferenceRows) - 1);
  return t;
}

const std::vector<FrontierEntry>& frontier_table() {
  static const std::vector<FrontierEntry> t(kTable.begin(), kTable.end());
  return t;
}

const FrontierEntry* find_frontier_row(const std::vector<FrontierEntry>& rows, const CodecSpec& spec) {
  for (const FrontierEntry& e : rows)
    if (e.bits == spec.bits && spec.method == e.method && spec.base == e.base) return &e;
  return nullptr;
}

std::optional<CodecChoice> best_codec(unsigned bits, bool table_free_only) {
  if (bits < kFrontierMinBits || bits > kFrontierMaxBits) return std::nullopt;
  const FrontierEntry* best = nullptr;
  for (const FrontierEntry& e : kTable) {
    if (e.bits != bits || (table_free_only && !e.table_free)) continue;
    // Ties go to the table-free codec: same bound, no table.
    if (!best || e.error_bound < best->error_bound ||
        (e.error_bound == best->error_bound && e.table_free && !best->table_free))
      best = &e;
  }
  if (best) return CodecChoice{{best->method, best->base, best->bits}, best->error_bound, best->table_free};
  return certified_on_demand(bits);
}

std::optional<CodecChoice> fewest_bits_for_error(double max_error_rad, bool table_free_only) {
  if (!(max_error_rad > 0) || !std::isfinite(max_error_rad)) return std::nullopt;
  for (unsigned b = kFrontierMinBits; b <= kFrontierMaxBits; ++b) {
    // No set of 2^b directions covers the sphere with a radius below Fejes
    // Toth's bound: budgets whose floor is above the target cannot reach it,
    // so they are skipped without certifying anything.
    if (fejes_toth_bound(std::uint64_t{1} << b) > max_error_rad) continue;
    const auto c = best_codec(b, table_free_only);
    if (c && c->error_bound <= max_error_rad) return c;
  }
  return std::nullopt;
}

std::vector<CodecSpec> frontier_candidates(unsigned bits) {
  // Methods worth certifying, when registered: table-free first.
  static const char* const kMethods[] = {"dense-barycentric", "barycentric", "geodesic", "subdivision", "table"};
  std::vector<CodecSpec> out;
  for (const char* m : kMethods) {
    bool known = false;
    for (const MethodInfo& info : codec_methods()) known = known || info.name == m;
    if (!known) continue;
    for (const CatalogueEntry& e : catalogue()) out.push_back({m, e.name, bits});
  }
  return out;
}

}  // namespace normpack
