// The barycentric method: Griffith, Koutek and Post 2007, section 4.3,
// Algorithm 4 (COMPRESS_BARYCENTRIC).
//
// Code layout (docs/codes.md): face << 2c | i << c | j, where c bits hold each
// of i and j, d = 2^c - 1, and (i, j, d - i - j) are the integer weights of
// the face's vertices in canonical order (ascending global vertex index).
// Decoding is normalize(i v0 + j v1 + k v2), no table.
//
// Left open by the paper, and chosen here:
// - Barycentric coordinates of the intersection of n with the face plane are
//   computed from triple products, u0 = det(n, v1, v2) / sum, which is the
//   central projection exactly and needs no division by n.n_f.
// - A lattice point on a base edge or corner belongs to several faces. The
//   encoder always returns one canonical code for it (the lowest-numbered
//   face that contains it), so encode(decode(c)) == c for every code the
//   encoder produces; the other codes of the same point still decode, to the
//   same bits (the canonical summation order makes them identical).
// - FIND_FACE in O(1): a cube-map grid lists the few base faces each cell
//   touches (find_face.hpp, GridFaceLocator), and returns the same face as
//   the paper's scan for every input.
// - Among the 1 to 3 lattice points of the lattice triangle, the nearest by
//   squared chord |n - p|^2 in double (dot products lose half the digits
//   near cos = 1, where the 24- and 32-bit lattices live).
// - Batches at 16 bits and below, once the codec has encoded 2^22 normals
//   and where Theorem 3 holds, by the nearest grid of every lattice point
//   (nearest_grid.hpp), which returns the same codes (see kLatticeTieSlack).
// encode_unit and direction are the scalar references of the SIMD kernels
// (kernels/barycentric_encode.cpp, lattice_decode.cpp), which repeat their operations in the same order.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "codecs/common/barycentric_kernel_data.hpp"
#include "kernels/decode_cache.hpp"
#include "codecs/factories.hpp"
#include "codecs/common/find_face.hpp"
#include "codecs/common/nearest_grid.hpp"
#include "kernels/barycentric_encode.hpp"
#include "kernels/block_loops.hpp"
#include "kernels/lattice_decode.hpp"
#include "kernels/lookup_decode.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "normpack/research/refine.hpp"
#include "util/once_isolated.hpp"

namespace normpack {
namespace {

// The nearest grid (nearest_grid.hpp) as the batch encoder, at 16 bits and
// below, where it is certified that the reference encodes nearest: there it
// is faster than the float filter (docs/performance.md), and it gives the
// reference's codes (kLatticeTieSlack).
constexpr unsigned kNearestGridMaxBits = 16;

class BarycentricCodec final : public CodecCore {
 public:
  BarycentricCodec(Polyhedron base, unsigned bits, BarycentricLayout layout)
      : CodecCore("barycentric", base.name, bits, barycentric_vertex_count(base.faces.size(), layout.d)),
        base_(std::move(base)),
        layout_(layout),
        locator_(base_),
        faces_(canonical_faces(base_)) {
    if (faces_.size() >= (1u << 24)) throw std::invalid_argument("barycentric: too many base faces");
    for (const CanonicalFace& f : faces_) {
      const double s = triple(f.v[0], f.v[1], f.v[2]) > 0 ? 1.0 : -1.0;
      weights_.push_back({s * cross(f.v[1], f.v[2]), s * cross(f.v[2], f.v[0]), s * cross(f.v[0], f.v[1])});
    }
    // Canonical owners: the lowest face holding each vertex, and each edge.
    vertex_owner_.assign(base_.vertices.size(), UINT32_MAX);
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_owner;
    for (std::uint32_t f = 0; f < faces_.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        vertex_owner_[faces_[f].id[k]] = std::min(vertex_owner_[faces_[f].id[k]], f);
        const auto key = std::make_pair(faces_[f].id[k], faces_[f].id[(k + 1) % 3]);
        const auto sorted = std::minmax(key.first, key.second);
        auto [it, inserted] = edge_owner.try_emplace({sorted.first, sorted.second}, f);
        if (!inserted) it->second = std::min(it->second, f);
      }
    for (std::uint32_t f = 0; f < faces_.size(); ++f) {
      std::array<std::uint32_t, 3> owners{};
      for (int z = 0; z < 3; ++z) {
        const std::uint32_t p = faces_[f].id[(z + 1) % 3], q = faces_[f].id[(z + 2) % 3];
        owners[z] = edge_owner.at({std::min(p, q), std::max(p, q)});
      }
      edge_owner_.push_back(owners);
    }
    build_tables();
  }

  double error_bound() const override { return certificate().error_bound; }
  bool encodes_nearest() const override { return certificate().nearest(); }

  bool is_valid(std::uint32_t code) const override {
    const std::uint64_t face = std::uint64_t{code} >> (2 * layout_.coord_bits);
    const std::uint32_t mask = (std::uint32_t{1} << layout_.coord_bits) - 1;
    const std::uint32_t i = (code >> layout_.coord_bits) & mask, j = code & mask;
    return face < faces_.size() && i + j <= layout_.d;
  }

  double float_allowance() const override { return float_allowance_; }

  // The float decode that the SIMD kernel repeats lane by lane:
  // p = (i v0 + j v1) + k v2 with the corners rounded to float, then
  // p * (1 / sqrt(p.p)). Each component of p is off by at most 4u (1 + u)
  // times sum_s w_s |v_s,axis| (corner u, product u, two sums u each), so
  // the vector by at most 4.0001u d (the triangle inequality over the unit
  // corners); p has length at least d h, h the face plane's distance from
  // the origin; normalising moves each component by u relative. Hence the
  // decoded direction lies within asin(4.0001u / h) + asin(u) of
  // direction(code): float_allowance_.
  Float3 decode_valid(std::uint32_t code) const override {
    const std::uint32_t mask = (std::uint32_t{1} << layout_.coord_bits) - 1;
    const std::uint32_t face = code >> (2 * layout_.coord_bits);
    const std::uint32_t i = (code >> layout_.coord_bits) & mask, j = code & mask;
    const float w[3] = {static_cast<float>(i), static_cast<float>(j), static_cast<float>(layout_.d - i - j)};
    const simd::BarycentricTables& t = kernel_->tables();
    return simd::float_lattice_point(w, t.float_corners + face, t.column_stride);
  }

  Vec3 direction(std::uint32_t code) const override {
    const std::uint32_t mask = (std::uint32_t{1} << layout_.coord_bits) - 1;
    const std::uint32_t face = code >> (2 * layout_.coord_bits);
    const std::uint32_t i = (code >> layout_.coord_bits) & mask, j = code & mask;
    return barycentric_point(faces_[face], i, j, layout_.d - i - j);
  }

  std::uint32_t encode_unit(Vec3 n) const override {
    const std::uint32_t f = static_cast<std::uint32_t>(locator_.find(n));
    const auto& e = weights_[f];
    // Clamp: only the fallback face of FIND_FACE can give a negative weight,
    // and then only by rounding.
    double w[3] = {std::max(0.0, dot(e[0], n)), std::max(0.0, dot(e[1], n)), std::max(0.0, dot(e[2], n))};
    const double sum = w[0] + w[1] + w[2];
    const std::int64_t d = layout_.d;
    std::int64_t fl[3];
    for (int k = 0; k < 3; ++k) {
      const double scaled = sum > 0 ? w[k] * static_cast<double>(d) / sum : static_cast<double>(d) / 3;
      fl[k] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(scaled)), 0, d);
    }
    const std::int64_t deficit = d - (fl[0] + fl[1] + fl[2]);
    // The lattice triangle holding the point: its own lattice point when the
    // weights are integers, a "lower" triangle when one unit is missing, an
    // "upper" one when two are (Algorithm 4's two cases). Rounding can leave
    // three missing, or one too many, next to a lattice point.
    std::int64_t cand[3][3];
    int count = 0;
    auto add = [&](int a, int b, int c) {
      std::int64_t q[3] = {fl[0] + a, fl[1] + b, fl[2] + c};
      if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] + q[1] + q[2] != d) return;
      std::copy(q, q + 3, cand[count++]);
    };
    switch (deficit) {
      case 0: add(0, 0, 0); break;
      case 1: add(1, 0, 0); add(0, 1, 0); add(0, 0, 1); break;
      case 2: add(0, 1, 1); add(1, 0, 1); add(1, 1, 0); break;
      case 3: add(1, 1, 1); break;
      default: add(-1, 0, 0); add(0, -1, 0); add(0, 0, -1); break;
    }
    if (count == 0) {  // cannot happen; keep the encoder total anyway
      fl[0] = d, fl[1] = fl[2] = 0;
      add(0, 0, 0);
    }
    int best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (int c = 0; c < count; ++c) {
      const Vec3 p = barycentric_point(faces_[f], static_cast<double>(cand[c][0]), static_cast<double>(cand[c][1]),
                                       static_cast<double>(cand[c][2]));
      const double dx = n.x - p.x, dy = n.y - p.y, dz = n.z - p.z;
      const double dd = (dx * dx + dy * dy) + dz * dz;
      if (dd < best_d) best_d = dd, best = c;
    }
    return canonical_code(f, cand[best]);
  }

 protected:
  void encode_strided(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                      EncodeReport& report) const override {
    if (nearest_ && encodes_nearest() && nearest_->worth_building(count)) {
      nearest_->encode_labelled(in, stride, count, out, report, [&](Vec3 u) { return encode_unit(u); },
                                kLatticeTieSlack);
      return;
    }
    simd::encode_blocks(
        in, stride, count, out, report,
        [&](const float* xyz, std::size_t n, std::uint32_t* o, std::uint32_t* deferred) {
          return simd::barycentric_encode(kernel_->tables(), xyz, n, o, deferred);
        },
        [&](Vec3 u) { return encode_unit(u); });
  }

  void decode_strided(const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                      DecodeReport& report, bool streaming) const override {
    // Small code spaces through the cache (decode_cache.hpp), on every
    // target: one lookup beats the float kernel on AVX2 and on AVX-512 alike,
    // where the lookup kernel reads NaN-marked tables too
    // (docs/performance.md). Invalid codes: i + j > d, or no such face.
    if (bits() <= 16 && count >= kDecodeCacheMinBatch) {
      cache_.decode_marking_invalid(*this, std::size_t{1} << bits(), in, count, out, stride, report, streaming,
                                    [&](auto... args) { float_decode(args...); });
      return;
    }
    float_decode(in, count, out, stride, report, streaming);
  }

 private:
  void float_decode(const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                    DecodeReport& report, bool streaming) const {
    simd::decode_blocks(
        *this, in, count, out, stride, report, streaming,
        [&](const std::uint32_t* codes, std::size_t n, float* xyz, std::uint32_t* deferred, bool stream) {
          return simd::barycentric_decode(kernel_->tables(), codes, n, xyz, deferred, stream);
        });
  }

  // The code of lattice point w of face f, re-expressed in the canonical
  // owner face when the point lies on a base edge or corner: owner_map_'s
  // entry for the point's case (inside; on the edge opposite slot z; at the
  // corner of slot k) gives the owner and, for its slots 0 and 1, the slot of
  // f whose weight they take (a zero weight where the owner's vertex is not
  // f's).
  std::uint32_t canonical_code(std::uint32_t f, const std::int64_t w[3]) const {
    const int zeros = (w[0] == 0) + (w[1] == 0) + (w[2] == 0);
    int which = 0;
    if (zeros == 2) which = 4 + (w[0] != 0 ? 0 : w[1] != 0 ? 1 : 2);
    else if (zeros == 1) which = 1 + (w[0] == 0 ? 0 : w[1] == 0 ? 1 : 2);
    const std::uint32_t entry = owner_map_[7 * f + which];
    const std::uint32_t owner = entry & 0xFFFFFF;
    const auto m0 = static_cast<std::uint32_t>(w[(entry >> 24) & 3]), m1 = static_cast<std::uint32_t>(w[(entry >> 26) & 3]);
    return (owner << (2 * layout_.coord_bits)) | (m0 << layout_.coord_bits) | m1;
  }

  void build_tables() {
    const auto slot_of = [&](std::uint32_t owner, int s, std::uint32_t f, std::uint32_t zero_slot) {
      for (std::uint32_t k = 0; k < 3; ++k)
        if (faces_[owner].id[s] == faces_[f].id[k]) return k;
      return zero_slot;
    };
    for (std::uint32_t f = 0; f < faces_.size(); ++f) {
      const auto entry = [](std::uint32_t owner, std::uint32_t p0, std::uint32_t p1) {
        return owner | (p0 << 24) | (p1 << 26);
      };
      owner_map_.push_back(entry(f, 0, 1));
      for (std::uint32_t z = 0; z < 3; ++z) {
        const std::uint32_t o = edge_owner_[f][z];
        owner_map_.push_back(entry(o, slot_of(o, 0, f, z), slot_of(o, 1, f, z)));
      }
      for (std::uint32_t k = 0; k < 3; ++k) {
        const std::uint32_t o = vertex_owner_[faces_[f].id[k]];
        owner_map_.push_back(entry(o, slot_of(o, 0, f, (k + 1) % 3), slot_of(o, 1, f, (k + 1) % 3)));
      }
    }
    kernel_.emplace(locator_, faces_, weights_, owner_map_, layout_.coord_bits, layout_.d);
    float_allowance_ = simd::float_lattice_allowance(kernel_->plane_distance());
    if (bits() <= kNearestGridMaxBits)
      nearest_.emplace(
          lattice_points_, lattice_floats_,
          [this] {
            build_lattice_points();
            return NearestVertexGrid::Source{error_bound(), bucketed_near_query(lattice_points_)};
          },
          &lattice_codes_);
  }

  // Every distinct lattice point, by its canonical code, for the nearest
  // grid (on its first use; again, from scratch, if a build threw, as
  // bad_alloc can).
  void build_lattice_points() const {
    lattice_codes_.clear();
    lattice_points_.clear();
    const std::uint32_t d = layout_.d, c = layout_.coord_bits;
    for (std::uint32_t f = 0; f < faces_.size(); ++f)
      for (std::uint32_t i = 0; i <= d; ++i)
        for (std::uint32_t j = 0; i + j <= d; ++j) {
          const std::int64_t w[3] = {i, j, d - i - j};
          const std::uint32_t code = canonical_code(f, w);
          if (code == (f << 2 * c | i << c | j)) lattice_codes_.push_back(code);
        }
    if (lattice_codes_.size() != unique_normals()) throw std::logic_error("barycentric: canonical codes miscounted");
    for (const std::uint32_t code : lattice_codes_) lattice_points_.push_back(direction(code));
    lattice_floats_ = simd::lookup_table(lattice_points_);
  }

  const Certificate& certificate() const {
    call_once_isolated(certified_, [&] { certificate_ = certify_barycentric(base_, layout_.d); });
    return certificate_;
  }

  Polyhedron base_;
  BarycentricLayout layout_;
  GridFaceLocator locator_;
  std::vector<CanonicalFace> faces_;
  std::vector<std::array<Vec3, 3>> weights_;          // per face, canonical slot order
  std::vector<std::uint32_t> vertex_owner_;           // per global vertex
  std::vector<std::array<std::uint32_t, 3>> edge_owner_;  // per face, per slot z: owner of the edge opposite z
  std::vector<std::uint32_t> owner_map_;                  // per face, 7 cases (canonical_code)
  std::optional<BarycentricKernelData> kernel_;           // the SIMD kernels' tables
  double float_allowance_ = 0;
  mutable std::once_flag certified_;
  mutable Certificate certificate_;
  DecodeCache cache_;  // every code's float decode, at 16 bits and below (decode_cache.hpp)
  // At 16 bits and below: every distinct lattice point (its direction, as
  // floats, its canonical code), and the nearest grid over them.
  mutable std::vector<Vec3> lattice_points_;
  mutable HugePageVector<float> lattice_floats_;
  mutable std::vector<std::uint32_t> lattice_codes_;
  std::optional<NearestVertexGrid> nearest_;
};

}  // namespace

std::unique_ptr<Codec> make_barycentric_codec(const CodecSpec& spec) {
  if (spec.base.empty()) throw std::invalid_argument("the barycentric method needs a base polyhedron (--base)");
  Polyhedron base = make_polyhedron(spec.base);
  const auto layout = barycentric_layout_for_bits(base.faces.size(), spec.bits);
  if (!layout) {
    const auto min_layout_bits = [&] {
      unsigned b = 1;
      while (b <= 32 && !barycentric_layout_for_bits(base.faces.size(), b)) ++b;
      return b;
    }();
    throw std::invalid_argument("barycentric on " + spec.base + " (" + std::to_string(base.faces.size()) +
                                " faces) takes " + std::to_string(min_layout_bits) + " to 32 bits, not " +
                                std::to_string(spec.bits));
  }
  return std::make_unique<BarycentricCodec>(std::move(base), spec.bits, *layout);
}

}  // namespace normpack
