// Hull certification (include/normpack/research/hull_certificate.hpp): the paper's
// Table 3 procedure, Theorem 1 on the Qhull hull of a codec's directions.
#include "normpack/research/hull_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "normpack/research/certificate.hpp"
#include "normpack/research/hull.hpp"

namespace normpack {
namespace {

bool less_xyz(const Vec3& a, const Vec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

}  // namespace

HullCertificate certify_directions(std::vector<Vec3> directions) {
  HullCertificate c;
  // -0.0 and +0.0 are the same direction: canonicalise before comparing bits.
  for (Vec3& v : directions) v = Vec3{v.x + 0.0, v.y + 0.0, v.z + 0.0};
  tbb::parallel_sort(directions.begin(), directions.end(), less_xyz);
  directions.erase(std::unique(directions.begin(), directions.end()), directions.end());
  c.unique = directions.size();
  const auto loops = convex_hull(directions, HullFacets::triangulated);
  c.facets = loops.size();
  std::vector<char> used(directions.size(), 0);
  for (const auto& l : loops)
    for (std::uint32_t i : l) used[i] = 1;
  c.hull_vertices = static_cast<std::uint64_t>(std::count(used.begin(), used.end(), 1));
  const HullFacetBound b = hull_facet_bound(directions, loops);
  c.origin_inside = b.origin_inside;
  c.error_bound = b.origin_inside ? b.error_bound : kPi;
  return c;
}

HullFacetBound hull_facet_bound(const std::vector<Vec3>& points, const std::vector<std::vector<std::uint32_t>>& facets) {
  struct Partial {
    double s2 = 0;
    bool inside = true;
  };
  // The largest of exact values: the same whichever order threads merge in.
  const Partial p = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, facets.size()), Partial{},
      [&](const tbb::blocked_range<std::size_t>& r, Partial part) {
        for (std::size_t f = r.begin(); f != r.end(); ++f) {
          const auto& l = facets[f];
          const Vec3 a = points[l[0]], b = points[l[1]], c = points[l[2]];
          const Vec3 n = cross(b - a, c - a);
          if (dot(n, n) == 0) continue;  // a degenerate sliver of Qhull's triangulation
          // Counter-clockwise seen from outside: the plane's offset n.a is
          // positive exactly when the origin lies strictly inside.
          if (!(dot(n, a) > 0)) part.inside = false;
          part.s2 = std::max(part.s2, sin2_circumradius(a, b, c));
        }
        return part;
      },
      [](Partial x, const Partial& y) {
        x.s2 = std::max(x.s2, y.s2);
        x.inside = x.inside && y.inside;
        return x;
      });
  return {certified_angle_from_sin2(p.s2), p.inside};
}

HullCertificate certify_codec(const Codec& codec) {
  const unsigned bits = codec.bits();
  if (bits > kMaxHullBits)
    throw std::invalid_argument("hull certification takes up to " + std::to_string(kMaxHullBits) +
                                " bits (2^24 directions), not " + std::to_string(bits));
  const std::uint64_t codes = std::uint64_t{1} << bits;
  std::vector<char> valid(codes);
  std::vector<Vec3> dirs(codes);
  tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, codes), [&](const tbb::blocked_range<std::uint64_t>& r) {
    for (std::uint64_t i = r.begin(); i != r.end(); ++i) {
      const auto code = static_cast<std::uint32_t>(i);
      valid[i] = codec.is_valid(code);
      if (valid[i]) dirs[i] = codec.direction(code);
    }
  });
  std::vector<Vec3> kept;
  kept.reserve(codes);
  for (std::uint64_t i = 0; i < codes; ++i)
    if (valid[i]) kept.push_back(dirs[i]);
  std::vector<Vec3>().swap(dirs);
  const std::uint64_t valid_count = kept.size();
  HullCertificate c = certify_directions(std::move(kept));
  c.codes = codes;
  c.valid_codes = valid_count;
  return c;
}

}  // namespace normpack
