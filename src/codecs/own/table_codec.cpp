// The table method: a stored table of directions placed offline for the
// smallest certified bound, one code per direction, nearest-code encoding.
// One table today: base lattice-115 at 16 bits, 2^16 directions, every code
// used. Codes 0 to 65089 started as the points of dense lattice-115 (d = 24)
// of the same code, codes 65090 to 65535 as 446 points inserted at the
// centres of the largest empty caps; then every point was moved by
// scripts/optimize_table.cpp (L-BFGS on a soft maximum of the hull
// triangles' circumradii, re-hulling between rounds). The table is stored,
// fixed forever, in table_lattice-115_16.inc: one 48-bit word per code, two
// 24-bit octahedral coordinates (docs/codes.md gives the exact decoding
// arithmetic). The base names the lattice the table grew from; its vertices
// do not enter the directions.
//
// Encoding is exactly nearest, by the grid search of nearest_grid.hpp (the
// same as the subdivision codec's, and its SIMD kernel), over candidate
// lists gathered from a coarse bucketing of the directions.
// The bound is Theorem 1 over the table's convex hull (its spherical
// Delaunay triangulation; what certify_directions computes on the same
// table; tests/codecs/test_table_codec.cpp checks that they agree). Every
// direction is within that bound of its nearest code, which the grid takes
// as its covering radius.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "codecs/factories.hpp"
#include "codecs/common/nearest_grid.hpp"
#include "kernels/lookup_decode.hpp"
#include "normpack/research/frontier.hpp"

namespace normpack {
namespace {

constexpr std::uint64_t kLattice115Bits16[] = {
#include "codecs/own/table_lattice-115_16.inc"
};
static_assert(std::size(kLattice115Bits16) == 65536);

class TableCodec final : public CodecCore {
 public:
  TableCodec(std::string base, unsigned bits, std::span<const std::uint64_t> words)
      : CodecCore("table", base, bits, words.size()),
        nearest_(table_, floats_, [this] { return NearestVertexGrid::Source{error_bound_, bucketed_near_query(table_)}; }) {
    table_.resize(words.size());
    for (std::size_t c = 0; c < table_.size(); ++c) table_[c] = table_direction(words[c]);
    floats_ = simd::lookup_table(table_);
    // Theorem 1 over the table's hull, compiled into the frontier table: the
    // table is fixed, and hulling its 65536 points took half a second of
    // every run. tests/codecs/test_table_codec.cpp certifies the same points
    // with Qhull (every code a hull vertex, the origin inside) and checks the
    // compiled value against that certificate.
    const FrontierEntry* row = find_frontier_row(frontier_table(), {"table", this->base(), this->bits()});
    if (!row) throw std::logic_error(name() + ": no compiled bound in the frontier table");
    error_bound_ = row->error_bound;
  }

  double error_bound() const override { return error_bound_; }
  bool encodes_nearest() const override { return true; }
  bool is_valid(std::uint32_t code) const override { return code < table_.size(); }
  Vec3 direction(std::uint32_t code) const override { return table_[code]; }

  // The scalar reference of the SIMD kernel (kernels/lookup_decode.cpp).
  std::uint32_t encode_unit(Vec3 n) const override { return nearest_.nearest(n); }

 protected:
  void encode_strided(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                      EncodeReport& report) const override {
    nearest_.encode_batch(in, stride, count, out, report);
  }

  // One lookup per code (the default decode_valid's bits).
  void decode_strided(const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                      DecodeReport& report, bool streaming) const override {
    simd::lookup_decode_blocks(*this, floats_, in, count, out, stride, report, streaming);
  }

 private:
  std::vector<Vec3> table_;
  HugePageVector<float> floats_;  // the directions as floats (simd::lookup_table)
  double error_bound_ = 0;
  NearestVertexGrid nearest_;  // over table_ and floats_, error_bound_ its covering radius
};

}  // namespace

Vec3 table_direction(std::uint64_t word) {
  double u = static_cast<double>(word >> 24) * 0x1p-23 - 1;
  double v = static_cast<double>(word & 0xFFFFFF) * 0x1p-23 - 1;
  const double z = 1 - std::fabs(u) - std::fabs(v);
  if (z < 0) {
    const double fu = (1 - std::fabs(v)) * (u >= 0 ? 1 : -1);
    const double fv = (1 - std::fabs(u)) * (v >= 0 ? 1 : -1);
    u = fu, v = fv;
  }
  return normalized(Vec3{u, v, z});
}

std::unique_ptr<Codec> make_table_codec(const CodecSpec& spec) {
  if (spec.base != "lattice-115")
    throw std::invalid_argument("the table method has one table: --base lattice-115 --bits 16 (not base '" +
                                spec.base + "')");
  if (spec.bits != 16)
    throw std::invalid_argument("table on lattice-115 takes 16 bits, not " + std::to_string(spec.bits));
  return std::make_unique<TableCodec>(spec.base, spec.bits, kLattice115Bits16);
}

}  // namespace normpack
