// The certified bounds: closed forms for the regular solids, three
// independent computations of every refined bound that agree, and a brute
// force search on the sphere that never beats the certificate and comes
// within 1% of it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "normpack/research/criteria.hpp"
#include "normpack/research/refine.hpp"
#include "test_support.hpp"

using namespace normpack;
using normpack_test::random_unit;
using normpack_test::scale;

namespace {

// ---- closed forms -----------------------------------------------------------------
//
// In the regular tiling {p, q} of the sphere (p-gons, q at a vertex), the
// right spherical triangle (face centre C, edge midpoint M, vertex A) has
// angles pi/p at C and pi/q at A, so by Napier's rules
//   cos R   = cot(pi/p) cot(pi/q)       (R = CA, the face's circumradius)
//   cos rho = cos(pi/q) / sin(pi/p)     (rho = CM, the face's inradius)
double platonic_circumradius(int p, int q) { return std::acos(1 / (std::tan(kPi / p) * std::tan(kPi / q))); }
double platonic_inradius(int p, int q) { return std::acos(std::cos(kPi / q) / std::sin(kPi / p)); }

// A p-gon split through its centre C into triangles (C, A, B): the
// circumcentre X of one lies on CM at distance t from C with
// dist(X, C) = dist(X, A). In the right triangle X M A, cos XA = cos(rho - t)
// cos MA and cos MA = cos R / cos rho, so cos t cos rho = cos(rho - t) cos R:
//   tan t = (1 - cos R) / (tan rho cos R).
double centroid_split_circumradius(int p, int q) {
  const double R = platonic_circumradius(p, q), rho = platonic_inradius(p, q);
  return std::atan((1 - std::cos(R)) / (std::tan(rho) * std::cos(R)));
}

// ---- an independent circumradius ----------------------------------------------
//
// The circumcentre of a spherical triangle is the unit vector along
// a x b + b x c + c x a (the plane's normal, from the vertices rather than
// from edge vectors); the radius is the largest angle from it to a vertex.
double circumradius_independent(Vec3 a, Vec3 b, Vec3 c) {
  Vec3 n = cross(a, b) + cross(b, c) + cross(c, a);
  n = normalized(n);
  if (dot(n, a + b + c) < 0) n = -n;
  return std::max({std::acos(std::clamp(dot(n, a), -1.0, 1.0)), std::acos(std::clamp(dot(n, b), -1.0, 1.0)),
                   std::acos(std::clamp(dot(n, c), -1.0, 1.0))});
}

// ---- nearest vertex, provably exhaustive -----------------------------------------
//
// Vertices in a uniform grid of cubes of side h over [-1, 1]^3. Every vertex
// within chord distance h of a query lies in the query's cell or one of its
// 26 neighbours, so nearest() is exact whenever the nearest vertex is within
// the angle r whose chord is h; when it is farther, nearest() returns an
// angle above r (never a value below the truth).
class NearestGrid {
 public:
  NearestGrid(const std::vector<Vec3>& vertices, double r)
      : vertices_(vertices), r_(r), h_(2 * std::sin(std::min(r, 3.0) / 2)) {
    n_ = static_cast<int>(std::ceil(2.0 / h_)) + 1;
    cells_.resize(static_cast<std::size_t>(n_) * n_ * n_);
    for (std::uint32_t i = 0; i < vertices_.size(); ++i) cells_[cell(vertices_[i])].push_back(i);
  }

  // Angle from q to its nearest vertex (exact when <= r).
  double nearest(Vec3 q) const {
    const int cx = coord(q.x), cy = coord(q.y), cz = coord(q.z);
    double best_dot = -2;
    std::uint32_t best = 0;
    for (int x = std::max(0, cx - 1); x <= std::min(n_ - 1, cx + 1); ++x)
      for (int y = std::max(0, cy - 1); y <= std::min(n_ - 1, cy + 1); ++y)
        for (int z = std::max(0, cz - 1); z <= std::min(n_ - 1, cz + 1); ++z)
          for (std::uint32_t i : cells_[index(x, y, z)]) {
            const double d = dot(q, vertices_[i]);
            if (d > best_dot) {
              best_dot = d;
              best = i;
            }
          }
    if (best_dot < -1) return std::numeric_limits<double>::infinity();
    const double angle = angle_between(q, vertices_[best]);
    return angle <= r_ ? angle : std::max(angle, std::nextafter(r_, 10.0));
  }

 private:
  int coord(double x) const { return std::clamp(static_cast<int>(std::floor((x + 1) / h_)), 0, n_ - 1); }
  std::size_t index(int x, int y, int z) const { return (static_cast<std::size_t>(x) * n_ + y) * n_ + z; }
  std::size_t cell(Vec3 v) const { return index(coord(v.x), coord(v.y), coord(v.z)); }

  const std::vector<Vec3>& vertices_;
  double r_, h_;
  int n_ = 0;
  std::vector<std::vector<std::uint32_t>> cells_;
};

struct Refined {
  std::vector<Vec3> vertices;
  std::vector<Triangle> faces;
  double library_bound;  // subdivision_error_bound or certify_barycentric
};

Refined refine_for_bits(const Polyhedron& base, const std::string& method, unsigned bits) {
  Refined r;
  if (method == "subdivision") {
    const int level = *subdivision_level_for_bits(base.faces.size(), bits);
    SubdivisionMesh m = subdivide(base, level);
    r.vertices = std::move(m.vertices);
    r.faces = std::move(m.faces.back());
    r.library_bound = subdivision_error_bound(base, level);
  } else {
    const std::uint32_t d = barycentric_layout_for_bits(base.faces.size(), bits)->d;
    Polyhedron m = barycentric_mesh(base, d);
    r.vertices = std::move(m.vertices);
    r.faces = std::move(m.faces);
    r.library_bound = certify_barycentric(base, d).error_bound;
  }
  return r;
}

// How far apart two correct computations of a circumradius R may be: the
// vertices are unit only to about 2e-16, which tilts a face's plane by about
// that over the face's size, so every circumradius computed from the stored
// vertices is uncertain by about 2e-16 / R (absolute) on top of the
// arithmetic's relative 1e-15. The library's certificates round up by that
// much on purpose (certified_radius), so two computations may differ by the
// noise plus that margin. (See Bounds.CertificateCoversTheVertexLengthError.)
double circumradius_noise(double R) { return 2e-12 * R + 2e-15 + 3e-15 / R; }

}  // namespace

// ---- closed forms -----------------------------------------------------------------

TEST(ClosedForms, TheFormulasReproduceTheTextbookValues) {
  EXPECT_NEAR(degrees(platonic_circumradius(3, 3)), 70.5288, 5e-5);
  EXPECT_NEAR(degrees(platonic_circumradius(3, 4)), 54.7356, 5e-5);
  EXPECT_NEAR(degrees(platonic_circumradius(3, 5)), 37.3774, 5e-5);
  EXPECT_NEAR(std::cos(platonic_circumradius(3, 3)), 1.0 / 3, 1e-15);
  EXPECT_NEAR(std::cos(platonic_circumradius(3, 4)), 1 / std::sqrt(3.0), 1e-15);
  // The cube's square: R = acos(1/sqrt 3), rho = 45 degrees, so the split
  // triangle's circumradius is atan(sqrt 3 - 1).
  EXPECT_NEAR(platonic_inradius(4, 3), kPi / 4, 1e-15);
  EXPECT_NEAR(centroid_split_circumradius(4, 3), std::atan(std::sqrt(3.0) - 1), 1e-15);
  // Duality: the dodecahedron's pentagon has the icosahedron's circumradius.
  EXPECT_NEAR(platonic_circumradius(5, 3), platonic_circumradius(3, 5), 1e-15);
}

TEST(ClosedForms, PlatonicBoundsAreExact) {
  struct Case { const char* name; double expected; };
  const Case cases[] = {
      {"tetrahedron", std::acos(1.0 / 3)},                // {3,3}
      {"octahedron", std::acos(1 / std::sqrt(3.0))},      // {3,4}
      {"icosahedron", platonic_circumradius(3, 5)},       // {3,5}: acos(cot 36 / sqrt 3)
      {"cube", centroid_split_circumradius(4, 3)},        // atan(sqrt 3 - 1)
      {"dodecahedron", centroid_split_circumradius(5, 3)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Polyhedron p = make_polyhedron(c.name);
    EXPECT_NEAR(error_bound(p), c.expected, 1e-14);
    EXPECT_NEAR(certify_mesh(p.vertices, p.faces).error_bound, c.expected, 1e-11);
    EXPECT_GE(certify_mesh(p.vertices, p.faces).error_bound, c.expected - 1e-15) << "a certificate rounds up";
    // The streamed bounds are certified: rounded up by certified_radius.
    EXPECT_NEAR(subdivision_error_bound(p, 0), c.expected, circumradius_noise(c.expected));
    EXPECT_GE(subdivision_error_bound(p, 0), c.expected);
    EXPECT_NEAR(barycentric_error_bound(p, 1), c.expected, circumradius_noise(c.expected));
    EXPECT_NEAR(certify_barycentric(p, 1).error_bound, c.expected, 1e-11);
  }
  // The printed figures.
  EXPECT_NEAR(degrees(error_bound(make_polyhedron("tetrahedron"))), 70.5288, 5e-5);
  EXPECT_NEAR(degrees(error_bound(make_polyhedron("octahedron"))), 54.7356, 5e-5);
  EXPECT_NEAR(degrees(error_bound(make_polyhedron("icosahedron"))), 37.3774, 5e-5);
  EXPECT_NEAR(degrees(error_bound(make_polyhedron("cube"))), 36.2060, 5e-5);
  EXPECT_NEAR(degrees(error_bound(make_polyhedron("dodecahedron"))), 22.6905, 5e-5);
}

// Different recipes that give the same point set on the sphere (a solid
// split through its face centres, and a Catalan solid) have the same bound.
TEST(ClosedForms, SolidsWithTheSameProjectedVerticesHaveTheSameBound) {
  const std::pair<const char*, const char*> pairs[] = {
      {"cube", "tetrakis-hexahedron"},
      {"dodecahedron", "pentakis-dodecahedron"},
      {"rhombic-dodecahedron", "disdyakis-dodecahedron"},
      {"rhombic-triacontahedron", "disdyakis-triacontahedron"},
  };
  for (auto [a, b] : pairs) {
    const Polyhedron p = make_polyhedron(a), q = make_polyhedron(b);
    EXPECT_EQ(p.faces.size(), q.faces.size()) << a << " " << b;
    EXPECT_NEAR(error_bound(p), error_bound(q), 1e-13) << a << " " << b;
  }
}

TEST(ClosedForms, FirstSubdivisionIsTheSecondBarycentricFrequency) {
  // Level 1 and d = 2 both put the projected midpoints (normalize(a + b))
  // on the edges: the same mesh, so the same bound, bit for bit.
  for (const char* name : {"octahedron", "icosahedron", "cube", "covering-17", "covering-34"}) {
    const Polyhedron p = make_polyhedron(name);
    EXPECT_NEAR(subdivision_error_bound(p, 1), barycentric_error_bound(p, 2), 1e-15) << name;
    EXPECT_EQ(subdivide(p, 1).vertices.size(), barycentric_mesh(p, 2).vertices.size());
  }
}

// ---- three independent computations ---------------------------------------------

TEST(Bounds, SubdivisionBoundAgreesThreeWays) {
  for (const char* name : {"icosahedron", "cube", "octahedron", "covering-17", "covering-34", "rhombicuboctahedron"}) {
    const Polyhedron base = make_polyhedron(name);
    for (int level = 0; level <= 5; ++level) {
      SCOPED_TRACE(::testing::Message() << name << " level " << level);
      const double streamed = subdivision_error_bound(base, level);
      const SubdivisionMesh mesh = subdivide(base, level);
      const Certificate cert = certify_mesh(mesh.vertices, mesh.faces.back());
      double by_faces = 0, independent = 0;
      for (const Triangle& t : mesh.faces.back()) {
        const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
        by_faces = std::max(by_faces, spherical_circumradius(a, b, c));
        independent = std::max(independent, circumradius_independent(a, b, c));
      }
      EXPECT_EQ(cert.faces, base.faces.size() << (2 * level));
      EXPECT_NEAR(streamed, by_faces, circumradius_noise(by_faces));
      EXPECT_GE(streamed, by_faces) << "the streamed bound rounds up";
      EXPECT_NEAR(cert.error_bound, streamed, 1e-11 * streamed + circumradius_noise(streamed));
      EXPECT_GE(cert.error_bound, streamed - circumradius_noise(streamed)) << "the certificate rounds up";
      EXPECT_NEAR(independent, streamed, 1e-9 * streamed);  // acos: about 1e-8 relative at worst
      EXPECT_TRUE(cert.convex);
      // The refined bound shrinks with every level, roughly by half.
      if (level > 0) {
        const double coarser = subdivision_error_bound(base, level - 1);
        EXPECT_LT(streamed, 0.7 * coarser);
        EXPECT_GT(streamed, 0.4 * coarser);
      }
    }
  }
}

TEST(Bounds, BarycentricBoundAgreesThreeWays) {
  for (const char* name : {"icosahedron", "cube", "octahedron", "covering-17", "covering-34", "rhombicuboctahedron",
                           "dodecahedron", "disdyakis-triacontahedron"}) {
    const Polyhedron base = make_polyhedron(name);
    for (std::uint32_t d : {1u, 2u, 3u, 7u, 15u, 32u}) {
      SCOPED_TRACE(::testing::Message() << name << " d " << d);
      const double streamed = barycentric_error_bound(base, d);
      const Certificate cert = certify_barycentric(base, d);
      const Polyhedron mesh = barycentric_mesh(base, d);
      const Certificate mesh_cert = certify_mesh(mesh.vertices, mesh.faces);
      double independent = 0;
      for (const Triangle& t : mesh.faces)
        independent = std::max(independent, circumradius_independent(mesh.vertices[t[0]], mesh.vertices[t[1]],
                                                                     mesh.vertices[t[2]]));
      EXPECT_EQ(cert.faces, base.faces.size() * d * d);
      EXPECT_EQ(mesh_cert.faces, cert.faces);
      EXPECT_NEAR(cert.error_bound, mesh_cert.error_bound, 1e-14 * cert.error_bound);
      EXPECT_NEAR(cert.error_bound, streamed, 1e-11 * streamed + circumradius_noise(streamed));
      EXPECT_GE(cert.error_bound, streamed - circumradius_noise(streamed));
      EXPECT_NEAR(independent, streamed, 1e-9 * streamed);
      EXPECT_EQ(cert.all_acute, mesh_cert.all_acute);
      EXPECT_EQ(cert.convex, mesh_cert.convex);
      EXPECT_EQ(cert.nearest(), mesh_cert.nearest());
    }
  }
}

TEST(Bounds, TheTetrahedronRefinementIsNotNearest) {
  // Criterion 4 fails for the tetrahedron (the paper): the certificates see it.
  const Polyhedron p = make_polyhedron("tetrahedron");
  const SubdivisionMesh mesh = subdivide(p, 3);
  EXPECT_FALSE(certify_mesh(mesh.vertices, mesh.faces.back()).convex);
  EXPECT_FALSE(certify_barycentric(p, 15).nearest());
  EXPECT_TRUE(certify_barycentric(make_polyhedron("icosahedron"), 15).nearest());
}

// Convexity is checked edge by edge in passes over ranges of vertices (by
// each edge's lower vertex): a dent is seen whichever pass holds its edges.
// The dented vertex and its ring are numbered first, then last, so that its
// edges fall in the first pass, then in the last.
TEST(Bounds, ADentAnywhereBreaksConvexity) {
  const SubdivisionMesh mesh = subdivide(make_polyhedron("icosahedron"), 6);
  const std::vector<Triangle>& faces = mesh.faces.back();
  ASSERT_GT(faces.size(), std::size_t{1} << 16);  // several passes
  EXPECT_TRUE(certify_mesh(mesh.vertices, faces).convex);
  const std::uint32_t dent = static_cast<std::uint32_t>(mesh.vertices.size() / 2);
  std::vector<bool> ring(mesh.vertices.size(), false);
  for (const Triangle& t : faces)
    if (t[0] == dent || t[1] == dent || t[2] == dent)
      for (const std::uint32_t v : t) ring[v] = true;
  for (const bool ring_first : {true, false}) {
    // New numbers: the ring (the dent among it) first or last, the rest in order.
    std::vector<std::uint32_t> order;
    for (int pass = 0; pass < 2; ++pass)
      for (std::uint32_t v = 0; v < mesh.vertices.size(); ++v)
        if (ring[v] == ((pass == 0) == ring_first)) order.push_back(v);
    std::vector<std::uint32_t> renumber(mesh.vertices.size());
    std::vector<Vec3> vertices(mesh.vertices.size());
    for (std::uint32_t k = 0; k < order.size(); ++k) renumber[order[k]] = k, vertices[k] = mesh.vertices[order[k]];
    std::vector<Triangle> renumbered = faces;
    for (Triangle& t : renumbered)
      for (std::uint32_t& v : t) v = renumber[v];
    ASSERT_TRUE(certify_mesh(vertices, renumbered).convex);
    vertices[renumber[dent]] = 0.999 * vertices[renumber[dent]];
    EXPECT_FALSE(certify_mesh(vertices, renumbered).convex) << (ring_first ? "ring first" : "ring last");
  }
}

// One convexity test (src/geometry/convexity.hpp) serves the criteria and the
// certificates: on every base, its level-3 subdivision and its d = 15
// barycentric refinement they decide alike, the refinements that fold (the
// tetrahedron's among them) included.
TEST(Bounds, CriteriaAndCertificatesDecideConvexityAlike) {
  int folded = 0;
  for (const auto& entry : catalogue()) {
    const Polyhedron p = make_polyhedron(entry.name);
    EXPECT_EQ(certify_mesh(p.vertices, p.faces).convex, !find_concave_edge(p.vertices, p.faces)) << entry.name;
    const SubdivisionMesh sub = subdivide(p, 3);
    const bool sub_convex = certify_mesh(sub.vertices, sub.faces.back()).convex;
    EXPECT_EQ(sub_convex, !find_concave_edge(sub.vertices, sub.faces.back())) << entry.name;
    const Polyhedron bary = barycentric_mesh(p, 15);
    const bool bary_convex = certify_barycentric(p, 15).convex;
    EXPECT_EQ(bary_convex, !find_concave_edge(bary.vertices, bary.faces)) << entry.name;
    EXPECT_EQ(bary_convex, certify_mesh(bary.vertices, bary.faces).convex) << entry.name;
    folded += !sub_convex + !bary_convex;
  }
  EXPECT_GT(folded, 0) << "some refinement folds, so both answers are exercised";
}

TEST(Bounds, DegenerateArgumentsAreRejected) {
  const Polyhedron p = make_polyhedron("cube");
  EXPECT_THROW(barycentric_error_bound(p, 0), std::invalid_argument);
  EXPECT_THROW(barycentric_mesh(p, 0), std::invalid_argument);
  // A frequency of 0 has no triangles: a bound of 0 would be a false certificate.
  EXPECT_THROW(certify_barycentric(p, 0), std::invalid_argument);
  EXPECT_THROW(subdivision_error_bound(p, -1), std::invalid_argument);
}

TEST(Bounds, CircumradiusOfTinyTriangles) {
  // At 32 bits the refined faces are about 3e-5 rad. The two computations
  // (sin^2 of the planar circumradius; the largest angle from the plane's
  // normal) agree to the noise of the vertices' lengths.
  const Vec3 a = normalized({1, 0, 0}), b = normalized({1, 3e-5, 0}), c = normalized({1, 1.5e-5, 2.6e-5});
  const double r = spherical_circumradius(a, b, c);
  EXPECT_NEAR(certified_angle_from_sin2(sin2_circumradius(a, b, c)), r, circumradius_noise(r));
  // Planar circumradius of an equilateral triangle of side s: s / sqrt 3.
  const Vec3 e0 = normalized({1, 0, 0}), e1 = normalized({0, 1, 0}), e2 = normalized({0, 0, 1});
  EXPECT_NEAR(sin2_circumradius(e0, e1, e2), 2.0 / 3, 1e-15);
  EXPECT_NEAR(spherical_circumradius(e0, e1, e2), std::acos(1 / std::sqrt(3.0)), 1e-15);
}

// A real gap, found by these tests and left for src/bounds/certificate.cpp: the
// certificate (asin of the planar circumradius, raised by a relative 1e-12)
// assumes unit vertices, but normalised doubles are unit only to ~2e-16. For
// the triangle below (R = 1.7e-5 rad, a 32-bit face) the largest angle from
// the face's circumcentre to a stored vertex is 1.73269291799e-05 (exact, by
// 50-digit arithmetic on the same doubles), the certificate says
// 1.73269230713e-05: 6e-12 rad (3.5e-7 relative) too small. At Table 1's
// 24-bit sizes the shortfall is ~5e-14 rad (disdyakis triacontahedron, d =
// 64). Far below the float allowance (6e-8 rad), but not the rigorous
// rounding the header promises. A margin of about 4e-16 / R absolute (on top
// of the relative 1e-12) would cover it.
TEST(Bounds, CertificateCoversTheVertexLengthError) {
  const Vec3 a = normalized({1, 0, 0}), b = normalized({1, 3e-5, 0}), c = normalized({1, 1.5e-5, 2.6e-5});
  const Vec3 n = face_normal(a, b, c);
  const double largest = std::max({angle_between(n, a), angle_between(n, b), angle_between(n, c)});
  EXPECT_GE(certified_angle_from_sin2(sin2_circumradius(a, b, c)), largest);
  EXPECT_GE(certify_mesh({a, b, c}, {Triangle{0, 1, 2}}).error_bound, largest);
}

// ---- the paper's printed rhombicuboctahedron 24-bit entry --------------------------

// eps_max * d is nearly constant in d for a base (the refined faces shrink
// like 1/d), so the 16- and 24-bit bounds of each Table 1 row scale by the
// ratio of their d. The paper's rhombicuboctahedron 24-bit figure, 0.204, is
// twice what d = 255 gives and what d = 127 (c = 7) gives to the printed
// digits. See docs/table1.md.
TEST(Bounds, BarycentricBoundScalesLikeOneOverD) {
  for (const char* name : {"cube", "octahedron", "dodecahedron", "icosahedron", "disdyakis-triacontahedron",
                           "rhombicuboctahedron", "covering-17", "covering-34"}) {
    const Polyhedron p = make_polyhedron(name);
    const auto d16 = barycentric_layout_for_bits(p.faces.size(), 16)->d;
    const auto d24 = barycentric_layout_for_bits(p.faces.size(), 24)->d;
    const double k16 = certify_barycentric(p, d16).error_bound * d16, k24 = certify_barycentric(p, d24).error_bound * d24;
    EXPECT_NEAR(k24 / k16, 1.0, 0.01) << name;
  }
  const Polyhedron r = make_polyhedron("rhombicuboctahedron");
  EXPECT_NEAR(degrees(certify_barycentric(r, 255).error_bound), 0.1018, 0.0001);
  EXPECT_NEAR(degrees(certify_barycentric(r, 127).error_bound), 0.204, 0.001);
}

// ---- brute force on the sphere ------------------------------------------------------

// Dense random directions and every face's circumcentre (the worst points):
// the nearest refined vertex, found exhaustively, is never farther than the
// certified bound, and the worst found comes within 1% of it (random points
// alone within a few percent).
TEST(BruteForce, NoDirectionIsFartherThanTheCertificate) {
  std::mt19937_64 rng(20070704);
  for (const char* name : {"icosahedron", "cube", "covering-17", "covering-34"}) {
    const Polyhedron base = make_polyhedron(name);
    for (const char* method : {"subdivision", "barycentric"}) {
      for (unsigned bits : {8u, 10u, 12u}) {
        SCOPED_TRACE(::testing::Message() << method << "/" << name << "/" << bits);
        const Refined refined = refine_for_bits(base, method, bits);
        const Certificate cert = certify_mesh(refined.vertices, refined.faces);
        const double eps = cert.error_bound;
        EXPECT_NEAR(refined.library_bound, eps, 1e-11 * eps);
        ASSERT_TRUE(cert.convex);
        const NearestGrid grid(refined.vertices, 1.05 * eps + 1e-9);
        const std::size_t samples = (bits == 10 ? 200'000 : 600'000) / scale();
        double worst_random = 0;
        for (std::size_t s = 0; s < samples; ++s) worst_random = std::max(worst_random, grid.nearest(random_unit(rng)));
        double worst_centre = 0;
        for (const Triangle& t : refined.faces) {
          const Vec3 a = refined.vertices[t[0]], b = refined.vertices[t[1]], c = refined.vertices[t[2]];
          Vec3 n = normalized(cross(b - a, c - a));
          if (dot(n, a + b + c) < 0) n = -n;
          worst_centre = std::max(worst_centre, grid.nearest(n));
        }
        EXPECT_LE(worst_random, eps + 1e-12);
        EXPECT_LE(worst_centre, eps + 1e-12);
        EXPECT_GE(std::max(worst_random, worst_centre), 0.99 * eps);
        // Random directions alone come near the bound too (deterministic seed).
        EXPECT_GE(worst_random, (scale() == 1 ? 0.95 : 0.8) * eps)
            << "random " << degrees(worst_random) << " vs certified " << degrees(eps);
      }
    }
  }
}

// The brute force itself can fail: a mesh with a vertex removed has a hole
// farther than its (now false) bound, and the search finds it.
TEST(BruteForce, TheSearchDetectsAFalseBound) {
  const Polyhedron base = make_polyhedron("icosahedron");
  Refined refined = refine_for_bits(base, "subdivision", 10);
  const double eps = refined.library_bound;
  std::vector<Vec3> fewer(refined.vertices.begin() + 1, refined.vertices.end());  // drop a base vertex
  const NearestGrid grid(fewer, 1.05 * eps + 1e-9);
  EXPECT_GT(grid.nearest(refined.vertices[0]), eps);
}
