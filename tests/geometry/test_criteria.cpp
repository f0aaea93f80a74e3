// The paper's section 4.4 criteria, on the catalogue and on deliberately
// broken polyhedra: each verdict names the first place that fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <set>
#include <string>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/criteria.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/polyhedron.hpp"
#include "normpack/research/solids.hpp"
#include "test_support.hpp"

using namespace normpack;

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
