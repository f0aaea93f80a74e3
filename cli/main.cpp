// normpack: unit-vector compression with a certified maximum angular error.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "command.hpp"
#include "normpack/version.hpp"

namespace normpack::cli {

// Bytes that are not UTF-8 (a file name, text quoted from a file) become
// U+FFFD rather than an exception after the work is done.
void print_json(const nlohmann::json& j) {
  std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
}

}  // namespace normpack::cli

int main(int argc, char** argv) {
  using namespace normpack::cli;
  CLI::App app{"normpack " NORMPACK_VERSION_STRING
               ": compress unit vectors (normals) into b-bit codes with a certified maximum angular error"};
  app.require_subcommand(1);
  app.set_version_flag("--version", NORMPACK_VERSION_STRING);
  for (CommandSetup setup : {add_polyhedra_command, add_bound_command, add_table1_command, add_codec_commands, add_info_command, add_verify_command, add_table2_command,
                             add_covering_command, add_methods_command, add_table3_command, add_best_command,
                             add_frontier_command, add_bench_command})
    setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : static_cast<int>(Exit::usage);
  } catch (const Failure& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return static_cast<int>(e.code);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return static_cast<int>(Exit::input);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return static_cast<int>(Exit::input);
  }
  // What was printed is the output of most commands: a full disk or a closed
  // pipe is a failed output, not success.
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "Error: writing to standard output failed: %s\n", std::strerror(errno));
    return static_cast<int>(Exit::output);
  }
  return 0;
}
