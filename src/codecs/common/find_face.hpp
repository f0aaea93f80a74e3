// FIND_FACE (the paper's Algorithm 1) over the faces of a base polyhedron,
// and the constant-time direction grid that replaces its O(F) scan.
//
// The grid is a cube map: a direction n is sent to the cube face of its
// largest component and to the cell (i, j) of an R x R grid over that face's
// gnomonic coordinates (u, v) = (n_p, n_q) / |n_major| in [-1, 1]. Each cell is
// a convex spherical quadrilateral (bounded by four great circles). A cell
// stores a short list of candidates (base faces for FIND_FACE, refined
// vertices for the subdivision codec's nearest-vertex search), built
// conservatively: the cell is widened by kCellMargin in (u, v) before any
// geometry is computed, far more than the rounding of the cell computation
// (about 1e-16), so a direction is always listed in the cell its computed
// coordinates fall into.
//
// CubeGrid::cell is the reference for the SIMD kernels (kernels/nearest_vertex_encode.cpp, barycentric_encode.cpp), which
// repeat its operations in the same order: every target finds the same cell.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "util/huge_page_allocator.hpp"
#include "normpack/research/polyhedron.hpp"

namespace normpack {

// For each face, the three edge-plane normals (inside iff all three dot
// products are >= 0) and the face normal for the fallback.
class FaceLocator {
 public:
  struct Face {
    Vec3 e0, e1, e2, normal;  // e0 = b x c (weight of a), e1 = c x a, e2 = a x b
  };

  explicit FaceLocator(const Polyhedron& p) {
    for (const Triangle& t : p.faces) {
      const Vec3 a = p.vertices[t[0]], b = p.vertices[t[1]], c = p.vertices[t[2]];
      faces_.push_back({cross(b, c), cross(c, a), cross(a, b), face_normal(a, b, c)});
    }
  }

  static bool inside(const Face& e, Vec3 n) { return dot(e.e0, n) >= 0 && dot(e.e1, n) >= 0 && dot(e.e2, n) >= 0; }

  // The first face whose closed spherical triangle contains n; when rounding
  // leaves n in none (within ulps of an edge), the face whose normal is
  // closest to n, as Algorithm 1 does. O(F).
  std::size_t find(Vec3 n) const {
    std::size_t best = 0;
    double best_dot = -2;
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      const Face& e = faces_[f];
      if (inside(e, n)) return f;
      const double d = dot(e.normal, n);
      if (d > best_dot) best_dot = d, best = f;
    }
    return best;
  }

  std::size_t size() const { return faces_.size(); }
  const Face& face(std::size_t f) const { return faces_[f]; }

 private:
  std::vector<Face> faces_;
};

// Candidate lists per cell, compressed: cell c lists items[offsets[c]] ..
// items[offsets[c + 1] - 1], ascending. Every list is non-empty.
struct CellLists {
  // Huge pages when large: the subdivision codec's lists take about 240 MB
  // at 24 bits, read at random (huge_page_allocator.hpp).
  HugePageVector<std::uint32_t> offsets, items;
  std::size_t max_count() const {
    std::size_t m = 0;
    for (std::size_t c = 0; c + 1 < offsets.size(); ++c) m = std::max<std::size_t>(m, offsets[c + 1] - offsets[c]);
    return m;
  }
};

class CubeGrid {
 public:
  // Widening of every cell, in (u, v) units, before its geometry is computed.
  static constexpr double kCellMargin = 1e-9;
  // Added to every angular radius computed while building lists.
  static constexpr double kAngleMargin = 1e-9;

  explicit CubeGrid(int resolution) : r_(resolution), half_(0.5 * resolution) {}

  int resolution() const { return r_; }
  std::uint32_t cells() const { return 6u * static_cast<std::uint32_t>(r_) * static_cast<std::uint32_t>(r_); }

  // The cell of a unit (or any non-zero finite) vector. Cube face 2a + s for
  // major axis a (first of the largest |component|) and s = 1 when that
  // component is negative; (p, q) = (y, z), (z, x), (x, y) for a = 0, 1, 2.
  std::uint32_t cell(Vec3 n) const {
    const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
    double major, p, q, axis;
    if (ax >= ay && ax >= az) major = n.x, p = n.y, q = n.z, axis = 0;
    else if (ay >= az) major = n.y, p = n.z, q = n.x, axis = 1;
    else major = n.z, p = n.x, q = n.y, axis = 2;
    const double inv = 1.0 / std::abs(major);
    const double face = 2 * axis + (major < 0 ? 1.0 : 0.0);
    const double top = r_ - 1;
    const double i = std::min(std::max(std::floor((p * inv + 1.0) * half_), 0.0), top);
    const double j = std::min(std::max(std::floor((q * inv + 1.0) * half_), 0.0), top);
    return static_cast<std::uint32_t>((face * r_ + i) * r_ + j);
  }

  // The widened cell's geometry: unit centre, unit corners (in order around
  // it) and the angular radius of the cap about the centre holding it.
  struct Shape {
    Vec3 center;
    Vec3 corner[4];
    double radius;
  };
  Shape shape(std::uint32_t c) const { return rect(c, 1); }

  // The same for a block of up to b x b cells starting at cell c (clipped to
  // its cube face).
  Shape rect(std::uint32_t c, int b) const {
    const int j = static_cast<int>(c % r_), i = static_cast<int>((c / r_) % r_), face = static_cast<int>(c / (r_ * r_));
    const int i1 = std::min(i + b, r_), j1 = std::min(j + b, r_);
    const double u0 = i / half_ - 1 - kCellMargin, u1 = i1 / half_ - 1 + kCellMargin;
    const double v0 = j / half_ - 1 - kCellMargin, v1 = j1 / half_ - 1 + kCellMargin;
    Shape s;
    s.center = point(face, 0.5 * (u0 + u1), 0.5 * (v0 + v1));
    s.corner[0] = point(face, u0, v0), s.corner[1] = point(face, u1, v0);
    s.corner[2] = point(face, u1, v1), s.corner[3] = point(face, u0, v1);
    s.radius = 0;
    for (const Vec3& k : s.corner) s.radius = std::max(s.radius, angle_between(s.center, k));
    s.radius += kAngleMargin;
    return s;
  }

  // The unit direction of cube face `face` at gnomonic coordinates (u, v).
  static Vec3 point(int face, double u, double v) {
    const int axis = face / 2;
    const double m = face % 2 ? -1.0 : 1.0;
    Vec3 r;
    if (axis == 0) r = {m, u, v};
    else if (axis == 1) r = {v, m, u};
    else r = {u, v, m};
    return normalized(r);
  }

 private:
  int r_;
  double half_;
};

// A bound on the squared chord between directions at most `angle` apart:
// (2 sin(angle / 2))^2 rounded up by far more than its rounding, HUGE_VAL
// from a half circle on. The list builders compare squared chords with it
// instead of taking an arcsine per candidate.
inline double chord2_bound(double angle) {
  if (angle >= std::numbers::pi) return HUGE_VAL;
  const double chord = 2 * std::sin(0.5 * angle);
  return chord * chord * (1 + 1e-12);
}

// Angular distance from unit p to the great-circle arc from a to b (shorter
// than a half circle).
double distance_to_arc(Vec3 p, Vec3 a, Vec3 b);

// Angular distance from unit p to the closed spherical triangle (a, b, c),
// counter-clockwise seen from outside (triple(a, b, c) > 0); 0 inside.
double distance_to_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c);

// For FIND_FACE: each cell lists every face of `p` whose spherical triangle
// comes within the cell's cap (so every face the cell touches), ascending.
CellLists build_face_lists(const CubeGrid& grid, const Polyhedron& p);

// A face-locating grid: FaceLocator::find in O(1). Returns the same face as
// FaceLocator::find for every input: the first listed face containing n is the
// first face containing n, as no other face comes near the cell; a cell that
// lists one face lies inside it with a margin, so no test is needed; and when
// no listed face passes (n within rounding of an edge) the full scan decides.
class GridFaceLocator {
 public:
  explicit GridFaceLocator(const Polyhedron& p, int resolution = 64)
      : locator_(p), grid_(resolution), lists_(build_face_lists(grid_, p)) {}

  std::size_t find(Vec3 n) const {
    const std::uint32_t c = grid_.cell(n);
    const std::uint32_t b = lists_.offsets[c], e = lists_.offsets[c + 1];
    if (e - b == 1) return lists_.items[b];
    for (std::uint32_t k = b; k < e; ++k)
      if (FaceLocator::inside(locator_.face(lists_.items[k]), n)) return lists_.items[k];
    return locator_.find(n);
  }

  const FaceLocator& locator() const { return locator_; }
  const CubeGrid& grid() const { return grid_; }
  const CellLists& lists() const { return lists_; }

 private:
  FaceLocator locator_;
  CubeGrid grid_;
  CellLists lists_;
};

}  // namespace normpack
