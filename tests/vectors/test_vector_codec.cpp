// The vector codec: every certified bound proved against what a float32
// round trip measures (exhaustive over the direction codes, adversarial
// magnitudes at the range ends, on and beside every bin edge, denormals and
// zero, and random vectors), tight enough that a loosened bound fails, and
// the fewest-bits choice minimal.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <random>
#include <vector>

#include "normpack/frontier.hpp"
#include "normpack/vector_codec.hpp"
#include "test_support.hpp"
#include "vectors/magnitude_quantizer.hpp"

namespace normpack {
namespace {

using normpack_test::random_unit;
using normpack_test::scale;

constexpr double kU = 0x1p-24;

struct Measured {
  double angle = 0, abs_error = 0, rel_magnitude = 0, abs_magnitude = 0, rel_error = 0;
  std::size_t count = 0;
};

void measure(const VectorCodec& vc, Float3 v, Measured& out) {
  const auto code = vc.encode(v);
  const double mv = norm(to_vec3(v));
  if (mv != 0 && (mv < vc.spec().min_magnitude || mv > vc.bin_edge((1u << vc.magnitude_bits()) - 1))) {
    ASSERT_FALSE(code) << "a magnitude " << mv << " outside the range was coded";
    return;
  }
  ASSERT_TRUE(code) << v.x << " " << v.y << " " << v.z;
  const Float3 back = *vc.decode(*code);
  const Vec3 a = to_vec3(v), b = to_vec3(back);
  const double m = norm(a), mb = norm(b);
  if (m == 0) {
    ASSERT_EQ(back, (Float3{0, 0, 0}));
    return;
  }
  ASSERT_GT(mb, 0) << "a non-zero vector decoded to zero";
  ++out.count;
  out.angle = std::max(out.angle, angle_between(a, b));
  out.abs_error = std::max(out.abs_error, norm(a - b));
  out.rel_error = std::max(out.rel_error, norm(a - b) / m);
  out.rel_magnitude = std::max(out.rel_magnitude, std::abs(mb - m) / m);
  out.abs_magnitude = std::max(out.abs_magnitude, std::abs(mb - m));
}

void expect_within(const VectorCodec& vc, const Measured& got) {
  const VectorBounds& b = vc.bounds();
  EXPECT_LE(got.angle, b.max_angle) << vc.name();
  EXPECT_LE(got.abs_error, b.max_abs_error) << vc.name();
  if (b.max_rel_magnitude) EXPECT_LE(got.rel_magnitude, *b.max_rel_magnitude) << vc.name();
  if (b.max_rel_error) EXPECT_LE(got.rel_error, *b.max_rel_error) << vc.name();
  if (b.max_abs_magnitude) EXPECT_LE(got.abs_magnitude, *b.max_abs_magnitude) << vc.name();
}

// A float vector of magnitude about m along unit direction u (rounded to
// float, so its magnitude is what the codec measures, not m exactly).
Float3 along(Vec3 u, double m) { return to_float3(m * u); }

// Magnitudes a quantizer is most likely to get wrong: the range ends, every
// bin edge, the floats just beside them, and the decoded values.
std::vector<double> adversarial_magnitudes(const VectorCodec& vc) {
  std::vector<double> ms;
  const std::uint32_t bins = (std::uint32_t{1} << vc.magnitude_bits()) - 1;
  const double lo = vc.spec().min_magnitude, hi = vc.spec().max_magnitude;
  for (std::uint32_t i = 0; i <= bins; ++i) {
    const float e = static_cast<float>(vc.bin_edge(i));
    for (float f : {std::nextafter(e, 0.0f), e, std::nextafter(e, INFINITY)})
      if (f >= lo && f <= hi && f > 0) ms.push_back(f);
    if (i > 0) ms.push_back(vc.bin_value(i));
  }
  ms.push_back(lo > 0 ? lo : std::nextafter(0.0f, 1.0f));
  ms.push_back(hi);
  return ms;
}

struct Case {
  CodecSpec direction;
  MagnitudeScale scale;
  unsigned magnitude_bits;
  double lo, hi;
};

const Case kCases[] = {
    {{"barycentric", "covering-34", 12}, MagnitudeScale::logarithmic, 6, 1e-3, 1e3},
    {{"dense-barycentric", "covering-34", 14}, MagnitudeScale::logarithmic, 8, 0.5, 2},
    {{"geodesic", "icosahedron", 12}, MagnitudeScale::linear, 7, 0, 10},
    {{"subdivision", "icosahedron", 12}, MagnitudeScale::linear, 5, 2, 3},
    // Denormal and tiny magnitudes, where the float product underflows.
    {{"barycentric", "covering-34", 10}, MagnitudeScale::logarithmic, 9, 1e-44, 1e-30},
    {{"table", "lattice-115", 16}, MagnitudeScale::linear, 10, 0, 1e-38},
};

VectorCodecSpec spec_of(const Case& c) {
  VectorCodecSpec s;
  s.direction = c.direction;
  s.scale = c.scale;
  s.magnitude_bits = c.magnitude_bits;
  s.min_magnitude = c.lo;
  s.max_magnitude = c.hi;
  return s;
}

// Every direction code, each at adversarial magnitudes and perturbed off
// its code by up to the direction bound; then random vectors.
TEST(VectorBounds, HoldForEveryDirectionCodeAndAdversarialMagnitudes) {
  for (const Case& c : kCases) {
    const VectorCodec vc(spec_of(c));
    const Codec& dir = vc.direction();
    const std::vector<double> ms = adversarial_magnitudes(vc);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> unit(0, 1);
    Measured got;
    for (std::uint64_t code = 0; code < (std::uint64_t{1} << dir.bits()); ++code) {
      if (!dir.is_valid(static_cast<std::uint32_t>(code))) continue;
      const Vec3 d = dir.direction(static_cast<std::uint32_t>(code));
      const Vec3 u = normalized(d + dir.error_bound() * random_unit(rng));
      const double m = ms[static_cast<std::size_t>(unit(rng) * static_cast<double>(ms.size())) % ms.size()];
      measure(vc, along(u, m), got);
    }
    for (double m : ms) measure(vc, along(random_unit(rng), m), got);
    for (int i = 0; i < 200000 / static_cast<int>(scale()); ++i) {
      const double m = c.scale == MagnitudeScale::logarithmic ? c.lo * std::pow(c.hi / c.lo, unit(rng))
                                                              : c.lo + (c.hi - c.lo) * unit(rng);
      measure(vc, along(random_unit(rng), m), got);
    }
    measure(vc, Float3{0, 0, 0}, got);
    expect_within(vc, got);
    // The magnitude bounds are reached (to float rounding): a loosened
    // bound, or bins that err less than they claim, fail here.
    const VectorBounds& b = vc.bounds();
    if (c.lo > 1e-30 && c.hi > 1e-30) {
      if (b.max_rel_magnitude) EXPECT_GT(got.rel_magnitude, *b.max_rel_magnitude - 20 * kU) << vc.name();
      if (b.max_abs_magnitude) EXPECT_GT(got.abs_magnitude, *b.max_abs_magnitude - 20 * kU * c.hi) << vc.name();
    }
  }
}

// The bound's magnitude term is the bins' own worst deviation: for a
// logarithmic scale (rho - 1) / (rho + 1), rho = (hi / lo)^(1 / bins), the
// value 2ab / (a + b) of bin [a, b) being best; for a linear one half a bin.
TEST(VectorBounds, MagnitudeTermsAreTheBinsDeviation) {
  const auto q = vectors::make_magnitude_quantizer(MagnitudeScale::logarithmic, 10, 1e-2, 1e2, 0);
  const double rho = std::pow(1e4, 1.0 / 1023);
  EXPECT_NEAR(q.deviation, (rho - 1) / (rho + 1), 1e-7);
  const auto l = vectors::make_magnitude_quantizer(MagnitudeScale::linear, 10, 0, 10, 0);
  EXPECT_NEAR(l.deviation, 5.0 / 1023, 1e-6);
  EXPECT_GE(q.edges.back(), 1e2);
  EXPECT_EQ(q.edges.front(), 1e-2);
}

TEST(VectorCodec, ZeroIsExactInvalidAndOutOfRangeAreReported) {
  VectorCodecSpec s = spec_of(kCases[0]);
  const VectorCodec vc(s);
  EXPECT_EQ(vc.encode(Float3{0, 0, 0}), std::uint64_t{0});
  EXPECT_EQ(vc.decode(0), (Float3{0, 0, 0}));
  EXPECT_EQ(vc.encode(Float3{NAN, 0, 0}), std::nullopt);
  EXPECT_EQ(vc.encode(Float3{INFINITY, 0, 0}), std::nullopt);
  EXPECT_EQ(vc.encode(Float3{2e3f, 0, 0}), std::nullopt) << "above the range: not clamped";
  EXPECT_EQ(vc.encode(Float3{1e-4f, 0, 0}), std::nullopt) << "below the range: not clamped";
  const std::vector<Float3> in = {{1, 0, 0}, {NAN, 1, 1}, {0, 0, 0}, {5e3f, 0, 0}, {0, 1e-5f, 0}, {INFINITY, 0, 0}};
  std::vector<std::uint64_t> codes(in.size());
  const VectorEncodeReport r = vc.encode(in, codes);
  EXPECT_EQ(r.invalid_count, 2u);
  EXPECT_EQ(r.first_invalid, 1u);
  EXPECT_EQ(r.out_of_range_count, 2u);
  EXPECT_EQ(r.first_out_of_range, 3u);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(codes[2], 0u);
  // Invalid codes: past the bits, a zero magnitude with direction bits, a
  // direction the codec cannot produce.
  EXPECT_FALSE(vc.is_valid(std::uint64_t{1} << vc.bits()));
  EXPECT_FALSE(vc.is_valid(1));
  std::vector<std::uint64_t> bad = {std::uint64_t{1} << vc.bits(), 1, codes[0]};
  std::vector<Float3> out(bad.size());
  const DecodeReport d = vc.decode(bad, out);
  EXPECT_EQ(d.invalid_count, 2u);
  EXPECT_EQ(d.first_invalid, 0u);
  EXPECT_EQ(out[0], (Float3{0, 0, 0}));
  EXPECT_EQ(out[2], *vc.decode(codes[0]));
}

TEST(VectorCodec, BatchesMatchOneVectorCallsOnAnyThreadCount) {
  const VectorCodec vc(spec_of(kCases[1]));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Float3> in(200000 / scale() + 7);
  for (auto& v : in) v = along(random_unit(rng), 0.5 * std::pow(4.0, unit(rng)));
  in[3] = {0, 0, 0};
  in[100] = {NAN, 0, 0};
  for (unsigned threads : {1u, 0u}) {
    set_batch_threads(threads);
    std::vector<std::uint64_t> codes(in.size());
    const VectorEncodeReport r = vc.encode(in, codes);
    EXPECT_EQ(r.invalid_count, 1u);
    EXPECT_EQ(r.first_invalid, 100u);
    std::vector<Float3> out(in.size());
    EXPECT_TRUE(vc.decode(codes, out).ok());
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (i == 100) continue;
      ASSERT_EQ(codes[i], *vc.encode(in[i])) << i;
      ASSERT_EQ(out[i], *vc.decode(codes[i])) << i;
    }
  }
  set_batch_threads(0);
}

TEST(VectorCodec, RejectsBadSpecsNamingWhatIsWrong) {
  using normpack_test::invalid_argument_message;
  VectorCodecSpec s = spec_of(kCases[0]);
  s.min_magnitude = 0;
  EXPECT_NE(invalid_argument_message([&] { VectorCodec{s}; }).find("0 < lo"), std::string::npos);
  s = spec_of(kCases[0]);
  s.magnitude_bits = 21;
  EXPECT_NE(invalid_argument_message([&] { VectorCodec{s}; }).find("magnitude bits 21"), std::string::npos);
  s = spec_of(kCases[0]);
  s.max_magnitude = 1e39;
  EXPECT_NE(invalid_argument_message([&] { VectorCodec{s}; }).find("largest float"), std::string::npos);
  s = spec_of(kCases[0]);
  s.direction = {"octahedral", "", 12};
  EXPECT_NE(invalid_argument_message([&] { VectorCodec{s}; }).find("does not cover"), std::string::npos);
  s = spec_of(kCases[0]);
  s.magnitude_step = 1.0001;
  EXPECT_NE(invalid_argument_message([&] { VectorCodec{s}; }).find("does not reach"), std::string::npos);
}

// A file stores the step; the codec built from it has the same bins.
TEST(VectorCodec, TheStoredStepRebuildsTheSameBins) {
  const VectorCodec a(spec_of(kCases[0]));
  VectorCodecSpec s = a.spec();
  ASSERT_GT(s.magnitude_step, 1);
  const VectorCodec b(s);
  for (std::uint32_t i = 0; i < 64; ++i) ASSERT_EQ(a.bin_edge(i), b.bin_edge(i));
  EXPECT_EQ(a.name(), "log(0.001,1000):6+barycentric:covering-34:12");
}

// Every method's float directions have length within 1 +- 8 u, the term L
// that the magnitude bounds take for granted (docs/vectors.md).
TEST(VectorBounds, EveryDirectionCodecsFloatLengthIsWithinEightUlps) {
  const CodecSpec specs[] = {
      {"subdivision", "icosahedron", 12}, {"barycentric", "covering-34", 16}, {"dense-barycentric", "covering-34", 16},
      {"geodesic", "icosahedron", 12},    {"table", "lattice-115", 16},       {"bifs", "", 12},
      {"healpix", "", 12},                {"cube", "", 12},                   {"spherical", "", 12},
      {"deering", "", 12},                {"octahedron", "", 12},             {"3dmc", "", 12},
      {"pnorms", "icosahedron", 12},      {"projection", "", 12},             {"octahedral", "", 16},
      {"octahedral-precise", "", 16},     {"fibonacci", "", 16}};
  for (const CodecSpec& s : specs) {
    const auto codec = make_codec(s);
    double worst = 0;
    for (std::uint64_t c = 0; c < (std::uint64_t{1} << codec->bits()); ++c) {
      const auto f = codec->decode(static_cast<std::uint32_t>(c));
      if (!f) continue;
      worst = std::max(worst, std::abs(norm(to_vec3(*f)) - 1));
    }
    EXPECT_LE(worst, 8 * kU) << s.name();
  }
}

// The search's float allowance covers every frontier codec's (the costly
// geodesic rows, whose allowance is the default one rounded from exact
// directions, are checked at 13 bits).
TEST(VectorChoice, SearchAllowanceCoversEveryFrontierCodec) {
  for (bool table_free : {true, false})
    for (unsigned d = kFrontierMinBits; d <= kFrontierMaxBits; ++d) {
      const auto choice = best_codec(d, table_free);
      ASSERT_TRUE(choice) << d;
      if (choice->spec.method == "geodesic" && d > 13) continue;
      EXPECT_LE(make_codec(choice->spec)->float_allowance(), vectors::kSearchFloatAllowance) << choice->spec.name();
    }
}

// The choice meets every target and nothing with fewer bits does.
TEST(VectorChoice, FewestBitsMeetTheTargetsAndNoFewerDo) {
  VectorTargets ts[4];
  ts[0].max_angle_deg = 0.5;
  ts[0].max_rel_magnitude = 1e-3;
  ts[0].min_magnitude = 1e-2;
  ts[0].max_magnitude = 1e2;
  ts[1].max_abs_error = 1e-3;
  ts[1].max_magnitude = 4;
  ts[2].max_rel_error = 2e-3;
  ts[2].min_magnitude = 0.1;
  ts[2].max_magnitude = 10;
  ts[3] = ts[2];
  ts[3].table_free_only = true;
  for (const VectorTargets& t : ts) {
    const auto spec = fewest_bits_for_vectors(t);
    ASSERT_TRUE(spec);
    const VectorCodec vc(*spec);
    const VectorBounds& b = vc.bounds();
    if (t.max_angle_deg) EXPECT_LE(b.max_angle, radians(*t.max_angle_deg));
    if (t.max_rel_magnitude) EXPECT_LE(*b.max_rel_magnitude, *t.max_rel_magnitude);
    if (t.max_abs_error) EXPECT_LE(b.max_abs_error, *t.max_abs_error);
    if (t.max_rel_error) EXPECT_LE(*b.max_rel_error, *t.max_rel_error);
    const bool relative = t.max_rel_magnitude || t.max_rel_error;
    EXPECT_EQ(spec->scale, relative ? MagnitudeScale::logarithmic : MagnitudeScale::linear);
    // No split of fewer bits meets them (with the search's allowance).
    std::vector<vectors::MagnitudeQuantizer> qs;
    for (unsigned k = 1; k <= kMaxMagnitudeBits && k + kFrontierMinBits < vc.bits(); ++k)
      qs.push_back(vectors::make_magnitude_quantizer(spec->scale, k, t.min_magnitude, t.max_magnitude, 0));
    for (unsigned d = kFrontierMinBits; d < vc.bits() && d <= kFrontierMaxBits; ++d) {
      const auto choice = best_codec(d, t.table_free_only);
      ASSERT_TRUE(choice);
      const double theta = choice->error_bound + vectors::kSearchFloatAllowance;
      for (unsigned k = 1; d + k < vc.bits() && k <= qs.size(); ++k) {
        const VectorBounds fb = vectors::vector_bounds(theta, qs[k - 1]);
        const bool ok = (!t.max_angle_deg || fb.max_angle <= radians(*t.max_angle_deg)) &&
                        (!t.max_rel_magnitude || *fb.max_rel_magnitude <= *t.max_rel_magnitude) &&
                        (!t.max_abs_error || fb.max_abs_error <= *t.max_abs_error) &&
                        (!t.max_rel_error || *fb.max_rel_error <= *t.max_rel_error);
        EXPECT_FALSE(ok) << d << "+" << k << " bits meet the targets, fewer than " << vc.name();
      }
    }
  }
}

TEST(VectorChoice, RefusesBadTargets) {
  using normpack_test::invalid_argument_message;
  VectorTargets t;
  t.max_angle_deg = 1;
  EXPECT_NE(invalid_argument_message([&] { fewest_bits_for_vectors(t); }).find("magnitude target"),
            std::string::npos);
  t.max_rel_error = -1;
  EXPECT_NE(invalid_argument_message([&] { fewest_bits_for_vectors(t); }).find("positive finite"),
            std::string::npos);
  t.max_rel_error = 1e-3;
  t.min_magnitude = 0;
  EXPECT_NE(invalid_argument_message([&] { fewest_bits_for_vectors(t); }).find("above 0"), std::string::npos);
  t.min_magnitude = 1;
  t.max_rel_error = 1e-30;
  EXPECT_EQ(fewest_bits_for_vectors(t), std::nullopt) << "no 64-bit code reaches 1e-30";
}

}  // namespace
}  // namespace normpack
