// Acceptance tests of the base polyhedra: the catalogue (every entry sound,
// with the face and vertex counts its polygons imply), the paper's section
// 4.4 criteria (including deliberately broken polyhedra), and the reading of
// covering point files (every bad input a clear exception).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <unistd.h>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/criteria.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/polyhedron.hpp"
#include "normpack/research/solids.hpp"
#include "test_support.hpp"

using namespace normpack;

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

// A scratch file, removed when the test ends.
struct TempFile {
  std::string path;
  explicit TempFile(const std::string& stem, const std::string& text) {
    path = (std::filesystem::temp_directory_path() /
            (stem + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++) + ".txt"))
               .string();
    std::ofstream(path) << text;
  }
  ~TempFile() { std::remove(path.c_str()); }
  static int& counter() {
    static int c = 0;
    return c;
  }
};

std::string points_text(const std::vector<Vec3>& pts) {
  std::string s;
  char buf[128];
  for (const Vec3& p : pts) {
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", p.x, p.y, p.z);
    s += buf;
  }
  return s;
}

std::vector<Vec3> octahedron_points() {
  return {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
}

// The message of the std::invalid_argument `f` throws ("" and a test failure
// when it throws nothing or something else).
template <class F>
std::string invalid_argument_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a " << typeid(e).name() << " instead of std::invalid_argument: " << e.what();
    return "";
  }
  ADD_FAILURE() << "did not throw";
  return "";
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

// ---- the paper's criteria (section 4.4) ----------------------------------------

TEST(Criteria, VerdictsComeInThePapersOrder) {
  const CriteriaReport r = check_criteria(make_polyhedron("icosahedron"));
  ASSERT_EQ(r.verdicts.size(), 5u);
  const char* names[] = {"convex", "acute", "at-most-256-faces", "convex-when-refined", "refined-faces-acute"};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(r.verdicts[i].name, names[i]);
}

TEST(Criteria, IcosahedronPassesEveryCriterion) {
  const CriteriaReport r = check_criteria(make_polyhedron("icosahedron"));
  EXPECT_TRUE(r.all_passed());
  for (const auto& v : r.verdicts) {
    EXPECT_TRUE(v.passed) << v.name << ": " << v.where;
    EXPECT_TRUE(v.where.empty());
  }
  // The spherical triangles of the icosahedron have angles of 2 pi / 5.
  EXPECT_NEAR(r.max_spherical_angle_deg, 72.0, 1e-9);
}

TEST(Criteria, TetrahedronFailsCriterionFourAsThePaperSays) {
  const CriteriaReport r = check_criteria(make_polyhedron("tetrahedron"));
  ASSERT_EQ(r.verdicts.size(), 5u);
  EXPECT_TRUE(r.verdicts[0].passed);
  EXPECT_TRUE(r.verdicts[1].passed);
  EXPECT_TRUE(r.verdicts[2].passed);
  EXPECT_FALSE(r.verdicts[3].passed);
  EXPECT_NE(r.verdicts[3].where.find("edge"), std::string::npos) << r.verdicts[3].where;
  EXPECT_NE(r.verdicts[3].where.find("level 3"), std::string::npos) << r.verdicts[3].where;
  EXPECT_FALSE(r.all_passed());
  // Its spherical triangles have 120-degree angles: the paper's heuristic
  // (at most 90) predicts the failure.
  EXPECT_NEAR(r.max_spherical_angle_deg, 120.0, 1e-9);
}

TEST(Criteria, TooManyFacesFailsCriterionThree) {
  const CriteriaReport r = check_criteria(make_polyhedron("truncated-icosidodecahedron"));
  EXPECT_FALSE(r.verdicts[2].passed);
  EXPECT_NE(r.verdicts[2].where.find("360"), std::string::npos) << r.verdicts[2].where;
  EXPECT_TRUE(check_criteria(make_polyhedron("covering-34")).all_passed());
}

// The dented vertex: vertex 0 of the icosahedron pushed inward, below the
// plane of its five neighbours (at height 1/sqrt(5) along it). Pushed in
// less, the cap stays convex. The message names the edge and the dent.
TEST(Criteria, DentedVertexFailsConvexityNamingThePlace) {
  Polyhedron p = make_polyhedron("icosahedron");
  const Polyhedron original = p;
  p.vertices[0] = 0.9 / std::sqrt(5.0) * original.vertices[0];
  const auto where = find_concave_edge(p.vertices, p.faces);
  ASSERT_TRUE(where.has_value());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(*where, m, std::regex(R"(edge (\d+)-(\d+): vertex (\d+) of face (\d+))"))) << *where;
  const int a = std::stoi(m[1]), b = std::stoi(m[2]), far = std::stoi(m[3]);
  EXPECT_TRUE(a == 0 || b == 0 || far == 0) << "the dent is at vertex 0: " << *where;
  const CriteriaReport r = check_criteria(p);
  EXPECT_FALSE(r.verdicts[0].passed);
  EXPECT_EQ(r.verdicts[0].where, *where);
  EXPECT_TRUE(r.verdicts[2].passed);
  // Just above the neighbours' plane it is still convex.
  p.vertices[0] = 1.1 / std::sqrt(5.0) * original.vertices[0];
  EXPECT_FALSE(find_concave_edge(p.vertices, p.faces).has_value());
}

// An edge flip on the icosahedron keeps every vertex on the sphere and the
// surface closed and outward, but the new edge is a valley.
TEST(Criteria, FlippedEdgeFailsConvexityAtThatEdge) {
  Polyhedron p = make_polyhedron("icosahedron");
  // Find the two faces sharing the edge (a, b) of face 0.
  const std::uint32_t a = p.faces[0][0], b = p.faces[0][1], c = p.faces[0][2];
  std::size_t other = p.faces.size();
  std::uint32_t d = 0;
  for (std::size_t f = 1; f < p.faces.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (p.faces[f][k] == b && p.faces[f][(k + 1) % 3] == a) {
        other = f;
        d = p.faces[f][(k + 2) % 3];
      }
  ASSERT_LT(other, p.faces.size());
  p.faces[0] = {a, d, c};
  p.faces[other] = {d, b, c};
  ASSERT_FALSE(validate(p).has_value()) << *validate(p);
  const auto where = find_concave_edge(p.vertices, p.faces);
  ASSERT_TRUE(where.has_value());
  const std::string e1 = "edge " + std::to_string(c) + "-" + std::to_string(d) + ":";
  const std::string e2 = "edge " + std::to_string(d) + "-" + std::to_string(c) + ":";
  EXPECT_TRUE(where->starts_with(e1) || where->starts_with(e2)) << *where << " (expected the flipped edge " << c
                                                                << "-" << d << ")";
  EXPECT_FALSE(check_criteria(p).verdicts[0].passed);
}

// An obtuse face on a convex hull: three points on the circle z = 1/2 at
// azimuths 0, 10 and 200 degrees (the arc from 10 to 200 exceeds a half
// circle, so the angle at azimuth 0 is 95 degrees), the rest of the points
// below z = 0 so that this triangle is a hull face.
TEST(Criteria, ObtuseFaceFailsAcutenessNamingFaceAndVertex) {
  const double s = std::sqrt(3.0) / 2;
  auto at = [&](double deg) { return Vec3{s * std::cos(radians(deg)), s * std::sin(radians(deg)), 0.5}; };
  const std::vector<Vec3> pts{at(0), at(10), at(200), {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  const Polyhedron p = hull_polyhedron("obtuse", pts);
  ASSERT_FALSE(validate(p).has_value());
  EXPECT_FALSE(find_concave_edge(p.vertices, p.faces).has_value()) << "a hull is convex";
  const auto where = find_non_acute_face(p.vertices, p.faces);
  ASSERT_TRUE(where.has_value());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(*where, m, std::regex(R"(face (\d+) has an angle of ([0-9.]+) degrees at vertex (\d+))")))
      << *where;
  const std::size_t f = std::stoul(m[1]);
  const std::uint32_t v = static_cast<std::uint32_t>(std::stoul(m[3]));
  ASSERT_LT(f, p.faces.size());
  // The named face has the named vertex, and the angle there really is >= 90.
  const Triangle& t = p.faces[f];
  const int k = static_cast<int>(std::find(t.begin(), t.end(), v) - t.begin());
  ASSERT_LT(k, 3) << "vertex " << v << " is not in face " << f;
  const Vec3 A = p.vertices[t[k]], B = p.vertices[t[(k + 1) % 3]], C = p.vertices[t[(k + 2) % 3]];
  const double angle = degrees(angle_between(B - A, C - A));
  EXPECT_GE(angle, 90.0);
  EXPECT_NEAR(std::stod(m[2]), angle, 1e-3);
  // It is the first non-acute face in face order, and the face on z = 1/2
  // is among the non-acute ones, with its 95-degree corner at vertex 0.
  auto worst_angle = [&](std::size_t g, std::uint32_t* at_vertex) {
    double best = 0;
    for (int i = 0; i < 3; ++i) {
      const Triangle& u = p.faces[g];
      const Vec3 X = p.vertices[u[i]], Y = p.vertices[u[(i + 1) % 3]], Z = p.vertices[u[(i + 2) % 3]];
      const double w = degrees(angle_between(Y - X, Z - X));
      if (w > best) {
        best = w;
        if (at_vertex) *at_vertex = u[i];
      }
    }
    return best;
  };
  for (std::size_t g = 0; g < f; ++g) EXPECT_LT(worst_angle(g, nullptr), 90.0) << "face " << g;
  bool found_t = false;
  for (std::size_t g = 0; g < p.faces.size(); ++g) {
    std::set<std::uint32_t> ids(p.faces[g].begin(), p.faces[g].end());
    if (ids != std::set<std::uint32_t>{0, 1, 2}) continue;
    found_t = true;
    std::uint32_t corner = 99;
    EXPECT_NEAR(worst_angle(g, &corner), 95.0, 1e-9);
    EXPECT_EQ(corner, 0u);
  }
  EXPECT_TRUE(found_t) << "the triangle on z = 1/2 is a hull face";
  const CriteriaReport r = check_criteria(p);
  EXPECT_TRUE(r.verdicts[0].passed);
  EXPECT_FALSE(r.verdicts[1].passed);
  EXPECT_EQ(r.verdicts[1].where, *where);
  // The refinements keep an obtuse corner there: criterion 5 fails too.
  EXPECT_FALSE(r.verdicts[4].passed);
}

TEST(Criteria, RightAnglesAreNotAcute) {
  // The triakis tetrahedron projects onto the cube's corners: each square
  // split by a diagonal, with right angles.
  const CriteriaReport r = check_criteria(make_polyhedron("triakis-tetrahedron"));
  EXPECT_TRUE(r.verdicts[0].passed) << r.verdicts[0].where;
  EXPECT_FALSE(r.verdicts[1].passed);
  EXPECT_NE(r.verdicts[1].where.find("90"), std::string::npos) << r.verdicts[1].where;
}

// ---- covering point files ----------------------------------------------------

TEST(PointsFile, ReadsAGoodFileWithCommentsAndBlankLines) {
  std::string text = "# an octahedron\n\n";
  text += points_text(octahedron_points());
  text += "   # trailing comment\n";
  const TempFile file("octa", text);
  const Polyhedron p = polyhedron_from_points_file(file.path);
  EXPECT_FALSE(validate(p).has_value());
  EXPECT_EQ(p.vertices.size(), 6u);
  EXPECT_EQ(p.faces.size(), 8u);
  EXPECT_EQ(p.vertices, octahedron_points()) << "points keep their order";
  EXPECT_NEAR(degrees(max_spherical_circumradius(p)), degrees(max_spherical_circumradius(make_polyhedron("octahedron"))), 1e-12);
  EXPECT_EQ(p.name.find('/'), std::string::npos) << "the name is the file's stem: " << p.name;
}

TEST(PointsFile, TheSharedCoveringFilesGiveTheCatalogueEntries) {
  for (auto [file, name] : {std::pair{"cov3_17.txt", "covering-17"}, std::pair{"cov3_34.txt", "covering-34"}}) {
    const std::string path = normpack_test::shared_data() + "/coverings/" + file;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
    const Polyhedron p = polyhedron_from_points_file(path);
    const Polyhedron q = make_polyhedron(name);
    EXPECT_EQ(p.faces.size(), q.faces.size());
    EXPECT_NEAR(max_spherical_circumradius(p), max_spherical_circumradius(q), 1e-14);
  }
}

TEST(PointsFile, NonUnitPointNamesFileAndLine) {
  const TempFile file("nonunit", "1 0 0\n-1 0 0\n0 0.5 0\n0 -1 0\n0 0 1\n0 0 -1\n");
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(file.path + ":3:"), std::string::npos) << what;
  EXPECT_NE(what.find("unit"), std::string::npos) << what;
  EXPECT_NE(what.find("0.5"), std::string::npos) << "gives the length: " << what;
}

TEST(PointsFile, NearlyUnitPointsAreAcceptedAndNormalised) {
  std::vector<Vec3> pts = octahedron_points();
  pts[2] = (1 + 5e-10) * pts[2];
  const TempFile file("nearly", points_text(pts));
  const Polyhedron p = polyhedron_from_points_file(file.path);
  EXPECT_NEAR(norm(p.vertices[2]), 1.0, 1e-15);
  pts[2] = (1 + 5e-9) * octahedron_points()[2];
  const TempFile bad("not-nearly", points_text(pts));
  EXPECT_THROW(polyhedron_from_points_file(bad.path), std::invalid_argument);
}

TEST(PointsFile, MalformedLinesNameFileAndLine) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"1 0 abc", "three numbers"},   {"1 0", "three numbers"},       {"1 0 0 0", "three numbers"},
      {"1,0,0", "three numbers"},     {"nan 0 0", "not finite"},      {"inf 0 0", "not finite"},
      {"1e999 0 0", ""},              {"0x1 0 0", "three numbers"},
  };
  for (const auto& [line, expected] : cases) {
    SCOPED_TRACE(line);
    const TempFile file("malformed", "# header\n1 0 0\n" + line + "\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n");
    const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
    EXPECT_NE(what.find(file.path + ":3:"), std::string::npos) << what;
    if (!expected.empty()) EXPECT_NE(what.find(expected), std::string::npos) << what;
  }
}

TEST(PointsFile, FewerThanFourPoints) {
  const TempFile file("three", "1 0 0\n0 1 0\n0 0 1\n");
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(file.path), std::string::npos) << what;
  EXPECT_NE(what.find("at least 4"), std::string::npos) << what;
  const TempFile empty("empty", "# nothing\n\n");
  EXPECT_NE(invalid_argument_message([&] { polyhedron_from_points_file(empty.path); }).find("at least 4"),
            std::string::npos);
}

TEST(PointsFile, PointsInOneHemisphereDoNotSurroundTheOrigin) {
  std::vector<Vec3> pts;
  for (int k = 0; k < 8; ++k) {
    const double az = radians(45.0 * k), el = radians(k % 2 ? 20.0 : 50.0);
    pts.push_back({std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)});
  }
  pts.push_back({0, 0, 1});
  const TempFile file("hemisphere", points_text(pts));
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(file.path), std::string::npos) << what;
  EXPECT_NE(what.find("surround the origin"), std::string::npos) << what;
}

TEST(PointsFile, AllPointsOnOneGreatCircle) {
  std::vector<Vec3> pts;
  for (int k = 0; k < 6; ++k) pts.push_back({std::cos(radians(60.0 * k)), std::sin(radians(60.0 * k)), 0});
  const TempFile file("flat", points_text(pts));
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(file.path), std::string::npos) << what;
}

TEST(PointsFile, DuplicatePointNamesBothLines) {
  std::string text = points_text(octahedron_points());
  text += "# again\n";
  text += points_text({octahedron_points()[4]});  // line 8 repeats line 5
  const TempFile file("dup", text);
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(file.path + ":8:"), std::string::npos) << what;
  EXPECT_NE(what.find("duplicate"), std::string::npos) << what;
}

TEST(PointsFile, MissingFile) {
  const std::string path = "/nonexistent-dir-normpack/none.txt";
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(path); });
  EXPECT_NE(what.find(path), std::string::npos) << what;
}

// The error of a bad point is mapped from the hull's "point i" to the file's
// line by searching the message for "point ": a file whose stem itself
// contains "point " confuses that mapping (std::stoul on the wrong text: an
// "Error: stoul" or a wrong line). Disabled until src/catalogue.cpp maps the
// index without parsing its own message (hull_polyhedron could report the
// index in the exception instead).
TEST(PointsFile, StemContainingTheWordPointStillGetsAClearMessage) {
  std::string text = points_text(octahedron_points()) + points_text({octahedron_points()[0]});
  const TempFile file("my point set", text);
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(":7:"), std::string::npos) << what;
  EXPECT_NE(what.find("duplicate"), std::string::npos) << what;
}
