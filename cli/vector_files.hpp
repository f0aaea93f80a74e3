// Arbitrary vectors on the command line (encode --vectors, verify
// --vectors, info and decode of version-3 files): the targets, the input
// (raw .f32 x y z, or a mesh's per-vertex property), and the reports.
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "normpack/container.hpp"
#include "normpack/vector_codec.hpp"

namespace normpack::cli {

struct VectorRequest {
  bool vectors = false;
  std::optional<double> max_angle_deg, max_rel_magnitude, max_abs_error, max_rel_error;
  std::optional<std::string> range;     // "LO,HI": the declared magnitude range
  std::optional<std::string> property;  // "X,Y,Z": a mesh's per-vertex vector
  bool table_free = false;
};

// --vectors, --max-angle, --max-rel-magnitude, --max-abs-error,
// --max-rel-error, --magnitude-range, --vector-property (and --table-free
// comes from the codec options).
void add_vector_options(CLI::App* cmd, VectorRequest& r);
// usage_error when a vector option is given without --vectors.
void check_vector_request(const CLI::App* cmd, const VectorRequest& r);

struct EncodeOutput {
  std::string path;
  bool force = false, quiet = false, json = false, zstd = false;
  int zstd_level = 19;
  std::uint32_t chunk_normals = 0;
};
void encode_vectors(const std::string& in, const VectorRequest& r, const EncodeOutput& out);
// Round trip in memory; returns false (and says so) when a bound is broken.
// With `json`, appends the input's report to it instead of printing.
bool verify_vectors(const std::string& in, const VectorRequest& r, bool quiet, nlohmann::json* json);

// The certified bounds under the keys max_angle_deg, max_abs_error,
// max_rel_magnitude, max_rel_error, max_abs_magnitude (those that apply).
nlohmann::json vector_bounds_json(const VectorBounds& b);
std::string describe_vector_bounds(const VectorBounds& b);

}  // namespace normpack::cli
