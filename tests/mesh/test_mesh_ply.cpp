// PLY reading and writing: the model, byte-exact round trips, every error path.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <sstream>

#include "mesh_test_util.hpp"
#include "normpack/mesh.hpp"

using namespace normpack;
using namespace normpack_test;

namespace {

const char* kFixtures[] = {"cube_ascii.ply", "tetra_le.ply", "quad_be.ply", "strips.ply"};

TEST(MeshPly, AsciiFixtureModel) {
  const Mesh m = read_mesh(fixture("cube_ascii.ply"));
  EXPECT_EQ(m.source_format, MeshFormat::ply);
  EXPECT_EQ(m.ply_encoding, PlyEncoding::ascii);
  ASSERT_EQ(m.elements.size(), 2u);
  EXPECT_EQ(m.vertex_count(), 8u);
  const MeshElement& v = m.elements[0];
  ASSERT_EQ(v.properties.size(), 8u);
  EXPECT_EQ(v.properties[3].name, "confidence");
  EXPECT_EQ(v.properties[4].type, ScalarType::uint8);
  EXPECT_EQ(v.find("flags")->value(7), -7000);
  EXPECT_EQ(v.find("confidence")->value(1), static_cast<double>(1e-05f));
  EXPECT_TRUE(std::signbit(v.find("confidence")->value(7)));  // "-0" stays negative zero
  ASSERT_EQ(m.comments.size(), 4u);
  EXPECT_EQ(m.comments[0].keyword, "comment");
  EXPECT_EQ(m.comments[0].text, " made by make_fixtures.py");
  EXPECT_EQ(m.comments[1].keyword, "obj_info");
  EXPECT_EQ(m.comments[2].element, 1u);
  EXPECT_EQ(m.comments[2].property, 3u);
  EXPECT_EQ(m.comments[3].element, 2u);
  EXPECT_EQ(m.comments[3].property, 2u);
  EXPECT_FALSE(m.has_normals());

  const auto p = m.positions();
  EXPECT_EQ(p[6], (Vec3{1, 1, 1}));
  const MeshTriangles t = m.triangles();
  EXPECT_EQ(t.vertices.size(), 12u);
  EXPECT_EQ(t.polygons_fanned, 6u);
  EXPECT_EQ(t.strip_triangles, 0u);
  EXPECT_TRUE(t.normals.empty());
  EXPECT_EQ(t.vertices[0], (std::array<std::uint32_t, 3>{0, 3, 2}));
  EXPECT_EQ(t.vertices[1], (std::array<std::uint32_t, 3>{0, 2, 1}));
}

TEST(MeshPly, BinaryFixtures) {
  const Mesh le = read_mesh(fixture("tetra_le.ply"));
  EXPECT_EQ(le.ply_encoding, PlyEncoding::binary_little_endian);
  EXPECT_TRUE(le.has_normals());
  const auto n = le.normals();
  ASSERT_EQ(n.size(), 4u);
  EXPECT_EQ(n[0].x, -0.57735026f);
  EXPECT_EQ(le.elements[0].find("quality")->value(2), 0.1 * 3);
  EXPECT_EQ(le.elements[0].find("label")->value(3), -3);
  EXPECT_EQ(le.triangles().vertices.size(), 4u);

  const Mesh be = read_mesh(fixture("quad_be.ply"));
  EXPECT_EQ(be.ply_encoding, PlyEncoding::binary_big_endian);
  EXPECT_EQ(be.elements[0].find("x")->type, ScalarType::float64);
  EXPECT_EQ(be.elements[0].find("x")->type_spelling, "float64");
  EXPECT_EQ(be.positions()[4].z, 0.7071067811865476);
  EXPECT_EQ(be.elements[0].find("id")->value(4), 1004);
  EXPECT_EQ(be.find("edge")->find("crease")->value(0), -3);
  const MeshTriangles t = be.triangles();
  EXPECT_EQ(t.vertices.size(), 4u);
  EXPECT_EQ(t.polygons_fanned, 1u);
}

TEST(MeshPly, TriangleStrips) {
  const Mesh m = read_mesh(fixture("strips.ply"));
  const MeshTriangles t = m.triangles();
  ASSERT_EQ(t.vertices.size(), 4u);
  EXPECT_EQ(t.strip_triangles, 4u);
  using T = std::array<std::uint32_t, 3>;
  EXPECT_EQ(t.vertices[0], (T{0, 1, 2}));
  EXPECT_EQ(t.vertices[1], (T{2, 1, 3}));  // odd triangles swap to keep the winding
  EXPECT_EQ(t.vertices[2], (T{2, 3, 4}));  // restart after -1
  EXPECT_EQ(t.vertices[3], (T{4, 3, 5}));
  // All four face the same way.
  const auto p = m.positions();
  for (const auto& tr : t.vertices) {
    EXPECT_LT(cross(p[tr[1]] - p[tr[0]], p[tr[2]] - p[tr[0]]).z, 0);
  }
}

TEST(MeshPly, ReadThenWriteIsByteExact) {
  for (const char* name : kFixtures) {
    const std::string bytes = slurp(fixture(name));
    const Mesh m = read_mesh_from_memory(bytes, name);
    EXPECT_EQ(write_ply_to_string(m, m.ply_encoding), bytes) << name;
  }
}

TEST(MeshPly, EveryEncodingRoundTripsValueExactly) {
  for (const char* name : kFixtures) {
    const std::string bytes = slurp(fixture(name));
    const Mesh m = read_mesh_from_memory(bytes, name);
    for (PlyEncoding e : {PlyEncoding::ascii, PlyEncoding::binary_little_endian, PlyEncoding::binary_big_endian}) {
      const std::string other = write_ply_to_string(m, e);
      const Mesh back = read_mesh_from_memory(other, name);
      expect_same_data(m, back);
      // ... and back to the original encoding, byte for byte.
      EXPECT_EQ(write_ply_to_string(back, m.ply_encoding), bytes) << name;
    }
  }
}

// The reader copies host-order scalar elements and byte-counted lists of
// 32-bit integers in tight passes; big-endian input takes the general loop.
// Both must read the same mesh: mixed sizes, uint32 and int32 items,
// tristrips with -1, empty lists.
TEST(MeshPly, FastBinaryPathsReadWhatTheGeneralLoopReads) {
  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty uchar a\nproperty float x\nproperty short b\n"
      "property float y\nproperty double z\nelement face 3\nproperty list uchar uint vertex_indices\n"
      "element tristrips 1\nproperty list uchar int vertex_indices\nelement other 2\nproperty list uint int q\n"
      "end_header\n"
      "1 0 -2 0 0\n2 1 3 0 0.5\n3 0 4 1 0.25\n4 1 -5 1 1e-300\n3 0 1 2\n0\n4 3 2 1 0\n5 0 1 -1 2 3\n1 7\n0\n";
  const Mesh m = read_mesh_from_memory(ascii, "mixed.ply");
  const std::string little = write_ply_to_string(m, PlyEncoding::binary_little_endian);
  const std::string big = write_ply_to_string(m, PlyEncoding::binary_big_endian);
  const Mesh from_little = read_mesh_from_memory(little, "little.ply"), from_big = read_mesh_from_memory(big, "big.ply");
  expect_same_data(m, from_little);
  expect_same_data(from_big, from_little);
  EXPECT_EQ(write_ply_to_string(from_little, PlyEncoding::ascii), ascii);
  // An index out of range in a fast-path face list: the same error, at the
  // same byte, as the general loop gives for the same data in big-endian.
  const auto third_index_of_face_0 = [](const std::string& file) {
    return file.find("end_header\n") + 11 + 4 * (1 + 4 + 2 + 4 + 8) + 1 + 8;
  };
  std::string bad = little, bad_big = big;
  const std::size_t at = third_index_of_face_0(little), at_big = third_index_of_face_0(big);
  bad[at] = '\x09';
  bad_big[at_big + 3] = '\x09';
  const MeshError e = expect_bad(bad, "bad.ply", "row 0 property 'vertex_indices': vertex index 9 out of range");
  const MeshError f = expect_bad(bad_big, "bad.ply", "row 0 property 'vertex_indices': vertex index 9 out of range");
  EXPECT_EQ(e.byte_offset(), at);
  EXPECT_EQ(f.byte_offset(), at_big);
  // The first index past the end, and a negative one outside tristrips.
  bad[at] = '\x04';
  EXPECT_EQ(expect_bad(bad, "bad.ply", "vertex index 4 out of range (4 vertices)").byte_offset(), at);
  bad[at] = '\xff', bad[at + 1] = '\xff', bad[at + 2] = '\xff', bad[at + 3] = '\xff';
  expect_bad(bad, "bad.ply", "out of range");
}

TEST(MeshPly, CrlfHeaderAndTrailingSpacesAreKept) {
  const std::string s =
      "ply\r\nformat ascii 1.0\r\ncomment  two  spaces \r\nelement vertex 2\r\nproperty float x\r\n"
      "property float y\r\nproperty float z\r\nend_header\r\n0 0 0 \r\n1 2.5 -3 \r\n";
  const Mesh m = read_mesh_from_memory(s, "crlf.ply");
  EXPECT_EQ(m.line_ending, "\r\n");
  EXPECT_TRUE(m.elements[0].ascii_trailing_space);
  EXPECT_EQ(write_ply_to_string(m, PlyEncoding::ascii), s);
}

TEST(MeshPly, CommentTextRunsToTheFilesLineEnding) {
  // A '\r' before the '\n' of a '\n' file is comment text; in a "\r\n"
  // file one '\r' is the line ending and a second one is text. Both come
  // back byte for byte, in every encoding.
  const std::string body = "element vertex 1\nproperty float x\nend_header\n";
  for (const std::string& s :
       {"ply\nformat ascii 1.0\ncomment cr at the end\r\ncomment\tx\rmiddle\n" + body + "0\n",
        std::string("ply\r\nformat ascii 1.0\r\ncomment two crs\r\r\nelement vertex 1\r\nproperty float x\r\n"
                    "end_header\r\n0\r\n")}) {
    const Mesh m = read_mesh_from_memory(s, "c.ply");
    ASSERT_FALSE(m.comments.empty());
    EXPECT_EQ(m.comments[0].text.back(), '\r');
    EXPECT_EQ(write_ply_to_string(m, PlyEncoding::ascii), s);
    const std::string bin = write_ply_to_string(m, PlyEncoding::binary_big_endian);
    const Mesh back = read_mesh_from_memory(bin, "c.ply");
    EXPECT_EQ(back.comments[0].text, m.comments[0].text);
    EXPECT_EQ(write_ply_to_string(back, PlyEncoding::binary_big_endian), bin);
  }
}

TEST(MeshPly, CommentWithoutASeparatorGetsOne) {
  // Only a hand-built mesh or an OBJ comment ("#text") has such a text.
  Mesh m = read_mesh_from_memory("ply\nformat ascii 1.0\nelement vertex 0\nend_header\n", "s.ply");
  m.comments.push_back({"comment", "\xff" "text", 0, 0});
  m.comments.push_back({"obj_info", "", 0, 0});
  const std::string s = write_ply_to_string(m, PlyEncoding::ascii);
  EXPECT_NE(s.find("\ncomment \xff" "text\nobj_info\n"), std::string::npos) << s;
  const Mesh back = read_mesh_from_memory(s, "s.ply");
  EXPECT_EQ(back.comments[0].text, " \xff" "text");
  EXPECT_EQ(write_ply_to_string(back, PlyEncoding::ascii), s);
}

TEST(MeshPly, WriterRefusesWhatWouldNotReadBack) {
  const Mesh good = read_mesh(fixture("cube_ascii.ply"));
  ASSERT_NO_THROW((void)write_ply_to_string(good, PlyEncoding::ascii));
  const std::function<void(Mesh&)> breakers[] = {
      [](Mesh& m) { m.elements[0].name = "two words"; },
      [](Mesh& m) { m.elements[0].properties[0].name = std::string("x\0", 2); },
      [](Mesh& m) { m.elements[0].properties[0].name = ""; },
      [](Mesh& m) { m.elements[0].properties[1].name = m.elements[0].properties[0].name; },
      [](Mesh& m) { m.elements[1].name = m.elements[0].name; },
      [](Mesh& m) { m.elements[0].properties[0].type_spelling = "double"; },  // x is float
      [](Mesh& m) { m.comments[0].text = " two\nlines"; },
      [](Mesh& m) { m.comments[0].keyword = "note"; },
      [](Mesh& m) { m.ply_version = "1.0\r"; },
      [](Mesh& m) { m.line_ending = "\r"; },
  };
  for (const auto& f : breakers) {
    Mesh m = good;
    f(m);
    try {
      (void)write_ply_to_string(m, PlyEncoding::binary_little_endian);
      ADD_FAILURE() << "a mesh that would not read back was written";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("as PLY: "), std::string::npos) << e.what();
    }
  }
}

TEST(MeshPly, SharedBunniesAreByteExact) {
  NORMPACK_SKIP_WITHOUT_SHARED_MESHES();
  for (const char* name : {"bun_zipper.ply", "bun_zipper_res4.ply"}) {
    const std::string bytes = slurp(shared_mesh(name));
    ASSERT_FALSE(bytes.empty()) << name;
    const Mesh m = read_mesh_from_memory(bytes, name);
    EXPECT_EQ(write_ply_to_string(m, PlyEncoding::ascii), bytes) << name;
    const Mesh bin = read_mesh_from_memory(write_ply_to_string(m, PlyEncoding::binary_little_endian), name);
    expect_same_data(m, bin);
  }
}

TEST(MeshPly, SetNormalsInPlaceKeepsEverythingElse) {
  const std::string bytes = slurp(fixture("tetra_le.ply"));
  Mesh m = read_mesh_from_memory(bytes, "tetra_le.ply");
  const std::vector<Float3> old = m.normals();
  std::vector<Float3> fresh(4, Float3{0, 0, 1});
  m.set_normals(fresh);
  EXPECT_EQ(m.normals(), fresh);
  const std::string out = write_ply_to_string(m, PlyEncoding::binary_little_endian);
  ASSERT_EQ(out.size(), bytes.size());
  m.set_normals(old);
  EXPECT_EQ(write_ply_to_string(m, PlyEncoding::binary_little_endian), bytes);
  EXPECT_THROW(m.set_normals(std::vector<Float3>(3)), std::invalid_argument);
}

TEST(MeshPly, SetNormalsAddsFloatPropertiesWhenAbsent) {
  Mesh m = read_mesh(fixture("cube_ascii.ply"));
  ASSERT_FALSE(m.has_normals());
  const VertexNormals vn = compute_vertex_normals(m);
  m.set_normals(vn.normals);
  ASSERT_TRUE(m.has_normals());
  const MeshElement& v = *m.find("vertex");
  ASSERT_EQ(v.properties.size(), 11u);
  EXPECT_EQ(v.properties[8].name, "nx");
  EXPECT_EQ(v.properties[10].type, ScalarType::float32);
  const Mesh back = read_mesh_from_memory(write_ply_to_string(m, PlyEncoding::ascii), "x.ply");
  EXPECT_EQ(back.normals(), vn.normals);
  EXPECT_NE(write_ply_to_string(back, PlyEncoding::ascii).find("property float nz\n"), std::string::npos);
}

TEST(MeshPly, WriteMeshToFile) {
  const Mesh m = read_mesh(fixture("quad_be.ply"));
  const auto dir = std::filesystem::temp_directory_path() / "normpack_mesh_test";
  std::filesystem::create_directories(dir);
  write_mesh(m, dir / "q.ply");
  EXPECT_EQ(slurp((dir / "q.ply").string()), slurp(fixture("quad_be.ply")));
  write_mesh(m, dir / "q_ascii.ply", PlyEncoding::ascii);
  expect_same_data(m, read_mesh(dir / "q_ascii.ply"));
  EXPECT_THROW(write_mesh(m, dir / "q.stl"), std::invalid_argument);
  EXPECT_THROW(read_mesh(dir / "does-not-exist.ply"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

// ---- errors -----------------------------------------------------------------

std::string header(const std::string& format, const std::string& body) {
  return "ply\nformat " + format + " 1.0\n" + body + "end_header\n";
}

TEST(MeshPlyErrors, MalformedHeaders) {
  const std::string v3 = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n";
  struct Case {
    std::string bytes, needle;
    std::size_t line;
  } cases[] = {
      {"plx\nformat ascii 1.0\nend_header\n", "first line is not 'ply'", 1},
      {"ply\nformat ascii 1.0\nelement vertex 1\n", "header ends without end_header", 4},
      {"ply\nformat ascii 1.0\n", "header ends without end_header", 3},
      {"ply\nformat ascii 1.0\nend_header", "header ends without end_header", 3},
      {"ply\nformat utf8 1.0\nend_header\n", "unknown PLY encoding 'utf8'", 2},
      {"ply\nformat ascii\nend_header\n", "malformed format line", 2},
      {"ply\nelement vertex 1\nend_header\n", "element before the format line", 2},
      {"ply\nend_header\n", "no format line", 2},
      {header("ascii", "format ascii 1.0\n"), "second format line", 3},
      {header("ascii", "property float x\n"), "property before any element", 3},
      {header("ascii", "element vertex 1\nproperty half x\n"), "unknown type 'half'", 4},
      {header("ascii", "element vertex 1\nproperty list float int x\n"), "list count type 'float' is not an integer", 4},
      {header("ascii", "element vertex 1\nproperty list uchar\n"), "malformed list property", 4},
      {header("ascii", "element vertex 1\nproperty float\n"), "malformed property line", 4},
      {header("ascii", "element vertex -1\n"), "is not a non-negative integer", 3},
      {header("ascii", "element vertex 1x\n"), "is not a non-negative integer", 3},
      {header("ascii", "element vertex\n"), "malformed element line", 3},
      {header("ascii", "element vertex 99999999999999999999999\n"), "is not a non-negative integer", 3},
      {header("ascii", "element vertex 1\nelement vertex 1\n"), "duplicate element 'vertex'", 4},
      {header("ascii", "element vertex 1\nproperty float x\nproperty float x\n"), "duplicate property 'x'", 5},
      {header("ascii", "element face 1\nproperty list uchar float vertex_indices\n"), "face indices must have an integer type", 4},
      {header("ascii", "element face 1\nproperty int vertex_indices\n"), "must be a list", 4},
      {header("ascii", "bogus line\n"), "unknown header keyword 'bogus'", 3},
      {header("ascii", "\n"), "empty header line", 3},
      {"ply\nformat ascii 1.0\nend_header extra\n", "text after end_header", 3},
      {header("ascii", v3 + "element face 18446744073709551615\n"), "element count 18446744073709551615 is too large", 7},
      // Control characters in names, keywords and numbers: they would not
      // read back as the same name (found by fuzz_ply).
      {header("ascii", "element vertex 1\nproperty float x\nproperty float y\r\r\r\n"),
       "control character 0x0d at column 17", 5},
      {header("ascii", std::string("element vertex 1\nproperty float n\0x\n", 36)), "control character 0x00 at column 17", 4},
      {header("ascii", "element ver\ttex\x01 1\n"), "control character 0x01", 3},
      {header("ascii", "element vertex 1\x7f\n"), "control character 0x7f at column 17", 3},
      {"ply\nformat ascii 1.0\f\nend_header\n", "control character 0x0c", 2},
      {header("ascii", "\r\r\n"), "control character 0x0d at column 1", 3},
  };
  for (const auto& c : cases) {
    const MeshError e = expect_bad(c.bytes, "h.ply", c.needle);
    EXPECT_EQ(e.file(), "h.ply");
    EXPECT_EQ(e.line(), c.line) << c.needle;
    EXPECT_EQ(std::string(e.what()).rfind("h.ply:" + std::to_string(c.line) + ": ", 0), 0u) << e.what();
  }
}

TEST(MeshPlyErrors, CountsLargerThanTheFile) {
  const MeshError a = expect_bad(slurp(fixture("broken_count.ply")), "broken_count.ply",
                                 "declares 1000000000 rows of 3 values, but only 6 bytes remain");
  EXPECT_EQ(a.line(), 8u);
  std::string b = header("binary_little_endian", "element vertex 4000000000\nproperty float x\n");
  const MeshError e = expect_bad(b, "b.ply", "declares 4000000000 rows of at least 4 bytes, but only 0 bytes remain");
  EXPECT_EQ(e.byte_offset(), b.size());
  // A list claiming more items than the file holds.
  std::string l = header("binary_little_endian", "element face 1\nproperty list uint int vertex_indices\n");
  l += std::string("\xff\xff\xff\x7f", 4);
  expect_bad(l, "l.ply", "lists 2147483647 items of 4 bytes, but only 0 bytes remain");
  std::string la = header("ascii", "element face 1\nproperty list uint int vertex_indices\n") + "4000000000 1 2\n";
  expect_bad(la, "la.ply", "lists 4000000000 items");
}

TEST(MeshPlyErrors, TruncatedBinaryAtEveryOffset) {
  for (const char* name : {"tetra_le.ply", "quad_be.ply"}) {
    const std::string bytes = slurp(fixture(name));
    const std::size_t data = bytes.find("end_header\n") + 11;
    for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
      const std::string part = bytes.substr(0, cut);
      try {
        (void)read_mesh_from_memory(part, name);
        ADD_FAILURE() << name << " cut at " << cut << " was accepted";
      } catch (const MeshError& e) {
        if (cut >= data) {
          ASSERT_TRUE(e.byte_offset().has_value()) << e.what();
          EXPECT_LE(*e.byte_offset(), cut) << e.what();
          EXPECT_NE(std::string(e.what()).find(" bytes"), std::string::npos) << e.what();
        }
      }
    }
  }
  const MeshError e = expect_bad(slurp(fixture("broken_truncated_le.ply")), "broken_truncated_le.ply", "truncated data");
  EXPECT_EQ(e.byte_offset(), 478u);  // the start of the last face, whose items are cut
}

TEST(MeshPlyErrors, TruncatedAsciiAtEveryOffset) {
  const std::string bytes = slurp(fixture("cube_ascii.ply"));
  const std::size_t last_line = bytes.rfind('\n', bytes.size() - 2) + 1;
  for (std::size_t cut = 0; cut < last_line; ++cut) {
    EXPECT_THROW((void)read_mesh_from_memory(bytes.substr(0, cut), "cube_ascii.ply"), MeshError) << cut;
  }
  const MeshError e = expect_bad(bytes.substr(0, last_line), "t.ply", "truncated data: end of file where element 'face' row 5 property 'vertex_indices'");
  EXPECT_EQ(e.line(), 32u);  // the file's last line (it ends in a line feed)
}

TEST(MeshPlyErrors, BadValues) {
  const std::string vh = "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar c\n";
  const std::string fh = "element face 1\nproperty list uchar int vertex_indices\n";
  struct Case {
    std::string data, needle;
    std::size_t line;
  } cases[] = {
      {"0 0 0 1\n0 0 zero 1\n", "element 'vertex' row 1 property 'z': expected a number, found 'zero'", 10},
      {"0 0 0 1\n0 0 0 256\n", "'256' out of range for uchar", 10},
      {"0 0 0 1\n0 0 0 -1\n", "'-1' out of range for uchar", 10},
      {"0 0 0 1\n0 0 0 1.5\n", "expected an integer, found '1.5'", 10},
      {"0 0 0 1\n0 0 1e39 1\n", "value out of range for float", 10},
      {"0 0 0 1\n0 nan 0 1\n", "row 1 property 'y': non-finite coordinate", 10},
      {"0 0 0 1\n0 inf 0 1\n", "non-finite coordinate", 10},
      {"0 0 0 1\n0 0 0 1\n3 0 1 2\n", "unexpected data after the last element", 11},
  };
  for (const auto& c : cases) {
    const MeshError e = expect_bad(header("ascii", vh) + c.data, "v.ply", c.needle);
    EXPECT_EQ(e.line(), c.line) << c.needle;
  }
  const std::string hv = header("ascii", vh + fh);
  EXPECT_EQ(expect_bad(hv + "0 0 0 1\n0 0 0 1\n3 0 1 2\n", "f.ply", "vertex index 2 out of range (2 vertices)").line(), 13u);
  expect_bad(hv + "0 0 0 1\n0 0 0 1\n3 0 -1 1\n", "f.ply", "vertex index -1 out of range");
  expect_bad(hv + "0 0 0 1\n0 0 0 1\n-3 0 1 1\n", "f.ply", "out of range for uchar");
  // Negative counts in a signed count type, and in binary.
  const std::string sh = header("ascii", "element face 1\nproperty list char int vertex_indices\n");
  expect_bad(sh + "-2 0 0\n", "s.ply", "negative list count '-2'");
  std::string b = header("binary_little_endian", "element face 1\nproperty list char int vertex_indices\n");
  const std::size_t at = b.size();
  b += '\xfe';
  EXPECT_EQ(expect_bad(b, "s.ply", "negative list count -2").byte_offset(), at);
  // Binary: an index out of range names the offset of that index.
  std::string bi = header("binary_little_endian", "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n" + fh);
  const std::size_t d = bi.size();
  bi += std::string(12, '\0');
  bi += std::string("\x03\x00\x00\x00\x00\x00\x00\x00\x00\x05\x00\x00\x00", 13);
  const MeshError e = expect_bad(bi, "bi.ply", "vertex index 5 out of range (1 vertices)");
  EXPECT_EQ(e.byte_offset(), d + 12 + 9);
  EXPECT_EQ(std::string(e.what()).rfind("bi.ply: byte " + std::to_string(d + 21) + ": ", 0), 0u);
  // Binary: NaN coordinate, trailing bytes.
  std::string bn = header("binary_little_endian", "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n");
  const std::string nan_bytes("\x00\x00\xc0\x7f", 4);
  expect_bad(bn + std::string(4, '\0') + nan_bytes + std::string(4, '\0'), "n.ply", "non-finite coordinate");
  EXPECT_EQ(expect_bad(bn + std::string(13, '\0'), "n.ply", "1 unexpected bytes after the last element").byte_offset(), bn.size() + 12);
}

// Ascii PLY has one row per line: a short row is named at its own line
// (not at the next, whose first value it would take), and so is a line
// with more values than its row.
TEST(MeshPlyErrors, OneRowPerLine) {
  const std::string vh = "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar c\n";
  const std::string fh = "element face 1\nproperty list uchar int vertex_indices\n";
  struct Case {
    std::string body, data, needle;
    std::size_t line;
  } cases[] = {
      {vh, "0 0 0 1\n0 0 0\n1\n", "element 'vertex' row 1 ends before its property 'c' (ascii PLY has one row per line)",
       10},
      {vh, "0 0 0\n1 0 0 0 1\n", "element 'vertex' row 0 ends before its property 'c'", 9},
      {vh, "0 0 0 1 0 0 0 1\n", "element 'vertex' row 0 has more values than its 4 properties: '0'", 9},
      {vh, "0 0 0 1 \n0 0 0 1 5\n", "element 'vertex' row 1 has more values than its 4 properties: '5'", 10},
      {vh, "0 0 0 1\n0 0 0 1 \t x\r\n", "row 1 has more values than its 4 properties: 'x'", 10},
      {vh + fh, "0 0 0 1\n0 0 0 1\n3 0 1\n1\n",
       "element 'face' row 0 ends after 2 of the 3 items of its list 'vertex_indices'", 13},
      {vh + fh, "0 0 0 1\n0 0 0 1\n3\n0 1 1\n", "element 'face' row 0 ends after 0 of the 3 items", 13},
      {vh + fh, "0 0 0 1\n0 0 0 1\n2 0 1 1\n", "element 'face' row 0 has more values than its 1 property: '1'", 13},
      {vh, "0 0 0 1\r0 0 0 1\n",
       "row 0 has more values than its 4 properties: '0' (ascii PLY has one row per line; a carriage return without a "
       "line feed ends none)",
       9},
  };
  for (const auto& c : cases) {
    const MeshError e = expect_bad(header("ascii", c.body) + c.data, "r.ply", c.needle);
    EXPECT_EQ(e.line(), c.line) << c.needle;
    // The carriage-return hint only where one without a line feed is there.
    bool lone_cr = false;
    for (std::size_t i = 0; i < c.data.size(); ++i) lone_cr |= c.data[i] == '\r' && c.data[i + 1] != '\n';
    EXPECT_EQ(std::string(e.what()).find("carriage return") != std::string::npos, lone_cr) << e.what();
  }
  // Blanks at a row's end are no values; the last row may end the file.
  const Mesh m = read_mesh_from_memory(header("ascii", vh) + "0 0 0 1 \t \n0 1 0 2", "ok.ply");
  EXPECT_EQ(m.positions()[1].y, 1.0);
}

TEST(MeshPlyErrors, VersionOtherThanOne) {
  const std::string body = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n";
  for (const char* v : {"2.0", "1.1", "0", "one", "nan"}) {
    const MeshError e =
        expect_bad("ply\nformat ascii " + std::string(v) + "\n" + body, "v.ply",
                   "unsupported PLY version '" + std::string(v) + "' (1.0 is the only one)");
    EXPECT_EQ(e.line(), 2u) << v;
  }
  // Another spelling of 1.0 reads, and is written back as it was.
  const std::string one = "ply\nformat ascii 1\n" + body;
  const Mesh m = read_mesh_from_memory(one, "one.ply");
  EXPECT_EQ(m.ply_version, "1");
  EXPECT_EQ(write_ply_to_string(m, PlyEncoding::ascii), one);
}

// Decimal text nearer zero than a type's least subnormal reads as zero of
// its sign (the conversion's rounding); beyond its largest value it is an
// error, and a long token is cut in the message.
TEST(MeshPlyErrors, NumbersAtTheEndsOfTheirTypes) {
  const std::string vh = "element vertex 1\nproperty float x\nproperty double y\nproperty float nx\nproperty double ny\n";
  const Mesh m = read_mesh_from_memory(header("ascii", vh) + "1e-50 -1e-400 -0.0000001e-40 1e-310\n", "u.ply");
  const MeshElement& v = *m.find("vertex");
  EXPECT_EQ(v.find("x")->value(0), 0.0);
  EXPECT_FALSE(std::signbit(v.find("x")->value(0)));
  EXPECT_EQ(v.find("y")->value(0), 0.0);
  EXPECT_TRUE(std::signbit(v.find("y")->value(0)));
  EXPECT_TRUE(std::signbit(v.find("nx")->value(0)));
  EXPECT_EQ(v.find("ny")->value(0), 1e-310);  // a subnormal double is itself
  expect_bad(header("ascii", vh) + "0 1e400 0 0\n", "o.ply", "property 'y': value out of range for double: '1e400'");
  expect_bad(header("ascii", vh) + "0 0 -4e38 0\n", "o.ply", "property 'nx': value out of range for float: '-4e38'");
  expect_bad(header("ascii", vh) + "0 0 0 1e99999999999999999999999\n", "o.ply", "value out of range for double");
  expect_bad(header("ascii", vh) + "0 100000e9223372036854775807 0 0\n", "o.ply", "value out of range for double");
  const Mesh far = read_mesh_from_memory(
      header("ascii", vh) + "0 -0.001e-9223372036854775807 1e-99999999999999999999999 0\n", "far.ply");
  EXPECT_TRUE(std::signbit(far.find("vertex")->find("y")->value(0)));
  EXPECT_EQ(far.find("vertex")->find("nx")->value(0), 0.0);
  // One '+' may lead a number, not a sign after it.
  expect_bad(header("ascii", vh) + "0 +-1 0 0\n", "s.ply", "property 'y': expected a number, found '+-1'");
  expect_bad(header("ascii", "element vertex 1\nproperty int i\n") + "+-1\n", "s.ply", "expected an integer, found '+-1'");
  EXPECT_EQ(read_mesh_from_memory(header("ascii", "element vertex 1\nproperty int i\nproperty float f\n") + "+1 +2.5\n",
                                  "p.ply")
                .find("vertex")
                ->find("f")
                ->value(0),
            2.5);
  // Bytes outside printable ASCII are quoted as \xHH.
  expect_bad(header("ascii", vh) + "0 0 0 \x1b[31m\xff\n", "e.ply", "found '\\x1b[31m\\xff'");
  expect_bad(header("ascii", vh) + "0 0 0 \\x1b\n", "b.ply", "found '\\\\x1b'");  // the text, not the byte
  const std::string runaway(5000, '7');
  const MeshError e = expect_bad(header("ascii", vh) + "0 0 0 x" + runaway + "\n", "l.ply",
                                 "expected a number, found 'x" + runaway.substr(0, 39) + "...' (5001 bytes)");
  EXPECT_LT(std::string(e.what()).size(), 200u);
}

// Ascii keeps a NaN's sign ("-nan" reads back as negative); binary keeps
// its every bit.
TEST(MeshPly, AsciiKeepsTheSignOfNaN) {
  const std::string vh = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                         "property float nx\nproperty double ny\nproperty float nz\n";
  const Mesh m = read_mesh_from_memory(header("ascii", vh) + "0 0 0 -nan -nan nan\n", "n.ply");
  const std::string text = write_ply_to_string(m, PlyEncoding::ascii);
  EXPECT_NE(text.find("\n0 0 0 -nan -nan nan\n"), std::string::npos) << text;
  const Mesh back = read_mesh_from_memory(text, "n.ply");
  const MeshElement& v = *back.find("vertex");
  EXPECT_TRUE(std::isnan(v.find("nx")->value(0)) && std::signbit(v.find("nx")->value(0)));
  EXPECT_TRUE(std::isnan(v.find("ny")->value(0)) && std::signbit(v.find("ny")->value(0)));
  EXPECT_TRUE(std::isnan(v.find("nz")->value(0)) && !std::signbit(v.find("nz")->value(0)));
}

TEST(MeshPlyErrors, RandomCorruptionNeverCrashes) {
  std::mt19937_64 rng(7);
  std::size_t rejected = 0, runs = 0;
  for (const char* name : kFixtures) {
    const std::string bytes = slurp(fixture(name));
    for (int trial = 0; trial < 400; ++trial) {
      std::string s = bytes;
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int f = 0; f < flips; ++f) s[rng() % s.size()] = static_cast<char>(rng() % 256);
      ++runs;
      try {
        const Mesh m = read_mesh_from_memory(s, name);
        // Whatever was accepted is consistent and can be used and written.
        (void)m.triangles();
        (void)write_ply_to_string(m, PlyEncoding::ascii);
      } catch (const MeshError&) {
        ++rejected;
      }
    }
  }
  EXPECT_GT(rejected, runs / 10);
}

}  // namespace
