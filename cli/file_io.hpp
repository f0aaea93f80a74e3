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

// Replaces `path` atomically and durably (util::write_file_replacing: an
// exclusive temporary file beside it, fsync, rename, the mode kept; a symlink
// at `path` is replaced, its target untouched), so a failure or a signal never
// leaves a half-written file. Refuses to overwrite `input` (the same file,
// through any link) unless `allow_overwrite`. Throws output_error.
void write_file_atomic(const std::string& path, const void* data, std::size_t size,
                       const std::string& input = "", bool allow_overwrite = false);

}  // namespace normpack::cli
