// Dense barycentric and geodesic codes: the exact numbering (every lattice
// point one code, none unused), round trips, the certified bound under
// adversarial inputs, nearest-code optimality, and the bound against the
// convex hull of every decoded direction.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>
#include <set>
#include <unordered_set>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "core/codec_core.hpp"
#include "normpack/research/dense.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/hull_certificate.hpp"
#include "normpack/research/refine.hpp"
#include "test_support.hpp"

using namespace normpack;
using normpack_test::random_unit;

namespace {

using Config = normpack_test::CodecConfig;
using normpack_test::label;
using normpack_test::test_name;

const Config kConfigs[] = {
    {"dense-barycentric", "tetrahedron", 8},  {"dense-barycentric", "octahedron", 12},
    {"dense-barycentric", "icosahedron", 13}, {"dense-barycentric", "covering-34", 12},
    {"dense-barycentric", "covering-34", 16}, {"dense-barycentric", "dodecahedron", 16},
    {"dense-barycentric", "covering-17", 15}, {"geodesic", "covering-34", 12},
    {"geodesic", "covering-34", 16},          {"geodesic", "icosahedron", 14},
};

Float3 jiggle(Vec3 v, std::mt19937_64& rng) {
  Float3 f = to_float3(v);
  std::uniform_int_distribution<int> step(-4, 4);
  for (float* x : {&f.x, &f.y, &f.z}) {
    int s = step(rng);
    for (; s > 0; --s) *x = std::nextafter(*x, 2.0f);
    for (; s < 0; ++s) *x = std::nextafter(*x, -2.0f);
  }
  return f;
}

class Dense : public ::testing::TestWithParam<Config> {};

TEST_P(Dense, EveryCodeIsADistinctDirectionAndRoundTrips) {
  const Config c = GetParam();
  const auto codec = make_codec({c.method, c.base, c.bits});
  const Polyhedron base = make_polyhedron(c.base);
  const std::uint64_t F = base.faces.size();
  const std::uint32_t d = *dense_frequency_for_bits(F, c.bits);
  ASSERT_EQ(codec->unique_normals(), F * d * d / 2 + 2);
  ASSERT_LE(codec->unique_normals(), std::uint64_t{1} << c.bits);
  ASSERT_GT(dense_code_count(F, d + 1), std::uint64_t{1} << c.bits) << "d is not the largest that fits";
  std::set<std::array<double, 3>> seen;
  for (std::uint64_t code = 0; code < (std::uint64_t{1} << c.bits); ++code) {
    const auto k = static_cast<std::uint32_t>(code);
    if (code >= codec->unique_normals()) {
      ASSERT_FALSE(codec->is_valid(k));
      continue;
    }
    ASSERT_TRUE(codec->is_valid(k));
    const Vec3 v = codec->direction(k);
    ASSERT_NEAR(norm(v), 1.0, 1e-15);
    ASSERT_TRUE(seen.insert({v.x, v.y, v.z}).second) << "code " << code << " repeats a direction";
    ASSERT_EQ(core(*codec).encode_unit(v), k) << "code " << code;
  }
  EXPECT_EQ(seen.size(), codec->unique_normals());
}

TEST_P(Dense, BoundHoldsOnAdversarialInputs) {
  const Config c = GetParam();
  const auto codec = make_codec({c.method, c.base, c.bits});
  const double bound = codec->error_bound() + codec->float_allowance();
  // The refined mesh from the codec's own decoded directions: the hull.
  std::vector<Vec3> dirs;
  for (std::uint32_t k = 0; k < codec->unique_normals(); ++k) dirs.push_back(codec->direction(k));
  const auto facets = convex_hull(dirs, HullFacets::triangulated);
  std::mt19937_64 rng(7);
  std::vector<Float3> in;
  for (const Vec3& v : dirs) in.push_back(jiggle(v, rng));
  for (const auto& t : facets) {
    const Vec3 a = dirs[t[0]], b = dirs[t[1]], cc = dirs[t[2]];
    in.push_back(to_float3(face_normal(a, b, cc)));
    for (int r = 0; r < 2; ++r) in.push_back(jiggle(face_normal(a, b, cc), rng));
    in.push_back(jiggle(normalized(a + b), rng));
    in.push_back(jiggle(normalized(b + cc), rng));
    in.push_back(jiggle(normalized(cc + a), rng));
  }
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) in.push_back(to_float3(normalized(Vec3{double(x), double(y), double(z)})));
  for (int i = 0; i < 100000; ++i) in.push_back(to_float3(random_unit(rng)));
  double worst = 0;
  for (const Float3& f : in) {
    const auto code = codec->encode(f);
    ASSERT_TRUE(code.has_value());
    worst = std::max(worst, angle_between(to_vec3(f), to_vec3(*codec->decode(*code))));
  }
  EXPECT_LE(worst, bound) << label(c);
  EXPECT_GT(worst, 0.9 * codec->error_bound()) << "the bound is not tight: " << label(c);
}

TEST_P(Dense, HullBoundEqualsLatticeBound) {
  const Config c = GetParam();
  const auto codec = make_codec({c.method, c.base, c.bits});
  if (!codec->encodes_nearest()) GTEST_SKIP() << "refinement not certified convex and acute";
  const HullCertificate h = certify_codec(*codec);
  EXPECT_EQ(h.unique, codec->unique_normals());
  EXPECT_NEAR(h.error_bound, codec->error_bound(), 1e-9 * codec->error_bound());
}

TEST_P(Dense, NearestCodeAgainstBruteForce) {
  const Config c = GetParam();
  if (c.bits > 14) GTEST_SKIP() << "brute force only at small budgets";
  const auto codec = make_codec({c.method, c.base, c.bits});
  if (!codec->encodes_nearest()) GTEST_SKIP() << "not certified nearest";
  std::mt19937_64 rng(11);
  for (int i = 0; i < 3000; ++i) {
    const Vec3 n = random_unit(rng);
    double best = -2;
    for (std::uint32_t k = 0; k < codec->unique_normals(); ++k) best = std::max(best, dot(n, codec->direction(k)));
    EXPECT_GE(dot(n, codec->direction(core(*codec).encode_unit(n))), best - 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Codecs, Dense, ::testing::ValuesIn(kConfigs),
                         [](const auto& info) { return test_name(info.param); });

TEST(DenseNumbering, InteriorRankIsABijection) {
  for (std::uint64_t d = 3; d <= 120; ++d) {
    std::uint64_t expect = 0;
    std::vector<bool> hit((d - 1) * (d - 2) / 2, false);
    for (std::uint64_t j = 1; j < d; ++j)
      for (std::uint64_t k = 1; j + k < d; ++k) {
        const std::uint64_t r = dense_interior_rank(j, k);
        ASSERT_LT(r, hit.size());
        ASSERT_FALSE(hit[r]);
        hit[r] = true;
        const auto w = dense_interior_unrank(r);
        ASSERT_EQ(w.j, j);
        ASSERT_EQ(w.k, k);
        ++expect;
      }
    ASSERT_EQ(expect, hit.size());
  }
  // Random points of the largest frequencies (32 bits on 4 faces: d = 46340).
  std::mt19937_64 rng(3);
  for (std::uint64_t d : {46340ull, 11585ull, 8191ull, 1ull << 20}) {
    std::uniform_int_distribution<std::uint64_t> pick(1, d - 2);
    for (int t = 0; t < 200000; ++t) {
      const std::uint64_t j = pick(rng);
      const std::uint64_t k = std::uniform_int_distribution<std::uint64_t>(1, d - 1 - j)(rng);
      const auto w = dense_interior_unrank(dense_interior_rank(j, k));
      ASSERT_EQ(w.j, j);
      ASSERT_EQ(w.k, k);
    }
    // The ends of every triangular row near the top, where a rounded square
    // root would be wrong.
    for (std::uint64_t n = d - 200; n < d - 2; ++n)
      for (std::uint64_t r : {n * (n + 1) / 2, n * (n + 1) / 2 + n}) {
        const auto w = dense_interior_unrank(r);
        ASSERT_EQ(dense_interior_rank(w.j, w.k), r);
      }
  }
}

TEST(DenseNumbering, FrequenciesOfTheIssue) {
  EXPECT_EQ(*dense_frequency_for_bits(64, 16), 45u);   // covering-34
  EXPECT_EQ(*dense_frequency_for_bits(64, 24), 724u);
  EXPECT_EQ(*dense_frequency_for_bits(60, 16), 46u);   // centroid-split dodecahedron
  EXPECT_FALSE(dense_frequency_for_bits(64, 4).has_value());
  for (unsigned b = 6; b <= 32; ++b)
    for (std::uint64_t F : {4ull, 8ull, 20ull, 60ull, 64ull, 86ull, 256ull}) {
      const auto d = dense_frequency_for_bits(F, b);
      if (!d) continue;
      EXPECT_LE(dense_code_count(F, *d), std::uint64_t{1} << b);
      EXPECT_GT(dense_code_count(F, *d + 1), std::uint64_t{1} << b);
    }
}

TEST(DenseNumbering, AnyFrequencyRoundTripsAndMatchesTheCertificate) {
  const Polyhedron base = make_polyhedron("covering-34");
  for (std::uint32_t d : {1u, 2u, 3u, 7u, 30u}) {
    const auto codec = make_dense_barycentric_codec(base, 16, d);
    ASSERT_EQ(codec->unique_normals(), 32ull * d * d + 2);
    for (std::uint32_t k = 0; k < codec->unique_normals(); ++k) ASSERT_EQ(core(*codec).encode_unit(codec->direction(k)), k);
    EXPECT_EQ(codec->error_bound(), certify_barycentric(base, d).error_bound);
  }
  EXPECT_THROW(make_dense_barycentric_codec(base, 16, 46), std::invalid_argument);
}

TEST(DenseNumbering, IssueFigures) {
  // covering-34: d = 45 at 16 bits, about 0.523 degrees.
  const auto c = make_codec({"dense-barycentric", "covering-34", 16});
  EXPECT_NEAR(degrees(c->error_bound()), 0.523, 0.002);
  const auto p = make_codec({"dense-barycentric", "dodecahedron", 16});
  EXPECT_NEAR(degrees(p->error_bound()), 0.521, 0.002);
}

}  // namespace
