// Deering 1995, "Geometry Compression" (SIGGRAPH; Griffith et al. 2007,
// Table 3 "Deering"): the sphere folded by octant (3 sign bits) and by
// sextant (3 bits, the sort order of the components) into the triangle
// x >= z >= y >= 0 with corners (1,0,0), (1,0,1)/sqrt 2, (1,1,1)/sqrt 3 (one of
// the 48 triangles of the disdyakis dodecahedron), and inside it warped
// spherical coordinates on a triangular grid, as the Java 3D compressed
// geometry format specifies it:
//   psi(j) = psi_max j / n,  theta(i) = asin(tan(psi_max (n - i) / n)),
//   (x, y, z) = (cos theta cos psi, sin psi, sin theta cos psi),
//   i + j <= n, n = 2^q, psi_max = asin(1/sqrt 3) = 0.615479709 rad.
// theta is the angle about the y axis; the warp of theta by asin(tan) makes
// its steps match those of psi, so the grid is nearly uniform.
//
// Code layout: octant (3 bits, x < 0 = 4, y < 0 = 2, z < 0 = 1), sextant
// (3 bits: bit 0 swapped x,y; bit 1 swapped z,y; bit 2 swapped x,z; applied
// in that order), then u = i and v = j, q bits each, q = floor((b - 6) / 2).
// The two grid corners that need q + 1 bits are Deering's "special
// normals", coded with the two sextant values no folding produces:
// sextant 6 is an axis (octant field 2k + (negative), k = x, y, z; 6 codes)
// and sextant 7 a cube diagonal (octant field the sign bits); both with
// u = v = 0. Codes with i + j > n or a malformed special are invalid.
// Distinct directions: 24 n^2 + 2 (the grid is the frequency-n lattice on
// the 48 triangles): 24,578 at 16 bits, as in the paper.
//
// Left open, and chosen here:
// - normpack returns the exact direction; Java 3D's table rounds each
//   component to s1.14 fixed point.
// - The encoder rounds the two warped coordinates r = n (1 - atan(sin theta) /
//   psi_max) and s = n psi / psi_max to the nearest integers; when that
//   leaves i + j = n + 1 (only near the edge y = z), it keeps the nearer of
//   (i - 1, j) and (i, j - 1). (Java 3D instead searches the two grid rows
//   around s.) Not a nearest-point encoder.
#include <algorithm>
#include <cmath>
#include <utility>

#include "codecs/factories.hpp"
#include "codecs/common/hull_bound_codec.hpp"

namespace normpack {
namespace {

const double kPsiMax = std::asin(1 / std::sqrt(3.0));

class DeeringCodec final : public HullBoundCodec {
 public:
  DeeringCodec(unsigned bits, unsigned q)
      : HullBoundCodec("deering", "", bits, 24ull * (std::uint64_t{1} << (2 * q)) + 2), q_(q), n_(1u << q) {}

  bool is_valid(std::uint32_t code) const override {
    if (std::uint64_t{code} >> (6 + 2 * q_)) return false;
    const std::uint32_t octant = code >> (3 + 2 * q_), sextant = (code >> (2 * q_)) & 7;
    const std::uint32_t i = (code >> q_) & (n_ - 1), j = code & (n_ - 1);
    if (sextant == 6) return octant < 6 && i == 0 && j == 0;
    if (sextant == 7) return i == 0 && j == 0;
    return i + j <= n_;
  }

  Vec3 direction(std::uint32_t code) const override {
    const std::uint32_t octant = code >> (3 + 2 * q_), sextant = (code >> (2 * q_)) & 7;
    const std::uint32_t i = (code >> q_) & (n_ - 1), j = code & (n_ - 1);
    if (sextant == 6) {
      double c[3] = {0, 0, 0};
      c[octant / 2] = (octant & 1) ? -1 : 1;
      return {c[0], c[1], c[2]};
    }
    if (sextant == 7) return unfold(normalized(Vec3{1, 1, 1}), octant, 0);
    return unfold(grid_point(i, j), octant, sextant);
  }

  std::uint32_t encode_unit(Vec3 n) const override {
    std::uint32_t octant = 0, sextant = 0;
    double x = n.x, y = n.y, z = n.z;
    if (x < 0) octant |= 4, x = -x;
    if (y < 0) octant |= 2, y = -y;
    if (z < 0) octant |= 1, z = -z;
    if (x < y) sextant |= 1, std::swap(x, y);
    if (z < y) sextant |= 2, std::swap(y, z);
    if (x < z) sextant |= 4, std::swap(x, z);
    const Vec3 f{x, y, z};
    const double psi = std::asin(std::min(y, 1.0));
    const double theta = std::atan2(z, x);
    const double r = n_ * (1 - std::atan(std::sin(theta)) / kPsiMax), s = n_ * psi / kPsiMax;
    auto i = static_cast<std::int64_t>(std::clamp(std::round(r), 0.0, static_cast<double>(n_)));
    auto j = static_cast<std::int64_t>(std::clamp(std::round(s), 0.0, static_cast<double>(n_)));
    if (i + j > n_) {
      const std::int64_t i2 = n_ - j, j2 = n_ - i;  // (i2, j) or (i, j2)
      if (dot(f, grid_point(i2, j)) >= dot(f, grid_point(i, j2))) i = i2;
      else j = j2;
    }
    if (i == n_) return special(6, axis_code(unfold({1, 0, 0}, octant, sextant)));
    if (j == n_) return special(7, octant);
    return (octant << (3 + 2 * q_)) | (sextant << (2 * q_)) | (static_cast<std::uint32_t>(i) << q_) |
           static_cast<std::uint32_t>(j);
  }

 private:
  Vec3 grid_point(std::int64_t i, std::int64_t j) const {
    if (i == n_ && j == 0) return {1, 0, 0};
    const double psi = kPsiMax * static_cast<double>(j) / n_;
    // On the patch's two mirror edges the folded point must be exactly
    // symmetric, so that its images in the neighbouring sextants have the
    // same bits: x = z on i = 0 (theta = 45 degrees), y = z on i + j = n.
    if (i == 0) {
      const double c = std::cos(psi) * std::sqrt(0.5);
      return normalized(Vec3{c, std::sin(psi), c});
    }
    if (i + j == n_) {
      const double y = std::sin(psi);
      return normalized(Vec3{std::sqrt(std::max(0.0, std::cos(2 * psi))), y, y});
    }
    const double theta = std::asin(std::tan(kPsiMax * static_cast<double>(n_ - i) / n_));
    return normalized(Vec3{std::cos(theta) * std::cos(psi), std::sin(psi), std::sin(theta) * std::cos(psi)});
  }
  static Vec3 unfold(Vec3 v, std::uint32_t octant, std::uint32_t sextant) {
    if (sextant & 4) std::swap(v.x, v.z);
    if (sextant & 2) std::swap(v.y, v.z);
    if (sextant & 1) std::swap(v.x, v.y);
    if (octant & 4) v.x = -v.x;
    if (octant & 2) v.y = -v.y;
    if (octant & 1) v.z = -v.z;
    return v;
  }
  static std::uint32_t axis_code(Vec3 a) {
    if (a.x != 0) return a.x < 0 ? 1 : 0;
    if (a.y != 0) return a.y < 0 ? 3 : 2;
    return a.z < 0 ? 5 : 4;
  }
  std::uint32_t special(std::uint32_t sextant, std::uint32_t octant) const {
    return (octant << (3 + 2 * q_)) | (sextant << (2 * q_));
  }
  unsigned q_;
  std::int64_t n_;
};

}  // namespace

std::unique_ptr<Codec> make_deering_codec(const CodecSpec& spec) {
  if (spec.bits < 6 || spec.bits > 32) throw bits_range_error("deering", 6, 32, spec.bits);
  return std::make_unique<DeeringCodec>(spec.bits, (spec.bits - 6) / 2);
}

}  // namespace normpack
