// PNORMS: Oliveira and Buxton 2006, "PNORMS: Platonic Derived Normals for
// Error Bound Compression" (VRST; Griffith et al. 2007, Table 3, on the
// icosahedron). A Platonic solid's faces subdivided recursively (midpoints
// projected onto the sphere); every face of every level is a code, its unit
// normal the representative, so that a stream can stop at the coarsest
// level that meets its error target.
//
// Code layout: level by level, coarsest first. Level l holds F 4^l codes
// starting at F (4^l - 1) / 3; within it, base face << 2l | child digits
// (projected_subdivision.hpp). L is the deepest level with
// F (4^(L+1) - 1) / 3 <= 2^b: on the icosahedron at 16 bits, levels 0..5,
// 27,300 codes. Codes past the last level are invalid.
// The centre child of an equilateral face has the same normal as its parent
// (by symmetry), so on a Platonic base each face's chain of centre children
// repeats one direction L times: 27,300 - 20 * 5 = 27,200 distinct, the
// paper's Table 3 count. The decoder returns the base face's normal for
// such a chain, so the repeats are exact.
//
// Left open, and chosen here:
// - Any catalogue polyhedron can be the base (--base; default icosahedron);
//   "equilateral" is tested per base face (side lengths equal to 1e-12).
// - The encoder descends to the deepest level (the finest code; PNORMS's
//   error target set to zero). Coarser codes are valid: a PNORMS stream
//   with a looser target holds them.
#include <cmath>
#include <vector>

#include "codecs/factories.hpp"
#include "codecs/common/hull_bound_codec.hpp"
#include "codecs/comparison/projected_subdivision.hpp"
#include "normpack/research/catalogue.hpp"

namespace normpack {
namespace {

std::uint64_t level_offset(std::uint64_t F, int l) { return F * (((std::uint64_t{1} << (2 * l)) - 1) / 3); }

bool equilateral(const projected::Tri& t) {
  const double a = angle_between(t[0], t[1]), b = angle_between(t[1], t[2]), c = angle_between(t[2], t[0]);
  return std::abs(a - b) < 1e-12 && std::abs(b - c) < 1e-12;
}

std::uint64_t unique_count(const Polyhedron& p, int levels) {
  std::uint64_t equi = 0;
  for (std::size_t f = 0; f < p.faces.size(); ++f) equi += equilateral(projected::base_face(p, f));
  return level_offset(p.faces.size(), levels + 1) - equi * static_cast<std::uint64_t>(levels);
}

class PnormsCodec final : public HullBoundCodec {
 public:
  PnormsCodec(Polyhedron base, unsigned bits, int levels)
      : HullBoundCodec("pnorms", base.name, bits, unique_count(base, levels)),
        base_(std::move(base)), locator_(base_), levels_(levels) {
    for (std::size_t f = 0; f < base_.faces.size(); ++f) equilateral_.push_back(equilateral(projected::base_face(base_, f)));
  }

  bool is_valid(std::uint32_t code) const override { return code < level_offset(base_.faces.size(), levels_ + 1); }

  Vec3 direction(std::uint32_t code) const override {
    const std::uint64_t F = base_.faces.size();
    int l = 0;
    while (code >= level_offset(F, l + 1)) ++l;
    const std::uint64_t local = code - level_offset(F, l);
    const std::uint64_t f = local >> (2 * l), digits = local & ((std::uint64_t{1} << (2 * l)) - 1);
    const std::uint64_t centre_chain = ((std::uint64_t{1} << (2 * l)) - 1);  // all digits 3
    const auto base = projected::base_face(base_, f);
    if (digits == centre_chain && equilateral_[f]) return face_normal(base[0], base[1], base[2]);
    const auto t = projected::face(base, digits, l);
    return face_normal(t[0], t[1], t[2]);
  }

  std::uint32_t encode_unit(Vec3 n) const override {
    const std::size_t f = locator_.find(n);
    auto t = projected::base_face(base_, f);
    const std::uint64_t digits = projected::descend(n, t, levels_);
    return static_cast<std::uint32_t>(level_offset(base_.faces.size(), levels_) +
                                      ((std::uint64_t{f} << (2 * levels_)) | digits));
  }

 private:
  Polyhedron base_;
  FaceLocator locator_;
  int levels_;
  std::vector<bool> equilateral_;
};

}  // namespace

std::unique_ptr<Codec> make_pnorms_codec(const CodecSpec& spec) {
  Polyhedron base = make_polyhedron(spec.base.empty() ? "icosahedron" : spec.base);
  const std::uint64_t F = base.faces.size();
  const std::uint64_t budget = spec.bits >= 64 ? UINT64_MAX : (std::uint64_t{1} << std::min(spec.bits, 63u));
  unsigned lo = 1;
  while (level_offset(F, 1) > (std::uint64_t{1} << lo)) ++lo;
  if (spec.bits < lo || spec.bits > 32) throw bits_range_error("pnorms on " + base.name, lo, 32, spec.bits);
  int levels = 0;
  while (level_offset(F, levels + 2) <= budget) ++levels;
  return std::make_unique<PnormsCodec>(std::move(base), spec.bits, levels);
}

}  // namespace normpack
