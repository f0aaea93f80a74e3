// Dense barycentric codes: normpack's extension of Griffith, Koutek and Post
// 2007, section 4.3. The paper's codec spends c bits on each of two
// barycentric weights, so d = 2^c - 1 and a quarter of the codes (and the
// duplicates on base edges) go unused. Here every lattice point of the
// frequency-d refinement has exactly one code -- base vertices, then points
// inside base edges, then points inside faces (include/normpack/research/dense.hpp,
// docs/codes.md) -- so all F d^2 / 2 + 2 codes are distinct directions and d
// is any frequency that fits the budget.
//
// The directions are exactly those of the barycentric refinement
// (barycentric_point of refine.hpp, canonical vertex order), so the bound is
// certify_barycentric(base, d), which enumerates the very points decoded here:
// a base vertex or an edge point is computed by the same expression from a
// face whose other weights are zero, and adding a zero product changes no bit.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "codecs/factories.hpp"
#include "codecs/common/barycentric_kernel_data.hpp"
#include "kernels/decode_cache.hpp"
#include "codecs/own/dense_lattice.hpp"
#include "codecs/common/nearest_grid.hpp"
#include "kernels/barycentric_encode.hpp"
#include "kernels/block_loops.hpp"
#include "kernels/lattice_decode.hpp"
#include "kernels/lookup_decode.hpp"
#include "util/huge_page_allocator.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "normpack/research/dense.hpp"
#include "normpack/research/polyhedron.hpp"
#include "normpack/research/refine.hpp"
#include "normpack/frontier.hpp"
#include "normpack/research/frontier.hpp"
#include "util/once_isolated.hpp"

namespace normpack {

std::uint64_t dense_code_count(std::uint64_t base_faces, std::uint64_t d) { return base_faces * d * d / 2 + 2; }

std::optional<std::uint32_t> dense_frequency_for_bits(std::uint64_t base_faces, unsigned bits) {
  if (bits < 1 || bits > 32 || base_faces < 4) return std::nullopt;
  const std::uint64_t codes = std::uint64_t{1} << bits;
  if (dense_code_count(base_faces, 1) > codes) return std::nullopt;
  // Largest d with F d^2 <= 2 (codes - 2): a square root, corrected exactly.
  const std::uint64_t limit = 2 * (codes - 2);
  std::uint64_t d = static_cast<std::uint64_t>(std::sqrt(static_cast<double>(limit) / static_cast<double>(base_faces)));
  while (d > 1 && base_faces * d * d > limit) --d;
  while (base_faces * (d + 1) * (d + 1) <= limit) ++d;
  return static_cast<std::uint32_t>(d);
}

InteriorWeights dense_interior_unrank(std::uint64_t rank) {
  // n = floor((sqrt(8 rank + 1) - 1) / 2), then exact corrections.
  std::uint64_t n = static_cast<std::uint64_t>((std::sqrt(8.0 * static_cast<double>(rank) + 1.0) - 1.0) / 2.0);
  while (n > 0 && n * (n + 1) / 2 > rank) --n;
  while ((n + 1) * (n + 2) / 2 <= rank) ++n;
  const std::uint64_t k1 = rank - n * (n + 1) / 2;  // k - 1, at most n
  return {n - k1 + 1, k1 + 1};
}

namespace {

// A frontier row's bound was certified offline, and tests/codecs/test_frontier.cpp
// re-certifies every row (in full to 24 bits, on its worst face and a sample
// above), so a codec of a row takes it rather than visiting F d^2 lattice
// triangles per run (about a minute at 32 bits). Only for the catalogue's own
// base at the row's frequency: a polyhedron that merely shares the name gets
// its own certificate.
std::optional<double> compiled_bound(const Polyhedron& base, unsigned bits, std::uint32_t d) {
  const FrontierEntry* e = find_frontier_row(frontier_table(), {"dense-barycentric", base.name, bits});
  if (!e || dense_frequency_for_bits(base.faces.size(), bits) != d) return std::nullopt;
  const Polyhedron own = make_polyhedron(e->base);
  if (own.vertices != base.vertices || own.faces != base.faces) return std::nullopt;
  return e->error_bound;
}

class DenseBarycentricCodec final : public CodecCore {
 public:
  DenseBarycentricCodec(Polyhedron base, unsigned bits, std::uint32_t d)
      : CodecCore("dense-barycentric", base.name, bits, dense_code_count(base.faces.size(), d)),
        base_(std::move(base)),
        lattice_(base_, d) {
    build_decode_tables();
    if (bits <= 16)
      nearest_.emplace(points_, point_floats_, [this] {
        points_.clear();  // from scratch if a build threw (bad_alloc)
        for (std::uint32_t c = 0; c < unique_normals(); ++c) points_.push_back(direction(c));
        point_floats_ = simd::lookup_table(points_);
        return NearestVertexGrid::Source{error_bound(), bucketed_near_query(points_)};
      });
  }

  double error_bound() const override {
    call_once_isolated(compiled_once_, [&] { compiled_ = compiled_bound(base_, bits(), lattice_.d()); });
    return compiled_ ? *compiled_ : certificate().error_bound;
  }
  double float_allowance() const override { return float_allowance_; }

  // The float decode the SIMD kernel repeats lane by lane (records and
  // weights: kernels/lattice_decode.hpp, DenseTables), in the barycentric codec's float
  // arithmetic, and so within the same allowance of direction(code):
  // kFloatAllowance + 4.001 u / h, h the least distance of a face plane (or,
  // for edge and vertex points, of an edge chord, which is farther) from the
  // origin (docs/bounds.md).
  Float3 decode_valid(std::uint32_t code) const override {
    const DenseLattice::Record r = lattice_.record(code);
    const float w[3] = {static_cast<float>(r.w[0]), static_cast<float>(r.w[1]), static_cast<float>(r.w[2])};
    return simd::float_lattice_point(w, records_.data() + r.index, tables_.record_stride);
  }

  bool encodes_nearest() const override { return certificate().nearest(); }
  bool is_valid(std::uint32_t code) const override { return code < unique_normals(); }
  Vec3 direction(std::uint32_t code) const override { return lattice_.direction(code); }

  // The barycentric codec's decisions (FIND_FACE, floors, the nearest of
  // the lattice triangle's points by squared chord, the first of equals),
  // numbered densely; so the barycentric SIMD kernels, which repeat those
  // decisions, serve this codec's batches too.
  std::uint32_t encode_unit(Vec3 n) const override {
    LatticeWeights cand[3];
    int count = 0;
    const std::uint32_t f = lattice_.cell(n, cand, count);
    int best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (int c = 0; c < count; ++c) {
      const Vec3 p = lattice_.point(f, cand[c]);
      const double dx = n.x - p.x, dy = n.y - p.y, dz = n.z - p.z;
      const double dd = (dx * dx + dy * dy) + dz * dz;
      if (dd < best_d) best_d = dd, best = c;
    }
    return lattice_.code_of(f, cand[best]);
  }

 protected:
  void encode_strided(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                      EncodeReport& report) const override {
    // The nearest grid (as the barycentric codec's, nearest_grid.hpp:
    // kLatticeTieSlack), once the codec has batch-encoded kLabelledGridAfter
    // normals; a code is its point's index, so no labels.
    if (nearest_ && encodes_nearest() && nearest_->worth_building(count)) {
      nearest_->encode_labelled(in, stride, count, out, report, [&](Vec3 u) { return encode_unit(u); },
                                kLatticeTieSlack);
      return;
    }
    if (!kernel_) return CodecCore::encode_strided(in, stride, count, out, report);
    // The kernel's codes are face << 2c | w0 << c | w1 (identity owners);
    // number them densely: every lane as a face's interior point (code_of's
    // last case) in a loop the compiler vectorises, then code_of for the few
    // on an edge or a base vertex (a weight 0). Deferred lanes are numbered
    // as 0 too, and overwritten by the reference. code_of on every lane is
    // scalar, and was a large share of the 24-bit encode.
    const std::uint32_t cb = kernel_->tables().coord_bits;
    const auto code_of_raw = [&](std::uint64_t raw) {  // face << 2c | w0 << c | w1
      const std::uint64_t mask = (std::uint64_t{1} << cb) - 1;
      const auto w0 = static_cast<std::int64_t>((raw >> cb) & mask), w1 = static_cast<std::int64_t>(raw & mask);
      return lattice_.code_of(static_cast<std::uint32_t>(raw >> (2 * cb)), {w0, w1, std::int64_t{lattice_.d()} - w0 - w1});
    };
    const auto number = [&](auto* raw, std::size_t n, std::size_t k, const std::uint32_t* deferred, std::uint32_t* o) {
      using Raw = std::remove_pointer_t<decltype(raw)>;
      const std::uint32_t c = kernel_->tables().coord_bits, d = lattice_.d();
      const Raw mask = (Raw{1} << c) - 1;
      const std::uint64_t interior = lattice_.interior_count(), first = lattice_.first_face_code();
      std::uint8_t boundary[simd::kBlock];
      for (std::size_t s = 0; s < k; ++s) raw[deferred[s]] = 0;  // the tail's lanes are unwritten
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t w0 = static_cast<std::uint32_t>((raw[i] >> c) & mask),
                            w1 = static_cast<std::uint32_t>(raw[i] & mask), w2 = d - w0 - w1;
        const std::uint64_t t = std::uint64_t{w1} + w2 - 2;
        boundary[i] = (w0 == 0) | (w1 == 0) | (w2 == 0);
        o[i] = static_cast<std::uint32_t>(first + std::uint64_t{raw[i] >> (2 * c)} * interior + t * (t + 1) / 2 + w2 - 1);
      }
      for (std::size_t s = 0; s < k; ++s) boundary[deferred[s]] = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (boundary[i]) o[i] = code_of_raw(raw[i]);
    };
    if (wide_raw_) {
      // Faces and weights past 32 bits (covering-130 at 32 bits): the same
      // kernels, their codes in 64 bits.
      simd::encode_blocks(
          in, stride, count, out, report,
          [&](const float* xyz, std::size_t n, std::uint32_t* o, std::uint32_t* deferred) {
            std::uint64_t raw[simd::kBlock];
            const std::size_t k = simd::barycentric_encode64(kernel_->tables(), xyz, n, raw, deferred);
            number(raw, n, k, deferred, o);
            return k;
          },
          [&](Vec3 u) { return encode_unit(u); });
      return;
    }
    if (kernel_->tables().dense_interior != 0) {
      // The kernels' interior points are numbered; the rest (a face's edges
      // and corners, and every lane of the double kernel) come marked with
      // bit 31 as raw codes.
      simd::encode_blocks(
          in, stride, count, out, report,
          [&](const float* xyz, std::size_t n, std::uint32_t* o, std::uint32_t* deferred) {
            const std::size_t k = simd::barycentric_encode(kernel_->tables(), xyz, n, o, deferred);
            for (std::size_t s = 0; s < k; ++s) o[deferred[s]] = 0;  // the tail's lanes are unwritten
            for (std::size_t i = 0; i < n; ++i)
              if (o[i] >> 31 != 0) o[i] = code_of_raw(o[i] & 0x7FFFFFFFu);
            return k;
          },
          [&](Vec3 u) { return encode_unit(u); });
      return;
    }
    simd::encode_blocks(
        in, stride, count, out, report,
        [&](const float* xyz, std::size_t n, std::uint32_t* o, std::uint32_t* deferred) {
          const std::size_t k = simd::barycentric_encode(kernel_->tables(), xyz, n, o, deferred);
          std::uint32_t raw[simd::kBlock];
          std::memcpy(raw, o, n * sizeof *o);
          number(raw, n, k, deferred, o);
          return k;
        },
        [&](Vec3 u) { return encode_unit(u); });
  }

  void decode_strided(const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                      DecodeReport& report, bool streaming) const override {
    // Small code spaces through the cache (decode_cache.hpp), on every
    // target: a code's record takes divisions and a rank before its float
    // arithmetic, which no target's kernel does as fast as one lookup.
    const std::size_t size = unique_normals();
    if (size <= kDecodeCacheMaxCodes && count >= kDecodeCacheMinBatch) {
      const HugePageVector<float>& table = cache_.table(size, [&](const std::uint32_t* codes, std::size_t n, float* xyz) {
        DecodeReport ignored;  // every code below size is valid
        float_decode(codes, n, reinterpret_cast<std::byte*>(xyz), sizeof(Float3), ignored, false);
      });
      simd::lookup_decode_blocks(*this, table, in, count, out, stride, report, streaming);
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
          return simd::dense_decode(tables_, codes, n, xyz, deferred, stream);
        });
  }

  void build_decode_tables() {
    const auto& faces = lattice_.faces();
    const auto& vertices = lattice_.vertices();
    simd::DenseTables& t = tables_;
    t.vertices = static_cast<std::uint32_t>(vertices.size());
    t.edges = static_cast<std::uint32_t>(lattice_.edges().size());
    t.faces = static_cast<std::uint32_t>(faces.size());
    t.d = lattice_.d();
    t.interior = static_cast<std::uint32_t>(lattice_.interior_count());
    t.first_face_code = static_cast<std::uint32_t>(lattice_.first_face_code());
    t.codes = static_cast<std::uint32_t>(std::min<std::uint64_t>(lattice_.codes(), UINT32_MAX));
    const auto records = static_cast<std::uint32_t>(lattice_.records());
    t.record_stride = records;
    records_.assign(9 * std::size_t{records}, 0.0f);
    corners4_.assign(std::size_t{records} << simd::kCornerRowShift, 0.0f);
    for (std::uint32_t r = 0; r < records; ++r) {
      const std::array<std::uint32_t, 3> id = lattice_.record_vertices(r);
      for (int s = 0; s < 3; ++s) {
        const Float3 f = to_float3(vertices[id[s]]);
        const float v[3] = {f.x, f.y, f.z};
        for (int a = 0; a < 3; ++a) {
          records_[(3 * s + a) * std::size_t{records} + r] = v[a];
          corners4_[(std::size_t{r} << simd::kCornerRowShift) + 4 * s + a] = v[a];
        }
      }
    }
    float_allowance_ = simd::float_lattice_allowance(least_plane_distance(faces));
    // The kernel's float divisions need quotients (faces, edges) below 2^21;
    // with codes below 2^24, ranks below 2^21 unrank exactly, else (wide)
    // below 2^29 (kernels/lattice_decode.cpp, DivideSmall and UnrankInterior).
    const bool narrow = lattice_.codes() < (std::uint64_t{1} << 24) && t.interior <= (1u << 21);
    t.wide = !narrow && lattice_.codes() <= UINT32_MAX && t.interior <= (1u << 29);
    t.kernel = (narrow || t.wide) && t.d >= 3 && t.faces < (1u << 21) && t.edges < (1u << 21);
    t.records = records_.data();
    t.corners4 = corners4_.data();
    // The encode kernels' tables: identity owners, c bits a weight.
    std::uint32_t c = 1;
    while ((1u << c) <= t.d) ++c;
    std::uint32_t face_bits = 0;
    while ((std::uint64_t{1} << face_bits) < t.faces) ++face_bits;
    wide_raw_ = face_bits + 2 * c > 32;
    if (face_bits + 2 * c <= 53 && t.faces < (1u << 24)) {
      std::vector<std::uint32_t> owners(7 * std::size_t{t.faces});
      for (std::uint32_t f = 0; f < t.faces; ++f)
        for (int z = 0; z < 7; ++z) owners[7 * f + z] = f | 1u << 26;  // owner f, slots 0 and 1
      kernel_.emplace(lattice_.locator(), faces, lattice_.weights(), std::move(owners), c, t.d);
      // The kernels number interior points themselves where every raw code
      // fits in 31 bits (BarycentricTables::dense_interior); the dense codes,
      // F d^2 / 2 + 2 of them with d < 2^c, then fit too.
      if (face_bits + 2 * c <= 31)
        kernel_->number_densely(static_cast<std::uint32_t>(lattice_.first_face_code()),
                                static_cast<std::uint32_t>(lattice_.interior_count()));
    }
  }

  const Certificate& certificate() const {
    call_once_isolated(certified_, [&] { certificate_ = certify_barycentric(base_, lattice_.d()); });
    return certificate_;
  }

  Polyhedron base_;
  DenseLattice lattice_;
  std::vector<float> records_;  // the float decode's corners by column (DenseTables::records)
  // ... and by record (DenseTables::corners4), 64-byte aligned so that the
  // AVX-512 kernel's one load a record stays in one cache line.
  HugePageVector<float> corners4_;
  simd::DenseTables tables_;
  std::optional<BarycentricKernelData> kernel_;  // the encode kernels' tables
  bool wide_raw_ = false;  // the kernels' codes need more than 32 bits: their 64-bit forms
  double float_allowance_ = 0;
  mutable std::once_flag certified_;
  mutable Certificate certificate_;
  mutable std::once_flag compiled_once_;
  mutable std::optional<double> compiled_;
  DecodeCache cache_;  // every code's float decode, for 2^16 codes or fewer (decode_cache.hpp)
  // At 16 bits and below: every code's direction, as floats, and the
  // nearest grid over them (filled on its first use).
  mutable std::vector<Vec3> points_;
  mutable HugePageVector<float> point_floats_;
  std::optional<NearestVertexGrid> nearest_;
};

}  // namespace

std::unique_ptr<Codec> make_dense_barycentric_codec(Polyhedron base, unsigned bits, std::optional<std::uint32_t> d) {
  // A base that does not surround the origin (every face's plane on the far
  // side of it), or is not closed, has no radial tiling: FIND_FACE, the
  // lattice and the bound would all be meaningless.
  if (const std::optional<std::string> problem = validate(base))
    throw std::invalid_argument("dense-barycentric on " + base.name + ": not a sound base polyhedron: " + *problem);
  const std::uint64_t F = base.faces.size();
  const auto largest = dense_frequency_for_bits(F, bits);
  if (!largest) {
    unsigned least = 1;
    while (least <= 32 && !dense_frequency_for_bits(F, least)) ++least;
    throw std::invalid_argument("dense-barycentric on " + base.name + " (" + std::to_string(F) + " faces) takes " +
                                std::to_string(least) + " to 32 bits, not " + std::to_string(bits));
  }
  if (d && (*d < 1 || *d > *largest))
    throw std::invalid_argument("dense-barycentric on " + base.name + " at " + std::to_string(bits) +
                                " bits takes d from 1 to " + std::to_string(*largest) + ", not " + std::to_string(*d));
  return std::make_unique<DenseBarycentricCodec>(std::move(base), bits, d.value_or(*largest));
}

std::unique_ptr<Codec> make_dense_barycentric_codec(const CodecSpec& spec) {
  if (spec.base.empty()) throw std::invalid_argument("the dense-barycentric method needs a base polyhedron (--base)");
  return make_dense_barycentric_codec(make_polyhedron(spec.base), spec.bits);
}

}  // namespace normpack
