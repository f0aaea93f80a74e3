// Refinements of a base polyhedron for the paper's two methods and their
// sizes (Eq. 8, 9, 10). Their certified bounds: bounds.hpp.
//
// Subdivision (section 4.2): every face split 4-to-1 at its edge midpoints,
// which are projected onto the sphere, `level` times.
// Barycentric (section 4.3): every face (va, vb, vc) refined into the d^2
// triangles of the lattice (i va + j vb + k vc) / d, i + j + k = d, each
// point projected onto the sphere.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "normpack/research/polyhedron.hpp"

namespace normpack {

// ---- Subdivision -----------------------------------------------------------

// Eq. 8: vertices of the level-s refinement, 4^s F / 2 + 2.
std::uint64_t subdivision_vertex_count(std::uint64_t base_faces, int level);

// Eq. 9: the largest level whose vertex count fits `bits` bits, or nullopt
// when even level 0 does not fit.
std::optional<int> subdivision_level_for_bits(std::uint64_t base_faces, unsigned bits);

// The refined polyhedron with its hierarchy.
//
// Vertex numbering (this is the code of the subdivision codec, see
// docs/codes.md): the base vertices keep their indices; then level by level,
// faces in order, edges (a,b), (b,c), (c,a) in order, each edge's midpoint
// takes the next index the first time the edge is met.
// Face numbering: faces[0] are the base faces; the children of face f of
// faces[i] are 4f .. 4f+3 of faces[i+1], in the order
// (a, m_ab, m_ca), (m_ab, b, m_bc), (m_ca, m_bc, c), (m_ab, m_bc, m_ca).
struct SubdivisionMesh {
  std::vector<Vec3> vertices;
  std::vector<std::vector<Triangle>> faces;  // level 0 .. level
  int level() const { return static_cast<int>(faces.size()) - 1; }
};

// Builds the level-`level` refinement. O(4^level F) time and memory.
SubdivisionMesh subdivide(const Polyhedron& base, int level);

// The projected midpoint of a and b, as every part of normpack computes it:
// normalize(a + b). The sum is commutative in floating point, so an edge
// reached from either face yields the same bits.
inline Vec3 subdivision_midpoint(Vec3 a, Vec3 b) { return normalized(a + b); }

// ---- Barycentric -----------------------------------------------------------

// The paper's split of b bits: face id ceil(log2 F) bits, u and v c bits
// each with c = floor((b - face_bits) / 2), d = 2^c - 1.
struct BarycentricLayout {
  unsigned face_bits = 0;
  unsigned coord_bits = 0;  // c
  std::uint32_t d = 0;      // frequency, 2^c - 1
};

// nullopt when b < ceil(log2 F) + 2 or b > 32.
std::optional<BarycentricLayout> barycentric_layout_for_bits(std::uint64_t base_faces, unsigned bits);

// Eq. 10 for any frequency d: distinct lattice points F d^2 / 2 + 2.
std::uint64_t barycentric_vertex_count(std::uint64_t base_faces, std::uint64_t d);

// A base face with its vertices in canonical order (ascending global index),
// so that a lattice point on an edge or corner shared by several faces is
// computed with the same operations, in the same order, from every face:
// its decoded bits are then identical whichever face names it.
struct CanonicalFace {
  std::uint32_t id[3];  // ascending global vertex indices
  Vec3 v[3];            // their positions
};
std::vector<CanonicalFace> canonical_faces(const Polyhedron& base);

// The lattice point with weights i, j, k of the canonical vertices:
// normalize(i v0 + j v1 + k v2), summed left to right.
inline Vec3 barycentric_point(const CanonicalFace& f, double i, double j, double k) {
  const Vec3 s{(i * f.v[0].x + j * f.v[1].x) + k * f.v[2].x,
               (i * f.v[0].y + j * f.v[1].y) + k * f.v[2].y,
               (i * f.v[0].z + j * f.v[1].z) + k * f.v[2].z};
  return normalized(s);
}

// Index of the lattice point (i, j), i weighting v0 and j weighting v1,
// i + j <= d, in barycentric_lattice_points: rows of decreasing length
// d+1, d, ..., 1.
inline std::size_t barycentric_lattice_index(std::size_t i, std::size_t j, std::size_t d) {
  return i * (d + 1) - i * (i - 1) / 2 + j;
}

// Every lattice point of face f, (d + 1)(d + 2) / 2 of them, at
// barycentric_lattice_index(i, j, d). O(d^2).
void barycentric_lattice_points(const CanonicalFace& f, std::uint32_t d, std::vector<Vec3>& out);

// The refined polyhedron as an explicit mesh, shared lattice points merged
// (for criteria checks, counts and tests). O(F d^2) memory.
Polyhedron barycentric_mesh(const Polyhedron& base, std::uint32_t d);

}  // namespace normpack
