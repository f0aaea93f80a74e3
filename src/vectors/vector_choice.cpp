// fewest_bits_for_vectors: the direction bits and magnitude bits that meet
// the targets with the fewest bits in all.
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "normpack/frontier.hpp"
#include "normpack/vector_codec.hpp"
#include "vectors/magnitude_quantizer.hpp"

namespace normpack {
namespace {

void check_target(const std::optional<double>& t, const char* what) {
  if (t && !(std::isfinite(*t) && *t > 0))
    throw std::invalid_argument(std::string(what) + " must be a positive finite number, not " + std::to_string(*t));
}

bool meets(const VectorBounds& b, const VectorTargets& t) {
  if (t.max_angle_deg && !(b.max_angle <= radians(*t.max_angle_deg))) return false;
  if (t.max_abs_error && !(b.max_abs_error <= *t.max_abs_error)) return false;
  if (t.max_rel_magnitude && !(b.max_rel_magnitude && *b.max_rel_magnitude <= *t.max_rel_magnitude)) return false;
  if (t.max_rel_error && !(b.max_rel_error && *b.max_rel_error <= *t.max_rel_error)) return false;
  return true;
}

}  // namespace

std::optional<VectorCodecSpec> fewest_bits_for_vectors(const VectorTargets& t) {
  check_target(t.max_angle_deg, "the angle target");
  check_target(t.max_rel_magnitude, "the relative magnitude target");
  check_target(t.max_abs_error, "the absolute error target");
  check_target(t.max_rel_error, "the relative error target");
  if (!t.max_rel_magnitude && !t.max_abs_error && !t.max_rel_error)
    throw std::invalid_argument("a vector target needs a magnitude target too: a relative magnitude, an absolute "
                                "error or a relative error");
  const bool relative = t.max_rel_magnitude || t.max_rel_error;
  const MagnitudeScale scale = relative ? MagnitudeScale::logarithmic : MagnitudeScale::linear;
  if (relative && !(t.min_magnitude > 0))
    throw std::invalid_argument("a relative target needs a smallest magnitude above 0, not " +
                                std::to_string(t.min_magnitude));
  // Throws for a bad range, before any search.
  vectors::make_magnitude_quantizer(scale, 1, t.min_magnitude, t.max_magnitude, 0);

  std::map<unsigned, vectors::MagnitudeQuantizer> quantizers;  // built as the search needs them
  const auto quantizer = [&](unsigned k) -> const vectors::MagnitudeQuantizer& {
    auto it = quantizers.find(k);
    if (it == quantizers.end())
      it = quantizers.emplace(k, vectors::make_magnitude_quantizer(scale, k, t.min_magnitude, t.max_magnitude, 0))
               .first;
    return it->second;
  };
  std::optional<VectorCodecSpec> best;
  unsigned best_bits = kFrontierMaxBits + kMaxMagnitudeBits + 1;
  for (unsigned d = kFrontierMinBits; d <= kFrontierMaxBits && d + 1 <= best_bits; ++d) {
    const std::optional<CodecChoice> choice = best_codec(d, t.table_free_only);
    if (!choice) continue;
    const double theta = choice->error_bound + vectors::kSearchFloatAllowance;
    // Every bound is at least what the direction alone costs (the angle
    // theta; |v - v'| >= 2 sin(theta / 2) |v| where the magnitude is exact):
    // a direction that misses a target on its own needs no magnitude tried.
    const double chord = 2 * std::sin(std::min(theta, kPi) / 2);
    if ((t.max_angle_deg && theta > radians(*t.max_angle_deg)) || (t.max_rel_error && chord > *t.max_rel_error) ||
        (t.max_abs_error && chord * t.max_magnitude > *t.max_abs_error))
      continue;
    for (unsigned k = 1; k <= kMaxMagnitudeBits && d + k <= best_bits; ++k) {
      if (!meets(vectors::vector_bounds(theta, quantizer(k)), t)) continue;
      // Ties go to the larger d: the smaller direction error.
      VectorCodecSpec spec;
      spec.direction = choice->spec;
      spec.scale = scale;
      spec.magnitude_bits = k;
      spec.min_magnitude = t.min_magnitude;
      spec.max_magnitude = t.max_magnitude;
      best = spec;
      best_bits = d + k;
      break;
    }
  }
  return best;
}

}  // namespace normpack
