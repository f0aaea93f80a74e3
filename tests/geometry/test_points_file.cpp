// Reading covering point files: the shared files give the catalogue's
// coverings, and every bad input is a clear exception naming file and line.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "normpack/research/catalogue.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/polyhedron.hpp"
#include "test_support.hpp"

using namespace normpack;
using normpack_test::invalid_argument_message;

namespace {

// A scratch file, removed when the test ends.
struct TempFile {
  std::string path;
  explicit TempFile(const std::string& stem, const std::string& text) {
    path = (std::filesystem::temp_directory_path() /
            (stem + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++) + ".txt"))
               .string();
    std::ofstream(path) << text;
  }
  ~TempFile() { std::remove(path.c_str()); }
  static int& counter() {
    static int c = 0;
    return c;
  }
};

std::string points_text(const std::vector<Vec3>& pts) {
  std::string s;
  char buf[128];
  for (const Vec3& p : pts) {
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", p.x, p.y, p.z);
    s += buf;
  }
  return s;
}

std::vector<Vec3> octahedron_points() {
  return {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
}

}  // namespace

// ---- covering point files ----------------------------------------------------

TEST(PointsFile, ReadsAGoodFileWithCommentsAndBlankLines) {
  std::string text = "# an octahedron\n\n";
  text += points_text(octahedron_points());
  text += "   # trailing comment\n";
  const TempFile file("octa", text);
  const Polyhedron p = polyhedron_from_points_file(file.path);
  EXPECT_FALSE(validate(p).has_value());
  EXPECT_EQ(p.vertices.size(), 6u);
  EXPECT_EQ(p.faces.size(), 8u);
  EXPECT_EQ(p.vertices, octahedron_points()) << "points keep their order";
  EXPECT_NEAR(degrees(max_spherical_circumradius(p)),
              degrees(max_spherical_circumradius(make_polyhedron("octahedron"))), 1e-12);
  EXPECT_EQ(p.name.find('/'), std::string::npos) << "the name is the file's stem: " << p.name;
}

TEST(PointsFile, TheSharedCoveringFilesGiveTheCatalogueEntries) {
  for (auto [file, name] : {std::pair{"cov3_17.txt", "covering-17"}, std::pair{"cov3_34.txt", "covering-34"}}) {
    const std::string path = normpack_test::shared_data() + "/coverings/" + file;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
    const Polyhedron p = polyhedron_from_points_file(path);
    const Polyhedron q = make_polyhedron(name);
    EXPECT_EQ(p.faces.size(), q.faces.size());
    EXPECT_NEAR(max_spherical_circumradius(p), max_spherical_circumradius(q), 1e-14);
  }
}

TEST(PointsFile, NonUnitPointNamesFileAndLine) {
  const TempFile file("nonunit", "1 0 0\n-1 0 0\n0 0.5 0\n0 -1 0\n0 0 1\n0 0 -1\n");
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(file.path + ":3:"), std::string::npos) << what;
  EXPECT_NE(what.find("unit"), std::string::npos) << what;
  EXPECT_NE(what.find("0.5"), std::string::npos) << "gives the length: " << what;
}

TEST(PointsFile, NearlyUnitPointsAreAcceptedAndNormalised) {
  std::vector<Vec3> pts = octahedron_points();
  pts[2] = (1 + 5e-10) * pts[2];
  const TempFile file("nearly", points_text(pts));
  const Polyhedron p = polyhedron_from_points_file(file.path);
  EXPECT_NEAR(norm(p.vertices[2]), 1.0, 1e-15);
  pts[2] = (1 + 5e-9) * octahedron_points()[2];
  const TempFile bad("not-nearly", points_text(pts));
  EXPECT_THROW(polyhedron_from_points_file(bad.path), std::invalid_argument);
}

TEST(PointsFile, MalformedLinesNameFileAndLine) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"1 0 abc", "three numbers"},   {"1 0", "three numbers"},       {"1 0 0 0", "three numbers"},
      {"1,0,0", "three numbers"},     {"nan 0 0", "not finite"},      {"inf 0 0", "not finite"},
      {"1e999 0 0", ""},              {"0x1 0 0", "three numbers"},
  };
  for (const auto& [line, expected] : cases) {
    SCOPED_TRACE(line);
    const TempFile file("malformed", "# header\n1 0 0\n" + line + "\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n");
    const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
    EXPECT_NE(what.find(file.path + ":3:"), std::string::npos) << what;
    if (!expected.empty()) EXPECT_NE(what.find(expected), std::string::npos) << what;
  }
}

TEST(PointsFile, FewerThanFourPoints) {
  const TempFile file("three", "1 0 0\n0 1 0\n0 0 1\n");
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(file.path), std::string::npos) << what;
  EXPECT_NE(what.find("at least 4"), std::string::npos) << what;
  const TempFile empty("empty", "# nothing\n\n");
  EXPECT_NE(invalid_argument_message([&] { polyhedron_from_points_file(empty.path); }).find("at least 4"),
            std::string::npos);
}

TEST(PointsFile, PointsInOneHemisphereDoNotSurroundTheOrigin) {
  std::vector<Vec3> pts;
  for (int k = 0; k < 8; ++k) {
    const double az = radians(45.0 * k), el = radians(k % 2 ? 20.0 : 50.0);
    pts.push_back({std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)});
  }
  pts.push_back({0, 0, 1});
  const TempFile file("hemisphere", points_text(pts));
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(file.path), std::string::npos) << what;
  EXPECT_NE(what.find("surround the origin"), std::string::npos) << what;
}

TEST(PointsFile, AllPointsOnOneGreatCircle) {
  std::vector<Vec3> pts;
  for (int k = 0; k < 6; ++k) pts.push_back({std::cos(radians(60.0 * k)), std::sin(radians(60.0 * k)), 0});
  const TempFile file("flat", points_text(pts));
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(file.path), std::string::npos) << what;
}

TEST(PointsFile, DuplicatePointNamesBothLines) {
  std::string text = points_text(octahedron_points());
  text += "# again\n";
  text += points_text({octahedron_points()[4]});  // line 8 repeats line 5
  const TempFile file("dup", text);
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(file.path + ":8:"), std::string::npos) << what;
  EXPECT_NE(what.find("duplicate"), std::string::npos) << what;
}

TEST(PointsFile, MissingFile) {
  const std::string path = "/nonexistent-dir-normpack/none.txt";
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(path); });
  EXPECT_NE(what.find(path), std::string::npos) << what;
}

// The error of a bad point is mapped from the hull's "point i" to the file's
// line by searching the message for "point ": a file whose stem itself
// contains "point " confuses that mapping (std::stoul on the wrong text: an
// "Error: stoul" or a wrong line). Disabled until src/geometry/catalogue.cpp maps the
// index without parsing its own message (hull_polyhedron could report the
// index in the exception instead).
TEST(PointsFile, StemContainingTheWordPointStillGetsAClearMessage) {
  std::string text = points_text(octahedron_points()) + points_text({octahedron_points()[0]});
  const TempFile file("my point set", text);
  const std::string what = invalid_argument_message([&] { polyhedron_from_points_file(file.path); });
  EXPECT_NE(what.find(":7:"), std::string::npos) << what;
  EXPECT_NE(what.find("duplicate"), std::string::npos) << what;
}
