// Format version 3: files of arbitrary vectors (VectorCodec). Round trips
// bit for bit against the codec, NaN and infinite vectors kept, streaming
// equal to whole-file writing, every flipped byte refused, and the stated
// bounds checked against the rebuilt codec.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <tuple>
#include <vector>

#include "normpack/container.hpp"
#include "normpack/vector_codec.hpp"
#include "test_support.hpp"

namespace normpack {
namespace {

VectorCodecSpec small_spec() {
  VectorCodecSpec s;
  s.direction = {"dense-barycentric", "covering-34", 12};
  s.scale = MagnitudeScale::logarithmic;
  s.magnitude_bits = 7;
  s.min_magnitude = 0.01;
  s.max_magnitude = 100;
  return s;
}

std::vector<Float3> sample_vectors(std::size_t n) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  std::vector<Float3> v(n);
  for (auto& x : v) x = {static_cast<float>(std::pow(10.0, u(rng)) * normpack_test::random_unit(rng).x),
                         static_cast<float>(std::pow(10.0, u(rng)) * 0.5), static_cast<float>(u(rng))};
  if (n > 10) {
    v[2] = {0, 0, 0};
    v[5] = {NAN, 1, 2};
    v[9] = {INFINITY, 0, 0};
  }
  return v;
}

// Magnitudes of the sample stay in [0.01, 100] only roughly: clamp them in.
std::vector<Float3> in_range(std::vector<Float3> v) {
  for (auto& x : v) {
    const double m = std::sqrt(double{x.x} * x.x + double{x.y} * x.y + double{x.z} * x.z);
    if (!(m > 0) || !std::isfinite(m)) continue;
    const double s = m < 0.02 ? 0.02 / m : m > 90 ? 90 / m : 1;
    x = {static_cast<float>(x.x * s), static_cast<float>(x.y * s), static_cast<float>(x.z * s)};
  }
  return v;
}

TEST(NpkVectors, RoundTripIsTheCodecsDecodeAndKeepsNanAndInfinity) {
  const VectorCodec vc(small_spec());
  const std::vector<Float3> v = in_range(sample_vectors(5000));
  NpkWriteOptions o;
  o.chunk_normals = 999;
  const std::vector<std::byte> file = write_npk(vc, v, o);
  const NpkContent c = read_npk(file);
  ASSERT_TRUE(c.info.vectors);
  EXPECT_EQ(c.info.version, kNpkVectorVersion);
  EXPECT_EQ(c.info.vectors->name(), vc.name());
  EXPECT_EQ(c.info.vectors->magnitude_step, vc.spec().magnitude_step);
  EXPECT_EQ(c.info.vector_bounds.max_angle, vc.bounds().max_angle);
  EXPECT_EQ(c.info.invalid_count, 2u);
  EXPECT_EQ(c.invalid, (std::vector<std::size_t>{5, 9}));
  ASSERT_EQ(c.normals.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i == 5 || i == 9) {
      EXPECT_EQ(std::memcmp(&c.normals[i], &v[i], sizeof(Float3)), 0) << i;
      continue;
    }
    ASSERT_EQ(c.normals[i], *vc.decode(*vc.encode(v[i]))) << i;
  }
  EXPECT_EQ(c.normals[2], (Float3{0, 0, 0}));
  // Streamed in pieces of any size: the same bytes.
  NpkMemorySink sink;
  NpkWriter w(vc, sink, o);
  for (std::size_t at = 0; at < v.size(); at += 777)
    w.add(std::span<const Float3>(v).subspan(at, std::min<std::size_t>(777, v.size() - at)));
  w.finish();
  EXPECT_EQ(sink.bytes, file);
  // Chunk by chunk, the reader gives the same.
  const NpkMemorySource src(file);
  NpkReader r(src);
  ASSERT_NE(r.vector_codec(), nullptr);
  std::vector<Float3> chunk, all;
  while (r.next(chunk)) all.insert(all.end(), chunk.begin(), chunk.end());
  EXPECT_EQ(std::memcmp(all.data(), c.normals.data(), all.size() * sizeof(Float3)), 0);
}

TEST(NpkVectors, AMagnitudeOutsideTheRangeIsAnErrorNamingTheVector) {
  const VectorCodec vc(small_spec());
  std::vector<Float3> v = in_range(sample_vectors(100));
  v[42] = {1000, 0, 0};
  const std::string m = normpack_test::invalid_argument_message([&] { write_npk(vc, v); });
  EXPECT_NE(m.find("vector 42"), std::string::npos) << m;
  EXPECT_NE(m.find("outside the codec's range"), std::string::npos) << m;
}

TEST(NpkVectors, EveryFlippedByteIsRefused) {
  const VectorCodec vc(small_spec());
  const std::vector<Float3> v = in_range(sample_vectors(40));
  NpkWriteOptions o;
  o.chunk_normals = 16;
  const std::vector<std::byte> file = write_npk(vc, v, o);
  for (std::size_t i = 0; i < file.size(); ++i) {
    std::vector<std::byte> b = file;
    b[i] ^= std::byte{0x10};
    EXPECT_THROW(read_npk(b), NpkError) << "byte " << i;
  }
  for (std::size_t n = 0; n < file.size(); n += 7)
    EXPECT_THROW(read_npk(std::span(file).first(n)), NpkError) << "truncated to " << n;
}

// A stated bound that is not the codec's is refused, at its byte, even
// with the header's checksum made right.
TEST(NpkVectors, AStatedBoundThatIsNotTheCodecsIsRefused) {
  const VectorCodec vc(small_spec());
  const std::vector<Float3> v = in_range(sample_vectors(50));
  std::vector<std::byte> b = write_npk(vc, v);
  const std::size_t block = 48 + vc.direction().method().size() + vc.direction().base().size();
  const std::size_t angle_at = block + 28;
  double a;
  std::memcpy(&a, b.data() + angle_at, 8);
  EXPECT_EQ(a, vc.bounds().max_angle);
  a *= 0.5;  // a file claiming twice the accuracy
  std::memcpy(b.data() + angle_at, &a, 8);
  const std::size_t hashed = block + kNpkVectorBlockBytes + 4;
  const std::uint64_t h = xxh3_64(std::span<const std::byte>(b).first(hashed));
  std::memcpy(b.data() + hashed, &h, 8);
  try {
    read_npk(b);
    FAIL() << "a halved angle bound was accepted";
  } catch (const NpkError& e) {
    EXPECT_EQ(e.byte_offset(), angle_at) << e.what();
    EXPECT_NE(std::string(e.what()).find("angle bound"), std::string::npos) << e.what();
  }
}

// A hostile vector block, its header checksum made right: each refused at
// its byte, before any chunk, even in a file of NaN vectors only.
TEST(NpkVectors, AHostileVectorBlockIsRefusedAtItsByte) {
  const VectorCodec vc(small_spec());
  std::vector<Float3> v(20, Float3{NAN, 0, 0});
  const std::vector<std::byte> good = write_npk(vc, v);
  const std::size_t block = 48 + vc.direction().method().size() + vc.direction().base().size();
  const std::size_t hashed = block + kNpkVectorBlockBytes + 4;
  const auto with = [&](std::size_t at, const void* bytes, std::size_t n) {
    std::vector<std::byte> b = good;
    std::memcpy(b.data() + at, bytes, n);
    const std::uint64_t h = xxh3_64(std::span<const std::byte>(b).first(hashed));
    std::memcpy(b.data() + hashed, &h, 8);
    return b;
  };
  struct Bad {
    std::size_t at;
    double value;
    const char* says;
  };
  const Bad bad[] = {{block + 4, NAN, "cannot be built"},   {block + 12, 1e39, "largest float"},
                     {block + 20, 0.5, "ratio >= 1"},       {block + 20, 1.5, "a bin early"},
                     {block + 28, -1, "angle bound"},       {block + 36, INFINITY, "absolute error"},
                     {block + 44, NAN, "relative magnitude"}, {block + 60, 1.0, "absolute magnitude"}};
  for (const Bad& x : bad) {
    const std::vector<std::byte> b = with(x.at, &x.value, 8);
    try {
      inspect_npk(b);
      ADD_FAILURE() << "accepted " << x.value << " at byte " << x.at;
    } catch (const NpkError& e) {
      EXPECT_NE(std::string(e.what()).find(x.says), std::string::npos) << e.what();
      EXPECT_LE(e.byte_offset(), x.at) << e.what();
      EXPECT_GE(e.byte_offset(), block) << e.what();
    }
  }
  for (const auto& [at, byte, says] : {std::tuple{block, std::uint8_t{3}, "magnitude scale 3"},
                                       std::tuple{block + 1, std::uint8_t{21}, "magnitude bits 21"},
                                       std::tuple{block + 2, std::uint8_t{1}, "reserved"}}) {
    const std::vector<std::byte> b = with(at, &byte, 1);
    try {
      inspect_npk(b);
      ADD_FAILURE() << "accepted byte " << int(byte) << " at " << at;
    } catch (const NpkError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
      EXPECT_EQ(e.byte_offset(), at) << e.what();
    }
  }
}

// tests/data/golden/vectors.v3.npk decodes to vectors.v3.expected.f32, bit
// for bit, and encoding its source again gives the same file.
TEST(NpkVectors, GoldenFileDecodesToItsExpectedVectors) {
  const std::string dir = normpack_test::source_dir() + "/tests/data/golden/";
  const auto slurp = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    EXPECT_TRUE(f) << p;
    return std::vector<char>(std::istreambuf_iterator<char>(f), {});
  };
  const std::vector<char> npk = slurp(dir + "vectors.v3.npk"), want = slurp(dir + "vectors.v3.expected.f32"),
                          source = slurp(dir + "vectors.source.f32");
  const NpkContent c = read_npk(std::as_bytes(std::span(npk)));
  ASSERT_EQ(c.normals.size() * 12, want.size());
  EXPECT_EQ(std::memcmp(c.normals.data(), want.data(), want.size()), 0);
  const VectorCodec vc(*c.info.vectors);
  std::vector<Float3> src(source.size() / 12);
  std::memcpy(src.data(), source.data(), source.size());
  NpkWriteOptions o;
  o.chunk_normals = c.info.chunk_normals;
  const std::vector<std::byte> again = write_npk(vc, src, o);
  ASSERT_EQ(again.size(), npk.size());
  EXPECT_EQ(std::memcmp(again.data(), npk.data(), npk.size()), 0);
}

}  // namespace
}  // namespace normpack
