// .npk files as the commands read and report them (decode, info, verify):
// errors that name the file, and the sizes of its sections.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "normpack/container.hpp"

namespace normpack::cli {

// The file's sections and sizes, as JSON and as lines for stderr.
nlohmann::json sizes_json(const NpkInfo& info, std::size_t input_bytes);
std::string describe_sizes(const NpkInfo& info, std::size_t input_bytes);

// Reads an .npk, turning NpkError into input_error naming the file.
NpkContent read_npk_file(const std::string& path, const std::vector<std::uint8_t>& bytes);
// "PATH: byte N: WHAT", and a hint when PATH is a mesh or raw normals given
// where an .npk belongs.
std::string npk_error_message(const std::string& path, const NpkError& e);

}  // namespace normpack::cli
