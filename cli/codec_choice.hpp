// The codec a file command uses, from its --bits / --max-error / --method /
// --base / --table-free flags (encode, decode of raw codes, verify).
#pragma once

#include <functional>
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
  std::optional<std::string> name;  // --codec: the full name, "method:base:bits" or "method:bits"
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

// Adds --codec, --bits, --max-error, --method, --base, --table-free.
void add_codec_request_options(CLI::App* cmd, CodecRequest& r);
// Throws usage_error when --base is given for a method that takes none
// (rather than dropping it without a word).
void check_base_request(const CodecRequest& r);
// Throws usage_error for an impossible request (check_base_request's
// included), unreachable_error when no codec meets --max-error.
// `notice` hears, before the wait, of a construction that takes long (a
// named method's tables and run-time certification at many bits).
ChosenCodec choose_codec(const CodecRequest& r, const std::function<void(const std::string&)>& notice = {});

// The spec of a full codec name as Codec::name() spells it; usage_error
// when it is not one.
CodecSpec parse_codec_name(const std::string& name);

// Whether building `spec` and certifying its bound takes long: a named
// method at kCostlyBits or more, other than a frontier row (whose bound is
// compiled in).
constexpr unsigned kCostlyBits = 22;
bool costly_construction(const CodecSpec& spec);

// The codec of `spec` exactly (a default base given to a method without one
// is dropped); what make_codec refuses becomes a usage_error.
std::unique_ptr<Codec> build_spec(CodecSpec spec);

// The codec's certified bound, certifying it now if need be; a codec that
// has none at its budget (std::domain_error: fibonacci past 24 bits) is a
// usage_error: the request, not the input, is at fault.
double certified_bound(const Codec& c);

// Whether the codec's encoder is nearest; null where that would cost a
// certification its compiled bound spared (a frontier row at kCostlyBits
// bits or more).
nlohmann::json nearest_json(const Codec& c);
nlohmann::json codec_json(const Codec& c);

}  // namespace normpack::cli
