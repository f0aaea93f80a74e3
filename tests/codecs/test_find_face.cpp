// FIND_FACE's direction grid (src/codecs/common/find_face.hpp): the face lists'
// completeness, and that the builder's quick rejection of far faces leaves
// them exactly the exhaustive test's lists.
#include <gtest/gtest.h>

#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "codecs/common/find_face.hpp"
#include "normpack/research/catalogue.hpp"
#include "test_support.hpp"

namespace {

using normpack::CellLists;
using normpack::CubeGrid;

struct GridCase {
  const char* base;
  int resolution;
};
void PrintTo(const GridCase& c, std::ostream* os) { *os << c.base << " at resolution " << c.resolution; }

class FaceLists : public ::testing::TestWithParam<GridCase> {};

// Every face tested against every cell, as the builder did before it
// rejected far faces by their caps.
CellLists exhaustive_lists(const CubeGrid& grid, const normpack::Polyhedron& p) {
  CellLists lists;
  lists.offsets.push_back(0);
  for (std::uint32_t cell = 0; cell < grid.cells(); ++cell) {
    const CubeGrid::Shape s = grid.shape(cell);
    for (std::uint32_t f = 0; f < p.faces.size(); ++f) {
      const normpack::Triangle& t = p.faces[f];
      if (normpack::distance_to_triangle(s.center, p.vertices[t[0]], p.vertices[t[1]], p.vertices[t[2]]) <= s.radius)
        lists.items.push_back(f);
    }
    lists.offsets.push_back(static_cast<std::uint32_t>(lists.items.size()));
  }
  return lists;
}

TEST_P(FaceLists, EqualTheExhaustiveTest) {
  const auto [base, resolution] = GetParam();
  const normpack::Polyhedron p = normpack::make_polyhedron(base);
  const CubeGrid grid(resolution);
  const CellLists fast = normpack::build_face_lists(grid, p), slow = exhaustive_lists(grid, p);
  ASSERT_EQ(fast.offsets.size(), slow.offsets.size());
  for (std::uint32_t c = 0; c < grid.cells(); ++c) {
    const std::vector<std::uint32_t> a(fast.items.begin() + fast.offsets[c], fast.items.begin() + fast.offsets[c + 1]);
    const std::vector<std::uint32_t> b(slow.items.begin() + slow.offsets[c], slow.items.begin() + slow.offsets[c + 1]);
    ASSERT_EQ(a, b) << base << " cell " << c;
    ASSERT_FALSE(a.empty()) << base << " cell " << c;
  }
}

// Independently of how the lists are built: the face that contains a
// direction is listed in the direction's cell (random directions, and
// directions on the base's vertices and edges, where cells meet faces'
// boundaries): every face holding it.
TEST_P(FaceLists, ListTheFaceHoldingEveryDirection) {
  const auto [base, resolution] = GetParam();
  const normpack::Polyhedron p = normpack::make_polyhedron(base);
  const CubeGrid grid(resolution);
  const CellLists lists = normpack::build_face_lists(grid, p);
  const normpack::FaceLocator locator(p);
  std::vector<normpack::Vec3> probes;
  std::mt19937_64 rng(7);
  for (int k = 0; k < 20000; ++k) probes.push_back(normpack_test::random_unit(rng));
  for (const normpack::Triangle& t : p.faces)
    for (int e = 0; e < 3; ++e) {
      const normpack::Vec3 a = p.vertices[t[e]], b = p.vertices[t[(e + 1) % 3]];
      probes.push_back(a);
      for (const double w : {0.5, 1e-9, 0.25}) probes.push_back(normpack::normalized((1 - w) * a + w * b));
    }
  std::size_t holders = 0;
  for (const normpack::Vec3& n : probes) {
    const std::uint32_t c = grid.cell(n);
    for (std::uint32_t f = 0; f < p.faces.size(); ++f) {
      if (!normpack::FaceLocator::inside(locator.face(f), n)) continue;
      ++holders;
      bool listed = false;
      for (std::uint32_t k = lists.offsets[c]; k < lists.offsets[c + 1]; ++k) listed |= lists.items[k] == f;
      EXPECT_TRUE(listed) << base << ": face " << f << " holds (" << n.x << ", " << n.y << ", " << n.z
                          << ") but cell " << c << " does not list it";
    }
  }
  EXPECT_GE(holders, probes.size());  // every direction is in some face
}

INSTANTIATE_TEST_SUITE_P(Bases, FaceLists,
                         ::testing::Values(GridCase{"icosahedron", 64}, GridCase{"covering-34", 64},
                                           GridCase{"covering-130", 32}, GridCase{"lattice-115", 24},
                                           GridCase{"octahedron", 7}, GridCase{"tetrahedron", 32},
                                           GridCase{"triakis-tetrahedron", 16}),
                         [](const auto& info) {
                           std::string s = std::string(info.param.base) + "_" + std::to_string(info.param.resolution);
                           for (char& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

}  // namespace
