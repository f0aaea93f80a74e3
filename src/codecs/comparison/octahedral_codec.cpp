// The octahedral method with plain rounding: the encoder of meshoptimizer's
// meshopt_encodeFilterOct (Kapoulkine) and, in its own code layout, of
// Draco's normal quantization: Meyer et al. 2010 / Cigolle et al. 2014.
// Code layout and decoding: octahedral_map.hpp.
//
// Left open, and chosen here:
// - Rounding as meshopt_quantizeSnorm: v * s, plus 0.5 with v's sign, then
//   truncated (half away from zero). normpack computes in double from the
//   double-normalised input where meshoptimizer computes in float, so the
//   two agree bit for bit except where the exact value lies within float
//   rounding of a .5 tie (tests/codecs/test_methods.cpp counts those).
// - Odd budgets leave their top bit unused (both components get the same
//   K = floor(b/2) bits, as in meshoptimizer and Draco).
// - Draco stores the same grid as unsigned integers offset by its centre and
//   canonicalises the folded border differently; its codes are not these
//   bit patterns.
#include <cmath>

#include "codecs/factories.hpp"
#include "codecs/comparison/octahedral_grid_codec.hpp"

namespace normpack {
namespace {

class OctahedralCodec final : public OctahedralGridCodec {
 public:
  explicit OctahedralCodec(unsigned bits) : OctahedralGridCodec("octahedral", bits, Encoder::rounding) {}

  std::uint32_t encode_unit(Vec3 n) const override {
    double fx, fy;
    octahedral::project(n, fx, fy);
    return g_.pack(snorm(fx), snorm(fy));
  }

 private:
  std::int32_t snorm(double v) const {
    v = v < -1 ? -1 : v > 1 ? 1 : v;
    return static_cast<std::int32_t>(v * g_.s + (v >= 0 ? 0.5 : -0.5));
  }
};

}  // namespace

std::unique_ptr<Codec> make_octahedral_codec(const CodecSpec& spec) {
  if (spec.bits < 4 || spec.bits > 32) throw bits_range_error("octahedral", 4, 32, spec.bits);
  return std::make_unique<OctahedralCodec>(spec.bits);
}

}  // namespace normpack
