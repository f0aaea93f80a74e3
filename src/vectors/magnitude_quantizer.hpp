// The vector codec's magnitude quantizer: 2^k - 1 bins over a declared
// range, their edges and decoded values, and the largest deviation of a
// decoded value over its bin, checked bin by bin.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "normpack/vector_codec.hpp"

namespace normpack::vectors {

struct MagnitudeQuantizer {
  MagnitudeScale scale = MagnitudeScale::logarithmic;
  double lo = 0, hi = 0;
  // The bins' ratio (logarithmic) or width (linear). Edges are
  // edge[i + 1] = edge[i] * step, or lo + i * step: exact IEEE operations, so
  // any machine given the same step builds the same bins (the step itself
  // comes from pow, which is why a file stores it).
  double step = 0;
  std::vector<double> edges;  // 2^k of them: edges[0] = lo, edges[2^k - 1] >= hi
  std::vector<float> values;  // 2^k - 1
  double estimate_scale = 0;  // 1 / log(step) or 1 / step (0 for zero-width bins)
  // Largest deviation of a bin's decoded value from any magnitude in it:
  // relative (|c - m| / m, logarithmic) or absolute (|c - m|, linear).
  double deviation = 0;
  // The smallest decoded value.
  double smallest_value = 0;

  std::size_t bins() const { return values.size(); }
  // The bin (0-based) of magnitude m, lo <= m <= edges.back(): the last i
  // below bins() with edges[i] <= m. O(1) but for degenerate ranges.
  std::uint32_t bin(double m) const;
};

// What fewest_bits_for_vectors allows for a direction codec's
// float_allowance() while it searches, without building the codec (a
// geodesic one takes seconds): more than any frontier codec's
// (tests/vectors/test_vector_codec.cpp). The codec chosen is then built and
// its bounds computed with its own, smaller, allowance.
constexpr double kSearchFloatAllowance = 1e-6;

// Throws std::invalid_argument for a bad range or bits. `step` 0: derived
// from the range (the smallest step whose bins reach hi).
MagnitudeQuantizer make_magnitude_quantizer(MagnitudeScale scale, unsigned bits, double lo, double hi,
                                            double step);

// The certified float32 round-trip bounds of a direction codec with
// certified angle theta (error_bound() + float_allowance()) and `q`
// (docs/vectors.md, "The bounds").
VectorBounds vector_bounds(double theta, const MagnitudeQuantizer& q);

}  // namespace normpack::vectors
