// Subdivision and barycentric refinements (their bounds: src/bounds/bounds.cpp).
#include "normpack/research/refine.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <unordered_map>

namespace normpack {

// ---- Subdivision -----------------------------------------------------------

std::uint64_t subdivision_vertex_count(std::uint64_t base_faces, int level) {
  return (base_faces << (2 * level)) / 2 + 2;
}

std::optional<int> subdivision_level_for_bits(std::uint64_t base_faces, unsigned bits) {
  if (bits == 0 || bits > 40 || base_faces == 0) return std::nullopt;
  // Eq. 9 in integers, so that no log rounding can pick a level one too high:
  // the largest s with 4^s F / 2 + 2 <= 2^b.
  const std::uint64_t codes = std::uint64_t{1} << bits;
  if (subdivision_vertex_count(base_faces, 0) > codes) return std::nullopt;
  int s = 0;
  while (subdivision_vertex_count(base_faces, s + 1) <= codes) ++s;
  return s;
}

SubdivisionMesh subdivide(const Polyhedron& base, int level) {
  if (level < 0 || level > 13) throw std::invalid_argument("subdivision level must be 0..13");
  SubdivisionMesh mesh;
  mesh.vertices = base.vertices;
  mesh.faces.push_back(base.faces);
  // Each level's edges, so that a midpoint is found by its edge's number,
  // not by hashing its endpoints: an edge runs from u to v as first met; a
  // face's edges are those of its sides ab, bc, ca. A parent edge e's halves
  // are the child edges 2e (from u) and 2e + 1 (to v); the three inside
  // parent face f are 2E + 3f + (0: ab-ca, 1: bc-ab, 2: ca-bc).
  struct Edge {
    std::uint32_t u, v;
  };
  std::vector<Edge> edges;
  std::vector<std::array<std::uint32_t, 3>> face_edges;
  {
    std::unordered_map<std::uint64_t, std::uint32_t> number;
    for (const Triangle& t : base.faces) {
      std::array<std::uint32_t, 3> e{};
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = t[k], b = t[(k + 1) % 3];
        const auto [it, inserted] = number.try_emplace((std::uint64_t{std::min(a, b)} << 32) | std::max(a, b),
                                                       static_cast<std::uint32_t>(edges.size()));
        if (inserted) edges.push_back({a, b});
        e[k] = it->second;
      }
      face_edges.push_back(e);
    }
  }
  for (int l = 0; l < level; ++l) {
    const auto& parents = mesh.faces.back();
    const bool last = l + 1 == level;
    std::vector<Triangle> children;
    children.reserve(parents.size() * 4);
    // Midpoints numbered in order of first use (faces in order, sides ab,
    // bc, ca), as docs/codes.md gives the table.
    std::vector<std::uint32_t> midpoint(edges.size(), UINT32_MAX);
    std::vector<Edge> next_edges;
    std::vector<std::array<std::uint32_t, 3>> next_face_edges;
    if (!last) {
      next_edges.resize(2 * edges.size() + 3 * parents.size());
      next_face_edges.reserve(4 * parents.size());
    }
    const auto half = [&](std::uint32_t e, std::uint32_t from) { return edges[e].u == from ? 2 * e : 2 * e + 1; };
    for (std::size_t f = 0; f < parents.size(); ++f) {
      const Triangle& t = parents[f];
      const std::array<std::uint32_t, 3>& e = face_edges[f];
      std::uint32_t m[3];
      for (int k = 0; k < 3; ++k) {
        if (midpoint[e[k]] == UINT32_MAX) {
          midpoint[e[k]] = static_cast<std::uint32_t>(mesh.vertices.size());
          mesh.vertices.push_back(subdivision_midpoint(mesh.vertices[t[k]], mesh.vertices[t[(k + 1) % 3]]));
        }
        m[k] = midpoint[e[k]];
      }
      const std::uint32_t ab = m[0], bc = m[1], ca = m[2];
      children.push_back({t[0], ab, ca});
      children.push_back({ab, t[1], bc});
      children.push_back({ca, bc, t[2]});
      children.push_back({ab, bc, ca});
      if (last) continue;
      for (int k = 0; k < 3; ++k) {
        next_edges[2 * e[k]] = {edges[e[k]].u, m[k]};
        next_edges[2 * e[k] + 1] = {m[k], edges[e[k]].v};
      }
      const auto inner = static_cast<std::uint32_t>(2 * edges.size() + 3 * f);
      next_edges[inner] = {ab, ca}, next_edges[inner + 1] = {bc, ab}, next_edges[inner + 2] = {ca, bc};
      next_face_edges.push_back({half(e[0], t[0]), inner, half(e[2], t[0])});
      next_face_edges.push_back({half(e[0], t[1]), half(e[1], t[1]), inner + 1});
      next_face_edges.push_back({inner + 2, half(e[1], t[2]), half(e[2], t[2])});
      next_face_edges.push_back({inner + 1, inner + 2, inner});
    }
    mesh.faces.push_back(std::move(children));
    edges = std::move(next_edges);
    face_edges = std::move(next_face_edges);
  }
  return mesh;
}

// ---- Barycentric -----------------------------------------------------------

std::optional<BarycentricLayout> barycentric_layout_for_bits(std::uint64_t base_faces, unsigned bits) {
  if (base_faces == 0 || bits > 32) return std::nullopt;
  const unsigned face_bits = base_faces <= 1 ? 0 : static_cast<unsigned>(std::bit_width(base_faces - 1));
  if (bits < face_bits + 2) return std::nullopt;
  BarycentricLayout layout;
  layout.face_bits = face_bits;
  layout.coord_bits = (bits - face_bits) / 2;
  layout.d = (std::uint32_t{1} << layout.coord_bits) - 1;
  return layout;
}

std::uint64_t barycentric_vertex_count(std::uint64_t base_faces, std::uint64_t d) {
  return base_faces * d * d / 2 + 2;
}

std::vector<CanonicalFace> canonical_faces(const Polyhedron& base) {
  std::vector<CanonicalFace> out;
  out.reserve(base.faces.size());
  for (const Triangle& t : base.faces) {
    CanonicalFace f{};
    std::array<std::uint32_t, 3> ids = t;
    std::sort(ids.begin(), ids.end());
    for (int k = 0; k < 3; ++k) {
      f.id[k] = ids[k];
      f.v[k] = base.vertices[ids[k]];
    }
    out.push_back(f);
  }
  return out;
}

void barycentric_lattice_points(const CanonicalFace& f, std::uint32_t d, std::vector<Vec3>& out) {
  out.resize(static_cast<std::size_t>(d + 1) * (d + 2) / 2);
  for (std::uint32_t i = 0; i <= d; ++i)
    for (std::uint32_t j = 0; i + j <= d; ++j)
      out[barycentric_lattice_index(i, j, d)] = barycentric_point(f, i, j, d - i - j);
}

Polyhedron barycentric_mesh(const Polyhedron& base, std::uint32_t d) {
  if (d == 0) throw std::invalid_argument("barycentric frequency d must be at least 1");
  struct BitsHash {
    std::size_t operator()(const std::array<std::uint64_t, 3>& k) const {
      return std::hash<std::uint64_t>()(k[0] * 0x9E3779B97F4A7C15ull ^ k[1] * 0xC2B2AE3D27D4EB4Full ^ k[2]);
    }
  };
  Polyhedron mesh;
  mesh.name = base.name + "/barycentric-d" + std::to_string(d);
  std::unordered_map<std::array<std::uint64_t, 3>, std::uint32_t, BitsHash> index_of;
  std::vector<Vec3> p;
  std::vector<std::uint32_t> id;
  for (const CanonicalFace& f : canonical_faces(base)) {
    barycentric_lattice_points(f, d, p);
    id.resize(p.size());
    for (std::size_t n = 0; n < p.size(); ++n) {
      const std::array<std::uint64_t, 3> key{std::bit_cast<std::uint64_t>(p[n].x),
                                             std::bit_cast<std::uint64_t>(p[n].y),
                                             std::bit_cast<std::uint64_t>(p[n].z)};
      auto [it, inserted] = index_of.try_emplace(key, static_cast<std::uint32_t>(mesh.vertices.size()));
      if (inserted) mesh.vertices.push_back(p[n]);
      id[n] = it->second;
    }
    const bool flip = triple(f.v[0], f.v[1], f.v[2]) < 0;
    auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      if (flip) std::swap(b, c);
      mesh.faces.push_back({a, b, c});
    };
    for (std::uint32_t i = 0; i < d; ++i)
      for (std::uint32_t j = 0; i + j < d; ++j) {
        // (i+1, j), (i, j+1), (i, j) runs counter-clockwise when v0 v1 v2 does.
        add(id[barycentric_lattice_index(i + 1, j, d)], id[barycentric_lattice_index(i, j + 1, d)], id[barycentric_lattice_index(i, j, d)]);
        if (i + j + 1 < d)
          add(id[barycentric_lattice_index(i + 1, j + 1, d)], id[barycentric_lattice_index(i, j + 1, d)], id[barycentric_lattice_index(i + 1, j, d)]);
      }
  }
  return mesh;
}

}  // namespace normpack
