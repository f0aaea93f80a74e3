// The direction grid's list builders (find_face.hpp).
#include "codecs/common/find_face.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace normpack {

double distance_to_arc(Vec3 p, Vec3 a, Vec3 b) {
  const Vec3 n = normalized(cross(a, b));
  const Vec3 proj = p - dot(p, n) * n;  // p's projection on the arc's plane
  if (dot(cross(a, proj), n) >= 0 && dot(cross(proj, b), n) >= 0 && dot(proj, a + b) > 0)
    return std::asin(std::min(1.0, std::abs(dot(p, n))));
  return std::min(angle_between(p, a), angle_between(p, b));
}

double distance_to_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  if (dot(cross(b, c), p) >= 0 && dot(cross(c, a), p) >= 0 && dot(cross(a, b), p) >= 0) return 0;
  return std::min({distance_to_arc(p, a, b), distance_to_arc(p, b, c), distance_to_arc(p, c, a)});
}

CellLists build_face_lists(const CubeGrid& grid, const Polyhedron& p) {
  // Each face's cap: about the mean of its vertices, out to the farthest.
  // Within 90 degrees of a direction lies a convex cone, so the cap holds the
  // whole spherical triangle when it holds its vertices; a face whose cap
  // centre is farther from a cell's centre than the two radii together is
  // then farther than the cell's radius, and one dot product rejects it, so
  // only the few faces near a cell reach distance_to_triangle (the lists are
  // the exhaustive test's: the rejection's margin, 1e-12 on a cosine, is far
  // above its rounding, and only makes it more cautious).
  struct Cap {
    Vec3 center;
    double cos_r, sin_r;  // of its radius; cos_r = -2 where it is 90 degrees or more (never rejected)
  };
  std::vector<Cap> caps;
  for (const Triangle& t : p.faces) {
    const Vec3 a = p.vertices[t[0]], b = p.vertices[t[1]], c = p.vertices[t[2]];
    const Vec3 m = normalized(a + b + c);
    const double r = std::max({angle_between(m, a), angle_between(m, b), angle_between(m, c)}) + CubeGrid::kAngleMargin;
    caps.push_back(r < 0.5 * std::numbers::pi ? Cap{m, std::cos(r), std::sin(r)} : Cap{m, -2, 0});
  }
  CellLists lists;
  lists.offsets.reserve(grid.cells() + 1);
  lists.offsets.push_back(0);
  for (std::uint32_t cell = 0; cell < grid.cells(); ++cell) {
    const CubeGrid::Shape s = grid.shape(cell);
    const double cos_s = std::cos(s.radius), sin_s = std::sin(s.radius);
    for (std::uint32_t f = 0; f < p.faces.size(); ++f) {
      const Cap& cap = caps[f];
      // cos(r + s.radius), both under 90 degrees
      if (cap.cos_r > -2 && s.radius < 0.5 * std::numbers::pi &&
          dot(s.center, cap.center) < cap.cos_r * cos_s - cap.sin_r * sin_s - 1e-12)
        continue;
      const Triangle& t = p.faces[f];
      if (distance_to_triangle(s.center, p.vertices[t[0]], p.vertices[t[1]], p.vertices[t[2]]) <= s.radius)
        lists.items.push_back(f);
    }
    lists.offsets.push_back(static_cast<std::uint32_t>(lists.items.size()));
  }
  return lists;
}

}  // namespace normpack
