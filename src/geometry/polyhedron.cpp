// Triangulation through centroids, face normals and angles, validation.
#include "normpack/research/polyhedron.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

namespace normpack {

Vec3 face_normal(Vec3 a, Vec3 b, Vec3 c) { return normalized(cross(b - a, c - a)); }

Vec3 face_normal(const Polyhedron& p, std::size_t face) {
  const Triangle& t = p.faces[face];
  return face_normal(p.vertices[t[0]], p.vertices[t[1]], p.vertices[t[2]]);
}

double spherical_circumradius(Vec3 a, Vec3 b, Vec3 c) {
  Vec3 n = face_normal(a, b, c);
  if (dot(n, a + b + c) < 0) n = -n;  // either orientation: the cap is on the vertices' side
  return std::max({angle_between(n, a), angle_between(n, b), angle_between(n, c)});
}

double max_spherical_circumradius(const Polyhedron& p) {
  double worst = 0;
  for (const Triangle& t : p.faces)
    worst = std::max(worst, spherical_circumradius(p.vertices[t[0]], p.vertices[t[1]],
                                                   p.vertices[t[2]]));
  return worst;
}

namespace {

// Angle at vertex a of the spherical triangle abc: between the great-circle
// planes through (a, b) and (a, c).
double spherical_angle_at(Vec3 a, Vec3 b, Vec3 c) {
  return angle_between(cross(a, b), cross(a, c));
}

double planar_angle_at(Vec3 a, Vec3 b, Vec3 c) { return angle_between(b - a, c - a); }

}  // namespace

double max_spherical_angle(const Polyhedron& p) {
  double worst = 0;
  for (const Triangle& t : p.faces) {
    const Vec3 a = p.vertices[t[0]], b = p.vertices[t[1]], c = p.vertices[t[2]];
    worst = std::max({worst, spherical_angle_at(a, b, c), spherical_angle_at(b, c, a),
                      spherical_angle_at(c, a, b)});
  }
  return worst;
}

double max_planar_angle(const Polyhedron& p) {
  double worst = 0;
  for (const Triangle& t : p.faces) {
    const Vec3 a = p.vertices[t[0]], b = p.vertices[t[1]], c = p.vertices[t[2]];
    worst = std::max({worst, planar_angle_at(a, b, c), planar_angle_at(b, c, a),
                      planar_angle_at(c, a, b)});
  }
  return worst;
}

Polyhedron triangulate_polygons(std::string name, const std::vector<Vec3>& points,
                                const std::vector<std::vector<std::uint32_t>>& polygons) {
  Polyhedron p;
  p.name = std::move(name);
  p.vertices = points;
  for (const auto& poly : polygons) {
    if (poly.size() < 3) throw std::invalid_argument(p.name + ": polygon with fewer than 3 vertices");
    for (std::uint32_t i : poly)
      if (i >= points.size()) throw std::invalid_argument(p.name + ": polygon vertex index out of range");
    if (poly.size() == 3) {
      p.faces.push_back({poly[0], poly[1], poly[2]});
      continue;
    }
    Vec3 centroid{};
    for (std::uint32_t i : poly) centroid = centroid + points[i];
    centroid = (1.0 / static_cast<double>(poly.size())) * centroid;
    const auto c = static_cast<std::uint32_t>(p.vertices.size());
    p.vertices.push_back(centroid);
    for (std::size_t k = 0; k < poly.size(); ++k)
      p.faces.push_back({poly[k], poly[(k + 1) % poly.size()], c});
  }
  for (Vec3& v : p.vertices) {
    const double len = norm(v);
    if (!(len > 0) || !std::isfinite(len)) throw std::invalid_argument(p.name + ": vertex at the origin");
    v = (1.0 / len) * v;
  }
  for (Triangle& t : p.faces) {
    const Vec3 a = p.vertices[t[0]], b = p.vertices[t[1]], c = p.vertices[t[2]];
    if (triple(a, b, c) < 0) std::swap(t[1], t[2]);
  }
  return p;
}

std::optional<std::string> validate(const Polyhedron& p) {
  std::ostringstream why;
  for (std::size_t i = 0; i < p.vertices.size(); ++i) {
    const double len = norm(p.vertices[i]);
    if (!(std::abs(len - 1) <= 1e-12)) {
      why << "vertex " << i << " has length " << len << ", not 1";
      return why.str();
    }
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (std::size_t f = 0; f < p.faces.size(); ++f) {
    const Triangle& t = p.faces[f];
    for (std::uint32_t i : t)
      if (i >= p.vertices.size()) {
        why << "face " << f << " names vertex " << i << ", but there are " << p.vertices.size();
        return why.str();
      }
    const Vec3 a = p.vertices[t[0]], b = p.vertices[t[1]], c = p.vertices[t[2]];
    if (!(triple(a, b, c) > 0)) {
      why << "face " << f << " (" << t[0] << ' ' << t[1] << ' ' << t[2]
          << ") is degenerate or faces inward";
      return why.str();
    }
    for (int k = 0; k < 3; ++k) {
      auto& count = directed[{t[k], t[(k + 1) % 3]}];
      if (++count > 1) {
        why << "edge " << t[k] << "->" << t[(k + 1) % 3] << " is used twice in the same direction";
        return why.str();
      }
    }
  }
  for (const auto& [edge, count] : directed)
    if (!directed.contains({edge.second, edge.first})) {
      why << "edge " << edge.first << "-" << edge.second << " has only one face: the surface is not closed";
      return why.str();
    }
  if (2 * p.vertices.size() != p.faces.size() + 4) {
    why << "Euler's relation V = F/2 + 2 fails: V = " << p.vertices.size() << ", F = " << p.faces.size();
    return why.str();
  }
  return std::nullopt;
}

}  // namespace normpack
