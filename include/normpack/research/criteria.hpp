// The paper's five criteria for a usable base polyhedron (section 4.4).
#pragma once

#include <string>
#include <vector>

#include "normpack/research/polyhedron.hpp"

namespace normpack {

struct CriterionVerdict {
  std::string name;    // "convex", "acute", "at-most-256-faces", ...
  bool passed = false;
  std::string where;   // empty when passed; else the first failing place
};

struct CriteriaReport {
  std::vector<CriterionVerdict> verdicts;  // the five criteria, in the paper's order
  double max_spherical_angle_deg = 0;      // the paper's heuristic for 4 and 5
  bool all_passed() const;
};

// Checks, in order: 1 convex, 2 acute faces, 3 at most 256 faces, 4 convex
// when refined, 5 refined faces acute. Criteria 4 and 5 are checked on real
// refinements: subdivision to level 3 and barycentric with d = 15 (both
// methods must pass). Cost: O(64 F) triangles.
CriteriaReport check_criteria(const Polyhedron& p);

// Local convexity of a closed triangulated surface around the origin: for
// every edge, the far vertex of each neighbouring face lies on or below the
// other face's plane, within 1e-12 of its squared distance from the plane (the
// test of every certificate, src/geometry/convexity.hpp). Returns the first
// edge that folds outward, as text, or nullopt when convex.
std::optional<std::string> find_concave_edge(const std::vector<Vec3>& vertices,
                                             const std::vector<Triangle>& faces);

// First face with an angle of 90 degrees or more, as text, or nullopt.
std::optional<std::string> find_non_acute_face(const std::vector<Vec3>& vertices,
                                               const std::vector<Triangle>& faces);

}  // namespace normpack
