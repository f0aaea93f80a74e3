// The codec a file command uses, from its --bits / --max-error / --method /
// --base / --table-free flags (encode, decode of raw codes, verify).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "normpack/codec.hpp"

namespace normpack::cli {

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

}  // namespace normpack::cli
