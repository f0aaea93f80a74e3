// The refinements of the paper's two methods: the meshes actually built have
// the sizes of Eq. 8 and Eq. 10, the level of Eq. 9 is the largest that fits,
// and the barycentric layout splits the bits as section 4.3 says.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <unordered_set>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "normpack/codec.hpp"
#include "normpack/research/refine.hpp"
#include "test_support.hpp"

using namespace normpack;

namespace {

using Key = std::tuple<std::uint64_t, std::uint64_t, std::uint64_t>;
Key bits_of(Vec3 v) {
  return {std::bit_cast<std::uint64_t>(v.x), std::bit_cast<std::uint64_t>(v.y), std::bit_cast<std::uint64_t>(v.z)};
}

std::size_t distinct_by_value(const std::vector<Vec3>& vs) {
  std::set<Key> keys;
  for (const Vec3& v : vs) keys.insert(bits_of(v));
  return keys.size();
}

// The smallest angle between two of the points, through a grid of cells of
// side `cell` (points closer than `cell` share a cell or touch one): exact
// when the answer is below `cell`, else it returns at least `cell`.
double min_separation(const std::vector<Vec3>& vs, double cell) {
  std::map<std::tuple<long, long, long>, std::vector<std::size_t>> grid;
  auto cell_of = [&](Vec3 v) {
    return std::tuple<long, long, long>{std::lround(std::floor(v.x / cell)), std::lround(std::floor(v.y / cell)),
                                        std::lround(std::floor(v.z / cell))};
  };
  for (std::size_t i = 0; i < vs.size(); ++i) grid[cell_of(vs[i])].push_back(i);
  double best = cell;
  for (std::size_t i = 0; i < vs.size(); ++i) {
    const auto [x, y, z] = cell_of(vs[i]);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({x + dx, y + dy, z + dz});
          if (it == grid.end()) continue;
          for (std::size_t j : it->second)
            if (j != i) best = std::min(best, norm(vs[i] - vs[j]));
        }
  }
  return best;
}

const char* const kBases[] = {"tetrahedron", "octahedron", "icosahedron", "cube", "dodecahedron",
                              "rhombicuboctahedron", "covering-17", "covering-34", "disdyakis-triacontahedron"};

}  // namespace

// ---- Eq. 8, 9, 10 as numbers ----------------------------------------------------

TEST(Counts, FormulasMatchThePapersTable1) {
  // Table 1's unique counts, recomputed by hand from Eq. 8 and Eq. 10.
  EXPECT_EQ(subdivision_vertex_count(24, 4), 3074u);      // cube, 12 bits
  EXPECT_EQ(subdivision_vertex_count(24, 6), 49154u);     // cube, 16 bits
  EXPECT_EQ(subdivision_vertex_count(8, 5), 4098u);       // 4^5 * 8 / 2 + 2
  EXPECT_EQ(subdivision_vertex_count(8, 4), 1026u);       // octahedron, 12 bits
  EXPECT_EQ(subdivision_vertex_count(30, 6), 61442u);     // covering 17, 16 bits
  EXPECT_EQ(barycentric_vertex_count(24, 31), 11534u);    // cube, 16 bits: c = 5
  EXPECT_EQ(barycentric_vertex_count(8, 63), 15878u);     // octahedron, 16 bits: c = 6
  EXPECT_EQ(barycentric_vertex_count(80, 255), 2601002u); // rhombicuboctahedron, 24 bits: c = 8
  EXPECT_EQ(barycentric_vertex_count(64, 511), 8355874u); // covering 34, 24 bits: c = 9
  EXPECT_EQ(barycentric_vertex_count(20, 1), 12u);        // d = 1 is the base itself
  // Large budgets do not overflow.
  EXPECT_EQ(barycentric_vertex_count(256, 32767), 256ull * 32767 * 32767 / 2 + 2);
  EXPECT_EQ(subdivision_vertex_count(256, 12), (256ull << 24) / 2 + 2);
}

TEST(Counts, SubdivisionLevelIsTheLargestThatFits) {
  for (std::uint64_t F : {4u, 8u, 12u, 20u, 24u, 30u, 60u, 64u, 80u, 120u, 126u, 256u}) {
    for (unsigned b = 1; b <= 32; ++b) {
      SCOPED_TRACE(::testing::Message() << "F = " << F << ", b = " << b);
      const std::uint64_t codes = std::uint64_t{1} << b;
      const auto level = subdivision_level_for_bits(F, b);
      if (F / 2 + 2 > codes) {
        EXPECT_FALSE(level.has_value());
        continue;
      }
      ASSERT_TRUE(level.has_value());
      EXPECT_LE(subdivision_vertex_count(F, *level), codes);
      EXPECT_GT(subdivision_vertex_count(F, *level + 1), codes) << "level + 1 fits too";
      // The paper's Eq. 9 in floating point, where it is not on a boundary.
      const long double x = std::log((std::ldexp(1.0L, static_cast<int>(b) + 1) - 4) / F) / std::log(4.0L);
      if (std::abs(x - std::round(x)) > 1e-9) EXPECT_EQ(*level, static_cast<int>(std::floor(x)));
    }
  }
  // An exact boundary: F = 12 at b = 3 is 12/2 + 2 = 8 = 2^3 codes, level 0.
  EXPECT_EQ(subdivision_level_for_bits(12, 3), 0);
  // 16 and 12 bits of Table 1.
  EXPECT_EQ(subdivision_level_for_bits(24, 16), 6);
  EXPECT_EQ(subdivision_level_for_bits(8, 12), 4);
  EXPECT_EQ(subdivision_level_for_bits(60, 12), 3);  // dodecahedron*: 1922
  EXPECT_EQ(subdivision_level_for_bits(64, 16), 5);  // covering 34: 32770
  EXPECT_FALSE(subdivision_level_for_bits(24, 0).has_value());
  EXPECT_FALSE(subdivision_level_for_bits(0, 16).has_value());
}

TEST(Counts, BarycentricLayoutSplitsTheBitsAsThePaper) {
  for (std::uint64_t F : {4u, 8u, 20u, 24u, 30u, 60u, 64u, 80u, 120u, 126u, 256u}) {
    const unsigned face_bits = static_cast<unsigned>(std::ceil(std::log2(static_cast<double>(F))));
    for (unsigned b = 0; b <= 40; ++b) {
      SCOPED_TRACE(::testing::Message() << "F = " << F << ", b = " << b);
      const auto layout = barycentric_layout_for_bits(F, b);
      if (b < face_bits + 2 || b > 32) {
        EXPECT_FALSE(layout.has_value());
        continue;
      }
      ASSERT_TRUE(layout.has_value());
      EXPECT_EQ(layout->face_bits, face_bits);
      EXPECT_EQ(layout->coord_bits, (b - face_bits) / 2);
      EXPECT_EQ(layout->d, (1u << layout->coord_bits) - 1);
      EXPECT_GE(layout->d, 1u);
      // Every code (face, u, v) fits the budget.
      EXPECT_LE(layout->face_bits + 2 * layout->coord_bits, b);
      EXPECT_LE(F, std::uint64_t{1} << layout->face_bits);
    }
  }
  // Table 1's cells.
  EXPECT_EQ(barycentric_layout_for_bits(24, 16)->d, 31u);
  EXPECT_EQ(barycentric_layout_for_bits(8, 16)->d, 63u);
  EXPECT_EQ(barycentric_layout_for_bits(80, 16)->d, 15u);
  EXPECT_EQ(barycentric_layout_for_bits(80, 24)->d, 255u);
  EXPECT_EQ(barycentric_layout_for_bits(80, 24)->face_bits, 7u);
  EXPECT_EQ(barycentric_layout_for_bits(64, 24)->d, 511u);
  EXPECT_EQ(barycentric_layout_for_bits(64, 24)->face_bits, 6u);
  EXPECT_EQ(barycentric_layout_for_bits(256, 24)->face_bits, 8u);
  EXPECT_EQ(barycentric_layout_for_bits(256, 32)->d, 4095u);
  EXPECT_EQ(barycentric_layout_for_bits(4, 32)->d, 32767u);
  EXPECT_FALSE(barycentric_layout_for_bits(256, 9).has_value());
  EXPECT_TRUE(barycentric_layout_for_bits(256, 10).has_value());
  EXPECT_FALSE(barycentric_layout_for_bits(24, 33).has_value());
}

// ---- the meshes actually built -------------------------------------------------

TEST(Subdivide, BuildsEq8DistinctVerticesAndASoundMesh) {
  for (const char* name : kBases) {
    const Polyhedron base = make_polyhedron(name);
    for (int level = 0; level <= 4; ++level) {
      SCOPED_TRACE(::testing::Message() << name << " level " << level);
      const SubdivisionMesh mesh = subdivide(base, level);
      ASSERT_EQ(mesh.level(), level);
      EXPECT_EQ(mesh.vertices.size(), subdivision_vertex_count(base.faces.size(), level));
      EXPECT_EQ(distinct_by_value(mesh.vertices), mesh.vertices.size());
      // No two distinct vertices nearly coincide either.
      EXPECT_GT(min_separation(mesh.vertices, 1e-6), 1e-7);
      for (int l = 0; l <= level; ++l) EXPECT_EQ(mesh.faces[l].size(), base.faces.size() << (2 * l));
      // The base keeps its indices.
      for (std::size_t i = 0; i < base.vertices.size(); ++i) EXPECT_EQ(mesh.vertices[i], base.vertices[i]);
      const Polyhedron leaf{"leaf", mesh.vertices, mesh.faces.back()};
      const auto problem = validate(leaf);
      EXPECT_FALSE(problem.has_value()) << *problem;
    }
  }
  EXPECT_THROW(subdivide(make_polyhedron("cube"), -1), std::invalid_argument);
  EXPECT_THROW(subdivide(make_polyhedron("cube"), 14), std::invalid_argument);
}

TEST(Subdivide, ChildrenFollowTheDocumentedOrder) {
  const Polyhedron base = make_polyhedron("icosahedron");
  const SubdivisionMesh mesh = subdivide(base, 2);
  for (int l = 0; l < 2; ++l)
    for (std::size_t f = 0; f < mesh.faces[l].size(); ++f) {
      const Triangle& t = mesh.faces[l][f];
      const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
      const Vec3 ab = subdivision_midpoint(a, b), bc = subdivision_midpoint(b, c), ca = subdivision_midpoint(c, a);
      const std::vector<std::array<Vec3, 3>> expected{{a, ab, ca}, {ab, b, bc}, {ca, bc, c}, {ab, bc, ca}};
      for (int k = 0; k < 4; ++k) {
        const Triangle& child = mesh.faces[l + 1][4 * f + k];
        for (int m = 0; m < 3; ++m) EXPECT_EQ(mesh.vertices[child[m]], expected[k][m]);
      }
    }
  // Midpoints are symmetric in their arguments, bit for bit.
  std::mt19937_64 rng(7);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 a = normpack_test::random_unit(rng), b = normpack_test::random_unit(rng);
    EXPECT_EQ(subdivision_midpoint(a, b), subdivision_midpoint(b, a));
  }
}

// The table's numbering (docs/codes.md): each level's midpoints in order of
// first use, faces in order and their sides ab, bc, ca; against an edge map
// built the plain way (subdivide finds midpoints by edge numbers instead).
TEST(Subdivide, NumbersMidpointsInOrderOfFirstUse) {
  std::vector<std::pair<const char*, int>> cases;
  for (const char* name : kBases) cases.push_back({name, 4});
  cases.push_back({"covering-17", 6});
  for (const auto& [name, level] : cases) {
    SCOPED_TRACE(::testing::Message() << name << " level " << level);
    const Polyhedron base = make_polyhedron(name);
    std::vector<Vec3> vertices = base.vertices;
    std::vector<Triangle> faces = base.faces;
    const SubdivisionMesh mesh = subdivide(base, level);
    for (int l = 0; l < level; ++l) {
      std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
      const auto mid = [&](std::uint32_t a, std::uint32_t b) {
        const auto [it, inserted] = midpoint.try_emplace(std::minmax(a, b), static_cast<std::uint32_t>(vertices.size()));
        if (inserted) vertices.push_back(subdivision_midpoint(vertices[a], vertices[b]));
        return it->second;
      };
      std::vector<Triangle> children;
      for (const Triangle& t : faces) {
        const std::uint32_t ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
        children.insert(children.end(), {Triangle{t[0], ab, ca}, Triangle{ab, t[1], bc}, Triangle{ca, bc, t[2]},
                                         Triangle{ab, bc, ca}});
      }
      faces = std::move(children);
      ASSERT_EQ(mesh.faces[l + 1], faces) << "level " << l + 1;
    }
    ASSERT_EQ(mesh.vertices, vertices);
  }
}

TEST(Barycentric, MeshHasEq10DistinctVerticesAndIsSound) {
  for (const char* name : kBases) {
    const Polyhedron base = make_polyhedron(name);
    for (std::uint32_t d : {1u, 2u, 3u, 7u, 15u, 16u}) {
      SCOPED_TRACE(::testing::Message() << name << " d " << d);
      const Polyhedron mesh = barycentric_mesh(base, d);
      EXPECT_EQ(mesh.vertices.size(), barycentric_vertex_count(base.faces.size(), d));
      EXPECT_EQ(distinct_by_value(mesh.vertices), mesh.vertices.size());
      EXPECT_GT(min_separation(mesh.vertices, 1e-6), 1e-7) << "a shared lattice point was not merged";
      EXPECT_EQ(mesh.faces.size(), base.faces.size() * d * d);
      const auto problem = validate(mesh);
      EXPECT_FALSE(problem.has_value()) << *problem;
    }
  }
  EXPECT_THROW(barycentric_mesh(make_polyhedron("cube"), 0), std::invalid_argument);
}

// At d = 1 the refinement is the base (its corners re-normalised, so equal
// to the last bit or two, not bit for bit).
TEST(Barycentric, MeshAtDOneIsTheBase) {
  for (const char* name : kBases) {
    const Polyhedron base = make_polyhedron(name);
    const Polyhedron mesh = barycentric_mesh(base, 1);
    ASSERT_EQ(mesh.vertices.size(), base.vertices.size()) << name;
    for (const Vec3& v : base.vertices) {
      double best = 1;
      for (const Vec3& w : mesh.vertices) best = std::min(best, norm(v - w));
      EXPECT_LE(best, 1e-15) << name;
    }
    EXPECT_NEAR(certify_mesh(mesh.vertices, mesh.faces).error_bound, error_bound(base), 1e-11) << name;
  }
}

TEST(Barycentric, CanonicalPointsOnSharedEdgesAreBitIdentical) {
  // Every lattice point on a base edge computed from either face gives the
  // same bits (else barycentric_mesh could not merge them).
  for (const char* name : {"icosahedron", "covering-34", "rhombicuboctahedron"}) {
    const Polyhedron base = make_polyhedron(name);
    const auto faces = canonical_faces(base);
    const std::uint32_t d = 255;
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> users;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      EXPECT_LT(faces[f].id[0], faces[f].id[1]);
      EXPECT_LT(faces[f].id[1], faces[f].id[2]);
      for (int z = 0; z < 3; ++z) {
        const int p = z == 0 ? 1 : 0, q = z == 2 ? 1 : 2;
        users[{faces[f].id[p], faces[f].id[q]}].push_back(f);
      }
    }
    for (const auto& [edge, fs] : users) {
      ASSERT_EQ(fs.size(), 2u);
      for (std::uint32_t t = 0; t <= d; ++t) {
        Vec3 pts[2];
        for (int s = 0; s < 2; ++s) {
          const CanonicalFace& f = faces[fs[s]];
          double w[3];
          for (int k = 0; k < 3; ++k) w[k] = f.id[k] == edge.first ? d - t : f.id[k] == edge.second ? t : 0;
          pts[s] = barycentric_point(f, w[0], w[1], w[2]);
        }
        ASSERT_EQ(pts[0], pts[1]) << name << " edge " << edge.first << "-" << edge.second << " t " << t;
      }
    }
  }
}

// The codec's decoded directions are the refined vertices: as many distinct
// ones as Eq. 10 (barycentric) and Eq. 8 (subdivision) say.
TEST(Counts, DistinctDecodedDirectionsMatchTheFormulas) {
  struct Case { const char* method; const char* base; unsigned bits; };
  for (const Case& c : {Case{"barycentric", "icosahedron", 12}, Case{"barycentric", "cube", 16},
                        Case{"barycentric", "octahedron", 14}, Case{"barycentric", "covering-34", 16},
                        Case{"barycentric", "rhombicuboctahedron", 16}, Case{"subdivision", "icosahedron", 12},
                        Case{"subdivision", "covering-17", 16}, Case{"subdivision", "cube", 10}}) {
    SCOPED_TRACE(::testing::Message() << c.method << "/" << c.base << "/" << c.bits);
    const auto codec = make_codec({c.method, c.base, c.bits});
    const std::uint64_t F = make_polyhedron(c.base).faces.size();
    const std::uint64_t expected =
        std::string(c.method) == "barycentric"
            ? barycentric_vertex_count(F, barycentric_layout_for_bits(F, c.bits)->d)
            : subdivision_vertex_count(F, *subdivision_level_for_bits(F, c.bits));
    std::set<Key> directions;
    for (std::uint64_t code = 0; code < (std::uint64_t{1} << c.bits); ++code)
      if (codec->is_valid(static_cast<std::uint32_t>(code)))
        directions.insert(bits_of(codec->direction(static_cast<std::uint32_t>(code))));
    EXPECT_EQ(directions.size(), expected);
    EXPECT_EQ(codec->unique_normals(), expected);
  }
}
