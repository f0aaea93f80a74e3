// The codec a file command uses, from its flags.
#include "codec_choice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "exit_codes.hpp"
#include "normpack/frontier.hpp"

namespace normpack::cli {

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

void add_codec_request_options(CLI::App* cmd, CodecRequest& r) {
  auto* bits = cmd->add_option("--bits", r.bits, "Bits per code, 1..32 (default " + std::to_string(kDefaultBits) +
                                                     "; without --method: the frontier's best codec at these bits, 8..32)")
                   ->check(CLI::Range(1u, 32u))
                   ->group("Codec");
  cmd->add_option("--max-error", r.max_error_deg,
                  "Target maximum angular error in degrees, (0, 180): the fewest bits whose certified bound meets it")
      ->check(CLI::Range(0.0, 180.0))
      ->excludes(bits)
      ->group("Codec");
  cmd->add_option("--method", r.method, "Codec method (see `normpack methods`; default: the frontier's choice)")
      ->group("Codec");
  cmd->add_option("--base", r.base, "Base polyhedron, for methods that take one (see `normpack polyhedra`)")
      ->group("Codec");
  cmd->add_flag("--table-free", r.table_free, "Choose only among codecs that need no table of codes")->group("Codec");
}

std::unique_ptr<Codec> build_spec(CodecSpec spec) {
  for (const auto& m : codec_methods())
    if (m.name == spec.method && !m.takes_base) spec.base.clear();
  try {
    return make_codec(spec);
  } catch (const std::invalid_argument& e) {
    throw usage_error(e.what());
  }
}

void check_base_request(const CodecRequest& r) {
  if (!r.base || !r.method) return;
  for (const auto& m : codec_methods())
    if (m.name == *r.method && !m.takes_base)
      throw usage_error("--base " + *r.base + ": method '" + *r.method + "' takes no base polyhedron");
}

ChosenCodec choose_codec(const CodecRequest& r) {
  check_base_request(r);
  if (r.max_error_deg && !(*r.max_error_deg > 0 && *r.max_error_deg < 180 && std::isfinite(*r.max_error_deg)))
    throw usage_error("--max-error must be a number of degrees in (0, 180)");
  if (r.base && !r.method) throw usage_error("--base needs --method");
  ChosenCodec out;
  if (!r.method) {
    if (r.max_error_deg) {
      const auto c = fewest_bits_for_error(radians(*r.max_error_deg), r.table_free);
      if (!c) {
        // Name the best compiled row rather than certifying 32 bits (a minute) for a message.
        unsigned top = kFrontierMinBits;
        for (const FrontierEntry& e : frontier_table()) top = std::max(top, e.bits);
        const auto best = best_codec(top, r.table_free);
        throw unreachable_error("no codec of up to " + std::to_string(kFrontierMaxBits) + " bits reaches " +
                                fmt("%g", *r.max_error_deg) + " degrees" +
                                (best ? "; for scale, " + best->spec.method + ":" + best->spec.base + ":" +
                                            std::to_string(best->spec.bits) + ", is certified to " +
                                            fmt("%.6f", degrees(best->error_bound)) + " degrees"
                                      : std::string()));
      }
      out.codec = build_spec(c->spec);
      out.how = "fewest bits whose certified bound is at most " + fmt("%g", *r.max_error_deg) + " degrees";
    } else {
      const unsigned bits = r.bits.value_or(kDefaultBits);
      const auto c = best_codec(bits, r.table_free);
      if (!c)
        throw usage_error("--bits " + std::to_string(bits) + ": the automatic choice covers " +
                          std::to_string(kFrontierMinBits) + " to " + std::to_string(kFrontierMaxBits) +
                          " bits; name a --method for other budgets");
      out.codec = build_spec(c->spec);
      out.how = "smallest certified bound at " + std::to_string(bits) + " bits" + (r.bits ? "" : " (the default)");
    }
    return out;
  }
  CodecSpec spec{*r.method, r.base.value_or(""), r.bits.value_or(kDefaultBits)};
  if (!r.max_error_deg) {
    out.codec = build_spec(spec);
    out.how = "as asked";
    return out;
  }
  // A named method: its fewest bits that meet the target.
  std::string last_error;
  for (unsigned b = 1; b <= 32; ++b) {
    spec.bits = b;
    std::unique_ptr<Codec> c;
    try {
      CodecSpec s = spec;
      for (const auto& m : codec_methods())
        if (m.name == s.method && !m.takes_base) s.base.clear();
      c = make_codec(s);
    } catch (const std::invalid_argument& e) {
      last_error = e.what();
      if (last_error.find("unknown") != std::string::npos || last_error.find("takes no base") != std::string::npos)
        throw usage_error(last_error);
      continue;
    }
    if (!c->bound_covers_encoder())
      throw usage_error("method " + *r.method + " has no certified bound for its own encoder (only for its code set); "
                        "--max-error needs one: use --bits, or a normpack method");
    if (degrees(c->error_bound()) <= *r.max_error_deg) {
      out.codec = std::move(c);
      out.how = "fewest bits of method " + *r.method + " whose certified bound is at most " +
                fmt("%g", *r.max_error_deg) + " degrees";
      return out;
    }
  }
  throw unreachable_error("method " + *r.method + (spec.base.empty() ? "" : " on " + spec.base) +
                          " reaches no certified bound of " + fmt("%g", *r.max_error_deg) + " degrees at up to 32 bits");
}

nlohmann::json codec_json(const Codec& c) {
  return {{"codec", c.name()},
          {"method", c.method()},
          {"base", c.base()},
          {"bits", c.bits()},
          {"unique_normals", c.unique_normals()},
          {"eps_max_deg", degrees(c.error_bound())},
          {"eps_max_rad", c.error_bound()},
          {"float_allowance_rad", c.float_allowance()},
          {"encodes_nearest", c.encodes_nearest()},
          {"bound_covers_encoder", c.bound_covers_encoder()}};
}

}  // namespace normpack::cli
