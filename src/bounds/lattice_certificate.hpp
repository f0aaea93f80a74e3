// A certificate of any point set in the dense numbering of a lattice
// (a DenseLattice, codecs/own/dense_lattice.hpp; any type with its d(),
// faces(), code_of and representations, so that this layer needs nothing from
// the codecs above it): the refined polyhedron whose faces are the F d^2
// lattice triangles, with each lattice point at the direction `point(code)`
// gives (a table of warped or relaxed points, say). Visits every triangle
// (bound, acuteness) and every lattice edge, inside faces and across base
// edges (convexity: both far vertices on or below the other triangle's
// plane). When convex, the triangulation is the convex hull of the points,
// so the bound is the covering radius of the code set (Theorem 1). O(F d^2)
// time, O(1) memory; parallel over faces.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "geometry/convexity.hpp"
#include "normpack/research/certificate.hpp"

namespace normpack {

template <class Lattice, class PointOfCode>
Certificate certify_lattice(const Lattice& lattice, PointOfCode&& point) {
  // A lattice point's weights (i, j, k), i + j + k = d: DenseLattice's LatticeWeights.
  using LatticeWeights = std::array<std::int64_t, 3>;
  struct Part {
    double s2 = 0;
    bool acute = true, convex = true;
    std::uint64_t faces = 0;
  };
  const std::int64_t d = lattice.d();
  const auto& faces = lattice.faces();
  auto at = [&](std::uint32_t f, const LatticeWeights& w) { return point(lattice.code_of(f, w)); };
  // The far vertex, across the lattice edge (a, b), of the triangle beside
  // (a, b, c) of face f: in f when the reflection of c stays in it, else in
  // the base face on the other side.
  auto far_across = [&](std::uint32_t f, const LatticeWeights& a, const LatticeWeights& b, const LatticeWeights& c) {
    const LatticeWeights r{a[0] + b[0] - c[0], a[1] + b[1] - c[1], a[2] + b[2] - c[2]};
    if (r[0] >= 0 && r[1] >= 0 && r[2] >= 0) return at(f, r);
    std::vector<std::pair<std::uint32_t, LatticeWeights>> ra, rb;
    lattice.representations(lattice.code_of(f, a), ra);
    lattice.representations(lattice.code_of(f, b), rb);
    for (const auto& [g, wa] : ra) {
      if (g == f) continue;
      for (const auto& [h, wb] : rb)
        if (h == g) {
          LatticeWeights far{std::min(wa[0], wb[0]), std::min(wa[1], wb[1]), std::min(wa[2], wb[2])};
          for (int s = 0; s < 3; ++s)
            if (wa[s] == 0 && wb[s] == 0) far[s] += 1;
          return at(g, far);
        }
    }
    return Vec3{0, 0, 0};  // no neighbour: not a closed surface (fails below)
  };
  auto is_acute = [](Vec3 a, Vec3 b, Vec3 c) {
    return dot(b - a, c - a) > 0 && dot(c - b, a - b) > 0 && dot(a - c, b - c) > 0;
  };
  auto triangle = [&](Part& p, std::uint32_t f, const LatticeWeights (&w)[3]) {
    const Vec3 v[3] = {at(f, w[0]), at(f, w[1]), at(f, w[2])};
    p.s2 = std::max(p.s2, sin2_circumradius(v[0], v[1], v[2]));
    p.acute = p.acute && is_acute(v[0], v[1], v[2]);
    ++p.faces;
    Vec3 n = cross(v[1] - v[0], v[2] - v[0]);
    if (dot(n, v[0] + v[1] + v[2]) < 0) n = -n;
    const OutwardPlane plane(v[0], n);
    for (int e = 0; e < 3; ++e) {
      const Vec3 far = far_across(f, w[(e + 1) % 3], w[(e + 2) % 3], w[e]);
      if (!plane.has_on_or_below(far) || dot(far, far) == 0) p.convex = false;
    }
  };
  Part total = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, faces.size(), 1), Part{},
      [&](const tbb::blocked_range<std::size_t>& r, Part p) {
        for (std::size_t fi = r.begin(); fi != r.end(); ++fi) {
          const auto f = static_cast<std::uint32_t>(fi);
          for (std::int64_t i = 0; i < d; ++i)
            for (std::int64_t j = 0; i + j < d; ++j) {
              const std::int64_t k = d - i - j;
              const LatticeWeights lower[3] = {{i + 1, j, k - 1}, {i, j + 1, k - 1}, {i, j, k}};
              triangle(p, f, lower);
              if (i + j + 1 < d) {
                const LatticeWeights upper[3] = {{i + 1, j + 1, k - 2}, {i, j + 1, k - 1}, {i + 1, j, k - 1}};
                triangle(p, f, upper);
              }
            }
        }
        return p;
      },
      [](Part x, const Part& y) {
        x.s2 = std::max(x.s2, y.s2);
        x.acute = x.acute && y.acute;
        x.convex = x.convex && y.convex;
        x.faces += y.faces;
        return x;
      });
  Certificate c;
  c.error_bound = certified_angle_from_sin2(total.s2);
  c.all_acute = total.acute;
  c.convex = total.convex;
  c.faces = total.faces;
  return c;
}

}  // namespace normpack
