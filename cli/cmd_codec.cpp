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
#include "vector_files.hpp"
#include "progress.hpp"
#include "mesh/ply_stream.hpp"
#include "util/huge_pages.hpp"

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

// Raw files stream through in chunks of this many normals (12 MiB of
// float32 x y z, 4 MiB of codes): memory stays the same for any file size.
constexpr std::size_t kRawChunk = std::size_t{1} << 20;

void check_whole_normals(const std::string& in, std::uint64_t bytes) {
  if (bytes % 12 != 0)
    throw input_error(in + ": " + std::to_string(bytes) + " bytes is not a whole number of 12-byte normals" +
                      " (a partial normal starts at byte " + std::to_string(bytes / 12 * 12) + ")");
}

void encode_raw(const std::string& in, const std::string& out, const CodecRequest& req, bool json, bool force,
                bool quiet) {
  const auto codec = raw_codec(req, quiet);
  certified_bound(*codec);  // printed at the end: a codec without one fails before the work
  InputFile input(in);
  check_whole_normals(in, input.size());
  const std::size_t n = static_cast<std::size_t>(input.size() / 12);
  OutputFile output(out, in, force);
  Progress progress(quiet);
  progress.stage("encoding " + in);
  std::vector<Float3> normals(std::min(kRawChunk, n));
  std::vector<std::uint32_t> codes(normals.size());
  // Read to the end, so that the error says how many there are.
  std::size_t invalid = 0, first_invalid = 0;
  for (std::size_t at = 0; at < n; at += normals.size()) {
    const std::size_t m = std::min(normals.size(), n - at);
    input.read_next(std::as_writable_bytes(std::span(normals).first(m)));
    const EncodeReport report =
        codec->encode(std::span<const Float3>(normals).first(m), std::span(codes).first(m));
    if (!report.ok() && invalid == 0) first_invalid = at + report.first_invalid;
    invalid += report.invalid_count;
    output.write(codes.data(), m * 4);
    progress.update(static_cast<double>(at + m) / static_cast<double>(n));
  }
  if (invalid)
    throw input_error(in + ": " + std::to_string(invalid) +
                      " normal(s) are zero-length, NaN or infinite; the first is normal " +
                      std::to_string(first_invalid) + " at byte " + std::to_string(first_invalid * 12));
  output.commit();
  progress.done();
  if (json) print_json(raw_json(*codec, n));
  else if (!quiet)
    std::fprintf(stderr, "%zu normals -> %s (%s, certified bound %.4f degrees; decode with --codec %s)\n", n,
                 out.c_str(), codec->name().c_str(), degrees(codec->error_bound()), codec->name().c_str());
}

void decode_raw(const std::string& in, const std::string& out, const CodecRequest& req, bool json, bool force,
                bool quiet) {
  const auto codec = raw_codec(req, quiet);
  InputFile input(in);
  if (input.size() % 4 != 0)
    throw input_error(in + ": " + std::to_string(input.size()) + " bytes is not a whole number of 4-byte codes" +
                      " (a partial code starts at byte " + std::to_string(input.size() / 4 * 4) + ")");
  const std::size_t n = static_cast<std::size_t>(input.size() / 4);
  OutputFile output(out, in, force);
  Progress progress(quiet);
  progress.stage("decoding " + in);
  std::vector<std::uint32_t> codes(std::min(kRawChunk, n));
  std::vector<Float3> normals(codes.size());
  std::size_t invalid = 0, first_invalid = 0;
  std::uint32_t first_code = 0;
  for (std::size_t at = 0; at < n; at += codes.size()) {
    const std::size_t m = std::min(codes.size(), n - at);
    input.read_next(std::as_writable_bytes(std::span(codes).first(m)));
    const DecodeReport report =
        codec->decode(std::span<const std::uint32_t>(codes).first(m), std::span(normals).first(m));
    if (!report.ok() && invalid == 0) {
      first_invalid = at + report.first_invalid;
      first_code = codes[report.first_invalid];
    }
    invalid += report.invalid_count;
    output.write(normals.data(), m * sizeof(Float3));
    progress.update(static_cast<double>(at + m) / static_cast<double>(n));
  }
  if (invalid) {
    char what[64];
    std::snprintf(what, sizeof what, "0x%08x", first_code);
    throw input_error(in + ": " + std::to_string(invalid) + " code(s) that " + codec->name() +
                      " cannot produce; the first is code " + what + " at byte " + std::to_string(first_invalid * 4));
  }
  output.commit();
  progress.done();
  if (json) print_json(raw_json(*codec, n));
  else if (!quiet) std::fprintf(stderr, "%zu codes -> %s (%s)\n", n, out.c_str(), codec->name().c_str());
}

struct EncodeArgs {
  std::string in, out;
  CodecRequest codec;
  bool normals_only = false, zstd = false, quiet = false, json = false, force = false, angle = false;
  int zstd_level = 19;
  int format_version = kNpkVersion;
  std::uint32_t chunk_normals = NpkWriteOptions{}.chunk_normals;
};

// Raw normals into an .npk, a chunk at a time.
NpkInfo encode_raw_npk(InputFile& input, const Codec& codec, OutputFile& output, const NpkWriteOptions& opt) {
  const std::size_t n = static_cast<std::size_t>(input.size() / 12);
  if (opt.version == 1) {  // a whole-file layout: built in memory
    std::vector<Float3> normals(n);
    input.read_next(std::as_writable_bytes(std::span(normals)));
    const std::vector<std::byte> bytes = write_npk(codec, normals, opt);
    output.append(bytes);
    NpkReadOptions unlimited;  // the file just written: its sizes, not a limit
    unlimited.max_memory = UINT64_MAX;
    return inspect_npk(bytes, unlimited);
  }
  NpkWriter writer(codec, output, opt);
  std::vector<Float3> normals(std::min(kRawChunk, n));
  for (std::size_t at = 0; at < n; at += normals.size()) {
    const std::size_t m = std::min(normals.size(), n - at);
    input.read_next(std::as_writable_bytes(std::span(normals).first(m)));
    writer.add(std::span<const Float3>(normals).first(m));
    if (opt.progress) opt.progress(static_cast<double>(at + m) / static_cast<double>(n));
  }
  return writer.finish();
}

void encode_npk(const EncodeArgs& a) {
  Progress progress(a.quiet);
  const NormalWeighting weighting = a.angle ? NormalWeighting::angle : NormalWeighting::area;
  const bool raw = extension_of(a.in) == ".f32";
  LoadedInput in;
  std::optional<InputFile> raw_input;  // read as it is encoded; opened (and checked) before the output
  if (raw) {
    raw_input.emplace(a.in);
    check_whole_normals(a.in, raw_input->size());
  } else {
    in = load_input(a.in, weighting, progress, /*copy_normals=*/false);
  }
  progress.stage("building the codec");
  ChosenCodec chosen = choose_codec(a.codec, [&](const std::string& note) { progress.note(note); });
  const Codec& codec = *chosen.codec;
  certified_bound(codec);  // now (may take a moment) rather than inside the encoder
  NpkWriteOptions opt;
  opt.zstd = a.zstd;
  opt.zstd_level = a.zstd_level;
  opt.version = static_cast<std::uint8_t>(a.format_version);
  opt.chunk_normals = a.chunk_normals;
  progress.stage("encoding");
  opt.progress = [&](double f) { progress.update(f); };
  OutputFile output(a.out, a.in, a.force);
  NpkInfo info;
  if (raw) {
    in.path = a.in;
    in.raw = true;
    in.file_bytes = static_cast<std::size_t>(raw_input->size());
    info = encode_raw_npk(*raw_input, codec, output, opt);
    in.raw_count = info.normal_count;
    in.raw_invalid = info.invalid_count;
  } else {
    info = encode_input(in, codec, a.normals_only, output, opt);
    if (in.raw_count) in.raw_invalid = info.invalid_count;
  }
  progress.stage("writing " + a.out);
  output.commit();
  progress.done();
  if (a.json) {
    nlohmann::json j{{"input", input_json(in, weighting)},
                     {"output", a.out},
                     {"codec", codec_json(codec)},
                     {"choice", chosen.how},
                     {"normals", info.normal_count},
                     {"invalid_normals", info.invalid_count},
                     {"mesh_section", info.has_mesh},
                     {"format_version", info.version},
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

void decode_npk(const DecodeArgs& a, const InputFile& input) {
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
  const NpkInfo* info = nullptr;
  bool with_mesh = false;
  std::uint64_t written = 0;
  try {
    NpkReader reader(input, a.read);
    info = &reader.info();
    const double count = static_cast<double>(std::max<std::uint64_t>(1, info->normal_count));
    std::vector<Float3> chunk;
    if (ext == ".f32") {
      // Chunk by chunk straight to the output: memory of one chunk.
      OutputFile output(a.out, a.in, a.force);
      std::uint64_t done = 0;
      while (reader.next(chunk)) {
        output.write(chunk.data(), chunk.size() * sizeof(Float3));
        done += chunk.size();
        progress.update(static_cast<double>(done) / count);
      }
      output.commit();
      written = output.bytes_written();
    } else {
      if (info->vectors) throw usage_error(a.in + " holds vectors (format version 3): decode it to .f32");
      if (!info->has_mesh)
        throw usage_error(a.in +
                          " holds normals only (no mesh section: raw input or --normals-only); decode it to .f32");
      if (info->decode_memory > a.read.max_memory)
        throw input_error(npk_error_message(
            a.in, NpkError(16, "decoding it with its mesh needs about " +
                                   std::to_string(info->decode_memory >> 20) + " MiB, over the memory limit of " +
                                   std::to_string(a.read.max_memory >> 20) +
                                   " MiB (a file this large needs a larger limit: --max-memory)")));
      std::vector<Float3> normals;
      util::reserve_huge(normals, static_cast<std::size_t>(info->normal_count));
      while (reader.next(chunk)) {
        normals.insert(normals.end(), chunk.begin(), chunk.end());
        progress.update(0.5 * static_cast<double>(normals.size()) / count);
      }
      std::optional<Mesh> mesh = reader.mesh(normals);
      normals = {};
      with_mesh = true;
      progress.stage("writing " + a.out);
      OutputFile output(a.out, a.in, a.force);
      if (ext == ".ply") {
        mesh_detail::write_ply_pieces(*mesh, enc.value_or(mesh->ply_encoding),
                                      [&](std::string_view piece) { output.write(piece.data(), piece.size()); });
      } else {
        std::ostringstream s;
        write_obj(*mesh, s);
        const std::string data = std::move(s).str();
        output.write(data.data(), data.size());
        // OBJ has no place for some of what a PLY holds: say what is left out.
        if (const std::vector<std::string> lost = obj_omissions(*mesh); !lost.empty() && !a.quiet) {
          std::string list;
          for (const std::string& l : lost) list += (list.empty() ? "" : ", ") + l;
          std::fprintf(stderr, "warning: %s has no place in OBJ for %s (decode to .ply to keep them)\n",
                       a.out.c_str(), list.c_str());
        }
      }
      output.commit();
      written = output.bytes_written();
    }
    progress.done();
    const std::string codec_name = info->spec.name();
    if (a.json) {
      nlohmann::json j{{"input", a.in},
                       {"output", a.out},
                       {"codec", codec_name},
                       {"eps_max_deg", degrees(info->error_bound)},
                       {"bound_checked", info->bound_checked},
                       {"normals", info->normal_count},
                       {"invalid_normals", info->invalid_count},
                       {"mesh", info->has_mesh},
                       {"output_bytes", written}};
      if (info->vectors) {
        j["codec"] = info->vectors->name();
        j["direction_codec"] = codec_name;
        j["bits"] = info->spec.bits + info->vectors->magnitude_bits;
        j.update(vector_bounds_json(info->vector_bounds));
      }
      print_json(j);
    } else if (!a.quiet) {
      if (info->vectors)
        std::fprintf(stderr, "%s -> %s: %llu vectors (%s; %s)\n", a.in.c_str(), a.out.c_str(),
                     static_cast<unsigned long long>(info->normal_count), info->vectors->name().c_str(),
                     describe_vector_bounds(info->vector_bounds).c_str());
      else
      std::fprintf(stderr, "%s -> %s: %llu normals (%s, %s bound %.6f degrees%s)%s\n", a.in.c_str(), a.out.c_str(),
                   static_cast<unsigned long long>(info->normal_count), codec_name.c_str(),
                   info->bound_checked ? "certified" : "stated", degrees(info->error_bound),
                   info->bound_checked ? "" : ", not checked: the file holds no codes",
                   with_mesh ? ", with the mesh" : "");
    }
  } catch (const NpkError& e) {
    throw input_error(npk_error_message(a.in, e));
  } catch (const std::invalid_argument& e) {
    throw input_error(a.in + ": " + e.what());  // a decoded mesh that PLY or OBJ cannot hold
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
      "Raw input (.f32) is read and written a chunk of a million normals at a time, so files larger than memory "
      "encode in a few tens of MiB; a mesh is held whole (about its own size again).\n"
      "Exit codes: 0 done, 1 usage (bad options, or a codec that cannot be built: no such method, base or bits), "
      "2 bad input (out of memory too, naming the input), 3 --max-error not reachable, 4 output failed.");
  static EncodeArgs a;
  static VectorRequest vr;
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
  cmd->add_option("--format-version", a.format_version,
                  "2 (chunked: streamed in constant memory, read chunk by chunk) or 1 (for normpack 0.5 and older "
                  "readers; held whole in memory while written)")
      ->check(CLI::Range(1, 2))
      ->capture_default_str()
      ->group("Contents");
  cmd->add_option("--chunk-normals", a.chunk_normals,
                  "Format version 2: normals per chunk, 1..16777216 (a reader holds one chunk at a time, about 32 "
                  "bytes a normal, and can decode chunk by chunk)")
      ->check(CLI::Range(1u, 1u << 24))
      ->capture_default_str()
      ->group("Contents");
  add_vector_options(cmd, vr);
  cmd->add_flag("-q,--quiet", a.quiet, "No messages or progress bar on stderr (errors still)")->group("Output");
  cmd->add_flag("--json", a.json, "Print what was done as JSON on stdout")->group("Output");
  cmd->add_flag("--force", a.force, kForceHelp)->group("Output");
  cmd->callback([cmd] {
    if (cmd->count("--zstd-level")) a.zstd = true;
    check_vector_request(cmd, vr);
    if (vr.vectors) {
      if (a.codec.name || a.codec.bits || a.codec.max_error_deg || a.codec.method || a.codec.base ||
          a.normals_only || a.angle || cmd->count("--format-version"))
        throw usage_error("--vectors chooses its codec from the vector targets (--max-angle, --max-rel-magnitude, "
                          "--max-abs-error, --max-rel-error); --codec, --bits, --max-error, --method, --base, "
                          "--normals-only, --angle-weighted and --format-version are for unit normals");
      vr.table_free = a.codec.table_free;
      EncodeOutput o{a.out, a.force, a.quiet, a.json, a.zstd, a.zstd_level,
                     cmd->count("--chunk-normals") ? a.chunk_normals : 0};
      try {
        encode_vectors(a.in, vr, o);
      } catch (const std::bad_alloc&) {
        throw input_error(a.in + ": out of memory encoding it into " + a.out);
      }
      return;
    }
    if (extension_of(a.out) == ".u32") {
      if (a.normals_only || a.zstd || a.angle || cmd->count("--format-version") || cmd->count("--chunk-normals"))
        throw usage_error("--normals-only, --angle-weighted, --zstd, --format-version and --chunk-normals are for .npk "
                          "output, not raw .u32 codes");
      // Raw codes come from raw normals only: a mesh read as floats would
      // encode its bytes.
      if (extension_of(a.in) != ".f32")
        throw usage_error(a.in + ": raw codes (.u32 output) are encoded from raw float32 normals (.f32 input); "
                          "encode a mesh to .npk");
      try {
        encode_raw(a.in, a.out, a.codec, a.json, a.force, a.quiet);
      } catch (const std::bad_alloc&) {
        throw input_error(a.in + ": out of memory encoding it into " + a.out);
      }
      return;
    }
    if (extension_of(a.out) != ".npk") throw usage_error(a.out + ": the output must be .npk (or .u32 raw codes)");
    if (a.format_version == 1 && cmd->count("--chunk-normals"))
      throw usage_error("--chunk-normals is for format version 2 (version 1 has no chunks)");
    try {
      encode_npk(a);
    } catch (const std::bad_alloc&) {
      // A mesh is held whole while it is encoded (a raw file is streamed).
      throw input_error(a.in + ": out of memory encoding it into " + a.out);
    }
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
    const InputFile input(a.in);
    std::byte magic[8] = {};
    if (input.size() >= 8) input.read(0, magic);
    const bool container = extension_of(a.in) == ".npk" || is_npk(std::span<const std::byte>(magic, 8));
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
      decode_npk(a, input);
    } catch (const std::bad_alloc&) {
      throw input_error(a.in + ": out of memory decoding it or writing " + a.out);
    }
  });
}

}  // namespace normpack::cli
