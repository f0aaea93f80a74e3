// Files as the command line reads and writes them.
#include "file_io.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "exit_codes.hpp"
#include "util/file_read.hpp"
#include "util/safe_write.hpp"

namespace normpack::cli {

std::string extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw input_error(path + ": not a regular file");
  try {
    return read_whole_file(path);
  } catch (const std::runtime_error& e) {
    throw input_error(e.what());
  }
}

void write_file_atomic(const std::string& path, const void* data, std::size_t size, const std::string& input,
                       bool allow_overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!input.empty() && !allow_overwrite && fs::exists(path, ec) && fs::equivalent(path, input, ec))
    throw output_error(path + ": is the input file; refusing to overwrite it (pass --force to allow)");
  try {
    util::write_file_replacing(path, data, size);
  } catch (const util::WriteError& e) {
    throw output_error(e.what());
  }
}

}  // namespace normpack::cli
