// One HDF5 chunk of 3-vectors to bytes and back: the HDF5 filter's payload,
// kept apart from HDF5 so that the fuzzer and the tests drive it directly.
//
// A chunk decodes alone: its header names the codec (and in vector mode the
// magnitude quantizer), the vector count and the element type, and an XXH3-64 checksum covers every byte before it. The
// layout is specified in docs/hdf5.md ("The chunk").
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <normpack/codec.hpp>
#include <normpack/vector_codec.hpp>

namespace normpack::h5 {

// A chunk that cannot be decoded (bad magic, version, sizes, checksum, codec,
// or a code the codec cannot produce). The message names what and where.
class ChunkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::size_t kChunkHeaderBytes = 32;  // before the codec name
inline constexpr std::size_t kChunkChecksumBytes = 8;
inline constexpr unsigned kChunkModeUnit = 0;    // directions (Codec)
inline constexpr unsigned kChunkModeVector = 1;  // vectors with length (VectorCodec), float32 only

// Encodes `count` vectors of 3 components each (float when elem_size is 4,
// double when 8, in native byte order, packed). Vectors without a direction
// (zero, NaN, infinite) are kept bit for bit beside the codes (those whose
// bytes are all 0, as HDF5 fills a chunk past the dataset's edge, cost one
// bit, the others 3 * elem_size bytes). Only the
// direction of the others is kept (unit-normal mode). O(count); allocates the
// output. Throws std::invalid_argument for an elem_size other than 4 or 8.
// Thread-safe (the codec is).
std::vector<std::byte> encode_chunk(const Codec& codec, const void* data, std::size_t count,
                                    unsigned elem_size);

// Encodes `count` float32 vectors (packed, native order) with a vector codec.
// Vectors the codec gives code 0 that are not all zero bytes (NaN, infinite,
// a magnitude outside the declared range, a zero with a sign bit) are kept
// bit for bit. O(count); allocates the output. Thread-safe.
std::vector<std::byte> encode_vector_chunk(const VectorCodec& codec, const void* data, std::size_t count);

// What a chunk's header says, after its checksum and sizes were checked.
struct ChunkInfo {
  unsigned mode = kChunkModeUnit;
  unsigned elem_size = 0;
  std::uint64_t count = 0;
  std::uint64_t invalid = 0;  // vectors without a direction
  std::uint64_t zeros = 0;    // of those, all bytes 0 (an edge chunk's fill): not stored
  std::string codec_name;       // the (direction) codec's name
  VectorCodecSpec vector_spec;  // vector mode: the vector codec, its step included
};

// Checks the whole chunk (magic, version, mode, sizes, checksum) and returns
// its header. Throws ChunkError. O(bytes).
ChunkInfo inspect_chunk(std::span<const std::byte> chunk);

// The most vectors a chunk may hold (an HDF5 chunk is under 4 GiB).
inline constexpr std::uint64_t kMaxChunkVectors = std::uint64_t{1} << 32;

// Decodes a chunk into `out` (info.count * 3 * info.elem_size bytes, which
// must be out.size()). `codec` is the chunk's codec (codec_for(name)). Every
// code must be valid for it; else ChunkError. O(count).
void decode_chunk(std::span<const std::byte> chunk, const ChunkInfo& info, const Codec& codec,
                  std::span<std::byte> out);

// Decodes a vector-mode chunk; `codec` is vector_codec_for(info.vector_spec).
void decode_vector_chunk(std::span<const std::byte> chunk, const ChunkInfo& info, const VectorCodec& codec,
                         std::span<std::byte> out);

// The vector codec of a spec (its step included), built once and kept, as
// codec_for. Throws ChunkError for a spec VectorCodec refuses.
std::shared_ptr<const VectorCodec> vector_codec_for(const VectorCodecSpec& spec, unsigned max_bits = 32);

// The codec named "method:base:bits" or "method:bits" (Codec::name()), built
// once per name and kept for the process (codecs are immutable and
// thread-safe). Throws ChunkError for a name make_codec refuses, or more
// bits than max_bits. Thread-safe.
std::shared_ptr<const Codec> codec_for(const std::string& name, unsigned max_bits = 32);

}  // namespace normpack::h5
