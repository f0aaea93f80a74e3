// Shared pieces of the file commands: codec choice, inputs, progress, sizes.
#include "tool_util.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <unistd.h>

#include "io_util.hpp"
#include "normpack/frontier.hpp"

namespace normpack::cli {

std::string extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// ---- codec choice ------------------------------------------------------------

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

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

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

// ---- progress ---------------------------------------------------------------

Progress::Progress(bool quiet)
    : enabled_(!quiet && ::isatty(2)), start_(std::chrono::steady_clock::now()), last_(start_) {}
Progress::~Progress() { done(); }

void Progress::stage(std::string label) {
  label_ = std::move(label);
  fraction_ = -1;
  draw();
}

void Progress::update(double fraction) {
  fraction_ = std::clamp(fraction, 0.0, 1.0);
  draw();
}

void Progress::draw() {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < std::chrono::seconds(1)) return;
  if (shown_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  shown_ = true;
  std::string line = "\r" + label_;
  if (fraction_ >= 0) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction_ * kWidth);
    line += " [" + std::string(filled, '#') + std::string(kWidth - filled, ' ') + "] " +
            std::to_string(static_cast<int>(fraction_ * 100)) + "%";
  } else {
    line += " ...";
  }
  line += "\033[K";
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
}

void Progress::done() {
  if (shown_) {
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
  }
  shown_ = false;
}

// ---- inputs ------------------------------------------------------------------

LoadedInput load_input(const std::string& path, NormalWeighting weighting, Progress& progress) {
  LoadedInput in;
  in.path = path;
  if (extension_of(path) == ".f32") {
    progress.stage("reading " + path);
    const auto bytes = read_file(path);
    in.file_bytes = bytes.size();
    if (bytes.size() % 12 != 0)
      throw input_error(path + ": " + std::to_string(bytes.size()) + " bytes is not a whole number of 12-byte normals" +
                        " (a partial normal starts at byte " + std::to_string(bytes.size() / 12 * 12) + ")");
    in.raw = true;
    in.normals.resize(bytes.size() / 12);
    if (!bytes.empty()) std::memcpy(in.normals.data(), bytes.data(), bytes.size());
    return in;
  }
  progress.stage("reading " + path);
  std::error_code ec;
  in.file_bytes = static_cast<std::size_t>(std::filesystem::file_size(path, ec));
  try {
    in.mesh = read_mesh(path);
  } catch (const MeshError& e) {
    throw input_error(e.what());
  } catch (const std::runtime_error& e) {
    throw input_error(e.what());
  }
  if (in.mesh->has_normals()) {
    in.normals = in.mesh->normals();
  } else {
    // Say so rather than write a file that would not decode.
    if (const std::string why = in.mesh->unusable_normals(); !why.empty()) throw input_error(path + ": " + why);
    if (!in.mesh->find("vertex") || in.mesh->vertex_count() == 0)
      throw input_error(path + ": the mesh has no vertices");
    progress.stage("computing vertex normals");
    VertexNormals vn;
    try {
      vn = compute_vertex_normals(*in.mesh, weighting);
    } catch (const std::invalid_argument& e) {
      throw input_error(path + ": " + e.what());
    }
    in.normals = std::move(vn.normals);
    in.computed = true;
    in.degenerate_faces = vn.degenerate_faces;
    in.zero_normals = vn.zero_normal_count();
  }
  return in;
}

namespace {
std::size_t face_count(const Mesh& m) {
  const MeshElement* f = m.find("face");
  return f ? f->count : 0;
}
std::size_t invalid_in(const std::vector<Float3>& v) {
  return static_cast<std::size_t>(
      std::count_if(v.begin(), v.end(), [](Float3 n) { return !unit_direction(to_vec3(n)); }));
}
}  // namespace

std::string describe_input(const LoadedInput& in, NormalWeighting weighting) {
  std::string s = in.path + ": ";
  if (in.raw) {
    s += std::to_string(in.normals.size()) + " raw normals";
  } else {
    s += std::to_string(in.mesh->vertex_count()) + " vertices, " + std::to_string(face_count(*in.mesh)) + " faces; ";
    if (in.computed) {
      s += std::string("no normals in the file: computed ") +
           (weighting == NormalWeighting::angle ? "angle-weighted" : "area-weighted") + " vertex normals, " +
           std::to_string(in.degenerate_faces) + " degenerate face(s) skipped";
    } else {
      s += std::to_string(in.normals.size()) + " normals from the file";
    }
  }
  const std::size_t bad = invalid_in(in.normals);
  if (bad)
    s += "; " + std::to_string(bad) + " normal(s) without a direction (zero, NaN or infinite), kept as they are";
  return s;
}

nlohmann::json input_json(const LoadedInput& in, NormalWeighting weighting) {
  nlohmann::json j{{"path", in.path},
                   {"bytes", in.file_bytes},
                   {"kind", in.raw ? "raw" : "mesh"},
                   {"normals", in.normals.size()},
                   {"invalid_normals", invalid_in(in.normals)}};
  if (!in.raw) {
    j["vertices"] = in.mesh->vertex_count();
    j["faces"] = face_count(*in.mesh);
    j["not_kept"] = in.mesh->not_kept;
    j["normals_computed"] = in.computed;
    if (in.computed) {
      j["weighting"] = weighting == NormalWeighting::angle ? "angle" : "area";
      j["degenerate_faces_skipped"] = in.degenerate_faces;
      j["zero_normal_vertices"] = in.zero_normals;
    }
  }
  return j;
}

std::string describe_not_kept(const LoadedInput& in) {
  if (!in.mesh || in.mesh->not_kept.empty()) return {};
  std::string s = "warning: " + in.path + ": read past, not kept in the output: ";
  for (std::size_t i = 0; i < in.mesh->not_kept.size(); ++i) s += (i ? "; " : "") + in.mesh->not_kept[i];
  return s;
}

nlohmann::json sizes_json(const NpkInfo& info, std::size_t input_bytes) {
  nlohmann::json sections = nlohmann::json::array();
  for (const NpkSection& s : info.sections)
    sections.push_back({{"tag", s.tag}, {"offset", s.offset}, {"stored_bytes", s.stored_bytes},
                        {"raw_bytes", s.raw_bytes}, {"zstd", s.zstd}});
  const double n = static_cast<double>(info.normal_count);
  std::uint64_t codes_stored = info.sections.empty() ? 0 : info.sections[0].stored_bytes;
  nlohmann::json j{{"file_bytes", info.file_bytes},
                   {"sections", sections},
                   {"raw_normals_bytes", 12 * info.normal_count},
                   {"code_bits_per_normal", n > 0 ? 8.0 * static_cast<double>(codes_stored) / n : 0.0}};
  if (input_bytes) j["input_bytes"] = input_bytes;
  return j;
}

std::string describe_sizes(const NpkInfo& info, std::size_t input_bytes) {
  char b[256];
  std::string s;
  std::snprintf(b, sizeof b, "  %-6s %12s %12s\n", "", "stored", "raw");
  s += b;
  for (const NpkSection& sec : info.sections) {
    std::snprintf(b, sizeof b, "  %-6s %12llu %12llu%s\n", sec.tag.c_str(),
                  static_cast<unsigned long long>(sec.stored_bytes), static_cast<unsigned long long>(sec.raw_bytes),
                  sec.zstd ? "  (zstd)" : "");
    s += b;
  }
  const unsigned long long raw = 12 * info.normal_count;
  std::snprintf(b, sizeof b, "  file   %12zu bytes", info.file_bytes);
  s += b;
  if (input_bytes) {
    std::snprintf(b, sizeof b, " (input %zu bytes, %.1f%%)", input_bytes,
                  100.0 * static_cast<double>(info.file_bytes) / static_cast<double>(input_bytes));
    s += b;
  }
  if (info.normal_count) {
    const double code_bytes = info.sections.empty() ? 0 : static_cast<double>(info.sections[0].stored_bytes);
    std::snprintf(b, sizeof b, "; normals %.2f bits each, %.1f%% of float32 xyz (%llu bytes)",
                  8.0 * code_bytes / static_cast<double>(info.normal_count),
                  100.0 * code_bytes / static_cast<double>(raw), raw);
    s += b;
  }
  return s + "\n";
}

std::vector<std::byte> encode_input(const LoadedInput& in, const Codec& codec, bool normals_only,
                                    const NpkWriteOptions& options) {
  if (in.raw) return write_npk(codec, in.normals, options);
  if (in.computed) return write_npk(codec, *in.mesh, in.normals, !normals_only, options);
  return write_npk(codec, *in.mesh, {}, !normals_only, options);
}

std::string npk_error_message(const std::string& path, const NpkError& e) {
  std::string m = path + ": " + e.what();
  const std::string ext = extension_of(path);
  if (e.byte_offset() == 0 && (ext == ".ply" || ext == ".off" || ext == ".obj" || ext == ".f32"))
    m += " (a mesh or raw normals: `normpack encode` makes an .npk of it, `normpack verify` round-trips it)";
  return m;
}

NpkContent read_npk_file(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  try {
    return read_npk(std::as_bytes(std::span(bytes)));
  } catch (const NpkError& e) {
    throw input_error(npk_error_message(path, e));
  }
}

}  // namespace normpack::cli
