// Whole-file reads whose every read call is checked: a read that fails or
// stops short is an error naming the file and the byte offset, never a file
// judged by the part that was read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace normpack {

// Reads at most `n` bytes into `buf` at the current position: the count read,
// 0 at the end of the file, or -1 with errno set.
using ReadSome = std::function<long(char* buf, std::size_t n)>;

// Every byte `read_some` gives, to its end. `size`: what the file's size says
// it holds (fstat of a regular file), or nullopt where it cannot be known
// (pipes, /proc); the read goes to the end either way (a file that grew is
// read whole), and an end before `size` bytes is an error. EINTR is retried.
// Throws std::runtime_error "NAME: ...", naming the byte offset.
std::vector<std::uint8_t> read_all(const std::string& name, std::optional<std::uint64_t> size, const ReadSome& read_some);

// The whole file at `path` (open, fstat, read_all). Throws std::runtime_error
// "PATH: ..." when it cannot be opened, is a folder, or a read fails.
std::vector<std::uint8_t> read_whole_file(const std::string& path);

}  // namespace normpack
