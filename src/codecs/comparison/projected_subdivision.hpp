// Recursive 4-to-1 subdivision of a base polyhedron's faces with the new
// vertices projected onto the sphere, walked without a table: the face
// hierarchy of the Octahedron (Botsch et al. 2002) and PNORMS (Oliveira and
// Buxton 2006) methods, whose representatives are the faces' unit normals.
//
// A face at level l below base face f is named by l base-4 digits, the most
// significant first; digit c picks child c in refine.hpp's order
// (a, m_ab, m_ca), (m_ab, b, m_bc), (m_ca, m_bc, c), (m_ab, m_bc, m_ca), with
// m_ab = normalize(a + b) as subdivision_midpoint computes it, so every face
// here is bit for bit the face of subdivide(base, l).
#pragma once

#include <array>
#include <cstdint>

#include "codecs/common/find_face.hpp"
#include "normpack/research/polyhedron.hpp"
#include "normpack/research/refine.hpp"

namespace normpack::projected {

using Tri = std::array<Vec3, 3>;

inline Tri child(const Tri& t, unsigned digit) {
  const Vec3 ab = subdivision_midpoint(t[0], t[1]), bc = subdivision_midpoint(t[1], t[2]),
             ca = subdivision_midpoint(t[2], t[0]);
  switch (digit) {
    case 0: return {t[0], ab, ca};
    case 1: return {ab, t[1], bc};
    case 2: return {ca, bc, t[2]};
    default: return {ab, bc, ca};
  }
}

// The face `digits` (levels digits, 2 bits each) below `base`.
inline Tri face(Tri t, std::uint64_t digits, int levels) {
  for (int l = levels - 1; l >= 0; --l) t = child(t, static_cast<unsigned>((digits >> (2 * l)) & 3));
  return t;
}

// Descends `levels` levels from base triangle t (which contains n), returning
// the digits of the leaf face that contains n; the leaf is left in t.
inline std::uint64_t descend(Vec3 n, Tri& t, int levels) {
  std::uint64_t digits = 0;
  for (int l = 0; l < levels; ++l) {
    const Vec3 ab = subdivision_midpoint(t[0], t[1]), bc = subdivision_midpoint(t[1], t[2]),
               ca = subdivision_midpoint(t[2], t[0]);
    unsigned c = 3;
    if (triple(n, ab, ca) >= 0) c = 0, t = {t[0], ab, ca};
    else if (triple(n, bc, ab) >= 0) c = 1, t = {ab, t[1], bc};
    else if (triple(n, ca, bc) >= 0) c = 2, t = {ca, bc, t[2]};
    else t = {ab, bc, ca};
    digits = (digits << 2) | c;
  }
  return digits;
}

inline Tri base_face(const Polyhedron& p, std::size_t f) {
  const Triangle& t = p.faces[f];
  return {p.vertices[t[0]], p.vertices[t[1]], p.vertices[t[2]]};
}

}  // namespace normpack::projected
