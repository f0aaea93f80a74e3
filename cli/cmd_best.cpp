// normpack best: the codec with the smallest certified bound at a budget,
// from the compiled frontier (include/normpack/frontier.hpp).
#include <cstdio>

#include <CLI/CLI.hpp>

#include "exit_codes.hpp"
#include "json_output.hpp"
#include "normpack/frontier.hpp"
#include "normpack/vec3.hpp"

namespace normpack::cli {

// The encode/decode arguments that select exactly `spec`.
std::vector<std::string> codec_arguments(const CodecSpec& spec) {
  std::vector<std::string> a{"--method", spec.method};
  if (!spec.base.empty()) a.insert(a.end(), {"--base", spec.base});
  a.insert(a.end(), {"--bits", std::to_string(spec.bits)});
  return a;
}

void setup_best(CLI::App* cmd) {
  static unsigned bits = 16;
  static bool table_free = false, json = false;
  cmd->add_option("--bits", bits, "Bits per code (8 to 32)")->required();
  cmd->add_flag("--table-free", table_free, "Only codecs that encode and decode without a table");
  cmd->add_flag("--json", json, "JSON output");
  cmd->callback([] {
    if (bits < kFrontierMinBits || bits > kFrontierMaxBits)
      throw usage_error("--bits must be " + std::to_string(kFrontierMinBits) + " to " +
                        std::to_string(kFrontierMaxBits) + ", not " + std::to_string(bits));
    const auto c = best_codec(bits, table_free);
    if (!c) throw unreachable_error("no " + std::string(table_free ? "table-free " : "") + "codec is known at " +
                                    std::to_string(bits) + " bits");
    const auto args = codec_arguments(c->spec);
    if (json) {
      print_json({{"method", c->spec.method}, {"base", c->spec.base}, {"bits", c->spec.bits},
                  {"eps_max_deg", degrees(c->error_bound)}, {"table_free", c->table_free}, {"args", args}});
      return;
    }
    std::string line;
    for (const auto& a : args) line += (line.empty() ? "" : " ") + a;
    std::printf("%s %s, %u bits: certified bound %.6f degrees (%s)\n  select with: %s\n", c->spec.method.c_str(),
                c->spec.base.c_str(), c->spec.bits, degrees(c->error_bound), c->table_free ? "table-free" : "table",
                line.c_str());
  });
}

}  // namespace normpack::cli
