// JSON on standard output, as every subcommand's --json prints it.
#pragma once

#include <nlohmann/json.hpp>

namespace normpack::cli {

// Prints JSON to stdout, two-space indented, with a final newline.
void print_json(const nlohmann::json& j);

}  // namespace normpack::cli
