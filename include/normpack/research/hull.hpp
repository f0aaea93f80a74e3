// Convex hulls through Qhull (Barber, Dobkin and Huhdanpaa 1996), the tool
// the paper used for its spherical coverings and its Table 3.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "normpack/research/polyhedron.hpp"

namespace normpack {

enum class HullFacets {
  merged,       // coplanar facets merged into polygons (for the classic solids)
  triangulated  // every facet a triangle (for point sets in general position)
};

// Facets of the convex hull of `points` (at least 4, not coplanar), each a
// counter-clockwise loop of point indices seen from outside. Points that are
// not hull vertices appear in no facet. Throws std::runtime_error with Qhull's
// message on failure. O(n log n).
std::vector<std::vector<std::uint32_t>> convex_hull(const std::vector<Vec3>& points,
                                                    HullFacets facets);

// The triangulated convex hull of unit vectors, as a Polyhedron with the
// points as its vertices, in their order. Throws std::invalid_argument when a
// point is not a hull vertex (the set is not in convex position) or is a
// duplicate, naming the point.
Polyhedron hull_polyhedron(std::string name, const std::vector<Vec3>& unit_points);

}  // namespace normpack
