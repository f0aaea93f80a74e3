// The nearest-vertex encode (nearest_vertex_encode.hpp for the contract and
// the tables), compiled once per target (foreach_target.h) and dispatched to
// the best the CPU runs.
//
// Scalar reference: NearestVertexGrid::nearest (codecs/common/nearest_grid.cpp):
// the cube-map cell of the double unit vector (unit_direction,
// CubeGrid::cell), then the least squared chord |n - v|^2 in double among
// the cell's listed vertices, the first listed on a tie.
//
// Kernel: the same in float. The cell by LoadCellF, deferred where the float
// cell might differ; the chords to the cell's candidates (from its 64-byte
// slot line where every list fits, else from the lists); a lane kept where
// ClearlyNearer shows that the float nearest is the reference's nearest,
// with the tables' tie_slack.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/nearest_vertex_encode.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/cache_control.h>
#include <hwy/highway.h>

#include "kernels/nearest_vertex_encode.hpp"
// Per target, like this file: what the kernel families share.
#include "kernels/simd_primitives-inl.h"

HWY_BEFORE_NAMESPACE();
namespace normpack::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The first pass of the chunked encoder (the barycentric float filter does
// the same in two passes): the unit vectors of the m float triples at xyz
// (m a multiple of the lanes) into ux, uy, uz, the lanes LoadCellF defers into
// defers (read back by LoadDefers), and at_cell(a, cell) with each
// vector's cube-map cells, a its offset in the chunk.
template <class AtCell>
HWY_INLINE void LocateChunk(const float* xyz, std::size_t m, std::int32_t resolution, float* ux, float* uy, float* uz,
                            std::int32_t* defers, const AtCell& at_cell) {
  const DF32 df;
  const DI32F di;
  for (std::size_t a = 0; a < m; a += hn::Lanes(df)) {
    VF x, y, z;
    MF defer;
    const VI cell = LoadCellF(xyz + 3 * a, static_cast<float>(resolution), x, y, z, defer);
    NormalizeF(x, y, z);
    hn::Store(x, df, ux + a), hn::Store(y, df, uy + a), hn::Store(z, df, uz + a);
    hn::Store(hn::VecFromMask(di, hn::RebindMask(di, defer)), di, defers + a);
    at_cell(a, cell);
  }
}

std::size_t SubdivisionEncode(const SubdivisionTables& t, const float* xyz, std::size_t count, std::uint32_t* out,
                              std::uint32_t* deferred) {
  const DF32 df;
  const DI32F di;
  const std::size_t N = hn::Lanes(df);
  const float* vtx = t.floats;
  const auto* items = reinterpret_cast<const std::int32_t*>(t.items);
  const VF far = hn::Set(df, 1e30f);
  std::size_t k = 0, i = 0;
  // Both layouts go by passes over chunks, the first finding every lane's
  // unit vector and cell and prefetching what the cell names (`ahead`), so
  // that the table's cache misses overlap instead of stalling each vector
  // in turn.
  constexpr std::size_t kChunk = 256;
  HWY_ALIGN float ux[kChunk], uy[kChunk], uz[kChunk];
  HWY_ALIGN std::int32_t cells[kChunk], early[kChunk];
  const auto locate = [&](std::size_t m, auto ahead) {
    LocateChunk(xyz + 3 * i, m, t.resolution, ux, uy, uz, early, [&](std::size_t a, VI cell) {
      hn::Store(cell, di, cells + a);
      for (std::size_t l = 0; l < N; ++l) hwy::Prefetch(ahead(cells[a + l]));
    });
  };
  if (t.slots) {
    // The slots: one line per cell (it is L3-sized at 16 bits).
    const float* slots = t.slots;
    while (i + N <= count) {
      const std::size_t m = std::min(kChunk, (count - i) / N * N);
      locate(m, [&](std::int32_t cell) { return slots + 16 * static_cast<std::size_t>(cell); });
      for (std::size_t a = 0; a < m; a += N) {
        const VF x = hn::Load(df, ux + a), y = hn::Load(df, uy + a), z = hn::Load(df, uz + a);
        MF defer = LoadDefers(early + a);
        // slot[4 c + a]: slot c's x, y, z, index bits. Below AVX-512 each
        // lane's line is loaded as four rows, which was much faster than 16
        // gathers on AVX2; AVX-512 keeps the gathers it was measured with.
        VF slot[4 * kSlots];
        const VI cell = hn::Load(di, cells + a);
#if defined(NORMPACK_ROW_LOADS) && HWY_TARGET > HWY_AVX3
        LoadRows<4, kSlots, 4>(slots, cell, slot);
#else
        const VI line = hn::ShiftLeft<4>(cell);
        for (int c = 0; c < kSlots; ++c) {
          const VI at = hn::Add(line, hn::Set(di, 4 * c));
          for (int q = 0; q < 4; ++q) slot[4 * c + q] = hn::GatherIndex(df, slots + q, at);
        }
#endif
        VF best = far, second = far;
        VI code = hn::Zero(di);
        for (int c = 0; c < kSlots; ++c) {
          const VF d2 = Chord2F(x, y, z, slot[4 * c], slot[4 * c + 1], slot[4 * c + 2]);
          if (c == 0) defer = hn::Or(defer, hn::IsNaN(d2));
          const MF better = hn::Lt(d2, best);
          second = hn::IfThenElse(better, best, hn::Min(d2, second));
          best = hn::IfThenElse(better, d2, best);
          code = hn::IfThenElse(hn::RebindMask(di, better), hn::BitCast(di, slot[4 * c + 3]), code);
        }
        defer = hn::Or(defer, hn::Not(ClearlyNearer(best, second, 16 * kUnitRoundoff, t.tie_slack)));
        hn::StoreU(code, di, reinterpret_cast<std::int32_t*>(out + i + a));
        k = Defer(df, defer, i + a, deferred, k);
      }
      i += m;
    }
  }
  // The lists, when they are too long or too many for slots (24 bits: a
  // 25 MB offset grid, lists of about 8 in a 190 MB vertex table, so that
  // every normal touches several lines nothing has cached): passes for the
  // cells, their offsets, their lists, then the vertices, each prefetching
  // what the next reads.
  const auto* offsets = reinterpret_cast<const std::int32_t*>(t.offsets);
  HWY_ALIGN std::int32_t firsts[kChunk], counts[kChunk];
  while (i + N <= count) {
    const std::size_t m = std::min(kChunk, (count - i) / N * N);
    locate(m, [&](std::int32_t cell) { return offsets + cell; });
    for (std::size_t a = 0; a < m; ++a) {
      firsts[a] = offsets[cells[a]];
      counts[a] = offsets[cells[a] + 1] - firsts[a];
      hwy::Prefetch(items + firsts[a]);
    }
    for (std::size_t a = 0; a < m; ++a)
      for (std::int32_t c = 0; c < counts[a]; ++c) hwy::Prefetch(vtx + 3 * static_cast<std::size_t>(items[firsts[a] + c]));
    for (std::size_t a = 0; a < m; a += N) {
      const VF x = hn::Load(df, ux + a), y = hn::Load(df, uy + a), z = hn::Load(df, uz + a);
      MF defer = LoadDefers(early + a);
      const VI first = hn::Load(di, firsts + a), n = hn::Load(di, counts + a);
      const VI last = hn::Sub(n, hn::Set(di, 1));
      const std::int32_t most = hn::GetLane(hn::MaxOfLanes(di, n));
      VF best = far, second = far;
      VI code = hn::Zero(di);
      for (std::int32_t c = 0; c < most; ++c) {
        const VI cv = hn::Set(di, c);
        const VI v = hn::GatherIndex(di, items, hn::Add(first, hn::Min(cv, last)));
        const VI at = hn::Add(hn::ShiftLeft<1>(v), v);
        const VF d2 = Chord2F(x, y, z, hn::GatherIndex(df, vtx, at), hn::GatherIndex(df, vtx + 1, at),
                              hn::GatherIndex(df, vtx + 2, at));
        const MF live = hn::RebindMask(df, hn::Lt(cv, n));
        const MF better = hn::And(live, hn::Lt(d2, best));
        second = hn::IfThenElse(better, best, hn::IfThenElse(hn::And(live, hn::Lt(d2, second)), d2, second));
        best = hn::IfThenElse(better, d2, best);
        code = hn::IfThenElse(hn::RebindMask(di, better), v, code);
      }
      defer = hn::Or(defer, hn::Not(ClearlyNearer(best, second, 16 * kUnitRoundoff, t.tie_slack)));
      hn::StoreU(code, di, reinterpret_cast<std::int32_t*>(out + i + a));
      k = Defer(df, defer, i + a, deferred, k);
    }
    i += m;
  }
  for (; i < count; ++i) deferred[k++] = static_cast<std::uint32_t>(i);
  return k;
}

}  // namespace HWY_NAMESPACE
}  // namespace normpack::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace normpack::simd {

HWY_EXPORT(SubdivisionEncode);

std::size_t subdivision_encode(const SubdivisionTables& t, const float* xyz, std::size_t count, std::uint32_t* out,
                               std::uint32_t* deferred) {
  return HWY_DYNAMIC_DISPATCH(SubdivisionEncode)(t, xyz, count, out, deferred);
}

}  // namespace normpack::simd
#endif  // HWY_ONCE
