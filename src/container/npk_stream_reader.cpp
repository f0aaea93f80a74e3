// The chunked reader (format version 2, and version 1 as one chunk): the
// header and section table first, then one NRML section at a time, each
// checked before it is decoded (docs/format.md). Safe on untrusted input.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <xxhash.h>

#include "container/container_internal.hpp"
#include "vectors/magnitude_quantizer.hpp"
#include "normpack/research/catalogue.hpp"
#include "util/huge_pages.hpp"
#include "util/quote_token.hpp"

namespace normpack {
namespace npk_detail {
namespace {

std::string hex64(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%016llx", static_cast<unsigned long long>(v));
  return b;
}

std::uint64_t le64(const std::byte* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t{static_cast<std::uint8_t>(p[i])} << (8 * i);
  return v;
}

// Reads [offset, offset + n) of the source, which the caller has checked
// lies within it.
std::vector<std::byte> read_bytes(const NpkSource& source, std::uint64_t offset, std::uint64_t n) {
  std::vector<std::byte> b = util::huge_vector<std::byte>(static_cast<std::size_t>(n));
  source.read(offset, b);
  return b;
}

// The most raw bytes a chunk of m normals can hold: its count, and every
// normal invalid in float64 or every normal coded.
std::uint64_t chunk_raw_most(std::uint64_t m, unsigned bits) {
  return 4 + std::max<std::uint64_t>(3 + (m + 7) / 8 + 24 * m, packed_bytes(m, bits));
}

// Hashes the stored payload of `s` a piece at a time and compares the
// section's checksum.
void check_section_checksum(const NpkSource& source, const NpkSection& s) {
  XXH3_state_t* state = XXH3_createState();
  if (!state) throw std::bad_alloc();
  std::unique_ptr<XXH3_state_t, XXH_errorcode (*)(XXH3_state_t*)> guard(state, XXH3_freeState);
  XXH3_64bits_reset(state);
  std::vector<std::byte> piece(static_cast<std::size_t>(std::min<std::uint64_t>(s.stored_bytes, 1 << 20)));
  const std::uint64_t start = s.offset + kSectionHeader;
  for (std::uint64_t at = 0; at < s.stored_bytes;) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(piece.size(), s.stored_bytes - at));
    source.read(start + at, std::span(piece).first(n));
    XXH3_64bits_update(state, piece.data(), n);
    at += n;
  }
  const std::vector<std::byte> header = read_bytes(source, s.offset, kSectionHeader);
  std::byte stored[8];
  source.read(start + s.stored_bytes, stored);
  const std::uint64_t want = section_checksum_v2(header, XXH3_64bits_digest(state)), got = le64(stored);
  if (want != got)
    throw NpkError(static_cast<std::size_t>(start + s.stored_bytes),
                   "section " + s.tag + " (bytes " + std::to_string(s.offset) + ".." +
                       std::to_string(start + s.stored_bytes) + "): checksum mismatch (stored " + hex64(got) +
                       ", computed " + hex64(want) + "): the data is corrupted");
}

}  // namespace

bool is_version2(const NpkSource& source) {
  if (source.size() < 9) return false;
  std::byte head[9];
  source.read(0, head);
  const auto version = static_cast<std::uint8_t>(head[8]);
  return std::memcmp(head, kNpkMagic, 8) == 0 && (version == 2 || version == kNpkVectorVersion);
}

void estimate_memory_v2(NpkInfo& info, const NpkReadOptions* check) {
  const std::uint64_t c = std::min<std::uint64_t>(info.chunk_normals, info.normal_count);
  std::uint64_t most_stored = 0, most_raw = 0;
  const NpkSection* mesh = nullptr;
  for (const NpkSection& s : info.sections) {
    if (s.tag == "MESH") {
      mesh = &s;
      continue;
    }
    most_stored = std::max(most_stored, s.stored_bytes);
    most_raw = std::max(most_raw, s.raw_bytes);
  }
  std::vector<MemoryTerm> stream;
  // Per chunk normal: its code (4), its decoded direction (12), its place in
  // the caller's chunk (12); and the chunk's stored and raw payloads.
  // (a vector's code is 8).
  stream.push_back({"one chunk of " + std::to_string(c) + " normals (header: " + std::to_string(info.chunk_normals) +
                        " a chunk)",
                    saturating_add(saturating_mul(info.vectors ? 32 : 28, c), saturating_add(most_stored, most_raw)),
                    48});
  if (info.vectors)
    stream.push_back({"the vector codec's magnitude bins", saturating_mul(12, std::uint64_t{1} << info.vectors->magnitude_bits),
                      kHeaderFixed + info.spec.method.size() + info.spec.base.size() + 1});
  if (const std::uint64_t t = info.normal_count > info.invalid_count ? table_bytes(info.spec) : 0)
    stream.push_back({"the codec's table of directions (" + info.spec.method + " at " +
                          std::to_string(info.spec.bits) + " bits)",
                      t, 9});
  std::vector<MemoryTerm> whole = stream;
  whole.push_back({std::to_string(info.normal_count) + " decoded normals and " + std::to_string(info.invalid_count) +
                       " invalid indices",
                   saturating_add(saturating_mul(12, info.normal_count), saturating_mul(8, info.invalid_count)), 16});
  if (mesh) {
    // The mesh rebuilt from its section (its raw payload and the mesh, 2R),
    // its nx ny nz (24 a normal), the normals gathered for it (12) and the
    // invalid ones' original values (32).
    const MemoryTerm t{"section MESH (at byte " + std::to_string(mesh->offset) + ", " +
                           std::to_string(mesh->stored_bytes) + " bytes stored, " + std::to_string(mesh->raw_bytes) +
                           " raw) for " + std::to_string(info.normal_count) + " normals",
                       saturating_add(saturating_add(saturating_mul(2, mesh->raw_bytes), mesh->stored_bytes),
                                      saturating_add(saturating_mul(36, info.normal_count),
                                                     saturating_mul(32, info.invalid_count))),
                       mesh->offset};
    stream.push_back(t);
    whole.push_back(t);
  }
  // The section table itself, as the reader holds it.
  const MemoryTerm table{std::to_string(info.sections.size()) + " sections (" + std::to_string(info.chunk_normals) +
                             " normals a chunk)",
                         saturating_mul(sizeof(NpkSection) + 32, info.sections.size()), 48};
  stream.push_back(table);
  whole.push_back(table);
  info.decode_memory = check_memory_terms(whole, UINT64_MAX);
  info.stream_memory = check_memory_terms(stream, check ? check->max_memory : UINT64_MAX);
}

NpkInfo parse_v2(const NpkSource& source, const NpkReadOptions& options) {
  NpkInfo info;
  const std::uint64_t size = source.size();
  info.file_bytes = static_cast<std::size_t>(size);
  if (size < 12) throw NpkError(static_cast<std::size_t>(size), "truncated: the file ends inside the header");
  const std::vector<std::byte> fixed = read_bytes(source, 0, 12);
  for (std::size_t i = 0; i < 8; ++i)
    if (static_cast<std::uint8_t>(fixed[i]) != kNpkMagic[i])
      throw NpkError(i, "not a normpack .npk file: wrong magic (expected 89 4E 50 4B 0D 0A 1A 0A)");
  info.version = static_cast<std::uint8_t>(fixed[8]);
  if (info.version != 2 && info.version != kNpkVectorVersion) throw NpkError(8, "not a version-2 or -3 file");
  const bool vectors = info.version == kNpkVectorVersion;
  const unsigned bits = static_cast<std::uint8_t>(fixed[9]);
  const std::size_t lm = static_cast<std::uint8_t>(fixed[10]), lb = static_cast<std::uint8_t>(fixed[11]);
  if (lm == 0 || lm > kMaxNameLength)
    throw NpkError(10, "method name length " + std::to_string(lm) + " is outside 1.." + std::to_string(kMaxNameLength));
  if (lb > kMaxNameLength)
    throw NpkError(11, "base name length " + std::to_string(lb) + " is over " + std::to_string(kMaxNameLength));
  const std::size_t block_at = kHeaderFixed + lm + lb;
  const std::size_t hashed = block_at + (vectors ? kVectorBlock : 0) + 4, header_end = hashed + 8;
  if (size < header_end)
    throw NpkError(static_cast<std::size_t>(size), "header: truncated: the header needs " +
                                                       std::to_string(header_end) + " bytes, the file has " +
                                                       std::to_string(size));
  const std::vector<std::byte> h = read_bytes(source, 0, header_end);
  const std::uint64_t want = xxh3_64(std::span(h).first(hashed)), got = le64(h.data() + hashed);
  if (got != want)
    throw NpkError(hashed, "header checksum mismatch (stored " + hex64(got) + ", computed " + hex64(want) +
                               "): the header is corrupted");
  ByteReader r(h, 0, "header");
  r.take(12, "fixed");
  const std::uint32_t flags = r.u32("flags");
  info.normal_count = r.u64("normal count");
  info.invalid_count = r.u64("invalid count");
  info.base_fingerprint = r.u64("base fingerprint");
  info.error_bound = r.f64("error bound");
  info.spec.method = r.text(lm, "method name");
  info.spec.base = r.text(lb, "base name");
  info.spec.bits = bits;
  if (vectors) {
    VectorCodecSpec v;
    v.direction = info.spec;
    const std::uint8_t scale = r.u8("magnitude scale");
    if (scale != static_cast<std::uint8_t>(MagnitudeScale::logarithmic) &&
        scale != static_cast<std::uint8_t>(MagnitudeScale::linear))
      throw NpkError(block_at, "magnitude scale " + std::to_string(scale) + " is not 1 (logarithmic) or 2 (linear)");
    v.scale = static_cast<MagnitudeScale>(scale);
    v.magnitude_bits = r.u8("magnitude bits");
    if (v.magnitude_bits < 1 || v.magnitude_bits > kMaxMagnitudeBits)
      throw NpkError(block_at + 1, "magnitude bits " + std::to_string(v.magnitude_bits) + " is outside 1.." +
                                       std::to_string(kMaxMagnitudeBits));
    if (r.u8("reserved") != 0 || r.u8("reserved") != 0)
      throw NpkError(block_at + 2, "reserved bytes of the vector block are not 0");
    v.min_magnitude = r.f64("smallest magnitude");
    v.max_magnitude = r.f64("largest magnitude");
    v.magnitude_step = r.f64("magnitude step");
    info.vector_bounds.max_angle = r.f64("angle bound");
    info.vector_bounds.max_abs_error = r.f64("absolute error bound");
    const auto optional_bound = [&](const char* what) -> std::optional<double> {
      const double b = r.f64(what);
      if (std::isnan(b)) return std::nullopt;
      return b;
    };
    info.vector_bounds.max_rel_magnitude = optional_bound("relative magnitude bound");
    info.vector_bounds.max_rel_error = optional_bound("relative error bound");
    info.vector_bounds.max_abs_magnitude = optional_bound("absolute magnitude bound");
    // The bins must be buildable (finite range and step, values within
    // float) before anything trusts them, even in a file without codes.
    try {
      vectors::make_magnitude_quantizer(v.scale, v.magnitude_bits, v.min_magnitude, v.max_magnitude,
                                        v.magnitude_step);
    } catch (const std::invalid_argument& e) {
      throw NpkError(block_at + 4, std::string("the magnitude bins cannot be built: ") + e.what());
    }
    const bool log_scale = v.scale == MagnitudeScale::logarithmic;
    const VectorBounds& b = info.vector_bounds;
    const auto bad = [](double x) { return !(std::isfinite(x) && x >= 0); };
    if (bad(b.max_angle) || b.max_angle > kPi) throw NpkError(block_at + 28, "the angle bound is not in [0, pi]");
    if (bad(b.max_abs_error)) throw NpkError(block_at + 36, "the absolute error bound is not a finite number >= 0");
    if (log_scale != b.max_rel_magnitude.has_value() || (b.max_rel_magnitude && bad(*b.max_rel_magnitude)))
      throw NpkError(block_at + 44, std::string("the relative magnitude bound must be ") +
                                        (log_scale ? "a finite number >= 0" : "NaN (a linear scale has none)"));
    if (log_scale != b.max_rel_error.has_value() || (b.max_rel_error && bad(*b.max_rel_error)))
      throw NpkError(block_at + 52, std::string("the relative error bound must be ") +
                                        (log_scale ? "a finite number >= 0" : "NaN (a linear scale has none)"));
    if (log_scale == b.max_abs_magnitude.has_value() || (b.max_abs_magnitude && bad(*b.max_abs_magnitude)))
      throw NpkError(block_at + 60, std::string("the absolute magnitude bound must be ") +
                                        (log_scale ? "NaN (a logarithmic scale has none)" : "a finite number >= 0"));
    info.vectors = v;
  }
  info.chunk_normals = r.u32("chunk normals");
  check_header_fields(info, flags);
  if (info.chunk_normals < 1 || info.chunk_normals > kMaxChunkNormals)
    throw NpkError(hashed - 4, "chunk size " + std::to_string(info.chunk_normals) +
                                               " normals is outside 1..2^24");

  // The section table: NRML sections, one per chunk, then MESH. Each takes
  // at least 32 bytes of the file, so the walk ends within size/32 steps
  // whatever the counts say.
  const std::uint64_t chunks = (info.normal_count + info.chunk_normals - 1) / info.chunk_normals;
  std::uint64_t at = header_end;
  const std::uint64_t total = chunks + (info.has_mesh ? 1 : 0);
  for (std::uint64_t k = 0; k < total; ++k) {
    const std::string tag = k < chunks ? "NRML" : "MESH";
    const std::size_t here = static_cast<std::size_t>(at);
    if (size - at < kSectionHeader + kSectionChecksumV2)
      throw NpkError(here, "section " + tag + (k < chunks ? " " + std::to_string(k) : std::string()) +
                               ": truncated: the file ends " + std::to_string(size - at) +
                               " bytes after its start, before its 32-byte header and checksum (" +
                               std::to_string(chunks) + " chunks stated)");
    const std::vector<std::byte> sh = read_bytes(source, at, kSectionHeader);
    ByteReader s(sh, here, "section " + tag);
    const std::string t = s.text(4, "section tag");
    if (t != tag) throw NpkError(here, "expected section " + tag + ", found " + quote_token(t));
    const std::uint8_t comp = s.u8("compression");
    if (comp > kStoreZstd) throw NpkError(here + 4, "section " + tag + ": unknown compression " + std::to_string(comp));
    for (int i = 0; i < 3; ++i)
      if (s.u8("reserved") != 0) throw NpkError(here + 5 + i, "section " + tag + ": reserved byte is not 0");
    NpkSection sec{tag, here, s.u64("stored size"), s.u64("raw size"), comp == kStoreZstd};
    const std::uint64_t room = size - at - kSectionHeader - kSectionChecksumV2;
    if (sec.stored_bytes > room)
      throw NpkError(here + 8, "section " + tag + ": truncated: " + std::to_string(sec.stored_bytes) +
                                   " payload bytes and an 8-byte checksum stated, " +
                                   std::to_string(size - at - kSectionHeader) + " bytes left in the file");
    if (!sec.zstd && sec.raw_bytes != sec.stored_bytes)
      throw NpkError(here + 16, "section " + tag + ": raw size " + std::to_string(sec.raw_bytes) +
                                    " differs from the stored size of an uncompressed section");
    if (sec.raw_bytes > options.max_section_bytes)
      throw NpkError(here + 16, "section " + tag + ": raw size " + std::to_string(sec.raw_bytes) +
                                    " is over the reader's limit of " + std::to_string(options.max_section_bytes));
    if (k < chunks) {
      const std::uint64_t m = chunk_size(info.normal_count, info.chunk_normals, k);
      const std::uint64_t most = chunk_raw_most(m, code_bits(info));
      if (sec.raw_bytes < 4 || sec.raw_bytes > most)
        throw NpkError(here + 16, "section NRML " + std::to_string(k) + ": raw size " +
                                      std::to_string(sec.raw_bytes) + " is outside the 4.." + std::to_string(most) +
                                      " bytes that a chunk of " + std::to_string(m) + " normals can hold");
    }
    info.sections.push_back(sec);
    at += kSectionHeader + sec.stored_bytes + kSectionChecksumV2;
  }
  if (at != size)
    throw NpkError(static_cast<std::size_t>(at), std::to_string(size - at) + " unexpected bytes after the last section");
  estimate_memory_v2(info, &options);
  return info;
}

// ---- the reader --------------------------------------------------------------

struct StreamReader {
  StreamReader(const NpkSource& s, const NpkReadOptions& o) : source(s), options(o) {
    if (!is_version2(source)) {
      // Version 1 (or something that is no .npk: the version-1 parser names
      // what is wrong): the whole file, as read_npk reads it.
      whole = read_bytes(source, 0, source.size());
      std::unique_ptr<Codec> c;
      v1 = read_v1(whole, options, &c);
      whole.clear();
      whole.shrink_to_fit();
      info = v1->info;
      if (c) built = std::move(c);
      codec = built ? built.get() : options.codec;
      return;
    }
    info = parse_v2(source, options);
    // The codec (a table codec's 2^bits directions) is built once the first
    // chunk with codes has passed its checksum; the bound and base are
    // checked now, from the compiled tables where they hold the codec.
    if (info.normal_count > info.invalid_count && !uses_given_codec(info, options)) precheck_file_codec(info, options);
    else codec = file_codec(info, options, built);
    invalid_values.type = {ScalarType::float32, ScalarType::float32, ScalarType::float32};
  }

  bool next(std::vector<Float3>& normals, std::vector<std::size_t>* invalid) {
    normals.clear();
    if (v1) {
      if (v1_given) return false;
      v1_given = true;
      normals = std::move(v1->normals);
      if (invalid) invalid->insert(invalid->end(), v1->invalid.begin(), v1->invalid.end());
      return true;
    }
    const std::uint64_t chunks = (info.normal_count + info.chunk_normals - 1) / info.chunk_normals;
    if (next_chunk >= chunks) return false;
    const NpkSection& sec = info.sections[static_cast<std::size_t>(next_chunk)];
    const std::uint64_t m = chunk_size(info.normal_count, info.chunk_normals, next_chunk);
    const std::string name = "section NRML " + std::to_string(next_chunk);
    // Stored bytes, checked, then raw.
    stored.resize(static_cast<std::size_t>(sec.stored_bytes + kSectionChecksumV2));
    source.read(sec.offset + kSectionHeader, stored);
    {
      const std::vector<std::byte> header = read_bytes(source, sec.offset, kSectionHeader);
      const std::uint64_t want =
          section_checksum_v2(header, XXH3_64bits(stored.data(), static_cast<std::size_t>(sec.stored_bytes)));
      const std::uint64_t got = le64(stored.data() + sec.stored_bytes);
      if (want != got)
        throw NpkError(sec.offset + kSectionHeader + static_cast<std::size_t>(sec.stored_bytes),
                       name + " (bytes " + std::to_string(sec.offset) + ".." +
                           std::to_string(sec.offset + kSectionHeader + sec.stored_bytes) +
                           "): checksum mismatch (stored " + hex64(got) + ", computed " + hex64(want) +
                           "): the data is corrupted");
    }
    std::span<const std::byte> raw(stored.data(), static_cast<std::size_t>(sec.stored_bytes));
    if (sec.zstd) {
      unpacked = zstd_decompress(raw, sec.raw_bytes, sec.offset + kSectionHeader, name);
      raw = unpacked;
    }
    ByteReader r(raw, raw_offset(sec, 0), name);
    auto fail = [&](std::uint64_t pos, const std::string& why) -> void {
      throw NpkError(raw_offset(sec, pos), name + ": " + why + where(sec, pos));
    };
    const std::uint32_t ninv = r.u32("invalid count");
    if (ninv > m) fail(0, std::to_string(ninv) + " invalid normals in a chunk of " + std::to_string(m));
    if (ninv > info.invalid_count - invalid_seen)
      fail(0, "more invalid normals than the header's " + std::to_string(info.invalid_count));
    local_invalid.clear();
    std::array<ScalarType, 3> types{};
    std::size_t value_size = 0;
    std::span<const std::byte> values;
    if (ninv > 0) {
      for (int k = 0; k < 3; ++k) {
        const std::uint8_t t = r.u8("component type");
        if (!is_float_type(t))
          fail(4 + k, "component type " + std::to_string(t) + " is not float32 (6) or float64 (7)");
        types[k] = static_cast<ScalarType>(t);
        value_size += size_of(types[k]);
      }
      if (types_seen && types != invalid_values.type)
        fail(4, "component types differ from those of an earlier chunk");
      types_seen = true;
      invalid_values.type = types;
      invalid_values.value_size = value_size;
      const std::uint64_t nb = (m + 7) / 8;
      const std::size_t bitmap_at = r.position();
      const auto bitmap = r.take(nb, "bitmap");
      for (std::uint64_t i = 0; i < m; ++i)
        if (static_cast<std::uint8_t>(bitmap[i / 8]) >> (i % 8) & 1u) {
          if (local_invalid.size() == ninv)
            fail(bitmap_at + i / 8, "the bitmap marks more than the " + std::to_string(ninv) + " invalid normals stated");
          local_invalid.push_back(static_cast<std::size_t>(i));
        }
      if (local_invalid.size() != ninv)
        fail(bitmap_at, "the bitmap marks " + std::to_string(local_invalid.size()) + " normals, the chunk says " +
                            std::to_string(ninv));
      if (m % 8 && static_cast<std::uint8_t>(bitmap[nb - 1]) >> (m % 8))
        fail(bitmap_at + nb - 1, "padding bits of the bitmap are not 0");
      values = r.take(value_size * ninv, "invalid values");
    }
    const std::uint64_t nvalid = m - ninv;
    const std::size_t codes_at = r.position();
    const unsigned bits = code_bits(info);
    const std::uint64_t want_bytes = packed_bytes(nvalid, bits);
    if (r.remaining() != want_bytes)
      fail(codes_at, std::to_string(r.remaining()) + " bytes of codes, not the " + std::to_string(want_bytes) +
                         " of " + std::to_string(nvalid) + " codes at " + std::to_string(bits) + " bits");
    if (nvalid > 0 && info.normal_count == info.invalid_count)
      fail(0, "codes in a file whose header says every normal is invalid (" + std::to_string(ninv) + " of " +
                  std::to_string(m) + " in this chunk)");
    decoded.resize(static_cast<std::size_t>(nvalid));
    if (info.vectors) {
      if (nvalid > 0) vector_codec();  // the first chunk with codes, its checksum checked
      vector_codes.resize(static_cast<std::size_t>(nvalid));
      if (!unpack_codes(r.take(want_bytes, "codes"), bits, vector_codes))
        fail(codes_at + want_bytes - 1, "padding bits after the last code are not 0");
      if (!vector_codes.empty()) {
        const DecodeReport report = vcodec->decode(vector_codes, decoded);
        if (!report.ok()) {
          char code[32];
          std::snprintf(code, sizeof code, "0x%llx",
                        static_cast<unsigned long long>(vector_codes[report.first_invalid]));
          fail(codes_at + report.first_invalid * bits / 8,
               std::to_string(report.invalid_count) + " code(s) that " + vcodec->name() +
                   " cannot produce; the first is code " + code + " (code " + std::to_string(report.first_invalid) +
                   " of the chunk)");
        }
      }
    } else {
      if (nvalid > 0 && !codec) codec = file_codec(info, options, built);  // the first chunk with codes
      codes.resize(static_cast<std::size_t>(nvalid));
      if (!unpack_codes(r.take(want_bytes, "codes"), bits, codes))
        fail(codes_at + want_bytes - 1, "padding bits after the last code are not 0");
      if (!codes.empty()) {
        const DecodeReport report = codec->decode(codes, decoded);
        if (!report.ok()) throw_bad_codes(sec, codes_at, *codec, codes, report);
      }
    }
    // Valid codes fill the positions the bitmap leaves free.
    Invalid here;
    here.type = types;
    here.value_size = value_size;
    here.values = values;
    here.index = local_invalid;
    normals.resize(static_cast<std::size_t>(m));
    const std::uint64_t first = next_chunk * info.chunk_normals;
    for (std::size_t i = 0, j = 0, v = 0; i < normals.size(); ++i) {
      if (j < local_invalid.size() && local_invalid[j] == i) {
        normals[i] = {component_value(here, j, 0), component_value(here, j, 1), component_value(here, j, 2)};
        if (invalid) invalid->push_back(static_cast<std::size_t>(first + i));
        if (info.has_mesh) invalid_values.index.push_back(static_cast<std::size_t>(first + i));
        ++j;
      } else {
        normals[i] = decoded[v++];
      }
    }
    if (info.has_mesh) invalid_bytes.insert(invalid_bytes.end(), values.begin(), values.end());
    invalid_seen += ninv;
    ++next_chunk;
    if (next_chunk == chunks && invalid_seen != info.invalid_count)
      fail(0, "the chunks hold " + std::to_string(invalid_seen) + " invalid normals, the header says " +
                  std::to_string(info.invalid_count));
    // A reader that takes only the normals has still read a checked file.
    if (next_chunk == chunks && info.has_mesh) check_section_checksum(source, info.sections.back());
    return true;
  }

  // Version 3's codec, built once, its bounds checked against the file's.
  const VectorCodec& vector_codec() {
    if (vcodec) return *vcodec;
    const std::size_t block = kHeaderFixed + info.spec.method.size() + info.spec.base.size();
    if (info.spec.bits > options.max_bits)
      throw NpkError(9, "the codec needs " + std::to_string(info.spec.bits) + " direction bits, over the reader's limit of " +
                            std::to_string(options.max_bits));
    try {
      vcodec = std::make_unique<VectorCodec>(*info.vectors);
    } catch (const std::invalid_argument& e) {
      throw NpkError(block, std::string("the vector codec cannot be built: ") + e.what());
    }
    NpkReadOptions given = options;
    given.codec = &vcodec->direction();
    check_npk_bound(info, given);  // the direction bound, exactly as written
    info.bound_checked = true;
    const VectorBounds& want = vcodec->bounds();
    const VectorBounds& got = info.vector_bounds;
    // Bounds are computed with sin and asin, whose last bits can differ
    // between C libraries: equal within 1e-12 relative.
    const auto same = [](double a, double b) {
      return a == b || std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b));
    };
    const auto same_optional = [&](const std::optional<double>& a, const std::optional<double>& b) {
      return a.has_value() == b.has_value() && (!a || same(*a, *b));
    };
    const std::pair<bool, const char*> checks[] = {
        {same(want.max_angle, got.max_angle), "angle"},
        {same(want.max_abs_error, got.max_abs_error), "absolute error"},
        {same_optional(want.max_rel_magnitude, got.max_rel_magnitude), "relative magnitude"},
        {same_optional(want.max_rel_error, got.max_rel_error), "relative error"},
        {same_optional(want.max_abs_magnitude, got.max_abs_magnitude), "absolute magnitude"}};
    for (std::size_t i = 0; i < 5; ++i)
      if (!checks[i].first)
        throw NpkError(block + 28 + 8 * i, std::string("the stated ") + checks[i].second +
                                               " bound is not the certified bound of " + vcodec->name());
    return *vcodec;
  }

  std::optional<Mesh> mesh(std::span<const Float3> normals) {
    if (v1) return std::move(v1->mesh);
    if (!info.has_mesh) return std::nullopt;
    const std::uint64_t chunks = (info.normal_count + info.chunk_normals - 1) / info.chunk_normals;
    if (next_chunk != chunks) throw std::logic_error("NpkReader::mesh before the last chunk was read");
    if (normals.size() != info.normal_count)
      throw std::invalid_argument("NpkReader::mesh: " + std::to_string(normals.size()) + " normals for a file of " +
                                  std::to_string(info.normal_count));
    const NpkSection& sec = info.sections.back();
    if (chunks == 0) check_section_checksum(source, sec);  // else checked after the last chunk
    std::vector<std::byte> raw = read_bytes(source, sec.offset + kSectionHeader, sec.stored_bytes);
    if (sec.zstd) raw = zstd_decompress(raw, sec.raw_bytes, sec.offset + kSectionHeader, "section MESH");
    invalid_values.values = invalid_bytes;
    return decode_mesh(info, normals, sec, raw, info.invalid_count ? &invalid_values : nullptr);
  }

  const NpkSource& source;
  NpkReadOptions options;
  NpkInfo info;
  std::unique_ptr<Codec> built;
  const Codec* codec = nullptr;
  // Version 1: the decoded file.
  std::vector<std::byte> whole;
  std::optional<NpkContent> v1;
  bool v1_given = false;
  // Version 2.
  std::uint64_t next_chunk = 0, invalid_seen = 0;
  bool types_seen = false;
  std::vector<std::byte> stored, unpacked;
  std::vector<std::uint32_t> codes;
  std::vector<Float3> decoded;
  // Version 3.
  std::unique_ptr<VectorCodec> vcodec;
  std::vector<std::uint64_t> vector_codes;
  std::vector<std::size_t> local_invalid;
  Invalid invalid_values;  // for the mesh: every invalid normal's original value
  std::vector<std::byte> invalid_bytes;
};

}  // namespace npk_detail

NpkReader::NpkReader(const NpkSource& source, const NpkReadOptions& options)
    : impl_(std::make_unique<npk_detail::StreamReader>(source, options)) {}
NpkReader::~NpkReader() = default;
const NpkInfo& NpkReader::info() const { return impl_->info; }
const Codec& NpkReader::codec() const {
  if (impl_->info.vectors) return impl_->vector_codec().direction();
  if (!impl_->codec) {  // built when first needed (a file without codes may never need it)
    impl_->codec = npk_detail::file_codec(impl_->info, impl_->options, impl_->built);
    if (!impl_->codec) {
      impl_->built = npk_detail::build_file_codec(impl_->info);
      impl_->codec = impl_->built.get();
    }
  }
  return *impl_->codec;
}
const VectorCodec* NpkReader::vector_codec() const {
  return impl_->info.vectors ? &impl_->vector_codec() : nullptr;
}
bool NpkReader::next(std::vector<Float3>& normals, std::vector<std::size_t>* invalid) {
  return impl_->next(normals, invalid);
}
std::optional<Mesh> NpkReader::mesh(std::span<const Float3> normals) { return impl_->mesh(normals); }

NpkInfo inspect_npk(const NpkSource& source, const NpkReadOptions& options) {
  if (!npk_detail::is_version2(source)) {
    const std::vector<std::byte> whole = npk_detail::read_bytes(source, 0, source.size());
    return npk_detail::parse(whole, options).info;
  }
  NpkInfo info = npk_detail::parse_v2(source, options);
  for (const NpkSection& s : info.sections) npk_detail::check_section_checksum(source, s);
  return info;
}

}  // namespace normpack
