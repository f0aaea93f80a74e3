// Decoding 16-bit codes as they are stored (Codec::decode of uint16 spans):
// every code of 16-bit codecs of each family gives the uint32 call's floats
// bit for bit and the same report (invalid codes, their first index), on
// one thread and several, contiguous and strided.
#include <gtest/gtest.h>

#include <cstring>
#include <numeric>
#include <vector>

#include "normpack/codec.hpp"

using namespace normpack;

TEST(DecodeUint16, EveryCodeAsTheUint32CallGivesIt) {
  for (const CodecSpec spec : {CodecSpec{"subdivision", "covering-17", 16}, CodecSpec{"barycentric", "covering-34", 16},
                               CodecSpec{"dense-barycentric", "lattice-115", 16}, CodecSpec{"table", "lattice-115", 16},
                               CodecSpec{"octahedral", "", 16}, CodecSpec{"barycentric", "octahedron", 11}}) {
    SCOPED_TRACE(spec.name());
    const auto codec = make_codec(spec);
    // Every 16-bit value, twice over (so that the batch splits into several
    // threads' chunks), and reversed: codes the codec cannot produce among them.
    std::vector<std::uint16_t> narrow(2 * 65536);
    for (std::size_t i = 0; i < narrow.size(); ++i) narrow[i] = static_cast<std::uint16_t>(65535 - i % 65536);
    const std::vector<std::uint32_t> wide(narrow.begin(), narrow.end());
    for (unsigned threads : {1u, 0u}) {
      set_batch_threads(threads);
      std::vector<Float3> a(wide.size()), b(wide.size());
      const DecodeReport ra = codec->decode(wide, a), rb = codec->decode(narrow, b);
      EXPECT_EQ(ra.invalid_count, rb.invalid_count);
      EXPECT_EQ(ra.first_invalid, rb.first_invalid);
      EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Float3)), 0) << "threads " << threads;
      // Strided: every other Float3 of a buffer twice as long.
      std::vector<Float3> strided(2 * wide.size(), Float3{7, 7, 7});
      const DecodeReport rs = codec->decode(
          narrow, MutableStridedFloat3{reinterpret_cast<std::byte*>(strided.data()), 2 * sizeof(Float3), narrow.size()});
      EXPECT_EQ(rs.invalid_count, ra.invalid_count);
      for (std::size_t i = 0; i < a.size(); i += 997)
        ASSERT_EQ(std::memcmp(&strided[2 * i], &a[i], sizeof(Float3)), 0) << i;
      EXPECT_EQ(strided[1].x, 7.0f);
    }
    set_batch_threads(0);
  }
}

TEST(DecodeUint16, SizesMustMatch) {
  const auto codec = make_codec({"octahedral", "", 16});
  std::vector<std::uint16_t> c(10);
  std::vector<Float3> out(9);
  EXPECT_THROW(codec->decode(c, out), std::invalid_argument);
}
