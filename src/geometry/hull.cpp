// Convex hulls through Qhull's reentrant C library (libqhull_r).
#include "normpack/research/hull.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <sstream>
#include <stdexcept>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace normpack {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

std::string read_all(std::FILE* f) {
  std::string text;
  std::rewind(f);
  char buffer[512];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) text.append(buffer, n);
  return text;
}

// Orders the vertices of a planar convex facet counter-clockwise about its
// outward normal. Qhull stores a merged facet's vertices as an unordered set.
void order_counter_clockwise(std::vector<std::uint32_t>& loop, const std::vector<Vec3>& points,
                             Vec3 outward) {
  Vec3 centre{};
  for (std::uint32_t i : loop) centre = centre + points[i];
  centre = (1.0 / static_cast<double>(loop.size())) * centre;
  const Vec3 u = normalized(points[loop[0]] - centre);
  const Vec3 w = cross(outward, u);
  std::vector<std::pair<double, std::uint32_t>> keyed;
  for (std::uint32_t i : loop) {
    const Vec3 d = points[i] - centre;
    keyed.emplace_back(std::atan2(dot(d, w), dot(d, u)), i);
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t k = 0; k < loop.size(); ++k) loop[k] = keyed[k].second;
}

}  // namespace

std::vector<std::vector<std::uint32_t>> convex_hull(const std::vector<Vec3>& points,
                                                    HullFacets facets) {
  if (points.size() < 4) throw std::runtime_error("convex hull needs at least 4 points");
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const Vec3& p : points) {
    coords.push_back(p.x);
    coords.push_back(p.y);
    coords.push_back(p.z);
  }
  std::unique_ptr<std::FILE, FileCloser> errors(std::tmpfile());
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, errors.get());
  char flags[32];
  std::snprintf(flags, sizeof flags, "qhull%s", facets == HullFacets::triangulated ? " Qt" : "");
  const int status = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False,
                                  flags, nullptr, errors.get());
  std::vector<std::vector<std::uint32_t>> result;
  if (status == 0) {
    facetT* facet;
    FORALLfacets {
      std::vector<std::uint32_t> loop;
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) loop.push_back(static_cast<std::uint32_t>(qh_pointid(qh, vertex->point)));
      const Vec3 outward{facet->normal[0], facet->normal[1], facet->normal[2]};
      order_counter_clockwise(loop, points, outward);
      result.push_back(std::move(loop));
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong, totlong;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (status != 0) {
    std::string message = errors ? read_all(errors.get()) : std::string();
    throw std::runtime_error("Qhull failed (exit " + std::to_string(status) + "): " + message);
  }
  return result;
}

Polyhedron hull_polyhedron(std::string name, const std::vector<Vec3>& unit_points) {
  for (std::size_t i = 0; i < unit_points.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (angle_between(unit_points[i], unit_points[j]) < 1e-9) {
        std::ostringstream why;
        why << name << ": point " << i << " duplicates point " << j;
        throw std::invalid_argument(why.str());
      }
  const auto loops = convex_hull(unit_points, HullFacets::triangulated);
  std::vector<bool> used(unit_points.size(), false);
  for (const auto& loop : loops)
    for (std::uint32_t i : loop) used[i] = true;
  for (std::size_t i = 0; i < used.size(); ++i)
    if (!used[i]) {
      std::ostringstream why;
      why << name << ": point " << i << " is not a vertex of the convex hull (the set is not in convex position)";
      throw std::invalid_argument(why.str());
    }
  Polyhedron p;
  p.name = std::move(name);
  p.vertices = unit_points;
  for (const auto& loop : loops) p.faces.push_back({loop[0], loop[1], loop[2]});
  return p;
}

}  // namespace normpack
