// The comparison methods (the paper's Table 3 and today's table-free
// codecs): decoding, validity, round trips, measured errors, the Table 3
// figures at 16 bits, and the octahedral codes against meshoptimizer.
#include <gtest/gtest.h>
#include <meshoptimizer.h>

#include <cmath>
#include <cstring>
#include <random>

#include "core/codec_core.hpp"
#include "normpack/research/encoder_error.hpp"
#include "normpack/research/hull_certificate.hpp"
#include "test_support.hpp"

using namespace normpack;

namespace {

struct Method {
  const char* name;
  const char* base;
  // Documented worst encoder error, in units of the code-set hull bound:
  // the measured worst of the method's own encoder stays below this
  // multiple (table3 prints both; docs/methods.md).
  double max_over_hull;
  bool idempotent;  // encode(direction(c)) gives back a code of the same direction
};

const Method kMethods[] = {
    {"bifs", "", 1.25, true},
    {"healpix", "", 1.5, true},
    {"cube", "", 1.05, true},
    {"spherical", "", 1.05, true},
    {"deering", "", 1.1, true},
    {"octahedron", "", 1.1, true},
    {"3dmc", "", 1.1, true},
    // Coarse-level codes re-encode to the finest level: not idempotent.
    {"pnorms", "", 1.15, false},
    // A code reachable only from its cell's inner corner decodes to a
    // direction whose largest component may lie on another axis.
    {"projection", "", 1.5, false},
    {"octahedral", "", 1.6, true},
    {"octahedral-precise", "", 1.05, true},
    {"fibonacci", "", 1.05, true},
};

std::unique_ptr<Codec> make(const Method& m, unsigned bits) { return make_codec({m.name, m.base, bits}); }

}  // namespace

TEST(Methods, EveryMethodIsRegistered) {
  for (const Method& m : kMethods) {
    bool found = false;
    for (const auto& info : codec_methods()) found = found || info.name == m.name;
    EXPECT_TRUE(found) << m.name;
  }
}

TEST(Methods, RejectImpossibleBudgets) {
  for (const Method& m : kMethods) {
    EXPECT_THROW(make(m, 2), std::invalid_argument) << m.name;
    EXPECT_THROW(make(m, 33), std::invalid_argument) << m.name;
    try {
      make(m, 40);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("bits"), std::string::npos) << e.what();
    }
  }
}

// Every code at small budgets: unit length, is_valid consistent with
// decode, encode of a decoded direction gives a code of the same direction,
// unique_normals() equal to the distinct directions the hull counted.
TEST(Methods, DecodeValidityRoundTripAndCounts) {
  for (const Method& m : kMethods)
    for (unsigned bits : {8u, 11u, 14u}) {
      const auto c = make(m, bits);
      std::uint64_t valid = 0, mismatches = 0;
      for (std::uint64_t code = 0; code < (std::uint64_t{1} << bits); ++code) {
        const auto k = static_cast<std::uint32_t>(code);
        const bool ok = c->is_valid(k);
        EXPECT_EQ(ok, c->decode(k).has_value());
        if (!ok) continue;
        ++valid;
        const Vec3 d = c->direction(k);
        ASSERT_NEAR(norm(d), 1.0, 1e-15) << c->name() << " code " << k;
        const std::uint32_t again = core(*c).encode_unit(d);
        ASSERT_TRUE(c->is_valid(again)) << c->name() << " encoded an invalid code";
        if (m.idempotent && angle_between(c->direction(again), d) > 1e-9) ++mismatches;
      }
      EXPECT_EQ(mismatches, 0u) << c->name();
      EXPECT_FALSE(c->is_valid(static_cast<std::uint32_t>(std::uint64_t{1} << bits) | 0u) && bits < 32)
          << c->name() << ": a code of more than b bits is valid";
      const HullCertificate h = certify_codec(*c);
      EXPECT_EQ(h.valid_codes, valid);
      EXPECT_EQ(h.unique, c->unique_normals()) << c->name();
      EXPECT_TRUE(h.origin_inside) << c->name();
    }
}

// The measured worst error of each method's own encoder over random inputs
// stays under its documented multiple of the code-set bound.
TEST(Methods, MeasuredErrorWithinDocumentedFigure) {
  for (const Method& m : kMethods)
    for (unsigned bits : {10u, 16u}) {
      const auto c = make(m, bits);
      const double hull = c->error_bound();
      const EncoderError e = measure_encoder_error(*c, 400'000 / normpack_test::scale(), 7, bits == 10);
      EXPECT_LE(e.max(), m.max_over_hull * hull) << c->name() << ": measured " << degrees(e.max()) << " deg, hull "
                                                  << degrees(hull) << " deg";
    }
}

// Table 3 at 16 bits: unique counts exactly and eps_max within 2%.
TEST(Methods, Table3At16Bits) {
  struct Row { const char* method; std::uint64_t unique; double eps_deg; };
  for (const Row& r : {Row{"spherical", 65026, 0.787}, Row{"cube", 64896, 0.779}, Row{"healpix", 49154, 0.682},
                       Row{"bifs", 64896, 0.612}, Row{"deering", 24578, 1.26}, Row{"octahedron", 32768, 1.26},
                       Row{"pnorms", 27200, 1.36}}) {
    const auto c = make_codec({r.method, "", 16});
    const HullCertificate h = certify_codec(*c);
    EXPECT_EQ(h.unique, r.unique) << r.method;
    EXPECT_NEAR(degrees(h.error_bound), r.eps_deg, 0.02 * r.eps_deg) << r.method;
  }
}

// HEALPix: without the two pole codes the centres leave a 0.731 degree hole
// at each pole (nside 64); the poles are codes 12 nside^2 and +1.
TEST(Methods, HealpixPoles) {
  const auto c = make_codec({"healpix", "", 16});
  EXPECT_EQ(c->direction(12 * 64 * 64), (Vec3{0, 0, 1}));
  EXPECT_EQ(c->direction(12 * 64 * 64 + 1), (Vec3{0, 0, -1}));
  EXPECT_FALSE(c->is_valid(12 * 64 * 64 + 2));
  double nearest = kPi;
  for (std::uint32_t k = 0; k < 12 * 64 * 64; ++k) nearest = std::min(nearest, angle_between(c->direction(k), {0, 0, 1}));
  EXPECT_NEAR(degrees(nearest), 0.731, 0.001);
  EXPECT_EQ(*c->encode(Vec3{0, 0, 1}), 12u * 64 * 64);
  EXPECT_EQ(*c->encode(Vec3{1e-9, 0, -1}), 12u * 64 * 64 + 1);
}

// The octahedral codes are meshoptimizer's, bit for bit, at K = bits / 2;
// only inputs within float rounding of a .5 tie may differ (meshoptimizer
// rounds in float, normpack in double).
TEST(Methods, OctahedralMatchesMeshoptimizer) {
  std::mt19937_64 rng(3);
  for (unsigned bits : {8u, 12u, 16u, 20u, 32u}) {
    const auto c = make_codec({"octahedral", "", bits});
    const int k = static_cast<int>(bits / 2);
    const std::size_t n = 100'000;
    std::vector<float> in(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 v = normpack_test::random_unit(rng);
      in[4 * i] = static_cast<float>(v.x), in[4 * i + 1] = static_cast<float>(v.y),
      in[4 * i + 2] = static_cast<float>(v.z), in[4 * i + 3] = 0;
    }
    std::size_t ties = 0, differ = 0;
    std::vector<std::int16_t> out16(4 * n);
    std::vector<std::int8_t> out8(4 * n);
    if (k <= 8) meshopt_encodeFilterOct(out8.data(), n, 4, k, in.data());
    else meshopt_encodeFilterOct(out16.data(), n, 8, k, in.data());
    const std::uint32_t mask = (std::uint32_t{1} << k) - 1;
    const double s = (1 << (k - 1)) - 1;
    for (std::size_t i = 0; i < n; ++i) {
      const int X = k <= 8 ? out8[4 * i] : out16[4 * i], Y = k <= 8 ? out8[4 * i + 1] : out16[4 * i + 1];
      const std::uint32_t expect = (static_cast<std::uint32_t>(X) & mask) | ((static_cast<std::uint32_t>(Y) & mask) << k);
      const auto got = c->encode(Float3{in[4 * i], in[4 * i + 1], in[4 * i + 2]});
      ASSERT_TRUE(got.has_value());
      if (*got == expect) continue;
      ++differ;
      // Allowed only next to a tie: the exact scaled coordinate within 1e-4 of k + 0.5.
      const Vec3 u = normalized(Vec3{in[4 * i], in[4 * i + 1], in[4 * i + 2]});
      const double l1 = std::abs(u.x) + std::abs(u.y) + std::abs(u.z);
      double fx = u.x / l1, fy = u.y / l1;
      if (u.z < 0) {
        const double ox = fx, oy = fy;
        fx = (1 - std::abs(oy)) * (ox >= 0 ? 1 : -1);
        fy = (1 - std::abs(ox)) * (oy >= 0 ? 1 : -1);
      }
      auto near_tie = [&](double f) { const double t = std::abs(f * s); return std::abs(t - std::floor(t) - 0.5) < 1e-4 * std::max(1.0, s / 128); };
      if (near_tie(fx) || near_tie(fy)) ++ties;
    }
    EXPECT_EQ(differ, ties) << bits << " bits: " << differ << " codes differ, " << ties << " of them at ties";
    EXPECT_LE(differ, k == 16 ? n / 200 : n / 1000) << bits;  // float rounding of meshoptimizer at K = 16
  }
}

// At 32 bits the octahedral code is meshoptimizer's first two int16, read
// as one little-endian uint32.
TEST(Methods, OctahedralLayoutAt32Bits) {
  const auto c = make_codec({"octahedral", "", 32});
  const float in[4] = {0.6f, -0.8f, 0.0f, 0.0f};
  std::int16_t out[4];
  meshopt_encodeFilterOct(out, 1, 8, 16, in);
  std::uint32_t expect;
  std::memcpy(&expect, out, 4);
  EXPECT_EQ(*c->encode(Float3{0.6f, -0.8f, 0.0f}), expect);
}
