// The .npk format's building blocks: CRC-32, the base fingerprint, the bit
// packer, the zstd stage, the header and the section table (docs/format.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include <xxhash.h>
#include <zlib.h>
#include <zstd.h>

#include "container/container_internal.hpp"
#include "normpack/research/catalogue.hpp"
#include "util/huge_pages.hpp"
#include "util/quote_token.hpp"

namespace normpack {

NpkError::NpkError(std::size_t byte_offset, std::string what)
    : std::invalid_argument("byte " + std::to_string(byte_offset) + ": " + what),
      offset_(byte_offset),
      reason_(std::move(what)) {}

namespace {

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

}  // namespace

std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc) {
  // zlib takes lengths as uInt: a span over 4 GiB goes in pieces.
  const auto* p = reinterpret_cast<const Bytef*>(bytes.data());
  std::size_t left = bytes.size();
  uLong c = crc;
  while (left > 0) {
    const std::size_t n = std::min<std::size_t>(left, std::size_t{1} << 30);
    c = ::crc32(c, p, static_cast<uInt>(n));
    p += n;
    left -= n;
  }
  return static_cast<std::uint32_t>(c);
}

std::uint64_t xxh3_64(std::span<const std::byte> bytes) { return XXH3_64bits(bytes.data(), bytes.size()); }

void NpkMemorySink::append(std::span<const std::byte> b) { bytes.insert(bytes.end(), b.begin(), b.end()); }

void NpkMemorySink::overwrite(std::uint64_t offset, std::span<const std::byte> b) {
  if (offset > bytes.size() || b.size() > bytes.size() - offset)
    throw std::out_of_range("NpkMemorySink::overwrite: past the bytes appended");
  std::copy(b.begin(), b.end(), bytes.begin() + static_cast<std::ptrdiff_t>(offset));
}

void NpkMemorySource::read(std::uint64_t offset, std::span<std::byte> out) const {
  if (offset > bytes_.size() || out.size() > bytes_.size() - offset)
    throw std::out_of_range("NpkMemorySource::read: past the end");
  std::memcpy(out.data(), bytes_.data() + offset, out.size());
}

std::uint64_t base_fingerprint(std::string_view base) {
  if (base.empty()) return 0;
  static std::mutex mutex;
  static std::map<std::string, std::uint64_t, std::less<>> cache;
  {
    std::lock_guard lock(mutex);
    if (auto it = cache.find(base); it != cache.end()) return it->second;
  }
  const Polyhedron p = make_polyhedron(base);
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a 64
  auto mix = [&h](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= (v >> (8 * i)) & 0xffu;
      h *= 0x100000001b3ull;
    }
  };
  mix(p.vertices.size());
  for (const Vec3& v : p.vertices)
    for (double c : {v.x, v.y, v.z}) {
      std::uint64_t b;
      std::memcpy(&b, &c, 8);
      mix(b);
    }
  std::lock_guard lock(mutex);
  cache.emplace(std::string(base), h);
  return h;
}

bool is_npk(std::span<const std::byte> bytes) {
  return bytes.size() >= 8 && std::memcmp(bytes.data(), kNpkMagic, 8) == 0;
}

namespace npk_detail {

std::uint64_t packed_bytes(std::uint64_t count, unsigned bits) { return (count * bits + 7) / 8; }

std::vector<std::byte> pack_codes(std::span<const std::uint32_t> codes, unsigned bits) {
  std::vector<std::byte> out(packed_bytes(codes.size(), bits));
  std::uint64_t acc = 0;  // pending bits, LSB first
  unsigned have = 0;
  std::size_t at = 0;
  for (std::uint32_t c : codes) {
    acc |= std::uint64_t{c} << have;
    have += bits;
    while (have >= 8) {
      out[at++] = static_cast<std::byte>(acc & 0xffu);
      acc >>= 8;
      have -= 8;
    }
  }
  if (have > 0) out[at++] = static_cast<std::byte>(acc & 0xffu);
  return out;
}

bool unpack_codes(std::span<const std::byte> packed, unsigned bits, std::span<std::uint32_t> out) {
  const std::uint64_t mask = bits >= 32 ? 0xffffffffull : (std::uint64_t{1} << bits) - 1;
  std::uint64_t acc = 0;
  unsigned have = 0;
  std::size_t at = 0;
  for (std::uint32_t& c : out) {
    while (have < bits) {
      acc |= std::uint64_t{static_cast<std::uint8_t>(packed[at++])} << have;
      have += 8;
    }
    c = static_cast<std::uint32_t>(acc & mask);
    acc >>= bits;
    have -= bits;
  }
  return acc == 0 && at == packed.size();  // padding bits zero, nothing left over
}

namespace {
__extension__ typedef unsigned __int128 Bits128;  // a 64-bit code and up to 7 pending bits
}

std::vector<std::byte> pack_codes(std::span<const std::uint64_t> codes, unsigned bits) {
  std::vector<std::byte> out(packed_bytes(codes.size(), bits));
  Bits128 acc = 0;
  unsigned have = 0;
  std::size_t at = 0;
  for (std::uint64_t c : codes) {
    acc |= Bits128{c} << have;
    have += bits;
    while (have >= 8) {
      out[at++] = static_cast<std::byte>(static_cast<std::uint8_t>(acc));
      acc >>= 8;
      have -= 8;
    }
  }
  if (have > 0) out[at++] = static_cast<std::byte>(static_cast<std::uint8_t>(acc));
  return out;
}

bool unpack_codes(std::span<const std::byte> packed, unsigned bits, std::span<std::uint64_t> out) {
  const Bits128 mask = (Bits128{1} << bits) - 1;
  Bits128 acc = 0;
  unsigned have = 0;
  std::size_t at = 0;
  for (std::uint64_t& c : out) {
    while (have < bits) {
      acc |= Bits128{static_cast<std::uint8_t>(packed[at++])} << have;
      have += 8;
    }
    c = static_cast<std::uint64_t>(acc & mask);
    acc >>= bits;
    have -= bits;
  }
  return acc == 0 && at == packed.size();
}

unsigned code_bits(const NpkInfo& info) {
  return info.vectors ? info.spec.bits + info.vectors->magnitude_bits : info.spec.bits;
}

std::vector<std::byte> zstd_compress(std::span<const std::byte> raw, int level) {
  std::vector<std::byte> out(ZSTD_compressBound(raw.size()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), level);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::vector<std::byte> zstd_decompress(std::span<const std::byte> frame, std::uint64_t raw_size, std::size_t offset,
                                       const std::string& what) {
  auto fail = [&](const std::string& why) -> void { throw NpkError(offset, what + ": zstd: " + why); };
  const unsigned long long fcs = ZSTD_getFrameContentSize(frame.data(), frame.size());
  if (fcs == ZSTD_CONTENTSIZE_ERROR) fail("not a zstd frame");
  if (fcs != ZSTD_CONTENTSIZE_UNKNOWN && fcs != raw_size)
    fail("the frame holds " + std::to_string(fcs) + " bytes, the section header says " + std::to_string(raw_size));
  std::unique_ptr<ZSTD_DCtx, std::size_t (*)(ZSTD_DCtx*)> dctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
  if (!dctx) throw std::bad_alloc();
  ZSTD_DCtx_setParameter(dctx.get(), ZSTD_d_windowLogMax, 27);
  // Output grows only as real output arrives, up to raw_size + 1 (one byte
  // more tells a frame that is too long).
  const std::uint64_t cap = raw_size + 1;
  std::vector<std::byte> out = util::huge_vector<std::byte>(
      static_cast<std::size_t>(std::min<std::uint64_t>(cap, std::max<std::uint64_t>(65536, 4 * frame.size()))));
  ZSTD_inBuffer in{frame.data(), frame.size(), 0};
  std::size_t produced = 0;
  for (;;) {
    ZSTD_outBuffer o{out.data(), out.size(), produced};
    const std::size_t in_before = in.pos;
    const std::size_t ret = ZSTD_decompressStream(dctx.get(), &o, &in);
    if (ZSTD_isError(ret)) fail(ZSTD_getErrorName(ret));
    const bool progress = o.pos != produced || in.pos != in_before;
    produced = o.pos;
    if (produced > raw_size) fail("decompresses to more than the " + std::to_string(raw_size) + " bytes stated");
    if (ret == 0) {
      if (in.pos != in.size) fail(std::to_string(in.size - in.pos) + " bytes after the end of the zstd frame");
      if (produced != raw_size)
        fail("decompresses to " + std::to_string(produced) + " bytes, not the " + std::to_string(raw_size) + " stated");
      out.resize(produced);
      return out;
    }
    if (produced == out.size()) {
      const auto grown = static_cast<std::size_t>(std::min<std::uint64_t>(cap, 2 * static_cast<std::uint64_t>(out.size())));
      util::reserve_huge(out, grown);
      out.resize(grown);
    } else if (in.pos == in.size && !progress) {
      fail("the frame is truncated");
    }
  }
}

void append_section(ByteWriter& w, std::string_view tag, std::span<const std::byte> raw, const NpkWriteOptions& o,
                    std::vector<NpkSection>* report) {
  std::vector<std::byte> packed;
  bool z = false;
  if (o.zstd && !raw.empty()) {
    packed = zstd_compress(raw, o.zstd_level);
    z = packed.size() < raw.size();
  }
  const std::span<const std::byte> payload = z ? std::span<const std::byte>(packed) : raw;
  const std::size_t start = w.out.size();
  w.text(tag);
  w.u8(z ? kStoreZstd : kStoreRaw);
  w.u8(0);
  w.u8(0);
  w.u8(0);
  w.u64(payload.size());
  w.u64(raw.size());
  w.bytes(payload);
  w.u32(crc32(std::span<const std::byte>(w.out).subspan(start)));
  if (report) report->push_back({std::string(tag), start, payload.size(), raw.size(), z});
}

namespace {
// The header's fields up to the base name: the same in both versions.
void append_header_fields(ByteWriter& w, std::uint8_t version, const Codec& codec, std::uint64_t normal_count,
                          std::uint64_t invalid_count, std::uint32_t flags) {
  w.bytes(std::as_bytes(std::span(kNpkMagic)));
  w.u8(version);
  w.u8(static_cast<std::uint8_t>(codec.bits()));
  w.u8(static_cast<std::uint8_t>(codec.method().size()));
  w.u8(static_cast<std::uint8_t>(codec.base().size()));
  w.u32(flags);
  w.u64(normal_count);
  w.u64(invalid_count);
  w.u64(base_fingerprint(codec.base()));
  w.f64(codec.error_bound());
  w.text(codec.method());
  w.text(codec.base());
}
}  // namespace

void append_header(ByteWriter& w, const Codec& codec, std::uint64_t normal_count, std::uint64_t invalid_count,
                   std::uint32_t flags) {
  const std::size_t start = w.out.size();
  append_header_fields(w, 1, codec, normal_count, invalid_count, flags);
  w.u32(crc32(std::span<const std::byte>(w.out).subspan(start)));
}

std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }
std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  return b != 0 && a > UINT64_MAX / b ? UINT64_MAX : a * b;
}

namespace {
std::string mib(std::uint64_t bytes) {
  char b[64];
  std::snprintf(b, sizeof b, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return b;
}
}  // namespace

std::uint64_t check_memory_terms(const std::vector<MemoryTerm>& terms, std::uint64_t limit) {
  std::uint64_t total = 0;
  const MemoryTerm* largest = nullptr;
  for (const MemoryTerm& t : terms) {
    total = saturating_add(total, t.bytes);
    if (!largest || t.bytes > largest->bytes) largest = &t;
  }
  if (largest && total > limit)
    throw NpkError(largest->offset, "decoding needs about " + mib(total) + ", over the reader's memory limit of " +
                                        mib(limit) + "; the most is for " + largest->what + ": " +
                                        mib(largest->bytes) +
                                        " (a file this large needs a larger limit: --max-memory)");
  return total;
}

std::uint64_t table_bytes(const CodecSpec& spec) {
  const std::string& m = spec.method;
  if (m == "subdivision" || m == "geodesic" || m == "table") return saturating_mul(48, std::uint64_t{1} << spec.bits);
  return 0;
}

std::uint64_t section_checksum_v2(std::span<const std::byte> section_header, std::uint64_t payload_hash) {
  std::byte b[kSectionHeader + 8];
  std::memcpy(b, section_header.data(), kSectionHeader);
  for (int i = 0; i < 8; ++i) b[kSectionHeader + i] = static_cast<std::byte>(payload_hash >> (8 * i));
  return XXH3_64bits(b, sizeof b);
}

std::vector<std::byte> header_v2(const Codec& codec, std::uint64_t normal_count, std::uint64_t invalid_count,
                                 std::uint32_t flags, std::uint32_t chunk_normals, const VectorCodec* vectors) {
  ByteWriter w;
  append_header_fields(w, vectors ? 3 : 2, codec, normal_count, invalid_count, flags);
  if (vectors) {
    const VectorCodecSpec& v = vectors->spec();
    const VectorBounds& b = vectors->bounds();
    w.u8(static_cast<std::uint8_t>(v.scale));
    w.u8(static_cast<std::uint8_t>(v.magnitude_bits));
    w.u8(0);
    w.u8(0);
    w.f64(v.min_magnitude);
    w.f64(v.max_magnitude);
    w.f64(v.magnitude_step);
    w.f64(b.max_angle);
    w.f64(b.max_abs_error);
    w.f64(b.max_rel_magnitude.value_or(NAN));
    w.f64(b.max_rel_error.value_or(NAN));
    w.f64(b.max_abs_magnitude.value_or(NAN));
  }
  w.u32(chunk_normals);
  w.u64(xxh3_64(w.out));
  return std::move(w.out);
}

std::vector<std::byte> section_header(std::string_view tag, bool zstd, std::uint64_t stored, std::uint64_t raw) {
  ByteWriter w;
  w.text(tag);
  w.u8(zstd ? kStoreZstd : kStoreRaw);
  w.u8(0);
  w.u8(0);
  w.u8(0);
  w.u64(stored);
  w.u64(raw);
  return std::move(w.out);
}

std::uint64_t chunk_size(std::uint64_t n, std::uint32_t c, std::uint64_t j) {
  const std::uint64_t start = j * c;
  return start >= n ? 0 : std::min<std::uint64_t>(c, n - start);
}

namespace {

bool is_name(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c > 0x20 && c < 0x7f; });
}

// Raw payload size of INVL for n normals, i invalid, component sizes unknown
// until read: the fixed part (3 type bytes and the bitmap).
std::uint64_t bitmap_bytes(std::uint64_t n) { return (n + 7) / 8; }


// The estimate of docs/format.md ("What the reader checks"): per normal,
// its code (4 bytes), its decoded direction (12) and its place in the result
// (12), plus the decompressed sections, the mesh rebuilt from MESH (its raw size again, and
// 24 bytes a normal for nx ny nz), and the table of directions that a table
// codec builds (48 bytes a code). Each term is what read_npk allocates from
// the stated counts, so that the file is refused before any of it is.
void check_memory(NpkInfo& info, const NpkReadOptions& options) {
  const std::uint64_t nvalid = info.normal_count - info.invalid_count;
  std::vector<MemoryTerm> terms;
  terms.push_back({"section CODE (at byte " + std::to_string(info.sections[0].offset) + ", " +
                       std::to_string(info.sections[0].stored_bytes) + " bytes stored) for " +
                       std::to_string(info.normal_count) + " normals",
                   saturating_add(info.sections[0].raw_bytes,
                                  saturating_add(saturating_mul(16, nvalid), saturating_mul(12, info.normal_count))),
                   16});
  for (std::size_t i = 1; i < info.sections.size(); ++i) {
    const NpkSection& s = info.sections[i];
    std::uint64_t b = saturating_add(s.raw_bytes, saturating_mul(8, info.invalid_count));
    if (s.tag == "MESH") b = saturating_add(saturating_mul(2, s.raw_bytes), saturating_mul(24, info.normal_count));
    terms.push_back({"section " + s.tag + " (at byte " + std::to_string(s.offset) + ", " +
                         std::to_string(s.stored_bytes) + " bytes stored, " + std::to_string(s.raw_bytes) + " raw)",
                     b, s.offset});
  }
  if (const std::uint64_t t = nvalid > 0 ? table_bytes(info.spec) : 0)
    terms.push_back({"the codec's table of directions (" + info.spec.method + " at " + std::to_string(info.spec.bits) +
                         " bits)",
                     t, 9});
  info.decode_memory = check_memory_terms(terms, options.max_memory);
  info.stream_memory = info.decode_memory;  // a version-1 file is read whole
}

}  // namespace

void check_header_fields(NpkInfo& info, std::uint32_t flags) {
  const unsigned bits = info.spec.bits;
  if (bits < 1 || bits > 32) throw NpkError(9, "bits " + std::to_string(bits) + " is outside 1..32");
  if (info.version == kNpkVectorVersion && flags != 0)
    throw NpkError(12, "a file of vectors (version 3) has no flags; these are " + std::to_string(flags));
  if (flags & ~kKnownFlags) throw NpkError(12, "unknown flags " + hex32(flags & ~kKnownFlags));
  info.has_mesh = flags & kFlagMesh;
  info.normals_computed = flags & kFlagNormalsComputed;
  if (info.normals_computed && !info.has_mesh)
    throw NpkError(12, "flag 'normals computed' is set without a mesh section");
  constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 56;
  if (info.normal_count > kMaxCount)
    throw NpkError(16, "normal count " + std::to_string(info.normal_count) + " is over 2^56");
  if (info.invalid_count > info.normal_count)
    throw NpkError(24, "invalid count " + std::to_string(info.invalid_count) + " is over the normal count " +
                           std::to_string(info.normal_count));
  if (!(std::isfinite(info.error_bound) && info.error_bound >= 0 && info.error_bound <= kPi))
    throw NpkError(40, "error bound is not a number in [0, pi]");
  if (!is_name(info.spec.method)) throw NpkError(kHeaderFixed, "method name is not printable ASCII");
  if (!is_name(info.spec.base))
    throw NpkError(kHeaderFixed + info.spec.method.size(), "base name is not printable ASCII");
  if (info.spec.base.empty() && info.base_fingerprint != 0)
    throw NpkError(32, "base fingerprint is not 0 for a codec without a base");
}

Parsed parse(std::span<const std::byte> bytes, const NpkReadOptions& options) {
  Parsed p;
  NpkInfo& info = p.info;
  info.file_bytes = bytes.size();
  ByteReader r(bytes, 0, "header");
  // Magic: name the first byte that differs.
  for (std::size_t i = 0; i < 8; ++i) {
    if (i >= bytes.size())
      throw NpkError(i, "truncated: the file ends inside the 8-byte magic (" + std::to_string(bytes.size()) + " bytes)");
    if (static_cast<std::uint8_t>(bytes[i]) != kNpkMagic[i])
      throw NpkError(i, "not a normpack .npk file: wrong magic (expected 89 4E 50 4B 0D 0A 1A 0A)");
  }
  r.take(8, "magic");
  info.version = r.u8("version");
  if (info.version == 0 || info.version > kNpkVectorVersion)
    throw NpkError(8, "unsupported format version " + std::to_string(info.version) + " (this build reads versions 1 to " +
                          std::to_string(kNpkVectorVersion) + ")");
  const unsigned bits = r.u8("bits");
  const std::size_t lm = r.u8("method name length"), lb = r.u8("base name length");
  if (lm == 0 || lm > kMaxNameLength)
    throw NpkError(10, "method name length " + std::to_string(lm) + " is outside 1.." + std::to_string(kMaxNameLength));
  if (lb > kMaxNameLength)
    throw NpkError(11, "base name length " + std::to_string(lb) + " is over " + std::to_string(kMaxNameLength));
  r.need(kHeaderFixed - 12 + lm + lb + 4, "rest of the header");
  const std::size_t header_end = kHeaderFixed + lm + lb;
  const std::uint32_t want = crc32(bytes.first(header_end));
  std::uint32_t got = 0;
  for (int i = 0; i < 4; ++i) got |= std::uint32_t{static_cast<std::uint8_t>(bytes[header_end + i])} << (8 * i);
  if (got != want)
    throw NpkError(header_end, "header checksum mismatch (stored " + hex32(got) + ", computed " + hex32(want) +
                                   "): the header is corrupted");
  const std::uint32_t flags = r.u32("flags");
  info.normal_count = r.u64("normal count");
  info.invalid_count = r.u64("invalid count");
  info.base_fingerprint = r.u64("base fingerprint");
  info.error_bound = r.f64("error bound");
  info.spec.method = r.text(lm, "method name");
  info.spec.base = r.text(lb, "base name");
  info.spec.bits = bits;
  r.u32("header checksum");
  check_header_fields(info, flags);

  // Sections, in their fixed order.
  std::vector<std::string> tags{"CODE"};
  if (info.invalid_count > 0) tags.push_back("INVL");
  if (info.has_mesh) tags.push_back("MESH");
  std::size_t at = r.offset();
  for (const std::string& tag : tags) {
    ByteReader s(bytes.subspan(at), at, "section " + tag);
    const std::string t = s.text(4, "section tag");
    if (t != tag) {
      throw NpkError(at, "expected section " + tag + ", found " + quote_token(t));
    }
    const std::uint8_t comp = s.u8("compression");
    if (comp > kStoreZstd) throw NpkError(at + 4, "section " + tag + ": unknown compression " + std::to_string(comp));
    for (int i = 0; i < 3; ++i)
      if (s.u8("reserved") != 0) throw NpkError(at + 5 + i, "section " + tag + ": reserved byte is not 0");
    NpkSection sec{tag, at, s.u64("stored size"), s.u64("raw size"), comp == kStoreZstd};
    if (sec.stored_bytes > s.remaining() || s.remaining() - sec.stored_bytes < 4)
      throw NpkError(at + 8, "section " + tag + ": truncated: " + std::to_string(sec.stored_bytes) +
                                 " payload bytes and a 4-byte checksum stated, " + std::to_string(s.remaining()) +
                                 " bytes left in the file");
    if (!sec.zstd && sec.raw_bytes != sec.stored_bytes)
      throw NpkError(at + 16, "section " + tag + ": raw size " + std::to_string(sec.raw_bytes) +
                                  " differs from the stored size of an uncompressed section");
    if (sec.raw_bytes > options.max_section_bytes)
      throw NpkError(at + 16, "section " + tag + ": raw size " + std::to_string(sec.raw_bytes) +
                                  " is over the reader's limit of " + std::to_string(options.max_section_bytes));
    // Sizes the header fixes.
    if (tag == "CODE") {
      const std::uint64_t want_size = packed_bytes(info.normal_count - info.invalid_count, bits);
      if (sec.raw_bytes != want_size)
        throw NpkError(at + 16, "section CODE: raw size " + std::to_string(sec.raw_bytes) + " is not the " +
                                    std::to_string(want_size) + " bytes of " +
                                    std::to_string(info.normal_count - info.invalid_count) + " codes at " +
                                    std::to_string(bits) + " bits");
    } else if (tag == "INVL") {
      // Component types of 4 to 8 bytes: the raw size is known to within
      // 12 bytes an invalid normal before anything is decompressed.
      const std::uint64_t least = 3 + bitmap_bytes(info.normal_count) + 12 * info.invalid_count;
      const std::uint64_t most = least + 12 * info.invalid_count;
      if (sec.raw_bytes < least || sec.raw_bytes > most)
        throw NpkError(at + 16, "section INVL: raw size " + std::to_string(sec.raw_bytes) + " is outside the " +
                                    std::to_string(least) + ".." + std::to_string(most) + " bytes that " +
                                    std::to_string(info.normal_count) + " normals with " +
                                    std::to_string(info.invalid_count) + " invalid need");
    }
    const std::span<const std::byte> payload = s.take(sec.stored_bytes, "payload");
    const std::uint32_t want_crc = crc32(bytes.subspan(at, kSectionHeader + payload.size()));
    const std::uint32_t got_crc = s.u32("section checksum");
    if (got_crc != want_crc)
      throw NpkError(at + kSectionHeader + payload.size(),
                     "section " + tag + " (bytes " + std::to_string(at) + ".." +
                         std::to_string(at + kSectionHeader + payload.size()) + "): checksum mismatch (stored " +
                         hex32(got_crc) + ", computed " + hex32(want_crc) + "): the data is corrupted");
    info.sections.push_back(sec);
    p.payloads.push_back(payload);
    at += s.position();
  }
  if (at != bytes.size())
    throw NpkError(at, std::to_string(bytes.size() - at) + " unexpected bytes after the last section");
  check_memory(info, options);
  return p;
}

std::vector<std::byte> section_raw(const NpkSection& s, std::span<const std::byte> payload) {
  if (!s.zstd) return {payload.begin(), payload.end()};
  return zstd_decompress(payload, s.raw_bytes, s.offset + kSectionHeader, "section " + s.tag);
}

}  // namespace npk_detail
}  // namespace normpack
