// The reader's limits as the library gives them (docs/format.md, "What the
// reader checks"): the memory estimate and NpkReadOptions::max_memory, and
// check_npk_bound against the compiled tables and a built codec.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <span>
#include <vector>

#include "normpack/container.hpp"
#include "normpack/frontier.hpp"

using namespace normpack;

namespace {

// These tests edit version 1's layout (test_npk_v2.cpp edits version 2's).
NpkWriteOptions version1() {
  NpkWriteOptions o;
  o.version = 1;
  return o;
}

std::vector<Float3> some_normals(std::size_t n) {
  std::vector<Float3> v;
  for (std::size_t i = 0; i < n; ++i) v.push_back({1.0f, 0.001f * static_cast<float>(i), 0.25f});
  return v;
}

// `b` with its stated bound replaced and the header checksum made right.
void restate(std::vector<std::byte>& b, double bound) {
  const std::size_t end = 48 + static_cast<std::size_t>(b[10]) + static_cast<std::size_t>(b[11]);
  std::memcpy(b.data() + 40, &bound, 8);
  const std::uint32_t crc = crc32(std::span<const std::byte>(b).first(end));
  for (int i = 0; i < 4; ++i) b[end + i] = static_cast<std::byte>(crc >> (8 * i));
}

TEST(NpkLimits, MemoryEstimateIsCheckedBeforeDecoding) {
  const auto codec = make_codec({"subdivision", "covering-17", 16});
  const auto bytes = write_npk(*codec, some_normals(1000), version1());
  const NpkInfo info = inspect_npk(bytes);
  // 28 bytes a normal and the CODE section, plus the subdivision table.
  EXPECT_EQ(info.decode_memory, info.sections[0].raw_bytes + 28 * 1000 + 48 * (std::uint64_t{1} << 16));
  NpkReadOptions tight;
  tight.max_memory = info.decode_memory - 1;
  try {
    read_npk(bytes, tight);
    ADD_FAILURE() << "read past the memory limit";
  } catch (const NpkError& e) {
    EXPECT_NE(e.reason().find("memory limit"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("the codec's table"), std::string::npos) << e.what();
  }
  EXPECT_THROW(inspect_npk(bytes, tight), NpkError);
  tight.max_memory = info.decode_memory;
  EXPECT_EQ(read_npk(bytes, tight).normals.size(), 1000u);
}

TEST(NpkLimits, StatedBoundMustBeTheCodecs) {
  // A built codec (not a frontier row) must match exactly; a frontier row
  // within the compiled table's tolerance.
  const auto built = make_codec({"subdivision", "covering-17", 16});
  const auto row = best_codec(12, true);
  ASSERT_TRUE(row);
  const auto compiled = make_codec(row->spec);
  for (const Codec* c : {built.get(), compiled.get()}) {
    auto bytes = write_npk(*c, some_normals(10), version1());
    EXPECT_DOUBLE_EQ(check_npk_bound(inspect_npk(bytes)).value(), c->error_bound());
    NpkReadOptions quick;
    quick.max_bound_build_bits = 15;  // a built codec is then not built: unchecked
    EXPECT_EQ(check_npk_bound(inspect_npk(bytes), quick).has_value(), c == compiled.get());
    const double lie = c == built.get() ? std::nextafter(c->error_bound(), 1.0) : c->error_bound() * (1 + 1e-9);
    restate(bytes, lie);
    const NpkInfo info = inspect_npk(bytes);  // the header alone is fine
    try {
      check_npk_bound(info);
      ADD_FAILURE() << c->name() << ": a wrong bound passed";
    } catch (const NpkError& e) {
      EXPECT_EQ(e.byte_offset(), 40u);
      EXPECT_NE(e.reason().find(c->name()), std::string::npos) << e.what();
    }
    EXPECT_THROW(read_npk(bytes), NpkError);
  }
}

TEST(NpkLimits, InvalidSectionSizeIsBoundedBeforeDecompression) {
  // One invalid normal: INVL holds 3 type bytes, the bitmap and 12 to 24
  // bytes of values. Stated as a zstd section of more than that, it is
  // refused from its header, not decompressed.
  auto normals = some_normals(16);
  normals[3] = {0, 0, 0};
  const auto codec = make_codec({"subdivision", "covering-17", 16});
  auto b = write_npk(*codec, normals, version1());
  const NpkSection s = inspect_npk(b).sections[1];
  ASSERT_EQ(s.tag, "INVL");
  const std::uint64_t most = 3 + 2 + 24;
  b[s.offset + 4] = std::byte{1};
  for (int i = 0; i < 8; ++i) b[s.offset + 16 + i] = static_cast<std::byte>((most + 1) >> (8 * i));
  const std::size_t crc_at = s.offset + 24 + s.stored_bytes;
  const std::uint32_t crc = crc32(std::span<const std::byte>(b).subspan(s.offset, crc_at - s.offset));
  for (int i = 0; i < 4; ++i) b[crc_at + i] = static_cast<std::byte>(crc >> (8 * i));
  try {
    inspect_npk(b);
    ADD_FAILURE() << "an INVL section of " << most + 1 << " bytes passed";
  } catch (const NpkError& e) {
    EXPECT_EQ(e.byte_offset(), s.offset + 16);
    EXPECT_NE(e.reason().find("outside the 17..29 bytes"), std::string::npos) << e.what();
  }
}

}  // namespace
