// normpack covering: search for an N-point spherical covering (a base
// polyhedron with a small eps_max) and write its points.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "exit_codes.hpp"
#include "file_io.hpp"
#include "json_output.hpp"
#include "normpack/research/covering.hpp"
#include "normpack/research/criteria.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/version.hpp"

namespace normpack::cli {
namespace {

// The command that reproduces a run: every option that shapes the result.
std::string reproducing_command(std::size_t n, const CoveringOptions& o) {
  std::string c = "normpack covering --points " + std::to_string(n) + " --seed " + std::to_string(o.seed) +
                  " --restarts " + std::to_string(o.restarts) + " --hops " + std::to_string(o.hops) +
                  " --iterations " + std::to_string(o.iterations);
  if (o.seconds > 0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " --seconds %g", o.seconds);
    c += buf;
  }
  return c;
}

std::string points_text(std::size_t n, const CoveringOptions& o, const CoveringResult& r, double bound) {
  std::string text;
  char line[160];
  std::snprintf(line, sizeof line, "# A %zu-point spherical covering made by normpack %s (docs/coverings.md):\n", n,
                NORMPACK_VERSION_STRING);
  text += line;
  text += "#   " + reproducing_command(n, o) + "\n";
  std::snprintf(line, sizeof line, "# best of restart %u of %u; seed %llu.\n", r.best_restart, r.restarts_run,
                static_cast<unsigned long long>(o.seed));
  text += line;
  std::snprintf(line, sizeof line,
                "# Covering radius %.6f deg; Fejes Toth bound %.6f deg; ratio %.5f; hull %zu triangles.\n",
                degrees(r.radius), degrees(bound), r.radius / bound, 2 * n - 4);
  text += line;
  text += "# x y z, unit vectors.\n";
  for (const Vec3& v : r.points) {
    std::snprintf(line, sizeof line, "%.17f %.17f %.17f\n", v.x, v.y, v.z);
    text += line;
  }
  return text;
}

}  // namespace

void setup_covering(CLI::App* cmd) {
  static std::size_t n = 0;
  static CoveringOptions options;
  static std::string output;
  static bool json = false;
  cmd->add_option("--points,-n", n, "Number of points N (4 to 100000)")->required();
  auto* search = "Search";
  cmd->add_option("--seed", options.seed, "Random seed; the result is a function of the seed and the options below")
      ->capture_default_str()
      ->group(search);
  cmd->add_option("--restarts", options.restarts, "Independent starts (run in parallel; 1 to 100000)")
      ->capture_default_str()
      ->group(search);
  cmd->add_option("--hops", options.hops, "Perturb-and-reoptimize rounds per start (0 to 100000)")
      ->capture_default_str()
      ->group(search);
  cmd->add_option("--iterations", options.iterations, "Descent steps per local search (1 to 10000000)")
      ->capture_default_str()
      ->group(search);
  cmd->add_option("--seconds", options.seconds,
                  "Wall-clock budget, 0 for none; starts and hops not begun when it ends are skipped, which makes "
                  "the result depend on the machine")
      ->capture_default_str()
      ->group(search);
  cmd->add_option("--threads", options.threads, "Threads for the restarts, 0 for all cores")
      ->check(CLI::Range(0u, 4096u))  // TBB takes at most 2^16
      ->capture_default_str()
      ->group(search);
  cmd->add_option("-o,--output", output, "Write the points here (x y z lines, a header comment saying how they were "
                                         "made); without it they go to stdout after the summary")
      ->group("Output");
  cmd->add_flag("--json", json, "JSON output (with the points when there is no -o)")->group("Output");
  cmd->callback([] {
    if (n < 4 || n > 100000) throw usage_error("--points must be 4 to 100000, not " + std::to_string(n));
    if (options.restarts < 1 || options.restarts > 100000)
      throw usage_error("--restarts must be 1 to 100000, not " + std::to_string(options.restarts));
    if (options.hops > 100000) throw usage_error("--hops must be 0 to 100000, not " + std::to_string(options.hops));
    if (options.iterations < 1 || options.iterations > 10000000)
      throw usage_error("--iterations must be 1 to 10000000, not " + std::to_string(options.iterations));
    if (!(options.seconds >= 0)) throw usage_error("--seconds must be 0 or more");

    const CoveringResult r = optimize_covering(n, options);
    const double bound = fejes_toth_bound(n);
    const double margin = general_position_margin(r.points);
    const Polyhedron p = hull_polyhedron("covering", r.points);
    const CriteriaReport criteria = check_criteria(p);
    std::string failed;
    for (const auto& v : criteria.verdicts)
      if (!v.passed) failed += (failed.empty() ? "" : "; ") + v.name + ": " + v.where;
    const std::string text = points_text(n, options, r, bound);
    if (!output.empty()) write_file_atomic(output, text.data(), text.size());

    if (json) {
      nlohmann::json j{{"points", n},
                       {"command", reproducing_command(n, options)},
                       {"seed", options.seed},
                       {"restarts_run", r.restarts_run},
                       {"best_restart", r.best_restart},
                       {"hulls", r.hulls},
                       {"covering_radius_deg", degrees(r.radius)},
                       {"fejes_toth_bound_deg", degrees(bound)},
                       {"ratio", r.radius / bound},
                       {"F", p.faces.size()},
                       {"general_position_margin", margin},
                       {"max_spherical_angle_deg", criteria.max_spherical_angle_deg},
                       {"criteria_passed", criteria.all_passed()}};
      if (!failed.empty()) j["criteria_failed"] = failed;
      if (!output.empty()) j["output"] = output;
      else {
        nlohmann::json pts = nlohmann::json::array();
        for (const Vec3& v : r.points) pts.push_back({v.x, v.y, v.z});
        j["coordinates"] = pts;
      }
      print_json(j);
      return;
    }
    std::FILE* out = output.empty() ? stderr : stdout;
    std::fprintf(out, "%zu points: %s\n", n, reproducing_command(n, options).c_str());
    std::fprintf(out, "  covering radius     %.6f degrees (best of restart %u; %u restarts, %llu hulls)\n",
                 degrees(r.radius), r.best_restart, r.restarts_run, static_cast<unsigned long long>(r.hulls));
    std::fprintf(out, "  Fejes Toth bound    %.6f degrees (ratio %.5f)\n", degrees(bound), r.radius / bound);
    std::fprintf(out, "  hull                %zu triangles, general-position margin %.3g\n", p.faces.size(), margin);
    std::fprintf(out, "  criteria            %s (largest spherical angle %.2f degrees)\n",
                 failed.empty() ? "all five pass" : ("FAIL: " + failed).c_str(), criteria.max_spherical_angle_deg);
    if (output.empty()) std::fputs(text.c_str(), stdout);
    else std::fprintf(out, "  written to          %s\n", output.c_str());
  });
}

}  // namespace normpack::cli
