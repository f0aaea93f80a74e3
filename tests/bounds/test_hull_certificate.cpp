// Hull certification (normpack/research/hull_certificate.hpp): Theorem 1 on the
// Qhull hull of a codec's decoded directions.
#include <gtest/gtest.h>

#include <cmath>

#include "normpack/research/catalogue.hpp"
#include "normpack/codec.hpp"
#include "normpack/research/hull_certificate.hpp"

using namespace normpack;

// For the paper's own methods on bases that stay convex, the hull of all
// decoded codes is their refined polyhedron: its bound equals the codec's
// error_bound() (certify_mesh / certify_barycentric).
TEST(HullCertificate, EqualsTheCodecBoundOfThePapersMethods) {
  for (const char* method : {"subdivision", "barycentric"})
    for (const char* base : {"covering-17", "covering-34", "icosahedron"})
      for (unsigned bits : {12u, 16u}) {
        const auto c = make_codec({method, base, bits});
        const HullCertificate h = certify_codec(*c);
        EXPECT_TRUE(h.origin_inside);
        EXPECT_EQ(h.unique, c->unique_normals()) << c->name();
        EXPECT_NEAR(h.error_bound, c->error_bound(), 1e-9 * c->error_bound()) << c->name();
      }
}

TEST(HullCertificate, TheOctahedron) {
  const Polyhedron p = make_polyhedron("octahedron");
  const HullCertificate h = certify_directions(p.vertices);
  EXPECT_EQ(h.unique, 6u);
  EXPECT_EQ(h.facets, 8u);
  EXPECT_NEAR(h.error_bound, std::acos(1 / std::sqrt(3.0)), 1e-12);
}

TEST(HullCertificate, MergesExactDuplicatesAndSignedZeros) {
  std::vector<Vec3> v = make_polyhedron("octahedron").vertices;
  v.push_back(v[0]);
  v.push_back({-0.0, 0.0, 1.0});
  v.push_back({0.0, -0.0, 1.0});
  EXPECT_EQ(certify_directions(v).unique, 6u);
}

// A hemisphere's directions do not surround the origin: the bound is
// meaningless and reported as such (pi).
TEST(HullCertificate, OriginOutside) {
  std::vector<Vec3> v;
  for (int i = 0; i < 40; ++i) {
    const double a = 0.7 * i, z = 0.1 + 0.8 * i / 40.0, r = std::sqrt(1 - z * z);
    v.push_back({r * std::cos(a), r * std::sin(a), z});
  }
  const HullCertificate h = certify_directions(v);
  EXPECT_FALSE(h.origin_inside);
  EXPECT_EQ(h.error_bound, kPi);
}

TEST(HullCertificate, RefusesMoreThan24Bits) {
  const auto c = make_codec({"octahedral", "", 26});
  EXPECT_THROW(certify_codec(*c), std::invalid_argument);
  EXPECT_THROW(c->error_bound(), std::domain_error);
}
