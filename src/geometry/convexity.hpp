// The one convexity test of normpack, with its one tolerance: the criteria
// (find_concave_edge) and every certificate (src/bounds/) decide whether an
// edge folds outward with it.
#pragma once

#include "normpack/vec3.hpp"

namespace normpack {

// A point may lie above a plane by kConvexityTolerance times its squared
// distance from the plane's point and still count as on or below it. A
// genuine fold of a triangulated sphere rises by about the squared edge
// length, while rounding moves a computed height by about 1e-16 of the
// distance: the tolerance sits between the two for faces from the base
// polyhedra down to the 1e-5 rad faces of 32-bit budgets.
inline constexpr double kConvexityTolerance = 1e-12;

// The plane through `point` with outward normal `normal` (any length), with
// its tolerance computed once for the several far vertices tested against it.
class OutwardPlane {
 public:
  OutwardPlane(Vec3 point, Vec3 normal) : point_(point), normal_(normal), scale_(kConvexityTolerance * norm(normal)) {}

  // True when `far` lies on or below the plane, within the tolerance; false
  // for a NaN far vertex.
  bool has_on_or_below(Vec3 far) const {
    const Vec3 d = far - point_;
    return dot(normal_, d) <= scale_ * dot(d, d);
  }

 private:
  Vec3 point_, normal_;
  double scale_;
};

// True when `far` lies on or below the plane of the triangle abc, which runs
// counter-clockwise seen from outside.
inline bool on_or_below_plane(Vec3 a, Vec3 b, Vec3 c, Vec3 far) {
  return OutwardPlane(a, cross(b - a, c - a)).has_on_or_below(far);
}

}  // namespace normpack
