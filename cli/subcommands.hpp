// The subcommands of `normpack`: one table, in the order `normpack --help`
// lists them. main registers every subcommand from it; nothing else lists
// them.
#pragma once

#include <span>

#include <CLI/CLI.hpp>

namespace normpack::cli {

// Adds a subcommand's options and callback to `cmd`, which the table has
// already created with the subcommand's name and summary. The callback
// throws Failure (exit_codes.hpp), or std::invalid_argument read as bad
// input, on error.
using SubcommandSetup = void (*)(CLI::App* cmd);

struct Subcommand {
  const char* name;
  const char* summary;  // one line, as `normpack --help` prints it
  SubcommandSetup setup;
};

std::span<const Subcommand> subcommands();

// Creates every subcommand of the table under `app`, in the table's order.
void add_subcommands(CLI::App& app);

}  // namespace normpack::cli
