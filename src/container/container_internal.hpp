// Shared internals of the .npk writer and reader (not installed): byte
// cursors, the bit packer, the section layout and the zstd stage.
#pragma once

#include <cstddef>
#include <cstdint>
#include <array>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "normpack/container.hpp"
#include "normpack/vector_codec.hpp"

namespace normpack::npk_detail {

// Fixed sizes (docs/format.md).
constexpr std::size_t kHeaderFixed = 48;      // before the method and base names
constexpr std::size_t kSectionHeader = 24;    // tag, compression, reserved, stored, raw
constexpr std::size_t kMaxNameLength = 64;
constexpr std::uint32_t kFlagMesh = 1u << 0;
constexpr std::uint32_t kFlagNormalsComputed = 1u << 1;
constexpr std::uint32_t kKnownFlags = kFlagMesh | kFlagNormalsComputed;
constexpr std::uint8_t kStoreRaw = 0, kStoreZstd = 1;

// Little-endian appends.
struct ByteWriter {
  std::vector<std::byte> out;
  void u8(std::uint8_t v) { out.push_back(static_cast<std::byte>(v)); }
  void u32(std::uint32_t v) { le(v); }
  void u64(std::uint64_t v) { le(v); }
  void f64(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, 8);
    u64(b);
  }
  void bytes(std::span<const std::byte> b) { out.insert(out.end(), b.begin(), b.end()); }
  void text(std::string_view s) { bytes(std::as_bytes(std::span(s.data(), s.size()))); }

 private:
  template <class T>
  void le(T v) {
    std::byte b[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = static_cast<std::byte>(v >> (8 * i));
    out.insert(out.end(), b, b + sizeof(T));
  }
};

// Bounds-checked little-endian reads over a span; every failure throws
// NpkError at the absolute offset `base + position`.
class ByteReader {
 public:
  ByteReader(std::span<const std::byte> bytes, std::size_t base, std::string what)
      : b_(bytes), base_(base), what_(std::move(what)) {}
  std::size_t position() const { return pos_; }
  std::size_t offset() const { return base_ + pos_; }
  std::size_t remaining() const { return b_.size() - pos_; }
  [[noreturn]] void fail(const std::string& why) const { throw NpkError(offset(), why); }
  void need(std::uint64_t n, const char* field) const {
    if (n > remaining())
      fail(what_ + ": truncated: " + field + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(remaining()) + " left");
  }
  std::uint8_t u8(const char* field) {
    need(1, field);
    return static_cast<std::uint8_t>(b_[pos_++]);
  }
  std::uint32_t u32(const char* field) {
    need(4, field);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t{static_cast<std::uint8_t>(b_[pos_ + i])} << (8 * i);
    pos_ += 4;
    return v;
  }
  std::uint64_t u64(const char* field) {
    need(8, field);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= std::uint64_t{static_cast<std::uint8_t>(b_[pos_ + i])} << (8 * i);
    pos_ += 8;
    return v;
  }
  double f64(const char* field) {
    const std::uint64_t b = u64(field);
    double v;
    std::memcpy(&v, &b, 8);
    return v;
  }
  std::span<const std::byte> take(std::uint64_t n, const char* field) {
    need(n, field);
    auto s = b_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return s;
  }
  std::string text(std::uint64_t n, const char* field) {
    auto s = take(n, field);
    return std::string(reinterpret_cast<const char*>(s.data()), s.size());
  }

 private:
  std::span<const std::byte> b_;
  std::size_t base_;
  std::string what_;
  std::size_t pos_ = 0;
};

// Codes at `bits` bits each, LSB first: code k holds stream bits
// [k*bits, (k+1)*bits); stream bit j is bit j%8 of byte j/8.
std::uint64_t packed_bytes(std::uint64_t count, unsigned bits);
std::vector<std::byte> pack_codes(std::span<const std::uint32_t> codes, unsigned bits);
// Unpacks exactly count codes from packed (whose size must be
// packed_bytes(count, bits)); returns false when a padding bit is set.
bool unpack_codes(std::span<const std::byte> packed, unsigned bits, std::span<std::uint32_t> out);
// The same for vector codes of up to 64 bits (format version 3).
std::vector<std::byte> pack_codes(std::span<const std::uint64_t> codes, unsigned bits);
bool unpack_codes(std::span<const std::byte> packed, unsigned bits, std::span<std::uint64_t> out);

// The zstd stage. compress: one zstd frame with its content size.
std::vector<std::byte> zstd_compress(std::span<const std::byte> raw, int level);
// Decompresses one frame that must give exactly `raw_size` bytes (the
// caller has checked raw_size <= its limit); grows the output only as real
// output arrives. Throws NpkError at `offset` on any failure.
std::vector<std::byte> zstd_decompress(std::span<const std::byte> frame, std::uint64_t raw_size,
                                       std::size_t offset, const std::string& what);

// A section: header, payload (zstd when it shrinks it and zstd is on), CRC.
void append_section(ByteWriter& w, std::string_view tag, std::span<const std::byte> raw, const NpkWriteOptions& o,
                    std::vector<NpkSection>* report = nullptr);

// The header and the section table of a file, checked. `payloads` are the
// stored payloads of the sections in info.sections order.
struct Parsed {
  NpkInfo info;
  std::vector<std::span<const std::byte>> payloads;
};
Parsed parse(std::span<const std::byte> bytes, const NpkReadOptions& options);
// The checks of the header's common fields (bits, flags, counts, bound,
// names, fingerprint) in the order every version's parser makes them, each
// failure an NpkError at the field; sets has_mesh and normals_computed.
// info's version, spec, counts, fingerprint and bound must be read already.
void check_header_fields(NpkInfo& info, std::uint32_t flags);

// A stored payload as raw bytes (decompressed if need be).
std::vector<std::byte> section_raw(const NpkSection& s, std::span<const std::byte> payload);

// Encodes the header of a version-1 file.
void append_header(ByteWriter& w, const Codec& codec, std::uint64_t normal_count, std::uint64_t invalid_count,
                   std::uint32_t flags);

// ---- shared by both versions' readers (npk_reader.cpp) ----------------------

// Invalid normals: their types, file-wide indices, and original values
// (index.size() * value_size bytes, little-endian, in their types).
struct Invalid {
  std::array<ScalarType, 3> type{};
  std::vector<std::size_t> index;
  std::span<const std::byte> values;
  std::size_t value_size = 0;
};
// Component k of invalid value j, rounded to float (out-of-range values to
// infinity, NaN kept).
float component_value(const Invalid& inv, std::size_t j, int k);
bool is_float_type(std::uint8_t t);
// The MESH section's raw payload, decoded into the mesh with `normals` put
// in place and the invalid ones restored from `inv` (may be null).
Mesh decode_mesh(const NpkInfo& info, std::span<const Float3> normals, const NpkSection& sec,
                 std::span<const std::byte> raw, const Invalid* inv);
// Offset to report for byte `at` of a section's raw payload (exact when it
// is stored raw), and the words that say where in a zstd payload it is.
std::size_t raw_offset(const NpkSection& s, std::uint64_t at);
std::string where(const NpkSection& s, std::uint64_t at);
// The codec a file names: options.codec when it is the file's, else one
// built into `built`; nullptr, nothing built, for a file without codes (every
// normal invalid). Checks max_bits, the base fingerprint and the bound, and
// sets info.bound_checked.
const Codec* file_codec(NpkInfo& info, const NpkReadOptions& options, std::unique_ptr<Codec>& built);
// What file_codec checks without building the codec: max_bits, the base
// fingerprint, and the bound where the compiled tables hold the codec
// (setting info.bound_checked).
void precheck_file_codec(NpkInfo& info, const NpkReadOptions& options);
// options.codec is the file's codec.
bool uses_given_codec(const NpkInfo& info, const NpkReadOptions& options);
// The file is chunked: the magic, then version 2 (normals) or 3 (vectors).
bool is_version2(const NpkSource& source);
// make_codec(info.spec), its failure an NpkError.
std::unique_ptr<Codec> build_file_codec(const NpkInfo& info);
// "section CODE: N code(s) that CODEC cannot produce; the first is ...".
[[noreturn]] void throw_bad_codes(const NpkSection& sec, std::uint64_t raw_at_first_code, const Codec& codec,
                                  std::span<const std::uint32_t> codes, const DecodeReport& report);

// Version 1, whole files in memory (npk_reader.cpp).
NpkContent read_v1(std::span<const std::byte> bytes, const NpkReadOptions& options, std::unique_ptr<Codec>* codec_out);

// ---- memory estimates (docs/format.md, "What the reader checks") ------------

struct MemoryTerm {
  std::string what;
  std::uint64_t bytes;
  std::size_t offset;  // where the file states what costs it
};
std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b);
std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b);
// The sum of the terms; NpkError at the largest term's offset when it is
// over `limit`, naming it.
std::uint64_t check_memory_terms(const std::vector<MemoryTerm>& terms, std::uint64_t limit);
// 48 bytes a code for a codec that decodes through a table (subdivision,
// geodesic, table), else 0.
std::uint64_t table_bytes(const CodecSpec& spec);

// ---- version 2 ---------------------------------------------------------------

constexpr std::size_t kV2HeaderTail = 4 + 8;  // chunk normals, XXH3-64
constexpr std::size_t kSectionChecksumV2 = 8;
constexpr std::uint32_t kMaxChunkNormals = std::uint32_t{1} << 24;
// A section's checksum: XXH3-64 of its 24-byte header followed by the XXH3-64
// of its stored payload (8 bytes, little-endian): computable when the
// payload was streamed before its header's sizes were known.
std::uint64_t section_checksum_v2(std::span<const std::byte> section_header, std::uint64_t payload_hash);
// A header of version 2 (normal and invalid counts as given), or of version
// 3 when `vectors` is given (codec is then its direction codec).
std::vector<std::byte> header_v2(const Codec& codec, std::uint64_t normal_count, std::uint64_t invalid_count,
                                 std::uint32_t flags, std::uint32_t chunk_normals,
                                 const VectorCodec* vectors = nullptr);
// Version 3's vector block: scale, magnitude bits, 2 reserved bytes, lo, hi,
// step, and the five bounds (NaN where one does not apply).
constexpr std::size_t kVectorBlock = kNpkVectorBlockBytes;
static_assert(kVectorBlock == 4 + 3 * 8 + 5 * 8);
// The bits of a chunk's codes: the direction codec's, or a vector code's.
unsigned code_bits(const NpkInfo& info);
// A 24-byte section header.
std::vector<std::byte> section_header(std::string_view tag, bool zstd, std::uint64_t stored, std::uint64_t raw);
// Normals in chunk j (0-based) of a file of n normals in chunks of c.
std::uint64_t chunk_size(std::uint64_t n, std::uint32_t c, std::uint64_t j);
// The header and the section table of a version-2 file (checksums of the
// header only), with both memory estimates; stream_memory checked against
// options.max_memory. For inspect and the reader.
NpkInfo parse_v2(const NpkSource& source, const NpkReadOptions& options);
// Fills info.decode_memory and info.stream_memory of a version-2 file from
// its header and section table; with `check`, refuses stream_memory over
// check->max_memory (NpkError naming the largest term).
void estimate_memory_v2(NpkInfo& info, const NpkReadOptions* check);

}  // namespace normpack::npk_detail
