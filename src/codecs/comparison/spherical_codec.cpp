// Fixed-precision spherical coordinates, the baseline of Griffith et al.
// 2007, Table 3 ("Spherical Coordinates"): the polar angle theta and the
// azimuth phi, each quantized uniformly.
//
// Left open by the paper, and chosen here (its 65,026 at 16 bits is
// (2^8 - 2) * 2^8 + 2, which fixes the layout):
// - floor(b/2) bits for theta, the rest for phi (phi spans twice the range,
//   so an odd bit goes to it). theta_i = i pi / (2^tb - 1), i = 0 .. 2^tb - 1,
//   includes both poles; phi_j = 2 pi j / 2^pb. Code i << pb | j.
// - Every code of a pole row decodes to the pole; the encoder emits j = 0
//   there, and is_valid rejects the other j of the two pole rows (codes the
//   method cannot produce). Unique directions: (2^tb - 2) 2^pb + 2.
// - The encoder rounds theta = acos(z) (computed as atan2(sqrt(x^2+y^2), z),
//   exact near the poles) and phi = atan2(y, x) to the nearest level; phi
//   wraps. Cells are bounded by meridians and parallels.
#include <algorithm>
#include <cmath>

#include "codecs/factories.hpp"
#include "codecs/common/hull_bound_codec.hpp"

namespace normpack {
namespace {

class SphericalCodec final : public HullBoundCodec {
 public:
  SphericalCodec(unsigned bits, unsigned tb, unsigned pb)
      : HullBoundCodec("spherical", "", bits, ((std::uint64_t{1} << tb) - 2) * (std::uint64_t{1} << pb) + 2),
        tb_(tb), pb_(pb), rows_((std::uint32_t{1} << tb) - 1), cols_(std::uint64_t{1} << pb) {}

  bool is_valid(std::uint32_t code) const override {
    if (std::uint64_t{code} >> (tb_ + pb_)) return false;
    const std::uint32_t i = code >> pb_, j = code & (cols_ - 1);
    return (i != 0 && i != rows_) || j == 0;
  }

  Vec3 direction(std::uint32_t code) const override {
    const std::uint32_t i = code >> pb_, j = code & (cols_ - 1);
    if (i == 0) return {0, 0, 1};
    if (i == rows_) return {0, 0, -1};
    const double theta = kPi * i / rows_, phi = 2 * kPi * j / static_cast<double>(cols_);
    return normalized(Vec3{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)});
  }

  std::uint32_t encode_unit(Vec3 n) const override {
    const double theta = std::atan2(std::hypot(n.x, n.y), n.z);
    const auto i = static_cast<std::uint32_t>(std::lround(theta / kPi * rows_));
    if (i == 0 || i >= rows_) return std::min(i, rows_) << pb_;
    double phi = std::atan2(n.y, n.x);
    if (phi < 0) phi += 2 * kPi;
    const auto j = static_cast<std::uint64_t>(std::llround(phi / (2 * kPi) * static_cast<double>(cols_))) % cols_;
    return (i << pb_) | static_cast<std::uint32_t>(j);
  }

 private:
  unsigned tb_, pb_;
  std::uint32_t rows_;   // index of the south pole row, 2^tb - 1
  std::uint64_t cols_;   // 2^pb
};

}  // namespace

std::unique_ptr<Codec> make_spherical_codec(const CodecSpec& spec) {
  if (spec.bits < 4 || spec.bits > 32) throw bits_range_error("spherical", 4, 32, spec.bits);
  const unsigned tb = spec.bits / 2;
  return std::make_unique<SphericalCodec>(spec.bits, tb, spec.bits - tb);
}

}  // namespace normpack
