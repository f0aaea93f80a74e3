// NearestVertexGrid (nearest_grid.hpp): building the candidate lists.
#include "codecs/common/nearest_grid.hpp"
#include "util/once_isolated.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numbers>
#include <utility>
#include <vector>

#include <tbb/parallel_for.h>

namespace normpack {
namespace {

inline double chord2(Vec3 n, Vec3 v) {
  const double dx = n.x - v.x, dy = n.y - v.y, dz = n.z - v.z;
  return (dx * dx + dy * dy) + dz * dz;
}

// The chord of angle a, rounded up by far more than its rounding: a bound
// on the chord between directions at most a apart.
inline double chord_limit(double a) { return 2 * std::sin(0.5 * std::min(a, std::numbers::pi)) * (1 + 1e-9) + 1e-12; }

// A set of vertices bucketed by their projections on the plane through the
// origin normal to `center`, for queries by chord: within(p, t) appends
// (in no order) every vertex, by its index into `ids`, whose chord to unit
// p can be at most t, and others.
class NearBuckets {
 public:
  NearBuckets(Vec3 center, const std::vector<Vec3>& vertices, const std::vector<std::uint32_t>& ids) {
    // An orthonormal frame of the plane.
    const Vec3 helper = std::abs(center.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    u_ = normalized(cross(center, helper));
    v_ = cross(center, u_);
    std::vector<double> pu(ids.size()), pv(ids.size());
    double extent = 0;
    for (std::size_t k = 0; k < ids.size(); ++k) {
      pu[k] = dot(vertices[ids[k]], u_), pv[k] = dot(vertices[ids[k]], v_);
      extent = std::max({extent, std::abs(pu[k]), std::abs(pv[k])});
    }
    // About one vertex in two buckets.
    side_ = static_cast<int>(std::clamp(std::sqrt(2.0 * static_cast<double>(ids.size())), 1.0, 128.0));
    lo_ = -extent;
    scale_ = extent > 0 ? side_ / (2 * extent) : 0;
    offsets_.assign(static_cast<std::size_t>(side_) * side_ + 1, 0);
    std::vector<std::uint32_t> bucket(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) ++offsets_[(bucket[k] = index(pu[k], pv[k])) + 1];
    for (std::size_t b = 1; b < offsets_.size(); ++b) offsets_[b] += offsets_[b - 1];
    items_.resize(ids.size());
    std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
    for (std::size_t k = 0; k < ids.size(); ++k) items_[fill[bucket[k]]++] = static_cast<std::uint32_t>(k);
  }

  void within(Vec3 p, double t, std::vector<std::uint32_t>& out) const {
    const double cu = dot(p, u_), cv = dot(p, v_);
    const auto [i0, i1] = span(cu, t);
    const auto [j0, j1] = span(cv, t);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        const std::size_t b = static_cast<std::size_t>(i) * side_ + j;
        out.insert(out.end(), items_.begin() + offsets_[b], items_.begin() + offsets_[b + 1]);
      }
  }

 private:
  int coordinate(double x) const {
    return static_cast<int>(std::clamp(std::floor((x - lo_) * scale_), 0.0, static_cast<double>(side_ - 1)));
  }
  std::uint32_t index(double a, double b) const { return static_cast<std::uint32_t>(coordinate(a) * side_ + coordinate(b)); }
  // The buckets a coordinate range [x - t, x + t] meets: rounding is
  // monotone, so a coordinate within the range gets a bucket within these
  // (t carries the margin for the rounding of the projections).
  std::pair<int, int> span(double x, double t) const {
    if (!(t < 4)) return {0, side_ - 1};
    return {coordinate(x - t), coordinate(x + t)};
  }

  Vec3 u_, v_;
  int side_;
  double lo_, scale_;
  std::vector<std::uint32_t> offsets_, items_;
};

// Leaves the distinct values of v, ascending. A near query repeats each
// vertex once per face around it; dropping the repeats by a hash set first
// leaves a sort of a sixth as many.
void distinct_ascending(std::vector<std::uint32_t>& v) {
  std::size_t cap = 16;
  while (cap < 2 * v.size()) cap *= 2;
  std::vector<std::uint32_t> set(cap, UINT32_MAX);
  std::size_t n = 0;
  for (const std::uint32_t x : v) {
    std::size_t h = (x * std::uint64_t{0x9E3779B97F4A7C15}) >> 40 & (cap - 1);
    while (set[h] != UINT32_MAX && set[h] != x) h = (h + 1) & (cap - 1);
    if (set[h] == UINT32_MAX) set[h] = x, v[n++] = x;
  }
  v.resize(n);
  std::sort(v.begin(), v.end());
}

// Grid resolution: about four cells per vertex, at most 1024 x 1024 per cube
// face (25 MB of offsets).
int nearest_grid_resolution(std::size_t vertices) {
  const double r = std::ceil(2 * std::sqrt(static_cast<double>(vertices) / 6));
  return static_cast<int>(std::clamp(r, 4.0, 1024.0));
}

CellLists build_nearest_lists(const CubeGrid& grid, const std::vector<Vec3>& vertices, double covering_radius,
                              const NearestVertexGrid::NearQuery& near_query) {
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
    // Every vertex that can be a candidate of a cell of the block: within
    // d0 + 2r of the cell's centre, d0 <= covering_radius, and the centre
    // within the block's radius of the block's.
    std::vector<std::uint32_t> near;
    near_query(block.center, block.radius + covering_radius + 2 * r_max + 2 * CubeGrid::kAngleMargin, near);
    distinct_ascending(near);

    BlockOut& out = outs[blk];
    out.cells = cells;
    // The near vertices bucketed by their projection on the block's tangent
    // plane. Projection shortens every chord, so the vertices within chord t
    // of a cell's centre are among those whose projections lie within t of
    // the centre's: each cell measures only the buckets its chords reach,
    // instead of every near vertex, and gets the same minimum and the same
    // candidates (each measured as before; kept in ascending order).
    const NearBuckets buckets(block.center, vertices, near);
    std::vector<double> dist(near.size());
    std::vector<std::uint32_t> cand, prune, visit;
    std::vector<double> corner_dots;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const CubeGrid::Shape& s = shapes[c];
      // Squared chords order the vertices as their angles do; one angle
      // per cell (the nearest) and one chord threshold replace an asin per
      // vertex. The thresholds are rounded up by far more than their
      // rounding. The nearest vertex lies within the covering radius.
      visit.clear();
      buckets.within(s.center, chord_limit(covering_radius), visit);
      double c0 = std::numeric_limits<double>::infinity();
      for (const std::uint32_t k : visit) c0 = std::min(c0, chord2(s.center, vertices[near[k]]));
      const double d0 = 2 * std::asin(std::min(1.0, 0.5 * std::sqrt(c0)));
      const double reach = d0 + 2 * s.radius + CubeGrid::kAngleMargin;
      const double threshold = chord2_bound(reach);
      visit.clear();
      buckets.within(s.center, reach >= std::numbers::pi ? HUGE_VAL : chord_limit(reach), visit);
      cand.clear();
      for (const std::uint32_t k : visit) {
        dist[k] = chord2(s.center, vertices[near[k]]);
        if (dist[k] <= threshold) cand.push_back(k);
      }
      std::sort(cand.begin(), cand.end());
      // The four candidates nearest the centre prune the others.
      // (Positions in cand: it is ascending, so they sort as the vertices did.)
      prune.resize(cand.size());
      for (std::size_t a = 0; a < cand.size(); ++a) prune[a] = static_cast<std::uint32_t>(a);
      const std::size_t np = std::min<std::size_t>(4, prune.size());
      std::partial_sort(prune.begin(), prune.begin() + np, prune.end(),
                        [&](std::uint32_t a, std::uint32_t b) { return dist[cand[a]] < dist[cand[b]]; });
      prune.resize(np);
      // Each candidate's dot products with the cell's corners, once.
      corner_dots.resize(4 * cand.size());
      for (std::size_t a = 0; a < cand.size(); ++a)
        for (int q = 0; q < 4; ++q) corner_dots[4 * a + q] = dot(s.corner[q], vertices[near[cand[a]]]);
      std::uint32_t kept = 0;
      for (std::size_t a = 0; a < cand.size(); ++a) {
        const double* v = &corner_dots[4 * a];
        bool beaten = false;
        for (const std::uint32_t p : prune) {
          if (p == a) continue;
          const double* w = &corner_dots[4 * p];
          bool all = true;
          for (int q = 0; q < 4; ++q) all = all && w[q] - v[q] > 1e-12;
          if (all) {
            beaten = true;
            break;
          }
        }
        if (!beaten) out.items.push_back(near[cand[a]]), ++kept;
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

}  // namespace

NearestVertexGrid::NearestVertexGrid(const std::vector<Vec3>& vertices, const HugePageVector<float>& floats,
                                     std::function<Source()> source, const std::vector<std::uint32_t>* labels)
    : vertices_(vertices), floats_(floats), source_(std::move(source)), labels_(labels) {}

const CellLists& NearestVertexGrid::lists() const {
  call_once_isolated(built_, [&] { build(); });
  return lists_;
}

std::uint32_t NearestVertexGrid::nearest(Vec3 n) const {
  const CellLists& lists = this->lists();
  const std::uint32_t c = grid_.cell(n);
  const std::uint32_t b = lists.offsets[c], e = lists.offsets[c + 1];
  std::uint32_t best = lists.items[b];
  double best_d = chord2(n, vertices_[best]);
  for (std::uint32_t k = b + 1; k < e; ++k) {
    const double d = chord2(n, vertices_[lists.items[k]]);
    if (d < best_d) best_d = d, best = lists.items[k];
  }
  return best;
}

void NearestVertexGrid::build() const {
  // Sized here, not at construction: the codec fills `vertices` after it
  // constructs the grid, or in `source`.
  const Source source = source_();
  grid_ = CubeGrid(nearest_grid_resolution(vertices_.size()));
  lists_ = build_nearest_lists(grid_, vertices_, source.covering_radius + CubeGrid::kAngleMargin, source.near);
  // The slot layout when it pays: at most 64 MB, and lists longer than the
  // slots in under 1% of the cells (they defer to the reference).
  const std::size_t cells = grid_.cells();
  std::size_t over = 0;
  for (std::size_t c = 0; c < cells; ++c) over += lists_.offsets[c + 1] - lists_.offsets[c] > simd::kSlots;
  if (cells * 64 > (std::size_t{64} << 20) || over * 100 > cells) return;
  slots_.assign(cells * 4 * simd::kSlots, 4.0f);  // 64-byte aligned (HugePageAllocator)
  for (std::size_t c = 0; c < cells; ++c) {
    float* line = slots_.data() + c * 4 * simd::kSlots;
    const std::uint32_t b = lists_.offsets[c], e = lists_.offsets[c + 1];
    if (e - b > simd::kSlots) {
      line[0] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    // Labelled grids keep the labels in the slots, so that their kernel
    // writes them directly (and encode_batch is not offered: see there).
    for (std::uint32_t s = 0; s < e - b; ++s) {
      const std::uint32_t v = lists_.items[b + s], label = labels_ ? (*labels_)[v] : v;
      std::memcpy(line + 4 * s, &floats_[3 * std::size_t{v}], 3 * sizeof(float));
      std::memcpy(line + 4 * s + 3, &label, sizeof label);
    }
  }
}

void NearestVertexGrid::encode_batch(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                                     EncodeReport& report) const {
  const simd::SubdivisionTables t = tables();
  simd::encode_blocks(
      in, stride, count, out, report,
      [&](const float* xyz, std::size_t n, std::uint32_t* o, std::uint32_t* deferred) {
        return simd::subdivision_encode(t, xyz, n, o, deferred);
      },
      [&](Vec3 u) { return nearest(u); });
}

void NearestVertexGrid::encode_labelled(const std::byte* in, std::size_t stride, std::size_t count,
                                        std::uint32_t* out, EncodeReport& report,
                                        const std::function<std::uint32_t(Vec3)>& exact, float slack) const {
  simd::SubdivisionTables t = tables();
  t.tie_slack = slack;
  simd::encode_blocks(
      in, stride, count, out, report,
      [&](const float* xyz, std::size_t n, std::uint32_t* o, std::uint32_t* deferred) {
        const std::size_t k = simd::subdivision_encode(t, xyz, n, o, deferred);
        if (!t.slots && labels_)  // the list kernel gives vertex indices
          for (std::size_t i = 0, s = 0; i < n; ++i) {
            if (s < k && deferred[s] == i) ++s;
            else o[i] = (*labels_)[o[i]];
          }
        return k;
      },
      exact);
}

simd::SubdivisionTables NearestVertexGrid::tables() const {
  const CellLists& lists = this->lists();
  simd::SubdivisionTables t;
  t.floats = floats_.data();
  t.resolution = grid_.resolution();
  t.offsets = lists.offsets.data();
  t.items = lists.items.data();
  t.slots = slots_.empty() ? nullptr : slots_.data();
  return t;
}

NearestVertexGrid::NearQuery bucketed_near_query(const std::vector<Vec3>& vertices) {
  // About 32 vertices a bucket.
  const auto coarse = std::make_shared<CubeGrid>(
      static_cast<int>(std::clamp(std::ceil(std::sqrt(static_cast<double>(vertices.size()) / 6 / 32)), 1.0, 256.0)));
  const auto buckets = std::make_shared<CellLists>();
  std::vector<std::uint32_t> cell(vertices.size());
  buckets->offsets.assign(coarse->cells() + 1, 0);
  for (std::size_t i = 0; i < vertices.size(); ++i) ++buckets->offsets[(cell[i] = coarse->cell(vertices[i])) + 1];
  for (std::uint32_t c = 0; c < coarse->cells(); ++c) buckets->offsets[c + 1] += buckets->offsets[c];
  buckets->items.resize(vertices.size());
  std::vector<std::uint32_t> fill(buckets->offsets.begin(), buckets->offsets.end() - 1);
  for (std::size_t i = 0; i < vertices.size(); ++i) buckets->items[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
  auto centers = std::make_shared<std::vector<Vec3>>();
  double reach = 0;  // the largest bucket cap
  for (std::uint32_t c = 0; c < coarse->cells(); ++c) {
    const CubeGrid::Shape s = coarse->shape(c);
    centers->push_back(s.center);
    reach = std::max(reach, s.radius);
  }
  // A vertex lies in its (widened) bucket cell, so within the cell's cap:
  // one within `radius` of the query's centre puts the bucket's centre
  // within radius + reach, a dot product above cos(radius + reach) (less a
  // margin for its rounding).
  return [buckets, centers, reach](Vec3 center, double radius, std::vector<std::uint32_t>& out) {
    const double limit = radius + reach + CubeGrid::kAngleMargin;
    const double least = limit >= std::numbers::pi ? -2.0 : std::cos(limit) - 1e-12;
    for (std::uint32_t c = 0; c < centers->size(); ++c) {
      if (dot(center, (*centers)[c]) < least) continue;
      out.insert(out.end(), buckets->items.begin() + buckets->offsets[c], buckets->items.begin() + buckets->offsets[c + 1]);
    }
  };
}

}  // namespace normpack
