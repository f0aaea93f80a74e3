// The inputs of the file commands (encode, verify): a mesh (.ply .off .obj)
// or raw float32 normals (.f32), read, described, and encoded into .npk bytes.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "normpack/codec.hpp"
#include "normpack/container.hpp"
#include "normpack/mesh.hpp"
#include "progress.hpp"

namespace normpack::cli {

struct LoadedInput {
  std::string path;
  std::size_t file_bytes = 0;
  bool raw = false;              // .f32
  std::vector<Float3> normals;   // raw normals, or the mesh's (computed when it has none)
  std::optional<Mesh> mesh;
  bool computed = false;         // normals computed from the faces
  std::size_t degenerate_faces = 0, zero_normals = 0;
  // Raw normals streamed by encode rather than loaded: how many, and how
  // many without a direction (`normals` is then empty).
  std::optional<std::size_t> raw_count, raw_invalid;
};

// Reads .f32 raw normals (by extension) or a mesh (.ply .off .obj, by
// content). A mesh's own normals are copied into `normals` only with
// `copy_normals` (verify compares with them; encode reads them from the
// mesh). Throws input_error.
LoadedInput load_input(const std::string& path, NormalWeighting weighting, Progress& progress,
                       bool copy_normals = true);

// One line for stderr about the input ("453 vertices, 948 faces; normals
// computed ..."), and the same as JSON.
std::string describe_input(const LoadedInput& in, NormalWeighting weighting);
nlohmann::json input_json(const LoadedInput& in, NormalWeighting weighting);
// What reading the input left out (Mesh::not_kept, OBJ input), as one
// "warning: ..." line for stderr; empty when nothing was.
std::string describe_not_kept(const LoadedInput& in);

// Encodes a loaded input into .npk bytes, or into a sink (the mesh section
// streamed from the mesh).
std::vector<std::byte> encode_input(const LoadedInput& in, const Codec& codec, bool normals_only,
                                    const NpkWriteOptions& options);
NpkInfo encode_input(const LoadedInput& in, const Codec& codec, bool normals_only, NpkSink& sink,
                     const NpkWriteOptions& options);

}  // namespace normpack::cli
