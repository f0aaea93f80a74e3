// Spherical coverings: the covering radius of a point set, Fejes Toth's lower
// bound on it, and an optimizer that searches for N points with a small
// covering radius (normpack's own 65- and 130-point base polyhedra were made
// with it; see docs/coverings.md).
//
// The covering radius of a set X of unit vectors is the largest angle from
// any direction on the sphere to its nearest point of X: the radius of the
// largest empty spherical cap. When X is not inside a closed hemisphere the
// farthest directions are the circumcentres of the faces of X's convex hull
// (the Delaunay triangles), so it equals error_bound(hull of X) (bounds.hpp), the
// paper's eps_max of the unrefined base polyhedron.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "normpack/vec3.hpp"

namespace normpack {

// Covering radius (radians) of `points` (at least 4, distinct unit vectors,
// not all in one closed hemisphere), through their Qhull convex hull: the
// largest spherical circumradius of a hull triangle. Throws
// std::invalid_argument when the points are too few, duplicated, or leave a
// hemisphere empty (the hull does not surround the origin). O(n log n).
double covering_radius(const std::vector<Vec3>& points);

// Fejes Toth's lower bound (radians) on the covering radius of any n >= 3
// points: cos R <= cot(w) / sqrt(3), w = n pi / (6 (n - 2)). Exact for n = 3
// (90 degrees), 4, 6 and 12 (tetrahedron, octahedron, icosahedron). Throws
// std::invalid_argument for n < 3.
double fejes_toth_bound(std::uint64_t n);

// How far the points are from having four on one circle: the least distance
// by which a point lies below the plane of a hull face it is not a vertex of
// (0 or less: not in general position, and the triangulation of that circle
// is Qhull's choice rather than the points'). Same preconditions as
// covering_radius. O(F n).
double general_position_margin(const std::vector<Vec3>& points);

// The most threads CoveringOptions::threads may ask for.
inline constexpr unsigned kMaxCoveringThreads = 4096;

struct CoveringOptions {
  std::uint64_t seed = 1;       // every random choice derives from it
  unsigned restarts = 4;        // independent starts; restart 0 is the spherical Fibonacci set
  unsigned hops = 6;            // perturb-and-reoptimize rounds per restart (basin hopping)
  unsigned iterations = 1500;   // hull evaluations allowed to one local descent
  double seconds = 0;           // wall-clock budget for the whole run, 0 = none (see below)
  unsigned threads = 0;         // restarts run in parallel on this many threads (at most kMaxCoveringThreads), 0 = TBB's default
};

struct CoveringResult {
  std::vector<Vec3> points;     // the best set found, unit vectors
  double radius = 0;            // its covering_radius(), radians
  unsigned best_restart = 0;    // which restart found it
  unsigned restarts_run = 0;    // restarts finished (fewer than asked when `seconds` ran out)
  std::uint64_t hulls = 0;      // convex hulls built, all restarts together
};

// Searches for n >= 4 points with a small covering radius (minimax: the
// largest empty cap as small as possible). Algorithm and sources: the top of
// src/geometry/covering.cpp. Deterministic for a given (n, seed, restarts, hops,
// iterations) whatever the thread count: restarts are independent and the
// best is chosen by (radius, restart index). A time budget makes the result
// depend on the machine: restarts and hops not begun when it runs out are
// skipped. Throws std::invalid_argument for n < 4. Cost: about
// restarts * (hops + 1) * iterations hulls of n points.
CoveringResult optimize_covering(std::size_t n, const CoveringOptions& options = {});

// The spherical Fibonacci set of n points (the usual golden-angle spiral,
// z_i = 1 - (2i + 1)/n): a well-spread deterministic start.
std::vector<Vec3> spherical_fibonacci(std::size_t n);

}  // namespace normpack
