// Certificates of refined polyhedra: bound, acuteness, convexity.
#include "normpack/research/certificate.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "geometry/convexity.hpp"
#include "normpack/research/refine.hpp"

namespace normpack {

namespace {

bool acute(Vec3 a, Vec3 b, Vec3 c) {
  return dot(b - a, c - a) > 0 && dot(c - b, a - b) > 0 && dot(a - c, b - c) > 0;
}

struct Partial {
  double s2 = 0;
  bool acute = true, convex = true;
  std::uint64_t faces = 0;
  std::uint32_t worst = Certificate::kNoFace;
  // The lowest face index wins ties, so the worst face does not depend on the
  // order in which threads merge.
  void take_max(double s2_face, std::uint32_t face) {
    if (s2_face > s2 || (s2_face == s2 && face < worst)) s2 = s2_face, worst = face;
  }
  void merge(const Partial& o) {
    take_max(o.s2, o.worst);
    acute = acute && o.acute;
    convex = convex && o.convex;
    faces += o.faces;
  }
};

Certificate finish(const Partial& p) {
  Certificate c;
  c.error_bound = certified_angle_from_sin2(p.s2);
  c.all_acute = p.acute;
  c.convex = p.convex;
  c.faces = p.faces;
  c.worst_face = p.worst;
  return c;
}

}  // namespace

Certificate certify_mesh(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces) {
  Partial total = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, faces.size()), Partial{},
      [&](const tbb::blocked_range<std::size_t>& r, Partial p) {
        for (std::size_t f = r.begin(); f != r.end(); ++f) {
          const Vec3 a = vertices[faces[f][0]], b = vertices[faces[f][1]], c = vertices[faces[f][2]];
          p.s2 = std::max(p.s2, sin2_circumradius(a, b, c));
          p.acute = p.acute && acute(a, b, c);
          ++p.faces;
        }
        return p;
      },
      [](Partial x, const Partial& y) { x.merge(y); return x; });
  // Convexity: pair each edge's two directed copies. They are found by
  // their lower vertex, in about eight passes over ranges of vertices (a
  // mesh of 2^24 vertices has 10^8 copies), each pass bucketing its copies
  // by lower vertex (a counting sort) and matching the few in a bucket by
  // their upper vertex: linear time, and memory a fraction of the mesh's.
  const std::size_t V = vertices.size();
  std::vector<std::uint32_t> start(V + 1, 0);
  for (const Triangle& t : faces)
    for (int k = 0; k < 3; ++k) ++start[std::min(t[k], t[(k + 1) % 3]) + 1];
  struct Copy {
    std::uint32_t upper, face;
    std::uint8_t corner;
  };
  const std::size_t pass = std::max<std::size_t>(std::size_t{1} << 16, 3 * faces.size() / 8);
  std::vector<Copy> copies;
  std::vector<std::uint32_t> fill;
  for (std::size_t lo = 0; lo < V && total.convex;) {
    // The vertices [lo, hi) and their copies' slots.
    std::size_t hi = lo, n = 0;
    while (hi < V && (n == 0 || n + start[hi + 1] <= pass)) n += start[++hi];
    fill.assign(hi - lo + 1, 0);
    for (std::size_t v = lo; v < hi; ++v) fill[v - lo + 1] = fill[v - lo] + start[v + 1];
    copies.resize(n);
    std::vector<std::uint32_t> at(fill.begin(), fill.end() - 1);
    for (std::size_t f = 0; f < faces.size(); ++f)
      for (std::uint8_t k = 0; k < 3; ++k) {
        const std::uint32_t a = faces[f][k], b = faces[f][(k + 1) % 3], low = std::min(a, b);
        if (low < lo || low >= hi) continue;
        copies[at[low - lo]++] = {std::max(a, b), static_cast<std::uint32_t>(f), k};
      }
    for (std::size_t v = lo; v < hi && total.convex; ++v)
      for (std::uint32_t i = fill[v - lo]; i < fill[v - lo + 1] && total.convex; ++i) {
        // The next copy of the same edge, if any, pairs with this one.
        if (copies[i].upper == UINT32_MAX) continue;  // already paired
        std::uint32_t j = i + 1;
        while (j < fill[v - lo + 1] && copies[j].upper != copies[i].upper) ++j;
        if (j == fill[v - lo + 1]) continue;
        const Triangle& s = faces[copies[i].face];
        const Triangle& t = faces[copies[j].face];
        const Vec3 far_t = vertices[t[(copies[j].corner + 2) % 3]];
        const Vec3 far_s = vertices[s[(copies[i].corner + 2) % 3]];
        if (!on_or_below_plane(vertices[s[0]], vertices[s[1]], vertices[s[2]], far_t) ||
            !on_or_below_plane(vertices[t[0]], vertices[t[1]], vertices[t[2]], far_s))
          total.convex = false;
        copies[j].upper = UINT32_MAX;  // paired
      }
    lo = hi;
  }
  return finish(total);
}

namespace {

// The lattice triangles of the listed base faces: bound, acuteness and the
// convexity of every lattice edge inside a face.
Partial certify_lattice_faces(const std::vector<CanonicalFace>& faces, std::span<const std::uint32_t> which,
                              std::uint32_t d) {
  // Tasks are (face, block of rows), so that large frequencies spread over
  // every core even on bases with few faces.
  const std::size_t rows_per_block = std::max<std::size_t>(64, d / 16);
  const std::size_t row_blocks = (d + rows_per_block - 1) / rows_per_block;
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, which.size() * row_blocks, 1), Partial{},
      [&](const tbb::blocked_range<std::size_t>& r, Partial part) {
        // Rows i, i+1 and i+2 of the lattice (row i holds the points (i, j),
        // j = 0 .. d - i): O(d) memory whatever the frequency.
        std::vector<Vec3> rows[3];
        for (auto& row : rows) row.resize(d + 1);
        for (std::size_t task = r.begin(); task != r.end(); ++task) {
          const std::uint32_t f = which[task / row_blocks];
          const std::size_t block = task % row_blocks;
          const CanonicalFace& face = faces[f];
          const std::uint32_t first = static_cast<std::uint32_t>(block * rows_per_block);
          const std::uint32_t last = std::min<std::uint32_t>(d, static_cast<std::uint32_t>((block + 1) * rows_per_block));
          if (first >= last) continue;
          auto fill = [&](std::vector<Vec3>& row, std::uint32_t i) {
            if (i > d) return;
            for (std::uint32_t j = 0; i + j <= d; ++j) row[j] = barycentric_point(face, i, j, d - i - j);
          };
          fill(rows[0], first);
          fill(rows[1], first + 1);
          // Lattice triangles run counter-clockwise when the canonical
          // vertices do; flip the convexity test otherwise.
          const bool ccw = triple(face.v[0], face.v[1], face.v[2]) > 0;
          double s2 = 0;
          bool acute_all = true, convex_all = true;
          for (std::uint32_t i = first; i < last; ++i) {
            const std::vector<Vec3>& r0 = rows[(i - first) % 3];
            const std::vector<Vec3>& r1 = rows[(i - first + 1) % 3];
            std::vector<Vec3>& r2 = rows[(i - first + 2) % 3];
            fill(r2, i + 2);
            for (std::uint32_t j = 0; i + j < d; ++j) {
              const Vec3 a = r1[j], b = r0[j + 1], c = r0[j];
              s2 = std::max(s2, sin2_circumradius(a, b, c));
              acute_all = acute_all && acute(a, b, c);
              if (i + j + 1 < d) {
                const Vec3 ua = r1[j + 1], ub = r1[j], uc = r0[j + 1];
                s2 = std::max(s2, sin2_circumradius(ua, ub, uc));
                acute_all = acute_all && acute(ua, ub, uc);
                // The upper triangle's three neighbours are lower triangles
                // with far vertices (i, j), (i+2, j) and (i, j+2). One plane
                // (outward normal n) serves all three.
                const OutwardPlane plane(ua, ccw ? cross(uc - ua, ub - ua) : cross(ub - ua, uc - ua));
                const Vec3 fars[3] = {c, r2[j], r0[j + 2]};
                for (const Vec3& far : fars)
                  if (!plane.has_on_or_below(far)) convex_all = false;
              }
            }
            part.faces += 2 * static_cast<std::uint64_t>(d - i) - 1;
          }
          part.take_max(s2, f);
          part.acute = part.acute && acute_all;
          part.convex = part.convex && convex_all;
        }
        return part;
      },
      [](Partial x, const Partial& y) { x.merge(y); return x; });
}

}  // namespace

Certificate certify_barycentric_faces(const Polyhedron& base, std::uint32_t d, std::span<const std::uint32_t> which) {
  if (d == 0) throw std::invalid_argument("barycentric frequency d must be at least 1");
  const auto faces = canonical_faces(base);
  for (std::uint32_t f : which)
    if (f >= faces.size())
      throw std::invalid_argument("base " + base.name + " has " + std::to_string(faces.size()) + " faces, not face " +
                                  std::to_string(f));
  return finish(certify_lattice_faces(faces, which, d));
}

Certificate certify_barycentric(const Polyhedron& base, std::uint32_t d) {
  // d = 0 has no lattice triangles: the loops below would certify eps_max = 0.
  if (d == 0) throw std::invalid_argument("barycentric frequency d must be at least 1");
  const auto faces = canonical_faces(base);
  std::vector<std::uint32_t> all(faces.size());
  for (std::uint32_t f = 0; f < all.size(); ++f) all[f] = f;
  Partial total = certify_lattice_faces(faces, all, d);

  // Convexity across base edges: the lattice triangles on either side of each
  // segment of a shared edge (p, q) have far vertices with weight 1 on the
  // third vertex of their face.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<std::size_t, std::uint32_t>>> sharing;
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int z = 0; z < 3; ++z) {
      std::uint32_t ids[2];
      int n = 0;
      for (int k = 0; k < 3; ++k)
        if (k != z) ids[n++] = faces[f].id[k];
      sharing[{ids[0], ids[1]}].push_back({f, faces[f].id[z]});
    }
  auto point = [&](std::size_t f, std::uint32_t id_p, double wp, std::uint32_t id_q, double wq, double wr) {
    const CanonicalFace& face = faces[f];
    double w[3];
    for (int k = 0; k < 3; ++k) w[k] = face.id[k] == id_p ? wp : face.id[k] == id_q ? wq : wr;
    return barycentric_point(face, w[0], w[1], w[2]);
  };
  for (const auto& [edge, users] : sharing) {
    if (users.size() != 2) { total.convex = false; continue; }
    const std::size_t f = users[0].first;
    const std::size_t g = users[1].first;
    for (std::uint32_t t = 0; t < d && total.convex; ++t) {
      const Vec3 a = point(f, edge.first, d - t, edge.second, t, 0);
      const Vec3 b = point(f, edge.first, d - t - 1, edge.second, t + 1, 0);
      const Vec3 far_f = point(f, edge.first, d - t - 1, edge.second, t, 1);
      const Vec3 far_g = point(g, edge.first, d - t - 1, edge.second, t, 1);
      // Orient f's boundary triangle counter-clockwise seen from outside.
      const bool ccw = triple(a, b, far_f) > 0;
      if (!(ccw ? on_or_below_plane(a, b, far_f, far_g) : on_or_below_plane(a, far_f, b, far_g))) total.convex = false;
      const bool ccw_g = triple(a, b, far_g) > 0;
      if (!(ccw_g ? on_or_below_plane(a, b, far_g, far_f) : on_or_below_plane(a, far_g, b, far_f))) total.convex = false;
    }
  }
  return finish(total);
}

}  // namespace normpack
