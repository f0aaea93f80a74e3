// The Octahedron method: Botsch, Wiratanaya and Kobbelt 2002, "Efficient
// High Quality Rendering of Point Sampled Geometry" (EGWR; Griffith et al.
// 2007, Table 3 "Octahedron"): the octahedron subdivided recursively, new
// vertices projected onto the sphere, and the unit normals of the faces
// (their spherical circumcentres) as the representatives.
//
// Code layout: base face (3 bits, the catalogue's octahedron face order)
// then L levels of child digits, 2 bits each, most significant first
// (projected_subdivision.hpp); L = floor((b - 3) / 2), so 8 4^L codes,
// all distinct: 32,768 at 16 bits (its top bit unused), as in the paper.
// Codes from 8 4^L up are invalid.
//
// Left open, and chosen here: the encoder is the hierarchy's own descent
// (the face containing the input at each level, as the paper's FIND_FACE);
// its code is that leaf face, whose normal is not always the nearest
// representative. No table: a decode walks the L levels.
#include "codecs/factories.hpp"
#include "codecs/common/hull_bound_codec.hpp"
#include "codecs/comparison/projected_subdivision.hpp"
#include "normpack/research/catalogue.hpp"

namespace normpack {
namespace {

class OctahedronCodec final : public HullBoundCodec {
 public:
  OctahedronCodec(unsigned bits, int levels)
      : HullBoundCodec("octahedron", "", bits, std::uint64_t{8} << (2 * levels)),
        base_(make_polyhedron("octahedron")), locator_(base_), levels_(levels) {}

  bool is_valid(std::uint32_t code) const override { return (std::uint64_t{code} >> (2 * levels_)) < 8; }

  Vec3 direction(std::uint32_t code) const override {
    const auto f = projected::face(projected::base_face(base_, code >> (2 * levels_)),
                                   code & ((std::uint64_t{1} << (2 * levels_)) - 1), levels_);
    return face_normal(f[0], f[1], f[2]);
  }

  std::uint32_t encode_unit(Vec3 n) const override {
    const std::size_t f = locator_.find(n);
    auto t = projected::base_face(base_, f);
    const std::uint64_t digits = projected::descend(n, t, levels_);
    return static_cast<std::uint32_t>((std::uint64_t{f} << (2 * levels_)) | digits);
  }

 private:
  Polyhedron base_;
  FaceLocator locator_;
  int levels_;
};

}  // namespace

std::unique_ptr<Codec> make_octahedron_codec(const CodecSpec& spec) {
  if (spec.bits < 3 || spec.bits > 32) throw bits_range_error("octahedron", 3, 32, spec.bits);
  return std::make_unique<OctahedronCodec>(spec.bits, static_cast<int>((spec.bits - 3) / 2));
}

}  // namespace normpack
