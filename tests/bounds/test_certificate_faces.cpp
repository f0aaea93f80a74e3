// certify_barycentric_faces: the certificate restricted to some base faces,
// which lets tests/codecs/test_frontier.cpp re-certify a 32-bit row on its worst
// face alone. What it must guarantee for that: the faces split the full
// certificate exactly (the worst face alone gives the full bound, bit for
// bit; every face gives at most it), so a row whose value or worst face is
// wrong cannot pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "normpack/research/refine.hpp"

using namespace normpack;

namespace {

std::vector<std::uint32_t> all_faces(const Polyhedron& p) {
  std::vector<std::uint32_t> f(p.faces.size());
  std::iota(f.begin(), f.end(), 0u);
  return f;
}

}  // namespace

TEST(CertificateFaces, WorstFaceAloneGivesTheFullBoundAndNoFaceExceedsIt) {
  for (const char* name : {"icosahedron", "covering-34", "lattice-115", "dodecahedron"}) {
    const Polyhedron p = make_polyhedron(name);
    for (std::uint32_t d : {1u, 7u, 40u}) {
      const Certificate full = certify_barycentric(p, d);
      ASSERT_LT(full.worst_face, p.faces.size()) << name;
      const std::uint32_t worst[] = {full.worst_face};
      EXPECT_EQ(certify_barycentric_faces(p, d, worst).error_bound, full.error_bound) << name << " d " << d;
      std::uint64_t triangles = 0;
      double largest = 0;
      for (std::uint32_t f = 0; f < p.faces.size(); ++f) {
        const std::uint32_t one[] = {f};
        const Certificate c = certify_barycentric_faces(p, d, one);
        EXPECT_LE(c.error_bound, full.error_bound) << name << " face " << f;
        EXPECT_EQ(c.worst_face, f);
        EXPECT_EQ(c.faces, std::uint64_t{d} * d);
        triangles += c.faces;
        largest = std::max(largest, c.error_bound);
      }
      EXPECT_EQ(triangles, full.faces);
      EXPECT_EQ(largest, full.error_bound);
    }
  }
}

TEST(CertificateFaces, AllFacesTogetherAreTheFullCertificateButTheBaseEdges) {
  const Polyhedron p = make_polyhedron("lattice-70");
  const Certificate full = certify_barycentric(p, 25);
  const Certificate parts = certify_barycentric_faces(p, 25, all_faces(p));
  EXPECT_EQ(parts.error_bound, full.error_bound);
  EXPECT_EQ(parts.worst_face, full.worst_face);
  EXPECT_EQ(parts.faces, full.faces);
  EXPECT_EQ(parts.all_acute, full.all_acute);
  EXPECT_TRUE(!full.convex || parts.convex);  // the parts check a subset of the edges
}

TEST(CertificateFaces, FacesDiffer) {
  // Were the per-face bound the global one, the tests above could not fail:
  // on an irregular base some face is strictly below the worst.
  const Polyhedron p = make_polyhedron("covering-34");
  const Certificate full = certify_barycentric(p, 12);
  bool some_lower = false;
  for (std::uint32_t f = 0; f < p.faces.size(); ++f) {
    const std::uint32_t one[] = {f};
    some_lower = some_lower || certify_barycentric_faces(p, 12, one).error_bound < full.error_bound * (1 - 1e-3);
  }
  EXPECT_TRUE(some_lower);
}

TEST(CertificateFaces, RejectsBadArguments) {
  const Polyhedron p = make_polyhedron("icosahedron");
  const std::uint32_t out_of_range[] = {20};
  const std::uint32_t zero[] = {0};
  EXPECT_THROW(certify_barycentric_faces(p, 4, out_of_range), std::invalid_argument);
  EXPECT_THROW(certify_barycentric_faces(p, 0, zero), std::invalid_argument);
  EXPECT_EQ(certify_barycentric_faces(p, 4, {}).error_bound, 0.0);  // nothing certified, nothing claimed
}
