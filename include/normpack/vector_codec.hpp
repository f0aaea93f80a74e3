// Arbitrary 3-vectors (velocities, forces, fields, normal deltas) coded as
// a direction and a magnitude, with certified bounds on the angle, the
// magnitude and the vector itself.
//
// A vector v = m u is coded as one fixed-width integer below 2^bits() (at
// most 32 + kMaxMagnitudeBits = 52 bits):
// its direction u by a normpack Codec (the low direction bits) and its
// magnitude m by a scalar quantizer over a declared range [lo, hi] (the
// magnitude bits above them), so that any vector decodes alone. Magnitude
// code 0 is the zero vector, which decodes to exactly (0, 0, 0); codes 1 to
// 2^k - 1 are the quantizer's bins:
// - logarithmic: bins of equal ratio, 0 < lo; each bin decodes to the value
//   that halves the worst relative error over it. Bounds every vector's
//   relative magnitude error and relative Euclidean error |v - v'| / |v|.
// - linear: bins of equal width, 0 <= lo; each decodes to its centre.
//   Bounds the absolute error |v - v'| over the range.
// A magnitude outside [lo, hi] is an error reported by the encoder (never
// clamped); NaN and infinite vectors are invalid inputs, as for Codec.
// How each bound is derived, and why it holds for what a float32 round trip
// measures: docs/vectors.md.
//
// Thread safety: a VectorCodec is immutable after construction; every call
// is safe from any number of threads at once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "normpack/codec.hpp"
#include "normpack/vec3.hpp"

namespace normpack {

namespace vectors {
struct MagnitudeQuantizer;
}

enum class MagnitudeScale : std::uint8_t { logarithmic = 1, linear = 2 };

// The most magnitude bits (2^20 - 1 bins; the codec holds 12 bytes a bin).
constexpr unsigned kMaxMagnitudeBits = 20;

struct VectorCodecSpec {
  CodecSpec direction;  // any make_codec spec whose bound covers its encoder
  MagnitudeScale scale = MagnitudeScale::logarithmic;
  unsigned magnitude_bits = 8;  // 1..kMaxMagnitudeBits
  double min_magnitude = 0;     // the declared range [lo, hi]: lo > 0 for a
  double max_magnitude = 1;     // logarithmic scale, lo >= 0 for a linear one
  // The bins' ratio (logarithmic) or width (linear); 0: the smallest that
  // reaches max_magnitude, derived with pow, whose last bits can differ
  // between C libraries, so a file stores the step the codec derived
  // (VectorCodec::spec() holds it) and any reader rebuilds the same bins.
  double magnitude_step = 0;
  // "log(LO,HI):K+DIRECTION" or "linear(LO,HI):K+DIRECTION", DIRECTION as
  // CodecSpec::name() spells it, LO and HI in shortest round-trip form.
  std::string name() const;
};

// What a float32 round trip of any vector in the declared range errs by at
// most (each a certified bound: the direction codec's error_bound() and
// float_allowance(), the quantizer's bins checked one by one at
// construction, and the float rounding of the decode; docs/vectors.md).
struct VectorBounds {
  double max_angle = 0;          // radians, between v and v' (both non-zero)
  double max_abs_error = 0;      // |v - v'|, over the declared range
  // Logarithmic scale only: | |v'| - |v| | / |v| and |v - v'| / |v|.
  std::optional<double> max_rel_magnitude;
  std::optional<double> max_rel_error;
  // Linear scale only: | |v'| - |v| |.
  std::optional<double> max_abs_magnitude;
};

struct VectorEncodeReport {
  // NaN or infinite vectors (no direction, no magnitude): code 0 (the zero
  // vector's) and counted here.
  std::size_t invalid_count = 0;
  std::size_t first_invalid = kNoIndex;
  // Finite non-zero vectors whose magnitude is outside the declared range:
  // code 0 and counted here, never clamped.
  std::size_t out_of_range_count = 0;
  std::size_t first_out_of_range = kNoIndex;
  bool ok() const { return invalid_count == 0 && out_of_range_count == 0; }
};

class VectorCodec {
 public:
  // Throws std::invalid_argument naming what is wrong: the direction spec
  // (as make_codec; a codec whose bound does not cover its own encoder,
  // Codec::bound_covers_encoder()), magnitude bits outside 1..kMaxMagnitudeBits, a range
  // that is not finite with lo <= hi <= FLT_MAX (lo > 0 for logarithmic,
  // lo >= 0 for linear), a magnitude_step that is not the range's (one
  // that reaches hi in fewer bins), or bounds that are not finite. O(2^magnitude_bits)
  // time and memory plus the direction codec's construction.
  explicit VectorCodec(const VectorCodecSpec& spec);
  ~VectorCodec();
  VectorCodec(const VectorCodec&) = delete;
  VectorCodec& operator=(const VectorCodec&) = delete;

  const VectorCodecSpec& spec() const { return spec_; }
  std::string name() const { return spec_.name(); }
  const Codec& direction() const { return *direction_; }
  unsigned direction_bits() const { return direction_->bits(); }
  unsigned magnitude_bits() const { return spec_.magnitude_bits; }
  unsigned bits() const { return direction_bits() + magnitude_bits(); }
  // Certified; computed at construction; O(1).
  const VectorBounds& bounds() const { return bounds_; }

  // The bins: magnitude code c (1 <= c < 2^k) covers magnitudes in
  // [bin_edge(c - 1), bin_edge(c)) (the last bin includes its upper edge)
  // and decodes to bin_value(c). bin_edge(0) = lo, bin_edge(2^k - 1) >= hi.
  double bin_edge(std::uint32_t i) const;
  float bin_value(std::uint32_t c) const;

  // One vector: its code, nullopt for a NaN or infinite vector or a
  // magnitude outside the range. The magnitude is |v| in double precision.
  std::optional<std::uint64_t> encode(Float3 v) const;
  // The decoded float vector of a valid code, nullopt for an invalid one
  // (a direction code the direction codec cannot produce, or magnitude code
  // 0 with direction bits set). The batch decode gives the same bits.
  std::optional<Float3> decode(std::uint64_t code) const;
  bool is_valid(std::uint64_t code) const;

  // Batches: out.size() must equal in.size() (else std::invalid_argument);
  // each item's result is the one-vector call's, bit for bit, whatever the
  // batch size or thread count (set_batch_threads applies). O(n).
  VectorEncodeReport encode(std::span<const Float3> in, std::span<std::uint64_t> out) const;
  DecodeReport decode(std::span<const std::uint64_t> in, std::span<Float3> out) const;

 private:
  VectorCodecSpec spec_;  // with the step the quantizer derived
  std::unique_ptr<Codec> direction_;
  std::unique_ptr<const vectors::MagnitudeQuantizer> quantizer_;
  VectorBounds bounds_;
};

// ---- choosing the bits ------------------------------------------------------------

// Targets that every vector in [min_magnitude, max_magnitude] must meet
// (those that are set; at least one). Angles in degrees.
struct VectorTargets {
  std::optional<double> max_angle_deg;
  std::optional<double> max_rel_magnitude;
  std::optional<double> max_abs_error;
  std::optional<double> max_rel_error;
  double min_magnitude = 0, max_magnitude = 1;
  bool table_free_only = false;  // direction codecs without a table of codes
};

// The spec with the fewest total bits whose certified bounds meet every
// target (ties: the smaller direction error), the direction codec being the
// frontier's best at its bits (best_codec, 8 to 32 bits): a logarithmic
// scale when a relative target is set, else linear. nullopt when no spec
// meets them. The search takes each direction codec's float allowance as
// 1e-6 rad (more than any frontier codec's) rather than building the codec,
// so "fewest" is under that allowance; the chosen spec's own bounds are no
// larger. Throws std::invalid_argument for a target that
// is not a positive finite number, or a bad range (a relative target needs
// min_magnitude > 0). Builds no direction codec; builds the quantizers it
// tries (bins up to 2^20: milliseconds); thread-safe.
std::optional<VectorCodecSpec> fewest_bits_for_vectors(const VectorTargets& targets);

// |v| in double precision, the magnitude every vector call measures (the
// squares of float components are exact; the sum and the square root round).
// O(1); NaN or infinite for a NaN or infinite vector.
double vector_magnitude(Float3 v);

// The smallest and largest non-zero magnitude among the finite vectors of
// `in` (nullopt when there is none): the range a caller without a declared
// one can use. O(n).
std::optional<std::pair<double, double>> magnitude_range(std::span<const Float3> in);

}  // namespace normpack
