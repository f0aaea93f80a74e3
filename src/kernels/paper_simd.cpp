// SIMD batch kernels of the subdivision and barycentric codecs, which the
// dense-barycentric and table codecs use too (see paper_simd.hpp for the
// contract). Highway compiles this file once per target (foreach_target.h)
// and HWY_DYNAMIC_DISPATCH picks the best the CPU runs. Two kinds of kernel:
// - exact repeats (the double encode kernels, the decodes): every lane
//   performs the scalar reference's IEEE operations in order: for encoding
//   unit_direction (codec.cpp), CubeGrid::cell (find_face.hpp), then the
//   codec's encode_unit, integer quantities carried as exact doubles so that
//   one mask type serves everything; for decoding the codec's decode_valid
//   (a table copy, or float_lattice_point in float);
// - float filters (the encoders' fast path): decisions in single precision,
//   each kept only when a proven error bound shows the reference decides the
//   same, the rest deferred (see "float filters" below).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/paper_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <array>
#include <hwy/cache_control.h>
#include <hwy/highway.h>

#include "kernels/paper_simd.hpp"
// Per target, like this file: what the kernel files share.
#include "kernels/kernel_primitives-inl.h"

HWY_BEFORE_NAMESPACE();
namespace normpack::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DI64 = hn::RebindToSigned<D>;
using DI32 = hn::Rebind<std::int32_t, D>;

// v as an integer, for integer-valued v in [0, 2^52): v + 2^52 is exact
// there and its bits are those of 2^52 plus v. Two operations where
// ConvertTo takes about fifteen on AVX2, which has no double-to-int64
// conversion; the double kernels convert every gather index.
HWY_INLINE hn::Vec<DI64> ToI64(V v) {
  const V magic = hn::Set(D(), 0x1p52);
  return hn::Sub(hn::BitCast(DI64(), hn::Add(v, magic)), hn::BitCast(DI64(), magic));
}

// Gathers base[index] (doubles) for integer-valued double indices.
HWY_INLINE V GatherD(const double* base, V index) { return hn::GatherIndex(D(), base, ToI64(index)); }

// Gathers base[index] of 32-bit integers, returned as doubles.
HWY_INLINE V GatherU32(const std::uint32_t* base, V index) {
  const DI32 di32;
  const auto i32 = hn::DemoteTo(di32, index);
  const auto g = hn::GatherIndex(di32, reinterpret_cast<const std::int32_t*>(base), i32);
  return hn::ConvertTo(D(), hn::PromoteTo(DI64(), g));
}

// CubeGrid::cell.
HWY_INLINE V Cell(V x, V y, V z, double resolution) {
  const D d;
  const V ax = hn::Abs(x), ay = hn::Abs(y), az = hn::Abs(z);
  const M mx = hn::And(hn::Ge(ax, ay), hn::Ge(ax, az));
  const M my = hn::AndNot(mx, hn::Ge(ay, az));
  const V major = hn::IfThenElse(mx, x, hn::IfThenElse(my, y, z));
  const V p = hn::IfThenElse(mx, y, hn::IfThenElse(my, z, x));
  const V q = hn::IfThenElse(mx, z, hn::IfThenElse(my, x, y));
  const V axis = hn::IfThenElse(mx, hn::Zero(d), hn::IfThenElse(my, hn::Set(d, 1.0), hn::Set(d, 2.0)));
  const V one = hn::Set(d, 1.0), zero = hn::Zero(d);
  const V inv = hn::Div(one, hn::Abs(major));
  const V face = hn::Add(hn::Mul(hn::Set(d, 2.0), axis), hn::IfThenElseZero(hn::Lt(major, zero), one));
  const V half = hn::Set(d, 0.5 * resolution), top = hn::Set(d, resolution - 1), r = hn::Set(d, resolution);
  const V i = hn::Min(hn::Max(hn::Floor(hn::Mul(hn::Add(hn::Mul(p, inv), one), half)), zero), top);
  const V j = hn::Min(hn::Max(hn::Floor(hn::Mul(hn::Add(hn::Mul(q, inv), one), half)), zero), top);
  return hn::Add(hn::Mul(hn::Add(hn::Mul(face, r), i), r), j);
}

HWY_INLINE V Chord2(V nx, V ny, V nz, V vx, V vy, V vz) {
  const V dx = hn::Sub(nx, vx), dy = hn::Sub(ny, vy), dz = hn::Sub(nz, vz);
  return hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz));
}

template <class Code>
HWY_INLINE void StoreCodes(V code, Code* out) {
  const D d;
  HWY_ALIGN double tmp[HWY_MAX_BYTES / sizeof(double)];
  hn::Store(code, d, tmp);
  for (std::size_t l = 0; l < hn::Lanes(d); ++l) out[l] = static_cast<Code>(tmp[l]);
}

// ---- float filters ---------------------------------------------------------------
//
// Decisions in single precision, each kept only where its proven error bound
// shows the reference decides the same (kernel_primitives-inl.h: the idea and
// the shared primitives, NormalizeF, Chord2F, ClearlyNearer).

// Raw float triples, their float unit vectors and the cube-map cell, or
// `defer` where the float cell might differ from CubeGrid::cell of the
// reference's double unit vector. Lanes deferred here get the direction
// (1, 0, 0) so that their lookups stay in range.
//
// The cell: comparing raw |components| is exact, and the reference's scaled
// components keep every order that is strict by more than a relative 2^-20,
// so the major axis agrees unless the two largest are that close. The cell
// coordinate t = (p / |major| + 1) R / 2 in [0, R] is off by at most
// (3 R / 2 + R) u in float (and 1e-15 R in the reference), so floor(t)
// agrees unless t is within 8 R u of an integer.
HWY_INLINE VI LoadCellF(const float* xyz, float resolution, VF& x, VF& y, VF& z, MF& defer) {
  const DF32 df;
  const DI32F di;
  hn::LoadInterleaved3(df, xyz, x, y, z);
  const VF one = hn::Set(df, 1.0f), zero = hn::Zero(df);
  const MF finite = hn::And(hn::And(hn::IsFinite(x), hn::IsFinite(y)), hn::IsFinite(z));
  x = hn::IfThenElseZero(finite, x), y = hn::IfThenElseZero(finite, y), z = hn::IfThenElseZero(finite, z);
  VF ax = hn::Abs(x), ay = hn::Abs(y), az = hn::Abs(z);
  const VF m = hn::Max(hn::Max(ax, ay), az);
  const VF second = hn::Max(hn::Min(ax, ay), hn::Min(hn::Max(ax, ay), az));
  // Magnitudes in [2^-40, 2^40]: the squares below neither overflow nor
  // lose the largest component to underflow.
  defer = hn::Not(hn::And(finite, hn::And(hn::Ge(m, hn::Set(df, 0x1p-40f)), hn::Le(m, hn::Set(df, 0x1p40f)))));
  defer = hn::Or(defer, hn::Ge(second, hn::Mul(m, hn::Set(df, 1.0f - 0x1p-20f))));
  x = hn::IfThenElse(defer, one, x), y = hn::IfThenElseZero(hn::Not(defer), y),
  z = hn::IfThenElseZero(hn::Not(defer), z);
  ax = hn::Abs(x), ay = hn::Abs(y), az = hn::Abs(z);

  const MF mx = hn::And(hn::Ge(ax, ay), hn::Ge(ax, az));
  const MF my = hn::AndNot(mx, hn::Ge(ay, az));
  const VF major = hn::IfThenElse(mx, x, hn::IfThenElse(my, y, z));
  const VF p = hn::IfThenElse(mx, y, hn::IfThenElse(my, z, x));
  const VF q = hn::IfThenElse(mx, z, hn::IfThenElse(my, x, y));
  const VI axis = hn::IfThenElse(hn::RebindMask(di, mx), hn::Zero(di),
                                 hn::IfThenElse(hn::RebindMask(di, my), hn::Set(di, 1), hn::Set(di, 2)));
  const VI face = hn::Add(hn::ShiftLeft<1>(axis), hn::IfThenElseZero(hn::RebindMask(di, hn::Lt(major, zero)),
                                                                     hn::Set(di, 1)));
  const VF inv = hn::Div(one, hn::Abs(major));
  const VF half = hn::Set(df, 0.5f * resolution);
  const VF tp = hn::Mul(hn::Add(hn::Mul(p, inv), one), half), tq = hn::Mul(hn::Add(hn::Mul(q, inv), one), half);
  const VF fp = hn::Floor(tp), fq = hn::Floor(tq);
  const VF eps = hn::Set(df, 8 * resolution * kUnitRoundoff), near1 = hn::Sub(one, eps);
  const VF rp = hn::Sub(tp, fp), rq = hn::Sub(tq, fq);
  defer = hn::Or(defer, hn::Or(hn::Or(hn::Lt(rp, eps), hn::Gt(rp, near1)), hn::Or(hn::Lt(rq, eps), hn::Gt(rq, near1))));
  const VF top = hn::Set(df, resolution - 1);
  const VI i = hn::ConvertTo(di, hn::Min(hn::Max(fp, zero), top));
  const VI j = hn::ConvertTo(di, hn::Min(hn::Max(fq, zero), top));
  const VI r = hn::Set(di, static_cast<std::int32_t>(resolution));
  return hn::Add(hn::Mul(hn::Add(hn::Mul(face, r), i), r), j);
}

#undef NORMPACK_ROW_LOADS  // this file is compiled once per target
#if HWY_ARCH_X86 && HWY_TARGET != HWY_SCALAR && HWY_TARGET != HWY_EMU128
#define NORMPACK_ROW_LOADS 1
// The 4 x 4 transpose inside each 128-bit block of g[0..3] (block m of
// g[q] one lane's row: lane 4 m + q), leaving component a of the rows in
// out[a], in lane order (a < kComponents).
template <int kComponents, class DFT = DF32>
HWY_INLINE void TransposeBlocks(const VF g[4], VF* out) {
  const DFT df;
  const hn::Repartition<double, DFT> dd;
  const auto t0 = hn::BitCast(dd, hn::InterleaveLower(df, g[0], g[1]));
  const auto t1 = hn::BitCast(dd, hn::InterleaveLower(df, g[2], g[3]));
  const auto t2 = hn::BitCast(dd, hn::InterleaveUpper(df, g[0], g[1]));
  const auto t3 = hn::BitCast(dd, hn::InterleaveUpper(df, g[2], g[3]));
  out[0] = hn::BitCast(df, hn::InterleaveLower(dd, t0, t1));
  out[1] = hn::BitCast(df, hn::InterleaveUpper(dd, t0, t1));
  out[2] = hn::BitCast(df, hn::InterleaveLower(dd, t2, t3));
  if constexpr (kComponents == 4) out[3] = hn::BitCast(df, hn::InterleaveUpper(dd, t2, t3));
}

// kRows 16-byte rows per lane, at rows + 2^kShift index + 4 s (s < kRows),
// as vectors out[kComponents s + a], a < kComponents of each row's four
// floats (3: x, y, z, the pad dropped): each lane's row loaded whole, lane
// 4 m + q into block m of register q, then a 4 x 4 transpose inside each
// 128-bit block leaves the components in lane order. Data movement only
// (the floats a gather would give), and on AVX2 and AVX-512 a fraction of
// the gathers' cost. The power-of-two stride lets one vector shift scale
// every lane's offset, and unsigned offsets widen for free, so that each row
// address is one extract and an addressing mode: the AVX2 barycentric
// decode loop is 129 instructions per 8 normals, 170 with the 96-byte stride
// before (by gcc 12; on Zen 3 the speed moved within noise, its time going
// to the normalisation's latency instead). DFT is a template parameter so
// that `if constexpr` discards the other widths.
template <int kShift, int kRows = 3, int kComponents = 3, class DFT = DF32>
HWY_INLINE void LoadRows(const float* rows, VI index, VF* out) {
  const DFT df;
  constexpr std::size_t N = hn::MaxLanes(df);
  static_assert(N % 4 == 0 && N <= 16 && kShift >= 4 && kRows <= (1 << (kShift - 2)) && kComponents <= 4);
  alignas(64) std::uint32_t r[N];
  hn::Store(hn::BitCast(hn::RebindToUnsigned<DI32F>(), hn::ShiftLeft<kShift>(index)),
            hn::RebindToUnsigned<DI32F>(), r);
  if constexpr (N == 16) {  // AVX-512 only
#if HWY_TARGET <= HWY_AVX3
    // On AVX-512 each lane's four rows are one 64-byte load (so 16 floats
    // from a lane's first row must be readable: face_rows and corners4 have
    // them, 64-byte aligned), and block s of lanes q, 4 + q, 8 + q, 12 + q
    // meet in two block shuffles (rows s and s + 1 of two lanes, then row s
    // of four): 16 loads and 28 shuffles where the rows one by one take 48
    // loads, 36 of them inserts. On Zen 5, 10 M normals, dense-barycentric
    // covering-130 at 24 bits (256 faces, so rows, not permutes) decodes at
    // 386 M/s against 356 and encodes at 102 against 98 with this change
    // alone (bench/, OnTarget, means of four alternated runs; the aligned
    // rows gave 2 to 4% more).
    static_assert(kRows <= 4, "one 64-byte load holds four rows");
    VF whole[16];
    for (std::size_t l = 0; l < 16; ++l) whole[l] = hn::LoadU(df, rows + r[l]);
    VF g[4][4];
    for (std::size_t q = 0; q < 4; ++q) {
      const __m512 a = whole[q].raw, b = whole[4 + q].raw, c = whole[8 + q].raw, e = whole[12 + q].raw;
      const __m512 lo_ab = _mm512_shuffle_f32x4(a, b, _MM_SHUFFLE(1, 0, 1, 0)),
                   lo_ce = _mm512_shuffle_f32x4(c, e, _MM_SHUFFLE(1, 0, 1, 0));
      g[0][q] = VF{_mm512_shuffle_f32x4(lo_ab, lo_ce, _MM_SHUFFLE(2, 0, 2, 0))};
      if constexpr (kRows > 1) g[1][q] = VF{_mm512_shuffle_f32x4(lo_ab, lo_ce, _MM_SHUFFLE(3, 1, 3, 1))};
      if constexpr (kRows > 2) {
        const __m512 hi_ab = _mm512_shuffle_f32x4(a, b, _MM_SHUFFLE(3, 2, 3, 2)),
                     hi_ce = _mm512_shuffle_f32x4(c, e, _MM_SHUFFLE(3, 2, 3, 2));
        g[2][q] = VF{_mm512_shuffle_f32x4(hi_ab, hi_ce, _MM_SHUFFLE(2, 0, 2, 0))};
        if constexpr (kRows > 3) g[3][q] = VF{_mm512_shuffle_f32x4(hi_ab, hi_ce, _MM_SHUFFLE(3, 1, 3, 1))};
      }
    }
    for (int s = 0; s < kRows; ++s) TransposeBlocks<kComponents, DFT>(g[s], out + kComponents * s);
#else
    static_assert(N != 16, "16 float lanes are AVX-512's");
#endif
  } else {
    for (int s = 0; s < kRows; ++s) {
      VF g[4];
      for (std::size_t q = 0; q < 4; ++q) {
        const auto row = [&](std::size_t m) { return hn::LoadU(hn::Full128<float>(), rows + r[4 * m + q] + 4 * s); };
        if constexpr (N == 4) {
          g[q] = row(0);
        } else {
          g[q] = hn::Combine(df, row(1), row(0));
        }
      }
      TransposeBlocks<kComponents, DFT>(g, out + kComponents * s);
    }
  }
}
#endif

// The first pass of the chunked subdivision encoder (the barycentric float
// filter does the same in two passes): the unit vectors of the m float triples at xyz (m a
// multiple of the lanes) into ux, uy, uz, the lanes LoadCellF defers into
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

HWY_INLINE MF LoadDefers(const std::int32_t* defers) {
  return hn::RebindMask(DF32(), hn::MaskFromVec(hn::Load(DI32F(), defers)));
}

// ---- subdivision --------------------------------------------------------------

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
        // lane's line is loaded as four rows, not by 16 gathers: on Zen 3,
        // AVX2, `normpack bench --bits 16` encodes subdivision:covering-17
        // at 113 M/s (2.6x meshoptimizer's), 72 before (1.7x); AVX-512 keeps
        // the gathers it was measured with.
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

// Subdivision decode: on AVX-512, 16 codes at a time: their 16-byte table
// entries loaded four to a register, packed by three two-source permutes
// into 48 contiguous floats, written by three full stores (instead of 16
// overlapping ones); on AVX2 the same with 8 codes and 24 floats, when
// streaming. A vector holding an invalid code (past the table, or a NaN x
// where nan_invalid) is deferred whole, to the codec's reference
// (decode_blocks); the rest, and other targets, go to LookupDecode's copy
// loop. Whole vectors deferred cost little where invalid codes are rare;
// codes at random in a 16-bit barycentric space, half of them unused,
// would send nearly every vector to the reference (correct, slower).
std::size_t SubdivisionDecodeWide(const float* table, std::uint32_t size, const std::uint32_t* codes,
                                  std::size_t count, float* xyz, std::uint32_t* deferred, bool stream,
                                  bool nan_invalid) {
  std::size_t i = 0, k = 0;
#if HWY_TARGET <= HWY_AVX3
  stream = stream && reinterpret_cast<std::uintptr_t>(xyz) % 64 == 0;
  // Packed float p of the 48 comes from normal p / 3, component p % 3; in
  // the four registers g0..g3 normal m sits at lane 4 (m % 4) of g[m / 4].
  alignas(64) std::int32_t idx[3][16];
  for (int o = 0; o < 3; ++o)
    for (int l = 0; l < 16; ++l) {
      const int p = 16 * o + l, m = p / 3, lane = 4 * (m % 4) + p % 3;
      idx[o][l] = (m / 4 == o ? 0 : 16) + lane;  // output o draws on g[o] and g[o + 1]
    }
  const __m512i i0 = _mm512_load_si512(idx[0]), i1 = _mm512_load_si512(idx[1]), i2 = _mm512_load_si512(idx[2]);
  const __m512i limit = _mm512_set1_epi32(static_cast<std::int32_t>(size));
  for (; i + 16 <= count; i += 16) {
    // The codes are fetched ahead as non-temporal (prefetchnta): the cached
    // fetch of a large batch's codes evicts the table from L2, which a
    // 16-bit table (737 KB for subdivision:covering-17) mostly fills. The
    // table entries are not fetched ahead (the AVX2 and scalar loops do):
    // on Zen 5 the out-of-order window overlaps these independent loads
    // better without the sixteen extra loads and prefetches a vector. Zen 5,
    // `OnTarget/Decode/subdivision_covering17_16/AVX3`, 10 M codes
    // (NORMPACK_BENCH_COUNT=10000000), means of six alternated runs: 858 to
    // 941 M/s for the codes' prefetch, then 983 to 1199 without the table's
    // (1 M codes: 1233 to 1379; the 24-bit table, 190 MB, 1 M codes, 106 to
    // 118).
    __builtin_prefetch(codes + i + 512, 0, 0);
    const __m512i c = _mm512_loadu_si512(codes + i);
    if (_mm512_cmplt_epu32_mask(c, limit) != 0xFFFF) {
      for (std::size_t l = 0; l < 16; ++l) deferred[k++] = static_cast<std::uint32_t>(i + l);
      continue;
    }
    __m512 g[4];
    for (int q = 0; q < 4; ++q) {
      const float* e0 = table + 3 * std::size_t{codes[i + 4 * q]};
      __m512 v = _mm512_castps128_ps512(_mm_loadu_ps(e0));
      for (int m = 1; m < 4; ++m) {
        const __m128 e = _mm_loadu_ps(table + 3 * std::size_t{codes[i + 4 * q + m]});
        v = m == 1 ? _mm512_insertf32x4(v, e, 1) : m == 2 ? _mm512_insertf32x4(v, e, 2) : _mm512_insertf32x4(v, e, 3);
      }
      g[q] = v;
    }
    if (nan_invalid) {  // an invalid code's x (decode_cache.hpp): lanes 0, 4, 8, 12
      __mmask16 nan = 0;
      for (int q = 0; q < 4; ++q) nan |= _mm512_cmp_ps_mask(g[q], g[q], _CMP_UNORD_Q);
      if (nan & 0x1111) {
        for (std::size_t l = 0; l < 16; ++l) deferred[k++] = static_cast<std::uint32_t>(i + l);
        continue;
      }
    }
    const __m512 o0 = _mm512_permutex2var_ps(g[0], i0, g[1]), o1 = _mm512_permutex2var_ps(g[1], i1, g[2]),
                 o2 = _mm512_permutex2var_ps(g[2], i2, g[3]);
    if (stream) {
      _mm512_stream_ps(xyz + 3 * i, o0), _mm512_stream_ps(xyz + 3 * i + 16, o1), _mm512_stream_ps(xyz + 3 * i + 32, o2);
    } else {
      _mm512_storeu_ps(xyz + 3 * i, o0), _mm512_storeu_ps(xyz + 3 * i + 16, o1), _mm512_storeu_ps(xyz + 3 * i + 32, o2);
    }
  }
  if (stream) hwy::FlushStream();
#elif HWY_TARGET == HWY_AVX2
  // Eight codes: entries two to a register (g[q] holds normals 2q and
  // 2q + 1), each output vector two one-source permutes and a blend. Only
  // when streaming: into the caches, the overlapping 16-byte copies of the
  // scalar loop were faster (on Zen 3: 500 against 400 M/s at 1 M codes;
  // streaming 10 M, 560 against 500).
  stream = stream && reinterpret_cast<std::uintptr_t>(xyz) % 32 == 0;
  const std::size_t wide = stream ? count : 0;
  const __m256i a0 = _mm256_setr_epi32(0, 1, 2, 4, 5, 6, 0, 0), b0 = _mm256_setr_epi32(0, 0, 0, 0, 0, 0, 0, 1);
  const __m256i a1 = _mm256_setr_epi32(2, 4, 5, 6, 0, 0, 0, 0), b1 = _mm256_setr_epi32(0, 0, 0, 0, 0, 1, 2, 4);
  const __m256i a2 = _mm256_setr_epi32(5, 6, 0, 0, 0, 0, 0, 0), b2 = _mm256_setr_epi32(0, 0, 0, 1, 2, 4, 5, 6);
  const __m256i bias = _mm256_set1_epi32(INT32_MIN), limit = _mm256_set1_epi32(static_cast<std::int32_t>(size ^ 0x80000000u));
  constexpr std::size_t kAhead = 128;
  for (; i + 8 <= wide; i += 8) {
    // Unsigned c < size, as a signed compare of both biased by 2^31.
    const __m256i c = _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(codes + i)), bias);
    if (_mm256_movemask_epi8(_mm256_cmpgt_epi32(limit, c)) != -1) {
      for (std::size_t l = 0; l < 8; ++l) deferred[k++] = static_cast<std::uint32_t>(i + l);
      continue;
    }
    if (i + kAhead + 8 <= count)
      for (std::size_t l = 0; l < 8; ++l) {
        const std::uint32_t a = codes[i + kAhead + l];
        if (a < size) hwy::Prefetch(table + 3 * std::size_t{a});
      }
    __m256 g[4];
    for (int q = 0; q < 4; ++q)
      g[q] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(table + 3 * std::size_t{codes[i + 2 * q]})),
                                  _mm_loadu_ps(table + 3 * std::size_t{codes[i + 2 * q + 1]}), 1);
    if (nan_invalid) {  // an entry's x, lanes 0 and 4
      __m256 nan = _mm256_cmp_ps(g[0], g[0], _CMP_UNORD_Q);
      for (int q = 1; q < 4; ++q) nan = _mm256_or_ps(nan, _mm256_cmp_ps(g[q], g[q], _CMP_UNORD_Q));
      if (_mm256_movemask_ps(nan) & 0x11) {
        for (std::size_t l = 0; l < 8; ++l) deferred[k++] = static_cast<std::uint32_t>(i + l);
        continue;
      }
    }
    const __m256 o0 = _mm256_blend_ps(_mm256_permutevar8x32_ps(g[0], a0), _mm256_permutevar8x32_ps(g[1], b0), 0xC0);
    const __m256 o1 = _mm256_blend_ps(_mm256_permutevar8x32_ps(g[1], a1), _mm256_permutevar8x32_ps(g[2], b1), 0xF0);
    const __m256 o2 = _mm256_blend_ps(_mm256_permutevar8x32_ps(g[2], a2), _mm256_permutevar8x32_ps(g[3], b2), 0xFC);
    if (stream) {
      _mm256_stream_ps(xyz + 3 * i, o0), _mm256_stream_ps(xyz + 3 * i + 8, o1), _mm256_stream_ps(xyz + 3 * i + 16, o2);
    } else {
      _mm256_storeu_ps(xyz + 3 * i, o0), _mm256_storeu_ps(xyz + 3 * i + 8, o1), _mm256_storeu_ps(xyz + 3 * i + 16, o2);
    }
  }
  if (stream) hwy::FlushStream();
#endif
  (void)table, (void)size, (void)codes, (void)count, (void)xyz, (void)deferred, (void)stream, (void)nan_invalid;
  return i << 32 | k;  // items done, and deferred among them
}

// ---- barycentric --------------------------------------------------------------

HWY_INLINE V Dot3(const double* table, V base, V x, V y, V z) {
  const D d;
  const V ex = GatherD(table, base), ey = GatherD(table, hn::Add(base, hn::Set(d, 1.0))),
          ez = GatherD(table, hn::Add(base, hn::Set(d, 2.0)));
  return hn::Add(hn::Add(hn::Mul(ex, x), hn::Mul(ey, y)), hn::Mul(ez, z));
}

// Per-face quantities by face index: on AVX-512, when there are at most 64
// faces, two two-table permutes and a blend from the column itself (it
// stays in L1), which costs a fraction of a 16-lane gather; else a gather.
HWY_INLINE VF FaceValue(const float* column, VI face, bool small) {
#if HWY_TARGET <= HWY_AVX3
  if (small) {
    const __m512 lo = _mm512_permutex2var_ps(_mm512_loadu_ps(column), face.raw, _mm512_loadu_ps(column + 16));
    const __m512 hi = _mm512_permutex2var_ps(_mm512_loadu_ps(column + 32), face.raw, _mm512_loadu_ps(column + 48));
    const __mmask16 upper = _mm512_test_epi32_mask(face.raw, _mm512_set1_epi32(32));
    return VF{_mm512_mask_blend_ps(upper, lo, hi)};
  }
#endif
  (void)small;
  return hn::GatherIndex(DF32(), column, face);
}

// Nine per-face floats of each lane's face: the columns first, first + 1,
// ... (FaceValue), or the same floats as the rows at rows +
// 2^kFaceRowShift f + offset (BarycentricTables::face_rows) where the
// target loads rows, or gathered.
template <bool kPermute>
HWY_INLINE void FaceValues(const float* const* column, const float* rows, VI face, VF out[9]) {
#ifdef NORMPACK_ROW_LOADS
  if constexpr (!kPermute) return LoadRows<kFaceRowShift>(rows, face, out);
#endif
  (void)rows;
  for (int q = 0; q < 9; ++q) out[q] = FaceValue(column[q], face, kPermute);
}

// The float lattice point p = (w0 v0 + w1 v1) + w2 v2 of each lane, in the
// order of float_lattice_point (paper_simd.hpp), which the encoder's error
// bounds (BarycentricTables::sine_delta_u) and the decoders' bits rest on.
HWY_INLINE void CornerSum(VF w0, VF w1, VF w2, const VF corner[9], VF p[3]) {
  for (int a = 0; a < 3; ++a)
    p[a] = hn::Add(hn::Add(hn::Mul(w0, corner[a]), hn::Mul(w1, corner[3 + a])), hn::Mul(w2, corner[6 + a]));
}

// The float filter of encode_unit (barycentric_codec.cpp). Each decision
// is the reference's unless deferred:
// - FIND_FACE: a cell listing one face takes it, as the reference does; else
//   the first listed face whose three edge-plane values are all above the
//   margin, deferring when a face is neither clearly in nor clearly out, or
//   none passes (the reference's fallback scan). The edge planes are the
//   face's canonical weight vectors (the same three cross products as the
//   reference's, in another order), each value off by at most 12u |W|
//   (unit vector 8u, float plane u, dot 3u); the margin is 32u, |W| <= 1.
// - The floors of w_s d / sum, a ratio that the unit vector's length error
//   leaves alone: each weight is off by at most 6u W relative to the weight
//   of the float vector's exact direction (W the largest |weight vector|:
//   the float plane u, the vector's components u, the dot 3u, with room),
//   the sum by 18u W + 2u sum, so the scaled value w_s d (1 / sum), three
//   roundings, by d (24u W / sum + 5u); within that of an integer, the lane
//   defers. (One division a vector, not one a weight: the divider is Zen
//   3's slowest unit.)
// - The nearest of the 1 to 3 lattice points, by the squared sines of
//   their angles from n (|n x p|^2 / |p|^2 of the unnormalised float point
//   p, which orders them as the reference's chords do while the nearest is
//   within 90 degrees: the tables enable the filter only where every
//   candidate is within 80, BarycentricKernelData):
//   ClearlyNearerRatio with BarycentricTables' sine_delta_u and sine_rel_u.
// kPermute: per-face values by FaceValue's permutes (AVX-512, at most 64
// faces), else by FaceValues (row loads or gathers); a template parameter,
// and the columns in locals, so that the loop neither branches on it nor
// reloads the table pointers.
// Code: std::uint32_t, or std::uint64_t where face << 2c needs more than 32
// bits (the lanes' codes then leave as their two halves).
template <bool kPermute, class Code>
HWY_INLINE std::size_t BarycentricEncodeLoop(const BarycentricTables& t, const float* xyz, std::size_t count,
                                             Code* out, std::uint32_t* deferred) {
  const DF32 df;
  const DI32F di;
  const std::size_t N = hn::Lanes(df);
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f);
  const VI izero = hn::Zero(di), ione = hn::Set(di, 1), itwo = hn::Set(di, 2);
  const float dflt = static_cast<float>(t.d);
  const VF dd = hn::Set(df, dflt);
  const VI di_d = hn::Set(di, static_cast<std::int32_t>(t.d));
  const VF plane_margin = hn::Set(df, 32 * kUnitRoundoff);
  const VF eps_w = hn::Set(df, dflt * 24 * kUnitRoundoff * t.weight_norm_max);
  const VF eps_abs = hn::Set(df, dflt * 5 * kUnitRoundoff + 1e-6f);
  const float sine_delta = t.sine_delta_u * kUnitRoundoff, sine_rel = t.sine_rel_u * kUnitRoundoff;
  const auto* words = reinterpret_cast<const std::int32_t*>(t.cell_words);
  const auto* items = reinterpret_cast<const std::int32_t*>(t.filter_items);
  const auto* owners = reinterpret_cast<const std::int32_t*>(t.owners);
  const bool in_word = t.first_face_in_word;
  const bool dense = t.dense_interior != 0;
  const VI dense_first = hn::Set(di, static_cast<std::int32_t>(t.dense_first_face_code)),
           dense_interior = hn::Set(di, static_cast<std::int32_t>(t.dense_interior));
  const float* columns[18];
  for (int q = 0; q < 18; ++q) columns[q] = t.columns + std::size_t{t.column_stride} * q;
  // The three weights of face f (canonical slot order).
  const auto weights = [&](VI f, VF x, VF y, VF z, VF w[3]) {
    VF c[9];
    FaceValues<kPermute>(columns, t.face_rows, f, c);
    for (int s = 0; s < 3; ++s)
      w[s] = hn::Add(hn::Add(hn::Mul(c[3 * s], x), hn::Mul(c[3 * s + 1], y)), hn::Mul(c[3 * s + 2], z));
  };
  // Six passes over chunks of kChunk normals, each leaving its results in
  // L1 for the next: a vector's decisions are one long dependent chain (a
  // gather, divisions, square roots, row loads, a second gather), and as one
  // loop body of some 700 instructions the out-of-order window held barely
  // one vector's; a pass's body is short enough for vectors to overlap. On
  // Zen 3, AVX2, `normpack bench --bits 24` encodes barycentric:covering-34
  // at 53 M/s in three passes (1.2 to 1.3x meshoptimizer's in the same
  // run), 39 to 49 as one loop (0.9 to 1.1x); splitting the third (8.7 ns a
  // normal) into chords, choice and code gave 4% and then 2 to 6% more,
  // and the first into the cell and the rest 1 to 3% (0.4.6). What did not
  // pay: the gather of cell words in a pass of its own, the floors apart
  // from FIND_FACE (within noise), and the cells listing several faces
  // tested in vectors of their own lanes (2% slower; skipping that test
  // altogether would give only 4%).
  constexpr std::size_t kChunk = 256;
  HWY_ALIGN float ux[kChunk], uy[kChunk], uz[kChunk], sines[3][kChunk], lengths[3][kChunk];
  HWY_ALIGN std::int32_t cell_word[kChunk], defers[kChunk], faces[kChunk], floors[3][kChunk];
  const auto store_defer = [&](MF defer, std::size_t a) {
    hn::Store(hn::VecFromMask(di, hn::RebindMask(di, defer)), di, defers + a);
  };
  std::size_t k = 0, i = 0;
  while (i + N <= count) {
    const std::size_t m = std::min(kChunk, (count - i) / N * N);
    // Pass 1: the cell (LoadCellF), then the unit vector and the cell's word.
    for (std::size_t a = 0; a < m; a += N) {
      VF x, y, z;
      MF defer;
      const VI cell = LoadCellF(xyz + 3 * (i + a), static_cast<float>(t.resolution), x, y, z, defer);
      hn::Store(x, df, ux + a), hn::Store(y, df, uy + a), hn::Store(z, df, uz + a);
      hn::Store(cell, di, cell_word + a);
      store_defer(defer, a);
    }
    for (std::size_t a = 0; a < m; a += N) {
      VF x = hn::Load(df, ux + a), y = hn::Load(df, uy + a), z = hn::Load(df, uz + a);
      NormalizeF(x, y, z);
      hn::Store(x, df, ux + a), hn::Store(y, df, uy + a), hn::Store(z, df, uz + a);
      hn::Store(hn::GatherIndex(di, words, hn::Load(di, cell_word + a)), di, cell_word + a);
    }
    // Pass 2: FIND_FACE and the floors of the scaled weights.
    for (std::size_t a = 0; a < m; a += N) {
      const VF x = hn::Load(df, ux + a), y = hn::Load(df, uy + a), z = hn::Load(df, uz + a);
      MF defer = LoadDefers(defers + a);
      const VI word = hn::Load(di, cell_word + a);
      const VI n = hn::And(word, hn::Set(di, 15));
      VI first, face;
      if (in_word) {
        first = hn::And(hn::ShiftRight<4>(word), hn::Set(di, 0xFFFF));
        face = hn::BitCast(di, hn::ShiftRight<20>(hn::BitCast(hn::RebindToUnsigned<DI32F>(), word)));
      } else {
        first = hn::ShiftRight<4>(word);
        face = hn::GatherIndex(di, items, first);
      }
      VF w[3];
      weights(face, x, y, z, w);
      const std::int32_t most = hn::GetLane(hn::MaxOfLanes(di, n));
      if (most > 1) {
        // Lanes with one listed face keep it; the others test in list order.
        MF found = hn::RebindMask(df, hn::Eq(n, ione));
        for (std::int32_t c = 0; c < most; ++c) {
          const VI cv = hn::Set(di, c);
          const MF live = hn::AndNot(hn::Or(found, defer), hn::RebindMask(df, hn::Lt(cv, n)));
          if (hn::AllFalse(df, live)) break;
          VI f = face;
          VF e[3] = {w[0], w[1], w[2]};
          if (c > 0) {
            f = hn::GatherIndex(di, items, hn::Add(first, hn::Min(cv, hn::Sub(n, ione))));
            weights(f, x, y, z, e);
          }
          const VF lo = hn::Min(hn::Min(e[0], e[1]), e[2]);
          const MF in = hn::Gt(lo, plane_margin);
          const MF clearly_out = hn::Lt(lo, hn::Neg(plane_margin));
          defer = hn::Or(defer, hn::And(live, hn::Not(hn::Or(in, clearly_out))));
          const MF take = hn::And(live, in);
          face = hn::IfThenElse(hn::RebindMask(di, take), f, face);
          for (int s = 0; s < 3; ++s) w[s] = hn::IfThenElse(take, e[s], w[s]);
          found = hn::Or(found, take);
        }
        defer = hn::Or(defer, hn::Not(found));
      }
      const VF sum = hn::Add(hn::Add(w[0], w[1]), w[2]);
      defer = hn::Or(defer, hn::Not(hn::Gt(sum, hn::Set(df, 1e-3f))));
      const VF inv_sum = hn::Div(one, hn::IfThenElse(defer, one, sum));
      const VF eps = hn::MulAdd(eps_w, inv_sum, eps_abs);
      for (int s = 0; s < 3; ++s) {
        const VF scaled = hn::Mul(hn::Mul(w[s], dd), inv_sum);
        const VF f = hn::Floor(scaled);
        const VF r = hn::Sub(scaled, f);
        defer = hn::Or(defer, hn::Or(hn::Lt(r, eps), hn::Gt(r, hn::Sub(one, eps))));
        hn::Store(hn::ConvertTo(di, hn::Min(hn::Max(f, zero), dd)), di, floors[s] + a);
      }
      hn::Store(hn::IfThenElseZero(hn::RebindMask(di, hn::Not(defer)), face), di, faces + a);
      store_defer(defer, a);
    }
    // Pass 3: each of the lattice triangle's 1 to 3 points p as |n x p|^2
    // and |p|^2, whose ratio is the squared sine of its angle from n (1 and
    // 0, an infinite one, where the point does not exist): no square root
    // or division, which the normalised chords took 6 of a vector.
    // The candidates of floors fl, and the lanes whose deficit names no
    // lattice triangle (to defer).
    const auto candidates = [&](const VI fl[3], VI q[3][3], hn::Mask<DI32F> valid[3])
                                __attribute__((always_inline)) {
      const VI deficit = hn::Sub(di_d, hn::Add(hn::Add(fl[0], fl[1]), fl[2]));
      const auto m0 = hn::Eq(deficit, izero), m1 = hn::Eq(deficit, ione), m2 = hn::Eq(deficit, itwo),
                 m3 = hn::Eq(deficit, hn::Set(di, 3)), mm = hn::Eq(deficit, hn::Set(di, -1));
      const auto multi = hn::Or(hn::Or(m1, m2), mm);
      // Candidate c is base + step e_c: deficit 0: fl (step 0); 1: fl +
      // e_c; 2: (fl + 1) - e_c; 3: fl + 1 (step 0); -1: fl - e_c.
      const auto up = hn::Or(m2, m3);
      const VI step = hn::IfThenElse(m1, ione, hn::IfThenElseZero(hn::Or(m2, mm), hn::Set(di, -1)));
      VI base[3];
      for (int s = 0; s < 3; ++s) base[s] = hn::Add(fl[s], hn::IfThenElseZero(up, ione));
      for (int c = 0; c < 3; ++c) {
        valid[c] = c == 0 ? hn::Eq(izero, izero) : multi;
        for (int s = 0; s < 3; ++s) {
          q[c][s] = s == c ? hn::Add(base[s], step) : base[s];
          valid[c] = hn::And(valid[c], hn::Gt(q[c][s], hn::Set(di, -1)));
        }
      }
      return hn::RebindMask(df, hn::Not(hn::Or(hn::Or(hn::Or(m0, m1), hn::Or(m2, m3)), mm)));
    };
    for (std::size_t a = 0; a < m; a += N) {
      const VF x = hn::Load(df, ux + a), y = hn::Load(df, uy + a), z = hn::Load(df, uz + a);
      const VI face = hn::Load(di, faces + a);
      VF corner[9];
      FaceValues<kPermute>(columns + 9, t.face_rows + kFaceCornerRows, face, corner);
      const VI fl[3] = {hn::Load(di, floors[0] + a), hn::Load(di, floors[1] + a), hn::Load(di, floors[2] + a)};
      VI q[3][3];
      hn::Mask<DI32F> valid[3];
      (void)candidates(fl, q, valid);  // pass 3b defers those lanes
      for (int c = 0; c < 3; ++c) {
        const VF q0 = hn::ConvertTo(df, q[c][0]), q1 = hn::ConvertTo(df, q[c][1]), q2 = hn::ConvertTo(df, q[c][2]);
        VF p[3];
        CornerSum(q0, q1, q2, corner, p);
        const VF vx = hn::MulSub(y, p[2], hn::Mul(z, p[1])), vy = hn::MulSub(z, p[0], hn::Mul(x, p[2])),
                 vz = hn::MulSub(x, p[1], hn::Mul(y, p[0]));
        const MF live = hn::RebindMask(df, valid[c]);
        const VF s2 = hn::MulAdd(vz, vz, hn::MulAdd(vy, vy, hn::Mul(vx, vx)));
        const VF l2 = hn::MulAdd(p[2], p[2], hn::MulAdd(p[1], p[1], hn::Mul(p[0], p[0])));
        hn::Store(hn::IfThenElse(live, s2, one), df, sines[c] + a);
        hn::Store(hn::IfThenElseZero(live, l2), df, lengths[c] + a);
      }
    }
    // Pass 3b: the nearest, where ClearlyNearer can tell. The candidates
    // again from the floors: a few integer operations, where keeping pass
    // 3's would take nine more stores and loads a vector.
    for (std::size_t a = 0; a < m; a += N) {
      const VI fl[3] = {hn::Load(di, floors[0] + a), hn::Load(di, floors[1] + a), hn::Load(di, floors[2] + a)};
      VI q[3][3];
      hn::Mask<DI32F> valid[3];
      MF defer = hn::Or(LoadDefers(defers + a), candidates(fl, q, valid));
      // Ratios compared by cross-multiplying: S_c L_b < S_b L_c.
      VF best_s = one, best_l = zero, second_s = one, second_l = zero;
      VI qb[3] = {izero, izero, izero};
      for (int c = 0; c < 3; ++c) {
        const VF s2 = hn::Load(df, sines[c] + a), l2 = hn::Load(df, lengths[c] + a);
        const MF better = hn::Lt(hn::Mul(s2, best_l), hn::Mul(best_s, l2));
        const MF better_second = hn::Lt(hn::Mul(s2, second_l), hn::Mul(second_s, l2));
        second_s = hn::IfThenElse(better, best_s, hn::IfThenElse(better_second, s2, second_s));
        second_l = hn::IfThenElse(better, best_l, hn::IfThenElse(better_second, l2, second_l));
        best_s = hn::IfThenElse(better, s2, best_s), best_l = hn::IfThenElse(better, l2, best_l);
        const auto bi = hn::RebindMask(di, better);
        for (int s = 0; s < 3; ++s) qb[s] = hn::IfThenElse(bi, q[c][s], qb[s]);
      }
      defer = hn::Or(defer, hn::Not(ClearlyNearerRatio(hn::Mul(best_s, second_l), hn::Mul(second_s, best_l),
                                                       hn::Mul(best_l, second_l), sine_delta, sine_rel)));
      for (int s = 0; s < 3; ++s) hn::Store(qb[s], di, floors[s] + a);
      store_defer(defer, a);
    }
    // Pass 4: the point's code (canonical_code).
    for (std::size_t a = 0; a < m; a += N) {
      const MF defer = LoadDefers(defers + a);
      const VI face = hn::Load(di, faces + a);
      const VI qb[3] = {hn::Load(di, floors[0] + a), hn::Load(di, floors[1] + a), hn::Load(di, floors[2] + a)};
      const auto keep = hn::RebindMask(di, hn::Not(defer));
      if constexpr (sizeof(Code) == 4) {
        if (dense) {
          // DenseTables' numbering of a face's interior point: first + f
          // interior + t (t + 1) / 2 + w2 - 1, t = w1 + w2 - 2 (at most
          // 2^31 in all, so no lane wraps); a point on the face's boundary
          // leaves as its raw code with bit 31 set, for the codec.
          const auto inside = hn::Not(hn::Or(hn::Or(hn::Eq(qb[0], izero), hn::Eq(qb[1], izero)), hn::Eq(qb[2], izero)));
          const VI tt = hn::Sub(hn::Add(qb[1], qb[2]), itwo);
          const VI rank = hn::Add(hn::ShiftRight<1>(hn::Mul(tt, hn::Add(tt, ione))), hn::Sub(qb[2], ione));
          const VI numbered = hn::Add(hn::Add(dense_first, hn::Mul(face, dense_interior)), rank);
          const int cb = static_cast<int>(t.coord_bits);
          const VI raw = hn::Or(hn::Or(hn::ShiftLeftSame(face, 2 * cb), hn::ShiftLeftSame(qb[0], cb)), qb[1]);
          const VI code = hn::IfThenElse(inside, numbered, hn::Or(raw, hn::Set(di, INT32_MIN)));
          hn::StoreU(hn::IfThenElseZero(keep, code), di, reinterpret_cast<std::int32_t*>(out + i + a));
          k = Defer(df, defer, i + a, deferred, k);
          continue;
        }
      }
      const auto z0 = hn::Eq(qb[0], izero), z1 = hn::Eq(qb[1], izero), z2 = hn::Eq(qb[2], izero);
      const VI zeros = hn::Add(hn::Add(hn::IfThenElseZero(z0, ione), hn::IfThenElseZero(z1, ione)),
                               hn::IfThenElseZero(z2, ione));
      const VI zero_slot = hn::IfThenElse(z0, izero, hn::IfThenElse(z1, ione, itwo));
      const VI live_slot = hn::IfThenElse(hn::Not(z0), izero, hn::IfThenElse(hn::Not(z1), ione, itwo));
      VI which = hn::IfThenElse(hn::Eq(zeros, ione), hn::Add(ione, zero_slot), izero);
      which = hn::IfThenElse(hn::Eq(zeros, itwo), hn::Add(hn::Set(di, 4), live_slot), which);
      which = hn::IfThenElseZero(keep, which);
      // A point inside its face is its own (entry 0 of face f is f | 1 << 26,
      // BarycentricTables::owners), and all 8 or 16 lanes are inside but for
      // about one vector in twenty at 24 bits: the gather (about 12 cycles on
      // Zen 3 even from L1) only for the others.
      const VI entry = hn::AllTrue(di, hn::Eq(which, izero))
                           ? hn::Or(face, hn::Set(di, 1 << 26))
                           : hn::GatherIndex(di, owners, hn::Add(hn::Mul(face, hn::Set(di, 7)), which));
      const VI owner = hn::And(entry, hn::Set(di, 0xFFFFFF));
      const VI p0 = hn::And(hn::ShiftRight<24>(entry), hn::Set(di, 3)),
               p1 = hn::And(hn::ShiftRight<26>(entry), hn::Set(di, 3));
      const auto pick = [&](VI slot) {
        return hn::IfThenElse(hn::Eq(slot, izero), qb[0], hn::IfThenElse(hn::Eq(slot, ione), qb[1], qb[2]));
      };
      const int cb = static_cast<int>(t.coord_bits);
      const VI weights_part = hn::Or(hn::ShiftLeftSame(pick(p0), cb), pick(p1));
      if constexpr (sizeof(Code) == 4) {
        const VI code = hn::Or(hn::ShiftLeftSame(owner, 2 * cb), weights_part);
        hn::StoreU(hn::IfThenElseZero(keep, code), di, reinterpret_cast<std::int32_t*>(out + i + a));
      } else {
        HWY_ALIGN std::int32_t hi[hn::MaxLanes(di)], lo[hn::MaxLanes(di)];
        hn::Store(hn::IfThenElseZero(keep, owner), di, hi), hn::Store(hn::IfThenElseZero(keep, weights_part), di, lo);
        for (std::size_t l = 0; l < N; ++l)
          out[i + a + l] = static_cast<std::uint64_t>(hi[l]) << (2 * cb) | static_cast<std::uint64_t>(lo[l]);
      }
      k = Defer(df, defer, i + a, deferred, k);
    }
    i += m;
  }
  for (; i < count; ++i) deferred[k++] = static_cast<std::uint32_t>(i);
  return k;
}

template <class Code>
HWY_INLINE std::size_t BarycentricEncodeFor(const BarycentricTables& t, const float* xyz, std::size_t count,
                                            Code* out, std::uint32_t* deferred) {
  if (HWY_TARGET <= HWY_AVX3 && t.faces <= 64) return BarycentricEncodeLoop<true>(t, xyz, count, out, deferred);
  return BarycentricEncodeLoop<false>(t, xyz, count, out, deferred);
}
std::size_t BarycentricEncode(const BarycentricTables& t, const float* xyz, std::size_t count, std::uint32_t* out,
                              std::uint32_t* deferred) {
  return BarycentricEncodeFor(t, xyz, count, out, deferred);
}
std::size_t BarycentricEncode64(const BarycentricTables& t, const float* xyz, std::size_t count, std::uint64_t* out,
                                std::uint32_t* deferred) {
  return BarycentricEncodeFor(t, xyz, count, out, deferred);
}

// The double kernel: the lanes the float filter defers, lattices too fine
// for it (d above kFloatFilterMaxD), and codes too wide for it. Code:
// std::uint32_t, or std::uint64_t for codes face << 2c | w0 << c | w1 wider
// than 32 bits (exact in double below 2^53).
template <class Code>
HWY_INLINE std::size_t BarycentricEncodeDoubleLoop(const BarycentricTables& t, const float* xyz, std::size_t count,
                                                   Code* out, std::uint32_t* deferred) {
  const D d;
  const std::size_t N = hn::Lanes(d);
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), nine = hn::Set(d, 9.0);
  const V dd = hn::Set(d, static_cast<double>(t.d));
  std::size_t k = 0, i = 0;
  for (; i + N <= count; i += N) {
    V x, y, z;
    M rare;
    LoadUnit(xyz + 3 * i, x, y, z, rare);
    // FIND_FACE: GridFaceLocator::find.
    const V cell = Cell(x, y, z, t.resolution);
    const V first = GatherU32(t.offsets, cell);
    const V n = hn::Sub(GatherU32(t.offsets, hn::Add(cell, one)), first);
    // A cell may list no face (the reference then scans them all): its lane
    // reads items[0], not its neighbour's list or past the end, and defers.
    rare = hn::Or(rare, hn::Eq(n, zero));
    V face = GatherU32(t.items, hn::IfThenElseZero(hn::Not(rare), first));
    const double most = hn::GetLane(hn::MaxOfLanes(d, n));
    if (most > 1) {
      M found = hn::Eq(n, one);
      for (double c = 0; c < most; ++c) {
        const V cv = hn::Set(d, c);
        const M live = hn::AndNot(found, hn::Lt(cv, n));
        if (hn::AllFalse(d, live)) break;
        const V f = GatherU32(t.items, hn::Add(first, hn::Min(cv, hn::Sub(n, one))));
        const V b = hn::Mul(f, nine);
        const M in = hn::And(hn::And(hn::Ge(Dot3(t.locate, b, x, y, z), zero),
                                     hn::Ge(Dot3(t.locate, hn::Add(b, hn::Set(d, 3.0)), x, y, z), zero)),
                             hn::Ge(Dot3(t.locate, hn::Add(b, hn::Set(d, 6.0)), x, y, z), zero));
        const M take = hn::And(live, in);
        face = hn::IfThenElse(take, f, face);
        found = hn::Or(found, take);
      }
      rare = hn::Or(rare, hn::Not(found));  // the full scan's fallback
    }
    // Weights, clamped at 0, and their floors.
    const V b = hn::Mul(face, nine);
    V w[3];
    for (int s = 0; s < 3; ++s) {
      const V v = Dot3(t.weights, hn::Add(b, hn::Set(d, 3.0 * s)), x, y, z);
      w[s] = hn::IfThenElse(hn::Lt(zero, v), v, zero);
    }
    const V sum = hn::Add(hn::Add(w[0], w[1]), w[2]);
    rare = hn::Or(rare, hn::Not(hn::Lt(zero, sum)));
    V fl[3];
    for (int s = 0; s < 3; ++s) fl[s] = hn::Min(hn::Max(hn::Floor(hn::Div(hn::Mul(w[s], dd), sum)), zero), dd);
    const V deficit = hn::Sub(dd, hn::Add(hn::Add(fl[0], fl[1]), fl[2]));
    const M d0 = hn::Eq(deficit, zero), d1 = hn::Eq(deficit, one), d2 = hn::Eq(deficit, hn::Set(d, 2.0)),
            d3 = hn::Eq(deficit, hn::Set(d, 3.0)), dm = hn::Eq(deficit, hn::Set(d, -1.0));
    rare = hn::Or(rare, hn::Not(hn::Or(hn::Or(hn::Or(d0, d1), hn::Or(d2, d3)), dm)));
    // The lattice triangle's points: deficit 0: fl; 1: fl + e_c; 2: fl + 1 -
    // e_c; 3: fl + 1; -1: fl - e_c (c = 0, 1, 2 in that order).
    const M multi = hn::Or(hn::Or(d1, d2), dm);
    V corner[9];  // canonical vertices v0, v1, v2 of the face
    for (int a = 0; a < 9; ++a) corner[a] = GatherD(t.corners, hn::Add(b, hn::Set(d, a)));
    V best = hn::Set(d, HUGE_VAL), q_best[3] = {zero, zero, zero};
    for (int c = 0; c < 3; ++c) {
      M valid = c == 0 ? hn::Not(hn::Lt(zero, zero)) : multi;
      V q[3];
      for (int s = 0; s < 3; ++s) {
        const double e = s == c ? 1.0 : 0.0;
        V delta = hn::IfThenElseZero(d3, one);
        delta = hn::IfThenElse(d1, hn::Set(d, e), delta);
        delta = hn::IfThenElse(d2, hn::Set(d, 1.0 - e), delta);
        delta = hn::IfThenElse(dm, hn::Set(d, -e), delta);
        q[s] = hn::Add(fl[s], delta);
        valid = hn::And(valid, hn::Ge(q[s], zero));
      }
      // barycentric_point: normalize((q0 v0 + q1 v1) + q2 v2).
      V p[3];
      for (int a = 0; a < 3; ++a)
        p[a] = hn::Add(hn::Add(hn::Mul(q[0], corner[a]), hn::Mul(q[1], corner[3 + a])), hn::Mul(q[2], corner[6 + a]));
      const V len = hn::Sqrt(hn::Add(hn::Add(hn::Mul(p[0], p[0]), hn::Mul(p[1], p[1])), hn::Mul(p[2], p[2])));
      const V inv = hn::Div(one, len);
      const V c2 = Chord2(x, y, z, hn::Mul(inv, p[0]), hn::Mul(inv, p[1]), hn::Mul(inv, p[2]));
      const M better = hn::And(valid, hn::Lt(c2, best));
      best = hn::IfThenElse(better, c2, best);
      for (int s = 0; s < 3; ++s) q_best[s] = hn::IfThenElse(better, q[s], q_best[s]);
    }
    rare = hn::Or(rare, hn::Eq(best, hn::Set(d, HUGE_VAL)));
    // canonical_code.
    const M z0 = hn::Eq(q_best[0], zero), z1 = hn::Eq(q_best[1], zero), z2 = hn::Eq(q_best[2], zero);
    const V zeros = hn::Add(hn::Add(hn::IfThenElseZero(z0, one), hn::IfThenElseZero(z1, one)),
                            hn::IfThenElseZero(z2, one));
    const V zero_slot = hn::IfThenElse(z0, zero, hn::IfThenElse(z1, one, hn::Set(d, 2.0)));
    const V live_slot = hn::IfThenElse(hn::Not(z0), zero, hn::IfThenElse(hn::Not(z1), one, hn::Set(d, 2.0)));
    V which = hn::IfThenElse(hn::Eq(zeros, one), hn::Add(one, zero_slot), zero);
    which = hn::IfThenElse(hn::Eq(zeros, hn::Set(d, 2.0)), hn::Add(hn::Set(d, 4.0), live_slot), which);
    which = hn::IfThenElseZero(hn::Not(rare), which);
    const V safe_face = hn::IfThenElseZero(hn::Not(rare), face);
    const V entry = GatherU32(t.owners, hn::Add(hn::Mul(safe_face, hn::Set(d, 7.0)), which));
    // entry = owner | p0 << 24 | p1 << 26, split exactly in double.
    const V hi = hn::Floor(hn::Mul(entry, hn::Set(d, 1.0 / 16777216.0)));
    const V owner = hn::Sub(entry, hn::Mul(hi, hn::Set(d, 16777216.0)));
    const V p1 = hn::Floor(hn::Mul(hi, hn::Set(d, 0.25)));
    const V p0 = hn::Sub(hi, hn::Mul(p1, hn::Set(d, 4.0)));
    const auto pick = [&](V slot) {
      return hn::IfThenElse(hn::Eq(slot, zero), q_best[0], hn::IfThenElse(hn::Eq(slot, one), q_best[1], q_best[2]));
    };
    const double scale = static_cast<double>(1u << t.coord_bits);
    V code = hn::Add(hn::Mul(hn::Add(hn::Mul(owner, hn::Set(d, scale)), pick(p0)), hn::Set(d, scale)), pick(p1));
    if (sizeof(Code) == 4 && t.dense_interior != 0) code = hn::Add(code, hn::Set(d, 2147483648.0));  // raw, marked
    StoreCodes(hn::IfThenElseZero(hn::Not(rare), code), out + i);
    k = Defer(d, rare, i, deferred, k);
  }
  for (; i < count; ++i) deferred[k++] = static_cast<std::uint32_t>(i);
  return k;
}

std::size_t BarycentricEncodeDouble(const BarycentricTables& t, const float* xyz, std::size_t count, std::uint32_t* out,
                                    std::uint32_t* deferred) {
  return BarycentricEncodeDoubleLoop(t, xyz, count, out, deferred);
}
std::size_t BarycentricEncodeDouble64(const BarycentricTables& t, const float* xyz, std::size_t count,
                                      std::uint64_t* out, std::uint32_t* deferred) {
  return BarycentricEncodeDoubleLoop(t, xyz, count, out, deferred);
}

// Stores x, y, z lanes interleaved (x0 y0 z0 x1 ...). On AVX-512 by two
// permutes per output vector (output float p is component p % 3 of lane
// p / 3), and, when `stream`, with non-temporal stores (xyz 64-byte aligned).
HWY_INLINE void StoreXyz(VF x, VF y, VF z, float* xyz, bool stream) {
#if HWY_TARGET <= HWY_AVX3
  alignas(64) static constexpr auto kIndex = [] {
    std::array<std::array<std::int32_t, 16>, 3> idx{};
    for (int o = 0; o < 3; ++o)
      for (int l = 0; l < 16; ++l) {
        const int p = 16 * o + l;
        idx[o][l] = p / 3 + (p % 3 == 1 ? 16 : 0);  // x or y (two-source), or z's lane
      }
    return idx;
  }();
  for (int o = 0; o < 3; ++o) {
    const __m512i idx = _mm512_load_si512(kIndex[o].data());
    const __mmask16 from_z = static_cast<__mmask16>(o == 0 ? 0x4924 : o == 1 ? 0x2492 : 0x9249);
    const __m512 v = _mm512_mask_permutexvar_ps(_mm512_permutex2var_ps(x.raw, idx, y.raw), from_z, idx, z.raw);
    if (stream) _mm512_stream_ps(xyz + 16 * o, v);
    else _mm512_storeu_ps(xyz + 16 * o, v);
  }
#else
  (void)stream;
  hn::StoreInterleaved3(x, y, z, DF32(), xyz);
#endif
}

// The float lattice point of each lane (CornerSum) and its p.p (1 where
// not `ok`): the first half of the float decode both barycentric decoders
// share (float_lattice_point in paper_simd.hpp is its scalar reference);
// DecodeLatticePoints does the rest.
HWY_INLINE void LatticePoint(VF w0, VF w1, VF w2, const VF corner[9], MF ok, VF p[3], VF& len2) {
  CornerSum(w0, w1, w2, corner, p);
  len2 = hn::IfThenElse(ok, hn::Add(hn::Add(hn::Mul(p[0], p[0]), hn::Mul(p[1], p[1])), hn::Mul(p[2], p[2])),
                        hn::Set(DF32(), 1.0f));
}

// Decodes `count` codes: point(i, p, len2) gives the lattice points of codes
// i .. i + N - 1 (LatticePoint) and which are valid; each is normalised as
// p * (1 / sqrt(p.p)), stored interleaved; invalid lanes (normalised by 1)
// and the last count % N codes are deferred, in index order.
// kTwoPasses: in blocks, two passes each, the points into a buffer, then
// their normalisation. In one pass, the square root and division (about 25
// cycles of latency) hold the reorder window up behind the next vector's
// loads and transposes; apart, the first pass has no long chain and the
// second is short enough for many to overlap. On Zen 3, barycentric decode
// at 1 M codes (bench/, OnTarget/Decode/barycentric, medians of three):
// AVX2 397 -> 437 M/s, SSE4 257 -> 289 against 0.3.0; the dense decoder,
// whose points take twice the work, lost a tenth to a fifth and stays in one
// pass, and so does AVX-512: on Zen 5 two passes took the 24-bit decode at
// 1 M codes from 738 to 658 M/s (means of four alternated runs).
// `stream` (and xyz 64-byte aligned): non-temporal stores, on AVX-512, of
// 256 normals at a time staged in L1 (3 KB), in a burst: on Zen 5, 10 M
// codes, `OnTarget/Decode/barycentric_covering34_24/AVX3` went from 560 to
// 582 M/s (means of eight alternated runs; best 596 to 642), where streaming
// each vector as it is made waits on its square root and division, and
// interleaving the previous stage's stores with the next one's arithmetic
// was slower than either (on AVX2, Zen 3, staging moved nothing beyond the
// noise).
template <bool kTwoPasses, class PointFn>
HWY_INLINE std::size_t DecodeLatticePoints(std::size_t count, float* xyz, std::uint32_t* deferred, bool stream,
                                           const PointFn& point) {
  const DF32 df;
  const std::size_t N = hn::Lanes(df);
  constexpr std::size_t kPass = 128;  // a multiple of every target's lanes; the buffer, 2 KB, stays in L1
  stream = stream && HWY_TARGET <= HWY_AVX3 && reinterpret_cast<std::uintptr_t>(xyz) % 64 == 0;
  HWY_ALIGN float buffer[4][kPass];
  const VF one = hn::Set(df, 1.0f);
  const auto store = [&](VF x, VF y, VF z, VF len2, float* out, bool nt = false) {
    const VF inv = hn::Div(one, hn::Sqrt(len2));
    StoreXyz(hn::Mul(x, inv), hn::Mul(y, inv), hn::Mul(z, inv), out, nt);
  };
  std::size_t k = 0, i = 0;
  for (; kTwoPasses && i + kPass <= count; i += kPass) {
    for (std::size_t b = 0; b < kPass; b += N) {
      VF p[3], len2;
      const MF ok = point(i + b, p, len2);
      for (int a = 0; a < 3; ++a) hn::Store(p[a], df, buffer[a] + b);
      hn::Store(len2, df, buffer[3] + b);
      if (HWY_UNLIKELY(!hn::AllTrue(df, ok))) k = Defer(df, hn::Not(ok), i + b, deferred, k);
    }
    for (std::size_t b = 0; b < kPass; b += N)
      store(hn::Load(df, buffer[0] + b), hn::Load(df, buffer[1] + b), hn::Load(df, buffer[2] + b),
            hn::Load(df, buffer[3] + b), xyz + 3 * (i + b), stream);
  }
#if HWY_TARGET <= HWY_AVX3
  if (stream) {
    constexpr std::size_t kStage = 256;
    HWY_ALIGN float stage[3 * kStage];
    for (; i + kStage <= count; i += kStage) {
      for (std::size_t b = 0; b < kStage; b += N) {
        VF p[3], len2;
        const MF ok = point(i + b, p, len2);
        store(p[0], p[1], p[2], len2, stage + 3 * b);
        if (HWY_UNLIKELY(!hn::AllTrue(df, ok))) k = Defer(df, hn::Not(ok), i + b, deferred, k);
      }
      for (std::size_t q = 0; q < 3 * kStage; q += 16) _mm512_stream_ps(xyz + 3 * i + q, _mm512_load_ps(stage + q));
    }
  }
#endif
  for (; i + N <= count; i += N) {
    VF p[3], len2;
    const MF ok = point(i, p, len2);
    store(p[0], p[1], p[2], len2, xyz + 3 * i, stream);
    if (HWY_UNLIKELY(!hn::AllTrue(df, ok))) k = Defer(df, hn::Not(ok), i, deferred, k);
  }
  if (stream) hwy::FlushStream();
  for (; i < count; ++i) deferred[k++] = static_cast<std::uint32_t>(i);
  return k;
}

// Barycentric decode, 16 lanes on AVX-512: BarycentricCodec::decode_valid
// (the same float operations in the same order) for valid codes; invalid
// ones are deferred. kPermute: faces by FaceValue's permutes (AVX-512, at
// most 64 faces), else by FaceValues (row loads or gathers); a template
// parameter, and the columns in locals, so that the loop has no branch and
// reloads nothing.
template <bool kPermute>
HWY_INLINE std::size_t BarycentricDecodeLoop(const BarycentricTables& t, const std::uint32_t* codes,
                                             std::size_t count, float* xyz, std::uint32_t* deferred, bool stream) {
  const DF32 df;
  const DI32F di;
  const int c = static_cast<int>(t.coord_bits);
  // Every quantity below fits a signed lane: the face field has at most
  // 32 - 2c <= 30 bits, i + j < 2^31.
  const VI mask = hn::Set(di, static_cast<std::int32_t>((1u << c) - 1)),
           faces = hn::Set(di, static_cast<std::int32_t>(std::min<std::uint32_t>(t.faces, INT32_MAX))),
           dd = hn::Set(di, static_cast<std::int32_t>(t.d)), past = hn::Set(di, static_cast<std::int32_t>(t.d + 1));
  const float* column[9];
  for (int q = 0; q < 9; ++q) column[q] = t.float_corners + std::size_t{t.column_stride} * q;
  constexpr bool kTwoPasses = HWY_TARGET > HWY_AVX3;
  return DecodeLatticePoints<kTwoPasses>(count, xyz, deferred, stream, [&](std::size_t i, VF p[3], VF& len2) {
    const VI code = hn::BitCast(di, hn::LoadU(hn::RebindToUnsigned<DF32>(), codes + i));
    const VI face = hn::BitCast(di, hn::ShiftRightSame(hn::BitCast(hn::RebindToUnsigned<DF32>(), code), 2 * c));
    const VI ci = hn::And(hn::ShiftRightSame(code, c), mask), cj = hn::And(code, mask);
    const auto valid = hn::And(hn::Lt(face, faces), hn::Lt(hn::Add(ci, cj), past));
    const VI safe = hn::IfThenElseZero(valid, face);
    const VF wi = hn::ConvertTo(df, ci), wj = hn::ConvertTo(df, cj),
             wk = hn::ConvertTo(df, hn::IfThenElseZero(valid, hn::Sub(hn::Sub(dd, ci), cj)));
    VF corner[9];
    FaceValues<kPermute>(column, t.face_rows + kFaceCornerRows, safe, corner);
    const MF ok = hn::RebindMask(df, valid);
    LatticePoint(wi, wj, wk, corner, ok, p, len2);
    return ok;
  });
}

std::size_t BarycentricDecode(const BarycentricTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                              std::uint32_t* deferred, bool stream) {
  if (HWY_TARGET <= HWY_AVX3 && t.faces <= 64)
    return BarycentricDecodeLoop<true>(t, codes, count, xyz, deferred, stream);
  return BarycentricDecodeLoop<false>(t, codes, count, xyz, deferred, stream);
}

// ---- dense barycentric decode ---------------------------------------------------

// floor(r / m) and r mod m for unsigned r below 2^32, 1 <= m < 2^30 and
// r / m < 2^21, given rf, r as a float: exact when r < 2^24, else
// correctly rounded (Highway's unsigned ConvertTo: on every target one
// rounding of the exact high half times 2^16 plus the low half, or the
// hardware's). The float quotient rf fl(1/fl(m)),
// rounded at most four times (r, m above 2^24, 1/m, the product), is
// within 4.001 2^-24 (r / m) < 1/2 of r / m (twice and 1/4 for the narrow
// kernel, r and m exact), so its floor is off by at most one, which one
// correction each way removes; r - q m wraps in 32-bit lanes, but its exact
// value, between -m and 2 m, fits a signed one.
HWY_INLINE VI DivideSmall(VI r, VF rf, VI m, VF inv_m, VI& rem) {
  const DI32F di;
  VI q = hn::ConvertTo(di, hn::Floor(hn::Mul(rf, inv_m)));
  rem = hn::Sub(r, hn::Mul(q, m));
  const VI one = hn::Set(di, 1), zero = hn::Zero(di);
  const auto low = hn::Lt(rem, zero), high = hn::Not(hn::Lt(rem, m));
  q = hn::Add(q, hn::IfThenElseZero(high, one));
  q = hn::Sub(q, hn::IfThenElseZero(low, one));
  rem = hn::Add(rem, hn::IfThenElseZero(low, m));
  rem = hn::Sub(rem, hn::IfThenElseZero(high, m));
  return q;
}

// dense_interior_unrank of each lane's rank (DenseTables::kernel): n =
// floor((sqrt(8 rank + 1) - 1) / 2) in float; then k - 1 = rank - n (n + 1)
// / 2 and j = n - (k - 1) + 1.
// Narrow (ranks below 2^21): the float floor is n exactly, with no
// correction. x = 8 rank + 1 < 2^24 is exact; with m = 2n + 1, m^2 <= x, so
// s = fl(sqrt(x)) >= m (rounding is monotonic and m is a float), and x <=
// (m + 2)^2 - 8 (x and odd squares are 1 mod 8), so sqrt(x) <= M - 4 / M
// for M = m + 2 <= 4097, a gap of more than 2^-11 below the float M, and s's
// rounding error is at most 2^-13 (s < 4096): s < M. s - 1 and the halving
// are exact, so (s - 1) / 2 lies in [n, n + 1). (The DenseDecode test
// decodes every rank of octahedron's first face at 24 bits, 2,092,035 of the
// 2^21, and fails with 2^-9 added to or taken from s.) Dropping the two
// corrections, two 32-bit multiplications among them, took the 24-bit
// decode of covering-130 on Zen 5 from 405 to 427 M/s (OnTarget AVX3, 10 M
// codes, means of six alternated runs).
// kWide (ranks below 2^29, for codes of up to 32 bits): 8 fl(rank) + 1 is
// rounded twice, the square root once, the subtraction once, so the
// estimate is within 1.5 2^-24 sqrt(2^32 + 1) < 0.01, its floor off by at
// most one, which one exact correction each way removes; n < 2^15 (n (n +
// 1) / 2 <= rank < 2^29) keeps the largest product, (n + 1)(n + 2), in a
// signed lane. On Zen 3 a
// gather from a 256 KB table of the pairs (covering-130 at 24 bits, which
// the table limited to 2^16 ranks) left the decode waiting on L2 a quarter
// of its time; with this and DivideSmall's single correction and single
// division, `OnTarget/Decode/dense_barycentric_covering130_24/AVX2` (bench/)
// went from 157 to 218 M/s (two passes, as BarycentricDecodeLoop on AVX2,
// moved nothing).
template <bool kWide>
HWY_INLINE void UnrankInterior(VI rank, VI& j, VI& k) {
  const DF32 df;
  const DI32F di;
  const VI one = hn::Set(di, 1);
  const VF arg = kWide ? hn::Add(hn::Mul(hn::ConvertTo(df, rank), hn::Set(df, 8.0f)), hn::Set(df, 1.0f))
                       : hn::ConvertTo(df, hn::Add(hn::ShiftLeft<3>(rank), one));
  const VF s = hn::Sqrt(arg);
  VI n = hn::Max(hn::ConvertTo(di, hn::Floor(hn::Mul(hn::Sub(s, hn::Set(df, 1.0f)), hn::Set(df, 0.5f)))), hn::Zero(di));
  const auto triangle = [&](VI m) { return hn::ShiftRight<1>(hn::Mul(m, hn::Add(m, one))); };
  if constexpr (kWide) {
    n = hn::Sub(n, hn::IfThenElseZero(hn::Gt(triangle(n), rank), one));
    n = hn::Add(n, hn::IfThenElseZero(hn::Not(hn::Gt(triangle(hn::Add(n, one)), rank)), one));
  }
  const VI k1 = hn::Sub(rank, triangle(n));
  j = hn::Add(hn::Sub(n, k1), one);
  k = hn::Add(k1, one);
}

// DenseBarycentricCodec::decode_valid lane by lane (records and weights as
// in paper_simd.hpp, then the barycentric float decode); invalid codes are
// deferred. kWide: 32-bit codes and ranks up to 2^29 (DenseTables::wide),
// at the cost of unsigned compares (Highway flips each side's sign bit
// below AVX-512), so that codes of 2^31 and above are invalid or face codes
// as they are, and of a rounded conversion of r and of the rank; the narrow
// kernel keeps 0.4.4's signed compares and exact conversions.
template <bool kWide>
HWY_NOINLINE std::size_t DenseDecodeLoop(const DenseTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                                         std::uint32_t* deferred, bool stream) {
  const DF32 df;
  const DI32F di;
  const hn::RebindToUnsigned<DI32F> du;
  const auto set = [&](std::uint32_t v) { return hn::Set(di, static_cast<std::int32_t>(v)); };
  const VI total = set(t.codes), v0 = set(t.vertices), ffc = set(t.first_face_code), dd = set(t.d),
           interior = set(t.interior), edge_len = set(t.d - 1), faces = set(t.faces),
           vertex_records = set(t.faces + t.edges);
  const VF inv_interior = hn::Set(df, 1.0f / static_cast<float>(t.interior)),
           inv_edge = hn::Set(df, 1.0f / static_cast<float>(std::max<std::uint32_t>(t.d - 1, 1)));
  const float* column[9];
  for (int q = 0; q < 9; ++q) column[q] = t.records + std::size_t{t.record_stride} * q;
  // Inlined by force: in a template the lambda has vague linkage, and gcc
  // 12 then kept it out of line (a call a vector, 12% slower on Zen 3).
  const auto point = [&](std::size_t i, VF p[3], VF& len2) __attribute__((always_inline)) {
    const VI raw = hn::BitCast(di, hn::LoadU(hn::RebindToUnsigned<DF32>(), codes + i));
    hn::Mask<DI32F> valid, is_vertex, is_face;
    VI code;
    // Invalid lanes are decoded as code 0 (a base vertex), and deferred.
    if constexpr (kWide) {
      const auto below = [&](VI a, VI b) { return hn::RebindMask(di, hn::Lt(hn::BitCast(du, a), hn::BitCast(du, b))); };
      valid = below(raw, total);
      code = hn::IfThenElseZero(valid, raw);
      is_vertex = below(code, v0), is_face = hn::Not(below(code, ffc));
    } else {  // codes below 2^24 < 2^31: signed compares
      valid = hn::And(hn::Not(hn::Lt(raw, hn::Zero(di))), hn::Lt(raw, total));
      code = hn::IfThenElseZero(valid, raw);
      is_vertex = hn::Lt(code, v0), is_face = hn::Not(hn::Lt(code, ffc));
    }
    // r as a float (DivideSmall): the wide kernel's r may pass 2^31.
    const auto to_float = [&](VI r) { return kWide ? hn::ConvertTo(df, hn::BitCast(du, r)) : hn::ConvertTo(df, r); };
    VI record;
    VF fa, fb, fc;
    if (hn::AllTrue(di, is_face)) {
      // Every lane a face's interior point (about seven vectors in eight at
      // 24 bits, where edges and vertices hold 0.8% of the codes): the
      // general path's selects all pick the face operands then, and cost
      // the loop a twentieth (Zen 5, covering-130 at 24 bits, OnTarget:
      // 386 -> 407 M/s, means of four alternated runs).
      const VI r = hn::Sub(code, ffc);
      VI rem, j, kk;
      record = DivideSmall(r, to_float(r), interior, inv_interior, rem);
      UnrankInterior<kWide>(rem, j, kk);
      fa = hn::ConvertTo(df, hn::Sub(hn::Sub(dd, j), kk)), fb = hn::ConvertTo(df, j), fc = hn::ConvertTo(df, kk);
    } else {
      const auto is_edge = hn::AndNot(is_vertex, hn::Not(is_face));
      // One division for both: a face code's face and rank (by the interior
      // count), an edge code's edge and t - 1 (by d - 1).
      const VI r = hn::IfThenElse(is_face, hn::Sub(code, ffc), hn::IfThenElseZero(is_edge, hn::Sub(code, v0)));
      VI rem;
      const VI q = DivideSmall(r, to_float(r), hn::IfThenElse(is_face, interior, edge_len),
                               hn::IfThenElse(hn::RebindMask(df, is_face), inv_interior, inv_edge), rem);
      record = hn::IfThenElse(is_face, q, hn::IfThenElse(is_vertex, hn::Add(vertex_records, code), hn::Add(faces, q)));
      VI j, kk;
      UnrankInterior<kWide>(hn::IfThenElseZero(is_face, rem), j, kk);
      const VI te = hn::Add(rem, hn::Set(di, 1));
      const VI wa = hn::IfThenElse(is_face, hn::Sub(hn::Sub(dd, j), kk), hn::IfThenElse(is_vertex, dd, hn::Sub(dd, te)));
      const VI wb = hn::IfThenElse(is_face, j, hn::IfThenElseZero(is_edge, te));
      const VI wc = hn::IfThenElseZero(is_face, kk);
      fa = hn::ConvertTo(df, wa), fb = hn::ConvertTo(df, wb), fc = hn::ConvertTo(df, wc);
    }
    VF corner[9];
#ifdef NORMPACK_ROW_LOADS
    LoadRows<kCornerRowShift>(t.corners4, record, corner);
    (void)column;
#else
    for (int q = 0; q < 9; ++q) corner[q] = hn::GatherIndex(df, column[q], record);
#endif
    const MF ok = hn::RebindMask(df, valid);
    LatticePoint(fa, fb, fc, corner, ok, p, len2);
    return ok;
  };
  return DecodeLatticePoints<false>(count, xyz, deferred, stream, point);
}

std::size_t DenseDecode(const DenseTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                        std::uint32_t* deferred, bool stream) {
  return t.wide ? DenseDecodeLoop<true>(t, codes, count, xyz, deferred, stream)
                : DenseDecodeLoop<false>(t, codes, count, xyz, deferred, stream);
}

// ---- dispatch helpers -----------------------------------------------------------

std::int64_t Target() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace normpack::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace normpack::simd {

HWY_EXPORT(SubdivisionEncode);
HWY_EXPORT(BarycentricEncode);
HWY_EXPORT(BarycentricEncode64);
HWY_EXPORT(SubdivisionDecodeWide);
HWY_EXPORT(BarycentricEncodeDouble);
HWY_EXPORT(BarycentricEncodeDouble64);
HWY_EXPORT(BarycentricDecode);
HWY_EXPORT(DenseDecode);
HWY_EXPORT(Target);

std::size_t subdivision_encode(const SubdivisionTables& t, const float* xyz, std::size_t count, std::uint32_t* out,
                               std::uint32_t* deferred) {
  return HWY_DYNAMIC_DISPATCH(SubdivisionEncode)(t, xyz, count, out, deferred);
}
// The float filter where it applies, then what it leaves (1.6% at 24 bits,
// a quarter at 32) through the double kernel, which gives the reference's
// codes, before the scalar reference sees the few it leaves in turn (none
// of 67 M random normals at 24 bits): the double kernel takes a lane in
// about a third of the reference's time, padding included.
template <class Code, class Filter, class Exact>
std::size_t FilterThenDouble(const BarycentricTables& t, const float* xyz, std::size_t count, Code* out,
                             std::uint32_t* deferred, Filter* filter, Exact* exact) {
  if (!(t.columns && t.d <= kFloatFilterMaxD)) return exact(t, xyz, count, out, deferred);
  const std::size_t k = filter(t, xyz, count, out, deferred);
  if (k == 0) return 0;
  return rerun_deferred(xyz, out, deferred, k, [&](const float* in, std::size_t n, Code* o, std::uint32_t* again) {
    return exact(t, in, n, o, again);
  });
}
std::size_t barycentric_encode(const BarycentricTables& t, const float* xyz, std::size_t count, std::uint32_t* out,
                               std::uint32_t* deferred) {
  return FilterThenDouble(t, xyz, count, out, deferred, &HWY_DYNAMIC_DISPATCH(BarycentricEncode),
                          &HWY_DYNAMIC_DISPATCH(BarycentricEncodeDouble));
}
std::size_t barycentric_encode64(const BarycentricTables& t, const float* xyz, std::size_t count, std::uint64_t* out,
                                 std::uint32_t* deferred) {
  return FilterThenDouble(t, xyz, count, out, deferred, &HWY_DYNAMIC_DISPATCH(BarycentricEncode64),
                          &HWY_DYNAMIC_DISPATCH(BarycentricEncodeDouble64));
}
// SubdivisionDecodeWide where it applies, then one load and one store per
// code: the padded table entry (16 bytes) is copied whole, its pad
// overwritten by the next normal's x; only the last normal copies 12 bytes,
// so nothing beyond xyz[3 count] is written. Bound by memory, not
// arithmetic.
// kNanInvalid: an entry whose x is NaN is deferred as well (its copy is
// left for the caller to overwrite).
template <bool kNanInvalid>
std::size_t LookupDecode(const float* table, std::uint32_t size, const std::uint32_t* codes, std::size_t count,
                         float* xyz, std::uint32_t* deferred, bool stream) {
  if (count == 0) return 0;
  const std::size_t wide =
      HWY_DYNAMIC_DISPATCH(SubdivisionDecodeWide)(table, size, codes, count, xyz, deferred, stream, kNanInvalid);
  std::size_t k = wide & 0xFFFFFFFFu;
  // Table entries are fetched a distance ahead: at 16 bits the table (1 MB)
  // misses L1 and L2 on random codes, and a miss waited for costs more than
  // the copy.
  constexpr std::size_t kAhead = 128;
  const auto copy = [&](std::size_t i, std::size_t bytes) {
    const std::uint32_t c = codes[i];
    float e[4];
    if (c < size) std::memcpy(e, table + 3 * std::size_t{c}, sizeof e);
    if (c < size && !(kNanInvalid && std::isnan(e[0]))) std::memcpy(xyz + 3 * i, e, bytes);
    else deferred[k++] = static_cast<std::uint32_t>(i);
  };
  for (std::size_t i = wide >> 32; i + 1 < count; ++i) {
    if (i + kAhead < count && codes[i + kAhead] < size) hwy::Prefetch(table + 3 * std::size_t{codes[i + kAhead]});
    copy(i, 4 * sizeof(float));
  }
  if (wide >> 32 != count) copy(count - 1, 3 * sizeof(float));
  return k;
}
std::size_t lookup_decode(const float* table, std::uint32_t size, const std::uint32_t* codes, std::size_t count,
                          float* xyz, std::uint32_t* deferred, bool stream, bool nan_invalid) {
  return nan_invalid ? LookupDecode<true>(table, size, codes, count, xyz, deferred, stream)
                     : LookupDecode<false>(table, size, codes, count, xyz, deferred, stream);
}
std::size_t barycentric_decode(const BarycentricTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                               std::uint32_t* deferred, bool stream) {
  return HWY_DYNAMIC_DISPATCH(BarycentricDecode)(t, codes, count, xyz, deferred, stream);
}

std::size_t dense_decode(const DenseTables& t, const std::uint32_t* codes, std::size_t count, float* xyz,
                         std::uint32_t* deferred, bool stream) {
  if (!t.kernel) {
    for (std::size_t i = 0; i < count; ++i) deferred[i] = static_cast<std::uint32_t>(i);
    return count;
  }
  return HWY_DYNAMIC_DISPATCH(DenseDecode)(t, codes, count, xyz, deferred, stream);
}

std::vector<std::int64_t> compiled_targets() { return hwy::SupportedAndGeneratedTargets(); }
std::string target_name(std::int64_t target) { return hwy::TargetName(target); }
void force_target(std::int64_t target) { hwy::SetSupportedTargetsForTest(target); }
std::string current_target_name() { return hwy::TargetName(HWY_DYNAMIC_DISPATCH(Target)()); }

}  // namespace normpack::simd
#endif  // HWY_ONCE
