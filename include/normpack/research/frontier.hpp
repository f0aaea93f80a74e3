// The frontier's compiled table, row by row, and the candidates that
// `normpack frontier --recompute` certifies to make it (the user API,
// best_codec and fewest_bits_for_error, is normpack/frontier.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "normpack/codec.hpp"
#include "normpack/frontier.hpp"

namespace normpack {

// One row of the compiled table: a candidate that was certified offline.
struct FrontierEntry {
  unsigned bits;
  const char* method;
  const char* base;
  double error_bound;  // radians
  bool table_free;
  // dense-barycentric rows: the base face holding the largest circumradius
  // (Certificate::worst_face), so that a row too expensive to re-certify in
  // full can be re-certified on that face alone (tests/codecs/test_frontier.cpp);
  // UINT32_MAX elsewhere.
  std::uint32_t worst_face = UINT32_MAX;
};

// Every compiled entry, budget by budget: the best table-free codec and,
// where a table codec beats it, the best table codec. O(1); thread-safe.
const std::vector<FrontierEntry>& frontier_table();

// The comparison codecs' bounds (method "fibonacci", "octahedral-precise",
// "octahedral": the convex-hull bound of every code, hull_certificate.hpp),
// compiled in beside the table (src/codecs/frontier_reference.inc), for the budgets
// where they were computed. O(1); thread-safe.
const std::vector<FrontierEntry>& frontier_reference();

// The row of `rows` (frontier_table() or frontier_reference()) that is
// exactly `spec` (method, base and bits), or nullptr. O(rows); thread-safe.
const FrontierEntry* find_frontier_row(const std::vector<FrontierEntry>& rows, const CodecSpec& spec);

// The candidates `normpack frontier --recompute` certifies at `bits`: every
// registered normpack method on every catalogue base (those that do not fit
// the budget fail to build and are skipped by the caller). O(catalogue);
// thread-safe.
std::vector<CodecSpec> frontier_candidates(unsigned bits);

}  // namespace normpack
