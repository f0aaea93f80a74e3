// The barycentric encode (barycentric_encode.hpp for the contract,
// barycentric_tables.hpp for the tables), compiled once per target
// (foreach_target.h) and dispatched to the best the CPU runs.
//
// Scalar reference: BarycentricCodec::encode_unit
// (codecs/paper/barycentric_codec.cpp) after unit_direction: FIND_FACE by
// the cube-map grid (GridFaceLocator::find, codecs/common/find_face.hpp,
// CubeGrid::cell), the face's weights clamped at 0 and their floors, the
// nearest of the lattice triangle's 1 to 3 points by chord, and
// canonical_code; the dense codec numbers the result (its encode_unit,
// dense_barycentric_codec.cpp).
//
// Kernels, in this order:
// - the double kernel, every lane the reference's operations in its order
//   (integers carried as exact doubles, so that one mask type serves
//   everything), for the lanes the float filter defers and for the
//   lattices and codes it does not take;
// - the float filter, decisions in single precision, each kept only where
//   a proven error bound shows the reference decides the same
//   (simd_primitives-inl.h), the rest deferred to the double kernel.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/barycentric_encode.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <cmath>
#include <hwy/highway.h>

#include "kernels/barycentric_encode.hpp"
#include "kernels/block_loops.hpp"
// Per target, like this file: what the kernel families share.
#include "kernels/simd_primitives-inl.h"

HWY_BEFORE_NAMESPACE();
namespace normpack::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// ---- helpers of the double kernel -------------------------------------------------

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

HWY_INLINE V Dot3(const double* table, V base, V x, V y, V z) {
  const D d;
  const V ex = GatherD(table, base), ey = GatherD(table, hn::Add(base, hn::Set(d, 1.0))),
          ez = GatherD(table, hn::Add(base, hn::Set(d, 2.0)));
  return hn::Add(hn::Add(hn::Mul(ex, x), hn::Mul(ey, y)), hn::Mul(ez, z));
}

// ---- the double kernel -----------------------------------------------------------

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

// ---- the float filter ------------------------------------------------------------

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
//   defers. (One division a vector, not one a weight: the divider is the
//   slowest unit.)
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
  // one vector's; a pass's body is short enough for vectors to overlap
  // (much faster than one loop, and each split below paid a few percent
  // more: docs/performance.md). What did not pay: the gather of cell words
  // in a pass of its own, the floors apart from FIND_FACE, and the cells
  // listing several faces tested in vectors of their own lanes (slower;
  // skipping that test altogether would gain little).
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
      // about one vector in twenty at 24 bits: the gather (slow even from
      // L1) only for the others.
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

}  // namespace HWY_NAMESPACE
}  // namespace normpack::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace normpack::simd {

HWY_EXPORT(BarycentricEncode);
HWY_EXPORT(BarycentricEncode64);
HWY_EXPORT(BarycentricEncodeDouble);
HWY_EXPORT(BarycentricEncodeDouble64);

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

}  // namespace normpack::simd
#endif  // HWY_ONCE
