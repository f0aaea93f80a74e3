// The certified error bound of a polyhedron and of its refinements
// (Theorems 1 and 2), and the allowance for rounding that certifies it.
#include "normpack/research/bounds.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "normpack/research/refine.hpp"

namespace normpack {

double error_bound(const Polyhedron& p) { return max_spherical_circumradius(p); }

double sin2_circumradius(Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 ab = b - a, bc = c - b, ca = a - c;
  const double area2 = dot(cross(ab, -ca), cross(ab, -ca));  // (2 area)^2
  return dot(ab, ab) * dot(bc, bc) * dot(ca, ca) / (4 * area2);
}

double certified_radius(double computed) {
  // Rounding of the computation itself: about 1e-15 relative. Vertices are
  // unit only to about 2e-16, which tilts a face's plane by about 2e-16 over
  // its size: an absolute error near 4e-16 / R, which dominates for the tiny
  // faces of 32-bit budgets (6e-12 rad at R = 1.7e-5, measured in 50-digit
  // arithmetic). Both are covered with a factor of two or more.
  if (!(computed > 0)) return computed;
  return computed * (1 + 1e-12) + 1e-15 + 1e-15 / computed;
}

double certified_angle_from_sin2(double s2) {
  return certified_radius(std::asin(std::min(1.0, std::sqrt(s2))));
}

namespace {

double subdivision_bound_rec(Vec3 a, Vec3 b, Vec3 c, int level) {
  if (level == 0) return spherical_circumradius(a, b, c);
  const Vec3 ab = subdivision_midpoint(a, b), bc = subdivision_midpoint(b, c),
             ca = subdivision_midpoint(c, a);
  return std::max({subdivision_bound_rec(a, ab, ca, level - 1), subdivision_bound_rec(ab, b, bc, level - 1),
                   subdivision_bound_rec(ca, bc, c, level - 1), subdivision_bound_rec(ab, bc, ca, level - 1)});
}

}  // namespace

double subdivision_error_bound(const Polyhedron& base, int level) {
  // A negative level would silently bound the base polyhedron itself.
  if (level < 0) throw std::invalid_argument("subdivision level must be at least 0");
  // Split the work at the first two levels too, so that bases with few faces
  // keep every core busy.
  struct Task { Vec3 a, b, c; };
  std::vector<Task> tasks;
  const int pre = std::min(level, 2);
  std::vector<Task> current;
  for (const Triangle& t : base.faces) current.push_back({base.vertices[t[0]], base.vertices[t[1]], base.vertices[t[2]]});
  for (int l = 0; l < pre; ++l) {
    std::vector<Task> next;
    for (const Task& t : current) {
      const Vec3 ab = subdivision_midpoint(t.a, t.b), bc = subdivision_midpoint(t.b, t.c),
                 ca = subdivision_midpoint(t.c, t.a);
      next.push_back({t.a, ab, ca});
      next.push_back({ab, t.b, bc});
      next.push_back({ca, bc, t.c});
      next.push_back({ab, bc, ca});
    }
    current = std::move(next);
  }
  tasks = std::move(current);
  return certified_radius(tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, tasks.size()), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double worst) {
        for (std::size_t i = r.begin(); i != r.end(); ++i)
          worst = std::max(worst, subdivision_bound_rec(tasks[i].a, tasks[i].b, tasks[i].c, level - pre));
        return worst;
      },
      [](double x, double y) { return std::max(x, y); }));
}

double barycentric_error_bound(const Polyhedron& base, std::uint32_t d) {
  if (d == 0) throw std::invalid_argument("barycentric frequency d must be at least 1");
  const auto faces = canonical_faces(base);
  return certified_radius(tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, faces.size(), 1), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double worst) {
        std::vector<Vec3> p;
        for (std::size_t f = r.begin(); f != r.end(); ++f) {
          barycentric_lattice_points(faces[f], d, p);
          for (std::uint32_t i = 0; i < d; ++i)
            for (std::uint32_t j = 0; i + j < d; ++j) {
              worst = std::max(worst, spherical_circumradius(p[barycentric_lattice_index(i + 1, j, d)],
                                                             p[barycentric_lattice_index(i, j + 1, d)],
                                                             p[barycentric_lattice_index(i, j, d)]));
              if (i + j + 1 < d)
                worst = std::max(worst, spherical_circumradius(p[barycentric_lattice_index(i + 1, j + 1, d)],
                                                               p[barycentric_lattice_index(i + 1, j, d)],
                                                               p[barycentric_lattice_index(i, j + 1, d)]));
            }
        }
        return worst;
      },
      [](double x, double y) { return std::max(x, y); }));
}

}  // namespace normpack
