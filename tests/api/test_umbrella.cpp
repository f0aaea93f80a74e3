// The umbrella header, first and alone: it must compile on its own and give
// an application every part of the user API (codecs, the frontier, meshes,
// the .npk format, the version) with no private header.
#include "normpack/normpack.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace {

TEST(Umbrella, HoldsTheWholeUserApi) {
  const auto choice = normpack::fewest_bits_for_error(normpack::radians(1.0), true);
  ASSERT_TRUE(choice);
  const auto codec = normpack::make_codec(choice->spec);
  EXPECT_FALSE(normpack::codec_methods().empty());

  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n";
  const normpack::Mesh mesh = normpack::read_mesh_from_memory(obj, "triangle.obj");
  ASSERT_TRUE(mesh.has_normals());
  const auto normals = mesh.normals();
  const auto file = normpack::write_npk(*codec, normals);
  ASSERT_TRUE(normpack::is_npk(file));
  const auto back = normpack::read_npk(file);
  ASSERT_EQ(back.normals.size(), normals.size());
  for (const auto& n : back.normals)
    EXPECT_LE(normpack::angle_between(normpack::to_vec3(n), {0, 0, 1}), codec->error_bound() + codec->float_allowance());

  EXPECT_EQ(std::string(NORMPACK_VERSION_STRING), std::to_string(NORMPACK_VERSION_MAJOR) + "." +
                                                      std::to_string(NORMPACK_VERSION_MINOR) + "." +
                                                      std::to_string(NORMPACK_VERSION_PATCH));
}

}  // namespace
