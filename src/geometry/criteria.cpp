// The paper's section 4.4 criteria, each with the first place it fails.
#include "normpack/research/criteria.hpp"

#include <map>
#include <sstream>

#include "geometry/convexity.hpp"
#include "normpack/research/refine.hpp"

namespace normpack {

bool CriteriaReport::all_passed() const {
  for (const auto& v : verdicts)
    if (!v.passed) return false;
  return true;
}

std::optional<std::string> find_concave_edge(const std::vector<Vec3>& vertices,
                                             const std::vector<Triangle>& faces) {
  // directed edge (a, b) -> (face, vertex opposite the edge)
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<std::size_t, std::uint32_t>> opposite;
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k)
      opposite[{faces[f][k], faces[f][(k + 1) % 3]}] = {f, faces[f][(k + 2) % 3]};
  for (const auto& [edge, info] : opposite) {
    const auto twin = opposite.find({edge.second, edge.first});
    if (twin == opposite.end()) continue;  // not closed: validate() reports that
    const Triangle& t = faces[info.first];
    const Vec3 far = vertices[twin->second.second];
    if (!on_or_below_plane(vertices[t[0]], vertices[t[1]], vertices[t[2]], far)) {
      const Vec3 n = face_normal(vertices[t[0]], vertices[t[1]], vertices[t[2]]);
      const double height = dot(n, far - vertices[edge.first]);
      std::ostringstream why;
      why << "edge " << edge.first << "-" << edge.second << ": vertex " << twin->second.second << " of face "
          << twin->second.first << " lies " << height << " above the plane of face " << info.first;
      return why.str();
    }
  }
  return std::nullopt;
}

std::optional<std::string> find_non_acute_face(const std::vector<Vec3>& vertices,
                                               const std::vector<Triangle>& faces) {
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = vertices[faces[f][k]], b = vertices[faces[f][(k + 1) % 3]], c = vertices[faces[f][(k + 2) % 3]];
      if (!(dot(b - a, c - a) > 0)) {
        std::ostringstream why;
        why << "face " << f << " has an angle of " << degrees(angle_between(b - a, c - a))
            << " degrees at vertex " << faces[f][k];
        return why.str();
      }
    }
  return std::nullopt;
}

CriteriaReport check_criteria(const Polyhedron& p) {
  CriteriaReport report;
  auto add = [&](const char* name, const std::optional<std::string>& failure) {
    report.verdicts.push_back({name, !failure.has_value(), failure.value_or("")});
  };
  add("convex", find_concave_edge(p.vertices, p.faces));
  add("acute", find_non_acute_face(p.vertices, p.faces));
  add("at-most-256-faces",
      p.faces.size() <= 256 ? std::nullopt
                            : std::optional<std::string>(std::to_string(p.faces.size()) + " faces"));

  const SubdivisionMesh sub = subdivide(p, 3);
  const Polyhedron bary = barycentric_mesh(p, 15);
  std::optional<std::string> refined_convex = find_concave_edge(sub.vertices, sub.faces.back());
  if (refined_convex) refined_convex = "subdivision level 3: " + *refined_convex;
  else if (auto b = find_concave_edge(bary.vertices, bary.faces)) refined_convex = "barycentric d=15: " + *b;
  add("convex-when-refined", refined_convex);
  std::optional<std::string> refined_acute = find_non_acute_face(sub.vertices, sub.faces.back());
  if (refined_acute) refined_acute = "subdivision level 3: " + *refined_acute;
  else if (auto b = find_non_acute_face(bary.vertices, bary.faces)) refined_acute = "barycentric d=15: " + *b;
  add("refined-faces-acute", refined_acute);
  report.max_spherical_angle_deg = degrees(max_spherical_angle(p));
  return report;
}

}  // namespace normpack
