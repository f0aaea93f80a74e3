// The measured worst error of a codec's own encoder: what a certified
// code-set bound (hull_certificate.hpp) cannot say for an encoder that is
// not nearest-point.
#pragma once

#include <cstdint>

#include "normpack/codec.hpp"

namespace normpack {

struct EncoderError {
  double max_random = 0;       // radians, over the random inputs
  double max_adversarial = 0;  // radians, over the adversarial inputs
  std::uint64_t random_inputs = 0, adversarial_inputs = 0;
  double max() const { return max_random > max_adversarial ? max_random : max_adversarial; }
};

// Encodes `random_count` uniform random unit vectors (deterministic in
// `seed`) and, when `adversarial`, these hard cases: the 26 axis, edge and
// corner directions of the cube; every valid code's direction (for budgets
// up to 20 bits; a sample above) moved by 1 to 4 ulps in each component;
// points on the cube's and the octahedron's edges (|x| = |y|, and z = 0) and
// 1e-12 either side of them; points within 1e-9 of the poles. The error is
// the angle between the double-precision unit input and the exact direction
// of its code. Uses every core (TBB).
EncoderError measure_encoder_error(const Codec& codec, std::uint64_t random_count, std::uint64_t seed = 1,
                                   bool adversarial = true);

}  // namespace normpack
