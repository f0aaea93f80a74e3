// Certificates of refined polyhedra: the bound, and the two facts that make
// the paper's encoders nearest-vertex (Theorem 3): convexity (Lemma 1) and
// acute faces.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "normpack/research/polyhedron.hpp"

namespace normpack {

struct Certificate {
  double eps_max = 0;            // radians, max spherical circumradius over all faces
  bool all_acute = true;         // every planar face has three angles below 90 degrees
  bool convex = true;            // every edge is convex (no fold outward)
  std::uint64_t faces = 0;       // faces visited
  // certify_barycentric*: the base face (index into canonical_faces(base))
  // whose lattice triangles hold the largest circumradius, the lowest such
  // index on ties; kNoFace elsewhere. Lets a caller re-certify that face alone
  // (certify_barycentric_faces) and find the very same bound.
  static constexpr std::uint32_t kNoFace = UINT32_MAX;
  std::uint32_t worst_face = kNoFace;
  bool nearest() const { return all_acute && convex; }
};

// Spherical circumradius of triangle abc, from its planar circumradius r =
// |ab||bc||ca| / (4 area) = sin(R): no trigonometry per triangle, relative
// precision about 1e-15 even for triangles of 1e-5 rad.
// Returns sin^2(R), so callers can take the max before one asin.
double sin2_circumradius(Vec3 a, Vec3 b, Vec3 c);

// A computed circumradius (radians) rounded up so that neither the rounding of
// its computation (relative 1e-15) nor the vertices' own deviation from unit
// length (2e-16, which tilts a face plane by about 2e-16 / R) can make a bound
// too small: computed (1 + 1e-12) + 1e-15 + 1e-15 / computed.
double certified_radius(double computed);

// certified_radius of the angle whose sin^2 is s2.
double certified_angle_from_sin2(double s2);

// Certifies an explicit triangulated closed surface. O(F + V + sum of squared
// vertex degrees) time, O(F / 8 + V) extra memory; the face pass is parallel.
Certificate certify_mesh(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces);

// Certifies the barycentric refinement of frequency d without building it:
// every one of the F d^2 lattice triangles is visited (bound, acuteness,
// convexity of every lattice edge inside a face and along the base edges).
// O(F d^2) time, O(d^2) memory per thread; parallel.
Certificate certify_barycentric(const Polyhedron& base, std::uint32_t d);

// The part of certify_barycentric(base, d) that lies inside the listed base
// faces: their lattice triangles (bound, acuteness) and the lattice edges
// inside them (convexity), but not the edges along base edges. The bound is
// the largest circumradius of those triangles, bit for bit the one the full
// certificate computes for them, so re-certifying the full certificate's
// worst_face gives its eps_max exactly, and any other face gives at most it.
// O(|faces| d^2) time; parallel. Throws std::invalid_argument for d = 0 or a
// face index out of range.
Certificate certify_barycentric_faces(const Polyhedron& base, std::uint32_t d, std::span<const std::uint32_t> faces);

}  // namespace normpack
