// The codec a file command uses, from its flags.
#include "codec_choice.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "exit_codes.hpp"
#include "normpack/frontier.hpp"
#include "normpack/research/frontier.hpp"

namespace normpack::cli {

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

void add_codec_request_options(CLI::App* cmd, CodecRequest& r) {
  auto* name = cmd->add_option("--codec", r.name,
                               "The codec by its full name, as encode prints it: METHOD:BASE:BITS, or METHOD:BITS for a "
                               "method without a base (alone: not with the other codec options)")
                   ->group("Codec");
  auto* bits = cmd->add_option("--bits", r.bits, "Bits per code, 1..32 (default " + std::to_string(kDefaultBits) +
                                                     "; without --method: the frontier's best codec at these bits, 8..32)")
                   ->check(CLI::Range(1u, 32u))
                   ->group("Codec");
  auto* max_error = cmd->add_option("--max-error", r.max_error_deg,
                  "Target maximum angular error in degrees, (0, 180): the fewest bits whose certified bound meets it")
      ->check(CLI::Range(0.0, 180.0))
      ->excludes(bits)
      ->group("Codec");
  auto* method = cmd->add_option("--method", r.method,
                                 "Codec method (see `normpack methods`; default: the frontier's choice, ready at once "
                                 "with its bound compiled in). A named method builds its tables and certifies its "
                                 "bound when run: at " + std::to_string(kCostlyBits) +
                                     " bits or more that can take minutes and gigabytes (fibonacci at 24 bits: over "
                                     "a minute), and a note on stderr says so first")
                     ->group("Codec");
  auto* base = cmd->add_option("--base", r.base, "Base polyhedron, for methods that take one (see `normpack polyhedra`)")
                   ->group("Codec");
  auto* table_free =
      cmd->add_flag("--table-free", r.table_free, "Choose only among codecs that need no table of codes")->group("Codec");
  for (CLI::Option* o : {bits, max_error, method, base, table_free}) name->excludes(o);
}

CodecSpec parse_codec_name(const std::string& name) {
  const auto bad = [&](const std::string& why) {
    return usage_error("--codec " + name + ": " + why + " (want METHOD:BASE:BITS or METHOD:BITS, as encode prints it)");
  };
  const std::size_t first = name.find(':'), last = name.rfind(':');
  if (first == std::string::npos || first == 0) throw bad("no method");
  const std::string digits = name.substr(last + 1);
  unsigned bits = 0;
  const auto res = std::from_chars(digits.data(), digits.data() + digits.size(), bits);
  if (digits.empty() || res.ec != std::errc() || res.ptr != digits.data() + digits.size() || bits < 1 || bits > 32)
    throw bad("'" + digits + "' is not a number of bits, 1..32");
  CodecSpec spec{name.substr(0, first), first == last ? std::string() : name.substr(first + 1, last - first - 1), bits};
  if (first != last && spec.base.empty()) throw bad("an empty base");
  return spec;
}

bool costly_construction(const CodecSpec& spec) {
  return spec.bits >= kCostlyBits && !find_frontier_row(frontier_table(), spec);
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

ChosenCodec choose_codec(const CodecRequest& r, const std::function<void(const std::string&)>& notice) {
  const auto warn_if_costly = [&](const CodecSpec& spec) {
    if (!notice || !costly_construction(spec)) return;
    notice(spec.method + (spec.base.empty() ? "" : " on " + spec.base) + " at " + std::to_string(spec.bits) +
           " bits is no frontier row: its tables are built and its bound certified now, which can take minutes "
           "and gigabytes (the frontier's codec at these bits, chosen without --method, is ready at once)");
  };
  if (r.name) {
    if (r.bits || r.max_error_deg || r.method || r.base || r.table_free)
      throw usage_error("--codec names the whole codec: give it without --bits, --max-error, --method, --base and "
                        "--table-free");
    const CodecSpec spec = parse_codec_name(*r.name);
    warn_if_costly(spec);
    ChosenCodec out;
    out.codec = build_spec(spec);
    out.how = "as named";
    return out;
  }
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
                                (best ? "; for scale, " + best->spec.name() + ", is certified to " +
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
    warn_if_costly(spec);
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

double certified_bound(const Codec& c) {
  try {
    return c.error_bound();
  } catch (const std::domain_error& e) {  // a budget the method's bound does not reach
    throw usage_error(std::string(e.what()) + "; choose fewer bits or another method");
  }
}

nlohmann::json nearest_json(const Codec& c) {
  // A frontier row's bound is compiled in, but whether its encoder is
  // nearest is known only from the full certificate (a minute at 32 bits):
  // not checked for such rows at kCostlyBits and more, as `normpack bound` does.
  if (c.bits() >= kCostlyBits && !costly_construction({c.method(), c.base(), c.bits()})) return nullptr;
  return c.encodes_nearest();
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
          {"encodes_nearest", nearest_json(c)},
          {"bound_covers_encoder", c.bound_covers_encoder()}};
}

}  // namespace normpack::cli
