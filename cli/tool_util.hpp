// Shared pieces of the file commands (encode, decode, info, verify): codec
// choice from --bits / --max-error / --method / --base, input loading (mesh
// or raw .f32), the progress bar, and the size summary.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "normpack/codec.hpp"
#include "normpack/container.hpp"
#include "normpack/mesh.hpp"

namespace normpack::cli {

// Lower-case extension of a path, with its dot (".ply").
std::string extension_of(const std::string& path);

// ---- codec choice ------------------------------------------------------------

// What the user asked for. Without --bits or --max-error: 16 bits
// (kDefaultBits). Without --method: the frontier's best codec (best_codec /
// fewest_bits_for_error); with --method (and --base): that method, at the
// given bits or the fewest bits whose certified bound meets --max-error.
struct CodecRequest {
  std::optional<unsigned> bits;
  std::optional<double> max_error_deg;
  std::optional<std::string> method, base;
  bool table_free = false;
};
constexpr unsigned kDefaultBits = 16;

struct ChosenCodec {
  std::unique_ptr<Codec> codec;
  std::string how;  // one line: why this codec ("fewest bits for 0.6 deg", ...)
};

// Adds --bits, --max-error, --method, --base, --table-free.
void add_codec_request_options(CLI::App* cmd, CodecRequest& r);
// Throws usage_error when --base is given for a method that takes none
// (rather than dropping it without a word).
void check_base_request(const CodecRequest& r);
// Throws usage_error for an impossible request (check_base_request's
// included), unreachable_error when no codec meets --max-error.
ChosenCodec choose_codec(const CodecRequest& r);

// The codec of `spec` exactly (a default base given to a method without one
// is dropped); what make_codec refuses becomes a usage_error.
std::unique_ptr<Codec> build_spec(CodecSpec spec);

nlohmann::json codec_json(const Codec& c);

// ---- progress ---------------------------------------------------------------

// A one-line progress bar on stderr, shown only when stderr is a terminal,
// not quiet, and the work has taken over a second. Cleared when done.
class Progress {
 public:
  explicit Progress(bool quiet);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void stage(std::string label);       // a new stage, fraction unknown
  void update(double fraction);        // of the current stage, 0..1
  void done();                         // clears the line

 private:
  void draw();
  bool enabled_;
  bool shown_ = false;
  std::string label_;
  double fraction_ = -1;
  std::chrono::steady_clock::time_point start_, last_;
};

// ---- inputs ------------------------------------------------------------------

struct LoadedInput {
  std::string path;
  std::size_t file_bytes = 0;
  bool raw = false;              // .f32
  std::vector<Float3> normals;   // raw normals, or the mesh's (computed when it has none)
  std::optional<Mesh> mesh;
  bool computed = false;         // normals computed from the faces
  std::size_t degenerate_faces = 0, zero_normals = 0;
};

// Reads .f32 raw normals (by extension) or a mesh (.ply .off .obj, by
// content). Throws input_error.
LoadedInput load_input(const std::string& path, NormalWeighting weighting, Progress& progress);

// One line for stderr about the input ("453 vertices, 948 faces; normals
// computed ..."), and the same as JSON.
std::string describe_input(const LoadedInput& in, NormalWeighting weighting);
nlohmann::json input_json(const LoadedInput& in, NormalWeighting weighting);
// What reading the input left out (Mesh::not_kept, OBJ input), as one
// "warning: ..." line for stderr; empty when nothing was.
std::string describe_not_kept(const LoadedInput& in);

// The file's sections and sizes, as JSON and as lines for stderr.
nlohmann::json sizes_json(const NpkInfo& info, std::size_t input_bytes);
std::string describe_sizes(const NpkInfo& info, std::size_t input_bytes);

// Encodes a loaded input into .npk bytes.
std::vector<std::byte> encode_input(const LoadedInput& in, const Codec& codec, bool normals_only,
                                    const NpkWriteOptions& options);

// Reads an .npk, turning NpkError into input_error naming the file.
NpkContent read_npk_file(const std::string& path, const std::vector<std::uint8_t>& bytes);
// "PATH: byte N: WHAT", and a hint when PATH is a mesh or raw normals given
// where an .npk belongs.
std::string npk_error_message(const std::string& path, const NpkError& e);

}  // namespace normpack::cli
