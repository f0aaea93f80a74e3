// normpack table1: the paper's Table 1 recomputed, beside the printed figures.
#include <cmath>
#include <cstdio>
#include <optional>

#include <CLI/CLI.hpp>

#include "json_output.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "normpack/research/refine.hpp"

namespace normpack::cli {
namespace {

struct PaperCell {
  std::uint64_t unique;
  double error_bound_deg;
};

struct PaperRow {
  const char* label;
  const char* base;  // catalogue name
  int F, V;
  PaperCell sub12, sub16, bary16, bary24;
};

// Griffith, Koutek and Post 2007, Table 1, as printed (../shared/paper/TABLES.md).
// The 65- and 130-point coverings are normpack's own point sets (Sloane's could
// not be found); the paper's figures for them stand beside ours for reference.
constexpr PaperRow kPaper[] = {
    {"Cube*", "cube", 24, 14, {3074, 2.54}, {49154, 0.636}, {11534, 1.35}, {3133454, 0.0821}},
    {"Octahedron", "octahedron", 8, 6, {1026, 5.05}, {16386, 1.27}, {15878, 1.29}, {4186118, 0.0792}},
    {"Dodecahedron*", "dodecahedron", 60, 32, {1922, 2.99}, {30722, 0.747}, {28832, 0.773}, {7833632, 0.0469}},
    {"Icosahedron", "icosahedron", 20, 12, {2562, 2.73}, {40962, 0.684}, {9612, 1.41}, {2611212, 0.0857}},
    {"Disdyakis triacontahedron", "disdyakis-triacontahedron", 120, 62, {3842, 2.38}, {61442, 0.595},
     {13502, 1.29}, {3901502, 0.0761}},
    {"Rhombicuboctahedron*", "rhombicuboctahedron", 80, 42, {2562, 3.24}, {40962, 0.811}, {9002, 1.73},
     {2601002, 0.204}},
    {"Spherical covering 1 (17)", "covering-17", 30, 17, {3842, 2.24}, {61442, 0.561}, {14417, 1.16},
     {3916817, 0.0703}},
    {"Spherical covering 2 (65)", "covering-65", 126, 65, {4034, 2.18}, {64514, 0.546}, {14177, 1.10},
     {4096577, 0.0649}},
    {"Spherical covering 3 (34)", "covering-34", 64, 34, {2050, 2.94}, {32770, 0.735}, {30754, 0.759},
     {8355874, 0.0461}},
    {"Spherical covering 4 (130)", "covering-130", 256, 130, {2050, 2.93}, {32770, 0.733}, {28802, 0.764},
     {8323202, 0.0450}},
};

bool in_catalogue(const char* name) {
  for (const auto& e : catalogue())
    if (e.name == name) return true;
  return false;
}

nlohmann::json cell(std::uint64_t unique, double error_bound_deg, const PaperCell& paper) {
  return {{"unique", unique}, {"eps_max_deg", error_bound_deg}, {"paper_unique", paper.unique},
          {"paper_eps_max_deg", paper.error_bound_deg}};
}

}  // namespace

void setup_table1(CLI::App* cmd) {
  static bool json = false;
  cmd->add_flag("--json", json, "One JSON object per row");
  cmd->callback([] {
    nlohmann::json rows = nlohmann::json::array();
    if (!json) {
      std::printf("Griffith et al. 2007, Table 1: unique normals N and certified bound (degrees).\n");
      std::printf("Each cell: normpack's value, then [paper's value, difference of the bounds].\n\n");
      std::printf("%-27s %4s %4s | %-28s | %-28s | %-28s | %-32s\n", "polyhedron", "F", "V", "subdivision 12-bit",
                  "subdivision 16-bit", "barycentric 16-bit", "barycentric 24-bit");
    }
    for (const PaperRow& row : kPaper) {
      if (!in_catalogue(row.base)) {
        if (!json) std::printf("%-27s (no point set for %s in this build)\n", row.label, row.base);
        continue;
      }
      const Polyhedron p = make_polyhedron(row.base);
      const std::uint64_t F = p.faces.size();
      struct Computed { std::uint64_t unique; double error_bound_deg; };
      auto sub = [&](unsigned bits) {
        const int level = *subdivision_level_for_bits(F, bits);
        return Computed{subdivision_vertex_count(F, level), degrees(subdivision_error_bound(p, level))};
      };
      auto bary = [&](unsigned bits) {
        const auto layout = *barycentric_layout_for_bits(F, bits);
        return Computed{barycentric_vertex_count(F, layout.d), degrees(certify_barycentric(p, layout.d).error_bound)};
      };
      const Computed s12 = sub(12), s16 = sub(16), b16 = bary(16), b24 = bary(24);
      if (json) {
        rows.push_back({{"polyhedron", row.base}, {"label", row.label}, {"F", F}, {"V", p.vertices.size()},
                        {"sub12", cell(s12.unique, s12.error_bound_deg, row.sub12)},
                        {"sub16", cell(s16.unique, s16.error_bound_deg, row.sub16)},
                        {"bary16", cell(b16.unique, b16.error_bound_deg, row.bary16)},
                        {"bary24", cell(b24.unique, b24.error_bound_deg, row.bary24)}});
        continue;
      }
      // The paper prints three significant digits; show ours with one more.
      auto text = [](const Computed& c, const PaperCell& paper) {
        const int digits = paper.error_bound_deg >= 1 ? 2 : paper.error_bound_deg >= 0.1 ? 3 : 4;
        char buf[96];
        std::snprintf(buf, sizeof buf, "%7llu %.*f%s[%.*f %+.*f]", static_cast<unsigned long long>(c.unique),
                      digits + 1, c.error_bound_deg, c.unique == paper.unique ? " " : "!", digits, paper.error_bound_deg,
                      digits + 1, c.error_bound_deg - paper.error_bound_deg);
        return std::string(buf);
      };
      std::printf("%-27s %4llu %4zu | %-28s | %-28s | %-28s | %-32s\n", row.label, static_cast<unsigned long long>(F),
                  p.vertices.size(), text(s12, row.sub12).c_str(), text(s16, row.sub16).c_str(),
                  text(b16, row.bary16).c_str(), text(b24, row.bary24).c_str());
    }
    if (json) print_json(rows);
    else
      std::printf("\n'!' marks a unique count that differs from the paper's. Coverings 65 and 130 are normpack's\n"
                  "own point sets (docs/coverings.md); the paper's are Sloane's. See docs/table1.md.\n");
  });
}

}  // namespace normpack::cli
