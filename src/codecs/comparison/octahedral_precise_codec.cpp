// The octahedral method with the "precise" encoder of Cigolle, Donow, Evangelakos,
// Mara, McGuire and Meyer 2014, "A Survey of Efficient Representations of
// Independent Unit Vectors" (JCGT 3(2), section 3, oct-precise): of the four
// grid points around the projected position (floor and ceiling of each
// coordinate), keep the one whose decoded direction is nearest the input.
// Same code layout and decoder as "octahedral" (octahedral_map.hpp), so
// its codes decode with meshoptimizer's decoder too.
//
// Left open, and chosen here: "nearest" by the largest dot product in
// double precision; ties keep the first of (floor, floor), (ceil, floor),
// (floor, ceil), (ceil, ceil). The four neighbours are not always enough for
// the true nearest grid point across the fold of the lower hemisphere, so
// this is not a nearest-point encoder either (table3 measures it).
#include <algorithm>
#include <cmath>

#include "codecs/factories.hpp"
#include "codecs/comparison/octahedral_grid_codec.hpp"

namespace normpack {
namespace {

class OctahedralPreciseCodec final : public OctahedralGridCodec {
 public:
  explicit OctahedralPreciseCodec(unsigned bits) : OctahedralGridCodec("octahedral-precise", bits, Encoder::precise) {}

  std::uint32_t encode_unit(Vec3 n) const override {
    double fx, fy;
    octahedral::project(n, fx, fy);
    const double s = g_.s;
    const auto fl = [&](double v) {
      return static_cast<std::int32_t>(std::clamp(std::floor(v * s), -s, s));
    };
    const std::int32_t x0 = fl(fx), y0 = fl(fy);
    std::int32_t bx = x0, by = y0;
    double best = -2;
    for (int c = 0; c < 4; ++c) {
      const std::int32_t x = std::min(x0 + (c & 1), g_.s), y = std::min(y0 + (c >> 1), g_.s);
      const double d = dot(n, g_.direction(x, y));
      if (d > best) best = d, bx = x, by = y;
    }
    return g_.pack(bx, by);
  }
};

}  // namespace

std::unique_ptr<Codec> make_octahedral_precise_codec(const CodecSpec& spec) {
  if (spec.bits < 4 || spec.bits > 32) throw bits_range_error("octahedral-precise", 4, 32, spec.bits);
  return std::make_unique<OctahedralPreciseCodec>(spec.bits);
}

}  // namespace normpack
