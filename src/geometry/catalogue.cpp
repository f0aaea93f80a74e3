// The named catalogue: solids, and coverings compiled in from data/coverings.
#include "normpack/research/catalogue.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "geometry/embedded_coverings.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/solids.hpp"
#include "util/file_read.hpp"

namespace normpack {

const std::vector<CatalogueEntry>& catalogue() {
  static const std::vector<CatalogueEntry> entries = [] {
    std::vector<CatalogueEntry> e;
    for (auto& n : platonic_names()) e.push_back({n, "platonic"});
    for (auto& n : archimedean_names()) e.push_back({n, "archimedean"});
    for (auto& n : catalan_names()) e.push_back({n, "catalan"});
    for (const auto& c : embedded_coverings()) e.push_back({std::string(c.name), "covering"});
    return e;
  }();
  return entries;
}

namespace {

std::string list_names() {
  std::string s;
  for (const auto& e : catalogue()) s += (s.empty() ? "" : ", ") + e.name;
  return s;
}

bool parse_double(std::string_view token, double& out) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last;
}

}  // namespace

Polyhedron polyhedron_from_points_text(std::string name, std::string_view text,
                                       const std::string& source) {
  std::vector<Vec3> points;
  std::vector<std::size_t> lines;
  std::size_t line_no = 0, pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    ++line_no;
    pos = end + 1;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    std::vector<std::string_view> tokens;
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      std::size_t j = i;
      while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
      if (j > i) tokens.push_back(line.substr(i, j - i));
      i = j;
    }
    if (tokens.empty()) continue;
    std::ostringstream where;
    where << source << ":" << line_no << ": ";
    double c[3];
    if (tokens.size() != 3 || !parse_double(tokens[0], c[0]) || !parse_double(tokens[1], c[1]) ||
        !parse_double(tokens[2], c[2]))
      throw std::invalid_argument(where.str() + "expected three numbers \"x y z\"");
    const Vec3 v{c[0], c[1], c[2]};
    const double len = norm(v);
    if (!std::isfinite(len)) throw std::invalid_argument(where.str() + "coordinate is not finite");
    if (std::abs(len - 1) > 1e-9) {
      std::ostringstream m;
      m << where.str() << "not a unit vector (length " << len << ")";
      throw std::invalid_argument(m.str());
    }
    points.push_back((1.0 / len) * v);
    lines.push_back(line_no);
  }
  if (points.size() < 4)
    throw std::invalid_argument(source + ": needs at least 4 points, has " + std::to_string(points.size()));
  Polyhedron p;
  const std::string prefix = name + ": point ";
  try {
    p = hull_polyhedron(name, points);
  } catch (const std::invalid_argument& e) {
    // hull_polyhedron names "<name>: point <index> ..."; map the index back to
    // its line in the file.
    const std::string what = e.what();
    std::size_t index = 0;
    if (what.rfind(prefix, 0) == 0) {
      const char* first = what.data() + prefix.size();
      const auto [ptr, ec] = std::from_chars(first, what.data() + what.size(), index);
      if (ec == std::errc() && ptr != first && index < lines.size())
        throw std::invalid_argument(source + ":" + std::to_string(lines[index]) + ": " + what);
    }
    throw std::invalid_argument(source + ": " + what);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  if (auto problem = validate(p))
    throw std::invalid_argument(source + ": the points do not surround the origin in convex position: " + *problem);
  return p;
}

Polyhedron polyhedron_from_points_file(const std::string& path) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = read_whole_file(path);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  std::string name = path;
  if (auto slash = name.find_last_of('/'); slash != std::string::npos) name = name.substr(slash + 1);
  if (auto dot = name.rfind('.'); dot != std::string::npos && dot > 0) name = name.substr(0, dot);
  return polyhedron_from_points_text(name, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
}

Polyhedron make_polyhedron(std::string_view name) {
  if (auto solid = make_solid(name)) return *solid;
  for (const auto& c : embedded_coverings())
    if (c.name == name) return polyhedron_from_points_text(std::string(name), c.text, "data/coverings/" + std::string(name) + ".txt");
  throw std::invalid_argument("unknown base polyhedron '" + std::string(name) + "'; known: " + list_names());
}

}  // namespace normpack
