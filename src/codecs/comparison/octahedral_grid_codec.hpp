// What the two octahedral methods share (octahedral_codec.cpp,
// octahedral_precise_codec.cpp): the grid, its validity and directions
// (octahedral_map.hpp), and the SIMD batch paths (kernels/octahedral_encode_decode.hpp),
// which give each method's scalar reference's codes and floats bit for bit.
// Decoding computes every code's direction directly above 16 bits, and
// through a cache of every code's decode at 16 bits and below.
#pragma once

#include <string>
#include <utility>

#include "kernels/decode_cache.hpp"
#include "codecs/common/hull_bound_codec.hpp"
#include "codecs/comparison/octahedral_map.hpp"
#include "kernels/block_loops.hpp"
#include "kernels/octahedral_encode_decode.hpp"

namespace normpack {

class OctahedralGridCodec : public HullBoundCodec {
 public:
  bool is_valid(std::uint32_t code) const override { return g_.is_valid(code); }
  Vec3 direction(std::uint32_t code) const override { return g_.direction(code); }

 protected:
  // Which encoder the derived class's encode_unit is, so that the kernels
  // repeat that one.
  enum class Encoder { rounding, precise };
  OctahedralGridCodec(std::string method, unsigned bits, Encoder encoder)
      : HullBoundCodec(std::move(method), "", bits, octahedral::Grid(bits).unique()), g_(bits),
        precise_(encoder == Encoder::precise) {}

  void encode_strided(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                      EncodeReport& report) const override {
    simd::encode_blocks(
        in, stride, count, out, report,
        [&](const float* xyz, std::size_t n, std::uint32_t* o, std::uint32_t* deferred) {
          return simd::octahedral_encode(g_.k, precise_, xyz, n, o, deferred);
        },
        [&](Vec3 u) { return encode_unit(u); });
  }

  void decode_strided(const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                      DecodeReport& report, bool streaming) const override {
    // At 16 bits and below, one lookup in a table of every code's decode
    // (decode_cache.hpp) instead of the kernel, whose square root and
    // division are in double (the reference's): the lookup is the faster
    // on AVX2 and on AVX-512 (docs/performance.md).
    if (bits() <= 16 && count >= kDecodeCacheMinBatch) {
      cache_.decode_marking_invalid(*this, std::size_t{1} << bits(), in, count, out, stride, report, streaming,
                                    [&](auto... args) { direct_decode(args...); });
      return;
    }
    direct_decode(in, count, out, stride, report, streaming);
  }

  octahedral::Grid g_;

 private:
  void direct_decode(const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                     DecodeReport& report, bool streaming) const {
    simd::decode_blocks(*this, in, count, out, stride, report, streaming,
                        [&](const std::uint32_t* codes, std::size_t n, float* xyz, std::uint32_t* deferred, bool) {
                          return simd::octahedral_decode(g_.k, codes, n, xyz, deferred);
                        });
  }

  bool precise_;
  DecodeCache cache_;  // every code's float decode, at 16 bits and below
};

}  // namespace normpack
