// Vertex sets of the Platonic and Archimedean solids, and the Catalan solids
// as their duals. Coordinates are the standard ones (centred, in any scale):
// orbits of a few seed points under coordinate permutations and sign changes.
#include "normpack/research/solids.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "normpack/research/hull.hpp"

namespace normpack {
namespace {

enum class Perms { all, even };
enum class Signs { all, even_minus, even_plus, odd_plus };

constexpr std::array<std::array<int, 3>, 3> kEvenPerms{{{0, 1, 2}, {1, 2, 0}, {2, 0, 1}}};
constexpr std::array<std::array<int, 3>, 3> kOddPerms{{{0, 2, 1}, {2, 1, 0}, {1, 0, 2}}};

// Adds every point (±s[p0], ±s[p1], ±s[p2]) for the permutations and sign
// patterns asked for. Sign rules count the signs applied to the seed, as the
// usual coordinate recipes do ("an even number of plus signs").
void add_orbit(std::vector<Vec3>& out, std::array<double, 3> seed, Perms perms, Signs signs,
               bool odd_perms_only = false) {
  std::vector<std::array<int, 3>> ps;
  if (odd_perms_only) {
    ps.assign(kOddPerms.begin(), kOddPerms.end());
  } else {
    ps.assign(kEvenPerms.begin(), kEvenPerms.end());
    if (perms == Perms::all) ps.insert(ps.end(), kOddPerms.begin(), kOddPerms.end());
  }
  for (const auto& p : ps)
    for (int mask = 0; mask < 8; ++mask) {
      const int minus = __builtin_popcount(mask);
      const int plus = 3 - minus;
      if (signs == Signs::even_minus && minus % 2 != 0) continue;
      if (signs == Signs::even_plus && plus % 2 != 0) continue;
      if (signs == Signs::odd_plus && plus % 2 != 1) continue;
      std::array<double, 3> c{};
      for (int k = 0; k < 3; ++k) c[k] = ((mask >> k) & 1 ? -1.0 : 1.0) * seed[p[k]];
      const Vec3 v{c[0], c[1], c[2]};
      const bool seen = std::any_of(out.begin(), out.end(),
                                    [&](Vec3 w) { return norm(w - v) < 1e-9 * (1 + norm(v)); });
      if (!seen) out.push_back(v);
    }
}

const double kPhi = (1 + std::sqrt(5.0)) / 2;

std::vector<Vec3> snub_cube_points() {
  const double t = (1 + std::cbrt(19 + 3 * std::sqrt(33.0)) + std::cbrt(19 - 3 * std::sqrt(33.0))) / 3;
  std::vector<Vec3> v;
  add_orbit(v, {1, 1 / t, t}, Perms::even, Signs::even_plus);
  add_orbit(v, {1, 1 / t, t}, Perms::even, Signs::odd_plus, /*odd_perms_only=*/true);
  return v;
}

std::vector<Vec3> snub_dodecahedron_points() {
  // xi is the real root of xi^3 = 2 xi + phi; Newton from 1.7 converges at once.
  double xi = 1.7;
  for (int i = 0; i < 50; ++i) xi -= (xi * xi * xi - 2 * xi - kPhi) / (3 * xi * xi - 2);
  const double p = kPhi, a = xi - 1 / xi, b = xi * p + p * p + p / xi;
  const std::array<std::array<double, 3>, 5> seeds{{
      {2 * a, 2, 2 * b},
      {a + b / p + p, -a * p + b + 1 / p, a / p + b * p - 1},
      {-a / p + b * p + 1, -a + b / p - p, a * p + b - 1 / p},
      {-a / p + b * p - 1, a - b / p - p, a * p + b + 1 / p},
      {a + b / p - p, a * p - b + 1 / p, a / p + b * p + 1},
  }};
  std::vector<Vec3> v;
  for (const auto& s : seeds) add_orbit(v, s, Perms::even, Signs::even_plus);
  return v;
}

struct SolidRecipe {
  const char* name;
  const char* dual;  // name of the Catalan dual (Archimedean only)
  std::vector<Vec3> (*points)();
};

std::vector<Vec3> orbit_points(std::initializer_list<std::array<double, 3>> seeds, Perms perms,
                               Signs signs = Signs::all) {
  std::vector<Vec3> v;
  for (const auto& s : seeds) add_orbit(v, s, perms, signs);
  return v;
}

const double kS2 = std::sqrt(2.0);
const double kP = kPhi;

const std::vector<SolidRecipe>& platonic_recipes() {
  static const std::vector<SolidRecipe> r{
      {"tetrahedron", nullptr, [] { return orbit_points({{1, 1, 1}}, Perms::all, Signs::even_minus); }},
      {"cube", nullptr, [] { return orbit_points({{1, 1, 1}}, Perms::all); }},
      {"octahedron", nullptr, [] { return orbit_points({{1, 0, 0}}, Perms::all); }},
      {"dodecahedron", nullptr,
       [] { return orbit_points({{1, 1, 1}, {0, 1 / kP, kP}}, Perms::even); }},
      {"icosahedron", nullptr, [] { return orbit_points({{0, 1, kP}}, Perms::even); }},
  };
  return r;
}

const std::vector<SolidRecipe>& archimedean_recipes() {
  static const std::vector<SolidRecipe> r{
      {"truncated-tetrahedron", "triakis-tetrahedron",
       [] { return orbit_points({{3, 1, 1}}, Perms::all, Signs::even_minus); }},
      {"cuboctahedron", "rhombic-dodecahedron", [] { return orbit_points({{1, 1, 0}}, Perms::all); }},
      {"truncated-cube", "triakis-octahedron",
       [] { return orbit_points({{kS2 - 1, 1, 1}}, Perms::all); }},
      {"truncated-octahedron", "tetrakis-hexahedron",
       [] { return orbit_points({{0, 1, 2}}, Perms::all); }},
      {"rhombicuboctahedron", "deltoidal-icositetrahedron",
       [] { return orbit_points({{1, 1, 1 + kS2}}, Perms::all); }},
      {"truncated-cuboctahedron", "disdyakis-dodecahedron",
       [] { return orbit_points({{1, 1 + kS2, 1 + 2 * kS2}}, Perms::all); }},
      {"snub-cube", "pentagonal-icositetrahedron", snub_cube_points},
      {"icosidodecahedron", "rhombic-triacontahedron",
       [] { return orbit_points({{0, 0, kP}, {0.5, kP / 2, kP * kP / 2}}, Perms::even); }},
      {"truncated-dodecahedron", "triakis-icosahedron",
       [] {
         return orbit_points({{0, 1 / kP, 2 + kP}, {1 / kP, kP, 2 * kP}, {kP, 2, kP + 1}}, Perms::even);
       }},
      {"truncated-icosahedron", "pentakis-dodecahedron",
       [] {
         return orbit_points({{0, 1, 3 * kP}, {1, 2 + kP, 2 * kP}, {kP, 2, kP * kP * kP}}, Perms::even);
       }},
      {"rhombicosidodecahedron", "deltoidal-hexecontahedron",
       [] {
         return orbit_points({{1, 1, kP * kP * kP}, {kP * kP, kP, 2 * kP}, {2 + kP, 0, kP * kP}},
                             Perms::even);
       }},
      {"truncated-icosidodecahedron", "disdyakis-triacontahedron",
       [] {
         return orbit_points({{1 / kP, 1 / kP, 3 + kP},
                              {2 / kP, kP, 1 + 2 * kP},
                              {1 / kP, kP * kP, -1 + 3 * kP},
                              {2 * kP - 1, 2, 2 + kP},
                              {kP, 3, 2 * kP}},
                             Perms::even);
       }},
      {"snub-dodecahedron", "pentagonal-hexecontahedron", snub_dodecahedron_points},
  };
  return r;
}

struct PolygonalSolid {
  std::vector<Vec3> points;
  std::vector<std::vector<std::uint32_t>> polygons;
};

PolygonalSolid hull_of(std::vector<Vec3> points) {
  PolygonalSolid s;
  s.polygons = convex_hull(points, HullFacets::merged);
  s.points = std::move(points);
  return s;
}

// The dual's vertices are the poles of the primal's face planes: a face on
// the plane n.x = h becomes the point n / h.
PolygonalSolid dual_of(const PolygonalSolid& primal) {
  std::vector<Vec3> poles;
  for (const auto& loop : primal.polygons) {
    Vec3 centre{}, area{};
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const Vec3 a = primal.points[loop[k]], b = primal.points[loop[(k + 1) % loop.size()]];
      centre = centre + a;
      area = area + cross(a, b);  // Newell's normal: robust for any planar polygon
    }
    const Vec3 n = normalized(area);
    const double h = dot(n, (1.0 / static_cast<double>(loop.size())) * centre);
    poles.push_back((1.0 / h) * n);
  }
  return hull_of(std::move(poles));
}

const SolidRecipe* find_recipe(std::string_view name, const std::vector<SolidRecipe>& list) {
  for (const auto& r : list)
    if (name == r.name) return &r;
  return nullptr;
}

}  // namespace

std::vector<std::string> platonic_names() {
  std::vector<std::string> n;
  for (const auto& r : platonic_recipes()) n.emplace_back(r.name);
  return n;
}
std::vector<std::string> archimedean_names() {
  std::vector<std::string> n;
  for (const auto& r : archimedean_recipes()) n.emplace_back(r.name);
  return n;
}
std::vector<std::string> catalan_names() {
  std::vector<std::string> n;
  for (const auto& r : archimedean_recipes()) n.emplace_back(r.dual);
  return n;
}

std::optional<Polyhedron> make_solid(std::string_view name) {
  const SolidRecipe* r = find_recipe(name, platonic_recipes());
  if (!r) r = find_recipe(name, archimedean_recipes());
  if (r) {
    const PolygonalSolid s = hull_of(r->points());
    return triangulate_polygons(std::string(name), s.points, s.polygons);
  }
  for (const auto& a : archimedean_recipes())
    if (name == a.dual) {
      const PolygonalSolid d = dual_of(hull_of(a.points()));
      return triangulate_polygons(std::string(name), d.points, d.polygons);
    }
  return std::nullopt;
}

std::vector<std::size_t> solid_polygon_sizes(std::string_view name) {
  const SolidRecipe* r = find_recipe(name, platonic_recipes());
  if (!r) r = find_recipe(name, archimedean_recipes());
  PolygonalSolid s;
  if (r) {
    s = hull_of(r->points());
  } else {
    for (const auto& a : archimedean_recipes())
      if (name == a.dual) s = dual_of(hull_of(a.points()));
  }
  std::vector<std::size_t> sizes;
  for (const auto& p : s.polygons) sizes.push_back(p.size());
  return sizes;
}

}  // namespace normpack
