// The compiled frontier (src/codecs/frontier_table.inc): every row up to 24 bits is
// re-certified here in full, and every row above on a sample of its base
// faces (below), so a stale or wrong entry fails; and the two lookups.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "normpack/codec.hpp"
#include "normpack/research/dense.hpp"
#include "normpack/frontier.hpp"
#include "normpack/research/frontier.hpp"
#include "test_support.hpp"

using namespace normpack;

TEST(Frontier, RowsUpTo24BitsAreTheirCodecsCertifiedBounds) {
  int checked = 0;
  for (const FrontierEntry& e : frontier_table()) {
    if (e.bits > 24) continue;
    // A dense row's codec reports the row itself (below): certify it here.
    double certified = 0;
    if (std::string(e.method) == "dense-barycentric") {
      const Polyhedron base = make_polyhedron(e.base);
      certified = certify_barycentric(base, *dense_frequency_for_bits(base.faces.size(), e.bits)).error_bound;
    } else {
      certified = make_codec({e.method, e.base, e.bits})->error_bound();
    }
    EXPECT_NEAR(certified, e.error_bound, 1e-11 * e.error_bound)  // the certificate rounds up by 1e-12
        << e.method << " " << e.base << " " << e.bits << ": stale row, rerun `normpack frontier --recompute --write src`";
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

// A row above 24 bits takes from seconds to minutes to certify in full
// (8.6 G lattice triangles at 32 bits); the generator did that. Here each is
// re-certified on a few of its base faces, with the same code
// (certify_barycentric_faces splits the full certificate exactly,
// tests/bounds/test_certificate_faces.cpp):
//  - its recorded worst face must give the row's bound exactly. Any change to
//    the base's points, the frequency, the decoder's arithmetic or the
//    certificate's moves that face's value, so a stale row fails.
//  - the three faces that are worst for the same base at 24 bits (each face
//    certified alone there: cheap), and one face picked by a hash of the
//    budget, must give at most the row's bound. A row that understates its
//    bound has a face worse than its recorded one. Which faces are worst is
//    set by the distortion of the base's central projection, which the
//    lattice already resolves at 24 bits; faces within a hair of each other
//    trade places between budgets (on covering-130, faces 92 and 211), so the
//    suspects are the few at the top at 24 bits, not only the first.
TEST(Frontier, RowsAbove24BitsHoldOnTheirWorstFaceAndASample) {
  int checked = 0;
  // Per base: its faces by their bound at 24 bits, worst first.
  std::map<std::string, std::vector<std::uint32_t>> ranked_at_24;
  for (const FrontierEntry& e : frontier_table()) {
    if (e.bits <= 24) continue;
    ASSERT_STREQ(e.method, "dense-barycentric") << e.bits << ": only dense rows are certified past 24 bits";
    const Polyhedron base = make_polyhedron(e.base);
    ASSERT_LT(e.worst_face, base.faces.size()) << e.base << " " << e.bits << ": the row names no worst face";
    const auto d = dense_frequency_for_bits(base.faces.size(), e.bits);
    ASSERT_TRUE(d.has_value());
    const std::uint32_t worst[] = {e.worst_face};
    EXPECT_NEAR(certify_barycentric_faces(base, *d, worst).error_bound, e.error_bound, 1e-11 * e.error_bound)
        << e.base << " " << e.bits << ": stale row, rerun `normpack frontier --recompute` (docs/bounds.md)";
    auto& ranked = ranked_at_24[e.base];
    if (ranked.empty()) {
      const std::uint32_t d24 = *dense_frequency_for_bits(base.faces.size(), 24);
      std::vector<std::pair<double, std::uint32_t>> by_bound;
      for (std::uint32_t f = 0; f < base.faces.size(); ++f) {
        const std::uint32_t one[] = {f};
        by_bound.push_back({-certify_barycentric_faces(base, d24, one).error_bound, f});
      }
      std::sort(by_bound.begin(), by_bound.end());
      for (const auto& [neg, f] : by_bound) ranked.push_back(f);
    }
    // Fewer suspects under the sanitizers (NORMPACK_TEST_SCALE), where each
    // face costs ten times more.
    const std::size_t suspects = normpack_test::scale() == 1 ? 3 : 1;
    std::set<std::uint32_t> sample(ranked.begin(), ranked.begin() + std::min(suspects, ranked.size()));
    if (normpack_test::scale() == 1)
      sample.insert(static_cast<std::uint32_t>((e.bits * 2654435761u) % base.faces.size()));
    sample.erase(e.worst_face);
    for (std::uint32_t f : sample) {
      const std::uint32_t one[] = {f};
      EXPECT_LE(certify_barycentric_faces(base, *d, one).error_bound, e.error_bound * (1 + 1e-11))
          << e.base << " " << e.bits << ": face " << f << " is worse than the row's bound";
    }
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

// A codec of a dense frontier row reports the row's bound, proved by the two
// tests above, instead of certifying at run time (a minute at 32 bits: this
// test would run past its TIMEOUT); a base that only shares a row's name, or
// another frequency, is certified as any other.
TEST(Frontier, DenseRowCodecsTakeTheCompiledBound) {
  for (const FrontierEntry& e : frontier_table()) {
    if (std::string(e.method) != "dense-barycentric") continue;
    EXPECT_EQ(make_codec({e.method, e.base, e.bits})->error_bound(), e.error_bound) << e.base << " " << e.bits;
  }
  const FrontierEntry* row = nullptr;
  for (const FrontierEntry& e : frontier_table())
    if (std::string(e.method) == "dense-barycentric" && e.bits == 12) row = &e;
  ASSERT_NE(row, nullptr);
  Polyhedron impostor = make_polyhedron("icosahedron");
  impostor.name = row->base;
  const auto d = *dense_frequency_for_bits(impostor.faces.size(), 12);
  const auto codec = make_dense_barycentric_codec(impostor, 12);
  EXPECT_EQ(codec->error_bound(), certify_barycentric(impostor, d).error_bound);
  EXPECT_NE(codec->error_bound(), row->error_bound);
  const Polyhedron own = make_polyhedron(row->base);
  const auto own_d = *dense_frequency_for_bits(own.faces.size(), 12);
  const auto coarser = make_dense_barycentric_codec(own, 12, own_d - 1);
  EXPECT_EQ(coarser->error_bound(), certify_barycentric(own, own_d - 1).error_bound);
}

// Every budget has a certified table-free row, so `normpack best` and
// `normpack frontier` never certify at run time; and the table-free
// acceptance targets of issue 7 hold (degrees: 0.518 at 16 bits, 0.0319 at
// 24, 0.00199 at 32).
TEST(Frontier, EveryBudgetHasACompiledRowAndTheTargetsHold) {
  for (unsigned b = kFrontierMinBits; b <= kFrontierMaxBits; ++b) {
    bool found = false;
    for (const FrontierEntry& e : frontier_table()) found = found || (e.bits == b && e.table_free);
    EXPECT_TRUE(found) << b << " bits";
  }
  const double deg = 3.14159265358979323846 / 180;
  EXPECT_LT(best_codec(16, true)->error_bound, 0.518 * deg);
  EXPECT_LT(best_codec(24, true)->error_bound, 0.0319 * deg);
  EXPECT_LT(best_codec(32, true)->error_bound, 0.00199 * deg);
}

TEST(Frontier, LookupsAreConsistent) {
  for (unsigned b = kFrontierMinBits; b <= kFrontierMaxBits; ++b) {
    const auto f = best_codec(b, true);
    const auto t = best_codec(b, false);
    if (!f || !t) continue;
    EXPECT_TRUE(f->table_free);
    EXPECT_LE(t->error_bound, f->error_bound);
    EXPECT_EQ(f->spec.bits, b);
  }
  EXPECT_FALSE(best_codec(7, false).has_value());
  EXPECT_FALSE(best_codec(33, false).has_value());
  EXPECT_FALSE(fewest_bits_for_error(-1, false).has_value());
  EXPECT_FALSE(fewest_bits_for_error(NAN, false).has_value());
  EXPECT_FALSE(fewest_bits_for_error(1e-9, false).has_value());
  // One degree: the fewest bits whose bound is <= 1 degree, and one bit less does not reach it.
  const double one = 3.14159265358979323846 / 180;
  const auto c = fewest_bits_for_error(one, true);
  ASSERT_TRUE(c.has_value());
  EXPECT_LE(c->error_bound, one);
  const auto below = best_codec(c->spec.bits - 1, true);
  if (below) EXPECT_GT(below->error_bound, one);
}
