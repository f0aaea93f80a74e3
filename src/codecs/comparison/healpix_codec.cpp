// HEALPix: Gorski et al. 2005, "HEALPix: a framework for high-resolution
// discretization and fast analysis of data distributed on the sphere"
// (Griffith et al. 2007, Table 3). Uses the real library, Debian's
// healpix_cxx (T_Healpix_Base<int64>, NESTED scheme).
//
// The codes: the 12 nside^2 pixels in NESTED order, whose centres are the
// directions, PLUS the two poles as two extra codes, 12 nside^2 (north) and
// 12 nside^2 + 1 (south). The paper's 49,154 at 16 bits is 12 * 64^2 + 2:
// the pixel centres alone leave a hole at each pole (no pixel centre lies
// on a pole; the nearest sit 0.731 degrees away at nside 64, and the hull
// of the centres alone would be bounded by that polar cap, not by the
// pixels), so the poles are added.
//
// Left open, and chosen here:
// - nside is the largest power of two with 12 nside^2 + 2 <= 2^b (NESTED
//   needs a power of two; the paper's 16-bit count fixes nside = 64 there,
//   although 12 * 73^2 + 2 would also fit). 4 bits (nside 1) to 32 bits
//   (nside 2^14).
// - The encoder is HEALPix's own vec2pix (the pixel containing the
//   direction), then the pole instead when the pole is closer than that
//   pixel's centre. Codes from 12 nside^2 + 2 up are invalid.
#include <healpix_base.h>

#include <cmath>

#include "codecs/factories.hpp"
#include "codecs/common/hull_bound_codec.hpp"

namespace normpack {
namespace {

class HealpixCodec final : public HullBoundCodec {
 public:
  HealpixCodec(unsigned bits, int order)
      : HullBoundCodec("healpix", "", bits, (12ull << (2 * order)) + 2),
        base_(order, NEST),
        npix_(static_cast<std::uint64_t>(base_.Npix())) {}

  std::uint64_t pixels() const { return npix_; }

  bool is_valid(std::uint32_t code) const override { return code < npix_ + 2; }

  Vec3 direction(std::uint32_t code) const override {
    if (code == npix_) return {0, 0, 1};
    if (code == npix_ + 1) return {0, 0, -1};
    const vec3 v = base_.pix2vec(static_cast<int64>(code));
    return normalized(Vec3{v.x, v.y, v.z});
  }

  std::uint32_t encode_unit(Vec3 n) const override {
    const auto pix = static_cast<std::uint32_t>(base_.vec2pix(vec3(n.x, n.y, n.z)));
    const double d = dot(n, direction(pix));
    if (n.z > d) return static_cast<std::uint32_t>(npix_);
    if (-n.z > d) return static_cast<std::uint32_t>(npix_ + 1);
    return pix;
  }

 private:
  T_Healpix_Base<int64> base_;
  std::uint64_t npix_;
};

}  // namespace

std::unique_ptr<Codec> make_healpix_codec(const CodecSpec& spec) {
  if (spec.bits < 4 || spec.bits > 32) throw bits_range_error("healpix", 4, 32, spec.bits);
  int order = 0;
  while (order < 14 && (12ull << (2 * (order + 1))) + 2 <= (std::uint64_t{1} << spec.bits)) ++order;
  return std::make_unique<HealpixCodec>(spec.bits, order);
}

}  // namespace normpack
