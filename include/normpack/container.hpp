// The .npk file: normals compressed by a normpack codec, with the codec's
// identity, an optional lossless zstd stage, and optionally everything else
// of the mesh they came from, stored losslessly. Specified in docs/format.md.
//
// Safety: read_npk and inspect_npk are safe on untrusted input. Any
// malformed, truncated, corrupted or hostile byte string throws NpkError
// naming what is wrong and the byte offset where it was found; they never
// read out of bounds, never hang, and never allocate a size the file merely
// claims: every count is checked against the bytes that are really there (or,
// for zstd sections, against the bytes that really decompress, up to
// NpkReadOptions::max_section_bytes) before anything is allocated.
//
// Compatibility: a reader of format version V decodes every version <= V.
// tests/data/golden/ holds files of each version with their expected output.
// Version 2 (written by default) holds the normals in chunks, each checked
// and decoded on its own, so that NpkWriter and NpkReader stream files of
// any size in memory proportional to one chunk; version 1 (a whole-file
// layout that normpack 0.4 and 0.5 read) is still written on request.
//
// Thread safety: every function here is reentrant.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "normpack/codec.hpp"
#include "normpack/mesh.hpp"
#include "normpack/vec3.hpp"
#include "normpack/vector_codec.hpp"

namespace normpack {

namespace npk_detail {
class StreamWriter;
struct StreamReader;
}  // namespace npk_detail

// The format version this build writes by default for unit normals; and
// the version of files of arbitrary vectors (VectorCodec), the newest it
// reads.
constexpr std::uint8_t kNpkVersion = 2;
constexpr std::uint8_t kNpkVectorVersion = 3;
// Bytes of version 3's vector block, after the base name (docs/format.md).
constexpr std::size_t kNpkVectorBlockBytes = 68;

// The first 8 bytes of every .npk file: "\x89NPK\r\n\x1a\n" (as PNG's, they
// catch text-mode transfers and truncation at the first newline).
constexpr std::uint8_t kNpkMagic[8] = {0x89, 'N', 'P', 'K', '\r', '\n', 0x1a, '\n'};

// Bad .npk input. what() reads "byte OFFSET: WHAT"; the parts are also
// available on their own.
class NpkError : public std::invalid_argument {
 public:
  NpkError(std::size_t byte_offset, std::string what);
  std::size_t byte_offset() const { return offset_; }
  const std::string& reason() const { return reason_; }

 private:
  std::size_t offset_;
  std::string reason_;
};

// The 64-bit fingerprint of a base polyhedron: FNV-1a 64 over its vertex
// count and the IEEE-754 bits of every vertex coordinate, in order (see
// docs/format.md). 0 for the empty name (methods without a base). Throws
// std::invalid_argument for an unknown name. Cached per name; thread-safe.
std::uint64_t base_fingerprint(std::string_view base);

// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320): zlib's crc32(), the
// checksum of format version 1.
std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc = 0);
// XXH3-64 with seed 0 (libxxhash's XXH3_64bits), the checksum of version 2.
std::uint64_t xxh3_64(std::span<const std::byte> bytes);

struct NpkWriteOptions {
  // Compress each section with zstd when that makes it smaller (a section
  // that zstd does not shrink is stored as it is).
  bool zstd = false;
  int zstd_level = 19;  // 1..22 (std::invalid_argument outside)
  // 2 (chunked, streamable) or 1 (for readers older than normpack 0.6; held
  // whole in memory while written).
  std::uint8_t version = kNpkVersion;
  // Version 2: normals per chunk, 1..2^24 (the last chunk holds the rest).
  // A reader holds about 32 bytes per chunk normal at a time.
  std::uint32_t chunk_normals = std::uint32_t{1} << 20;
  // Called now and then from the calling thread with the fraction of the
  // coding done (0 to 1), for progress bars. May be empty.
  std::function<void(double)> progress;
};

// One stored section, as inspect_npk and the writers report it.
struct NpkSection {
  std::string tag;              // "NRML", "MESH" (version 2); "CODE", "INVL", "MESH" (version 1)
  std::size_t offset = 0;       // of its 24-byte section header
  std::uint64_t stored_bytes = 0;  // payload as stored (after zstd, if any)
  std::uint64_t raw_bytes = 0;     // payload before zstd
  bool zstd = false;
};

// What a file holds, from its header and section table (checksums checked,
// nothing decompressed or decoded).
struct NpkInfo {
  std::uint8_t version = kNpkVersion;
  std::uint32_t chunk_normals = 0;   // versions 2, 3: normals per NRML section (0 in version 1)
  CodecSpec spec;                    // make_codec(spec) decodes it (version 3: the directions)
  // Version 3: the vector codec (VectorCodec(*vectors) decodes the file),
  // and the bounds the file states, checked against that codec's by the
  // readers (read_npk, NpkReader), not by inspect_npk.
  std::optional<VectorCodecSpec> vectors;
  VectorBounds vector_bounds;
  std::uint64_t base_fingerprint = 0;
  double error_bound = 0;            // radians: the codec's error_bound(), as written
  std::uint64_t normal_count = 0;    // normals, valid or not
  std::uint64_t invalid_count = 0;   // of them, zero / NaN / infinite ones
  bool has_mesh = false;             // a MESH section: the rest of the mesh
  bool normals_computed = false;     // the source mesh had no normals
  std::vector<NpkSection> sections;  // in file order
  std::size_t file_bytes = 0;
  // What read_npk would hold to decode it, estimated from the header and the
  // section table (docs/format.md, "What the reader checks"), in bytes.
  std::uint64_t decode_memory = 0;
  // What NpkReader holds to stream it (one chunk at a time, the codec, and
  // for a file with a mesh the mesh section), estimated the same way.
  std::uint64_t stream_memory = 0;
  // Set by read_npk and NpkReader: the stated bound was checked against the
  // codec's certified one. False only for a file without codes (every
  // normal invalid), whose codec is not built, above 20 bits.
  bool bound_checked = false;
};

// A decoded file.
struct NpkContent {
  NpkInfo info;
  // One per normal: the decoded direction (float32) of each valid normal;
  // an invalid one as it was, rounded to float.
  std::vector<Float3> normals;
  // Indices of the normals that had no direction (zero, NaN, infinite),
  // ascending. They were stored as they were, not coded.
  std::vector<std::size_t> invalid;
  // The mesh (when info.has_mesh): every element, property, comment and
  // value as encoded, except that the normals are the decoded ones (invalid
  // normals keep their original values, bit for bit, in their own type).
  // When info.normals_computed, nx ny nz float32 were appended to "vertex".
  std::optional<Mesh> mesh;
};

struct NpkReadOptions {
  // Largest payload a section may decompress to; a zstd section that would
  // decompress to more is rejected.
  std::uint64_t max_section_bytes = std::uint64_t{1} << 34;
  // When set, read_npk refuses files whose codec needs more than this many
  // bits (the codec is built to decode, and some codecs hold a table of
  // 2^bits directions): a guard for fuzzing and untrusted servers.
  unsigned max_bits = 32;
  // Most memory (bytes) that decoding a file may take, estimated from its
  // header and section table before anything is allocated (docs/format.md,
  // "What the reader checks"): a small file can declare 2^56 normals in a zstd frame of
  // zeros, and decoding holds about 28 bytes per normal. inspect_npk and
  // read_npk refuse a file over it; a caller with a legitimately large file
  // raises it (the CLI's --max-memory).
  std::uint64_t max_memory = std::uint64_t{2} << 30;
  // check_npk_bound builds a codec that the compiled tables lack, to certify
  // its bound, only up to this many bits (certifying takes O(2^bits) time,
  // and a table codec 2^bits directions); above, the bound is left
  // unchecked. read_npk builds the codec anyway and checks it whatever this
  // says; `normpack info` sets 20 so that it stays quick.
  unsigned max_bound_build_bits = 32;
  // When set, and its method, base and bits are the file's, the codes are
  // decoded by this codec instead of one built for the file: a caller that
  // holds the codec already (a round trip in memory) is spared building a
  // second, which for a large table codec costs seconds. Only read; it must
  // outlive the call.
  const Codec* codec = nullptr;
};

// ---- writing ---------------------------------------------------------------

// Raw normals only. Normals without a direction (zero, NaN, infinite) are
// stored as they were, bit for bit, and listed; the others are coded.
// O(n) plus zstd. Throws std::invalid_argument for bad options.
std::vector<std::byte> write_npk(const Codec& codec, std::span<const Float3> normals,
                                 const NpkWriteOptions& options = {});

// Arbitrary vectors (format version 3, chunked as version 2): zero vectors
// are coded (exactly), NaN and infinite ones stored as they were, bit for
// bit; a vector whose magnitude is outside the codec's range is an error
// (std::invalid_argument naming its index), never clamped.
std::vector<std::byte> write_npk(const VectorCodec& codec, std::span<const Float3> vectors,
                                 const NpkWriteOptions& options = {});

// A mesh. Its normals (Mesh::normals()) are coded; when it has none,
// `computed` must hold one per vertex (e.g. compute_vertex_normals) and
// decoding appends them to "vertex" as nx ny nz float32. With `with_mesh`
// everything else of the mesh is stored too (MESH section), losslessly;
// without it the file holds only the normals. Throws std::invalid_argument
// for a count mismatch, bad options, or a vertex element with nx, ny or nz
// that are not a float triple (its normals could be neither coded nor
// restored; the message is Mesh::unusable_normals). O(mesh size) plus zstd.
std::vector<std::byte> write_npk(const Codec& codec, const Mesh& mesh, std::span<const Float3> computed,
                                 bool with_mesh, const NpkWriteOptions& options = {});

// ---- reading ---------------------------------------------------------------

// Header and section table, checksums included; decodes nothing. O(size).
NpkInfo inspect_npk(std::span<const std::byte> bytes, const NpkReadOptions& options = {});

// Decodes a whole file: checks everything inspect_npk does, that the codec
// is known and its base polyhedron has the fingerprint written, that every
// code is one the codec can produce, and the mesh section. O(size) plus
// building the codec.
NpkContent read_npk(std::span<const std::byte> bytes, const NpkReadOptions& options = {});

// The certified bound of the file's codec, which must be the bound the file
// states (NpkInfo::error_bound): else NpkError at the bound's byte (40),
// saying both. The bound is read from the compiled frontier tables where
// they hold the codec (frontier.hpp: no codec is built; within their 1e-11
// relative tolerance), else taken from options.codec when it is the file's,
// else from a codec built for the file (refused over options.max_bits; not
// built over options.max_bound_build_bits: then nullopt, not checked), and
// then must match exactly (the writer stores error_bound() bit for bit).
// Returns the certified bound. read_npk calls it; inspect_npk does not.
std::optional<double> check_npk_bound(const NpkInfo& info, const NpkReadOptions& options = {});

// True when `bytes` begins with kNpkMagic.
bool is_npk(std::span<const std::byte> bytes);

// ---- streaming ---------------------------------------------------------------

// Where a streaming writer puts a file: bytes appended in order, and a few
// rewritten in place once known (the header's counts, a streamed section's
// sizes), so the destination must be able to seek, as a file can.
class NpkSink {
 public:
  virtual ~NpkSink() = default;
  virtual void append(std::span<const std::byte> bytes) = 0;
  // Bytes [offset, offset + size) were appended before.
  virtual void overwrite(std::uint64_t offset, std::span<const std::byte> bytes) = 0;
};

// An NpkSink into memory.
class NpkMemorySink final : public NpkSink {
 public:
  void append(std::span<const std::byte> bytes) override;
  void overwrite(std::uint64_t offset, std::span<const std::byte> bytes) override;
  std::vector<std::byte> bytes;
};

// Writes a file of format version 2 as its normals arrive: each full chunk
// is coded, checked and appended at once, so memory is O(chunk_normals)
// whatever the file's size; finish() then writes the header's counts.
// Produces the very bytes write_npk(codec, normals) gives for the same
// normals, however they are split into add() calls. Not thread-safe; the
// codec must outlive the writer. Throws std::invalid_argument for bad
// options (version 1 cannot be streamed) and what the sink throws.
class NpkWriter {
 public:
  NpkWriter(const Codec& codec, NpkSink& sink, const NpkWriteOptions& options = {});
  // A file of arbitrary vectors (version 3; options.version is ignored):
  // add() takes the vectors and throws std::invalid_argument, naming the
  // vector, for a magnitude outside the codec's range.
  NpkWriter(const VectorCodec& codec, NpkSink& sink, const NpkWriteOptions& options = {});
  ~NpkWriter();
  NpkWriter(const NpkWriter&) = delete;
  NpkWriter& operator=(const NpkWriter&) = delete;
  // O(normals.size()).
  void add(std::span<const Float3> normals);
  // Writes the last chunk and the header; returns what the file holds
  // (decode_memory and stream_memory as a reader would estimate them).
  NpkInfo finish();

 private:
  std::unique_ptr<npk_detail::StreamWriter> impl_;
};

// write_npk of a mesh, into a sink: the mesh section is streamed from the
// mesh, never copied whole. Same arguments and errors as write_npk.
NpkInfo write_npk(const Codec& codec, const Mesh& mesh, std::span<const Float3> computed, bool with_mesh,
                  NpkSink& sink, const NpkWriteOptions& options = {});

// Bytes a reader reads at will: a file (pread) or memory.
class NpkSource {
 public:
  virtual ~NpkSource() = default;
  virtual std::uint64_t size() const = 0;
  // Exactly out.size() bytes from `offset`; the reader asks only within
  // size(). Throws std::runtime_error when the bytes cannot be read.
  virtual void read(std::uint64_t offset, std::span<std::byte> out) const = 0;
};

class NpkMemorySource final : public NpkSource {
 public:
  explicit NpkMemorySource(std::span<const std::byte> bytes) : bytes_(bytes) {}
  std::uint64_t size() const override { return bytes_.size(); }
  void read(std::uint64_t offset, std::span<std::byte> out) const override;

 private:
  std::span<const std::byte> bytes_;
};

// Reads a file chunk by chunk. The constructor checks the header, walks the
// section table (sizes and order, not yet the payloads' checksums), checks
// stream_memory against options.max_memory, the codec's base fingerprint and,
// where the compiled tables hold the codec, the stated bound. next() then
// checks and decodes one chunk at a time (building the codec, and checking
// the bound against it if not yet checked, at the first chunk with codes;
// checking the mesh section's checksum after the last chunk), so a corrupted
// chunk is reported (NpkError) when it is reached; a caller that writes as it reads should
// keep its output from being seen until the last chunk is read (as the CLI's
// atomic outputs do). Memory O(chunk) for version 2; a version-1 file has one
// chunk, the whole file (read_npk's memory). Safe on untrusted input, as
// read_npk. Not thread-safe; the source must outlive the reader.
class NpkReader {
 public:
  explicit NpkReader(const NpkSource& source, const NpkReadOptions& options = {});
  ~NpkReader();
  NpkReader(const NpkReader&) = delete;
  NpkReader& operator=(const NpkReader&) = delete;

  const NpkInfo& info() const;
  // The file's codec. Built (a table codec: its 2^bits directions) when the
  // first chunk with codes has passed its checksum, or when first asked for.
  const Codec& codec() const;
  // Version 3: the file's vector codec (built, and its bounds checked
  // against the file's, when the first chunk with codes has passed its
  // checksum, or when first asked for); nullptr for a file of unit normals.
  // next() then gives the decoded vectors.
  const VectorCodec* vector_codec() const;
  // The next chunk's normals, replacing `normals`: each valid one decoded,
  // each invalid one as it was, rounded to float; the file-wide indices of
  // the invalid ones are appended to `invalid` when given. False, leaving
  // `normals` empty, once every chunk has been read.
  bool next(std::vector<Float3>& normals, std::vector<std::size_t>* invalid = nullptr);
  // After the last chunk: the mesh of a file with a MESH section, with
  // `normals` (all of the file's, in order, as next() gave them) in place and
  // the invalid ones restored bit for bit (NpkContent::mesh); nullopt for a
  // file without one. O(mesh size).
  std::optional<Mesh> mesh(std::span<const Float3> normals);

 private:
  std::unique_ptr<npk_detail::StreamReader> impl_;
};

// inspect_npk of a source: the header, the section table and every
// section's checksum, read a piece at a time. O(size) time, O(chunk) memory.
NpkInfo inspect_npk(const NpkSource& source, const NpkReadOptions& options = {});

}  // namespace normpack
