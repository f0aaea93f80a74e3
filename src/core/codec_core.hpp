// The implementation tier of the codec interface (not installed): the base
// every codec derives from, whose user face is normpack/codec.hpp's Codec,
// the cores and batch hooks each method overrides, and the tuning constants
// of the batch calls. Tests reach the cores through core().
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>

#include "normpack/codec.hpp"

namespace normpack {

// Batch calls of at least this many items are split into chunks run on
// several threads (set_batch_threads); smaller ones stay on the caller's
// thread, where a thread hand-off would cost more than it saves.
constexpr std::size_t kParallelBatch = std::size_t{1} << 16;

// Batch decodes whose output reaches this many bytes write it with
// non-temporal stores where a kernel has them: the output outgrows the
// last-level cache, where a cached store would first read every line it
// writes. Smaller outputs stay in cache for the caller to use (streaming
// them was measured slower: docs/performance.md).
constexpr std::size_t kStreamingDecodeBytes = std::size_t{32} << 20;

class CodecCore : public Codec {
 public:
  bool bound_covers_encoder() const override { return true; }
  double float_allowance() const override { return kFloatAllowance; }

  // Encodes a unit, finite vector: the core of each method.
  virtual std::uint32_t encode_unit(Vec3 unit) const = 0;

  // The float32 direction of a valid code (precondition is_valid(code)): the
  // core of decode. The default rounds direction(code) to float.
  virtual Float3 decode_valid(std::uint32_t code) const { return to_float3(direction(code)); }

 protected:
  CodecCore(std::string method, std::string base, unsigned bits, std::uint64_t unique)
      : Codec(std::move(method), std::move(base), bits, unique) {}

  // Batch hooks for faster paths; the defaults loop over encode_unit and
  // direction. `stride` in bytes. The batch calls may run them on several
  // threads at once, on disjoint chunks (see set_batch_threads); `report`
  // then covers the chunk, indices relative to `in`.
  virtual void encode_strided(const std::byte* in, std::size_t stride, std::size_t count,
                              std::uint32_t* out, EncodeReport& report) const;
  // `streaming`: the whole batch writes at least kStreamingDecodeBytes, more
  // than the caches keep, so the hook may store around them (non-temporal
  // stores, which save the read of each output line before its write).
  virtual void decode_strided(const std::uint32_t* in, std::size_t count, std::byte* out,
                              std::size_t stride, DecodeReport& report, bool streaming) const;

 private:
  friend class Codec;  // its batch calls run the hooks
};

// Every Codec is a CodecCore (Codec's constructor is CodecCore's alone).
inline const CodecCore& core(const Codec& codec) { return static_cast<const CodecCore&>(codec); }

}  // namespace normpack
