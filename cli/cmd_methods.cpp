// normpack methods: every codec method, with a one-line summary.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "json_output.hpp"
#include "normpack/codec.hpp"

namespace normpack::cli {

void setup_methods(CLI::App* cmd) {
  static bool json = false;
  cmd->add_flag("--json", json, "One JSON object per method");
  cmd->callback([] {
    if (json) {
      nlohmann::json rows = nlohmann::json::array();
      for (const auto& m : codec_methods())
        rows.push_back({{"method", m.name}, {"takes_base", m.takes_base}, {"summary", m.summary}});
      print_json(rows);
      return;
    }
    for (const auto& m : codec_methods())
      std::printf("%-19s %s%s\n", m.name.c_str(), m.takes_base ? "[--base] " : "", m.summary.c_str());
  });
}

}  // namespace normpack::cli
