// The magnitude quantizer: bins, their values, and their checked deviation.
#include "vectors/magnitude_quantizer.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <stdexcept>
#include <string>

namespace normpack::vectors {
namespace {

void fill_edges(MagnitudeQuantizer& q) {
  const std::size_t n = q.edges.size() - 1;
  q.edges[0] = q.lo;
  if (q.scale == MagnitudeScale::logarithmic)
    for (std::size_t i = 0; i < n; ++i) q.edges[i + 1] = q.edges[i] * q.step;
  else
    for (std::size_t i = 1; i <= n; ++i) q.edges[i] = q.lo + static_cast<double>(i) * q.step;
}

}  // namespace

std::uint32_t MagnitudeQuantizer::bin(double m) const {
  const std::size_t last = bins() - 1;
  const double t = scale == MagnitudeScale::logarithmic ? std::log(m / lo) * estimate_scale : (m - lo) * estimate_scale;
  std::size_t i = t > 0 ? static_cast<std::size_t>(std::min(t, static_cast<double>(last))) : 0;
  const auto fits = [&](std::size_t j) { return edges[j] <= m && (j == last || m < edges[j + 1]); };
  if (fits(i)) return static_cast<std::uint32_t>(i);
  if (i > 0 && fits(i - 1)) return static_cast<std::uint32_t>(i - 1);
  if (i < last && fits(i + 1)) return static_cast<std::uint32_t>(i + 1);
  // The estimate is off by more than a bin only when bins have no width.
  const auto it = std::upper_bound(edges.begin(), edges.begin() + static_cast<std::ptrdiff_t>(last + 1), m);
  return static_cast<std::uint32_t>(it - edges.begin() - 1);
}

MagnitudeQuantizer make_magnitude_quantizer(MagnitudeScale scale, unsigned bits, double lo, double hi, double step) {
  const bool log_scale = scale == MagnitudeScale::logarithmic;
  if (scale != MagnitudeScale::logarithmic && scale != MagnitudeScale::linear)
    throw std::invalid_argument("unknown magnitude scale " + std::to_string(static_cast<int>(scale)));
  if (bits < 1 || bits > kMaxMagnitudeBits)
    throw std::invalid_argument("magnitude bits " + std::to_string(bits) + " outside 1.." +
                                std::to_string(kMaxMagnitudeBits));
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi || (log_scale ? !(lo > 0) : !(lo >= 0)))
    throw std::invalid_argument(std::string("magnitude range [") + std::to_string(lo) + ", " + std::to_string(hi) +
                                "] is not a finite range with " + (log_scale ? "0 < lo" : "0 <= lo") + " <= hi");
  if (hi > FLT_MAX)
    throw std::invalid_argument("magnitude range reaches " + std::to_string(hi) +
                                ", past the largest float (decoded vectors are float32)");
  MagnitudeQuantizer q;
  q.scale = scale;
  q.lo = lo;
  q.hi = hi;
  const std::size_t n = (std::size_t{1} << bits) - 1;
  q.edges.resize(n + 1);
  const bool derive = step == 0;
  if (derive) step = log_scale ? (hi > lo ? std::pow(hi / lo, 1.0 / static_cast<double>(n)) : 1.0)
                               : (hi - lo) / static_cast<double>(n);
  if (!std::isfinite(step) || (log_scale ? !(step >= 1) : !(step >= 0)))
    throw std::invalid_argument("magnitude step " + std::to_string(step) + " is not a " +
                                (log_scale ? "ratio >= 1" : "width >= 0"));
  q.step = step;
  fill_edges(q);
  // pow and the rounding of n products may leave the last edge a little short of hi.
  for (int tries = 0; derive && q.edges[n] < hi && tries < 64; ++tries) {
    q.step = std::nextafter(q.step, INFINITY);
    fill_edges(q);
  }
  if (q.edges[n] < hi)
    throw std::invalid_argument("magnitude step " + std::to_string(step) + " does not reach the range's top " +
                                std::to_string(hi));
  if (!std::isfinite(q.edges[n])) throw std::invalid_argument("magnitude bins overflow a double");
  q.estimate_scale = log_scale ? (q.step > 1 ? 1.0 / std::log(q.step) : 0.0) : (q.step > 0 ? 1.0 / q.step : 0.0);
  q.values.resize(n);
  q.deviation = 0;
  q.smallest_value = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = q.edges[i], b = q.edges[i + 1];
    // Logarithmic: the value that makes the relative errors at both ends
    // equal, (c - a) / a = (b - c) / b; linear: the centre.
    const double c = log_scale ? 2 * a * b / (a + b) : 0.5 * (a + b);
    const float f = static_cast<float>(c);
    q.values[i] = f;
    const double fc = f;
    const double dev = log_scale ? std::max(std::abs(fc - a) / a, std::abs(b - fc) / b)
                                 : std::max(std::abs(fc - a), std::abs(b - fc));
    q.deviation = std::max(q.deviation, dev);
    q.smallest_value = std::min(q.smallest_value, fc);
  }
  return q;
}

VectorBounds vector_bounds(double theta, const MagnitudeQuantizer& q) {
  constexpr double u = 0x1p-24;
  // The length of a direction codec's float direction is within 1 +- L
  // (rounded from exact: u; normalised in float arithmetic: under 5 u), the
  // product c * u_f adds P relative, or 2^-150 absolute a component where it
  // underflows (Z for the vector); docs/vectors.md derives each term.
  constexpr double L = 8 * u, P = 1.0001 * u, Z = 0x1p-148;
  constexpr double margin = 1 + 1e-12;  // the double arithmetic of this function
  theta = std::min(theta, 3.14159265358979323846);
  const double s = std::sin(theta / 2);
  const double s2 = 4 * s * s;
  VectorBounds b;
  // Angle between v and v' = m'' u_hat + eps: theta, plus asin(|eps| / m'').
  const double smallest = q.smallest_value * (1 - L);
  const double rel_eps = smallest > 0 ? P + Z / smallest : INFINITY;
  b.max_angle = std::min(3.14159265358979323846, (theta + std::asin(std::min(1.0, rel_eps))) * margin);
  if (q.scale == MagnitudeScale::logarithmic) {
    const double r = q.deviation;
    const double lo_t = (1 - r) * (1 - L), hi_t = (1 + r) * (1 + L);  // m'' / m
    const auto g = [&](double t) { return (1 - t) * (1 - t) + t * s2; };
    const double along = std::sqrt(std::max(g(lo_t), g(hi_t)));       // |v - m'' u_hat| / m
    const double eps = P * hi_t + Z / q.lo;                               // |eps| / m
    b.max_rel_magnitude = (std::max(1 - lo_t, hi_t - 1) + eps) * margin;
    b.max_rel_error = (along + eps) * margin;
    b.max_abs_error = (q.hi * along + P * q.hi * hi_t + Z) * margin;
  } else {
    const double D = q.deviation + (q.hi + q.deviation) * L;  // |m'' - m|
    const double top = q.hi + D;
    b.max_abs_magnitude = (D + P * top + Z) * margin;
    b.max_abs_error = (std::sqrt(D * D + q.hi * top * s2) + P * top + Z) * margin;
  }
  return b;
}

}  // namespace normpack::vectors
