// The per-base data the barycentric SIMD kernels read (kernels/barycentric_tables.hpp,
// BarycentricTables), built once from a codec's FIND_FACE grid, canonical
// faces and weight vectors. Shared by the barycentric codec and the
// dense-barycentric one, whose encoders make the same decisions on the same
// lattice and differ only in how they number its points (`owners`). Pinned
// in memory: the tables point into its vectors. Immutable after construction.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "codecs/common/find_face.hpp"
#include "kernels/barycentric_tables.hpp"
#include "util/huge_page_allocator.hpp"
#include "normpack/research/refine.hpp"

namespace normpack {

// The least distance from the origin of a face plane (h of the float
// decode's allowance, docs/bounds.md).
inline double least_plane_distance(const std::vector<CanonicalFace>& faces) {
  double h = 1;
  for (const CanonicalFace& f : faces) {
    const Vec3* v = f.v;
    h = std::min(h, std::abs(triple(v[0], v[1], v[2])) / norm(cross(v[1] - v[0], v[2] - v[0])));
  }
  return h;
}

// The largest ratio, over faces, of the longest edge to the plane's distance
// from the origin. A candidate point of the encoder (weights within 2 of the
// input's scaled weights, which sum to d as its own do) lies within 4 e / d
// of the input's projection onto the face plane, e the longest edge, and two
// points of a plane at distance h that far apart subtend at most 2 atan(2 e
// / (d h)) at the origin: below 80 degrees when this ratio is at most 0.4 d.
inline double largest_edge_to_plane_ratio(const std::vector<CanonicalFace>& faces) {
  double r = 0;
  for (const CanonicalFace& f : faces) {
    const Vec3* v = f.v;
    const double e = std::max({norm(v[1] - v[0]), norm(v[2] - v[1]), norm(v[0] - v[2])});
    r = std::max(r, e * norm(cross(v[1] - v[0], v[2] - v[0])) / std::abs(triple(v[0], v[1], v[2])));
  }
  return r;
}

class BarycentricKernelData {
 public:
  // owners: per face, 7 entries owner | p0 << 24 | p1 << 26 (see
  // BarycentricTables): which face names a point inside the face, on the
  // edge opposite slot z (1 + z), or at the corner of slot k (4 + k), and
  // which of this face's slots give that face's weights 0 and 1.
  BarycentricKernelData(const GridFaceLocator& locator, const std::vector<CanonicalFace>& faces,
                        const std::vector<std::array<Vec3, 3>>& weights, std::vector<std::uint32_t> owners,
                        std::uint32_t coord_bits, std::uint32_t d)
      : owners_(std::move(owners)) {
    const std::uint32_t F = static_cast<std::uint32_t>(faces.size());
    for (std::uint32_t f = 0; f < F; ++f) {
      const FaceLocator::Face& lf = locator.locator().face(f);
      for (const Vec3& v : {lf.e0, lf.e1, lf.e2}) locate_.insert(locate_.end(), {v.x, v.y, v.z});
      for (const Vec3& v : weights[f]) weight_table_.insert(weight_table_.end(), {v.x, v.y, v.z});
      for (const Vec3& v : faces[f].v) corner_table_.insert(corner_table_.end(), {v.x, v.y, v.z});
    }
    // The float filter's tables and error constants (kernels/barycentric_encode.cpp).
    // It tests faces with their weight vectors, so it runs only where they
    // are the locator's edge planes (any consistently oriented base).
    const std::uint32_t stride = std::max<std::uint32_t>(64, F);
    columns_.assign(18 * std::size_t{stride}, 0.0f);
    tables_.float_corners = columns_.data() + 9 * std::size_t{stride};
    tables_.column_stride = stride;
    rows_.assign(std::size_t{F} << simd::kFaceRowShift, 0.0f);
    tables_.face_rows = rows_.data();
    double weight_norm = 0;
    bool planes_match = true;
    for (std::uint32_t f = 0; f < F; ++f) {
      const FaceLocator::Face& lf = locator.locator().face(f);
      for (int s = 0; s < 3; ++s) {
        const Vec3 w = weights[f][s], v = faces[f].v[s];
        planes_match = planes_match && (w == lf.e0 || w == lf.e1 || w == lf.e2);
        weight_norm = std::max(weight_norm, norm(w));
        const double wv[3] = {w.x, w.y, w.z}, vv[3] = {v.x, v.y, v.z};
        for (int a = 0; a < 3; ++a) {
          columns_[(3 * s + a) * std::size_t{stride} + f] = static_cast<float>(wv[a]);
          columns_[(9 + 3 * s + a) * std::size_t{stride} + f] = static_cast<float>(vv[a]);
          rows_[(std::size_t{f} << simd::kFaceRowShift) + 4 * s + a] = static_cast<float>(wv[a]);
          rows_[(std::size_t{f} << simd::kFaceRowShift) + simd::kFaceCornerRows + 4 * s + a] =
              static_cast<float>(vv[a]);
        }
      }
    }
    plane_distance_ = least_plane_distance(faces);
    const CellLists& lists = locator.lists();
    bool lists_fit = lists.items.size() < (1u << 27);
    // The filter's lists: each cell's faces deepest first, by how far inside
    // each the cell's centre lies (the least of its signed distances to the
    // face's edge planes), so that a lane's face is most often the first it
    // tests. The filter takes only a face a lane is clearly inside, which no
    // other face contains, so the order changes no decision; the reference
    // and the double kernel keep the ascending lists, whose first containing
    // face is FaceLocator::find's.
    // Each list's first face also rides in its word when the offsets and
    // faces fit (BarycentricTables::first_face_in_word), which spares the
    // kernel a gather that waits on the word's (docs/performance-log.md has the
    // measurement). Every offset is below the item count, so 16 bits hold it.
    const bool first_in_word = lists.items.size() < (1u << 16) && F <= (1u << 12);
    filter_items_.assign(lists.items.begin(), lists.items.end());
    for (std::size_t c = 0; c + 1 < lists.offsets.size(); ++c) {
      const std::uint32_t b = lists.offsets[c], n = lists.offsets[c + 1] - b;
      // Every cell lists a face (the faces cover the sphere); an empty list
      // would leave the kernel's first face undefined, so it turns the filter off.
      lists_fit = lists_fit && n < 16 && n > 0;
      if (n > 1) {
        const Vec3 centre = locator.grid().shape(static_cast<std::uint32_t>(c)).center;
        const auto depth = [&](std::uint32_t f) {
          const FaceLocator::Face& e = locator.locator().face(f);
          return std::min({dot(e.e0, centre) / norm(e.e0), dot(e.e1, centre) / norm(e.e1),
                           dot(e.e2, centre) / norm(e.e2)});
        };
        std::stable_sort(filter_items_.begin() + b, filter_items_.begin() + b + n,
                         [&](std::uint32_t f, std::uint32_t g) { return depth(f) > depth(g); });
      }
      const std::uint32_t first = first_in_word && n > 0 ? filter_items_[b] << 20 : 0;
      cell_words_.push_back(first | b << 4 | n);
    }
    tables_.first_face_in_word = first_in_word;
    tables_.weight_norm_max = static_cast<float>(weight_norm);
    // The encoder's sines |n x p| / |p| (kernels/barycentric_encode.cpp, pass 3). A float
    // lattice point p = q0 v0 + q1 v1 + q2 v2 is off by 4u d sqrt(3) at
    // most (vertex, product and two sums, u each per component), and has
    // length at least d h, h the plane distance: e = 4 sqrt(3) u / h
    // relative (with room, 4.0001). n's components are each within 8u of
    // the exact unit vector's (14u as a vector), and each
    // component of n x p, one product and one fused multiply-subtract, within
    // 2u |n| |p| + u of itself (3.5u |p| as a vector, and u |n x p|): so |n x
    // p| / |p| is off by at most (18 + e/u) u absolute plus, with the
    // roundings of the squares and sums below the two square roots it stands
    // for (1.5u each), (e/u + 4) u relative, rho. A squared sine is then off
    // by 2 sin delta + 3 delta^2 + 3 rho sin^2 (rho^2 and 2 rho delta sin
    // inside the room), as ClearlyNearerRatio takes it.
    const double e_u = 4.0001 * std::sqrt(3.0) / plane_distance_;
    tables_.sine_delta_u = static_cast<float>(18 + e_u);
    tables_.sine_rel_u = static_cast<float>(3 * (e_u + 4) + 1);
    // The filter orders candidates by sine (kernels/barycentric_encode.cpp, pass 3), which
    // orders them as the reference's chords do only while the nearest is
    // within 90 degrees of the input: so it runs only where every candidate
    // is within 80 (coarse lattices on large faces, such as d below 13 on
    // the tetrahedron, take the double kernel; without this check random
    // hulls at d = 1 to 3 encode about a seventh of their inputs wrongly).
    const bool candidates_near = largest_edge_to_plane_ratio(faces) <= 0.4 * d;
    if (planes_match && lists_fit && weight_norm <= 1 && candidates_near) {
      tables_.columns = columns_.data();
      tables_.cell_words = cell_words_.data();
      tables_.filter_items = filter_items_.data();
    }
    tables_.resolution = locator.grid().resolution();
    tables_.offsets = lists.offsets.data();
    tables_.items = lists.items.data();
    tables_.locate = locate_.data();
    tables_.weights = weight_table_.data();
    tables_.corners = corner_table_.data();
    tables_.owners = owners_.data();
    tables_.faces = F;
    tables_.coord_bits = coord_bits;
    tables_.d = d;
  }
  BarycentricKernelData(const BarycentricKernelData&) = delete;
  BarycentricKernelData& operator=(const BarycentricKernelData&) = delete;

  const simd::BarycentricTables& tables() const { return tables_; }
  // BarycentricTables::dense_first_face_code and dense_interior.
  void number_densely(std::uint32_t first_face_code, std::uint32_t interior) {
    tables_.dense_first_face_code = first_face_code;
    tables_.dense_interior = interior;
  }
  // The least distance of a face plane from the origin (h of the float
  // decode's allowance, docs/bounds.md).
  double plane_distance() const { return plane_distance_; }

 private:
  std::vector<std::uint32_t> owners_;
  std::vector<double> locate_, weight_table_, corner_table_;
  std::vector<float> columns_;  // the float filter's per-face columns, and decode's corners
  HugePageVector<float> rows_;  // the same floats by face (BarycentricTables::face_rows), 64-byte aligned
  std::vector<std::uint32_t> cell_words_, filter_items_;  // the float filter's cell lists
  double plane_distance_ = 1;  // least_plane_distance(faces)
  simd::BarycentricTables tables_;
};

}  // namespace normpack
