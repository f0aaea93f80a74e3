// The six faces of the cube as used by the Cube (Ahn et al.) and BIFS
// methods: face 2k + s holds the directions whose largest component (in
// magnitude; ties go to the lower axis) is axis k, with sign + (s = 0) or
// - (s = 1). On face (k, s) the two face coordinates are the next two
// components, in cyclic order, divided by the largest: (n[k+1], n[k+2]) / |n[k]|,
// each in [-1, 1].
#pragma once

#include <cmath>
#include <cstdint>

#include "normpack/vec3.hpp"

namespace normpack::cube_faces {

inline double component(Vec3 v, int k) { return k == 0 ? v.x : k == 1 ? v.y : v.z; }

struct FacePoint {
  std::uint32_t face;
  double u, v;  // in [-1, 1]
};

inline FacePoint to_face(Vec3 n) {
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  const int k = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
  const double m = component(n, k);
  const double inv = 1.0 / std::abs(m);
  return {static_cast<std::uint32_t>(2 * k + (m < 0 ? 1 : 0)), component(n, (k + 1) % 3) * inv,
          component(n, (k + 2) % 3) * inv};
}

// The unit direction of face point (u, v).
inline Vec3 from_face(std::uint32_t face, double u, double v) {
  const int k = static_cast<int>(face / 2);
  const double s = (face & 1) ? -1.0 : 1.0;
  double c[3];
  c[k] = s;
  c[(k + 1) % 3] = u;
  c[(k + 2) % 3] = v;
  return normalized(Vec3{c[0], c[1], c[2]});
}

}  // namespace normpack::cube_faces
