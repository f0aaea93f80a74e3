// Fuzz target: the HDF5 filter's chunk decoder (hdf5/chunk_codec.hpp) on
// arbitrary bytes. Bad input must throw ChunkError and nothing else. The
// bytes go in twice: as they are (the checksum refuses nearly all), and with
// their last 8 bytes replaced by the checksum of the rest, so that the
// header and payload checks behind it are reached too.
#include <cstring>
#include <span>
#include <vector>

#include "chunk_codec.hpp"
#include "fuzz_common.hpp"
#include "normpack/container.hpp"

namespace {

void decode(std::span<const std::byte> bytes) {
  using namespace normpack::h5;
  ChunkInfo info;
  try {
    info = inspect_chunk(bytes);
  } catch (const ChunkError&) {
    return;
  }
  NORMPACK_FUZZ_CHECK(info.invalid <= info.count);
  NORMPACK_FUZZ_CHECK(info.elem_size == 4 || info.elem_size == 8);
  try {
    // Codecs with tables of up to 2^20 directions keep each run small.
    std::vector<std::byte> out(info.count * 3 * info.elem_size);
    if (info.mode == kChunkModeVector) {
      NORMPACK_FUZZ_CHECK(info.elem_size == 4);
      decode_vector_chunk(bytes, info, *vector_codec_for(info.vector_spec, 20), out);
    } else {
      decode_chunk(bytes, info, *codec_for(info.codec_name, 20), out);
    }
  } catch (const ChunkError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = std::as_bytes(std::span(data, size));
  decode(bytes);
  if (size >= 8) {
    std::vector<std::byte> fixed(bytes.begin(), bytes.end());
    const std::uint64_t sum = normpack::xxh3_64(std::span<const std::byte>(fixed.data(), size - 8));
    std::memcpy(fixed.data() + size - 8, &sum, 8);
    decode(fixed);
  }
  return 0;
}
