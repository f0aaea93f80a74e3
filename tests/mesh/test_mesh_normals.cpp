// Vertex normals, and every mesh of shared/data/meshes read with its counts.
#include <gtest/gtest.h>

#include <cmath>

#include "mesh_test_util.hpp"
#include "normpack/mesh.hpp"

using namespace normpack;
using namespace normpack_test;

namespace {

using Tri = std::array<std::uint32_t, 3>;

double length(Float3 f) { return norm(to_vec3(f)); }

TEST(MeshNormals, CubeCornersPointOutwardAlongTheDiagonal) {
  const Mesh m = read_mesh(fixture("cube_ascii.ply"));
  for (NormalWeighting w : {NormalWeighting::area, NormalWeighting::angle}) {
    const VertexNormals vn = compute_vertex_normals(m, w);
    EXPECT_EQ(vn.degenerate_faces, 0u);
    EXPECT_EQ(vn.zero_normal_count(), 0u);
    const auto p = m.positions();
    for (std::size_t i = 0; i < 8; ++i) {
      const Vec3 out = normalized(p[i] - Vec3{0.5, 0.5, 0.5});
      // Angle weighting is symmetric at a cube corner; area weighting depends
      // on how the quads were split but stays in the corner's octant.
      if (w == NormalWeighting::angle) {
        EXPECT_NEAR(dot(to_vec3(vn.normals[i]), out), 1.0, 1e-6) << i;
      } else {
        EXPECT_GT(dot(to_vec3(vn.normals[i]), out), 0.9) << i;
      }
      EXPECT_NEAR(length(vn.normals[i]), 1.0, 1e-6);
    }
  }
}

TEST(MeshNormals, AreaWeightsAndDegenerateFaces) {
  // A big triangle in z=0 and a small one tilted, sharing vertex 0.
  const std::vector<Vec3> p = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, -1, 0}, {0, 0, 1}, {5, 5, 5}};
  const std::vector<Tri> t = {{0, 1, 2}, {0, 3, 4}, {1, 1, 2}, {0, 1, 1}, {0, 1, 5}, {1, 2, 0}};
  // {0,1,5}: (10,0,0) x (5,5,5) = (0,-50,50).
  VertexNormals a = compute_vertex_normals(p, std::span<const Tri>(t.data(), 2), NormalWeighting::area);
  const Vec3 expect0 = normalized(Vec3{0, 0, 100} + Vec3{-1, 0, 0});
  EXPECT_NEAR(dot(to_vec3(a.normals[0]), expect0), 1.0, 1e-7);
  EXPECT_EQ(a.zero_normal_vertices, (std::vector<std::size_t>{5}));
  VertexNormals b = compute_vertex_normals(p, std::span<const Tri>(t.data(), 2), NormalWeighting::angle);
  const Vec3 angle0 = normalized(Vec3{0, 0, kPi / 2} + Vec3{-kPi / 2, 0, 0});
  EXPECT_NEAR(dot(to_vec3(b.normals[0]), angle0), 1.0, 1e-7);

  // Repeated indices and a zero-area (collinear) face are skipped and counted.
  const std::vector<Vec3> q = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  const std::vector<Tri> u = {{0, 1, 2}, {0, 0, 3}, {0, 1, 3}};
  const VertexNormals c = compute_vertex_normals(q, u);
  EXPECT_EQ(c.degenerate_faces, 2u);
  EXPECT_EQ(c.zero_normal_vertices, (std::vector<std::size_t>{2}));
  EXPECT_EQ(c.normals[3], (Float3{0, 0, 1}));
  EXPECT_EQ(c.normals[2], (Float3{0, 0, 0}));

  // Two opposite faces cancel: a zero normal, reported.
  const std::vector<Tri> flip = {{0, 1, 3}, {0, 3, 1}};
  const VertexNormals d = compute_vertex_normals(q, flip);
  EXPECT_EQ(d.zero_normal_count(), 4u);

  const std::vector<Tri> bad = {{0, 1, 9}};
  EXPECT_THROW(compute_vertex_normals(q, bad), std::invalid_argument);
}

TEST(MeshNormals, StripStitchingTrianglesAreDegenerate) {
  const Mesh m = read_mesh_from_memory(
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n1 1 0\n6 0 1 2 2 3 3\n",
      "s.ply");
  const MeshTriangles t = m.triangles();
  EXPECT_EQ(t.strip_triangles, 4u);
  const VertexNormals vn = compute_vertex_normals(m);
  EXPECT_EQ(vn.degenerate_faces, 3u);
  EXPECT_EQ(vn.zero_normal_count(), 1u);  // vertex 3 is only in stitching triangles
}

struct SharedMesh {
  const char* file;
  std::size_t vertices, triangles, unused, zero_normals;
};

// V and F from shared/data/meshes/README.md. Unused vertices and zero
// normals as measured: besides bun_zipper.ply's 1113 unused vertices (which
// the README notes), the decimated bunnies have unused vertices too (25 and
// 2), and folded pairs of faces (the same three vertices in both windings:
// 81, 69 and 31 pairs) whose normals cancel, leaving 22, 10 and 6 used
// vertices with a zero normal.
const SharedMesh kShared[] = {
    {"bun_zipper.ply", 35947, 69451, 1113, 1113}, {"bun_zipper_res2.ply", 8171, 16301, 25, 47},
    {"bun_zipper_res3.ply", 1889, 3851, 2, 12},    {"bun_zipper_res4.ply", 453, 948, 0, 6},
    {"armadillo.off", 26002, 52000, 0, 0},         {"ChineseDragon-10kv.off", 10000, 19994, 0, 0},
    {"bunny00.off", 37706, 75408, 0, 0},           {"rocker-arm.off", 10044, 20088, 0, 0},
    {"fandisk.off", 6475, 12946, 0, 0},
};

TEST(MeshShared, EveryMeshReadsWithItsCountsAndUnitNormals) {
  NORMPACK_SKIP_WITHOUT_SHARED_MESHES();
  for (const SharedMesh& s : kShared) {
    SCOPED_TRACE(s.file);
    const Mesh m = read_mesh(shared_mesh(s.file));
    EXPECT_EQ(m.vertex_count(), s.vertices);
    const MeshTriangles t = m.triangles();
    EXPECT_EQ(t.vertices.size(), s.triangles);
    EXPECT_EQ(t.polygons_fanned, 0u);
    EXPECT_EQ(t.faces_dropped, 0u);
    const VertexNormals vn = compute_vertex_normals(m);
    EXPECT_EQ(vn.degenerate_faces, 0u);
    // Vertices no face uses.
    std::vector<char> used(m.vertex_count(), 0);
    for (const auto& tr : t.vertices) {
      for (auto i : tr) used[i] = 1;
    }
    const auto unused = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
    EXPECT_EQ(unused, s.unused);
    EXPECT_EQ(vn.zero_normal_count(), s.zero_normals);
    std::vector<char> zero(m.vertex_count(), 0);
    for (std::size_t i : vn.zero_normal_vertices) zero[i] = 1;
    double worst = 0;
    for (std::size_t i = 0; i < vn.normals.size(); ++i) {
      if (!used[i]) EXPECT_TRUE(zero[i]) << i;
      if (zero[i]) {
        EXPECT_EQ(vn.normals[i], (Float3{0, 0, 0}));
      } else {
        worst = std::max(worst, std::abs(length(vn.normals[i]) - 1.0));
      }
    }
    EXPECT_LT(worst, 2e-7);
    // Adding the normals keeps every other column exactly.
    Mesh with = m;
    with.set_normals(vn.normals);
    const Mesh back = read_mesh_from_memory(write_ply_to_string(with, PlyEncoding::binary_little_endian), "b.ply");
    EXPECT_EQ(back.positions(), m.positions());
    EXPECT_EQ(back.normals(), vn.normals);
  }
}

}  // namespace
