// normpack bound: the certified bound of one (base, method, bits).
#include <cstdio>

#include <CLI/CLI.hpp>

#include "exit_codes.hpp"
#include "json_output.hpp"
#include "normpack/research/bounds.hpp"
#include "normpack/codec.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/refine.hpp"

namespace normpack::cli {

void setup_bound(CLI::App* cmd) {
  static std::string base, method = "subdivision";
  static unsigned bits = 16;
  static bool json = false;
  cmd->add_option("--base", base, "Base polyhedron (see `normpack polyhedra`)")->required();
  cmd->add_option("--method", method, "subdivision or barycentric")->capture_default_str();
  cmd->add_option("--bits", bits, "Bits per code")->required();
  cmd->add_flag("--json", json, "JSON output");
  cmd->callback([] {
    // Codes are 32-bit integers; beyond 40 bits Eq. 9 is not even evaluated.
    if (bits < 1 || bits > 32)
      throw input_error("--bits must be 1 to 32 (codes are 32-bit integers), not " + std::to_string(bits));
    const Polyhedron p = make_polyhedron(base);
    nlohmann::json j{{"base", base}, {"method", method}, {"bits", bits}, {"F", p.faces.size()}};
    double bound = 0;
    std::uint64_t unique = 0, codes = 0;
    bool nearest = false;
    if (method == "subdivision") {
      const auto level = subdivision_level_for_bits(p.faces.size(), bits);
      if (!level) throw input_error("no subdivision level of " + base + " fits " + std::to_string(bits) + " bits");
      bound = subdivision_error_bound(p, *level);
      unique = codes = subdivision_vertex_count(p.faces.size(), *level);
      j["level"] = *level;
      // Checking convexity and acuteness needs the explicit mesh: done up to
      // 20 bits (a million vertices); above that only the bound is computed.
      if (bits <= 20) nearest = make_codec({method, base, bits})->encodes_nearest();
      else j["nearest_checked"] = false;
    } else if (method == "barycentric") {
      const auto layout = barycentric_layout_for_bits(p.faces.size(), bits);
      if (!layout)
        throw input_error("barycentric on " + base + " needs " +
                          std::to_string(barycentric_layout_for_bits(p.faces.size(), 32)->face_bits + 2) +
                          " to 32 bits, not " + std::to_string(bits));
      const auto codec = make_codec({method, base, bits});
      bound = codec->error_bound();
      nearest = codec->encodes_nearest();
      unique = codec->unique_normals();
      codes = p.faces.size() * (std::uint64_t{layout->d} + 1) * (layout->d + 2) / 2;
      j["c"] = layout->coord_bits;
      j["d"] = layout->d;
      j["face_bits"] = layout->face_bits;
    } else {
      throw usage_error("--method must be subdivision or barycentric, not '" + method + "'");
    }
    j["codes_used"] = codes;
    j["unique_normals"] = unique;
    j["eps_max_deg"] = degrees(bound);
    j["encodes_nearest"] = nearest;
    if (json) {
      print_json(j);
      return;
    }
    std::printf("%s, %s, %u bits\n", base.c_str(), method.c_str(), bits);
    if (j.contains("level")) std::printf("  level            %d\n", j["level"].get<int>());
    else std::printf("  c, d             %u, %u (face id %u bits)\n", j["c"].get<unsigned>(), j["d"].get<unsigned>(),
                     j["face_bits"].get<unsigned>());
    std::printf("  codes used       %llu of %llu\n", static_cast<unsigned long long>(codes),
                static_cast<unsigned long long>(std::uint64_t{1} << bits));
    std::printf("  unique normals   %llu\n", static_cast<unsigned long long>(unique));
    std::printf("  certified bound  %.6f degrees\n", degrees(bound));
    std::printf("  nearest encoder  %s\n", nearest ? "yes (refined faces acute, refinement convex)"
                                          : j.contains("nearest_checked") ? "not checked above 20 bits"
                                                                          : "not guaranteed (bound still holds)");
  });
}

}  // namespace normpack::cli
