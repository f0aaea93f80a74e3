// The command-line tool as the CLI tests run it: `normpack ARGS` with stdout
// and stderr captured, a scratch folder for its files, and the codecs the
// tests name.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "test_support.hpp"

namespace cli_test {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

inline fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("normpack-cli-tool-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {(std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()};
}

inline void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

// Runs `normpack ARGS`, capturing stdout and stderr; `wrapper` (a command
// such as prlimit, with its arguments) runs it when given.
inline CliRun run(const std::string& args, const std::string& wrapper = "") {
  static int n = 0;
  const fs::path err = scratch() / ("stderr-" + std::to_string(n++));
  const std::string cmd = wrapper + " '" + normpack_test::cli_path() + "' " + args + " 2>'" + err.string() + "'";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  std::size_t k;
  while ((k = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, k);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err);
  return r;
}

inline std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

inline constexpr const char* kCodec = "--method subdivision --base covering-17 --bits 16";
// Table-free, so that building it takes no time beside the meshes' own work.
inline constexpr const char* kMeshCodec = "--method dense-barycentric --base lattice-115 --bits 16";

}  // namespace cli_test
