// Writes a binary PLY of a torus with V vertices (x y z nx ny nz float, the
// layout of scanned meshes with normals) and 2V triangles: the large input of
// bench/tool-vs-cat.sh. Its normals are the torus's exact ones.
//   make_big_mesh VERTICES OUT.ply
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_big_mesh VERTICES OUT.ply\n");
    return 1;
  }
  const long long wanted = std::atoll(argv[1]);
  if (wanted < 16) {
    std::fprintf(stderr, "make_big_mesh: VERTICES must be at least 16\n");
    return 1;
  }
  // A u x v grid on the torus, u about 2v.
  const auto v = static_cast<std::uint32_t>(std::sqrt(static_cast<double>(wanted) / 2));
  const std::uint32_t u = static_cast<std::uint32_t>(wanted / v);
  const std::uint64_t n = std::uint64_t{u} * v, faces = 2 * n;
  std::FILE* f = std::fopen(argv[2], "wb");
  if (!f) {
    std::perror(argv[2]);
    return 1;
  }
  std::fprintf(f,
               "ply\nformat binary_little_endian 1.0\ncomment torus from normpack bench/make_big_mesh\n"
               "element vertex %llu\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\n"
               "property float ny\nproperty float nz\nelement face %llu\nproperty list uchar int vertex_indices\n"
               "end_header\n",
               static_cast<unsigned long long>(n), static_cast<unsigned long long>(faces));
  const double R = 1.0, r = 0.35, pi = 3.14159265358979323846;
  std::vector<float> row(6 * static_cast<std::size_t>(v));
  for (std::uint32_t i = 0; i < u; ++i) {
    const double a = 2 * pi * i / u;
    for (std::uint32_t j = 0; j < v; ++j) {
      const double b = 2 * pi * j / v;
      const double nx = std::cos(a) * std::cos(b), ny = std::sin(a) * std::cos(b), nz = std::sin(b);
      float* p = &row[6 * static_cast<std::size_t>(j)];
      p[0] = static_cast<float>((R + r * std::cos(b)) * std::cos(a));
      p[1] = static_cast<float>((R + r * std::cos(b)) * std::sin(a));
      p[2] = static_cast<float>(r * nz);
      p[3] = static_cast<float>(nx), p[4] = static_cast<float>(ny), p[5] = static_cast<float>(nz);
    }
    std::fwrite(row.data(), 4, row.size(), f);
  }
  struct __attribute__((packed)) Tri {
    std::uint8_t count;
    std::int32_t idx[3];
  };
  std::vector<Tri> tris(2 * static_cast<std::size_t>(v));
  for (std::uint32_t i = 0; i < u; ++i) {
    for (std::uint32_t j = 0; j < v; ++j) {
      const auto at = [&](std::uint32_t ii, std::uint32_t jj) { return static_cast<std::int32_t>((ii % u) * v + jj % v); };
      tris[2 * j] = {3, {at(i, j), at(i + 1, j), at(i + 1, j + 1)}};
      tris[2 * j + 1] = {3, {at(i, j), at(i + 1, j + 1), at(i, j + 1)}};
    }
    std::fwrite(tris.data(), sizeof(Tri), tris.size(), f);
  }
  if (std::fclose(f) != 0) {
    std::perror(argv[2]);
    return 1;
  }
  std::fprintf(stderr, "%s: %llu vertices, %llu triangles\n", argv[2], static_cast<unsigned long long>(n),
               static_cast<unsigned long long>(faces));
  return 0;
}
