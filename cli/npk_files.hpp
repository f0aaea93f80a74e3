// .npk files as the commands read and report them (decode, info, verify):
// errors that name the file, and the sizes of its sections.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "normpack/container.hpp"

namespace normpack::cli {

// The file's sections and sizes, as JSON and as lines for stderr.
nlohmann::json sizes_json(const NpkInfo& info, std::size_t input_bytes);
std::string describe_sizes(const NpkInfo& info, std::size_t input_bytes);

// Reads an .npk, turning NpkError into input_error naming the file, and so
// running out of memory (std::bad_alloc): then the message says what the
// file's header asked for.
NpkContent read_npk_file(const std::string& path, const std::vector<std::uint8_t>& bytes,
                         const NpkReadOptions& options = {});
// inspect_npk and check_npk_bound (what `info` reports), errors as above;
// `bound_checked` says whether the bound could be checked under options.
// Reads the file a piece at a time (every checksum checked, memory of one
// piece).
NpkInfo inspect_npk_file(const std::string& path, const NpkReadOptions& options, bool& bound_checked);

// --max-memory SIZE (decode, info, verify): bytes, with an optional K, M or
// G suffix (powers of 1024), into options.max_memory.
void add_max_memory_option(CLI::App* cmd, NpkReadOptions& options);
// The SIZE of --max-memory in bytes; usage_error when it is not one.
std::uint64_t parse_memory_size(const std::string& text);
// "PATH: byte N: WHAT", and a hint when PATH is a mesh or raw normals given
// where an .npk belongs.
std::string npk_error_message(const std::string& path, const NpkError& e);

}  // namespace normpack::cli
