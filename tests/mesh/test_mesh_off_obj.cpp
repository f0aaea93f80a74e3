// OFF and OBJ reading, OBJ writing, format detection.
#include <gtest/gtest.h>

#include <cmath>

#include <sstream>

#include "mesh_test_util.hpp"
#include "normpack/mesh.hpp"

using namespace normpack;
using namespace normpack_test;

namespace {

using Tri = std::array<std::uint32_t, 3>;

TEST(MeshOff, PlainOffWithCommentsAndPolygons) {
  const Mesh m = read_mesh(fixture("house.off"));
  EXPECT_EQ(m.source_format, MeshFormat::off);
  EXPECT_EQ(m.vertex_count(), 6u);
  EXPECT_EQ(m.find("vertex")->find("x")->type, ScalarType::float64);
  EXPECT_EQ(m.positions()[5].z, 1e-3);  // the decimal's float64 value
  const MeshTriangles t = m.triangles();
  EXPECT_EQ(t.vertices.size(), 5u);
  EXPECT_EQ(t.polygons_fanned, 1u);
  EXPECT_EQ(t.vertices[2], (Tri{0, 4, 3}));
  // To PLY and back, value-exact.
  const Mesh back = read_mesh_from_memory(write_ply_to_string(m, PlyEncoding::ascii), "house.ply");
  expect_same_data(m, back);
}

TEST(MeshOff, ColoursAndNormals) {
  const Mesh m = read_mesh(fixture("square_cnoff.off"));
  const MeshElement& v = *m.find("vertex");
  ASSERT_EQ(v.properties.size(), 10u);
  EXPECT_TRUE(m.has_normals());
  EXPECT_EQ(m.normals()[2], (Float3{0, 0, 1}));
  EXPECT_EQ(v.find("alpha")->type, ScalarType::uint8);
  EXPECT_EQ(v.find("alpha")->value(2), 128);
  const MeshElement& f = *m.find("face");
  EXPECT_EQ(f.find("red")->type, ScalarType::float64);
  EXPECT_EQ(f.find("red")->value(1), 1.0);
  EXPECT_EQ(f.find("green")->value(0), 0.5);
}

TEST(MeshOff, Errors) {
  struct Case {
    std::string bytes, needle;
    std::size_t line;
  } cases[] = {
      {"", "empty OFF file", 0},
      {"OFF\n", "no vertex and face counts", 1},
      {"OFF\n3\n", "malformed counts line", 2},
      {"OFF\n-3 1 0\n", "counts must be non-negative integers", 2},
      {"OFF\n3 x 0\n", "counts must be non-negative integers", 2},
      {"OFF\n1000000 1 0\n0 0 0\n", "header claims 1000000 vertices and 1 faces, but the file has only 2 more lines", 2},
      {"OFF\n18446744073709551615 18446744073709551615\n", "header claims", 2},
      {"4OFF\n1 0 0\n0 0 0 0\n", "unsupported OFF variant '4OFF'", 1},
      {"OFF BINARY\n", "binary OFF is not supported", 1},
      {"OFF\n2 0 0\n0 0 0\n0 0\n", "vertex 1: expected 3 values, found 2", 4},
      {"OFF\n2 0 0\n0 0 0\n0 0 z\n", "vertex 1: not a number: 'z'", 4},
      {"OFF\n2 0 0\n0 0 0\n0 nan 0\n", "vertex 1: non-finite coordinate", 4},
      {"OFF\n2 1 0\n0 0 0\n0 1 0\n", "truncated: face 0 of 1 missing", 4},
      {"OFF\n3 1 0\n0 0 0\n0 1 0\n#\n\n", "truncated: vertex 2 of 3 missing", 6},
      {"OFF\n3 1 0\n0 0 0\n0 1 0\n", "header claims 3 vertices and 1 faces, but the file has only 3 more lines", 2},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "face 0: 3 corners announced, 2 values on the line", 6},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -2\n", "index '-2' is not a non-negative integer", 6},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\nx 0 1 2\n", "corner count 'x'", 6},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 1\n", "face 0: 2 values after the indices", 6},
      {"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 1 1\n3 0 1 2\n", "face 1: 0 colour values, face 0 has 3", 7},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n4 5\n", "unexpected data after the last face", 7},
      {"COFF\n1 0 0\n0 0 0 1 1\n", "vertex 0: expected 6 or 7 values for COFF, found 5", 3},
  };
  for (const auto& c : cases) {
    const MeshError e = expect_bad(c.bytes, "t.off", c.needle);
    EXPECT_EQ(e.line(), c.line) << c.needle;
  }
  const MeshError e = expect_bad(slurp(fixture("broken_index.off")), "broken_index.off",
                                 "face 0: vertex index 3 out of range (3 vertices)");
  EXPECT_EQ(e.line(), 6u);
  EXPECT_EQ(std::string(e.what()).rfind("broken_index.off:6: ", 0), 0u);
}

TEST(MeshOff, TruncatedAtEveryOffsetNeverCrashes) {
  const std::string bytes = slurp(fixture("square_cnoff.off"));
  const std::size_t last = bytes.rfind('\n', bytes.size() - 2) + 1;
  for (std::size_t cut = 0; cut < last; ++cut) {
    EXPECT_THROW((void)read_mesh_from_memory(bytes.substr(0, cut), "t.off"), MeshError) << cut;
  }
}

TEST(MeshObj, PerCornerNormals) {
  const Mesh m = read_mesh(fixture("cube.obj"));
  EXPECT_EQ(m.source_format, MeshFormat::obj);
  EXPECT_EQ(m.vertex_count(), 8u);
  ASSERT_TRUE(m.has_normals());
  EXPECT_EQ(m.normal_element()->name, "normal");
  EXPECT_EQ(m.normals().size(), 6u);
  EXPECT_EQ(m.normals()[3], (Float3{1, 0, 0}));
  EXPECT_EQ(m.find("vertex")->find("x")->type, ScalarType::float32);
  EXPECT_EQ(m.find("texcoord")->count, 4u);
  ASSERT_EQ(m.comments.size(), 1u);
  EXPECT_EQ(m.comments[0].text, " cube with face normals");

  const MeshTriangles t = m.triangles();
  ASSERT_EQ(t.vertices.size(), 13u);
  ASSERT_EQ(t.normals.size(), 13u);
  EXPECT_EQ(t.polygons_fanned, 6u);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(t.normals[i], (Tri{static_cast<std::uint32_t>(i / 2), static_cast<std::uint32_t>(i / 2),
                                 static_cast<std::uint32_t>(i / 2)}));
  }
  EXPECT_EQ(t.vertices[12], (Tri{0, 3, 2}));
  EXPECT_EQ(t.normals[12], (Tri{0, 0, 0}));
  // Each corner's normal is its face's outward normal.
  const auto p = m.positions();
  const auto n = m.normals();
  for (std::size_t i = 0; i < 12; ++i) {
    const auto& tr = t.vertices[i];
    const Vec3 fn = cross(p[tr[1]] - p[tr[0]], p[tr[2]] - p[tr[0]]);
    EXPECT_GT(dot(fn, to_vec3(n[t.normals[i][0]])), 0) << i;
  }
}

TEST(MeshObj, WriteAndReadBackKeepsTheMapping) {
  const std::string text = slurp(fixture("cube.obj"));
  const Mesh m = read_mesh(fixture("cube.obj"));
  std::ostringstream out;
  write_obj(m, out);
  EXPECT_EQ(out.str(), text);  // the fixture is in the writer's layout
  Mesh changed = m;
  std::vector<Float3> n = m.normals();
  for (auto& v : n) v = {-v.x, -v.y, -v.z};
  changed.set_normals(n);
  std::ostringstream out2;
  write_obj(changed, out2);
  const Mesh back = read_mesh_from_memory(out2.str(), "back.obj");
  EXPECT_EQ(back.normals(), n);
  EXPECT_EQ(back.triangles().normals, m.triangles().normals);
  EXPECT_EQ(back.positions(), m.positions());
}

TEST(MeshObj, FromPlyWithVertexNormals) {
  const Mesh m = read_mesh(fixture("tetra_le.ply"));
  std::ostringstream out;
  write_obj(m, out);
  EXPECT_NE(out.str().find("f 1//1 3//3 2//2\n"), std::string::npos) << out.str();
  const Mesh back = read_mesh_from_memory(out.str(), "t.obj");
  EXPECT_EQ(back.normals(), m.normals());
  EXPECT_EQ(back.positions(), m.positions());
  // Strips become triangles.
  std::ostringstream s;
  write_obj(read_mesh(fixture("strips.ply")), s);
  EXPECT_NE(s.str().find("f 3 2 4\n"), std::string::npos) << s.str();
}

TEST(MeshObj, CommentsWithoutASpaceRoundTripThroughPly) {
  // Found by fuzz_obj: "#text" was written to PLY as "commenttext".
  const std::string obj = "#\xff" "comment\n#  two\n#\n# cr\r# lf\r\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const Mesh m = read_mesh_from_memory(obj, "c.obj");
  ASSERT_EQ(m.comments.size(), 5u);
  EXPECT_EQ(m.comments[0].text, "\xff" "comment");
  EXPECT_EQ(m.comments[3].text, " cr");  // a lone '\r' ends a line, as tinyobjloader reads it
  std::ostringstream o;
  write_obj(m, o);
  EXPECT_EQ(o.str().substr(0, 19), obj.substr(0, 19));  // OBJ out: the comments as they were
  for (PlyEncoding enc : {PlyEncoding::ascii, PlyEncoding::binary_little_endian}) {
    const std::string a = write_ply_to_string(m, enc);
    EXPECT_NE(a.find("\ncomment \xff" "comment\ncomment  two\ncomment\ncomment cr\ncomment lf\n"), std::string::npos)
        << a;
    const Mesh back = read_mesh_from_memory(a, "c.ply");
    EXPECT_EQ(back.comments[0].text, " \xff" "comment");
    EXPECT_EQ(write_ply_to_string(back, enc), a);
  }
  // Line numbers count lone '\r' line ends too.
  EXPECT_EQ(expect_bad("v 0 0 0\rv 0 x 0\n", "r.obj", "'v': not a number: 'x'").line(), 2u);
}

TEST(MeshObj, ListCoordinatesHaveNoObjForm) {
  // PLY can declare x as a list; OBJ cannot hold that: a clear refusal.
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\nproperty float y\nproperty float z\n"
      "end_header\n2 0 1 0 0\n";
  const Mesh m = read_mesh_from_memory(ply, "l.ply");
  std::ostringstream o;
  try {
    write_obj(m, o);
    ADD_FAILURE() << "written: " << o.str();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write l.ply as OBJ: vertex property 'x' is a list, not a number");
  }
  EXPECT_TRUE(o.str().empty());
  // List-typed texture coordinates are left out, as any property OBJ has no place for.
  const Mesh t = read_mesh_from_memory(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "element texcoord 1\nproperty list uchar float u\nproperty float v\nend_header\n0 0 0\n1 0.5 0.25\n",
      "t.ply");
  std::ostringstream ot;
  write_obj(t, ot);
  EXPECT_EQ(ot.str(), "v 0 0 0\n");
}

TEST(MeshObj, Float64TextStaysFloat64) {
  const Mesh m = read_mesh_from_memory("v 0.12345678901234568 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "d.obj");
  EXPECT_EQ(m.find("vertex")->find("x")->type, ScalarType::float64);
  EXPECT_NEAR(m.positions()[0].x, 0.12345678901234568, 1e-16);
}

// OFF normals may have no direction (NaN, infinite): kept bit for bit, as
// PLY's are, while coordinates must be finite.
TEST(MeshOff, NonFiniteNormalsAreKept) {
  const Mesh m = read_mesh_from_memory("NOFF\n3 1 0\n0 0 0 nan 0 0\n1 0 0 0 inf 0\n0 1 0 0 0 1\n3 0 1 2\n", "n.off");
  const auto n = m.normals();
  ASSERT_EQ(n.size(), 3u);
  EXPECT_TRUE(std::isnan(n[0].x));
  EXPECT_TRUE(std::isinf(n[1].y));
  EXPECT_EQ(n[2].z, 1.0f);
}

TEST(MeshObj, Errors) {
  const MeshError e = expect_bad(slurp(fixture("broken_index.obj")), "broken_index.obj",
                                 "face 1: vertex index out of range (3 vertices)");
  EXPECT_EQ(e.line(), 6u);
  expect_bad("v 0 0 0\nf 1 1 1\nf 1//4 1//4 1//4\n", "n.obj", "normal index out of range (0 normals)");
  expect_bad("v 0 0 0\nf -5 1 1\n", "r.obj", "vertex index out of range");
  EXPECT_EQ(expect_bad("v 0 0 0\nv nan 0 0\n", "nan.obj", "'v': non-finite value 'nan'").line(), 2u);
  EXPECT_EQ(expect_bad("v 0 0 0\n\nvn 0 x 0\n", "x.obj", "'vn': not a number: 'x'").line(), 3u);
  // Non-finite normals too (docs/meshes.md): tinyobjloader would read them
  // as finite numbers.
  EXPECT_EQ(expect_bad("v 0 0 0\nvn 0 0 1\nvn inf 0 0\n", "inf.obj", "'vn': non-finite value 'inf'").line(), 3u);
  EXPECT_EQ(expect_bad("v 0 0 0\nvn nan 0 0\n", "nann.obj", "'vn': non-finite value 'nan'").line(), 2u);
  EXPECT_EQ(expect_bad("v 0 0\n", "s.obj", "'v' needs at least 3 values").line(), 1u);
  // Face indices tinyobjloader would read by atoi (wrapping, or stopping at
  // a letter), and faces it would drop.
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\n";
  EXPECT_EQ(expect_bad(tri + "f 1 2 4294967299\n", "w.obj", "an index beyond 32 bits in the corner").line(), 6u);
  EXPECT_EQ(expect_bad(tri + "f 1 2 -4294967293\n", "wn.obj", "an index beyond 32 bits").line(), 6u);
  EXPECT_EQ(expect_bad(tri + "f 1 2 3abc\n", "a.obj", "not an integer index in the corner '3abc'").line(), 6u);
  expect_bad(tri + "f 1/1e5 2/1 3/1\n", "e.obj", "not an integer index in the corner '1/1e5'");
  expect_bad(tri + "f 1//1 2//1 99999999999999999999//1\n", "b.obj", "an index beyond 32 bits");
  expect_bad(tri + "f 1/1/1/1 2 3\n", "four.obj", "more than three indices");
  expect_bad(tri + "f 1/ 2/ 3/\n", "empty.obj", "an empty index");
  EXPECT_EQ(expect_bad(tri + "f 1//1 2//1\n", "two.obj", "'f' needs at least 3 corners, has 2").line(), 6u);
  // What stays good: every corner form, negative (relative) indices.
  const Mesh ok = read_mesh_from_memory(tri + "f 1/1/1 2//1 -1\nf 1/1 2/1 3/1\nf 1 2 3\n", "ok.obj");
  EXPECT_EQ(ok.find("face")->count, 3u);
}

// What an OBJ cannot hold is named, so that a caller can warn; what it
// holds is not.
TEST(MeshObj, OmissionsNameWhatOBJCannotHold) {
  const std::string obj = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nvn 0 0 1\nvt 0 0\nf 1/1/1 2/1/1 3/1/1\n";
  EXPECT_TRUE(obj_omissions(read_mesh_from_memory(obj, "t.obj")).empty());
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nproperty uchar alpha\nelement face 1\nproperty list uchar int vertex_indices\n"
      "property uchar red\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
      "0 0 0 0 0 1 1 2 3 4\n1 0 0 0 0 1 1 2 3 4\n0 1 0 0 0 1 1 2 3 4\n3 0 1 2 9\n0 1\n";
  EXPECT_EQ(obj_omissions(read_mesh_from_memory(ply, "t.ply")),
            (std::vector<std::string>{"vertex.alpha", "face.red", "edge"}));
}

TEST(MeshFormatChoice, ByMagicThenExtension) {
  const std::string ply = slurp(fixture("cube_ascii.ply"));
  EXPECT_EQ(read_mesh_from_memory(ply, "cube.dat").source_format, MeshFormat::ply);
  EXPECT_EQ(read_mesh_from_memory(slurp(fixture("house.off")), "house.txt").source_format, MeshFormat::off);
  EXPECT_EQ(read_mesh_from_memory(slurp(fixture("cube.obj")), "CUBE.OBJ").source_format, MeshFormat::obj);
  expect_bad("hello", "x.stl", "unknown mesh format");
  expect_bad("hello", "x.ply", "not a PLY file");
  expect_bad("hello", "x.off", "not an OFF file");
  EXPECT_EQ(read_mesh_from_memory(slurp(fixture("cube.obj")), "x.ply", MeshFormat::obj).vertex_count(), 8u);
}


// What tinyobjloader reads past is named, by kind, with its count of lines
// and the first: statements without an element, a w other than its
// default, values past the kept ones, colours not every vertex has.
TEST(MeshObj, NotKeptNamesWhatTheReaderLeavesOut) {
  const std::string obj =
      "mtllib a.mtl\no cube\nv 0 0 0 0.5\nv 1 0 0 1\nv 0 1 0 1 0 0\nvt 0 0 0.5\nvt 1 0 0\nvn 0 0 1 7\n"
      "g side\nusemtl red\ns 1\nf 1/1/1 2/1/1 3/1/1\nl 1 2\ng other\nv 0 0 1 2 3\n";
  const Mesh m = read_mesh_from_memory(obj, "n.obj");
  const std::vector<std::string> expected = {
      "'mtllib' lines (1 line, the first on line 1)",
      "'o' lines (1 line, the first on line 2)",
      "the w of 'v' lines (1 line, the first on line 3)",  // line 4's w is 1, the default
      "the w of 'vt' lines (1 line, the first on line 6)",  // line 7's is 0, the default
      "'vn' values past nx ny nz (1 line, the first on line 8)",
      "'g' lines (2 lines, the first on line 9)",
      "'usemtl' lines (1 line, the first on line 10)",
      "'s' lines (1 line, the first on line 11)",
      "'l' lines (1 line, the first on line 13)",
      "'v' values past x y z (neither x y z w nor x y z r g b) (1 line, the first on line 15)",
  };
  EXPECT_EQ(m.not_kept, expected);
  // RGBA: the colour is kept, the fourth value is not.
  EXPECT_EQ(read_mesh_from_memory("v 0 0 0 1 0.5 0 0.25\n", "a.obj").not_kept,
            std::vector<std::string>{"'v' values past x y z r g b (1 line, the first on line 1)"});
  // Keywords quoted byte-safe; past 20 kinds, the rest in one entry.
  std::string many = "v 0 0 0\n\xffg a\n";
  for (int k = 0; k < 24; ++k) many += "k" + std::to_string(k) + " x\nk" + std::to_string(k) + " y\n";
  const Mesh lots = read_mesh_from_memory(many, "k.obj");
  ASSERT_EQ(lots.not_kept.size(), 21u);
  EXPECT_EQ(lots.not_kept[0], "'\\xffg' lines (1 line, the first on line 2)");
  EXPECT_EQ(lots.not_kept[1], "'k0' lines (2 lines, the first on line 3)");
  EXPECT_EQ(lots.not_kept[20], "5 other kinds of statement (10 lines, the first on line 41)");
  // Lost values are always listed; past 1000 kinds of statement, lines are only counted.
  std::string flood = "v 0 0 0\n";
  for (int k = 0; k < 1500; ++k) flood += "s" + std::to_string(k) + "\n";
  flood += "v 0 0 1 2\nvn 0 0 1 5\n";
  const Mesh flooded = read_mesh_from_memory(flood, "f.obj");
  ASSERT_EQ(flooded.not_kept.size(), 23u);
  EXPECT_EQ(flooded.not_kept[20], "the w of 'v' lines (1 line, the first on line 1502)");
  EXPECT_EQ(flooded.not_kept[21], "'vn' values past nx ny nz (1 line, the first on line 1503)");
  EXPECT_EQ(flooded.not_kept[22], "over 980 other kinds of statement (1480 lines, the first on line 22)");
  // A byte order mark is no keyword: the first vertex stays.
  const Mesh bom = read_mesh_from_memory("\xef\xbb\xbfv 5 5 5\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "bom.obj");
  EXPECT_TRUE(bom.not_kept.empty());
  ASSERT_EQ(bom.vertex_count(), 3u);
  EXPECT_EQ(bom.positions()[0].x, 5.0);
  // One vertex's colour is kept, the others' are white (not a loss).
  const MeshElement& v = *m.find("vertex");
  ASSERT_NE(v.find("green"), nullptr);
  EXPECT_EQ(v.find("green")->value(2), 0.0);
  EXPECT_EQ(v.find("green")->value(0), 1.0);
  // A plain OBJ, and PLY and OFF input, lose nothing.
  EXPECT_TRUE(read_mesh(fixture("cube.obj")).not_kept.empty());
  EXPECT_TRUE(read_mesh_from_memory("v 0 0 0 1 0.5 0\nv 1 0 0 0 0 1\n# note\n", "c.obj").not_kept.empty());
  EXPECT_TRUE(read_mesh(fixture("house.off")).not_kept.empty());
  EXPECT_TRUE(read_mesh(fixture("cube_ascii.ply")).not_kept.empty());
}

// Decimal text nearer zero than float64's least subnormal reads as zero of
// its sign; beyond its largest value it is an error that says so, and a
// runaway token is cut in the message.
TEST(MeshOffObj, NumbersAtTheEndsOfDouble) {
  const Mesh off = read_mesh_from_memory("OFF\n1 0 0\n1e-400 -1e-400 4.9e-324\n", "u.off");
  EXPECT_EQ(off.positions()[0].x, 0.0);
  EXPECT_TRUE(std::signbit(off.positions()[0].y));
  EXPECT_EQ(off.positions()[0].z, 4.9e-324);
  EXPECT_EQ(expect_bad("OFF\n2 0 0\n0 0 0\n0 1e400 0\n", "o.off", "vertex 1: value out of range for double: '1e400'")
                .line(),
            4u);
  expect_bad("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 -1e999 1\n", "c.off",
             "face 0: colour '-1e999' out of range for double");
  const std::string runaway(3000, 'z');
  const MeshError e = expect_bad("OFF\n1 0 0\n0 0 " + runaway + "\n", "l.off",
                                 "vertex 0: not a number: '" + runaway.substr(0, 40) + "...' (3000 bytes)");
  EXPECT_LT(std::string(e.what()).size(), 200u);
  const Mesh obj = read_mesh_from_memory("v 1e-400 -1e-400 0\n", "u.obj");
  EXPECT_EQ(obj.positions()[0].x, 0.0);
  EXPECT_EQ(expect_bad("v 0 0 0\nv 1e400 0 0\n", "o.obj", "'v': value out of range for double: '1e400'").line(), 2u);
  expect_bad("v 0 0 0\nvn " + runaway + " 0 0\n", "l.obj", "'vn': not a number: '" + runaway.substr(0, 40) + "...'");
  // One '+' may lead a number, not a sign after it (tinyobjloader would read 0).
  EXPECT_EQ(expect_bad("v +-1 0 0\n", "s.obj", "'v': not a number: '+-1'").line(), 1u);
  expect_bad("OFF\n1 0 0\n0 +-1 0\n", "s.off", "vertex 0: not a number: '+-1'");
  EXPECT_EQ(read_mesh_from_memory("OFF\n1 0 0\n0 +1 0\n", "p.off").positions()[0].y, 1.0);
}

}  // namespace
