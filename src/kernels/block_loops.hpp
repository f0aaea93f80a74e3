// The contract of every SIMD kernel (src/kernels/*.cpp), and the loops
// that run kernels over a batch in blocks, shared by the codecs.
//
// Each kernel is compiled for every x86 target Highway knows (SSSE3, SSE4,
// AVX2, AVX-512, ...) and chosen at run time (targets.hpp). It gives, lane
// by lane, its codec's scalar reference's result (encode_unit,
// decode_valid): either by repeating its operations in the same order, with
// no FMA contraction (the library builds with -ffp-contract=off), or by
// deciding in float and deferring every lane whose decision rounding could
// have changed (simd_primitives-inl.h). Codes and decoded floats are
// bit-identical on every target (tests/kernels/test_simd_*.cpp).
//
// A kernel handles what it can and lists the rest in `deferred` (ascending
// indices, at most `count`), which the caller runs through the scalar
// reference: invalid inputs or codes, the rare rounding fallbacks, and the
// tail shorter than one vector. Its outputs at deferred indices are
// unspecified. A decode kernel's `stream`: write with non-temporal stores
// where the target has them and xyz is 64-byte aligned (fenced before
// returning, so that the output is visible to other threads as usual).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>

#include "normpack/codec.hpp"

namespace normpack::simd {

constexpr std::size_t kBlock = 1024;

// Runs the lanes a kernel deferred (deferred[0, k), ascending indices into
// xyz) through `exact`, a kernel of the same signature that defers fewer,
// writing its codes into out; returns what it defers in turn, left in
// deferred (ascending). The gathered lanes are padded with copies of the
// last one to a multiple of kPad (the most lanes of any x86 target; on a
// wider one a tail would reach the reference: slower, the same codes), as a
// kernel leaves a partial vector at its end to the scalar reference, which
// costs about three times a lane of the double kernel (at 24 bits the
// tails were 4% of the deferred lanes).
template <class Code, class Kernel>
std::size_t rerun_deferred(const float* xyz, Code* out, std::uint32_t* deferred, std::size_t k, Kernel exact) {
  constexpr std::size_t kPad = 16;
  float buffer[3 * (kBlock + kPad)];
  Code codes[kBlock + kPad];
  std::uint32_t again[kBlock + kPad];
  std::size_t start = 0, kept = 0;
  while (start < k) {
    const std::size_t n = std::min(kBlock, k - start);
    for (std::size_t s = 0; s < n; ++s) std::memcpy(buffer + 3 * s, xyz + 3 * std::size_t{deferred[start + s]}, 12);
    const std::size_t padded = (n + kPad - 1) / kPad * kPad;
    for (std::size_t s = n; s < padded; ++s) std::memcpy(buffer + 3 * s, buffer + 3 * (n - 1), 12);
    const std::size_t m = exact(buffer, padded, codes, again);
    // The padding's lanes come last in `again` and are never matched.
    std::size_t a = 0;
    for (std::size_t s = 0; s < n; ++s) {
      const std::uint32_t index = deferred[start + s];
      if (a < m && again[a] == s) deferred[kept++] = index, ++a;
      else out[index] = codes[s];
    }
    start += n;
  }
  return kept;
}

// Runs kernel(xyz, n, out, deferred) over blocks of a strided float3 input,
// then the scalar reference (unit_direction + encode_unit) on what it defers.
template <class Kernel, class Scalar>
void encode_blocks(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                   EncodeReport& report, Kernel kernel, Scalar encode_unit) {
  float buffer[3 * kBlock];
  std::uint32_t deferred[kBlock];
  for (std::size_t start = 0; start < count; start += kBlock) {
    const std::size_t n = std::min(kBlock, count - start);
    const std::byte* p = in + start * stride;
    const float* xyz = reinterpret_cast<const float*>(p);
    if (stride != sizeof(Float3) || reinterpret_cast<std::uintptr_t>(p) % alignof(float) != 0) {
      for (std::size_t i = 0; i < n; ++i) std::memcpy(buffer + 3 * i, p + i * stride, sizeof(Float3));
      xyz = buffer;
    }
    const std::size_t k = kernel(xyz, n, out + start, deferred);
    for (std::size_t s = 0; s < k; ++s) {
      const std::size_t i = deferred[s];
      const Float3 f{xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
      const std::optional<Vec3> u = unit_direction(to_vec3(f));
      if (!u) {
        if (report.invalid_count++ == 0) report.first_invalid = start + i;
        out[start + i] = 0;
      } else {
        out[start + i] = encode_unit(*u);
      }
    }
  }
}

// Runs kernel(codes, n, xyz, deferred, stream) over blocks, writing a
// strided float3 output, then the codec's own reference (is_valid,
// decode_valid: a CodecCore, taken as a template so that the kernels need
// no codec class) on what it defers. When streaming into contiguous float3, a
// first short block brings the output to a 64-byte boundary, so that every
// later block starts on one (a block is 12 KiB) and no cache line is written
// both by the kernel's non-temporal stores and by cached ones, except at the
// batch's two ends.
template <class Reference, class Kernel>
void decode_blocks(const Reference& codec, const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                   DecodeReport& report, bool streaming, Kernel kernel) {
  static_assert(kBlock * sizeof(Float3) % 64 == 0);
  float buffer[3 * kBlock];
  std::uint32_t deferred[kBlock];
  const auto address = reinterpret_cast<std::uintptr_t>(out);
  const bool direct = stride == sizeof(Float3) && address % alignof(float) == 0;
  std::size_t lead = 0;
  if (streaming && direct)
    while ((address + lead * sizeof(Float3)) % 64 != 0) ++lead;
  for (std::size_t start = 0, n = 0; start < count; start += n) {
    n = std::min(start == 0 && lead != 0 ? lead : kBlock, count - start);
    std::byte* p = out + start * stride;
    float* xyz = direct ? reinterpret_cast<float*>(p) : buffer;
    const std::size_t k = kernel(in + start, n, xyz, deferred, streaming && direct);
    for (std::size_t s = 0; s < k; ++s) {
      const std::size_t i = deferred[s];
      Float3 f{};
      if (codec.is_valid(in[start + i])) f = codec.decode_valid(in[start + i]);
      else if (report.invalid_count++ == 0) report.first_invalid = start + i;
      xyz[3 * i] = f.x, xyz[3 * i + 1] = f.y, xyz[3 * i + 2] = f.z;
    }
    if (!direct)
      for (std::size_t i = 0; i < n; ++i) std::memcpy(p + i * stride, buffer + 3 * i, sizeof(Float3));
  }
}

}  // namespace normpack::simd
