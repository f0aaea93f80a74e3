// Format version 2, the chunked layout: the streaming writer and reader give
// what the whole-file calls give, chunk boundaries of every kind, and every
// hostile chunk (counts, bitmaps, sizes, checksums, bombs) refused with the
// byte and the chunk named, before anything it states is allocated.
#include <gtest/gtest.h>

#include <xxhash.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "normpack/container.hpp"
#include "test_support.hpp"

using namespace normpack;

namespace {

const Codec& sub16() {
  static const auto c = make_codec({"subdivision", "covering-17", 16});
  return *c;
}

// Unit normals with invalid ones (zero, NaN, infinite) sprinkled in,
// several in a row at some chunk boundaries.
std::vector<Float3> mixed_normals(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Float3> v(n);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = to_float3(normpack_test::random_unit(rng));
    const std::uint64_t r = rng() % 50;
    if (r == 0) v[i] = {0, 0, 0};
    if (r == 1) v[i] = {nan, 1, 0};
    if (r == 2) v[i] = {1, -inf, 0};
  }
  return v;
}

bool same_bits(const std::vector<Float3>& a, const std::vector<Float3>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Float3)) == 0);
}

NpkWriteOptions chunks_of(std::uint32_t c, bool zstd = false) {
  NpkWriteOptions o;
  o.chunk_normals = c;
  o.zstd = zstd;
  return o;
}

std::uint64_t get(const std::vector<std::byte>& b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= std::uint64_t{static_cast<std::uint8_t>(b[at + i])} << (8 * i);
  return v;
}
void put(std::vector<std::byte>& b, std::size_t at, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b[at + i] = static_cast<std::byte>(v >> (8 * i));
}

std::size_t header_bytes(const std::vector<std::byte>& b) {
  return 60 + static_cast<std::size_t>(b[10]) + static_cast<std::size_t>(b[11]);
}
// The checksums of docs/format.md, made right again after a deliberate edit
// so that the check under test is the one behind them.
void fix_header(std::vector<std::byte>& b) {
  const std::size_t hashed = header_bytes(b) - 8;
  put(b, hashed, XXH3_64bits(b.data(), hashed), 8);
}
void fix_section(std::vector<std::byte>& b, std::size_t at) {
  const std::size_t stored = get(b, at + 8, 8);
  std::byte tail[32];
  std::memcpy(tail, b.data() + at, 24);
  const std::uint64_t payload = XXH3_64bits(b.data() + at + 24, stored);
  for (int i = 0; i < 8; ++i) tail[24 + i] = static_cast<std::byte>(payload >> (8 * i));
  put(b, at + 24 + stored, XXH3_64bits(tail, 32), 8);
}

std::string error_of(const std::vector<std::byte>& b, const NpkReadOptions& o = {}) {
  try {
    read_npk(b, o);
  } catch (const NpkError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(NpkV2, ChecksumIsXxh3OfTheStandardCheckInput) {
  // XXH3-64 (seed 0) of the empty input, as the xxHash specification gives it.
  EXPECT_EQ(xxh3_64({}), 0x2D06800538D394C2ull);
}

TEST(NpkV2, StreamingWriterGivesTheSameBytesHoweverTheNormalsArrive) {
  const auto normals = mixed_normals(10'000, 1);
  for (bool z : {false, true}) {
    const auto whole = write_npk(sub16(), normals, chunks_of(1000, z));
    std::mt19937_64 rng(2);
    NpkMemorySink sink;
    NpkWriter w(sub16(), sink, chunks_of(1000, z));
    for (std::size_t at = 0; at < normals.size();) {
      const std::size_t m = std::min<std::size_t>(normals.size() - at, rng() % 2500);
      w.add(std::span(normals).subspan(at, m));
      at += m;
    }
    const NpkInfo info = w.finish();
    EXPECT_EQ(sink.bytes, whole) << "zstd " << z;
    EXPECT_EQ(info.normal_count, normals.size());
    EXPECT_EQ(info.sections.size(), 10u);
    EXPECT_EQ(info.file_bytes, whole.size());
    const NpkInfo inspected = inspect_npk(whole);
    EXPECT_EQ(inspected.invalid_count, info.invalid_count);
    EXPECT_EQ(inspected.decode_memory, info.decode_memory);
    EXPECT_EQ(inspected.stream_memory, info.stream_memory);
  }
}

TEST(NpkV2, ChunkBoundariesOfEveryKindRoundTrip) {
  const std::uint32_t c = 64;
  for (std::size_t n : {0u, 1u, 63u, 64u, 65u, 128u, 200u}) {
    const auto normals = mixed_normals(n, n + 5);
    const auto bytes = write_npk(sub16(), normals, chunks_of(c));
    const NpkContent back = read_npk(bytes);
    ASSERT_EQ(back.normals.size(), n);
    EXPECT_EQ(back.info.sections.size(), (n + c - 1) / c) << n;
    EXPECT_EQ(back.info.chunk_normals, c);
    std::size_t invalid = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!unit_direction(to_vec3(normals[i]))) {
        ASSERT_LT(invalid, back.invalid.size());
        EXPECT_EQ(back.invalid[invalid++], i);
        EXPECT_EQ(std::memcmp(&normals[i], &back.normals[i], sizeof(Float3)), 0) << "invalid normal " << i;
        continue;
      }
      EXPECT_LE(angle_between(to_vec3(normals[i]), to_vec3(back.normals[i])),
                sub16().error_bound() + sub16().float_allowance());
    }
    EXPECT_EQ(invalid, back.invalid.size());
  }
}

TEST(NpkV2, ReaderGivesOneChunkAtATimeAndTheSameAsReadNpk) {
  const auto normals = mixed_normals(1000, 3);
  const auto bytes = write_npk(sub16(), normals, chunks_of(300, true));
  const NpkContent whole = read_npk(bytes);
  const NpkMemorySource source(bytes);
  NpkReader reader(source);
  EXPECT_EQ(reader.info().version, 2);
  std::vector<Float3> all, chunk;
  std::vector<std::size_t> invalid;
  std::vector<std::size_t> sizes;
  while (reader.next(chunk, &invalid)) {
    sizes.push_back(chunk.size());
    all.insert(all.end(), chunk.begin(), chunk.end());
  }
  EXPECT_EQ(sizes, (std::vector<std::size_t>{300, 300, 300, 100}));
  EXPECT_TRUE(same_bits(all, whole.normals));
  EXPECT_EQ(invalid, whole.invalid);
  EXPECT_FALSE(reader.mesh(all));
  EXPECT_FALSE(reader.next(chunk));
}

TEST(NpkV2, Version1FilesReadAsOneChunk) {
  NpkWriteOptions v1;
  v1.version = 1;
  const auto normals = mixed_normals(500, 4);
  const auto bytes = write_npk(sub16(), normals, v1);
  const NpkMemorySource source(bytes);
  NpkReader reader(source);
  EXPECT_EQ(reader.info().version, 1);
  std::vector<Float3> chunk;
  ASSERT_TRUE(reader.next(chunk));
  EXPECT_TRUE(same_bits(chunk, read_npk(bytes).normals));
  EXPECT_FALSE(reader.next(chunk));
  EXPECT_EQ(inspect_npk(source).sections.size(), inspect_npk(bytes).sections.size());
}

TEST(NpkV2, MeshesRoundTripThroughTheStreamedSection) {
  const std::string ply =
      "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 5\nproperty float x\nproperty float y\n"
      "property float z\nproperty double nx\nproperty double ny\nproperty double nz\nproperty uchar red\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 0 0 1 10\n1 0 0 0.6 0 0.8 20\n0 1 0 nan 0 0 30\n1 1 0 0 0 0 40\n2 2 0 1 0 0 50\n3 0 1 2\n3 1 3 2\n";
  const Mesh m = read_mesh_from_memory(ply, "small.ply", MeshFormat::ply);
  for (bool z : {false, true}) {
    const auto bytes = write_npk(sub16(), m, {}, true, chunks_of(2, z));
    const NpkContent c = read_npk(bytes);
    ASSERT_TRUE(c.mesh);
    EXPECT_EQ(c.info.sections.size(), 4u);  // three chunks and the mesh
    EXPECT_EQ(c.info.sections.back().tag, "MESH");
    // The invalid normals come back bit for bit in their float64 columns,
    // whichever chunk held them.
    const MeshProperty* nx = c.mesh->find("vertex")->find("nx");
    ASSERT_TRUE(nx);
    EXPECT_TRUE(std::isnan(nx->value(2)));
    EXPECT_EQ(nx->value(3), 0.0);
    EXPECT_EQ(write_ply_to_string(*c.mesh, PlyEncoding::ascii).substr(0, 200),
              write_ply_to_string(m, PlyEncoding::ascii).substr(0, 200));
    EXPECT_EQ(c.mesh->find("vertex")->find("red")->value(4), 50.0);
  }
}

TEST(NpkV2, EveryFlippedByteOfAChunkedFileIsCaught) {
  const auto good = write_npk(sub16(), mixed_normals(40, 6), chunks_of(8));
  for (std::size_t i = 0; i < good.size(); ++i) {
    auto b = good;
    b[i] ^= std::byte{0x21};
    EXPECT_NE(error_of(b), "") << "byte " << i;
  }
}

TEST(NpkV2, HeaderFieldsOfVersion2AreChecked) {
  const auto good = write_npk(sub16(), mixed_normals(10, 7), chunks_of(4));
  const std::size_t chunk_at = header_bytes(good) - 12;
  for (std::uint32_t c : {0u, (1u << 24) + 1}) {
    auto b = good;
    put(b, chunk_at, c, 4);
    fix_header(b);
    EXPECT_NE(error_of(b).find("byte " + std::to_string(chunk_at) + ": chunk size " + std::to_string(c)),
              std::string::npos)
        << error_of(b);
  }
  auto b = good;
  b[header_bytes(good) - 1] ^= std::byte{1};
  EXPECT_NE(error_of(b).find("header checksum mismatch"), std::string::npos) << error_of(b);
}

TEST(NpkV2, HugeCountsInATinyFileEndTheWalkAtOnce) {
  // 2^56 normals in chunks of one: 2^56 sections stated, in a file of a few
  // hundred bytes. The walk stops at the first missing section.
  auto b = write_npk(sub16(), mixed_normals(3, 8), chunks_of(1));
  put(b, 16, std::uint64_t{1} << 56, 8);
  fix_header(b);
  const auto start = std::chrono::steady_clock::now();
  const std::string e = error_of(b);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_NE(e.find("section NRML 3: truncated"), std::string::npos) << e;
}

TEST(NpkV2, HostileChunksAreRefusedNamingTheChunk) {
  const auto normals = mixed_normals(16, 9);
  const auto good = write_npk(sub16(), normals, chunks_of(8));
  const NpkInfo info = inspect_npk(good);
  ASSERT_EQ(info.sections.size(), 2u);
  const std::size_t s0 = info.sections[0].offset, p0 = s0 + 24;

  // More invalid normals than the chunk has.
  auto b = good;
  put(b, p0, 9, 4);
  fix_section(b, s0);
  EXPECT_NE(error_of(b).find("byte " + std::to_string(p0) + ": section NRML 0: 9 invalid normals in a chunk of 8"),
            std::string::npos)
      << error_of(b);

  // A raw size over what a chunk of 8 normals can hold: refused from the
  // section table, before any payload is read or decompressed.
  b = good;
  put(b, s0 + 16, 1u << 30, 8);
  b[s0 + 4] = std::byte{1};  // "zstd", so that the raw size may differ
  EXPECT_NE(error_of(b).find("byte " + std::to_string(s0 + 16) + ": section NRML 0: raw size 1073741824 is outside"),
            std::string::npos)
      << error_of(b);

  // The chunks' invalid counts must add up to the header's.
  b = good;
  put(b, 24, get(b, 24, 8) + 1, 8);
  fix_header(b);
  EXPECT_NE(error_of(b).find("invalid normals, the header says"), std::string::npos) << error_of(b);

  // A chunk checksum.
  b = good;
  b[p0 + 5] ^= std::byte{4};
  EXPECT_NE(error_of(b).find("section NRML 0 (bytes " + std::to_string(s0)), std::string::npos) << error_of(b);
  EXPECT_NE(error_of(b).find("checksum mismatch"), std::string::npos);

  // Padding bits after the last code of a chunk.
  const auto valid_only = write_npk(*make_codec({"barycentric", "octahedron", 13}), mixed_normals(1, 30), chunks_of(8));
  b = valid_only;
  const NpkSection s = inspect_npk(b).sections[0];
  ASSERT_EQ(s.raw_bytes, 4u + 2u);  // one 13-bit code, 3 padding bits
  if (get(b, s.offset + 24, 4) == 0) {
    b[s.offset + 24 + 5] |= std::byte{0x80};
    fix_section(b, s.offset);
    EXPECT_NE(error_of(b).find("padding bits after the last code are not 0"), std::string::npos) << error_of(b);
  }
}

TEST(NpkV2, TruncatedAndTrailingBytes) {
  const auto good = write_npk(sub16(), mixed_normals(20, 10), chunks_of(8));
  auto b = good;
  b.push_back(std::byte{0});
  EXPECT_NE(error_of(b).find("1 unexpected bytes after the last section"), std::string::npos) << error_of(b);
  for (std::size_t n = 0; n < good.size(); ++n) {
    const std::vector<std::byte> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_NE(error_of(cut), "") << n;
  }
}

TEST(NpkV2, StreamMemoryIsCheckedBeforeAnythingIsDecoded) {
  const auto bytes = write_npk(sub16(), mixed_normals(5000, 11), chunks_of(1000));
  const NpkInfo info = inspect_npk(bytes);
  EXPECT_GT(info.decode_memory, info.stream_memory);
  NpkReadOptions o;
  o.max_memory = info.stream_memory - 1;
  EXPECT_NE(error_of(bytes, o).find("over the reader's memory limit"), std::string::npos) << error_of(bytes, o);
  // Streaming fits where decoding the whole file does not.
  o.max_memory = info.stream_memory;
  const NpkMemorySource source(bytes);
  NpkReader reader(source, o);
  std::vector<Float3> chunk;
  std::size_t n = 0;
  while (reader.next(chunk)) n += chunk.size();
  EXPECT_EQ(n, 5000u);
  EXPECT_NE(error_of(bytes, o).find("over the reader's memory limit"), std::string::npos);
}

TEST(NpkV2, ZeroNormalFilesNeedNoCodecTable) {
  // A table codec's 2^bits directions are needed only to decode codes: a
  // file with none is read without building them.
  const auto bytes = write_npk(sub16(), std::vector<Float3>{});
  const NpkInfo info = inspect_npk(bytes);
  EXPECT_LT(info.decode_memory, 48u << 16);  // under the table's 48 bytes a code
  EXPECT_EQ(read_npk(bytes).normals.size(), 0u);
  // Nor one whose every normal is invalid.
  const std::vector<Float3> zeros(100, Float3{0, 0, 0});
  EXPECT_LT(inspect_npk(write_npk(sub16(), zeros)).decode_memory, 48u << 16);
  EXPECT_EQ(read_npk(write_npk(sub16(), zeros)).invalid.size(), 100u);
}

// Found by review: the reader trusted byte 8 alone, and a reader of the
// normals only never checked the mesh section.
TEST(NpkV2, TheMagicIsCheckedBeforeTheVersion) {
  auto b = write_npk(sub16(), mixed_normals(10, 12), chunks_of(4));
  std::memcpy(b.data(), "GARBAGE!", 8);
  fix_header(b);
  EXPECT_NE(error_of(b).find("byte 0: not a normpack .npk file: wrong magic"), std::string::npos) << error_of(b);
  const NpkMemorySource source(b);
  EXPECT_THROW(inspect_npk(source), NpkError);
}

TEST(NpkV2, ReadingOnlyTheNormalsStillChecksTheMeshSection) {
  const Mesh m = read_mesh_from_memory(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nend_header\n0 0 0 0 0 1\n1 0 0 0 1 0\n0 1 0 1 0 0\n",
      "t.ply", MeshFormat::ply);
  auto b = write_npk(sub16(), m, {}, true, chunks_of(2));
  const NpkSection mesh = inspect_npk(b).sections.back();
  ASSERT_EQ(mesh.tag, "MESH");
  b[mesh.offset + 24 + 3] ^= std::byte{1};
  const NpkMemorySource source(b);
  NpkReader reader(source);
  std::vector<Float3> chunk;
  EXPECT_TRUE(reader.next(chunk));
  try {
    reader.next(chunk);  // the last chunk: then the mesh section's checksum
    ADD_FAILURE() << "a corrupted mesh section went unnoticed";
  } catch (const NpkError& e) {
    EXPECT_NE(std::string(e.what()).find("section MESH"), std::string::npos) << e.what();
  }
}

TEST(NpkV2, TheSectionTableCountsAgainstTheMemoryLimit) {
  // Chunks of one normal: a section of 32 bytes or more each, held as the
  // reader walks them, so a limit must see them.
  const auto table_free = make_codec({"dense-barycentric", "lattice-115", 16});
  const auto b = write_npk(*table_free, mixed_normals(20'000, 13), chunks_of(1));
  const NpkInfo info = inspect_npk(b);
  EXPECT_GE(info.stream_memory, 20'000u * 64);
  NpkReadOptions o;
  o.max_memory = 1 << 20;
  EXPECT_NE(error_of(b, o).find("20000 sections (1 normals a chunk)"), std::string::npos) << error_of(b, o);
}
