// Measured worst error of a codec's encoder (include/normpack/research/encoder_error.hpp).
#include "normpack/research/encoder_error.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "core/codec_core.hpp"

namespace normpack {
namespace {

double error_of(const Codec& c, Vec3 unit) {
  const std::uint32_t code = core(c).encode_unit(unit);
  if (!c.is_valid(code)) return kPi;  // an encoder must produce valid codes: count it as the worst
  return angle_between(unit, c.direction(code));
}

double max_over(const Codec& c, const std::vector<Vec3>& v) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, v.size()), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double m) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) m = std::max(m, error_of(c, v[i]));
        return m;
      },
      [](double a, double b) { return std::max(a, b); });
}

Vec3 nudge(Vec3 v, int ulps, int axis) {
  double* c = axis == 0 ? &v.x : axis == 1 ? &v.y : &v.z;
  for (int k = 0; k < std::abs(ulps); ++k) *c = std::nextafter(*c, ulps > 0 ? 2.0 : -2.0);
  return v;
}

std::vector<Vec3> adversarial_inputs(const Codec& c) {
  std::vector<Vec3> out;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) out.push_back(normalized(Vec3{double(x), double(y), double(z)}));
  // Code directions, nudged.
  const std::uint64_t codes = std::uint64_t{1} << c.bits();
  const std::uint64_t step = std::max<std::uint64_t>(1, codes >> 20);
  for (std::uint64_t code = 0; code < codes; code += step) {
    const auto k = static_cast<std::uint32_t>(code);
    if (!c.is_valid(k)) continue;
    const Vec3 d = c.direction(k);
    out.push_back(d);
    for (int axis = 0; axis < 3; ++axis)
      for (int u : {-4, -1, 1, 4}) out.push_back(normalized(nudge(d, u, axis)));
  }
  // Cube edges (|a| = |b| >= |c|) and octahedron edges (one component 0),
  // and 1e-12 beside them; near the poles.
  const int samples = 20000;
  for (int i = 0; i <= samples; ++i) {
    const double t = -1 + 2.0 * i / samples;  // the third component, relative
    for (double e : {0.0, 1e-12, -1e-12})
      for (int sx : {-1, 1})
        for (int sy : {-1, 1}) {
          // cube edge: (s, s (1 + e), t) with |t| <= 1, permuted over the axes
          const Vec3 p{double(sx), sy * (1 + e), t};
          out.push_back(normalized(p));
          out.push_back(normalized(Vec3{p.z, p.x, p.y}));
          out.push_back(normalized(Vec3{p.y, p.z, p.x}));
          // octahedron edge: in the plane z = e
          const double ang = kPi * (t + 1) / 2 * (sx > 0 ? 1 : -1);
          const Vec3 q{std::cos(ang), std::sin(ang) * sy, e};
          out.push_back(normalized(q));
          out.push_back(normalized(Vec3{q.z, q.x, q.y}));
          out.push_back(normalized(Vec3{q.y, q.z, q.x}));
        }
  }
  for (int i = 0; i < 1000; ++i) {
    const double a = 2 * kPi * i / 1000, r = 1e-9 * (1 + i % 7);
    out.push_back(normalized(Vec3{r * std::cos(a), r * std::sin(a), 1}));
    out.push_back(normalized(Vec3{r * std::cos(a), r * std::sin(a), -1}));
  }
  return out;
}

}  // namespace

EncoderError measure_encoder_error(const Codec& codec, std::uint64_t random_count, std::uint64_t seed,
                                   bool adversarial) {
  EncoderError e;
  constexpr std::uint64_t kChunk = 1 << 16;
  const std::uint64_t chunks = (random_count + kChunk - 1) / kChunk;
  e.max_random = tbb::parallel_reduce(
      tbb::blocked_range<std::uint64_t>(0, chunks), 0.0,
      [&](const tbb::blocked_range<std::uint64_t>& r, double m) {
        for (std::uint64_t ch = r.begin(); ch != r.end(); ++ch) {
          std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + ch);
          std::normal_distribution<double> g;
          const std::uint64_t n = std::min(kChunk, random_count - ch * kChunk);
          for (std::uint64_t i = 0; i < n; ++i) {
            Vec3 v{g(rng), g(rng), g(rng)};
            const double l = norm(v);
            if (!(l > 1e-6)) { --i; continue; }
            m = std::max(m, error_of(codec, (1.0 / l) * v));
          }
        }
        return m;
      },
      [](double a, double b) { return std::max(a, b); });
  e.random_inputs = random_count;
  if (adversarial) {
    const auto inputs = adversarial_inputs(codec);
    e.adversarial_inputs = inputs.size();
    e.max_adversarial = max_over(codec, inputs);
  }
  return e;
}

}  // namespace normpack
