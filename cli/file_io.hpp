// Files as the command line reads and writes them: whole-file reads, atomic
// writes, and the extension that decides a file's kind.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace normpack::cli {

// Lower-case extension of a path, with its dot (".ply").
std::string extension_of(const std::string& path);

// The whole file; throws input_error naming the file when it cannot be read.
std::vector<std::uint8_t> read_file(const std::string& path);

// Writes to a temporary file beside `path`, then renames it into place, so a
// failure never leaves a half-written file. Refuses to overwrite `input`
// (the same file by path) unless `allow_overwrite`. Throws output_error.
void write_file_atomic(const std::string& path, const void* data, std::size_t size,
                       const std::string& input = "", bool allow_overwrite = false);

}  // namespace normpack::cli
