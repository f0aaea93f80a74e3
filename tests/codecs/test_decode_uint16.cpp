// 16-bit codes as they are stored (Codec::decode of uint16 spans, and
// Codec::encode into them):
// every code of 16-bit codecs of each family gives the uint32 call's floats
// bit for bit and the same report (invalid codes, their first index), on
// one thread and several, contiguous and strided.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

TEST(DecodeUint16, EncodingIntoUint16GivesTheUint32CallsCodes) {
  std::vector<Float3> v(300'000);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const float t = 0.001f * static_cast<float>(i);
    v[i] = {std::cos(t), std::sin(1.7f * t), std::cos(0.3f * t) - 0.5f};
  }
  v[12345] = {0, 0, 0};  // no direction: reported, as by the uint32 call
  for (const CodecSpec spec : {CodecSpec{"subdivision", "covering-17", 16}, CodecSpec{"octahedral", "", 16},
                               CodecSpec{"barycentric", "octahedron", 11}}) {
    SCOPED_TRACE(spec.name());
    const auto codec = make_codec(spec);
    for (unsigned threads : {1u, 0u}) {
      set_batch_threads(threads);
      std::vector<std::uint32_t> wide(v.size());
      std::vector<std::uint16_t> narrow(v.size());
      const EncodeReport a = codec->encode(v, wide), b = codec->encode(v, narrow);
      EXPECT_EQ(a.invalid_count, b.invalid_count);
      EXPECT_EQ(a.first_invalid, b.first_invalid);
      EXPECT_TRUE(std::equal(wide.begin(), wide.end(), narrow.begin())) << "threads " << threads;
    }
    set_batch_threads(0);
  }
  std::vector<std::uint16_t> too_narrow(v.size());
  EXPECT_THROW(make_codec({"barycentric", "covering-34", 24})->encode(v, too_narrow), std::invalid_argument);
}

TEST(DecodeUint16, SizesMustMatch) {
  const auto codec = make_codec({"octahedral", "", 16});
  std::vector<std::uint16_t> c(10);
  std::vector<Float3> out(9);
  EXPECT_THROW(codec->decode(c, out), std::invalid_argument);
}
