// normpack: unit-vector compression with a certified maximum angular error.
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "exit_codes.hpp"
#include "normpack/version.hpp"
#include "subcommands.hpp"
#include "util/safe_write.hpp"

int main(int argc, char** argv) {
  using namespace normpack::cli;
  // An interrupted write leaves no temporary file behind.
  normpack::util::remove_temp_files_on_signals();
  CLI::App app{"normpack " NORMPACK_VERSION_STRING
               ": compress unit vectors (normals) into b-bit codes with a certified maximum angular error"};
  app.require_subcommand(1);
  app.set_version_flag("--version", NORMPACK_VERSION_STRING);
  add_subcommands(app);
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
