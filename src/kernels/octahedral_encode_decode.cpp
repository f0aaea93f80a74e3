// The octahedral encode and decode (octahedral_encode_decode.hpp for the
// contract), compiled once per target (foreach_target.h) and dispatched to
// the best the CPU runs.
//
// Scalar references (codecs/comparison/): encode, octahedral::project
// (octahedral_map.hpp) of the unit_direction, then OctahedralCodec::encode_unit
// (octahedral_codec.cpp: each coordinate rounded, OctahedralCodec::snorm) or
// OctahedralPreciseCodec::encode_unit (octahedral_precise_codec.cpp: the
// nearest of the four grid points around it); decode, Grid::is_valid and
// Grid::direction (octahedral_map.hpp), then to_float3.
//
// Kernels, after FoldGrid (Grid::direction's fold, shared): the encoders'
// float filter, their double kernel (the reference's operations in its
// order) for what the filter defers, and the decode.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/octahedral_encode_decode.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "kernels/block_loops.hpp"
#include "kernels/octahedral_encode_decode.hpp"
// Per target, like this file: what the kernel families share.
#include "kernels/simd_primitives-inl.h"

HWY_BEFORE_NAMESPACE();
namespace normpack::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Grid::direction's fold of grid points (x, y), exact in any integer-valued
// lanes (int32 or double): z = s - |x| - |y|, and where z < 0 the outer
// triangles fold back, x -= sign(x) (-z) with x >= 0 counting as +, and so
// y. Returns z.
template <class Vec>
HWY_INLINE Vec FoldGrid(Vec s, Vec& x, Vec& y) {
  const Vec zero = hn::Zero(hn::DFromV<Vec>());
  const Vec z = hn::Sub(hn::Sub(s, hn::Abs(x)), hn::Abs(y));
  const auto fold = hn::Lt(z, zero);
  x = hn::IfThenElse(fold, hn::IfThenElse(hn::Lt(x, zero), hn::Sub(x, z), hn::Add(x, z)), x);
  y = hn::IfThenElse(fold, hn::IfThenElse(hn::Lt(y, zero), hn::Sub(y, z), hn::Add(y, z)), y);
  return z;
}

// The octahedral encoders (octahedral_map.hpp's project, then each method's
// encode_unit) as a float filter, every decision the reference's or deferred.
//
// The grid coordinate a = s fx (and s fy) from the raw float triple: the
// projection is scale-free, so no unit vector is needed. With l the float
// L1 norm (2 roundings), fl(1 / l) (one more) and the product (one), x / l1
// is within 4.001u of the exact x / l1 relatively (or 2^-150 absolutely,
// where the product underflows), so within 4.001u; the
// folded 1 - |y| within 5.002u (one more rounding, of a value <= 1); times
// s and rounded, a is within 6.01 u s of the exact s fx. The reference's
// double value is within 1e-14 s of it, and a - floor(a) is exact but for
// -1 < a < 0, where it rounds once (u). So eps = 8 u s, and:
// - octahedral rounds half away from zero: a lane is kept unless a lies
//   within eps of a half-integer, and then a's nearest integer is the code;
// - octahedral-precise floors: kept unless a lies within eps of an integer;
//   then of the four neighbours (the fold in integers, exact; each
//   normalised in float, 8u a component, as is the input) the nearest by
//   squared chord, kept where ClearlyNearer separates it from the second
//   with delta = 32u (the difference vector 16u + 2u a component, times
//   sqrt 3). The reference's largest dot product picks the smallest chord
//   (for unit vectors 2 - 2 dot), within its 1e-15, which the margin covers.
// Lanes with no direction, or magnitudes outside [2^-40, 2^40] (where the
// L1 sum and its reciprocal, and precise's NormalizeF squares, could
// overflow or lose precision), are deferred.
template <bool kPrecise>
HWY_INLINE std::size_t OctahedralEncodeLoop(unsigned k, const float* xyz, std::size_t count, std::uint32_t* out,
                                            std::uint32_t* deferred) {
  const DF32 df;
  const DI32F di;
  const std::size_t N = hn::Lanes(df);
  const std::int32_t s_int = (std::int32_t{1} << (k - 1)) - 1;
  const VF s = hn::Set(df, static_cast<float>(s_int)), eps = hn::Set(df, 8 * kUnitRoundoff * static_cast<float>(s_int));
  const VF one = hn::Set(df, 1.0f), zero = hn::Zero(df), half = hn::Set(df, 0.5f);
  const VI mask = hn::Set(di, static_cast<std::int32_t>((std::uint32_t{1} << k) - 1)), si = hn::Set(di, s_int);
  const int shift = static_cast<int>(k);
  std::size_t kept = 0, i = 0;
  for (; i + N <= count; i += N) {
    VF x, y, z;
    hn::LoadInterleaved3(df, xyz + 3 * i, x, y, z);
    const MF finite = hn::And(hn::And(hn::IsFinite(x), hn::IsFinite(y)), hn::IsFinite(z));
    const VF m = hn::Max(hn::Max(hn::Abs(x), hn::Abs(y)), hn::Abs(z));
    MF defer = hn::Not(hn::And(finite, hn::And(hn::Ge(m, hn::Set(df, 0x1p-40f)), hn::Le(m, hn::Set(df, 0x1p40f)))));
    x = hn::IfThenElse(defer, one, x), y = hn::IfThenElseZero(hn::Not(defer), y),
    z = hn::IfThenElseZero(hn::Not(defer), z);
    const VF inv = hn::Div(one, hn::Add(hn::Add(hn::Abs(x), hn::Abs(y)), hn::Abs(z)));
    const VF px = hn::Mul(x, inv), py = hn::Mul(y, inv);
    // project: the lower hemisphere (z < 0; -0 is upper, as in the
    // reference) folds, with the sign of x >= 0 (so -0 counts as +).
    const MF lower = hn::Lt(z, zero);
    const VF sx = hn::IfThenElse(hn::Ge(x, zero), one, hn::Neg(one)), sy = hn::IfThenElse(hn::Ge(y, zero), one, hn::Neg(one));
    const VF fx = hn::IfThenElse(lower, hn::Mul(hn::Sub(one, hn::Abs(py)), sx), px);
    const VF fy = hn::IfThenElse(lower, hn::Mul(hn::Sub(one, hn::Abs(px)), sy), py);
    const VF ax = hn::Mul(fx, s), ay = hn::Mul(fy, s);
    const VF flx = hn::Floor(ax), fly = hn::Floor(ay);
    const VF rx = hn::Sub(ax, flx), ry = hn::Sub(ay, fly);
    VI cx, cy;
    if constexpr (!kPrecise) {
      defer = hn::Or(defer, hn::Or(hn::Lt(hn::Abs(hn::Sub(rx, half)), eps), hn::Lt(hn::Abs(hn::Sub(ry, half)), eps)));
      cx = hn::ConvertTo(di, hn::Round(ax)), cy = hn::ConvertTo(di, hn::Round(ay));
    } else {
      const VF near1 = hn::Sub(one, eps);
      defer = hn::Or(defer, hn::Or(hn::Or(hn::Lt(rx, eps), hn::Gt(rx, near1)), hn::Or(hn::Lt(ry, eps), hn::Gt(ry, near1))));
      const VF lo = hn::Neg(s);
      const VI x0 = hn::ConvertTo(di, hn::Min(hn::Max(flx, lo), s)), y0 = hn::ConvertTo(di, hn::Min(hn::Max(fly, lo), s));
      NormalizeF(x, y, z);
      VF best = hn::Set(df, 1e30f), second = best;
      cx = x0, cy = y0;
      for (int c = 0; c < 4; ++c) {
        const VI gx = hn::Min(hn::Add(x0, hn::Set(di, c & 1)), si), gy = hn::Min(hn::Add(y0, hn::Set(di, c >> 1)), si);
        VI ux = gx, uy = gy;
        const VI gz = FoldGrid(si, ux, uy);
        VF vx = hn::ConvertTo(df, ux), vy = hn::ConvertTo(df, uy), vz = hn::ConvertTo(df, gz);
        NormalizeF(vx, vy, vz);
        const VF d2 = Chord2F(x, y, z, vx, vy, vz);
        const MF better = hn::Lt(d2, best);
        second = hn::IfThenElse(better, best, hn::Min(d2, second));
        best = hn::IfThenElse(better, d2, best);
        const auto take = hn::RebindMask(di, better);
        cx = hn::IfThenElse(take, gx, cx), cy = hn::IfThenElse(take, gy, cy);
      }
      defer = hn::Or(defer, hn::Not(ClearlyNearer(best, second, 32 * kUnitRoundoff)));
    }
    // Grid::pack.
    const VI code = hn::Or(hn::And(cx, mask), hn::ShiftLeftSame(hn::And(cy, mask), shift));
    hn::StoreU(hn::IfThenElseZero(hn::RebindMask(di, hn::Not(defer)), code), di, reinterpret_cast<std::int32_t*>(out + i));
    kept = Defer(df, defer, i, deferred, kept);
  }
  for (; i < count; ++i) deferred[kept++] = static_cast<std::uint32_t>(i);
  return kept;
}

std::size_t OctahedralEncode(unsigned k, bool precise, const float* xyz, std::size_t count, std::uint32_t* out,
                             std::uint32_t* deferred) {
  if (precise) return OctahedralEncodeLoop<true>(k, xyz, count, out, deferred);
  return OctahedralEncodeLoop<false>(k, xyz, count, out, deferred);
}

// The same encoders in double, for the lanes the float filter defers:
// unit_direction (LoadUnit), project, then each method's encode_unit, every
// operation the reference's in its order (integers carried as exact doubles),
// so the codes are the reference's; only lanes with no direction are
// deferred again.
template <bool kPrecise>
HWY_INLINE std::size_t OctahedralEncodeDoubleLoop(unsigned k, const float* xyz, std::size_t count,
                                                  std::uint32_t* out, std::uint32_t* deferred) {
  const D d;
  const hn::Rebind<std::int32_t, D> di;
  const std::size_t N = hn::Lanes(d);
  const std::int32_t s_int = (std::int32_t{1} << (k - 1)) - 1;
  const V s = hn::Set(d, static_cast<double>(s_int)), one = hn::Set(d, 1.0), zero = hn::Zero(d);
  const V minus_one = hn::Neg(one), half = hn::Set(d, 0.5), minus_half = hn::Neg(half);
  const auto sign = [&](V v) { return hn::IfThenElse(hn::Ge(v, zero), one, minus_one); };
  const auto mask = hn::Set(di, static_cast<std::int32_t>((std::uint32_t{1} << k) - 1));
  const int shift = static_cast<int>(k);
  std::size_t kept = 0, i = 0;
  for (; i + N <= count; i += N) {
    V x, y, z;
    M bad;
    LoadUnit(xyz + 3 * i, x, y, z, bad);
    // octahedral::project.
    const V l1 = hn::Add(hn::Add(hn::Abs(x), hn::Abs(y)), hn::Abs(z));
    const V px = hn::Div(x, l1), py = hn::Div(y, l1);
    const M upper = hn::Ge(z, zero);
    const V fx = hn::IfThenElse(upper, px, hn::Mul(hn::Sub(one, hn::Abs(py)), sign(px)));
    const V fy = hn::IfThenElse(upper, py, hn::Mul(hn::Sub(one, hn::Abs(px)), sign(py)));
    V cx, cy;
    if constexpr (!kPrecise) {
      // OctahedralCodec::snorm: clamp, v s + 0.5 with v's sign, truncate.
      const auto snorm = [&](V v) {
        v = hn::Min(hn::Max(v, minus_one), one);
        return hn::Trunc(hn::Add(hn::Mul(v, s), hn::IfThenElse(hn::Ge(v, zero), half, minus_half)));
      };
      cx = snorm(fx), cy = snorm(fy);
    } else {
      const V lo = hn::Neg(s);
      const V x0 = hn::Min(hn::Max(hn::Floor(hn::Mul(fx, s)), lo), s), y0 = hn::Min(hn::Max(hn::Floor(hn::Mul(fy, s)), lo), s);
      V best = hn::Set(d, -2.0);
      cx = x0, cy = y0;
      for (int c = 0; c < 4; ++c) {
        const V gx = hn::Min(hn::Add(x0, hn::Set(d, c & 1)), s), gy = hn::Min(hn::Add(y0, hn::Set(d, c >> 1)), s);
        // Grid::direction: the fold, then normalized.
        V ux = gx, uy = gy;
        const V gz = FoldGrid(s, ux, uy);
        const V inv = hn::Div(one, hn::Sqrt(hn::Add(hn::Add(hn::Mul(ux, ux), hn::Mul(uy, uy)), hn::Mul(gz, gz))));
        const V dot = hn::Add(hn::Add(hn::Mul(x, hn::Mul(inv, ux)), hn::Mul(y, hn::Mul(inv, uy))), hn::Mul(z, hn::Mul(inv, gz)));
        const M better = hn::Gt(dot, best);
        best = hn::IfThenElse(better, dot, best);
        cx = hn::IfThenElse(better, gx, cx), cy = hn::IfThenElse(better, gy, cy);
      }
    }
    // Grid::pack.
    const auto code = hn::Or(hn::And(hn::DemoteTo(di, cx), mask), hn::ShiftLeftSame(hn::And(hn::DemoteTo(di, cy), mask), shift));
    hn::StoreU(code, di, reinterpret_cast<std::int32_t*>(out + i));
    kept = Defer(d, bad, i, deferred, kept);
  }
  for (; i < count; ++i) deferred[kept++] = static_cast<std::uint32_t>(i);
  return kept;
}

std::size_t OctahedralEncodeDouble(unsigned k, bool precise, const float* xyz, std::size_t count, std::uint32_t* out,
                                   std::uint32_t* deferred) {
  if (precise) return OctahedralEncodeDoubleLoop<true>(k, xyz, count, out, deferred);
  return OctahedralEncodeDoubleLoop<false>(k, xyz, count, out, deferred);
}

// Grid::is_valid and Grid::direction, then to_float3, lane by lane: the
// fields sign-extended, the fold in integers, and in double the sum of
// squares (exact: three squares of integers below 2^15), sqrt, 1 / it and the three
// products, each rounded as the reference rounds it, then to float.
std::size_t OctahedralDecode(unsigned k, const std::uint32_t* codes, std::size_t count, float* xyz,
                             std::uint32_t* deferred) {
  const D d;
  const hn::Rebind<std::int32_t, D> di;
  const hn::Rebind<std::uint32_t, D> du;
  const DF df;
  const std::size_t N = hn::Lanes(d);
  const std::int32_t s_int = (std::int32_t{1} << (k - 1)) - 1;
  const auto si = hn::Set(di, s_int), lo = hn::Set(di, -s_int);
  const auto one = hn::Set(d, 1.0);
  const int up = 32 - static_cast<int>(k), top = 32 - 2 * static_cast<int>(k);
  std::size_t kept = 0, i = 0;
  for (; i + N <= count; i += N) {
    const auto raw = hn::LoadU(du, codes + i);
    const auto code = hn::BitCast(di, raw);
    auto x = hn::ShiftRightSame(hn::ShiftLeftSame(code, up), up);
    auto y = hn::ShiftRightSame(hn::ShiftLeftSame(code, top), up);
    auto valid = hn::And(hn::Not(hn::Lt(x, lo)), hn::Not(hn::Lt(y, lo)));
    if (top > 0)
      valid = hn::And(valid, hn::RebindMask(di, hn::Eq(hn::ShiftRightSame(raw, 2 * static_cast<int>(k)), hn::Zero(du))));
    const auto z = FoldGrid(si, x, y);
    const auto X = hn::PromoteTo(d, x), Y = hn::PromoteTo(d, y), Z = hn::PromoteTo(d, z);
    const auto inv = hn::Div(one, hn::Sqrt(hn::Add(hn::Add(hn::Mul(X, X), hn::Mul(Y, Y)), hn::Mul(Z, Z))));
    hn::StoreInterleaved3(hn::DemoteTo(df, hn::Mul(inv, X)), hn::DemoteTo(df, hn::Mul(inv, Y)),
                          hn::DemoteTo(df, hn::Mul(inv, Z)), df, xyz + 3 * i);
    kept = Defer(di, hn::Not(valid), i, deferred, kept);
  }
  for (; i < count; ++i) deferred[kept++] = static_cast<std::uint32_t>(i);
  return kept;
}

}  // namespace HWY_NAMESPACE
}  // namespace normpack::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace normpack::simd {

HWY_EXPORT(OctahedralEncode);
HWY_EXPORT(OctahedralEncodeDouble);
HWY_EXPORT(OctahedralDecode);

std::size_t octahedral_encode(unsigned k, bool precise, const float* xyz, std::size_t count, std::uint32_t* out,
                              std::uint32_t* deferred) {
  const std::size_t kept = HWY_DYNAMIC_DISPATCH(OctahedralEncode)(k, precise, xyz, count, out, deferred);
  if (kept < 16) return kept;  // a second pass costs more than a few scalar ones
  // What the float filter leaves (6% of random lanes at 32 bits, 20% for
  // precise) goes through the double kernel before the scalar reference.
  return rerun_deferred(xyz, out, deferred, kept, [&](const float* in, std::size_t n, std::uint32_t* o, std::uint32_t* again) {
    return HWY_DYNAMIC_DISPATCH(OctahedralEncodeDouble)(k, precise, in, n, o, again);
  });
}
std::size_t octahedral_encode_float(unsigned k, bool precise, const float* xyz, std::size_t count,
                                    std::uint32_t* out, std::uint32_t* deferred) {
  return HWY_DYNAMIC_DISPATCH(OctahedralEncode)(k, precise, xyz, count, out, deferred);
}
std::size_t octahedral_encode_double(unsigned k, bool precise, const float* xyz, std::size_t count,
                                     std::uint32_t* out, std::uint32_t* deferred) {
  return HWY_DYNAMIC_DISPATCH(OctahedralEncodeDouble)(k, precise, xyz, count, out, deferred);
}
std::size_t octahedral_decode(unsigned k, const std::uint32_t* codes, std::size_t count, float* xyz,
                              std::uint32_t* deferred) {
  return HWY_DYNAMIC_DISPATCH(OctahedralDecode)(k, codes, count, xyz, deferred);
}

}  // namespace normpack::simd
#endif  // HWY_ONCE
