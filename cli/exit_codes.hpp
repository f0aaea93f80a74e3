// The command line's kinds of failure and their exit codes. A subcommand
// throws one; main prints "Error: ..." to stderr and exits with its code.
#pragma once

#include <stdexcept>
#include <string>

namespace normpack::cli {

// Exit codes (as gltfpack's): 0 done, 1 usage, 2 bad input, 3 target not
// reachable, 4 output failed.
enum class Exit : int { ok = 0, usage = 1, input = 2, unreachable = 3, output = 4 };

struct Failure : std::runtime_error {
  Exit code;
  Failure(Exit c, const std::string& what) : std::runtime_error(what), code(c) {}
};
inline Failure usage_error(const std::string& w) { return {Exit::usage, w}; }
inline Failure input_error(const std::string& w) { return {Exit::input, w}; }
inline Failure unreachable_error(const std::string& w) { return {Exit::unreachable, w}; }
inline Failure output_error(const std::string& w) { return {Exit::output, w}; }

}  // namespace normpack::cli
