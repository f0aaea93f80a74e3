// encode --vectors and verify --vectors: arbitrary vectors with certified
// bounds (normpack/vector_codec.hpp, docs/vectors.md).
#include "vector_files.hpp"

#include <cfloat>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <new>
#include <span>
#include <vector>

#include "exit_codes.hpp"
#include "file_io.hpp"
#include "json_output.hpp"
#include "npk_files.hpp"
#include "progress.hpp"
#include "util/quote_token.hpp"

namespace normpack::cli {
namespace {

constexpr std::size_t kRawChunk = std::size_t{1} << 20;

// Raw vectors in a file: how many, or input_error for a partial one.
std::size_t raw_vector_count(const InputFile& input, const std::string& in) {
  if (input.size() % 12 != 0)
    throw input_error(in + ": " + std::to_string(input.size()) + " bytes is not a whole number of 12-byte vectors" +
                      " (a partial vector starts at byte " + std::to_string(input.size() / 12 * 12) + ")");
  return static_cast<std::size_t>(input.size() / 12);
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> parts;
  std::size_t at = 0;
  for (;;) {
    const std::size_t comma = s.find(',', at);
    parts.push_back(s.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return parts;
}

std::pair<double, double> parse_range(const std::string& text) {
  const std::vector<std::string> p = split_commas(text);
  double v[2];
  if (p.size() != 2) throw usage_error("--magnitude-range " + quote_token(text) + ": give LO,HI");
  for (int i = 0; i < 2; ++i) {
    std::size_t used = 0;
    try {
      v[i] = std::stod(p[i], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != p[i].size() || !std::isfinite(v[i]) || v[i] < 0)
      throw usage_error("--magnitude-range " + quote_token(text) + ": " + quote_token(p[i]) +
                        " is not a finite number >= 0");
  }
  if (v[0] > v[1]) throw usage_error("--magnitude-range " + quote_token(text) + ": LO is above HI");
  return {v[0], v[1]};
}

// The vectors of a file, all in memory (a mesh's property, or raw .f32 for
// verify and for the range pass of small files).
std::vector<Float3> read_vectors(const std::string& in, const VectorRequest& r) {
  if (extension_of(in) == ".f32") {
    if (r.property) throw usage_error("--vector-property is for a mesh input, not raw .f32 vectors");
    InputFile input(in);
    std::vector<Float3> v(raw_vector_count(input, in));
    input.read_next(std::as_writable_bytes(std::span(v)));
    return v;
  }
  if (!r.property)
    throw usage_error(in + ": name the mesh's per-vertex vector with --vector-property X,Y,Z (for example "
                           "vx,vy,vz); raw vectors are .f32 files");
  const std::vector<std::string> names = split_commas(*r.property);
  if (names.size() != 3) throw usage_error("--vector-property " + quote_token(*r.property) + ": give three names X,Y,Z");
  Mesh mesh;
  try {
    mesh = read_mesh(in);
  } catch (const MeshError& e) {
    throw input_error(e.what());
  } catch (const std::system_error& e) {
    throw input_error(in + ": " + e.what());
  }
  for (const MeshElement& e : mesh.elements) {
    if (e.name != "vertex") continue;
    const MeshProperty* p[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = e.find(names[k]);
      if (!p[k] || p[k]->is_list)
        throw input_error(in + ": the vertex element has no scalar property " + quote_token(names[k]));
    }
    // Read as float32, as raw vectors are (the bounds hold against these
    // values); a value that float32 cannot hold is refused, not made infinite.
    std::vector<Float3> v(e.count);
    for (std::size_t i = 0; i < e.count; ++i) {
      double x[3];
      for (int k = 0; k < 3; ++k) {
        x[k] = p[k]->value(i);
        if (std::isfinite(x[k]) && std::abs(x[k]) > FLT_MAX)
          throw input_error(in + ": vertex " + std::to_string(i) + ": " + quote_token(names[k]) + " = " +
                            std::to_string(x[k]) + " is beyond the float32 range that vectors are coded in");
      }
      v[i] = {static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2])};
    }
    return v;
  }
  throw input_error(in + ": the mesh has no vertex element");
}

// A magnitude outside the declared range is an error, never clamped.
void check_in_range(std::span<const Float3> vectors, std::size_t first, double lo, double hi, const std::string& in,
                    bool raw) {
  for (std::size_t i = 0; i < vectors.size(); ++i) {
    const Float3 v = vectors[i];
    const double m = vector_magnitude(v);
    if (m > 0 && std::isfinite(m) && (m < lo || m > hi)) {
      char what[200];
      char at[48] = "";
      if (raw) std::snprintf(at, sizeof at, " (byte %zu)", (first + i) * 12);
      std::snprintf(what, sizeof what, "vector %zu%s has magnitude %.9g, outside --magnitude-range [%.9g, %.9g]",
                    first + i, at, m, lo, hi);
      throw input_error(in + ": " + what);
    }
  }
}

VectorCodecSpec choose(const VectorRequest& r, std::span<const Float3> vectors, const std::string& in, bool raw) {
  VectorTargets t;
  t.max_angle_deg = r.max_angle_deg;
  t.max_rel_magnitude = r.max_rel_magnitude;
  t.max_abs_error = r.max_abs_error;
  t.max_rel_error = r.max_rel_error;
  t.table_free_only = r.table_free;
  if (!t.max_rel_magnitude && !t.max_abs_error && !t.max_rel_error)
    throw usage_error("--vectors needs a magnitude target: --max-rel-magnitude R (with --max-angle A), "
                      "--max-abs-error E or --max-rel-error R");
  const bool relative = t.max_rel_magnitude || t.max_rel_error;
  const auto data = magnitude_range(vectors);
  if (r.range) {
    std::tie(t.min_magnitude, t.max_magnitude) = parse_range(*r.range);
    if (relative && !(t.min_magnitude > 0))
      throw usage_error("--magnitude-range: a relative target needs LO above 0 (zero vectors are exact anyway)");
  } else if (data) {
    t.min_magnitude = relative ? data->first : 0;
    t.max_magnitude = data->second;
  } else {
    t.min_magnitude = 1;  // only zero (or invalid) vectors: any range codes them
    t.max_magnitude = 1;
  }
  if (r.range) check_in_range(vectors, 0, t.min_magnitude, t.max_magnitude, in, raw);
  if (!r.range && data && data->second > FLT_MAX)
    check_in_range(vectors, 0, 0, FLT_MAX, in, raw);  // names the vector too long for float32 to decode
  std::optional<VectorCodecSpec> spec;
  try {
    spec = fewest_bits_for_vectors(t);
  } catch (const std::invalid_argument& e) {
    throw usage_error(e.what());
  }
  if (!spec) throw unreachable_error("no vector code (at most 32 direction and 20 magnitude bits) meets these targets");
  return *spec;
}

nlohmann::json codec_json(const VectorCodec& c, std::size_t count, std::size_t invalid) {
  nlohmann::json j{{"codec", c.name()},
                   {"bits", c.bits()},
                   {"direction_codec", c.direction().name()},
                   {"direction_bits", c.direction_bits()},
                   {"magnitude_bits", c.magnitude_bits()},
                   {"magnitude_scale", c.spec().scale == MagnitudeScale::logarithmic ? "logarithmic" : "linear"},
                   {"magnitude_range", {c.spec().min_magnitude, c.spec().max_magnitude}},
                   {"vectors", count},
                   {"invalid_vectors", invalid}};
  j.update(vector_bounds_json(c.bounds()));
  return j;
}

}  // namespace

void add_vector_options(CLI::App* cmd, VectorRequest& r) {
  const char* g = "Vectors";
  cmd->add_flag("--vectors", r.vectors,
                "Arbitrary vectors (not unit normals): a direction and a magnitude code with certified bounds "
                "(docs/vectors.md)")
      ->group(g);
  cmd->add_option("--max-angle", r.max_angle_deg, "Vectors: largest angle between v and its decode, degrees")
      ->check(CLI::PositiveNumber)
      ->group(g);
  cmd->add_option("--max-rel-magnitude", r.max_rel_magnitude, "Vectors: largest | |v'| - |v| | / |v|")
      ->check(CLI::PositiveNumber)
      ->group(g);
  cmd->add_option("--max-abs-error", r.max_abs_error, "Vectors: largest |v - v'| over the magnitude range")
      ->check(CLI::PositiveNumber)
      ->group(g);
  cmd->add_option("--max-rel-error", r.max_rel_error, "Vectors: largest |v - v'| / |v|")
      ->check(CLI::PositiveNumber)
      ->group(g);
  cmd->add_option("--magnitude-range", r.range,
                  "Vectors: LO,HI, the declared range of |v| (default: the data's; a relative target needs LO > 0). "
                  "A vector outside it is an error, never clamped")
      ->group(g);
  cmd->add_option("--vector-property", r.property,
                  "Vectors from a mesh: the vertex properties X,Y,Z that hold them (e.g. vx,vy,vz)")
      ->group(g);
}

void check_vector_request(const CLI::App* cmd, const VectorRequest& r) {
  if (r.vectors) return;
  for (const char* o : {"--max-angle", "--max-rel-magnitude", "--max-abs-error", "--max-rel-error",
                        "--magnitude-range", "--vector-property"})
    if (cmd->count(o)) throw usage_error(std::string(o) + " is for arbitrary vectors: add --vectors");
}

nlohmann::json vector_bounds_json(const VectorBounds& b) {
  nlohmann::json j{{"max_angle_deg", degrees(b.max_angle)}, {"max_abs_error", b.max_abs_error}};
  if (b.max_rel_magnitude) j["max_rel_magnitude"] = *b.max_rel_magnitude;
  if (b.max_rel_error) j["max_rel_error"] = *b.max_rel_error;
  if (b.max_abs_magnitude) j["max_abs_magnitude"] = *b.max_abs_magnitude;
  return j;
}

std::string describe_vector_bounds(const VectorBounds& b) {
  char s[320];
  int n = std::snprintf(s, sizeof s, "angle <= %.6g deg, |v - v'| <= %.6g", degrees(b.max_angle), b.max_abs_error);
  if (b.max_rel_magnitude)
    n += std::snprintf(s + n, sizeof s - static_cast<std::size_t>(n), ", relative magnitude <= %.6g", *b.max_rel_magnitude);
  if (b.max_rel_error)
    n += std::snprintf(s + n, sizeof s - static_cast<std::size_t>(n), ", |v - v'| / |v| <= %.6g", *b.max_rel_error);
  if (b.max_abs_magnitude)
    std::snprintf(s + n, sizeof s - static_cast<std::size_t>(n), ", | |v'| - |v| | <= %.6g", *b.max_abs_magnitude);
  return s;
}

void encode_vectors(const std::string& in, const VectorRequest& r, const EncodeOutput& o) {
  if (extension_of(o.path) != ".npk") throw usage_error(o.path + ": vectors are encoded into an .npk file");
  Progress progress(o.quiet);
  const bool raw = extension_of(in) == ".f32";
  std::optional<InputFile> raw_input;
  std::vector<Float3> vectors;
  std::size_t count = 0;
  std::optional<VectorCodec> codec;
  if (raw) {
    // Two passes a chunk at a time (the range, then the codes): memory of a chunk.
    raw_input.emplace(in);
    count = raw_vector_count(*raw_input, in);
    const std::optional<std::pair<double, double>> declared =
        r.range ? std::optional(parse_range(*r.range)) : std::nullopt;
    std::vector<Float3> chunk(std::min(kRawChunk, count));
    std::vector<Float3> extremes;  // the chunks' smallest and largest vectors stand for them in the choice
    progress.stage("reading the magnitudes of " + in);
    for (std::size_t at = 0; at < count; at += chunk.size()) {
      const std::size_t m = std::min(chunk.size(), count - at);
      raw_input->read(at * 12, std::as_writable_bytes(std::span(chunk).first(m)));
      if (declared) {
        check_in_range(std::span<const Float3>(chunk).first(m), at, declared->first, declared->second, in, true);
        continue;
      }
      std::size_t lo = SIZE_MAX, hi = SIZE_MAX;
      double mlo = INFINITY, mhi = 0;
      for (std::size_t i = 0; i < m; ++i) {
        const Float3 v = chunk[i];
        const double mag = vector_magnitude(v);
        if (!(mag > 0) || !std::isfinite(mag)) continue;
        if (mag > FLT_MAX) check_in_range(std::span<const Float3>(chunk).first(m), at, 0, FLT_MAX, in, true);
        if (mag < mlo) mlo = mag, lo = i;
        if (mag > mhi) mhi = mag, hi = i;
      }
      if (lo != SIZE_MAX) extremes.push_back(chunk[lo]);
      if (hi != SIZE_MAX) extremes.push_back(chunk[hi]);
    }
    progress.stage("choosing the codec");
    codec.emplace(choose(r, extremes, in, true));
  } else {
    vectors = read_vectors(in, r);
    count = vectors.size();
    progress.stage("choosing the codec");
    codec.emplace(choose(r, vectors, in, false));
  }
  NpkWriteOptions opt;
  opt.zstd = o.zstd;
  opt.zstd_level = o.zstd_level;
  if (o.chunk_normals) opt.chunk_normals = o.chunk_normals;
  OutputFile output(o.path, in, o.force);
  NpkInfo info;
  progress.stage("encoding");
  try {
    NpkWriter writer(*codec, output, opt);
    if (raw) {
      std::vector<Float3> chunk(std::min(kRawChunk, count));
      for (std::size_t at = 0; at < count; at += chunk.size()) {
        const std::size_t m = std::min(chunk.size(), count - at);
        raw_input->read(at * 12, std::as_writable_bytes(std::span(chunk).first(m)));
        writer.add(std::span<const Float3>(chunk).first(m));
        progress.update(static_cast<double>(at + m) / static_cast<double>(count));
      }
    } else {
      writer.add(vectors);
    }
    info = writer.finish();
  } catch (const std::invalid_argument& e) {
    throw input_error(in + ": " + e.what());
  }
  output.commit();
  progress.done();
  if (o.json) {
    nlohmann::json j = codec_json(*codec, info.normal_count, info.invalid_count);
    j["input"] = in;
    j["output"] = o.path;
    j["format_version"] = info.version;
    j["sizes"] = sizes_json(info, raw ? static_cast<std::size_t>(raw_input->size()) : 0);
    print_json(j);
  } else if (!o.quiet) {
    std::fprintf(stderr, "%llu vectors (%llu NaN or infinite, stored as they were) -> %s\ncodec %s, %u bits a vector: %s\n",
                 static_cast<unsigned long long>(info.normal_count), static_cast<unsigned long long>(info.invalid_count),
                 o.path.c_str(), codec->name().c_str(), codec->bits(), describe_vector_bounds(codec->bounds()).c_str());
  }
}

bool verify_vectors(const std::string& in, const VectorRequest& r, bool quiet, nlohmann::json* json) {
  const std::vector<Float3> vectors = read_vectors(in, r);
  const VectorCodec codec(choose(r, vectors, in, extension_of(in) == ".f32"));
  const std::vector<std::byte> bytes = write_npk(codec, vectors);
  NpkContent back;
  try {
    back = read_npk(bytes);
  } catch (const NpkError& e) {
    throw std::logic_error(std::string("verify: the file just written does not read back: ") + e.what());
  }
  double angle = 0, abs_error = 0, rel_magnitude = 0, rel_error = 0, abs_magnitude = 0;
  std::size_t kept = 0, zero = 0;
  bool exact = true;
  for (std::size_t i = 0; i < vectors.size(); ++i) {
    const Float3 a = vectors[i], b = back.normals[i];
    if (!(std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z))) {
      exact = exact && std::memcmp(&a, &b, sizeof a) == 0;
      ++kept;
      continue;
    }
    const Vec3 va = to_vec3(a), vb = to_vec3(b);
    const double m = norm(va), mb = norm(vb);
    if (m == 0) {
      exact = exact && mb == 0;
      ++zero;
      continue;
    }
    angle = std::max(angle, mb > 0 ? angle_between(va, vb) : kPi);
    abs_error = std::max(abs_error, norm(va - vb));
    rel_error = std::max(rel_error, norm(va - vb) / m);
    rel_magnitude = std::max(rel_magnitude, std::abs(mb - m) / m);
    abs_magnitude = std::max(abs_magnitude, std::abs(mb - m));
  }
  const VectorBounds& b = codec.bounds();
  const bool ok = exact && angle <= b.max_angle && abs_error <= b.max_abs_error &&
                  (!b.max_rel_magnitude || rel_magnitude <= *b.max_rel_magnitude) &&
                  (!b.max_rel_error || rel_error <= *b.max_rel_error) &&
                  (!b.max_abs_magnitude || abs_magnitude <= *b.max_abs_magnitude);
  if (json) {
    nlohmann::json measured{{"max_angle_deg", degrees(angle)}, {"max_abs_error", abs_error}};
    if (b.max_rel_magnitude) measured["max_rel_magnitude"] = rel_magnitude;
    if (b.max_rel_error) measured["max_rel_error"] = rel_error;
    if (b.max_abs_magnitude) measured["max_abs_magnitude"] = abs_magnitude;
    nlohmann::json j = codec_json(codec, vectors.size(), kept);
    j["input"] = in;
    j["zero_vectors"] = zero;
    j["measured"] = measured;
    j["ok"] = ok;
    json->push_back(j);
  } else if (!quiet) {
    std::printf("%s: %zu vectors (%zu zero, %zu NaN or infinite), codec %s, %u bits a vector\n", in.c_str(),
                vectors.size(), zero, kept, codec.name().c_str(), codec.bits());
    std::printf("  largest angle        %.6g deg   (certified %.6g)\n", degrees(angle), degrees(b.max_angle));
    std::printf("  largest |v - v'|     %.6g       (certified %.6g)\n", abs_error, b.max_abs_error);
    if (b.max_rel_magnitude)
      std::printf("  largest rel. |v|     %.6g       (certified %.6g)\n", rel_magnitude, *b.max_rel_magnitude);
    if (b.max_rel_error)
      std::printf("  largest |v-v'|/|v|   %.6g       (certified %.6g)\n", rel_error, *b.max_rel_error);
    if (b.max_abs_magnitude)
      std::printf("  largest | |v'|-|v| | %.6g       (certified %.6g)\n", abs_magnitude, *b.max_abs_magnitude);
    std::printf("  %s\n", ok ? "ok: every vector within its certified bounds, zero and NaN/infinite ones exact"
                             : "FAILED: a bound is broken");
  }
  return ok;
}

}  // namespace normpack::cli
