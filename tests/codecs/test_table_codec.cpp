// The table method's optimised 16-bit table (base lattice-115,
// src/codecs/own/table_codec.cpp): its bound re-certified through
// Qhull, every code round-tripped, adversarial inputs at every hull face's
// circumcentre, and nearest-code encoding against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "normpack/research/certificate.hpp"
#include "core/codec_core.hpp"
#include "normpack/research/covering.hpp"
#include "normpack/frontier.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/hull_certificate.hpp"
#include "test_support.hpp"

using namespace normpack;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180;

const Codec& codec() {
  static const auto c = make_codec({"table", "lattice-115", 16});
  return *c;
}

double angle(Vec3 a, Vec3 b) { return std::atan2(norm(cross(a, b)), dot(a, b)); }

std::vector<Vec3> table() {
  std::vector<Vec3> t(65536);
  for (std::uint32_t c = 0; c < 65536; ++c) t[c] = codec().direction(c);
  return t;
}

}  // namespace

TEST(TableCodec, OnlySixteenBits) {
  EXPECT_THROW(make_codec({"table", "lattice-115", 15}), std::invalid_argument);
  EXPECT_THROW(make_codec({"table", "lattice-115", 17}), std::invalid_argument);
  EXPECT_THROW(make_codec({"table", "covering-34", 16}), std::invalid_argument);
  EXPECT_EQ(codec().unique_normals(), 65536u);
  EXPECT_TRUE(codec().encodes_nearest());
  EXPECT_TRUE(codec().bound_covers_encoder());
}

// The table is fixed forever: a hash of every decoded direction's bits.
TEST(TableCodec, TableIsPinned) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint32_t c = 0; c < 65536; ++c) {
    const Vec3 d = codec().direction(c);
    for (double x : {d.x, d.y, d.z}) {
      std::uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
  }
  EXPECT_EQ(h, 0x2fc8a3fae521defcull) << "the table's directions changed: decoding must stay identical";
}

TEST(TableCodec, BoundIsTheQhullCertificateAndBeatsTheTarget) {
  const HullCertificate h = certify_codec(codec());
  EXPECT_EQ(h.valid_codes, 65536u);
  EXPECT_EQ(h.unique, 65536u);
  EXPECT_EQ(h.hull_vertices, 65536u);
  EXPECT_TRUE(h.origin_inside);
  // The codec computes Theorem 1 on its own hull of the same points.
  EXPECT_NEAR(h.error_bound, codec().error_bound(), 1e-12 * h.error_bound);
  // The codec's bound is compiled in (the frontier row): it must never be
  // below the certificate of its own points.
  EXPECT_GE(codec().error_bound(), h.error_bound);
  EXPECT_LE(codec().error_bound(), 0.505 * kDeg);  // issue 7: at most 0.505 degrees with a table
  EXPECT_GT(codec().error_bound(), fejes_toth_bound(65536));
  // Below dense lattice-115, the best table-free 16-bit codec.
  EXPECT_LT(codec().error_bound(), make_codec({"dense-barycentric", "lattice-115", 16})->error_bound());
}

TEST(TableCodec, EveryCodeRoundTrips) {
  const std::size_t step = normpack_test::scale();
  for (std::uint32_t c = 0; c < 65536; c += static_cast<std::uint32_t>(step)) {
    const Vec3 d = codec().direction(c);
    ASSERT_NEAR(norm(d), 1.0, 1e-15);
    ASSERT_EQ(core(codec()).encode_unit(d), c);
    const auto f = codec().decode(c);
    ASSERT_TRUE(f.has_value());
    EXPECT_LE(angle(to_vec3(*f), d), codec().float_allowance());
    ASSERT_EQ(codec().encode(*f), std::optional<std::uint32_t>(c));
  }
}

// The worst inputs are the circumcentres of the hull's faces (the Voronoi
// vertices): each, and copies moved by a few ulps, must stay within the
// bound, and their code must be as near as any of the face's three points.
TEST(TableCodec, CircumcentresStayWithinTheBound) {
  const std::vector<Vec3> t = table();
  const auto loops = convex_hull(t, HullFacets::triangulated);
  ASSERT_EQ(loops.size(), 2u * 65536 - 4);
  const double bound = codec().error_bound();
  double worst = 0;
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> ulps(-4, 4);
  for (std::size_t f = 0; f < loops.size(); f += normpack_test::scale()) {
    const Vec3 a = t[loops[f][0]], b = t[loops[f][1]], c = t[loops[f][2]];
    const Vec3 cc = normalized(cross(b - a, c - a));
    for (int k = 0; k < 3; ++k) {
      Vec3 in = cc;
      if (k > 0)
        for (double* x : {&in.x, &in.y, &in.z})
          for (int u = ulps(rng); u != 0; u += u > 0 ? -1 : 1) *x = std::nextafter(*x, u > 0 ? 2.0 : -2.0);
      const Vec3 n = normalized(in);
      const Vec3 got = codec().direction(*codec().encode(n));
      const double e = angle(n, got);
      worst = std::max(worst, e);
      ASSERT_LE(e, bound + codec().float_allowance()) << "face " << f;
      ASSERT_GE(dot(n, got), std::max({dot(n, a), dot(n, b), dot(n, c)}) - 1e-15) << "face " << f;
    }
  }
  EXPECT_GT(worst, 0.99 * bound);  // the circumcentres do reach the bound
}

TEST(TableCodec, EncodesTheNearestCode) {
  const std::vector<Vec3> t = table();
  std::mt19937_64 rng(16);
  const std::size_t samples = 3000 / normpack_test::scale();
  for (std::size_t s = 0; s < samples; ++s) {
    const Vec3 n = normpack_test::random_unit(rng);
    double best = -2;
    for (const Vec3& p : t) best = std::max(best, dot(n, p));
    const std::uint32_t code = core(codec()).encode_unit(n);
    ASSERT_GE(dot(n, t[code]), best - 1e-15) << s;
  }
}

TEST(TableCodec, IsTheSixteenBitFrontierRow) {
  const auto b = best_codec(16, false);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->spec.method, "table");
  EXPECT_EQ(b->spec.base, "lattice-115");
  EXPECT_FALSE(b->table_free);
  EXPECT_NEAR(b->error_bound, codec().error_bound(), 1e-11 * b->error_bound);
  EXPECT_EQ(best_codec(16, true)->spec.method, "dense-barycentric");
}
