// The subdivision method: Griffith, Koutek and Post 2007, section 4.2,
// Algorithm 3 (COMPRESS_SUBDIVISION).
//
// The code is the index of a vertex of the level-l refinement in the normal
// table (numbering: refine.hpp, SubdivisionMesh). Decoding is one table
// lookup.
//
// Encoding returns the nearest vertex, always: what Algorithm 3 returns when
// every refined face is acute (Theorem 3), and nearer than it otherwise. A
// cube-map grid (find_face.hpp) lists, for each cell, every vertex that can
// be nearest to some point of the cell; encoding is the cell lookup and the
// comparison of squared chords |n - v|^2 (in double) among its 1 to 4
// candidates. The lists are complete: for x in a cell with centre c and cap
// radius r, and w0 the vertex nearest c, x's nearest vertex w has
// angle(c, w) <= angle(c, w0) + 2r (triangle inequality), and every vertex
// within that is listed except those a listed vertex w beats at all four
// corners of the cell by a margin (x . (w - v) > 1e-12 there, hence in the
// whole cell, which is their convex hull): v is then farther than w from
// every point of the cell, by more than the double rounding of the
// comparison. So the encoder's choice is the argmin of the computed squared
// chord over all vertices, and its error is at most eps_max (the nearest
// vertex is at least as near as the nearest vertex of the face holding the
// input). The grid is built on the first encode (O(cells x candidates),
// about 0.1 s at 16 bits; a few seconds at 24).
//
// The batch kernel (paper_simd.cpp) decides in float and hands every lane
// whose decision its rounding could have changed to encode_unit, so it
// returns encode_unit's codes. Where every list has at most 4 candidates
// (16 bits and below, about), the lists are also laid out as one 64-byte
// line per cell, fetched ahead of use.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "codecs/factories.hpp"
#include "codecs/find_face.hpp"
#include "codecs/paper_simd.hpp"
#include "normpack/catalogue.hpp"
#include "normpack/certificate.hpp"
#include "normpack/refine.hpp"

namespace normpack {
namespace {

inline double chord2(Vec3 n, Vec3 v) {
  const double dx = n.x - v.x, dy = n.y - v.y, dz = n.z - v.z;
  return (dx * dx + dy * dy) + dz * dz;
}

inline double chord_angle(Vec3 a, Vec3 b) { return 2 * std::asin(std::min(1.0, 0.5 * std::sqrt(chord2(a, b)))); }

// Grid resolution: about four cells per vertex, at most 1024 x 1024 per cube
// face (25 MB of offsets).
int nearest_grid_resolution(std::size_t vertices) {
  const double r = std::ceil(2 * std::sqrt(static_cast<double>(vertices) / 6));
  return static_cast<int>(std::clamp(r, 4.0, 1024.0));
}

CellLists build_nearest_lists(const CubeGrid& grid, const SubdivisionMesh& mesh) {
  const int levels = mesh.level();
  // Per level: a radius about each face's first vertex holding the face.
  std::vector<double> level_radius(levels + 1);
  for (int l = 0; l <= levels; ++l) {
    const auto& faces = mesh.faces[l];
    level_radius[l] = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, faces.size(), 4096), 0.0,
        [&](const tbb::blocked_range<std::size_t>& r, double m) {
          for (std::size_t f = r.begin(); f != r.end(); ++f) {
            const Vec3 a = mesh.vertices[faces[f][0]];
            m = std::max({m, chord2(a, mesh.vertices[faces[f][1]]), chord2(a, mesh.vertices[faces[f][2]])});
          }
          return m;
        },
        [](double a, double b) { return std::max(a, b); });
    level_radius[l] = 2 * std::asin(std::min(1.0, 0.5 * std::sqrt(level_radius[l]))) + CubeGrid::kAngleMargin;
  }
  // Every direction is within leaf_radius of a vertex (of its leaf face).
  const double leaf_radius = level_radius[levels];

  constexpr int kB = 8;  // cells per block side
  const int res = grid.resolution();
  const int per_side = (res + kB - 1) / kB;
  const std::size_t blocks = 6u * per_side * per_side;
  struct BlockOut {
    std::vector<std::uint32_t> cells, counts, items;
  };
  std::vector<BlockOut> outs(blocks);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t blk) {
    const int face = static_cast<int>(blk / (per_side * per_side));
    const int bi = static_cast<int>(blk / per_side % per_side) * kB, bj = static_cast<int>(blk % per_side) * kB;
    const auto first = static_cast<std::uint32_t>((face * res + bi) * res + bj);
    const CubeGrid::Shape block = grid.rect(first, kB);
    std::vector<std::uint32_t> cells;
    std::vector<CubeGrid::Shape> shapes;
    double r_max = 0;
    for (int i = bi; i < std::min(bi + kB, res); ++i)
      for (int j = bj; j < std::min(bj + kB, res); ++j) {
        cells.push_back(static_cast<std::uint32_t>((face * res + i) * res + j));
        shapes.push_back(grid.shape(cells.back()));
        r_max = std::max(r_max, shapes.back().radius);
      }
    // Every vertex within query of the block's centre, through the hierarchy.
    const double query = block.radius + leaf_radius + 2 * r_max + 2 * CubeGrid::kAngleMargin;
    std::vector<std::uint32_t> near;
    std::vector<std::pair<int, std::uint32_t>> stack;
    for (std::uint32_t f = 0; f < mesh.faces[0].size(); ++f) stack.push_back({0, f});
    while (!stack.empty()) {
      const auto [l, f] = stack.back();
      stack.pop_back();
      const Triangle& t = mesh.faces[l][f];
      if (chord_angle(block.center, mesh.vertices[t[0]]) > query + level_radius[l]) continue;
      if (l == levels) near.insert(near.end(), t.begin(), t.end());
      else
        for (std::uint32_t k = 0; k < 4; ++k) stack.push_back({l + 1, 4 * f + k});
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());

    BlockOut& out = outs[blk];
    out.cells = cells;
    std::vector<double> dist(near.size());
    std::vector<std::uint32_t> cand, prune;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const CubeGrid::Shape& s = shapes[c];
      // Squared chords order the vertices as their angles do; one angle
      // per cell (the nearest) and one chord threshold replace an asin per
      // vertex. The threshold is rounded up by far more than its rounding.
      double c0 = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < near.size(); ++k) {
        dist[k] = chord2(s.center, mesh.vertices[near[k]]);
        c0 = std::min(c0, dist[k]);
      }
      const double d0 = 2 * std::asin(std::min(1.0, 0.5 * std::sqrt(c0)));
      const double reach = d0 + 2 * s.radius + CubeGrid::kAngleMargin;
      const double chord = 2 * std::sin(0.5 * std::min(reach, std::numbers::pi));
      const double threshold = reach >= std::numbers::pi ? HUGE_VAL : chord * chord * (1 + 1e-12);
      cand.clear();
      for (std::size_t k = 0; k < near.size(); ++k)
        if (dist[k] <= threshold) cand.push_back(static_cast<std::uint32_t>(k));
      // The four candidates nearest the centre prune the others.
      prune = cand;
      const std::size_t np = std::min<std::size_t>(4, prune.size());
      std::partial_sort(prune.begin(), prune.begin() + np, prune.end(),
                        [&](std::uint32_t a, std::uint32_t b) { return dist[a] < dist[b]; });
      prune.resize(np);
      std::uint32_t kept = 0;
      for (const std::uint32_t k : cand) {
        const Vec3 v = mesh.vertices[near[k]];
        bool beaten = false;
        for (const std::uint32_t p : prune) {
          if (p == k) continue;
          const Vec3 w = mesh.vertices[near[p]];
          bool all = true;
          for (const Vec3& q : s.corner) all = all && dot(q, w) - dot(q, v) > 1e-12;
          if (all) { beaten = true; break; }
        }
        if (!beaten) out.items.push_back(near[k]), ++kept;
      }
      out.counts.push_back(kept);
    }
  });

  CellLists lists;
  lists.offsets.assign(grid.cells() + 1, 0);
  std::vector<const std::uint32_t*> where(grid.cells());
  for (const BlockOut& b : outs) {
    const std::uint32_t* p = b.items.data();
    for (std::size_t c = 0; c < b.cells.size(); ++c) {
      lists.offsets[b.cells[c] + 1] = b.counts[c];
      where[b.cells[c]] = p;
      p += b.counts[c];
    }
  }
  for (std::uint32_t c = 0; c < grid.cells(); ++c) lists.offsets[c + 1] += lists.offsets[c];
  lists.items.resize(lists.offsets.back());
  for (std::uint32_t c = 0; c < grid.cells(); ++c)
    std::copy(where[c], where[c] + (lists.offsets[c + 1] - lists.offsets[c]), lists.items.begin() + lists.offsets[c]);
  return lists;
}

class SubdivisionCodec final : public Codec {
 public:
  SubdivisionCodec(Polyhedron base, unsigned bits, int level)
      : Codec("subdivision", base.name, bits, subdivision_vertex_count(base.faces.size(), level)),
        mesh_(subdivide(base, level)),
        grid_(nearest_grid_resolution(mesh_.vertices.size())) {
    table_ = simd::lookup_table(mesh_.vertices);
  }

  int level() const { return mesh_.level(); }

  double error_bound() const override { return certificate().eps_max; }
  // The grid search returns the nearest vertex whatever the faces' shapes.
  bool encodes_nearest() const override { return true; }
  bool is_valid(std::uint32_t code) const override { return code < mesh_.vertices.size(); }
  Vec3 direction(std::uint32_t code) const override { return mesh_.vertices[code]; }

  // The scalar reference of the SIMD kernel (paper_simd.cpp).
  std::uint32_t encode_unit(Vec3 n) const override {
    const CellLists& lists = nearest_lists();
    const std::uint32_t c = grid_.cell(n);
    const std::uint32_t b = lists.offsets[c], e = lists.offsets[c + 1];
    std::uint32_t best = lists.items[b];
    double best_d = chord2(n, mesh_.vertices[best]);
    for (std::uint32_t k = b + 1; k < e; ++k) {
      const double d = chord2(n, mesh_.vertices[lists.items[k]]);
      if (d < best_d) best_d = d, best = lists.items[k];
    }
    return best;
  }

 protected:
  void encode_strided(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                      EncodeReport& report) const override {
    const simd::SubdivisionTables t = tables();
    simd::encode_blocks(
        in, stride, count, out, report,
        [&](const float* xyz, std::size_t n, std::uint32_t* o, std::uint32_t* deferred) {
          return simd::subdivision_encode(t, xyz, n, o, deferred);
        },
        [&](Vec3 u) { return encode_unit(u); });
  }

  void decode_strided(const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                      DecodeReport& report, bool streaming) const override {
    simd::lookup_decode_blocks(*this, table_, in, count, out, stride, report, streaming);
  }

 private:
  const CellLists& nearest_lists() const {
    std::call_once(built_, [&] {
      lists_ = build_nearest_lists(grid_, mesh_);
      build_slots();
    });
    return lists_;
  }

  // The slot layout when it pays: at most 64 MB, and lists longer than the
  // slots in under 1% of the cells (they defer to the reference).
  void build_slots() const {
    const std::size_t cells = grid_.cells();
    std::size_t over = 0;
    for (std::size_t c = 0; c < cells; ++c) over += lists_.offsets[c + 1] - lists_.offsets[c] > simd::kSlots;
    if (cells * 64 > (std::size_t{64} << 20) || over * 100 > cells) return;
    // One cache line per cell: 15 floats of room to align the first.
    slots_.assign(cells * 4 * simd::kSlots + 15, 4.0f);
    const std::size_t skip = (64 - reinterpret_cast<std::uintptr_t>(slots_.data()) % 64) % 64 / sizeof(float);
    slot_lines_ = slots_.data() + skip;
    for (std::size_t c = 0; c < cells; ++c) {
      float* line = slot_lines_ + c * 4 * simd::kSlots;
      const std::uint32_t b = lists_.offsets[c], e = lists_.offsets[c + 1];
      if (e - b > simd::kSlots) {
        line[0] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      for (std::uint32_t s = 0; s < e - b; ++s) {
        const std::uint32_t v = lists_.items[b + s];
        std::memcpy(line + 4 * s, &table_[3 * std::size_t{v}], 3 * sizeof(float));
        std::memcpy(line + 4 * s + 3, &v, sizeof v);
      }
    }
  }

  simd::SubdivisionTables tables() const {
    const CellLists& lists = nearest_lists();
    simd::SubdivisionTables t;
    t.vertices = &mesh_.vertices[0].x;
    t.floats = table_.data();
    t.vertex_count = static_cast<std::uint32_t>(mesh_.vertices.size());
    t.resolution = grid_.resolution();
    t.offsets = lists.offsets.data();
    t.items = lists.items.data();
    t.slots = slot_lines_;
    return t;
  }

  const Certificate& certificate() const {
    std::call_once(certified_, [&] { certificate_ = certify_mesh(mesh_.vertices, mesh_.faces.back()); });
    return certificate_;
  }

  SubdivisionMesh mesh_;
  HugePageVector<float> table_;  // the vertices as floats (simd::lookup_table)
  CubeGrid grid_;
  mutable std::once_flag built_;
  mutable CellLists lists_;
  mutable std::vector<float> slots_;       // or as fixed slots (paper_simd.hpp),
  mutable float* slot_lines_ = nullptr;    // from the first 64-byte boundary in slots_
  mutable std::once_flag certified_;
  mutable Certificate certificate_;
};

}  // namespace

std::unique_ptr<Codec> make_subdivision_codec(const CodecSpec& spec) {
  if (spec.base.empty()) throw std::invalid_argument("the subdivision method needs a base polyhedron (--base)");
  Polyhedron base = make_polyhedron(spec.base);
  const auto level = subdivision_level_for_bits(base.faces.size(), spec.bits);
  constexpr unsigned kMaxBits = 24;
  if (!level || spec.bits > kMaxBits) {
    unsigned lo = 1;
    while (!subdivision_level_for_bits(base.faces.size(), lo)) ++lo;
    throw std::invalid_argument("subdivision on " + spec.base + " takes " + std::to_string(lo) + " to " +
                                std::to_string(kMaxBits) + " bits, not " + std::to_string(spec.bits));
  }
  return std::make_unique<SubdivisionCodec>(std::move(base), spec.bits, *level);
}

}  // namespace normpack
