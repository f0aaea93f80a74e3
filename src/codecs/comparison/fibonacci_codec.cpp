// The spherical Fibonacci point set with the inverse mapping of Keinert,
// Innmann, Saenger and Stamminger 2015, "Spherical Fibonacci Mapping"
// (ACM TOG 34(6), SIGGRAPH Asia): N = 2^b points
//   z_i = 1 - (2i + 1) / N,  phi_i = 2 pi frac(i Phi),  i = 0 .. N - 1
// (Phi the golden ratio), every code valid and every point distinct.
//
// The encoder is the paper's inverse mapping (its Algorithm 1): from the
// local point density pick the Fibonacci numbers F_k, F_{k+1} whose index
// steps span the nearby lattice, k = max(2, floor(log_{Phi^2}(sqrt(5) N pi
// (1 - z^2)))); solve for the lattice cell holding (phi, z) in that basis;
// of the cell's four corners (those whose index lies in 0 .. N - 1), keep
// the nearest point.
//
// Left open, and chosen here:
// - Double precision throughout (the paper's shader is float); frac(i Phi)
//   is computed with a fused multiply-add correction so that it stays exact
//   to about 1e-16 for i up to 2^32.
// - The basis step in phi of index step F is 2 pi times frac(F Phi) wrapped
//   to [-1/2, 1/2); the cell's corner indices F_k c0 + F_{k+1} c1 are used as
//   they are (no rounding through z), out-of-range ones skipped.
// - The four corners are not always the nearest point (near the poles,
//   and where the chosen basis is poor): the encoder is not nearest-point,
//   and its measured worst error is what it is.
#include <algorithm>
#include <cmath>
#include <limits>

#include "codecs/factories.hpp"
#include "codecs/common/hull_bound_codec.hpp"

namespace normpack {
namespace {

constexpr double kPhi = 1.6180339887498948482;
constexpr double kPhiFrac = 0.6180339887498948482;            // Phi - 1
constexpr double kPhiFracLow = -5.432115203682506e-17;         // (Phi - 1) minus its double

// frac(i Phi) = frac(i (Phi - 1)), for i up to 2^32.
double frac_phi(double i) {
  const double p = i * kPhiFrac;
  const double err = std::fma(i, kPhiFrac, -p) + i * kPhiFracLow;
  double f = (p - std::floor(p)) + err;
  if (f < 0) f += 1;
  if (f >= 1) f -= 1;
  return f;
}

class FibonacciCodec final : public HullBoundCodec {
 public:
  explicit FibonacciCodec(unsigned bits)
      : HullBoundCodec("fibonacci", "", bits, std::uint64_t{1} << bits), n_(std::ldexp(1.0, static_cast<int>(bits))) {}

  bool is_valid(std::uint32_t code) const override { return bits() == 32 || (std::uint64_t{code} >> bits()) == 0; }

  Vec3 direction(std::uint32_t code) const override { return point(static_cast<double>(code)); }

  std::uint32_t encode_unit(Vec3 p) const override {
    const double phi = std::atan2(p.y, p.x), z = p.z;
    const double k = std::max(2.0, std::floor(std::log(n_ * kPi * std::sqrt(5.0) * (1 - z * z)) / std::log(kPhi * kPhi)));
    const double fk = std::pow(kPhi, k) / std::sqrt(5.0);
    const double F[2] = {std::round(fk), std::round(fk * kPhi)};
    // Basis columns: (phi step, z step) of index steps F0 and F1.
    double b[2][2];
    for (int c = 0; c < 2; ++c) {
      double f = frac_phi(F[c]);
      if (f >= 0.5) f -= 1;
      b[c][0] = 2 * kPi * f;
      b[c][1] = -2 * F[c] / n_;
    }
    const double det = b[0][0] * b[1][1] - b[1][0] * b[0][1];
    const double rz = z - (1 - 1 / n_);
    const double c0 = std::floor((b[1][1] * phi - b[1][0] * rz) / det);
    const double c1 = std::floor((-b[0][1] * phi + b[0][0] * rz) / det);
    double best = -std::numeric_limits<double>::infinity(), best_i = 0;
    bool found = false;
    for (int s = 0; s < 4; ++s) {
      const double i = F[0] * (c0 + (s & 1)) + F[1] * (c1 + (s >> 1));
      if (!(i >= 0 && i < n_)) continue;
      const double d = dot(p, point(i));
      if (d > best) best = d, best_i = i, found = true;
    }
    if (!found) {  // no corner in range (can happen right at the poles): nearest by z
      best_i = std::clamp(std::floor((1 - z) * n_ / 2), 0.0, n_ - 1);
    }
    return static_cast<std::uint32_t>(best_i);
  }

 private:
  Vec3 point(double i) const {
    const double z = 1 - (2 * i + 1) / n_;
    const double r = std::sqrt(std::max(0.0, (1 - z) * (1 + z)));
    const double phi = 2 * kPi * frac_phi(i);
    return normalized(Vec3{r * std::cos(phi), r * std::sin(phi), z});
  }
  double n_;
};

}  // namespace

std::unique_ptr<Codec> make_fibonacci_codec(const CodecSpec& spec) {
  if (spec.bits < 4 || spec.bits > 32) throw bits_range_error("fibonacci", 4, 32, spec.bits);
  return std::make_unique<FibonacciCodec>(spec.bits);
}

}  // namespace normpack
