// The octahedral map (Meyer et al. 2010; Cigolle et al. 2014, "A Survey of
// Efficient Representations of Independent Unit Vectors", JCGT 3(2)) on a
// K-bit signed grid, shared by the "octahedral" and "octahedral-precise"
// methods.
//
// Code layout (K = floor(b/2) bits a component): the low K bits hold the
// first component X, the next K bits the second Y, each a K-bit two's
// complement integer in [-(2^(K-1) - 1), 2^(K-1) - 1], the snorm grid of
// meshoptimizer's meshopt_encodeFilterOct (at K = 16 the code is the first
// two int16 of its output, read as one little-endian uint32). The value
// -2^(K-1) is never produced: a code holding it is invalid, and so is any
// code at or above 2^(2K) (an odd b leaves its top bit unused).
// Decoding: (x, y) = (X, Y) / s with s = 2^(K-1) - 1, z = 1 - |x| - |y|
// (computed in integer grid units, exactly);
// where z < 0 the outer triangles fold back, x -= sign(x) (-z),
// y -= sign(y) (-z); then normalise.
// Distinct directions: 4 s^2 + 2 (the square's border folds onto itself in
// pairs and its four corners all land on -z).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "normpack/vec3.hpp"

namespace normpack::octahedral {

struct Grid {
  unsigned k;  // bits a component
  std::int32_t s;
  std::uint32_t mask;
  explicit Grid(unsigned bits)
      : k(bits / 2), s((std::int32_t{1} << (k - 1)) - 1), mask(static_cast<std::uint32_t>((std::uint64_t{1} << k) - 1)) {}

  std::int32_t field(std::uint32_t code, unsigned shift) const {
    const std::uint32_t f = (code >> shift) & mask;
    return (f >> (k - 1)) ? static_cast<std::int32_t>(f) - static_cast<std::int32_t>(mask) - 1
                          : static_cast<std::int32_t>(f);
  }
  std::uint32_t pack(std::int32_t x, std::int32_t y) const {
    return (static_cast<std::uint32_t>(x) & mask) | ((static_cast<std::uint32_t>(y) & mask) << k);
  }
  bool is_valid(std::uint32_t code) const {
    if (2 * k < 32 && (std::uint64_t{code} >> (2 * k))) return false;
    const std::int32_t x = field(code, 0), y = field(code, k);
    return x >= -s && y >= -s;
  }
  // The fold in exact integer grid units, so that the two codes of each
  // folded border point (and the four corners) give bit-identical directions.
  Vec3 direction(std::int32_t X, std::int32_t Y) const {
    const std::int64_t Z = std::int64_t{s} - std::abs(std::int64_t{X}) - std::abs(std::int64_t{Y});
    std::int64_t x = X, y = Y;
    if (Z < 0) {
      x -= x >= 0 ? -Z : Z;
      y -= y >= 0 ? -Z : Z;
    }
    return normalized(Vec3{static_cast<double>(x), static_cast<double>(y), static_cast<double>(Z)});
  }
  Vec3 direction(std::uint32_t code) const { return direction(field(code, 0), field(code, k)); }
  std::uint64_t unique() const { return 4ull * static_cast<std::uint64_t>(s) * static_cast<std::uint64_t>(s) + 2; }
};

// The unit vector's position (fx, fy) in [-1, 1]^2 on the unfolded octahedron.
inline void project(Vec3 n, double& fx, double& fy) {
  const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  const double x = n.x / l1, y = n.y / l1;
  if (n.z >= 0) {
    fx = x, fy = y;
  } else {
    fx = (1 - std::abs(y)) * (x >= 0 ? 1.0 : -1.0);
    fy = (1 - std::abs(x)) * (y >= 0 ? 1.0 : -1.0);
  }
}

}  // namespace normpack::octahedral
