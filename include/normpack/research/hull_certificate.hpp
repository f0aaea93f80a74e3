// Hull certification of any codec: the paper's Table 3 procedure
// (section 5). Decode every valid code, merge exact duplicate directions,
// build the triangulated convex hull with Qhull, and apply Theorem 1: the
// largest angle between a hull facet's outward normal and its vertices is
// the worst error of a NEAREST-point quantizer onto those directions.
//
// What this certifies: the code set. A method whose own encoder is not
// nearest-point (most of Table 3's) can do worse; normpack table3 measures
// by how much.
#pragma once

#include <cstdint>
#include <vector>

#include "normpack/codec.hpp"
#include "normpack/vec3.hpp"

namespace normpack {

struct HullCertificate {
  std::uint64_t codes = 0;        // codes visited (2^bits)
  std::uint64_t valid_codes = 0;  // of which is_valid
  std::uint64_t unique = 0;       // distinct decoded directions (exact bits)
  std::uint64_t facets = 0;       // triangles of the hull
  std::uint64_t hull_vertices = 0;  // directions that are hull vertices (Qhull may
                                    // leave a point within its tolerance of a facet out)
  // True when the origin is strictly inside the hull (every facet plane
  // passes on the far side of it). When false, some direction has no hull
  // facet in front of it and the bound is meaningless: error_bound is then pi.
  bool origin_inside = true;
  double error_bound = 0;  // radians, Theorem 1 over all facets, rounded up by 1e-12 relative
};

// Largest budget certify_codec accepts: 2^24 directions take Qhull about
// 10 GB and a few minutes; above that the hull does not fit in memory.
constexpr unsigned kMaxHullBits = 24;

// Certifies the set of directions of every valid code of `codec`.
// Throws std::invalid_argument above kMaxHullBits, std::runtime_error when
// Qhull fails (fewer than 4 distinct directions, or all coplanar).
// O(2^bits log 2^bits) time; decoding is parallel.
HullCertificate certify_codec(const Codec& codec);

// The same for an explicit set of unit directions (duplicates merged first).
HullCertificate certify_directions(std::vector<Vec3> directions);

// Theorem 1 over a triangulated hull: `facets` are the triangles of
// convex_hull(points, HullFacets::triangulated) (hull.hpp). The certified
// largest circumradius of the facets (degenerate slivers of Qhull's
// triangulation skipped), and whether the origin lies strictly inside (every
// facet plane on the far side of it; the bound means nothing otherwise).
// O(facets); parallel.
struct HullFacetBound {
  double error_bound = 0;  // radians, certified
  bool origin_inside = true;
};
HullFacetBound hull_facet_bound(const std::vector<Vec3>& points, const std::vector<std::vector<std::uint32_t>>& facets);

}  // namespace normpack
