// What the SIMD kernel tests (test_simd_*.cpp) share: adversarial inputs for
// a codec (inputs_for), codes to decode, and the scalar reference, one item
// at a time, that every target's batch output must match bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "normpack/codec.hpp"
#include "normpack/research/polyhedron.hpp"
#include "normpack/vec3.hpp"
#include "test_support.hpp"

namespace simd_test {

using namespace normpack;
using normpack_test::random_unit;
using Config = normpack_test::CodecConfig;

// f moved by up to 3 ulps in each component.
inline Float3 jiggle(Vec3 v, std::mt19937_64& rng) {
  Float3 f = to_float3(v);
  std::uniform_int_distribution<int> step(-3, 3);
  for (float* x : {&f.x, &f.y, &f.z}) {
    int s = step(rng);
    for (; s > 0; --s) *x = std::nextafter(*x, std::numeric_limits<float>::infinity());
    for (; s < 0; ++s) *x = std::nextafter(*x, -std::numeric_limits<float>::infinity());
  }
  return f;
}

// Random normals, codes' own directions and the midpoints and circumcentres
// between them (where decisions are closest), cube-map cell boundaries and
// the axes, non-unit lengths, and inputs with no direction.
inline std::vector<Float3> inputs_for(const Codec& codec, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Float3> in;
  for (std::size_t i = 0; i < n; ++i) in.push_back(to_float3(random_unit(rng)));
  const std::uint64_t codes = std::uint64_t{1} << codec.bits();
  std::vector<Vec3> dirs;
  for (int s = 0; s < 4000; ++s) {
    const auto c = static_cast<std::uint32_t>(rng() % codes);
    if (codec.is_valid(c)) dirs.push_back(codec.direction(c));
  }
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const Vec3 a = dirs[k];
    const Vec3 b = codec.direction(*codec.encode(normalized(a + 1e-3 * random_unit(rng))));
    const Vec3 c = codec.direction(*codec.encode(normalized(a + 1e-3 * random_unit(rng))));
    in.push_back(to_float3(a));
    in.push_back(jiggle(a, rng));
    in.push_back(jiggle(normalized(a + b), rng));
    in.push_back(to_float3(normalized(a + b)));
    if (b != c && a != b && a != c) in.push_back(jiggle(face_normal(a, b, c), rng));
  }
  // Cell and cube-face boundaries: |x| = |y|, u = 0, and a fine grid line.
  for (int s = 0; s < 2000; ++s) {
    const Vec3 r = random_unit(rng);
    in.push_back(to_float3(normalized(Vec3{r.x, std::copysign(r.x, r.y), r.z})));
    in.push_back(to_float3(normalized(Vec3{1, 0, r.z})));
    in.push_back(to_float3(normalized(Vec3{1, r.y, r.y})));
  }
  // The octahedral methods' decision boundaries: grid positions (gx, gy)
  // with a half-integer (octahedral rounds there) or integer (octahedral-
  // precise floors there) coordinate, in both hemispheres, unfolded as
  // octahedral_map.hpp's direction does.
  if (codec.method().starts_with("octahedral")) {
    const double s = static_cast<double>((1u << (codec.bits() / 2 - 1)) - 1);
    std::uniform_real_distribution<double> coord(-(s - 1), s - 1);  // |gx| + 0.5 stays inside the square
    for (int t = 0; t < 3000; ++t) {
      double gx = std::round(coord(rng)) + (t % 2 ? 0.5 : 0.0), gy = coord(rng);
      if (t % 3 == 0) std::swap(gx, gy);
      const double gz = s - std::abs(gx) - std::abs(gy);
      const auto unfold = [&](double g) { return gz >= 0 ? g : g >= 0 ? g + gz : g - gz; };
      const double x = unfold(gx), y = unfold(gy);
      const Vec3 v = normalized(Vec3{x, y, gz});
      in.push_back(to_float3(v));
      in.push_back(jiggle(v, rng));
    }
    // -0 counts as positive in the fold's signs (x >= 0), as +0 does.
    for (int t = 0; t < 200; ++t) {
      const Vec3 r = random_unit(rng);
      const float a = static_cast<float>(std::abs(r.x)), b = -static_cast<float>(std::abs(r.z)) - 1e-3f;
      in.push_back(Float3{-0.0f, a, b});
      in.push_back(Float3{a, -0.0f, b});
      in.push_back(Float3{-0.0f, -a, b});
    }
  }
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) in.push_back(Float3{float(x), float(y), float(z)});  // includes zero
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const float denorm = std::numeric_limits<float>::denorm_min();
  in.push_back({nan, 0, 1});
  in.push_back({0, inf, 0});
  in.push_back({-0.0f, 0, -0.0f});
  in.push_back({denorm, 0, 0});
  in.push_back({3 * denorm, -4 * denorm, denorm});
  in.push_back({3e38f, -3e38f, 3e38f});
  in.push_back({1e-30f, 2e-30f, -1e-30f});
  // Either side of the float filters' magnitude range, [2^-40, 2^40].
  for (const float m : {0x1p-41f, 0x1p-40f, 0x1.000002p-40f, 0x1.fffffep39f, 0x1p40f, 0x1p41f})
    for (int s = 0; s < 20; ++s) {
      const Vec3 r = random_unit(rng);
      const double big = std::max({std::abs(r.x), std::abs(r.y), std::abs(r.z)});
      in.push_back(Float3{float(r.x / big * m), float(r.y / big * m), float(r.z / big * m)});
    }
  std::shuffle(in.begin(), in.end(), rng);
  return in;
}


struct Reference {
  std::vector<std::uint32_t> codes;
  EncodeReport report;
};

// The scalar reference, one item at a time.
inline Reference reference_encode(const Codec& codec, const std::vector<Float3>& in) {
  Reference r;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto c = codec.encode(in[i]);
    if (!c && r.report.invalid_count++ == 0) r.report.first_invalid = i;
    r.codes.push_back(c.value_or(0));
  }
  return r;
}


// The codes a codec produced, random codes of its budget (some invalid)
// and the extremes, shuffled.
inline std::vector<std::uint32_t> codes_to_decode(const Codec& codec, const std::vector<std::uint32_t>& produced,
                                           std::uint64_t seed) {
  std::vector<std::uint32_t> codes = produced;
  std::mt19937_64 rng(seed);
  const std::uint64_t range = std::uint64_t{1} << codec.bits();
  for (int s = 0; s < 20000; ++s) codes.push_back(static_cast<std::uint32_t>(rng() % range));  // some invalid
  codes.push_back(0xFFFFFFFFu);
  codes.push_back(static_cast<std::uint32_t>(range - 1));
  std::shuffle(codes.begin(), codes.end(), rng);
  return codes;
}

inline void expect_same_report(const EncodeReport& a, const EncodeReport& b, const std::string& what) {
  EXPECT_EQ(a.invalid_count, b.invalid_count) << what;
  EXPECT_EQ(a.first_invalid, b.first_invalid) << what;
}

}  // namespace simd_test
