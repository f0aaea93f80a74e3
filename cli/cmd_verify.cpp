// normpack verify IN...: the round trip in memory. A mesh or .f32 input is
// encoded with the codec options given (as `encode` would), decoded back and
// compared: every normal within the certified bound (plus the float32
// allowance), normals without a direction given back bit for bit, and with
// the mesh section everything else of the mesh identical. An .npk input is
// decoded fully (checksums, codec, fingerprint, codes, mesh), like `zstd -t`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <optional>

#include <CLI/CLI.hpp>

#include "codec_choice.hpp"
#include "exit_codes.hpp"
#include "file_io.hpp"
#include "input_files.hpp"
#include "json_output.hpp"
#include "npk_files.hpp"
#include "progress.hpp"
#include "vector_files.hpp"

namespace normpack::cli {
namespace {

bool same_component(float a, float b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, 4) == 0;
}

// Removes nx ny nz from the element that holds the normals.
void strip_normals(Mesh& m) {
  const MeshElement* ne = m.normal_element();
  if (!ne) return;
  MeshElement& e = m.elements[static_cast<std::size_t>(ne - m.elements.data())];
  std::erase_if(e.properties, [](const MeshProperty& p) { return p.name == "nx" || p.name == "ny" || p.name == "nz"; });
}

// Empty when equal; else what differs.
std::string mesh_difference(const Mesh& original, const Mesh& decoded, bool appended) {
  Mesh a = original, b = decoded;
  if (!appended) strip_normals(a);
  strip_normals(b);
  if (a.source_format != b.source_format) return "source format";
  if (a.ply_encoding != b.ply_encoding) return "PLY encoding";
  if (a.elements.size() != b.elements.size()) return "element count";
  for (std::size_t i = 0; i < a.elements.size(); ++i)
    if (a.elements[i].ascii_trailing_space != b.elements[i].ascii_trailing_space) return "ascii layout";
  if (write_ply_to_string(a, PlyEncoding::binary_little_endian) !=
      write_ply_to_string(b, PlyEncoding::binary_little_endian))
    return "elements, properties, comments or values";
  if (!appended) {  // invalid normals: their original bits, in their own types
    const MeshElement* ea = original.normal_element();
    const MeshElement* eb = decoded.normal_element();
    if (!eb || ea->name != eb->name) return "the normals' element";
    for (const char* n : {"nx", "ny", "nz"}) {
      const MeshProperty *pa = ea->find(n), *pb = eb->find(n);
      if (!pb || pa->type != pb->type || pa->type_spelling != pb->type_spelling) return std::string("property ") + n;
    }
  }
  return {};
}

struct Args {
  std::vector<std::string> inputs;
  CodecRequest codec;
  bool normals_only = false, zstd = false, quiet = false, json = false, angle = false;
  int zstd_level = 19;
  NpkReadOptions read;
};

// An input that cannot be read (missing, not a mesh, a corrupt .npk): said,
// and the other inputs still verified; the command then exits 2.
struct UnreadableInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// read(), its bad-input failures (and the std::invalid_argument of a file
// whose codec cannot be built) turned into UnreadableInput; other failures
// (usage, output) stay the command's.
template <class Read>
auto read_input(const Read& read) {
  try {
    return read();
  } catch (const Failure& e) {
    if (e.code != Exit::input) throw;
    throw UnreadableInput(e.what());
  } catch (const std::invalid_argument& e) {
    throw UnreadableInput(e.what());
  }
}

nlohmann::json verify_npk(const std::string& path, const NpkReadOptions& read) {
  const NpkContent c = read_input([&] { return read_npk_file(path, read_file(path), read); });
  nlohmann::json j{{"input", path},
                   {"kind", "npk"},
                   {"ok", true},
                   {"codec", c.info.spec.name()},
                   {"eps_max_deg", degrees(c.info.error_bound)},
                   {"normals", c.info.normal_count},
                   {"invalid_normals", c.info.invalid_count},
                   {"mesh_section", c.info.has_mesh},
                   {"sizes", sizes_json(c.info, 0)}};
  if (c.info.vectors) {  // a file of vectors: its codec and bounds, checked by the reader
    j["codec"] = c.info.vectors->name();
    j["direction_codec"] = c.info.spec.name();
    j["bits"] = c.info.spec.bits + c.info.vectors->magnitude_bits;
    j.update(vector_bounds_json(c.info.vector_bounds));
  }
  return j;
}

// `chosen` is built once for every input: the request does not depend on
// the input, and building (and certifying) a codec can take longer than a
// round trip.
nlohmann::json verify_round_trip(const Args& a, const std::string& path, Progress& progress,
                                 const ChosenCodec& chosen) {
  const NormalWeighting weighting = a.angle ? NormalWeighting::angle : NormalWeighting::area;
  const LoadedInput in = read_input([&] { return load_input(path, weighting, progress); });
  const Codec& codec = *chosen.codec;
  const double bound = codec.error_bound();
  NpkWriteOptions opt;
  opt.zstd = a.zstd;
  opt.zstd_level = a.zstd_level;
  progress.stage("encoding " + path);
  opt.progress = [&](double f) { progress.update(f); };
  const std::vector<std::byte> bytes = encode_input(in, codec, a.normals_only, opt);
  progress.stage("decoding");
  NpkContent c;
  std::vector<std::string> problems;
  try {
    // Decoded by the codec that encoded it (a reader would build the same one
    // from the file's spec; building it twice costs seconds for table codecs).
    NpkReadOptions read;
    read.codec = &codec;
    read.max_memory = UINT64_MAX;  // the input's own round trip: its memory is already held
    c = read_npk(bytes, read);
  } catch (const NpkError& e) {
    problems.push_back(std::string("the encoded file does not decode: ") + e.what());
  }
  double max_rad = 0, sum = 0;
  std::size_t measured = 0, over = 0, invalid = 0, lost = 0;
  if (problems.empty()) {
    if (c.normals.size() != in.normals.size()) problems.push_back("normal count changed");
    for (std::size_t i = 0; i < std::min(c.normals.size(), in.normals.size()); ++i) {
      const Float3 o = in.normals[i], d = c.normals[i];
      if (!unit_direction(to_vec3(o))) {
        ++invalid;
        if (!same_component(o.x, d.x) || !same_component(o.y, d.y) || !same_component(o.z, d.z)) ++lost;
        continue;
      }
      const double e = angle_between(to_vec3(o), to_vec3(d));
      max_rad = std::max(max_rad, e);
      sum += e;
      ++measured;
      if (!(e <= bound + codec.float_allowance())) ++over;
    }
    // A comparison method's bound is for its code set, not its own encoder
    // (Codec::bound_covers_encoder): report the excess, it is not a failure.
    if (over && codec.bound_covers_encoder())
      problems.push_back(std::to_string(over) + " normal(s) beyond the certified bound");
    if (lost) problems.push_back(std::to_string(lost) + " normal(s) without a direction not given back as they were");
    if (in.mesh && !a.normals_only) {
      if (!c.mesh) {
        problems.push_back("the mesh section is missing");
      } else if (const std::string d = mesh_difference(*in.mesh, *c.mesh, in.computed); !d.empty()) {
        problems.push_back("the mesh changed: " + d);
      }
    }
  }
  nlohmann::json j{{"input", input_json(in, weighting)},
                   {"kind", in.raw ? "raw" : "mesh"},
                   {"ok", problems.empty()},
                   {"codec", codec_json(codec)},
                   {"choice", chosen.how},
                   {"eps_max_deg", degrees(bound)}, {"bound_covers_encoder", codec.bound_covers_encoder()}, {"beyond_bound", over},
                   {"measured_max_error_deg", degrees(max_rad)},
                   {"measured_mean_error_deg", measured ? degrees(sum / static_cast<double>(measured)) : 0.0},
                   {"normals", in.normals.size()},
                   {"invalid_normals", invalid},
                   {"mesh_identical", in.mesh && !a.normals_only && problems.empty()},
                   {"bytes_before", in.file_bytes},
                   {"bytes_after", bytes.size()},
                   {"raw_normals_bytes", 12 * in.normals.size()},
                   {"problems", problems}};
  if (problems.empty()) j["sizes"] = sizes_json(c.info, in.file_bytes);
  return j;
}

}  // namespace

void setup_verify(CLI::App* cmd) {
  cmd->footer(
      "For each mesh (.ply .off .obj) or .f32 input: encodes it as `normpack encode` would with the same options, "
      "decodes it, and checks every normal is within the certified bound, normals without a direction come back "
      "as they were, and the rest of the mesh is identical; prints the certified bound, the measured max and mean "
      "error, and the bytes before and after. For an .npk input: decodes it fully.\n"
      "An input that cannot be read or is refused is said (JSON: kind \"unreadable\", with its error) and the "
      "others are still verified.\n"
      "Exit codes: 0 all good, 1 usage, 2 an input could not be verified, 3 a round trip failed its check (or "
      "the codec asked for cannot be had), whatever else happened.");
  static Args a;
  cmd->add_option("inputs", a.inputs, "Meshes (.ply .off .obj), raw normals (.f32) or .npk files")->required();
  add_codec_request_options(cmd, a.codec);
  add_max_memory_option(cmd, a.read);
  cmd->add_flag("--normals-only", a.normals_only, "Store only the normals, not the rest of the mesh")->group("Contents");
  cmd->add_flag("--angle-weighted", a.angle, "For a mesh without normals: angle-weighted normals (default: area)")
      ->group("Contents");
  cmd->add_flag("--zstd", a.zstd, "Add the lossless zstd stage")->group("Contents");
  cmd->add_option("--zstd-level", a.zstd_level, "zstd level, 1..22 (implies --zstd)")
      ->check(CLI::Range(1, 22))
      ->capture_default_str()
      ->group("Contents");
  static VectorRequest vr;
  add_vector_options(cmd, vr);
  cmd->add_flag("-q,--quiet", a.quiet, "No messages or progress bar on stderr (errors still)")->group("Output");
  cmd->add_flag("--json", a.json, "One JSON object per input (an array) on stdout")->group("Output");
  cmd->callback([cmd] {
    if (cmd->count("--zstd-level")) a.zstd = true;
    check_vector_request(cmd, vr);
    if (vr.vectors) {
      // Vectors: each input round-tripped through the vector codec its
      // targets choose, the measured largest errors beside the bounds.
      if (a.codec.name || a.codec.bits || a.codec.max_error_deg || a.codec.method || a.codec.base ||
          a.normals_only || a.zstd || a.angle)
        throw usage_error("--vectors chooses its codec from the vector targets; --codec, --bits, --max-error, "
                          "--method, --base, --normals-only, --zstd and --angle-weighted are for unit normals");
      vr.table_free = a.codec.table_free;
      bool all_ok = true;
      nlohmann::json reports = nlohmann::json::array();
      for (const std::string& path : a.inputs)
        all_ok = verify_vectors(path, vr, a.quiet, a.json ? &reports : nullptr) && all_ok;
      if (a.json) print_json(reports);
      if (!all_ok) throw Failure{Exit::unreachable, "a vector round trip broke its certified bounds"};
      return;
    }
    nlohmann::json all = nlohmann::json::array();
    // The codec first, when an input needs one: a request it cannot meet is
    // the whole command's error (usage, or exit 3), whatever the inputs.
    std::optional<ChosenCodec> chosen;
    if (std::any_of(a.inputs.begin(), a.inputs.end(), [](const std::string& p) { return extension_of(p) != ".npk"; })) {
      Progress progress(a.quiet);
      progress.stage("building the codec");
      chosen = choose_codec(a.codec, [&](const std::string& note) { progress.note(note); });
      progress.done();
    }
    bool ok = true;
    std::size_t unreadable = 0;
    for (const std::string& path : a.inputs) {
      nlohmann::json j;
      try {
        if (extension_of(path) == ".npk") {
          j = verify_npk(path, a.read);
        } else {
          Progress progress(a.quiet);
          j = verify_round_trip(a, path, progress, *chosen);
        }
      } catch (const std::exception& e) {
        // Out of memory, too, is one input's failure: the others still get
        // their turn.
        const bool oom = dynamic_cast<const std::bad_alloc*>(&e) != nullptr;
        if (!oom && !dynamic_cast<const UnreadableInput*>(&e)) throw;
        const std::string why = oom ? path + ": out of memory verifying it" : std::string(e.what());
        if (a.inputs.size() == 1 && !a.json) throw input_error(why);  // said once, by main
        ++unreadable;
        if (a.json) all.push_back({{"input", path}, {"kind", "unreadable"}, {"ok", false}, {"error", why}});
        else std::fprintf(stderr, "Error: %s\n", why.c_str());
        continue;
      }
      ok = ok && j["ok"].get<bool>();
      if (a.json) {
        all.push_back(j);
        continue;
      }
      if (a.quiet && j["ok"].get<bool>()) continue;
      if (j["kind"] == "npk" && j.contains("max_angle_deg")) {
        std::printf("%s: OK, decodes (%s, %u bits a vector, %llu vectors; certified angle %.6g deg, |v - v'| %.6g)\n",
                    path.c_str(), j["codec"].get<std::string>().c_str(), j["bits"].get<unsigned>(),
                    static_cast<unsigned long long>(j["normals"].get<std::uint64_t>()),
                    j["max_angle_deg"].get<double>(), j["max_abs_error"].get<double>());
        continue;
      }
      if (j["kind"] == "npk") {
        std::printf("%s: OK, decodes (%s, certified %.6f degrees, %llu normals)\n", path.c_str(),
                    j["codec"].get<std::string>().c_str(), j["eps_max_deg"].get<double>(),
                    static_cast<unsigned long long>(j["normals"].get<std::uint64_t>()));
        continue;
      }
      std::printf("%s: %s  %s  certified %.6f deg, measured max %.6f mean %.6f deg; %zu -> %zu bytes (%.1f%%)%s\n",
                  path.c_str(), j["ok"].get<bool>() ? "OK" : "FAILED",
                  j["codec"]["codec"].get<std::string>().c_str(), j["eps_max_deg"].get<double>(),
                  j["measured_max_error_deg"].get<double>(), j["measured_mean_error_deg"].get<double>(),
                  j["bytes_before"].get<std::size_t>(), j["bytes_after"].get<std::size_t>(),
                  100.0 * j["bytes_after"].get<double>() / std::max(1.0, j["bytes_before"].get<double>()),
                  j["mesh_identical"].get<bool>() ? ", mesh identical" : "");
      for (const auto& p : j["problems"]) std::printf("  problem: %s\n", p.get<std::string>().c_str());
      if (j.contains("input") && j["input"].contains("not_kept"))
        for (const auto& n : j["input"]["not_kept"]) std::printf("  not kept: %s\n", n.get<std::string>().c_str());
    }
    if (a.json) print_json(all);
    // A failed round trip is what verify is for: it sets the exit code
    // (3) even beside inputs that could not be verified (2).
    const std::string refused = std::to_string(unreadable) + " of " + std::to_string(a.inputs.size()) +
                                (a.inputs.size() == 1 ? " input" : " inputs") + " could not be verified (the errors above)";
    if (!ok) throw unreachable_error(unreadable ? "verification failed; and " + refused : "verification failed");
    if (unreadable) throw input_error(refused);
  });
}

}  // namespace normpack::cli
