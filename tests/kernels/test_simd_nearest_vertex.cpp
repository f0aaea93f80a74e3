// The nearest-vertex search that the subdivision encode kernel repeats in
// float: the grid search returns the nearest vertex (so never farther than
// the paper's Algorithm 3), on bases with wide faces too; and the grid's
// FIND_FACE, which the barycentric kernels repeat, returns the paper's face.
#include <gtest/gtest.h>

#include "codecs/common/find_face.hpp"
#include "core/codec_core.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/refine.hpp"
#include "simd_test_util.hpp"
#include "test_support.hpp"

using namespace normpack;
using namespace simd_test;

namespace {

using normpack_test::label;
using normpack_test::test_name;

// The grid search returns the nearest vertex, checked by brute force over
// every code, on bases whose refinements are not all acute too; and so is
// never farther than Algorithm 3 (the face descent of the paper).
TEST(Subdivision, GridSearchIsNearestAndNeverFartherThanAlgorithm3) {
  for (const Config c : {Config{"subdivision", "tetrahedron", 10}, Config{"subdivision", "cube", 12},
                         Config{"subdivision", "covering-17", 11}, Config{"subdivision", "octahedron", 12}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    EXPECT_TRUE(codec->encodes_nearest());
    const Polyhedron base = make_polyhedron(c.base);
    const SubdivisionMesh mesh = subdivide(base, *subdivision_level_for_bits(base.faces.size(), c.bits));
    const FaceLocator locator(base);
    const auto algorithm3 = [&](Vec3 n) {
      std::size_t f = locator.find(n);
      for (int l = 0; l < mesh.level(); ++l) {
        const Triangle& inner = mesh.faces[l + 1][4 * f + 3];
        const Vec3 ab = mesh.vertices[inner[0]], bc = mesh.vertices[inner[1]], ca = mesh.vertices[inner[2]];
        std::size_t child = 3;
        if (triple(n, ab, ca) >= 0) child = 0;
        else if (triple(n, bc, ab) >= 0) child = 1;
        else if (triple(n, ca, bc) >= 0) child = 2;
        f = 4 * f + child;
      }
      const Triangle& leaf = mesh.faces.back()[f];
      std::uint32_t best = leaf[0];
      for (int k = 1; k < 3; ++k)
        if (dot(n, mesh.vertices[leaf[k]]) > dot(n, mesh.vertices[best])) best = leaf[k];
      return best;
    };
    std::mt19937_64 rng(11);
    for (int s = 0; s < 20000; ++s) {
      const Vec3 n = random_unit(rng);
      double best = 10;
      for (const Vec3& v : mesh.vertices) best = std::min(best, angle_between(n, v));
      const std::uint32_t got = core(*codec).encode_unit(n);
      ASSERT_LE(angle_between(n, codec->direction(got)), best + 1e-13) << label(c);
      ASSERT_LE(angle_between(n, codec->direction(got)), angle_between(n, mesh.vertices[algorithm3(n)]) + 1e-13)
          << label(c);
    }
  }
}

// Bases whose faces reach more than 90 degrees from a vertex (the
// tetrahedron's, 125 degrees at a far edge's midpoint), at budgets where the
// candidate search's caps are small: a face pruned by its vertices' reach
// alone once left out the nearest vertex, 3x to 258x beyond the bound from
// 14 to 24 bits. Brute force by dot product over every vertex.
TEST(Subdivision, GridSearchIsNearestOnBasesWithWideFaces) {
  for (const Config c : {Config{"subdivision", "tetrahedron", 16}, Config{"subdivision", "triakis-tetrahedron", 16}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    ASSERT_TRUE(codec->encodes_nearest()) << label(c);
    std::vector<Vec3> dirs;
    for (std::uint32_t code = 0; codec->is_valid(code); ++code) dirs.push_back(codec->direction(code));
    std::vector<Vec3> probes{{-0x1.c453d90f057a2p-4, -0x1.fcde5430e6296p-1, 0.0},  // the counterexample
                             {-0x1.43d136248491p-2, -0x1.e5b9d136c6d98p-1, 0.0}};
    const Polyhedron base = make_polyhedron(c.base);
    for (const Triangle& t : base.faces)
      for (int k = 0; k < 3; ++k) {
        const Vec3 a = base.vertices[t[k]], b = base.vertices[t[(k + 1) % 3]], o = base.vertices[t[(k + 2) % 3]];
        for (const double w : {0.3, 0.5, 0.7}) probes.push_back(normalized(normalized(w * a + (1 - w) * b) + 0.05 * o));
      }
    std::mt19937_64 rng(17);
    for (std::size_t s = 0; s < 3000 / normpack_test::scale(); ++s) probes.push_back(random_unit(rng));
    for (const Vec3& n : probes) {
      double best = -2;
      for (const Vec3& v : dirs) best = std::max(best, dot(n, v));
      const Vec3 u = normalized(n);
      EXPECT_GE(dot(u, codec->direction(core(*codec).encode_unit(u))), best / norm(n) - 1e-14)
          << label(c) << " at (" << n.x << ", " << n.y << ", " << n.z << ")";
    }
  }
}

// The grid's FIND_FACE returns the paper's face for every input, including
// those on edges and corners.
TEST(FindFace, GridLocatorMatchesTheScan) {
  for (const char* name : {"covering-34", "icosahedron", "octahedron", "tetrahedron", "disdyakis-triacontahedron"}) {
    const Polyhedron p = make_polyhedron(name);
    const FaceLocator scan(p);
    const GridFaceLocator grid(p);
    std::mt19937_64 rng(5);
    std::vector<Vec3> probes;
    for (int s = 0; s < 100000; ++s) probes.push_back(random_unit(rng));
    for (const Triangle& t : p.faces)
      for (int k = 0; k < 3; ++k) {
        const Vec3 a = p.vertices[t[k]], b = p.vertices[t[(k + 1) % 3]];
        probes.push_back(a);
        for (double w : {0.5, 0.25, 1e-9}) probes.push_back(normalized(w * a + (1 - w) * b));
        probes.push_back(to_vec3(jiggle(normalized(a + b), rng)));
      }
    for (const Vec3& n : probes) ASSERT_EQ(grid.find(n), scan.find(n)) << name;
  }
}

}  // namespace
