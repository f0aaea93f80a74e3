// Acceptance of the foundation through the command line: the paper's Table 1
// (normpack table1 --json against the printed figures), normpack bound and
// normpack polyhedra against the library, and clear errors (a message and a
// non-zero exit, never a crash) for bad arguments.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <functional>
#include <string>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "normpack/research/polyhedron.hpp"
#include "normpack/research/refine.hpp"
#include "test_support.hpp"

using namespace normpack;
using nlohmann::json;

namespace {

struct CliRun {
  int exit_code = -1;   // -1 when it did not exit normally
  int signal = 0;       // the signal that ended it, if any
  std::string out, err;
  double seconds = 0;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs the built normpack with `args` (shell words), capturing both streams.
CliRun run_cli(const std::string& args) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const std::string stem = "normpack-cli-foundation-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const std::string out = (dir / (stem + ".out")).string(), err = (dir / (stem + ".err")).string();
  const std::string command = "'" + normpack_test::cli_path() + "' " + args + " >'" + out + "' 2>'" + err + "'";
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system(command.c_str());
  CliRun r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (status != -1 && WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

// ---- the paper's Table 1 as printed (../shared/paper/TABLES.md) ----------------
//
// Figures are strings so that the test knows how many digits were printed.
struct Cell {
  std::uint64_t unique;
  const char* eps;
};
struct Row {
  const char* base;
  std::size_t F, V;
  Cell sub12, sub16, bary16, bary24;
};
const Row kTable1[] = {
    {"cube", 24, 14, {3074, "2.54"}, {49154, "0.636"}, {11534, "1.35"}, {3133454, "0.0821"}},
    {"octahedron", 8, 6, {1026, "5.05"}, {16386, "1.27"}, {15878, "1.29"}, {4186118, "0.0792"}},
    {"dodecahedron", 60, 32, {1922, "2.99"}, {30722, "0.747"}, {28832, "0.773"}, {7833632, "0.0469"}},
    {"icosahedron", 20, 12, {2562, "2.73"}, {40962, "0.684"}, {9612, "1.41"}, {2611212, "0.0857"}},
    {"disdyakis-triacontahedron", 120, 62, {3842, "2.38"}, {61442, "0.595"}, {13502, "1.29"}, {3901502, "0.0761"}},
    {"rhombicuboctahedron", 80, 42, {2562, "3.24"}, {40962, "0.811"}, {9002, "1.73"}, {2601002, "0.204"}},
    {"covering-17", 30, 17, {3842, "2.24"}, {61442, "0.561"}, {14417, "1.16"}, {3916817, "0.0703"}},
    {"covering-65", 126, 65, {4034, "2.18"}, {64514, "0.546"}, {14177, "1.10"}, {4096577, "0.0649"}},
    {"covering-34", 64, 34, {2050, "2.94"}, {32770, "0.735"}, {30754, "0.759"}, {8355874, "0.0461"}},
    {"covering-130", 256, 130, {2050, "2.93"}, {32770, "0.733"}, {28802, "0.764"}, {8323202, "0.0450"}},
};

// One unit in the last printed digit of a decimal string: "0.0821" -> 1e-4.
double last_digit_unit(const std::string& printed) {
  const auto dot = printed.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(printed.size() - dot - 1);
  return std::pow(10.0, -decimals);
}

const json& table1_json() {
  static const json rows = [] {
    const CliRun r = run_cli("table1 --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_LT(r.seconds, 30.0) << "normpack table1 should take a few seconds";
    return json::parse(r.out);
  }();
  return rows;
}

const json* table1_row(const std::string& base) {
  for (const json& row : table1_json())
    if (row.at("polyhedron") == base) return &row;
  return nullptr;
}

bool in_catalogue(const std::string& name) {
  for (const auto& e : catalogue())
    if (e.name == name) return true;
  return false;
}

}  // namespace

// ---- Table 1 ----------------------------------------------------------------------

TEST(Table1, JsonHasEveryRowAndKey) {
  const json& rows = table1_json();
  ASSERT_TRUE(rows.is_array());
  std::size_t expected_rows = 0;
  for (const Row& row : kTable1) expected_rows += in_catalogue(row.base);
  EXPECT_EQ(rows.size(), expected_rows);
  for (const json& row : rows) {
    for (const char* key : {"polyhedron", "F", "V", "sub12", "sub16", "bary16", "bary24"})
      ASSERT_TRUE(row.contains(key)) << key << " missing in " << row.dump();
    for (const char* cell : {"sub12", "sub16", "bary16", "bary24"})
      for (const char* key : {"unique", "eps_max_deg", "paper_unique", "paper_eps_max_deg"})
        ASSERT_TRUE(row.at(cell).contains(key)) << cell << "." << key << " missing in " << row.dump();
  }
  for (const char* base : {"cube", "octahedron", "dodecahedron", "icosahedron", "disdyakis-triacontahedron",
                           "rhombicuboctahedron", "covering-17", "covering-34"})
    EXPECT_NE(table1_row(base), nullptr) << base;
}

TEST(Table1, PaperFiguresAreTheOnesPrinted) {
  for (const Row& row : kTable1) {
    const json* j = table1_row(row.base);
    if (!j) continue;
    SCOPED_TRACE(row.base);
    const std::pair<const char*, const Cell*> cells[] = {
        {"sub12", &row.sub12}, {"sub16", &row.sub16}, {"bary16", &row.bary16}, {"bary24", &row.bary24}};
    for (auto [key, cell] : cells) {
      EXPECT_EQ(j->at(key).at("paper_unique").get<std::uint64_t>(), cell->unique) << key;
      EXPECT_DOUBLE_EQ(j->at(key).at("paper_eps_max_deg").get<double>(), std::stod(cell->eps)) << key;
    }
  }
}

// For each Table 1 row that `take` selects: its row of `normpack table1
// --json` (F and V checked), then for each of its four cells the count
// (checked) and check(base, key, paper cell, our eps_max in degrees).
void check_table1_cells(const std::function<bool(const std::string&)>& take,
                        const std::function<void(const std::string&, const std::string&, const Cell&, double)>& check) {
  for (const Row& row : kTable1) {
    const std::string base = row.base;
    if (!take(base)) continue;
    const json* j = table1_row(base);
    ASSERT_NE(j, nullptr) << base;
    SCOPED_TRACE(base);
    EXPECT_EQ(j->at("F").get<std::size_t>(), row.F);
    EXPECT_EQ(j->at("V").get<std::size_t>(), row.V);
    const std::pair<const char*, const Cell*> cells[] = {
        {"sub12", &row.sub12}, {"sub16", &row.sub16}, {"bary16", &row.bary16}, {"bary24", &row.bary24}};
    for (auto [key, cell] : cells) {
      SCOPED_TRACE(key);
      EXPECT_EQ(j->at(key).at("unique").get<std::uint64_t>(), cell->unique);
      check(base, std::string(key), *cell, j->at(key).at("eps_max_deg").get<double>());
    }
  }
}

// The acceptance criterion: counts exactly the paper's, and eps_max to one
// unit in the paper's last printed digit, for the six solids. The one
// exception is the rhombicuboctahedron at 24 bits (see docs/table1.md): the
// paper prints 0.204, d = 255 gives 0.1018, d = 127 gives 0.204.
TEST(Table1, SolidsMatchThePaperToThePrintedDigit) {
  check_table1_cells([](const std::string& base) { return !base.starts_with("covering"); },
                     [](const std::string& base, const std::string& key, const Cell& cell, double ours) {
                       const double paper = std::stod(cell.eps), unit = last_digit_unit(cell.eps);
                       if (base == "rhombicuboctahedron" && key == "bary24") {
                         EXPECT_NEAR(ours, 0.1018, 1e-4) << "the known difference changed: update docs/table1.md";
                         EXPECT_NEAR(ours * 255 / 127, paper, unit) << "the paper's figure is that of d = 127";
                         return;
                       }
                       EXPECT_NEAR(ours, paper, unit * (1 + 1e-9)) << "paper printed " << cell.eps;
                     });
}

TEST(Table1, CoveringsWithinOnePercentOfThePaper) {
  check_table1_cells([](const std::string& base) { return base == "covering-17" || base == "covering-34"; },
                     [](const std::string&, const std::string& key, const Cell& cell, double ours) {
                       EXPECT_NEAR(ours / std::stod(cell.eps), 1.0, 0.01)
                           << key << ": ours " << ours << ", paper " << cell.eps;
                     });
}

TEST(Table1, FiguresAreTheLibrarys) {
  // The CLI prints what the library certifies (spot checks).
  const json* j = table1_row("icosahedron");
  ASSERT_NE(j, nullptr);
  const Polyhedron p = make_polyhedron("icosahedron");
  EXPECT_DOUBLE_EQ(j->at("sub16").at("eps_max_deg").get<double>(), degrees(subdivision_error_bound(p, 6)));
  EXPECT_DOUBLE_EQ(j->at("bary24").at("eps_max_deg").get<double>(), degrees(certify_barycentric(p, 511).error_bound));
}

TEST(Table1, TextOutputHasEveryRow) {
  const CliRun r = run_cli("table1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* label : {"Cube*", "Octahedron", "Dodecahedron*", "Icosahedron", "Disdyakis triacontahedron",
                            "Rhombicuboctahedron*", "Spherical covering 1 (17)", "Spherical covering 3 (34)"})
    EXPECT_NE(r.out.find(label), std::string::npos) << label;
  EXPECT_NE(r.out.find("2601002 0.1018"), std::string::npos) << r.out;
}

// ---- normpack bound and polyhedra agree with the library ---------------------------

TEST(BoundCommand, BarycentricCovering34At24Bits) {
  const CliRun r = run_cli("bound --base covering-34 --method barycentric --bits 24 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("c").get<unsigned>(), 9u);
  EXPECT_EQ(j.at("d").get<unsigned>(), 511u);
  EXPECT_EQ(j.at("face_bits").get<unsigned>(), 6u);
  EXPECT_EQ(j.at("F").get<unsigned>(), 64u);
  EXPECT_EQ(j.at("unique_normals").get<std::uint64_t>(), 8355874u);
  EXPECT_EQ(j.at("codes_used").get<std::uint64_t>(), 64u * 512 * 513 / 2);
  EXPECT_TRUE(j.at("encodes_nearest").get<bool>());
  const double eps = degrees(certify_barycentric(make_polyhedron("covering-34"), 511).error_bound);
  EXPECT_NEAR(j.at("eps_max_deg").get<double>(), eps, 1e-12);
  EXPECT_NEAR(eps, 0.0461, 1e-4);
  const CliRun text = run_cli("bound --base covering-34 --method barycentric --bits 24");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("8355874"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("0.0460"), std::string::npos) << text.out;
}

TEST(BoundCommand, SubdivisionIcosahedronAt12Bits) {
  const CliRun r = run_cli("bound --base icosahedron --method subdivision --bits 12 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("level").get<int>(), 4);
  EXPECT_EQ(j.at("unique_normals").get<std::uint64_t>(), 2562u);
  EXPECT_DOUBLE_EQ(j.at("eps_max_deg").get<double>(), degrees(subdivision_error_bound(make_polyhedron("icosahedron"), 4)));
  EXPECT_TRUE(j.at("encodes_nearest").get<bool>());
}

TEST(PolyhedraCommand, ListsTheCatalogueWithBoundsAndCriteria) {
  const CliRun r = run_cli("polyhedra --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json rows = json::parse(r.out);
  ASSERT_EQ(rows.size(), catalogue().size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const json& row = rows[i];
    const std::string name = row.at("name");
    SCOPED_TRACE(name);
    EXPECT_EQ(name, catalogue()[i].name);
    EXPECT_EQ(row.at("family").get<std::string>(), catalogue()[i].family);
    const Polyhedron p = make_polyhedron(name);
    EXPECT_EQ(row.at("F").get<std::size_t>(), p.faces.size());
    EXPECT_EQ(row.at("V").get<std::size_t>(), p.vertices.size());
    EXPECT_DOUBLE_EQ(row.at("eps_max_deg").get<double>(), degrees(error_bound(p)));
    EXPECT_EQ(row.at("criteria").size(), 5u);
  }
  auto find = [&](const std::string& name) -> const json& {
    for (const json& row : rows)
      if (row.at("name") == name) return row;
    throw std::runtime_error(name + " not listed");
  };
  EXPECT_FALSE(find("tetrahedron").at("suitable").get<bool>());
  EXPECT_EQ(find("tetrahedron").at("criteria").at("convex").get<std::string>(), "pass");
  EXPECT_TRUE(find("tetrahedron").at("criteria").at("convex-when-refined").get<std::string>().starts_with("fail: "));
  for (const char* ok : {"icosahedron", "octahedron", "cube", "covering-17", "covering-34", "rhombicuboctahedron",
                         "disdyakis-triacontahedron"})
    EXPECT_TRUE(find(ok).at("suitable").get<bool>()) << ok;
  EXPECT_NEAR(find("icosahedron").at("eps_max_deg").get<double>(), 37.3774, 5e-5);
}

// ---- errors: a message and a non-zero exit, never a crash --------------------------

namespace {
void expect_clean_failure(const std::string& args, int exit_code, std::initializer_list<const char*> needles) {
  SCOPED_TRACE("normpack " + args);
  const CliRun r = run_cli(args);
  EXPECT_EQ(r.signal, 0) << "crashed";
  EXPECT_EQ(r.exit_code, exit_code) << r.err;
  EXPECT_FALSE(r.err.empty()) << "no message";
  for (const char* needle : needles) EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err;
}
}  // namespace

TEST(CliErrors, UnknownBaseListsTheKnownOnes) {
  expect_clean_failure("bound --base nosuch --bits 12", 2, {"nosuch", "icosahedron", "covering-34"});
}

TEST(CliErrors, BitsOutOfRangeForTheBase) {
  // 360 faces take 9 bits of face id: barycentric needs 11 bits at least.
  expect_clean_failure("bound --base truncated-icosidodecahedron --method barycentric --bits 9", 2,
                       {"truncated-icosidodecahedron", "11", "9"});
  expect_clean_failure("bound --base cube --method barycentric --bits 6", 2, {"7 to 32"});
  expect_clean_failure("bound --base cube --method barycentric --bits 33", 2, {"33"});
  expect_clean_failure("bound --base disdyakis-triacontahedron --method subdivision --bits 5", 2, {"5"});
  expect_clean_failure("bound --base cube --method subdivision --bits 0", 2, {"0"});
  expect_clean_failure("bound --base cube --method subdivision --bits 64", 2, {"64", "32"});
  expect_clean_failure("bound --base cube --method barycentric --bits 4294967295", 2, {"4294967295"});
}

TEST(CliErrors, UsageErrors) {
  expect_clean_failure("bound --base cube --method sideways --bits 12", 1, {"sideways"});
  expect_clean_failure("bound --bits 12", 1, {"--base"});
  expect_clean_failure("bound --base cube", 1, {"--bits"});
  expect_clean_failure("bound --base cube --bits twelve", 1, {"twelve"});
  expect_clean_failure("bound --base cube --bits -3", 1, {});
  expect_clean_failure("no-such-command", 1, {});
  expect_clean_failure("", 1, {});
}
