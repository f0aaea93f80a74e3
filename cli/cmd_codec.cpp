// normpack encode / decode.
//
// Container mode (the default): a mesh (.ply .off .obj) or raw normals
// (.f32) to an .npk file (docs/format.md) and back.
//
// Raw mode: encode to a .u32 output, decode from a .u32 input (one
// little-endian uint32 code a normal; .f32 float32 x y z little-endian, 12
// bytes a normal). A .u32 has no header, so the codec is chosen from the
// flags as for .npk output (without --method: the frontier's), the same
// flags choosing the same codec on both sides, and its full name is printed
// for decode's --codec.
#include <bit>
#include <cstdio>
#include <cstring>
#include <new>
#include <sstream>

#include <CLI/CLI.hpp>

#include "codec_choice.hpp"
#include "exit_codes.hpp"
#include "file_io.hpp"
#include "input_files.hpp"
#include "json_output.hpp"
#include "normpack/codec.hpp"
#include "npk_files.hpp"
#include "progress.hpp"

namespace normpack::cli {
namespace {

constexpr const char* kForceHelp =
    "Allow the output to overwrite the input. Outputs are always replaced atomically (a new file renamed into "
    "place, its mode kept); an output that is a symlink is replaced by the file, as mv does, and its target left "
    "alone, so that a link planted in a shared folder cannot choose what gets overwritten";

static_assert(std::endian::native == std::endian::little, "raw files are read in place: little-endian hosts only");

// Raw mode's codec: chosen as for .npk output, and named on stderr before
// the work (a .u32 keeps no record of it).
std::unique_ptr<Codec> raw_codec(const CodecRequest& r, bool quiet) {
  ChosenCodec c = choose_codec(r, [&](const std::string& note) {
    if (!quiet) std::fprintf(stderr, "note: %s\n", note.c_str());
  });
  if (!quiet) std::fprintf(stderr, "codec %s (%s)\n", c.codec->name().c_str(), c.how.c_str());
  return std::move(c.codec);
}

nlohmann::json raw_json(const Codec& c, std::size_t count) {
  return {{"codec", c.name()}, {"method", c.method()}, {"base", c.base()}, {"bits", c.bits()},
          {"unique_normals", c.unique_normals()}, {"eps_max_deg", degrees(c.error_bound())},
          {"encodes_nearest", nearest_json(c)}, {"bound_covers_encoder", c.bound_covers_encoder()},
          {"count", count}};
}

void encode_raw(const std::string& in, const std::string& out, const CodecRequest& req, bool json, bool force,
                bool quiet) {
  const auto codec = raw_codec(req, quiet);
  certified_bound(*codec);  // printed at the end: a codec without one fails before the work
  const auto bytes = read_file(in);
  if (bytes.size() % 12 != 0)
    throw input_error(in + ": " + std::to_string(bytes.size()) + " bytes is not a whole number of 12-byte normals" +
                      " (a partial normal starts at byte " + std::to_string(bytes.size() / 12 * 12) + ")");
  const std::size_t n = bytes.size() / 12;
  std::vector<Float3> normals(n);
  if (n) std::memcpy(normals.data(), bytes.data(), bytes.size());
  std::vector<std::uint32_t> codes(n);
  const EncodeReport report = codec->encode(normals, codes);
  if (!report.ok())
    throw input_error(in + ": " + std::to_string(report.invalid_count) +
                      " normal(s) are zero-length, NaN or infinite; the first is normal " +
                      std::to_string(report.first_invalid) + " at byte " + std::to_string(report.first_invalid * 12));
  write_file_atomic(out, codes.data(), codes.size() * 4, in, force);
  if (json) print_json(raw_json(*codec, n));
  else if (!quiet)
    std::fprintf(stderr, "%zu normals -> %s (%s, certified bound %.4f degrees; decode with --codec %s)\n", n,
                 out.c_str(), codec->name().c_str(), degrees(codec->error_bound()), codec->name().c_str());
}

void decode_raw(const std::string& in, const std::string& out, const CodecRequest& req, bool json, bool force,
                bool quiet) {
  const auto codec = raw_codec(req, quiet);
  const auto bytes = read_file(in);
  if (bytes.size() % 4 != 0)
    throw input_error(in + ": " + std::to_string(bytes.size()) + " bytes is not a whole number of 4-byte codes" +
                      " (a partial code starts at byte " + std::to_string(bytes.size() / 4 * 4) + ")");
  const std::size_t n = bytes.size() / 4;
  std::vector<std::uint32_t> codes(n);
  if (n) std::memcpy(codes.data(), bytes.data(), bytes.size());
  std::vector<Float3> normals(n);
  const DecodeReport report = codec->decode(codes, normals);
  if (!report.ok()) {
    char what[64];
    std::snprintf(what, sizeof what, "0x%08x", codes[report.first_invalid]);
    throw input_error(in + ": " + std::to_string(report.invalid_count) + " code(s) that " + codec->name() +
                      " cannot produce; the first is code " + what + " at byte " +
                      std::to_string(report.first_invalid * 4));
  }
  write_file_atomic(out, normals.data(), normals.size() * 12, in, force);
  if (json) print_json(raw_json(*codec, n));
  else if (!quiet) std::fprintf(stderr, "%zu codes -> %s (%s)\n", n, out.c_str(), codec->name().c_str());
}

struct EncodeArgs {
  std::string in, out;
  CodecRequest codec;
  bool normals_only = false, zstd = false, quiet = false, json = false, force = false, angle = false;
  int zstd_level = 19;
};

void encode_npk(const EncodeArgs& a) {
  Progress progress(a.quiet);
  const NormalWeighting weighting = a.angle ? NormalWeighting::angle : NormalWeighting::area;
  const LoadedInput in = load_input(a.in, weighting, progress);
  progress.stage("building the codec");
  ChosenCodec chosen = choose_codec(a.codec, [&](const std::string& note) { progress.note(note); });
  const Codec& codec = *chosen.codec;
  certified_bound(codec);  // now (may take a moment) rather than inside the encoder
  NpkWriteOptions opt;
  opt.zstd = a.zstd;
  opt.zstd_level = a.zstd_level;
  progress.stage("encoding");
  opt.progress = [&](double f) { progress.update(f); };
  const std::vector<std::byte> bytes = encode_input(in, codec, a.normals_only, opt);
  progress.stage("writing " + a.out);
  write_file_atomic(a.out, bytes.data(), bytes.size(), a.in, a.force);
  progress.done();
  NpkReadOptions unlimited;  // the file just written: its sizes, not a limit
  unlimited.max_memory = UINT64_MAX;
  const NpkInfo info = inspect_npk(bytes, unlimited);
  if (a.json) {
    nlohmann::json j{{"input", input_json(in, weighting)},
                     {"output", a.out},
                     {"codec", codec_json(codec)},
                     {"choice", chosen.how},
                     {"normals", info.normal_count},
                     {"invalid_normals", info.invalid_count},
                     {"mesh_section", info.has_mesh},
                     {"sizes", sizes_json(info, in.file_bytes)}};
    if (a.codec.max_error_deg) j["max_error_deg"] = *a.codec.max_error_deg;
    print_json(j);
  } else if (!a.quiet) {
    std::fprintf(stderr, "%s\n", describe_input(in, weighting).c_str());
    if (const std::string lost = describe_not_kept(in); !lost.empty()) std::fprintf(stderr, "%s\n", lost.c_str());
    std::fprintf(stderr, "codec %s (%s): certified bound %.6f degrees\n", codec.name().c_str(),
                 chosen.how.c_str(), degrees(codec.error_bound()));
    std::fprintf(stderr, "wrote %s%s\n%s", a.out.c_str(),
                 info.has_mesh ? "" : (in.raw ? "" : " (normals only)"), describe_sizes(info, in.file_bytes).c_str());
  }
}

struct DecodeArgs {
  std::string in, out, ply_encoding;
  bool quiet = false, json = false, force = false;
  NpkReadOptions read;
};

void decode_npk(const DecodeArgs& a, const std::vector<std::uint8_t>& bytes) {
  const std::string ext = extension_of(a.out);
  if (ext != ".ply" && ext != ".obj" && ext != ".f32")
    throw usage_error(a.out + ": the output must be .ply, .obj or .f32 (raw float32 x y z)");
  std::optional<PlyEncoding> enc;
  if (!a.ply_encoding.empty()) {
    if (ext != ".ply") throw usage_error("--ply-encoding is for .ply output only");
    enc = a.ply_encoding == "ascii" ? PlyEncoding::ascii
          : a.ply_encoding == "binary" || a.ply_encoding == "binary_little_endian" ? PlyEncoding::binary_little_endian
                                                                                    : PlyEncoding::binary_big_endian;
  }
  Progress progress(a.quiet);
  progress.stage("decoding " + a.in);
  const NpkContent c = read_npk_file(a.in, bytes, a.read);
  std::string data;
  if (ext == ".f32") {
    data.assign(reinterpret_cast<const char*>(c.normals.data()), c.normals.size() * sizeof(Float3));
  } else {
    if (!c.mesh)
      throw usage_error(a.in + " holds normals only (no mesh section: raw input or --normals-only); decode it to .f32");
    progress.stage("writing " + a.out);
    if (ext == ".ply") {
      data = write_ply_to_string(*c.mesh, enc.value_or(c.mesh->ply_encoding));
    } else {
      std::ostringstream s;
      write_obj(*c.mesh, s);
      data = std::move(s).str();
      // OBJ has no place for some of what a PLY holds: say what is left out.
      if (const std::vector<std::string> lost = obj_omissions(*c.mesh); !lost.empty() && !a.quiet) {
        std::string list;
        for (const std::string& l : lost) list += (list.empty() ? "" : ", ") + l;
        std::fprintf(stderr, "warning: %s has no place in OBJ for %s (decode to .ply to keep them)\n", a.out.c_str(),
                     list.c_str());
      }
    }
  }
  write_file_atomic(a.out, data.data(), data.size(), a.in, a.force);
  progress.done();
  const std::string codec_name = c.info.spec.name();
  if (a.json) {
    print_json({{"input", a.in},
                {"output", a.out},
                {"codec", codec_name},
                {"eps_max_deg", degrees(c.info.error_bound)},
                {"normals", c.info.normal_count},
                {"invalid_normals", c.info.invalid_count},
                {"mesh", c.mesh.has_value()},
                {"output_bytes", data.size()}});
  } else if (!a.quiet) {
    std::fprintf(stderr, "%s -> %s: %llu normals (%s, certified bound %.6f degrees)%s\n", a.in.c_str(),
                 a.out.c_str(), static_cast<unsigned long long>(c.info.normal_count), codec_name.c_str(),
                 degrees(c.info.error_bound), c.mesh && ext != ".f32" ? ", with the mesh" : "");
  }
}

}  // namespace

void setup_encode(CLI::App* cmd) {
  cmd->footer(
      "Codec choice: --max-error DEG picks the fewest bits (and the method and base) whose certified bound is at "
      "most DEG; --bits B picks the best codec at B bits; neither: the best codec at 16 bits. --method (and --base) "
      "fix the method; --codec NAME names the whole codec. Raw mode (.u32 output) chooses the same way, and since a .u32 "
      "keeps no record of its codec, prints the codec's full name (and --json its \"codec\"): decode it with --codec "
      "NAME, or the same codec flags.\n"
      "Without --method the codec is ready at once (the frontier's bounds are compiled in); a named method at " +
      std::to_string(kCostlyBits) +
      " bits or more builds its tables and certifies its bound when run, which can take minutes and gigabytes "
      "(a note on stderr says so first).\n"
      "Exit codes: 0 done, 1 usage (bad options, or a codec that cannot be built: no such method, base or bits), "
      "2 bad input, 3 --max-error not reachable, 4 output failed.");
  static EncodeArgs a;
  cmd->add_option("input", a.in, "Input mesh (.ply .off .obj) or raw normals (.f32: float32 x y z)")->required();
  cmd->add_option("-o,--output", a.out, "Output .npk file (or .u32 raw codes)")->required();
  add_codec_request_options(cmd, a.codec);
  cmd->add_flag("--normals-only", a.normals_only, "Store only the normals, not the rest of the mesh")
      ->group("Contents");
  cmd->add_flag("--angle-weighted", a.angle,
                "For a mesh without normals: weight face normals by corner angle (default: by area)")
      ->group("Contents");
  cmd->add_flag("--zstd", a.zstd, "Add a lossless zstd stage over each section (where it helps)")->group("Contents");
  cmd->add_option("--zstd-level", a.zstd_level, "zstd level, 1..22 (implies --zstd)")
      ->check(CLI::Range(1, 22))
      ->capture_default_str()
      ->group("Contents");
  cmd->add_flag("-q,--quiet", a.quiet, "No messages or progress bar on stderr (errors still)")->group("Output");
  cmd->add_flag("--json", a.json, "Print what was done as JSON on stdout")->group("Output");
  cmd->add_flag("--force", a.force, kForceHelp)->group("Output");
  cmd->callback([cmd] {
    if (cmd->count("--zstd-level")) a.zstd = true;
    if (extension_of(a.out) == ".u32") {
      if (a.normals_only || a.zstd || a.angle)  // a.zstd: --zstd-level sets it too
        throw usage_error("--normals-only, --angle-weighted and --zstd are for .npk output, not raw .u32 codes");
      // Raw codes come from raw normals only: a mesh read as floats would
      // encode its bytes.
      if (extension_of(a.in) != ".f32")
        throw usage_error(a.in + ": raw codes (.u32 output) are encoded from raw float32 normals (.f32 input); "
                          "encode a mesh to .npk");
      encode_raw(a.in, a.out, a.codec, a.json, a.force, a.quiet);
      return;
    }
    if (extension_of(a.out) != ".npk") throw usage_error(a.out + ": the output must be .npk (or .u32 raw codes)");
    encode_npk(a);
  });
}

void setup_decode(CLI::App* cmd) {
  cmd->footer(
      "A .u32 input (raw codes) needs the codec it was encoded with: --codec NAME as encode printed it, or the same "
      "codec flags (which choose as encode does: without --method, the frontier's codec); an .npk file names its "
      "codec itself.\n"
      "Exit codes: 0 done, 1 usage, 2 bad input, 3 --max-error not reachable (.u32 input), 4 output failed.");
  static DecodeArgs a;
  static CodecRequest req;
  cmd->add_option("input", a.in, "Input .npk file (or .u32 raw codes)")->required();
  cmd->add_option("-o,--output", a.out, "Output .ply, .obj or .f32 file")->required();
  add_codec_request_options(cmd, req);
  cmd->add_option("--ply-encoding", a.ply_encoding, "PLY output: ascii, binary or binary_big_endian (default: as the input mesh)")
      ->check(CLI::IsMember({"ascii", "binary", "binary_little_endian", "binary_big_endian"}))
      ->group("Output");
  cmd->add_flag("-q,--quiet", a.quiet, "No messages or progress bar on stderr (errors still)")->group("Output");
  cmd->add_flag("--json", a.json, "Print what was done as JSON on stdout")->group("Output");
  cmd->add_flag("--force", a.force, kForceHelp)->group("Output");
  add_max_memory_option(cmd, a.read);
  cmd->callback([] {
    const auto bytes = read_file(a.in);
    const bool container = extension_of(a.in) == ".npk" || is_npk(std::as_bytes(std::span(bytes)));
    if (!container) {
      // Raw codes decode to raw normals only, and nothing else is read as
      // codes: a file that is neither is refused, not decoded as bytes.
      if (extension_of(a.in) != ".u32")
        throw input_error(a.in + ": not an .npk file (its first bytes are not the .npk signature) nor raw codes (.u32)");
      if (extension_of(a.out) != ".f32")
        throw usage_error(a.out + ": raw codes (.u32 input) decode to raw float32 normals: the output must be .f32");
      decode_raw(a.in, a.out, req, a.json, a.force, a.quiet);
      return;
    }
    if (req.name || req.bits || req.max_error_deg || req.method || req.base || req.table_free)
      throw usage_error(
          "an .npk file names its own codec: --codec, --bits, --max-error, --method, --base are for .u32 input");
    try {
      decode_npk(a, bytes);
    } catch (const std::bad_alloc&) {
      throw input_error(a.in + ": out of memory decoding it or writing " + a.out);
    }
  });
}

}  // namespace normpack::cli
