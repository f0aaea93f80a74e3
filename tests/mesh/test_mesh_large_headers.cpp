// Headers of a million lines (elements, properties, comments) are read in
// time linear in their size. tests/CMakeLists.txt gives this file's tests a
// TIMEOUT of a few seconds: a reader that compares each new name with every
// earlier one takes minutes here, and fails by that timeout.
#include <gtest/gtest.h>

#include <string>

#include "mesh_test_util.hpp"
#include "normpack/mesh.hpp"

using namespace normpack;
using namespace normpack_test;

namespace {

constexpr std::size_t kLines = 1'000'000;

std::string ply_start(const char* encoding = "binary_little_endian") {
  return std::string("ply\nformat ") + encoding + " 1.0\n";
}

TEST(MeshLargeHeaders, MillionEmptyElements) {
  std::string s = ply_start();
  for (std::size_t i = 0; i < kLines; ++i) s += "element e" + std::to_string(i) + " 0\n";
  s += "end_header\n";
  const Mesh m = read_mesh_from_memory(s, "elements.ply");
  ASSERT_EQ(m.elements.size(), kLines);
  EXPECT_EQ(m.elements.back().name, "e" + std::to_string(kLines - 1));
}

TEST(MeshLargeHeaders, MillionElementsWithADuplicateAtTheEnd) {
  std::string s = ply_start();
  for (std::size_t i = 0; i < kLines; ++i) s += "element e" + std::to_string(i) + " 0\n";
  s += "element e0 0\nend_header\n";
  const MeshError e = expect_bad(s, "dup.ply", "duplicate element 'e0'");
  EXPECT_EQ(e.line(), kLines + 3);
}

TEST(MeshLargeHeaders, MillionProperties) {
  std::string s = ply_start("ascii") + "element vertex 1\n";
  for (std::size_t i = 0; i < kLines; ++i) s += "property uchar p" + std::to_string(i) + "\n";
  s += "end_header\n";
  for (std::size_t i = 0; i < kLines; ++i) s += "1 ";
  s += "\n";
  const Mesh m = read_mesh_from_memory(s, "properties.ply");
  ASSERT_EQ(m.elements.size(), 1u);
  ASSERT_EQ(m.elements[0].properties.size(), kLines);
  EXPECT_EQ(m.elements[0].properties.back().value(0), 1.0);
}

TEST(MeshLargeHeaders, MillionPropertiesWithADuplicateAtTheEnd) {
  std::string s = ply_start() + "element vertex 0\n";
  for (std::size_t i = 0; i < kLines; ++i) s += "property float p" + std::to_string(i) + "\n";
  s += "property list uchar int p0\nend_header\n";
  expect_bad(s, "dup.ply", "duplicate property 'p0' in element 'vertex'");
}

TEST(MeshLargeHeaders, MillionLineCommentBlock) {
  std::string s = ply_start() + "element vertex 0\nproperty float x\n";
  for (std::size_t i = 0; i < kLines; ++i) s += "comment line " + std::to_string(i) + "\n";
  s += "property float y\nproperty float z\nend_header\n";
  const Mesh m = read_mesh_from_memory(s, "comments.ply");
  ASSERT_EQ(m.comments.size(), kLines);
  EXPECT_EQ(m.comments.back().text, " line " + std::to_string(kLines - 1));
  EXPECT_EQ(m.comments.back().property, 1u);
}

TEST(MeshLargeHeaders, MillionLineOffAndObjComments) {
  std::string off = "OFF\n";
  std::string obj;
  for (std::size_t i = 0; i < kLines; ++i) {
    off += "# c\n";
    obj += "# c\n";
  }
  off += "3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  obj += "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_EQ(read_mesh_from_memory(off, "c.off").vertex_count(), 3u);
  const Mesh m = read_mesh_from_memory(obj, "c.obj");
  EXPECT_EQ(m.vertex_count(), 3u);
  EXPECT_EQ(m.comments.size(), kLines);
}

// The writer places each comment where it was read, once: a header of
// elements and comments interleaved is written back as it was, in time
// linear in its lines.
TEST(MeshLargeHeaders, ElementsAndCommentsInterleavedWriteBackAsTheyWere) {
  std::string s = ply_start() + "comment first\n";
  for (std::size_t i = 0; i < kLines / 2; ++i) {
    s += "element e" + std::to_string(i) + " 0\ncomment after e" + std::to_string(i) + "\n";
    if (i % 2 == 0) s += "property uchar a\ncomment after a\nproperty uchar b\n";
  }
  s += "comment last\nend_header\n";
  const Mesh m = read_mesh_from_memory(s, "interleaved.ply");
  EXPECT_EQ(write_ply_to_string(m, PlyEncoding::binary_little_endian), s);
}

}  // namespace
