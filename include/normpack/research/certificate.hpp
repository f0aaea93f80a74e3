// Certificates of refined polyhedra: the bound, and the two facts that make
// the paper's encoders nearest-vertex (Theorem 3): convexity (Lemma 1) and
// acute faces.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "normpack/research/bounds.hpp"
#include "normpack/research/polyhedron.hpp"

namespace normpack {

struct Certificate {
  double error_bound = 0;  // radians, max spherical circumradius over all faces, certified
  bool all_acute = true;    // every planar face has three angles below 90 degrees
  bool convex = true;       // every edge is convex (no fold outward)
  std::uint64_t faces = 0;  // faces visited
  // certify_barycentric*: the base face (index into canonical_faces(base))
  // whose lattice triangles hold the largest circumradius, the lowest such
  // index on ties; kNoFace elsewhere. Lets a caller re-certify that face alone
  // (certify_barycentric_faces) and find the very same bound.
  static constexpr std::uint32_t kNoFace = UINT32_MAX;
  std::uint32_t worst_face = kNoFace;
  bool nearest() const { return all_acute && convex; }
};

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
// worst_face gives its error_bound exactly, and any other face gives at most it.
// O(|faces| d^2) time; parallel. Throws std::invalid_argument for d = 0 or a
// face index out of range.
Certificate certify_barycentric_faces(const Polyhedron& base, std::uint32_t d, std::span<const std::uint32_t> faces);

}  // namespace normpack
