// Acceptance tests of the base polyhedra: the catalogue (every entry sound,
// with the face and vertex counts its polygons imply), the triangulation of
// polygons and validate() on broken polyhedra. The criteria and the covering
// point files: test_criteria.cpp, test_points_file.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/criteria.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/polyhedron.hpp"
#include "normpack/research/solids.hpp"
#include "test_support.hpp"

using namespace normpack;
using normpack_test::invalid_argument_message;

namespace {

// ---- the solids' face structure, from the literature ------------------------
//
// Each solid: its vertex count before triangulation and its polygons as
// (sides, how many). A polygon with n > 3 sides becomes n triangles and one
// new (centroid) vertex, so the expected triangulated counts are
//   F = sum(count * (n == 3 ? 1 : n)),  V = V0 + sum(count for n > 3).
struct FaceStructure {
  const char* name;
  std::size_t v0;
  std::vector<std::pair<std::size_t, std::size_t>> polygons;  // (sides, count)
};

const std::vector<FaceStructure>& solids_structure() {
  static const std::vector<FaceStructure> s{
      // Platonic
      {"tetrahedron", 4, {{3, 4}}},
      {"cube", 8, {{4, 6}}},
      {"octahedron", 6, {{3, 8}}},
      {"dodecahedron", 20, {{5, 12}}},
      {"icosahedron", 12, {{3, 20}}},
      // Archimedean
      {"truncated-tetrahedron", 12, {{3, 4}, {6, 4}}},
      {"cuboctahedron", 12, {{3, 8}, {4, 6}}},
      {"truncated-cube", 24, {{3, 8}, {8, 6}}},
      {"truncated-octahedron", 24, {{4, 6}, {6, 8}}},
      {"rhombicuboctahedron", 24, {{3, 8}, {4, 18}}},
      {"truncated-cuboctahedron", 48, {{4, 12}, {6, 8}, {8, 6}}},
      {"snub-cube", 24, {{3, 32}, {4, 6}}},
      {"icosidodecahedron", 30, {{3, 20}, {5, 12}}},
      {"truncated-dodecahedron", 60, {{3, 20}, {10, 12}}},
      {"truncated-icosahedron", 60, {{5, 12}, {6, 20}}},
      {"rhombicosidodecahedron", 60, {{3, 20}, {4, 30}, {5, 12}}},
      {"truncated-icosidodecahedron", 120, {{4, 30}, {6, 20}, {10, 12}}},
      {"snub-dodecahedron", 60, {{3, 80}, {5, 12}}},
      // Catalan: the duals (faces = the Archimedean solid's vertices, with as
      // many sides as that vertex's degree; vertices = its faces).
      {"triakis-tetrahedron", 8, {{3, 12}}},
      {"rhombic-dodecahedron", 14, {{4, 12}}},
      {"triakis-octahedron", 14, {{3, 24}}},
      {"tetrakis-hexahedron", 14, {{3, 24}}},
      {"deltoidal-icositetrahedron", 26, {{4, 24}}},
      {"disdyakis-dodecahedron", 26, {{3, 48}}},
      {"pentagonal-icositetrahedron", 38, {{5, 24}}},
      {"rhombic-triacontahedron", 32, {{4, 30}}},
      {"triakis-icosahedron", 32, {{3, 60}}},
      {"pentakis-dodecahedron", 32, {{3, 60}}},
      {"deltoidal-hexecontahedron", 62, {{4, 60}}},
      {"disdyakis-triacontahedron", 62, {{3, 120}}},
      {"pentagonal-hexecontahedron", 92, {{5, 60}}},
  };
  return s;
}

std::pair<std::size_t, std::size_t> expected_counts(const FaceStructure& s) {
  std::size_t f = 0, v = s.v0;
  for (auto [sides, count] : s.polygons) {
    f += count * (sides == 3 ? 1 : sides);
    if (sides > 3) v += count;
  }
  return {f, v};
}

// The largest height of any vertex above any face plane (positive = a vertex
// outside the face's plane: not convex), over all (face, vertex) pairs.
double max_height_above_faces(const Polyhedron& p) {
  double worst = -1;
  for (std::size_t f = 0; f < p.faces.size(); ++f) {
    const Vec3 n = face_normal(p, f);
    const Vec3 a = p.vertices[p.faces[f][0]];
    for (const Vec3& v : p.vertices) worst = std::max(worst, dot(n, v - a));
  }
  return worst;
}

}  // namespace

// ---- the catalogue ------------------------------------------------------------

TEST(Catalogue, FamiliesHaveTheirSizesAndNamesAreUnique) {
  std::map<std::string, int> per_family;
  std::set<std::string> names;
  for (const auto& e : catalogue()) {
    ++per_family[e.family];
    EXPECT_TRUE(names.insert(e.name).second) << "duplicate name " << e.name;
    EXPECT_FALSE(e.name.empty());
    EXPECT_EQ(e.name.find(' '), std::string::npos) << "command-line names have no spaces: " << e.name;
  }
  EXPECT_EQ(per_family["platonic"], 5);
  EXPECT_EQ(per_family["archimedean"], 13);
  EXPECT_EQ(per_family["catalan"], 13);
  EXPECT_GE(per_family["covering"], 2);  // at least the 17- and 34-point sets
  EXPECT_TRUE(names.contains("covering-17"));
  EXPECT_TRUE(names.contains("covering-34"));
  EXPECT_EQ(platonic_names().size(), 5u);
  EXPECT_EQ(archimedean_names().size(), 13u);
  EXPECT_EQ(catalan_names().size(), 13u);
}

TEST(Catalogue, EverySolidHasTheCountsItsPolygonsImply) {
  std::set<std::string> covered;
  for (const FaceStructure& s : solids_structure()) {
    SCOPED_TRACE(s.name);
    covered.insert(s.name);
    const Polyhedron p = make_polyhedron(s.name);
    const auto [f, v] = expected_counts(s);
    EXPECT_EQ(p.faces.size(), f);
    EXPECT_EQ(p.vertices.size(), v);
    // The solid's own polygons, before triangulation, as a multiset of sizes.
    std::map<std::size_t, std::size_t> expected_sizes, actual_sizes;
    for (auto [sides, count] : s.polygons) expected_sizes[sides] += count;
    for (std::size_t n : solid_polygon_sizes(s.name)) ++actual_sizes[n];
    EXPECT_EQ(actual_sizes, expected_sizes);
  }
  // The table above names every solid of the catalogue.
  for (const auto& e : catalogue())
    if (e.family != "covering") EXPECT_TRUE(covered.contains(e.name)) << e.name << " has no expected structure";
  // Spot checks named in the task, written out.
  EXPECT_EQ(make_polyhedron("cube").faces.size(), 24u);
  EXPECT_EQ(make_polyhedron("cube").vertices.size(), 14u);
  EXPECT_EQ(make_polyhedron("dodecahedron").faces.size(), 60u);
  EXPECT_EQ(make_polyhedron("dodecahedron").vertices.size(), 32u);
  EXPECT_EQ(make_polyhedron("rhombicuboctahedron").faces.size(), 80u);
  EXPECT_EQ(make_polyhedron("rhombicuboctahedron").vertices.size(), 42u);
  EXPECT_EQ(make_polyhedron("disdyakis-triacontahedron").faces.size(), 120u);
  EXPECT_EQ(make_polyhedron("disdyakis-triacontahedron").vertices.size(), 62u);
  EXPECT_EQ(make_polyhedron("snub-dodecahedron").faces.size(), 140u);
  EXPECT_EQ(make_polyhedron("snub-dodecahedron").vertices.size(), 72u);
}

TEST(Catalogue, CoveringsAreHullsOfTheirPoints) {
  for (const auto& e : catalogue()) {
    if (e.family != "covering") continue;
    SCOPED_TRACE(e.name);
    const Polyhedron p = make_polyhedron(e.name);
    const std::size_t n = std::stoul(e.name.substr(e.name.find('-') + 1));
    EXPECT_EQ(p.vertices.size(), n);
    EXPECT_EQ(p.faces.size(), 2 * n - 4);
  }
}

TEST(Catalogue, EveryEntryIsSoundAndRoundTripsByName) {
  for (const auto& e : catalogue()) {
    SCOPED_TRACE(e.name);
    const Polyhedron p = make_polyhedron(e.name);
    EXPECT_EQ(p.name, e.name);
    const auto problem = validate(p);
    EXPECT_FALSE(problem.has_value()) << *problem;
    // validate() covers these; check them again independently.
    EXPECT_EQ(2 * p.vertices.size(), p.faces.size() + 4) << "Euler: V = F/2 + 2";
    for (const Vec3& v : p.vertices) EXPECT_NEAR(norm(v), 1.0, 1e-14);
    for (std::size_t f = 0; f < p.faces.size(); ++f) {
      const Triangle& t = p.faces[f];
      const Vec3 centre = p.vertices[t[0]] + p.vertices[t[1]] + p.vertices[t[2]];
      EXPECT_GT(dot(face_normal(p, f), centre), 0) << "face " << f << " faces inward";
      EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    }
    // Every vertex is used and no two coincide.
    std::vector<int> used(p.vertices.size(), 0);
    for (const Triangle& t : p.faces)
      for (auto i : t) ++used[i];
    for (std::size_t i = 0; i < used.size(); ++i) EXPECT_GE(used[i], 3) << "vertex " << i;
    for (std::size_t i = 0; i < p.vertices.size(); ++i)
      for (std::size_t j = 0; j < i; ++j) ASSERT_GT(angle_between(p.vertices[i], p.vertices[j]), 1e-6);
    // Building it twice gives the same polyhedron (no hidden state).
    const Polyhedron q = make_polyhedron(e.name);
    EXPECT_EQ(q.vertices, p.vertices);
    EXPECT_EQ(q.faces, p.faces);
  }
}

// Global convexity (every vertex on or below every face plane) for the base
// polyhedra that pass criterion 1, and the local test of criterion 1 agrees
// with the global one for every entry. The Catalan solids whose vertices lie
// on spheres of different radii keep their combinatorics when projected onto
// the unit sphere and fold inward there; those are exactly the four below.
TEST(Catalogue, ConvexityIsGlobalAndAgreesWithCriterionOne) {
  const std::set<std::string> folded{"triakis-octahedron", "deltoidal-icositetrahedron", "triakis-icosahedron",
                                     "deltoidal-hexecontahedron"};
  for (const auto& e : catalogue()) {
    SCOPED_TRACE(e.name);
    const Polyhedron p = make_polyhedron(e.name);
    const double height = max_height_above_faces(p);
    const bool locally_convex = !find_concave_edge(p.vertices, p.faces).has_value();
    if (folded.contains(e.name)) {
      EXPECT_GT(height, 1e-3);
      EXPECT_FALSE(locally_convex);
    } else {
      EXPECT_LE(height, 1e-12);
      EXPECT_TRUE(locally_convex);
    }
  }
  // Everything the paper's Table 1 uses is convex.
  for (const char* name : {"cube", "octahedron", "dodecahedron", "icosahedron", "disdyakis-triacontahedron",
                           "rhombicuboctahedron", "covering-17", "covering-34"})
    EXPECT_LE(max_height_above_faces(make_polyhedron(name)), 1e-12) << name;
}

TEST(Catalogue, UnknownNameIsAnErrorListingTheKnownNames) {
  const std::string what = invalid_argument_message([] { make_polyhedron("icosahedrom"); });
  EXPECT_NE(what.find("icosahedrom"), std::string::npos) << what;
  for (const auto& e : catalogue()) EXPECT_NE(what.find(e.name), std::string::npos) << e.name << " not listed";
  EXPECT_FALSE(make_solid("covering-17").has_value()) << "coverings are not solids";
  EXPECT_FALSE(make_solid("").has_value());
  EXPECT_TRUE(solid_polygon_sizes("no-such-solid").empty());
  invalid_argument_message([] { make_polyhedron(""); });
}

// ---- triangulate_polygons ------------------------------------------------------

TEST(Triangulation, SquareFacesSplitThroughTheirProjectedCentroid) {
  // A cube given with quads in both orientations: 24 triangles, 6 new
  // vertices at the face centres, all oriented outward.
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) pts.push_back({i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0});
  const std::vector<std::vector<std::uint32_t>> quads{{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                                      {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  const Polyhedron p = triangulate_polygons("cube", pts, quads);
  ASSERT_EQ(p.faces.size(), 24u);
  ASSERT_EQ(p.vertices.size(), 14u);
  EXPECT_FALSE(validate(p).has_value());
  const std::set<std::tuple<double, double, double>> centres{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},
                                                             {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (std::size_t i = 8; i < 14; ++i) {
    const Vec3 v = p.vertices[i];
    EXPECT_TRUE(centres.contains({std::round(v.x), std::round(v.y), std::round(v.z)}));
    EXPECT_NEAR(std::abs(v.x) + std::abs(v.y) + std::abs(v.z), 1.0, 1e-15);
  }
  EXPECT_THROW(triangulate_polygons("bad", pts, {{0, 1}}), std::invalid_argument);
  EXPECT_THROW(triangulate_polygons("bad", pts, {{0, 1, 99}}), std::invalid_argument);
}

// ---- validate() on broken polyhedra ---------------------------------------------

TEST(Validate, NamesTheFirstProblem) {
  const Polyhedron good = make_polyhedron("octahedron");
  ASSERT_FALSE(validate(good).has_value());
  {
    Polyhedron p = good;
    p.vertices[2] = 1.01 * p.vertices[2];
    const auto why = validate(p);
    ASSERT_TRUE(why.has_value());
    EXPECT_NE(why->find("vertex 2"), std::string::npos) << *why;
  }
  {
    Polyhedron p = good;
    std::swap(p.faces[3][1], p.faces[3][2]);  // one face turned inward
    const auto why = validate(p);
    ASSERT_TRUE(why.has_value());
    EXPECT_NE(why->find("face 3"), std::string::npos) << *why;
  }
  {
    Polyhedron p = good;
    p.faces.pop_back();  // a hole
    EXPECT_TRUE(validate(p).has_value());
  }
  {
    Polyhedron p = good;
    p.faces[0][0] = 6;  // out of range
    const auto why = validate(p);
    ASSERT_TRUE(why.has_value());
    EXPECT_NE(why->find("face 0"), std::string::npos) << *why;
  }
  {
    Polyhedron p = good;
    p.vertices.push_back(normalized({1, 1, 1}));  // closed, but Euler fails (an unused vertex)
    const auto why = validate(p);
    ASSERT_TRUE(why.has_value());
    EXPECT_NE(why->find("Euler"), std::string::npos) << *why;
  }
}
