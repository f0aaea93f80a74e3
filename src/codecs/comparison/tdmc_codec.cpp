// 3DMC: MPEG-4 3D Mesh Coding (ISO/IEC 14496-2), whose normal quantization
// is that of Taubin, Horn, Lazarus and Rossignac 1998, "Geometry Coding and
// VRML" (Griffith et al. 2007, Table 3 "3DMC"): the octant, then the index of
// a triangle of the octant's face of the unit octahedron, recursively
// subdivided 4-to-1 (planar, not projected: that is the difference from
// Botsch et al.'s Octahedron), a representative point of the triangle as
// the direction.
//
// Code layout: octant (3 bits: x < 0, y < 0, z < 0 from high to low) then L
// levels of child digits, 2 bits each, most significant first, in the
// planar face x + y + z = 1 with children (a, m_ab, m_ca), (m_ab, b, m_bc),
// (m_ca, m_bc, c), (m_ab, m_bc, m_ca), a, b, c = the x, y, z axes;
// L = floor((b - 3) / 2), 8 4^L codes (32,768 at 16 bits, its top bit
// unused); codes from 8 4^L up are invalid.
//
// Left open by Griffith et al.'s description, and chosen here:
// - The representative of a triangle is its centroid, normalised. (The
//   paper counts 32,258 distinct directions at 16 bits, 510 fewer than
//   8 4^6, so its 3DMC representatives coincide somewhere, on octant
//   borders presumably; with centroids none coincide: 32,768.)
// - The encoder: the octant by signs, the point's barycentric coordinates
//   in the octant face (|x|, |y|, |z|) / (|x| + |y| + |z|), then at each level
//   the child whose corner weight is >= 1/2, else the centre; the weights
//   are rescaled exactly (doubling). This is the method's own encoder; it is
//   not nearest-representative.
#include <cmath>

#include "codecs/factories.hpp"
#include "codecs/common/hull_bound_codec.hpp"

namespace normpack {
namespace {

class TdmcCodec final : public HullBoundCodec {
 public:
  TdmcCodec(unsigned bits, int levels)
      : HullBoundCodec("3dmc", "", bits, std::uint64_t{8} << (2 * levels)), levels_(levels) {}

  bool is_valid(std::uint32_t code) const override { return (std::uint64_t{code} >> (2 * levels_)) < 8; }

  Vec3 direction(std::uint32_t code) const override {
    // Triangle corners as points of the plane x + y + z = 1 (dyadic, exact).
    Vec3 t[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int l = levels_ - 1; l >= 0; --l) {
      const unsigned c = (code >> (2 * l)) & 3;
      const Vec3 ab = 0.5 * (t[0] + t[1]), bc = 0.5 * (t[1] + t[2]), ca = 0.5 * (t[2] + t[0]);
      switch (c) {
        case 0: t[1] = ab, t[2] = ca; break;
        case 1: t[0] = ab, t[2] = bc; break;
        case 2: t[0] = ca, t[1] = bc; break;
        default: t[0] = ab, t[1] = bc, t[2] = ca; break;
      }
    }
    const unsigned octant = code >> (2 * levels_);
    Vec3 p = (t[0] + t[1]) + t[2];
    if (octant & 4) p.x = -p.x;
    if (octant & 2) p.y = -p.y;
    if (octant & 1) p.z = -p.z;
    return normalized(p);
  }

  std::uint32_t encode_unit(Vec3 n) const override {
    const std::uint32_t octant = (n.x < 0 ? 4u : 0u) | (n.y < 0 ? 2u : 0u) | (n.z < 0 ? 1u : 0u);
    const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
    double w[3] = {std::abs(n.x) / l1, std::abs(n.y) / l1, std::abs(n.z) / l1};
    std::uint32_t digits = 0;
    for (int l = 0; l < levels_; ++l) {
      unsigned c = 3;
      if (w[0] >= 0.5) c = 0, w[0] = 2 * w[0] - 1, w[1] *= 2, w[2] *= 2;
      else if (w[1] >= 0.5) c = 1, w[1] = 2 * w[1] - 1, w[0] *= 2, w[2] *= 2;
      else if (w[2] >= 0.5) c = 2, w[2] = 2 * w[2] - 1, w[0] *= 2, w[1] *= 2;
      else {
        const double a = 1 - 2 * w[2], b = 1 - 2 * w[0], g = 1 - 2 * w[1];  // weights of m_ab, m_bc, m_ca
        w[0] = a, w[1] = b, w[2] = g;
      }
      digits = (digits << 2) | c;
    }
    return (octant << (2 * levels_)) | digits;
  }

 private:
  int levels_;
};

}  // namespace

std::unique_ptr<Codec> make_tdmc_codec(const CodecSpec& spec) {
  if (spec.bits < 3 || spec.bits > 32) throw bits_range_error("3dmc", 3, 32, spec.bits);
  return std::make_unique<TdmcCodec>(spec.bits, static_cast<int>((spec.bits - 3) / 2));
}

}  // namespace normpack
