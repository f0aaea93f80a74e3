// The table lookup decode (lookup_decode.hpp for the contract and the
// table's layout), compiled once per target (foreach_target.h) and
// dispatched to the best the CPU runs.
//
// Scalar reference: entry `code` of the table, x, y, z (lookup_table), which
// the codec fills from its own directions or its own decode, so that a copy
// of the entry is decode_valid's floats bit for bit. The reference's check
// of the code is `code < size` (and, for a table with holes, an x that is
// not NaN); a code failing it goes to the codec (decode_blocks).
//
// Kernels: LookupDecodeWide, per target (AVX-512 always, AVX2 when
// streaming): whole vectors of entries packed into contiguous floats; then,
// once for every target, LookupDecode's copy loop, one 16-byte copy an
// entry, for the rest.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/lookup_decode.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <cmath>
#include <cstring>
#include <hwy/cache_control.h>
#include <hwy/highway.h>

#include "kernels/lookup_decode.hpp"
// Per target, like this file: what the kernel families share.
#include "kernels/simd_primitives-inl.h"

HWY_BEFORE_NAMESPACE();
namespace normpack::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// On AVX-512, 16 codes at a time: their 16-byte table
// entries loaded four to a register, packed by three two-source permutes
// into 48 contiguous floats, written by three full stores (instead of 16
// overlapping ones); on AVX2 the same with 8 codes and 24 floats, when
// streaming. A vector holding an invalid code (past the table, or a NaN x
// where nan_invalid) is deferred whole, to the codec's reference
// (decode_blocks); the rest, and other targets, go to LookupDecode's copy
// loop. Whole vectors deferred cost little where invalid codes are rare;
// codes at random in a 16-bit barycentric space, half of them unused,
// would send nearly every vector to the reference (correct, slower).
std::size_t LookupDecodeWide(const float* table, std::uint32_t size, const std::uint32_t* codes,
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
    // the out-of-order window overlaps these independent loads better
    // without the sixteen extra loads and prefetches a vector (faster at 16
    // and at 24 bits; docs/performance.md).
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
  // scalar loop were faster.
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

}  // namespace HWY_NAMESPACE
}  // namespace normpack::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace normpack::simd {

HWY_EXPORT(LookupDecodeWide);

// LookupDecodeWide where it applies, then one load and one store per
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
      HWY_DYNAMIC_DISPATCH(LookupDecodeWide)(table, size, codes, count, xyz, deferred, stream, kNanInvalid);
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

}  // namespace normpack::simd
#endif  // HWY_ONCE
