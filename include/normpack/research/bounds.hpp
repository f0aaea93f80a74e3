// The certified error bound of a polyhedron and of its refinements: the
// paper's Theorems 1 and 2 (section 3) and the rounding allowance that makes
// a computed bound safe to certify.
//
// Theorem 1: quantizing a unit vector to the nearest vertex of a convex
// polyhedron P with unit vertices errs by at most eps_max(P), the largest
// angle between a face's unit normal and that face's vertices (its spherical
// circumradius). Theorem 2: the face containing a vector's ray names a vertex
// no farther than that bound. The refined polyhedra (refine.hpp) are bounded
// here without being built; certificate.hpp adds the acuteness and convexity
// that make the paper's encoders nearest-vertex.
#pragma once

#include <cstdint>

#include "normpack/research/polyhedron.hpp"

namespace normpack {

// eps_max(P) in radians (Theorems 1 and 2): max over faces f and vertices v of
// f of angle(n_f, v). Exact up to double rounding, not rounded up. O(F).
double error_bound(const Polyhedron& p);

// eps_max of the level-`level` subdivision refinement (radians, certified:
// rounded up by certified_radius), by visiting every leaf triangle without
// storing the mesh: O(4^level F) time, O(level) memory per thread. Uses every
// core. Throws std::invalid_argument for a negative level.
double subdivision_error_bound(const Polyhedron& base, int level);

// eps_max of the frequency-d barycentric refinement (radians, certified),
// visiting all F d^2 triangles. O(F d^2) time, O(d^2) memory per thread; uses
// every core. Throws std::invalid_argument for d = 0.
double barycentric_error_bound(const Polyhedron& base, std::uint32_t d);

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

}  // namespace normpack
