// The geodesic method: normpack's table twin of dense-barycentric. The
// directions are the frequency-d lattice of a base polyhedron in the dense
// numbering (dense_lattice.hpp) -- any d with F d^2 / 2 + 2 <= 2^b, so the
// table fills the budget -- and then, up to kRelaxBits bits, relaxed: each
// point moves toward the centre of the smallest cap holding the circumcentres
// of its lattice triangles (its Voronoi vertices), which lowers the largest
// empty cap around it. The code is the table index; decoding is a lookup.
//
// Encoding is exactly nearest, by the grid search of nearest_grid.hpp (the
// subdivision and table codecs', with their SIMD kernel), over lists from a
// coarse bucketing of the table. The bound is certify_lattice over the table
// itself: what a greedy walk over lattice neighbours from the dense lattice
// cell can err by, so at least the table's covering radius, which the grid
// takes; the nearest code is never farther than the walk's.
#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include "codecs/factories.hpp"
#include "bounds/lattice_certificate.hpp"
#include "codecs/common/nearest_grid.hpp"
#include "codecs/own/dense_lattice.hpp"
#include "kernels/lookup_decode.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/dense.hpp"
#include "util/once_isolated.hpp"

namespace normpack {
namespace {

// Tables above this budget stay the plain lattice (relaxing 2^22 points is
// a few seconds; beyond that construction time dominates).
constexpr unsigned kRelaxBits = 20;
constexpr int kRelaxRounds = 40;
constexpr unsigned kMaxGeodesicBits = 24;  // a table of 2^24 directions is 400 MB

// The six lattice steps around a point, in cyclic order: consecutive steps
// span the point's lattice triangles.
constexpr std::int64_t kSteps[6][3] = {{1, -1, 0}, {1, 0, -1}, {0, 1, -1}, {-1, 1, 0}, {-1, 0, 1}, {0, -1, 1}};

class GeodesicCodec final : public CodecCore {
 public:
  GeodesicCodec(Polyhedron base, unsigned bits, std::uint32_t d)
      : CodecCore("geodesic", base.name, bits, dense_code_count(base.faces.size(), d)),
        lattice_(base, d),
        nearest_(table_, floats_,
                 [this] { return NearestVertexGrid::Source{certificate().error_bound, bucketed_near_query(table_)}; }) {
    table_.resize(unique_normals());
    tbb::parallel_for(std::uint64_t{0}, unique_normals(),
                      [&](std::uint64_t c) { table_[c] = lattice_.direction(static_cast<std::uint32_t>(c)); });
    if (bits <= kRelaxBits && d >= 2) relax();
    floats_ = simd::lookup_table(table_);
  }

  double error_bound() const override { return certificate().error_bound; }
  bool encodes_nearest() const override { return true; }
  bool is_valid(std::uint32_t code) const override { return code < unique_normals(); }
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
  // Circumcentres of the lattice triangles around `code`.
  void voronoi_vertices(std::uint32_t code, std::vector<Vec3>& out,
                        std::vector<std::pair<std::uint32_t, LatticeWeights>>& reps) const {
    out.clear();
    reps.clear();
    lattice_.representations(code, reps);
    for (const auto& [g, w] : reps)
      for (int t = 0; t < 6; ++t) {
        const auto& s = kSteps[t];
        const auto& u = kSteps[(t + 1) % 6];
        const LatticeWeights a{w[0] + s[0], w[1] + s[1], w[2] + s[2]};
        const LatticeWeights b{w[0] + u[0], w[1] + u[1], w[2] + u[2]};
        if (a[0] < 0 || a[1] < 0 || a[2] < 0 || b[0] < 0 || b[1] < 0 || b[2] < 0) continue;
        const Vec3 p = table_[code], q = table_[lattice_.code_of(g, a)], r = table_[lattice_.code_of(g, b)];
        Vec3 c = cross(q - p, r - p);
        if (dot(c, p) < 0) c = -c;
        out.push_back(normalized(c));
      }
  }

  // Jacobi rounds: every point moves half way toward the (approximate)
  // centre of the smallest cap holding its Voronoi vertices. Then the table
  // is certified as it is; relaxation only decides where the points are.
  void relax() {
    std::vector<Vec3> next(table_.size());
    for (int round = 0; round < kRelaxRounds; ++round) {
      tbb::parallel_for(std::uint64_t{0}, std::uint64_t{table_.size()}, [&](std::uint64_t ci) {
        thread_local std::vector<Vec3> vv;
        thread_local std::vector<std::pair<std::uint32_t, LatticeWeights>> reps;
        const std::uint32_t code = static_cast<std::uint32_t>(ci);
        voronoi_vertices(code, vv, reps);
        // Badoiu-Clarkson: step toward the farthest vertex by 1/(t+1).
        Vec3 c = table_[code];
        for (int t = 1; t <= 24; ++t) {
          std::size_t far = 0;
          double worst = 2;
          for (std::size_t k = 0; k < vv.size(); ++k) {
            const double dd = dot(c, vv[k]);
            if (dd < worst) worst = dd, far = k;
          }
          c = normalized(c + (1.0 / (t + 1)) * (vv[far] - c));
        }
        next[code] = normalized(table_[code] + 0.5 * (c - table_[code]));
      });
      table_.swap(next);
    }
  }

  const Certificate& certificate() const {
    call_once_isolated(certified_, [&] { certificate_ = certify_lattice(lattice_, [&](std::uint32_t c) { return table_[c]; }); });
    return certificate_;
  }

  DenseLattice lattice_;
  std::vector<Vec3> table_;
  HugePageVector<float> floats_;  // the directions as floats (simd::lookup_table)
  mutable std::once_flag certified_;
  mutable Certificate certificate_;
  NearestVertexGrid nearest_;  // over table_ and floats_, the certified bound its covering radius
};

}  // namespace

std::unique_ptr<Codec> make_geodesic_codec(const CodecSpec& spec) {
  if (spec.base.empty()) throw std::invalid_argument("the geodesic method needs a base polyhedron (--base)");
  Polyhedron base = make_polyhedron(spec.base);
  const auto d = dense_frequency_for_bits(base.faces.size(), spec.bits);
  if (!d || spec.bits > kMaxGeodesicBits) {
    unsigned least = 1;
    while (least <= 32 && !dense_frequency_for_bits(base.faces.size(), least)) ++least;
    throw std::invalid_argument("geodesic on " + spec.base + " (" + std::to_string(base.faces.size()) + " faces) takes " +
                                std::to_string(least) + " to " + std::to_string(kMaxGeodesicBits) + " bits, not " +
                                std::to_string(spec.bits));
  }
  return std::make_unique<GeodesicCodec>(std::move(base), spec.bits, *d);
}

}  // namespace normpack
