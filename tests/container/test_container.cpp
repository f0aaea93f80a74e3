// The .npk container: round trips (raw normals, meshes of every normal
// layout, zstd), every error path (truncation at every byte, every flipped
// byte, wrong magic and version, hostile counts and sizes, bad codes,
// fingerprint mismatch), and the golden files of each format version.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "normpack/container.hpp"
#include "test_support.hpp"

using namespace normpack;

namespace {

std::vector<std::byte> load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> v(s.size());
  if (!s.empty()) std::memcpy(v.data(), s.data(), s.size());
  return v;
}

std::string as_string(const std::vector<std::byte>& v) { return {reinterpret_cast<const char*>(v.data()), v.size()}; }

void put_u32(std::vector<std::byte>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::byte>(v >> (8 * i));
}
void put_u64(std::vector<std::byte>& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<std::byte>(v >> (8 * i));
}
std::uint64_t get_u64(const std::vector<std::byte>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t{static_cast<std::uint8_t>(b[at + i])} << (8 * i);
  return v;
}
std::size_t header_end(const std::vector<std::byte>& b) {
  return 48 + static_cast<std::size_t>(b[10]) + static_cast<std::size_t>(b[11]);
}
// Recomputes the header CRC after a deliberate edit, so that the check
// behind it is the one under test.
void fix_header_crc(std::vector<std::byte>& b) {
  const std::size_t e = header_end(b);
  put_u32(b, e, crc32(std::span<const std::byte>(b).first(e)));
}
void fix_section_crc(std::vector<std::byte>& b, std::size_t at) {
  const std::size_t s = get_u64(b, at + 8);
  put_u32(b, at + 24 + s, crc32(std::span<const std::byte>(b).subspan(at, 24 + s)));
}

std::vector<Float3> random_normals(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Float3> v(n);
  for (auto& f : v) f = to_float3(normpack_test::random_unit(rng));
  return v;
}

bool same_bits(Float3 a, Float3 b) { return std::memcmp(&a, &b, sizeof a) == 0; }

const Codec* sub16() {
  static const auto c = make_codec({"subdivision", "covering-17", 16});
  return c.get();
}

// A codec at `bits` bits: barycentric on the octahedron (any budget it takes).
std::unique_ptr<Codec> codec_at(unsigned bits) {
  for (const char* base : {"octahedron", "icosahedron", "covering-34"}) {
    try {
      return make_codec({"barycentric", base, bits});
    } catch (const std::invalid_argument&) {
    }
  }
  return nullptr;
}

// A small mesh with normals in the middle of the vertex properties, in
// float64, an extra element, comments and a NaN normal.
Mesh small_mesh() {
  const std::string ply =
      "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nproperty double nx\nproperty double ny\nproperty double nz\nproperty uchar red\n"
      "element face 2\nproperty list uchar int vertex_indices\nelement extra 1\nproperty short tag\nend_header\n"
      "0 0 0 0 0 1 10\n1 0 0 0.6 0 0.8 20\n0 1 0 nan 0 0 30\n1 1 0 0 0 0 40\n3 0 1 2\n3 1 3 2\n-7\n";
  return read_mesh_from_memory(ply, "small.ply", MeshFormat::ply);
}

}  // namespace

TEST(Container, Crc32MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32(std::as_bytes(std::span(s.data(), s.size()))), 0xCBF43926u);
}

TEST(Container, BaseFingerprintIsStableAndDistinguishesBases) {
  EXPECT_EQ(base_fingerprint(""), 0u);
  EXPECT_EQ(base_fingerprint("covering-17"), base_fingerprint("covering-17"));
  EXPECT_NE(base_fingerprint("covering-17"), base_fingerprint("covering-34"));
  EXPECT_NE(base_fingerprint("octahedron"), base_fingerprint("icosahedron"));
  EXPECT_THROW(base_fingerprint("no-such-base"), std::invalid_argument);
}

TEST(Container, RawNormalsRoundTripWithinTheBoundAtManyBudgets) {
  const auto normals = random_normals(3000, 1);
  for (unsigned bits : {8u, 11u, 13u, 16u, 19u, 24u}) {
    const auto codec = codec_at(bits);
    if (!codec) continue;
    for (std::uint8_t version : {1, 2})
    for (bool z : {false, true}) {
      NpkWriteOptions o;
      o.zstd = z;
      o.version = version;
      o.chunk_normals = 1000;  // three chunks in version 2
      const auto bytes = write_npk(*codec, normals, o);
      EXPECT_TRUE(is_npk(bytes));
      const NpkContent c = read_npk(bytes);
      ASSERT_EQ(c.normals.size(), normals.size());
      EXPECT_EQ(c.info.spec.bits, bits);
      EXPECT_EQ(c.info.spec.method, codec->method());
      EXPECT_EQ(c.info.error_bound, codec->error_bound());
      EXPECT_TRUE(c.invalid.empty());
      EXPECT_FALSE(c.mesh);
      for (std::size_t i = 0; i < normals.size(); ++i)
        ASSERT_LE(angle_between(to_vec3(normals[i]), to_vec3(c.normals[i])), codec->error_bound() + codec->float_allowance())
            << codec->name() << " normal " << i;
      // Codes at exactly `bits` bits each (version 2: after each chunk's
      // 4-byte count of invalid normals).
      if (!z && version == 1) EXPECT_EQ(c.info.sections[0].raw_bytes, (normals.size() * bits + 7) / 8);
      if (!z && version == 2) {
        ASSERT_EQ(c.info.sections.size(), 3u);
        for (const NpkSection& sec : c.info.sections) EXPECT_EQ(sec.raw_bytes, 4 + (1000 * bits + 7) / 8);
      }
    }
  }
}

TEST(Container, EmptyInputRoundTrips) {
  const auto bytes = write_npk(*sub16(), std::vector<Float3>{});
  const NpkContent c = read_npk(bytes);
  EXPECT_EQ(c.info.normal_count, 0u);
  EXPECT_TRUE(c.normals.empty());
}

TEST(Container, NormalsWithoutADirectionComeBackBitForBit) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<Float3> in = random_normals(20, 2);
  in[0] = {0, 0, 0};
  in[5] = {nan, 1, 0};
  in[6] = {inf, 0, 0};
  in[19] = {-0.0f, 0, 0};
  const auto codec = sub16();
  const NpkContent c = read_npk(write_npk(*codec, in));
  EXPECT_EQ(c.info.invalid_count, 4u);
  EXPECT_EQ(c.invalid, (std::vector<std::size_t>{0, 5, 6, 19}));
  for (std::size_t i : c.invalid) EXPECT_TRUE(same_bits(in[i], c.normals[i])) << i;
  for (std::size_t i = 0; i < in.size(); ++i)
    if (unit_direction(to_vec3(in[i])))
      EXPECT_LE(angle_between(to_vec3(in[i]), to_vec3(c.normals[i])), codec->error_bound() + codec->float_allowance());
}

TEST(Container, MeshRoundTripKeepsEverythingButTheNormals) {
  const Mesh m = small_mesh();
  const auto codec = make_codec({"barycentric", "covering-34", 24});
  for (bool z : {false, true}) {
    NpkWriteOptions o;
    o.zstd = z;
    const NpkContent c = read_npk(write_npk(*codec, m, {}, true, o));
    ASSERT_TRUE(c.mesh);
    EXPECT_EQ(c.invalid, (std::vector<std::size_t>{2, 3}));
    // Same header, order and values except the valid normals.
    Mesh expect = m;
    std::vector<Float3> decoded = c.normals;
    const Mesh& d = *c.mesh;
    EXPECT_EQ(d.source_format, m.source_format);
    EXPECT_EQ(d.ply_encoding, m.ply_encoding);
    EXPECT_EQ(d.find("vertex")->properties[3].name, "nx");
    EXPECT_EQ(d.find("vertex")->properties[3].type, ScalarType::float64);
    EXPECT_EQ(d.find("vertex")->properties[6].name, "red");
    for (const char* p : {"x", "y", "z", "red"})
      EXPECT_EQ(d.find("vertex")->find(p)->data, m.find("vertex")->find(p)->data) << p;
    EXPECT_EQ(d.find("face")->properties[0].data, m.find("face")->properties[0].data);
    EXPECT_EQ(d.find("face")->properties[0].offsets, m.find("face")->properties[0].offsets);
    EXPECT_EQ(d.find("extra")->properties[0].data, m.find("extra")->properties[0].data);
    // Invalid rows bit for bit (NaN and zero, as float64).
    for (const char* p : {"nx", "ny", "nz"})
      for (std::size_t r : {2u, 3u})
        EXPECT_EQ(std::memcmp(d.find("vertex")->find(p)->data.data() + 8 * r,
                              m.find("vertex")->find(p)->data.data() + 8 * r, 8),
                  0);
    expect.set_normals(decoded);
    for (const char* p : {"nx", "ny", "nz"})
      for (std::size_t r : {0u, 1u})
        EXPECT_EQ(d.find("vertex")->find(p)->value(r), expect.find("vertex")->find(p)->value(r));
    EXPECT_EQ(write_ply_to_string(d, PlyEncoding::ascii).substr(0, 60),
              write_ply_to_string(m, PlyEncoding::ascii).substr(0, 60));
  }
}

TEST(Container, ComputedNormalsAreAppendedOnDecode) {
  const std::string off = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n5 5 5\n3 0 1 2\n3 0 2 1\n";
  const Mesh m = read_mesh_from_memory(off, "t.off", MeshFormat::off);
  ASSERT_FALSE(m.has_normals());
  const VertexNormals vn = compute_vertex_normals(m);
  const NpkContent c = read_npk(write_npk(*sub16(), m, vn.normals, true));
  EXPECT_TRUE(c.info.normals_computed);
  ASSERT_TRUE(c.mesh);
  EXPECT_TRUE(c.mesh->has_normals());
  EXPECT_EQ(c.mesh->source_format, MeshFormat::off);
  EXPECT_EQ(c.mesh->positions(), m.positions());
  EXPECT_EQ(c.invalid.size(), vn.zero_normal_count());
  // Without the mesh section: normals only.
  const NpkContent n = read_npk(write_npk(*sub16(), m, vn.normals, false));
  EXPECT_FALSE(n.mesh);
  EXPECT_FALSE(n.info.normals_computed);
  EXPECT_EQ(n.normals.size(), 4u);
}

// nx, ny, nz that are not a float triple are neither normals nor a column
// that could stay beside computed ones: write_npk refuses, saying why.
TEST(Container, NormalNamedPropertiesThatHoldNoNormalsAreRefused) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string tail = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const Mesh bytes = read_mesh_from_memory(
      head + "property uchar nx\nproperty uchar ny\nproperty uchar nz\n" + tail + "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n",
      "u.ply");
  const Mesh partial = read_mesh_from_memory(
      head + "property float nx\nproperty list uchar float ny\n" + tail + "0 0 0 0 1 0\n1 0 0 0 1 0\n0 1 0 0 1 0\n3 0 1 2\n",
      "p.ply");
  EXPECT_EQ(bytes.unusable_normals(),
            "vertex normals must be scalar nx, ny and nz of type float or double; this mesh has nx uchar, ny uchar, nz uchar");
  EXPECT_EQ(partial.unusable_normals(),
            "vertex normals must be scalar nx, ny and nz of type float or double; this mesh has nx float, ny list of float");
  for (const Mesh* m : {&bytes, &partial}) {
    ASSERT_FALSE(m->has_normals());
    const VertexNormals vn = compute_vertex_normals(*m);
    try {
      (void)write_npk(*sub16(), *m, vn.normals, true);
      ADD_FAILURE() << m->source_name << ": written";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), "write_npk: " + m->unusable_normals());
    }
  }
  // A mesh with float normals, or with none, has nothing to say.
  EXPECT_EQ(read_mesh_from_memory(head + "property float nx\nproperty float ny\nproperty double nz\n" + tail +
                                      "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n",
                                  "f.ply")
                .unusable_normals(),
            "");
  EXPECT_EQ(read_mesh_from_memory(head + tail + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "n.ply").unusable_normals(), "");
}

TEST(Container, ObjNormalElementRoundTrips) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0.6 0.8\nf 1//1 2//2 3//1\n";
  const Mesh m = read_mesh_from_memory(obj, "t.obj", MeshFormat::obj);
  ASSERT_TRUE(m.has_normals());
  const NpkContent c = read_npk(write_npk(*sub16(), m, {}, true));
  ASSERT_TRUE(c.mesh);
  EXPECT_EQ(c.mesh->source_format, MeshFormat::obj);
  EXPECT_EQ(c.mesh->normal_element()->name, m.normal_element()->name);
  EXPECT_EQ(c.mesh->normals().size(), 2u);
  std::ostringstream a, b;
  write_obj(m, a);
  write_obj(*c.mesh, b);
  EXPECT_EQ(a.str().substr(0, a.str().find("vn")), b.str().substr(0, b.str().find("vn")));
}

// ---- errors -----------------------------------------------------------------

namespace {
// The byte-editing tests below know version 1's layout; the others run on
// both versions (test_npk_v2.cpp edits version 2's).
std::vector<std::byte> sample_file(bool zstd, std::uint8_t version = 1) {
  Mesh m = small_mesh();
  NpkWriteOptions o;
  o.zstd = zstd;
  o.version = version;
  return write_npk(*sub16(), m, {}, true, o);
}
NpkWriteOptions version1() {
  NpkWriteOptions o;
  o.version = 1;
  return o;
}

std::string error_of(const std::vector<std::byte>& b, NpkReadOptions o = {}) {
  try {
    read_npk(b, o);
  } catch (const NpkError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ContainerErrors, TruncationAtEveryByteIsReported) {
  for (std::uint8_t version : {1, 2})
  for (bool z : {false, true}) {
    const auto full = sample_file(z, version);
    for (std::size_t n = 0; n < full.size(); ++n) {
      const std::vector<std::byte> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
      try {
        read_npk(cut);
        ADD_FAILURE() << "a file cut to " << n << " bytes decoded";
      } catch (const NpkError& e) {
        EXPECT_LE(e.byte_offset(), n + 8) << e.what();
      }
    }
  }
}

TEST(ContainerErrors, EveryFlippedByteIsCaught) {
  for (std::uint8_t version : {1, 2})
  for (bool z : {false, true}) {
    const auto full = sample_file(z, version);
    for (std::size_t i = 0; i < full.size(); ++i) {
      auto b = full;
      b[i] ^= std::byte{0x5a};
      EXPECT_THROW(read_npk(b), NpkError) << "byte " << i;
    }
  }
}

TEST(ContainerErrors, WrongMagicAndVersion) {
  auto b = sample_file(false);
  b[1] = std::byte{'X'};
  EXPECT_NE(error_of(b).find("byte 1: not a normpack"), std::string::npos) << error_of(b);
  EXPECT_FALSE(is_npk(b));
  b = sample_file(false);
  b[8] = std::byte{4};
  fix_header_crc(b);
  EXPECT_NE(error_of(b).find("byte 8: unsupported format version 4 (this build reads versions 1 to 3)"),
            std::string::npos)
      << error_of(b);
  b[8] = std::byte{0};
  EXPECT_NE(error_of(b).find("unsupported format version 0"), std::string::npos);
  EXPECT_NE(error_of({}).find("truncated"), std::string::npos);
}

TEST(ContainerErrors, HeaderFieldsOutOfRange) {
  const auto good = sample_file(false);
  auto with = [&](std::size_t at, std::uint8_t v) {
    auto b = good;
    b[at] = std::byte{v};
    fix_header_crc(b);
    return error_of(b);
  };
  EXPECT_NE(with(9, 0).find("bits 0 is outside"), std::string::npos);
  EXPECT_NE(with(9, 40).find("bits 40 is outside"), std::string::npos);
  EXPECT_NE(with(12, 0x80).find("unknown flags"), std::string::npos);
  auto b = good;
  b[10] = std::byte{200};
  EXPECT_NE(error_of(b).find("method name length 200"), std::string::npos);
  // A method this build does not know.
  b = good;
  b[48] = std::byte{'X'};
  fix_header_crc(b);
  EXPECT_NE(error_of(b).find("codec cannot be built"), std::string::npos) << error_of(b);
  // inspect_npk does not build the codec: it reads the header fine.
  EXPECT_EQ(inspect_npk(b).spec.method[0], 'X');
}

TEST(ContainerErrors, CountsLargerThanTheFile) {
  const auto good = sample_file(false);
  for (std::uint64_t n : {std::uint64_t{5}, std::uint64_t{1} << 40, std::uint64_t{1} << 56, ~std::uint64_t{0}}) {
    auto b = good;
    put_u64(b, 16, n);
    fix_header_crc(b);
    const std::string e = error_of(b);
    EXPECT_FALSE(e.empty()) << n;
  }
  // Invalid count over the normal count.
  auto b = good;
  put_u64(b, 24, 100);
  fix_header_crc(b);
  EXPECT_NE(error_of(b).find("invalid count 100 is over"), std::string::npos) << error_of(b);
  // A section claiming more bytes than the file has.
  b = good;
  const std::size_t code = header_end(b) + 4;
  put_u64(b, code + 8, std::uint64_t{1} << 50);
  put_u64(b, code + 16, std::uint64_t{1} << 50);
  EXPECT_NE(error_of(b).find("truncated"), std::string::npos) << error_of(b);
}

TEST(ContainerErrors, HostileZstdSizesAreRefusedBeforeAllocating) {
  auto b = sample_file(true);
  // The MESH section is the last; claim a huge raw size.
  const NpkInfo info = inspect_npk(b);
  const NpkSection mesh = info.sections.back();
  ASSERT_TRUE(mesh.zstd);
  put_u64(b, mesh.offset + 16, std::uint64_t{1} << 40);
  fix_section_crc(b, mesh.offset);
  NpkReadOptions o;
  o.max_section_bytes = 1 << 20;
  EXPECT_NE(error_of(b, o).find("over the reader's limit"), std::string::npos) << error_of(b, o);
  // Under the limit but not what the frame holds.
  put_u64(b, mesh.offset + 16, mesh.raw_bytes + 1);
  fix_section_crc(b, mesh.offset);
  EXPECT_NE(error_of(b).find("zstd"), std::string::npos) << error_of(b);
}

TEST(ContainerErrors, ChecksumMismatchNamesTheSection) {
  auto b = sample_file(false);
  const NpkInfo info = inspect_npk(b);
  b[info.sections[0].offset + 24] ^= std::byte{1};
  const std::string e = error_of(b);
  EXPECT_NE(e.find("section CODE"), std::string::npos) << e;
  EXPECT_NE(e.find("checksum mismatch"), std::string::npos) << e;
  b = sample_file(false);
  b[20] ^= std::byte{1};
  EXPECT_NE(error_of(b).find("header checksum mismatch"), std::string::npos);
}

TEST(ContainerErrors, FingerprintMismatchIsRefused) {
  auto b = sample_file(false);
  b[32] ^= std::byte{1};
  fix_header_crc(b);
  EXPECT_NE(error_of(b).find("fingerprint mismatch"), std::string::npos) << error_of(b);
}

TEST(ContainerErrors, CodesTheCodecCannotProduce) {
  const auto codec = sub16();
  ASSERT_LT(codec->unique_normals(), 65536u);
  auto b = write_npk(*codec, random_normals(4, 3), version1());
  const NpkSection s = inspect_npk(b).sections[0];
  b[s.offset + 24] = std::byte{0xff};
  b[s.offset + 25] = std::byte{0xff};
  fix_section_crc(b, s.offset);
  EXPECT_NE(error_of(b).find("cannot produce"), std::string::npos) << error_of(b);
}

TEST(ContainerErrors, TrailingBytesAndPaddingBits) {
  auto b = sample_file(false);
  b.push_back(std::byte{0});
  EXPECT_NE(error_of(b).find("unexpected bytes after the last section"), std::string::npos);
  // 3 codes at 16 bits: no padding. 1 code at 13 bits leaves 3 padding bits.
  const auto c13 = codec_at(13);
  ASSERT_TRUE(c13);
  auto p = write_npk(*c13, random_normals(1, 4), version1());
  const NpkSection s = inspect_npk(p).sections[0];
  p[s.offset + 24 + 1] |= std::byte{0x80};
  fix_section_crc(p, s.offset);
  EXPECT_NE(error_of(p).find("padding bits"), std::string::npos) << error_of(p);
}

TEST(ContainerErrors, BadMeshSection) {
  auto b = sample_file(false);
  const NpkSection s = inspect_npk(b).sections.back();
  ASSERT_EQ(s.tag, "MESH");
  auto bad = b;
  bad[s.offset + 24] = std::byte{9};  // source format
  fix_section_crc(bad, s.offset);
  EXPECT_NE(error_of(bad).find("unknown source format"), std::string::npos) << error_of(bad);
  // Corrupt the stored PLY's magic.
  bad = b;
  const std::string str = as_string(b);
  const std::size_t ply = str.find("ply\n", s.offset);
  ASSERT_NE(ply, std::string::npos);
  bad[ply] = std::byte{'q'};
  fix_section_crc(bad, s.offset);
  EXPECT_NE(error_of(bad).find("section MESH"), std::string::npos) << error_of(bad);
}

TEST(ContainerErrors, RandomBytesNeverCrash) {
  std::mt19937_64 rng(7);
  const auto good = sample_file(true);
  for (int t = 0; t < 2000; ++t) {
    auto b = good;
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int k = 0; k < flips; ++k) b[rng() % b.size()] = static_cast<std::byte>(rng());
    if (t % 2) fix_header_crc(b);
    try {
      read_npk(b);
    } catch (const NpkError&) {
    }
  }
}

// ---- golden files -------------------------------------------------------------
//
// tests/data/golden/: inputs, the .npk files of format version 1 made from
// them, and what those decode to. scripts/make-golden.sh made them; never
// regenerate them for a format change: add a new version's files instead.

namespace {
std::string golden(const std::string& name) { return normpack_test::source_dir() + "/tests/data/golden/" + name; }
}  // namespace

TEST(ContainerGolden, FilesOfEveryVersionDecodeToTheirExpectedOutput) {
  struct Case {
    const char* npk;
    const char* expected;  // .f32 or .ply (ascii as decode writes it)
    int version;
  };
  // Both versions' files of the same input decode to the same output.
  for (const Case& c : {Case{"raw_sub16.npk", "raw_sub16.expected.f32", 1},
                        Case{"mesh_bary24.npk", "mesh_bary24.expected.ply", 1},
                        Case{"off_sub16_zstd.npk", "off_sub16_zstd.expected.ply", 1},
                        Case{"raw_sub16.v2.npk", "raw_sub16.expected.f32", 2},
                        Case{"raw_sub16_chunks4.v2.npk", "raw_sub16.expected.f32", 2},
                        Case{"mesh_bary24.v2.npk", "mesh_bary24.expected.ply", 2},
                        Case{"off_sub16_zstd.v2.npk", "off_sub16_zstd.expected.ply", 2}}) {
    SCOPED_TRACE(c.npk);
    const NpkContent content = read_npk(load(golden(c.npk)));
    EXPECT_EQ(content.info.version, c.version);
    const auto expected = load(golden(c.expected));
    if (std::string(c.expected).ends_with(".f32")) {
      ASSERT_EQ(expected.size(), content.normals.size() * 12);
      EXPECT_EQ(std::memcmp(expected.data(), content.normals.data(), expected.size()), 0);
    } else {
      ASSERT_TRUE(content.mesh);
      EXPECT_EQ(write_ply_to_string(*content.mesh, content.mesh->ply_encoding), as_string(expected));
    }
  }
}

TEST(ContainerGolden, EncodingTheGoldenInputsGivesTheSameBytes) {
  // The formats are frozen: today's writer must produce each version's bytes.
  const auto f32 = load(golden("raw.f32"));
  std::vector<Float3> n(f32.size() / 12);
  std::memcpy(n.data(), f32.data(), f32.size());
  const Mesh m = read_mesh(golden("mesh.ply"));
  const auto bary24 = make_codec({"barycentric", "covering-34", 24});
  EXPECT_EQ(write_npk(*sub16(), n, version1()), load(golden("raw_sub16.npk")));
  EXPECT_EQ(write_npk(*bary24, m, {}, true, version1()), load(golden("mesh_bary24.npk")));
  EXPECT_EQ(write_npk(*sub16(), n), load(golden("raw_sub16.v2.npk")));
  NpkWriteOptions chunks4;
  chunks4.chunk_normals = 4;
  EXPECT_EQ(write_npk(*sub16(), n, chunks4), load(golden("raw_sub16_chunks4.v2.npk")));
  EXPECT_EQ(write_npk(*bary24, m, {}, true), load(golden("mesh_bary24.v2.npk")));
}
