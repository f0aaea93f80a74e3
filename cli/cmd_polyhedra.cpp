// normpack polyhedra: the catalogue with sizes, bounds and the criteria.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "json_output.hpp"
#include "normpack/research/bounds.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/criteria.hpp"

namespace normpack::cli {

void setup_polyhedra(CLI::App* cmd) {
  static bool json = false;
  cmd->add_flag("--json", json, "One JSON object per polyhedron");
  cmd->callback([] {
    nlohmann::json rows = nlohmann::json::array();
    if (!json)
      std::printf("%-30s %-12s %5s %5s %10s %9s  %s\n", "name", "family", "F", "V", "bound", "sph.angle",
                  "criteria (1 convex, 2 acute, 3 F<=256, 4 convex refined, 5 refined acute)");
    for (const auto& entry : catalogue()) {
      const Polyhedron p = make_polyhedron(entry.name);
      const CriteriaReport report = check_criteria(p);
      const double bound = degrees(error_bound(p));
      if (json) {
        nlohmann::json criteria = nlohmann::json::object();
        for (const auto& v : report.verdicts)
          criteria[v.name] = v.passed ? nlohmann::json("pass") : nlohmann::json("fail: " + v.where);
        rows.push_back({{"name", entry.name}, {"family", entry.family}, {"F", p.faces.size()},
                        {"V", p.vertices.size()}, {"eps_max_deg", bound},
                        {"max_spherical_angle_deg", report.max_spherical_angle_deg}, {"criteria", criteria},
                        {"suitable", report.all_passed()}});
      } else {
        std::string verdicts;
        for (std::size_t i = 0; i < report.verdicts.size(); ++i)
          verdicts += std::to_string(i + 1) + (report.verdicts[i].passed ? "+ " : "- ");
        std::printf("%-30s %-12s %5zu %5zu %9.4f° %8.2f°  %s\n", entry.name.c_str(), entry.family.c_str(),
                    p.faces.size(), p.vertices.size(), bound, report.max_spherical_angle_deg, verdicts.c_str());
      }
    }
    if (json) print_json(rows);
  });
}

}  // namespace normpack::cli
