// The frontier: for every bit budget, the normpack codec with the smallest
// certified maximum error, and for every target error, the fewest bits.
//
// Both lookups read a table of certified bounds computed offline (by
// `normpack frontier --recompute`, which re-certifies every candidate) and
// compiled in as source (src/codecs/frontier_table.inc). They run in microseconds
// and build no codec. tests/codecs/test_frontier.cpp recomputes the table's entries
// up to 24 bits in full, and above that each row's worst base face in full
// and a sample of its other faces, and fails when one is stale or wrong.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "normpack/codec.hpp"

namespace normpack {

struct CodecChoice {
  CodecSpec spec;      // make_codec(spec) builds exactly this codec
  double error_bound;  // its certified error_bound() (radians); a float32
                       // round trip adds at most its float_allowance()
  bool table_free;     // encode and decode use no table of codes
};

// Budgets the frontier covers.
constexpr unsigned kFrontierMinBits = 8;
constexpr unsigned kFrontierMaxBits = 32;

// The codec with the smallest certified bound at exactly `bits` bits (codes
// below 2^bits), among the table-free ones when `table_free_only`. nullopt
// outside [kFrontierMinBits, kFrontierMaxBits]. O(1): the compiled table
// holds every budget from 8 to 32 bits (should a budget be missing, up to 26
// bits a few dense-barycentric candidates are certified on first use and
// cached; nullopt above). Thread-safe.
std::optional<CodecChoice> best_codec(unsigned bits, bool table_free_only);

// The fewest bits whose best certified bound is <= max_error_rad (ties: the
// smaller bound), or nullopt when even 32 bits cannot reach it (or the target
// is not a positive finite number). O(32); thread-safe.
std::optional<CodecChoice> fewest_bits_for_error(double max_error_rad, bool table_free_only);

// The compiled table's rows, and the candidates behind them, are research
// API: normpack/research/frontier.hpp.

}  // namespace normpack
