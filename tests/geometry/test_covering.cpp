// Spherical coverings: the optimizer, Fejes Toth's bound, and the shipped
// covering point sets (data/coverings/, docs/coverings.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/covering.hpp"
#include "normpack/research/criteria.hpp"
#include "test_support.hpp"

namespace {

using namespace normpack;

std::vector<std::string> shipped_coverings() {
  std::vector<std::string> names;
  for (const auto& e : catalogue())
    if (e.family == "covering") names.push_back(e.name);
  return names;
}

// The covering radii printed in docs/coverings.md: rows "| covering-65 | 65 | 126 | 16.1234 | ...",
// the fourth cell being the radius in degrees (the first table with such rows).
std::map<std::string, double> documented_radii() {
  std::ifstream in(normpack_test::source_dir() + "/docs/coverings.md");
  std::map<std::string, double> radii;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| covering-", 0) != 0 && line.rfind("| lattice-", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream row(line.substr(1));
    std::string cell;
    while (std::getline(row, cell, '|')) {
      const auto first = cell.find_first_not_of(' '), last = cell.find_last_not_of(' ');
      cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
    }
    if (cells.size() >= 4) radii.emplace(cells[0], std::stod(cells[3]));  // the first table: radii
  }
  return radii;
}

TEST(Covering, FejesTothIsExactForTheRegularSolids) {
  EXPECT_NEAR(degrees(fejes_toth_bound(4)), 70.528779, 1e-6);
  EXPECT_NEAR(degrees(fejes_toth_bound(6)), 54.735610, 1e-6);
  EXPECT_NEAR(degrees(fejes_toth_bound(12)), 37.377368, 1e-6);
  EXPECT_NEAR(degrees(fejes_toth_bound(3)), 90.0, 1e-9);
  for (const char* name : {"tetrahedron", "octahedron", "icosahedron"}) {
    const Polyhedron p = make_polyhedron(name);
    EXPECT_NEAR(covering_radius(p.vertices), fejes_toth_bound(p.vertices.size()), 1e-12) << name;
  }
  EXPECT_THROW(fejes_toth_bound(2), std::invalid_argument);
  // Decreasing in n.
  for (std::uint64_t n = 4; n < 300; ++n) EXPECT_LT(fejes_toth_bound(n + 1), fejes_toth_bound(n)) << n;
}

TEST(Covering, RadiusMatchesTheHullBound) {
  const Polyhedron ico = make_polyhedron("icosahedron");
  EXPECT_NEAR(covering_radius(ico.vertices), max_spherical_circumradius(ico), 1e-15);
  EXPECT_THROW(covering_radius({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}), std::invalid_argument);
  // All in one hemisphere: the hull does not surround the origin.
  EXPECT_THROW(covering_radius({normalized({1, 0, 1}), normalized({0, 1, 1}), normalized({-1, -1, 1}),
                                normalized({0.1, 0.1, 1})}),
               std::invalid_argument);
}

TEST(Covering, RandomSetsStayAboveFejesToth) {
  std::mt19937_64 rng(7);
  for (std::size_t n : {5, 9, 17, 40, 130, 400}) {
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<Vec3> x(n);
      for (Vec3& v : x) v = normpack_test::random_unit(rng);
      double r = 0;
      try {
        r = covering_radius(x);
      } catch (const std::invalid_argument&) {
        continue;  // a small random set can leave a hemisphere empty
      }
      EXPECT_GE(r, fejes_toth_bound(n)) << n;
    }
  }
}

TEST(Covering, OptimizerReachesTheRegularSolids) {
  const struct {
    std::size_t n;
    double radius_deg;
  } cases[] = {{4, 70.528779}, {6, 54.735610}, {12, 37.377368}};
  for (const auto& c : cases) {
    CoveringOptions o;
    o.restarts = 2;
    o.hops = 1;
    o.iterations = 600;
    const CoveringResult r = optimize_covering(c.n, o);
    ASSERT_EQ(r.points.size(), c.n);
    EXPECT_NEAR(degrees(r.radius), c.radius_deg, 1e-4) << c.n;
    EXPECT_NEAR(r.radius, covering_radius(r.points), 1e-15);
    for (const Vec3& v : r.points) EXPECT_NEAR(norm(v), 1.0, 1e-15);
  }
}

TEST(Covering, OptimizerIsDeterministicAndBeatsItsStart) {
  CoveringOptions o;
  o.restarts = 3;
  o.hops = 1;
  o.iterations = 400;
  o.seed = 42;
  const CoveringResult a = optimize_covering(20, o);
  o.threads = 1;
  const CoveringResult b = optimize_covering(20, o);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.restarts_run, 3u);
  EXPECT_LT(a.radius, covering_radius(spherical_fibonacci(20)));
  EXPECT_GE(a.radius, fejes_toth_bound(20));
  EXPECT_GT(general_position_margin(a.points), 0);
  EXPECT_THROW(optimize_covering(3, o), std::invalid_argument);
}

TEST(Covering, ShippedCoveringsAreSoundAndDocumented) {
  const auto names = shipped_coverings();
  const auto documented = documented_radii();
  for (const char* required : {"covering-17", "covering-34", "covering-65", "covering-130"})
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const Polyhedron p = make_polyhedron(name);
    const std::size_t n = p.vertices.size();
    EXPECT_EQ(validate(p), std::nullopt);
    EXPECT_EQ(p.faces.size(), 2 * n - 4);
    EXPECT_GT(general_position_margin(p.vertices), 1e-9);
    const CriteriaReport report = check_criteria(p);
    for (const auto& v : report.verdicts) EXPECT_TRUE(v.passed) << v.name << ": " << v.where;
    const double r = covering_radius(p.vertices);
    EXPECT_GE(r, fejes_toth_bound(n));
    EXPECT_NEAR(r, max_spherical_circumradius(p), 1e-15);
    // The figure in docs/coverings.md (printed to 4 decimals) is this file's.
    ASSERT_TRUE(documented.count(name)) << "no row for " << name << " in docs/coverings.md";
    EXPECT_NEAR(degrees(r), documented.at(name), 0.6e-4);
  }
}

TEST(Covering, NormpackSetsBeatTheConvertedOnes) {
  // covering-N-normpack, where shipped, must be better than covering-N.
  for (const std::string& name : shipped_coverings()) {
    const auto suffix = name.rfind("-normpack");
    if (suffix == std::string::npos) continue;
    const std::string base = name.substr(0, suffix);
    EXPECT_LT(covering_radius(make_polyhedron(name).vertices), covering_radius(make_polyhedron(base).vertices))
        << name;
  }
}

}  // namespace
