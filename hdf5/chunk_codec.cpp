// The HDF5 filter's chunk layout (docs/hdf5.md, "The chunk"): a 32-byte
// header, the codec's name, in vector mode the magnitude quantizer's
// parameters, the vectors kept raw, the other vectors' codes packed at
// `bits` bits each, and an XXH3-64 checksum of everything before it.
#include "chunk_codec.hpp"

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <vector>
#include <mutex>

#include <normpack/container.hpp>  // xxh3_64

namespace normpack::h5 {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the chunk layout is little-endian and the filter accepts native-order data only");

constexpr char kMagic[4] = {'N', 'P', 'H', '5'};
constexpr std::uint8_t kChunkVersion = 1;

void put_u64(std::byte* p, std::uint64_t v) { std::memcpy(p, &v, 8); }
std::uint64_t get_u64(const std::byte* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
double get_f64(const std::byte* p) { return std::bit_cast<double>(get_u64(p)); }

std::uint64_t ceil_div(std::uint64_t a, std::uint64_t b) { return a / b + (a % b != 0); }

// "method:base:bits" or "method:bits" to a spec; nullopt when malformed.
std::optional<CodecSpec> parse_name(const std::string& name) {
  const std::size_t first = name.find(':'), last = name.rfind(':');
  if (first == std::string::npos || first == 0) return std::nullopt;
  unsigned bits = 0;
  const char* b = name.data() + last + 1;
  const char* e = name.data() + name.size();
  const auto res = std::from_chars(b, e, bits);
  if (b == e || res.ec != std::errc() || res.ptr != e || bits < 1 || bits > 32) return std::nullopt;
  CodecSpec spec{name.substr(0, first), first == last ? std::string() : name.substr(first + 1, last - first - 1),
                 bits};
  if (first != last && spec.base.empty()) return std::nullopt;
  return spec;
}

bool all_zero_bytes(const std::byte* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (p[i] != std::byte{0}) return false;
  return true;
}

Vec3 load_vec(const std::byte* p, unsigned elem_size) {
  if (elem_size == 4) {
    float f[3];
    std::memcpy(f, p, 12);
    return {f[0], f[1], f[2]};
  }
  double d[3];
  std::memcpy(d, p, 24);
  return {d[0], d[1], d[2]};
}

// The parts of a chunk both modes share: the header, the name and extension
// (vector mode's quantizer), the raw vectors (raw[i]) with the all-zero ones
// marked rather than stored, the codes of the others, the checksum.
std::vector<std::byte> assemble(std::uint8_t mode, unsigned elem_size, const std::string& name,
                                std::span<const std::byte> extension, const std::byte* in, std::size_t count,
                                const std::vector<bool>& raw, std::span<const std::uint64_t> codes, unsigned bits) {
  if (name.empty() || name.size() > 255) throw std::invalid_argument("normpack chunk: codec name too long: " + name);
  if (bits < 1 || bits > 56) throw std::invalid_argument("normpack chunk: " + std::to_string(bits) + " bits a code");
  const std::size_t vec_bytes = 3 * std::size_t{elem_size};
  std::uint64_t invalid = 0, zeros = 0;
  for (std::size_t i = 0; i < count && !raw.empty(); ++i)
    if (raw[i]) ++invalid, zeros += all_zero_bytes(in + i * vec_bytes, vec_bytes);
  const std::uint64_t valid = count - invalid;
  const std::size_t raw_bytes =
      invalid > 0 ? ceil_div(count, 8) + ceil_div(invalid, 8) + (invalid - zeros) * vec_bytes : 0;
  const std::size_t code_bytes = ceil_div(valid * bits, 8);
  std::vector<std::byte> out(kChunkHeaderBytes + name.size() + extension.size() + raw_bytes + code_bytes +
                             kChunkChecksumBytes);
  std::byte* p = out.data();
  std::memcpy(p, kMagic, 4);
  p[4] = std::byte{kChunkVersion};
  p[5] = std::byte{mode};
  p[6] = std::byte(elem_size);
  p[7] = std::byte(name.size());
  put_u64(p + 8, count);
  put_u64(p + 16, invalid);
  put_u64(p + 24, zeros);
  std::memcpy(p + kChunkHeaderBytes, name.data(), name.size());
  p += kChunkHeaderBytes + name.size();
  if (!extension.empty()) std::memcpy(p, extension.data(), extension.size());
  p += extension.size();

  if (invalid > 0) {
    std::byte* bitmap = p;
    std::byte* zero_map = p + ceil_div(count, 8);
    std::byte* raw_out = zero_map + ceil_div(invalid, 8);
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < count; ++i) {
      if (!raw[i]) continue;
      bitmap[i / 8] |= std::byte(1u << (i % 8));
      const std::byte* v = in + i * vec_bytes;
      if (all_zero_bytes(v, vec_bytes)) {
        zero_map[seen / 8] |= std::byte(1u << (seen % 8));
      } else {
        std::memcpy(raw_out, v, vec_bytes);
        raw_out += vec_bytes;
      }
      ++seen;
    }
    p += raw_bytes;
  }

  // The codes of the coded vectors, in order, least significant bit first,
  // each `bits` wide (at most 56, so that a 64-bit accumulator holds them),
  // the last byte's unused high bits 0.
  std::uint64_t acc = 0;
  unsigned held = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (!raw.empty() && raw[i]) continue;
    acc |= codes[i] << held;
    held += bits;
    while (held >= 8) {
      *p++ = std::byte(acc & 0xff);
      acc >>= 8;
      held -= 8;
    }
  }
  if (held > 0) *p++ = std::byte(acc & 0xff);

  const std::size_t body = out.size() - kChunkChecksumBytes;
  put_u64(out.data() + body, xxh3_64(std::span<const std::byte>(out.data(), body)));
  return out;
}

// Vector mode's extension after the name: scale, magnitude bits, 6 zero
// bytes, then lo, hi and the bins' step as doubles.
constexpr std::size_t kVectorExtensionBytes = 32;

std::array<std::byte, kVectorExtensionBytes> vector_extension(const VectorCodecSpec& s) {
  std::array<std::byte, kVectorExtensionBytes> e{};
  e[0] = std::byte(static_cast<std::uint8_t>(s.scale));
  e[1] = std::byte(s.magnitude_bits);
  put_u64(e.data() + 8, std::bit_cast<std::uint64_t>(s.min_magnitude));
  put_u64(e.data() + 16, std::bit_cast<std::uint64_t>(s.max_magnitude));
  put_u64(e.data() + 24, std::bit_cast<std::uint64_t>(s.magnitude_step));
  return e;
}

// Where the raw section and the codes start, after checking the bitmaps.
struct Sections {
  const std::byte* bitmap = nullptr;
  const std::byte* zero_map = nullptr;
  const std::byte* raw = nullptr;
  std::vector<std::uint64_t> codes;  // of the coded vectors, in order
};

Sections read_sections(std::span<const std::byte> chunk, const ChunkInfo& info, unsigned bits) {
  const auto fail = [](const std::string& why) { return ChunkError("normpack chunk: " + why); };
  const std::size_t count = info.count;
  const std::size_t vec_bytes = 3 * std::size_t{info.elem_size};
  const std::byte* p = chunk.data() + kChunkHeaderBytes + info.codec_name.size() +
                       (info.mode == kChunkModeVector ? kVectorExtensionBytes : 0);
  Sections s;
  s.bitmap = p;
  s.zero_map = p + ceil_div(count, 8);
  s.raw = s.zero_map + ceil_div(info.invalid, 8);
  // A bitmap of `n` bits: how many are set, refusing set padding bits.
  const auto marked = [&](const std::byte* map, std::uint64_t n, const char* what) {
    std::uint64_t set = 0;
    for (std::size_t i = 0; i < ceil_div(n, 8); ++i) set += std::popcount(std::to_integer<unsigned>(map[i]));
    if (n % 8 != 0 && (std::to_integer<unsigned>(map[n / 8]) >> (n % 8)) != 0)
      throw fail(std::string(what) + " padding bits set");
    return set;
  };
  if (info.invalid > 0) {
    if (const auto m = marked(s.bitmap, count, "raw-vector bitmap"); m != info.invalid)
      throw fail("raw-vector bitmap marks " + std::to_string(m) + " vectors, header says " +
                 std::to_string(info.invalid));
    if (const auto m = marked(s.zero_map, info.invalid, "zero bitmap"); m != info.zeros)
      throw fail("zero bitmap marks " + std::to_string(m) + " vectors, header says " + std::to_string(info.zeros));
    p = s.raw + (info.invalid - info.zeros) * vec_bytes;
  }
  const std::size_t valid = count - info.invalid;
  s.codes.resize(valid);
  const std::uint64_t mask = bits == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
  std::uint64_t acc = 0;
  unsigned held = 0;
  for (std::size_t i = 0; i < valid; ++i) {
    while (held < bits) {
      acc |= std::uint64_t{std::to_integer<unsigned>(*p++)} << held;
      held += 8;
    }
    s.codes[i] = acc & mask;
    acc = bits == 64 ? 0 : acc >> bits;
    held -= bits;
  }
  if (acc != 0) throw fail("padding bits after the last code set");
  return s;
}

// Writes every vector of the chunk: the raw ones from the chunk, the coded
// ones from dirs (float; widened for float64 datasets).
void scatter(const Sections& s, const ChunkInfo& info, std::span<const Float3> dirs, std::span<std::byte> out) {
  const std::size_t vec_bytes = 3 * std::size_t{info.elem_size};
  const std::byte* raw = s.raw;
  std::size_t next = 0, nth_raw = 0;
  for (std::size_t i = 0; i < info.count; ++i) {
    std::byte* dst = out.data() + i * vec_bytes;
    if (info.invalid > 0 && (std::to_integer<unsigned>(s.bitmap[i / 8]) >> (i % 8) & 1u)) {
      const std::size_t k = nth_raw++;
      if (std::to_integer<unsigned>(s.zero_map[k / 8]) >> (k % 8) & 1u) {
        std::memset(dst, 0, vec_bytes);
      } else {
        std::memcpy(dst, raw, vec_bytes);
        raw += vec_bytes;
      }
      continue;
    }
    const Float3 f = dirs[next++];
    if (info.elem_size == 4) {
      std::memcpy(dst, &f, 12);
    } else {
      const double d[3] = {f.x, f.y, f.z};
      std::memcpy(dst, d, 24);
    }
  }
}

}  // namespace

std::vector<std::byte> encode_chunk(const Codec& codec, const void* data, std::size_t count,
                                    unsigned elem_size) {
  if (elem_size != 4 && elem_size != 8)
    throw std::invalid_argument("normpack chunk: element size " + std::to_string(elem_size) +
                                " bytes; only float32 (4) and float64 (8) are coded");
  const auto* in = static_cast<const std::byte*>(data);
  const std::size_t vec_bytes = 3 * std::size_t{elem_size};
  std::vector<std::uint32_t> codes32(count);
  std::uint64_t invalid = 0;
  if (elem_size == 4) {
    invalid = codec.encode(StridedFloat3{in, vec_bytes, count}, codes32).invalid_count;
  } else {
    // Each double vector through the one-vector call, which normalises in
    // double: rounding to float first would move the direction before the
    // codec sees it, outside its certified bound.
    for (std::size_t i = 0; i < count; ++i) {
      const auto c = codec.encode(load_vec(in + i * vec_bytes, 8));
      codes32[i] = c.value_or(0);
      invalid += !c.has_value();
    }
  }
  // The vectors without a direction, by the codec's own criterion (code 0
  // and counted in its report), so that the raw copies are exactly those.
  std::vector<bool> raw;
  if (invalid > 0) {
    raw.resize(count);
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < count; ++i)
      seen += raw[i] = !unit_direction(load_vec(in + i * vec_bytes, elem_size)).has_value();
    if (seen != invalid) throw std::logic_error("normpack chunk: the codec's invalid count differs from the raw copies'");
  }
  const std::vector<std::uint64_t> codes(codes32.begin(), codes32.end());
  return assemble(kChunkModeUnit, elem_size, codec.name(), {}, in, count, raw, codes, codec.bits());
}

std::vector<std::byte> encode_vector_chunk(const VectorCodec& codec, const void* data, std::size_t count) {
  const auto* in = static_cast<const std::byte*>(data);
  std::vector<Float3> vecs(count);
  if (count > 0) std::memcpy(vecs.data(), in, count * 12);
  std::vector<std::uint64_t> codes(count);
  const VectorEncodeReport report = codec.encode(vecs, codes);
  // Code 0 is the zero vector's, and what NaN, infinite and out-of-range
  // vectors get: those, and zeros with a sign bit set, are kept raw.
  std::vector<bool> raw;
  for (std::size_t i = 0; i < count; ++i) {
    if (codes[i] != 0 || all_zero_bytes(in + i * 12, 12)) continue;
    if (raw.empty()) raw.resize(count);
    raw[i] = true;
  }
  (void)report;
  const auto ext = vector_extension(codec.spec());
  return assemble(kChunkModeVector, 4, codec.direction().name(), ext, in, count, raw, codes, codec.bits());
}

ChunkInfo inspect_chunk(std::span<const std::byte> chunk) {
  const auto fail = [](const std::string& why) { return ChunkError("normpack chunk: " + why); };
  const std::size_t size = chunk.size();
  if (size < kChunkHeaderBytes + 1 + kChunkChecksumBytes)
    throw fail("truncated: " + std::to_string(size) + " bytes, less than a header");
  const std::byte* p = chunk.data();
  if (std::memcmp(p, kMagic, 4) != 0) throw fail("bad magic at offset 0 (not a normpack chunk)");
  if (p[4] != std::byte{kChunkVersion})
    throw fail("unsupported chunk version " + std::to_string(unsigned(p[4])) + " at offset 4 (this reader knows 1)");
  ChunkInfo info;
  info.mode = unsigned(p[5]);
  if (info.mode != kChunkModeUnit && info.mode != kChunkModeVector)
    throw fail("unsupported mode " + std::to_string(info.mode) + " at offset 5 (this reader knows 0 and 1)");
  info.elem_size = unsigned(p[6]);
  if (info.elem_size != 4 && (info.elem_size != 8 || info.mode == kChunkModeVector))
    throw fail("element size " + std::to_string(info.elem_size) + " at offset 6 (want 4, or 8 in unit mode)");
  const std::size_t name_len = std::size_t(p[7]);
  if (name_len == 0) throw fail("empty codec name at offset 7");
  const std::size_t ext = info.mode == kChunkModeVector ? kVectorExtensionBytes : 0;
  if (size < kChunkHeaderBytes + name_len + ext + kChunkChecksumBytes)
    throw fail("truncated: " + std::to_string(size) + " bytes, less than the header and codec name");
  const std::size_t body = size - kChunkChecksumBytes;
  if (get_u64(p + body) != xxh3_64(chunk.first(body)))
    throw fail("checksum mismatch (the chunk is corrupt or truncated)");
  info.count = get_u64(p + 8);
  info.invalid = get_u64(p + 16);
  info.zeros = get_u64(p + 24);
  info.codec_name.assign(reinterpret_cast<const char*>(p + kChunkHeaderBytes), name_len);
  const auto spec = parse_name(info.codec_name);
  if (!spec) throw fail("malformed codec name '" + info.codec_name + "'");
  unsigned bits = spec->bits;
  if (info.mode == kChunkModeVector) {
    const std::byte* e = p + kChunkHeaderBytes + name_len;
    VectorCodecSpec& v = info.vector_spec;
    v.direction = *spec;
    const unsigned scale = std::to_integer<unsigned>(e[0]);
    v.magnitude_bits = std::to_integer<unsigned>(e[1]);
    if (scale != 1 && scale != 2) throw fail("magnitude scale " + std::to_string(scale) + " (want 1 log, 2 linear)");
    v.scale = static_cast<MagnitudeScale>(scale);
    if (v.magnitude_bits < 1 || v.magnitude_bits > kMaxMagnitudeBits)
      throw fail("magnitude bits " + std::to_string(v.magnitude_bits));
    if (!all_zero_bytes(e + 2, 6)) throw fail("reserved bytes of the vector extension set");
    v.min_magnitude = get_f64(e + 8);
    v.max_magnitude = get_f64(e + 16);
    v.magnitude_step = get_f64(e + 24);
    if (!std::isfinite(v.min_magnitude) || !std::isfinite(v.max_magnitude) || !std::isfinite(v.magnitude_step))
      throw fail("a magnitude range or step that is not finite");
    bits += v.magnitude_bits;
  }
  if (info.count > kMaxChunkVectors) throw fail("vector count " + std::to_string(info.count) + " too large");
  if (info.invalid > info.count)
    throw fail("raw count " + std::to_string(info.invalid) + " above the vector count " + std::to_string(info.count));
  if (info.zeros > info.invalid)
    throw fail("zero count " + std::to_string(info.zeros) + " above the raw count " + std::to_string(info.invalid));
  const std::uint64_t vec_bytes = 3 * std::uint64_t{info.elem_size};
  const std::uint64_t expected =
      kChunkHeaderBytes + name_len + ext +
      (info.invalid > 0 ? ceil_div(info.count, 8) + ceil_div(info.invalid, 8) + (info.invalid - info.zeros) * vec_bytes
                        : 0) +
      ceil_div((info.count - info.invalid) * bits, 8) + kChunkChecksumBytes;
  if (expected != size)
    throw fail("size " + std::to_string(size) + " bytes, but its header describes " + std::to_string(expected));
  return info;
}

void decode_chunk(std::span<const std::byte> chunk, const ChunkInfo& info, const Codec& codec,
                  std::span<std::byte> out) {
  const auto fail = [](const std::string& why) { return ChunkError("normpack chunk: " + why); };
  if (info.mode != kChunkModeUnit) throw fail("a vector-mode chunk given to the unit decoder");
  if (codec.name() != info.codec_name) throw fail("codec " + codec.name() + " given for a chunk of " + info.codec_name);
  const std::size_t vec_bytes = 3 * std::size_t{info.elem_size};
  if (out.size() != info.count * vec_bytes)
    throw fail("output of " + std::to_string(out.size()) + " bytes for " + std::to_string(info.count) + " vectors");
  const Sections s = read_sections(chunk, info, codec.bits());
  const std::vector<std::uint32_t> codes(s.codes.begin(), s.codes.end());
  DecodeReport report;
  if (info.elem_size == 4 && info.invalid == 0) {
    report = codec.decode(codes, MutableStridedFloat3{out.data(), vec_bytes, info.count});
  } else {
    std::vector<Float3> dirs(codes.size());
    report = codec.decode(codes, dirs);
    if (report.ok()) scatter(s, info, dirs, out);
  }
  if (!report.ok())
    throw fail(std::to_string(report.invalid_count) + " codes " + info.codec_name + " cannot produce (first at code " +
               std::to_string(report.first_invalid) + ")");
}

void decode_vector_chunk(std::span<const std::byte> chunk, const ChunkInfo& info, const VectorCodec& codec,
                         std::span<std::byte> out) {
  const auto fail = [](const std::string& why) { return ChunkError("normpack chunk: " + why); };
  if (info.mode != kChunkModeVector) throw fail("a unit-mode chunk given to the vector decoder");
  if (codec.direction().name() != info.codec_name || codec.magnitude_bits() != info.vector_spec.magnitude_bits)
    throw fail("vector codec " + codec.name() + " given for a chunk of " + info.vector_spec.name());
  if (out.size() != info.count * 12)
    throw fail("output of " + std::to_string(out.size()) + " bytes for " + std::to_string(info.count) + " vectors");
  const Sections s = read_sections(chunk, info, codec.bits());
  std::vector<Float3> vecs(s.codes.size());
  const DecodeReport report = codec.decode(s.codes, vecs);
  if (!report.ok())
    throw fail(std::to_string(report.invalid_count) + " codes " + codec.name() + " cannot produce (first at code " +
               std::to_string(report.first_invalid) + ")");
  scatter(s, info, vecs, out);
}

// The caches are never destroyed: HDF5 closes a file left open at exit()
// from its own exit handler, which runs after function-local statics are
// gone, and that close flushes chunks through this filter. They are bounded
// (kCachedCodecs each, the oldest entry dropped): a file naming many codecs
// must not pin them all (a chunk being decoded keeps its own shared_ptr).
constexpr std::size_t kCachedCodecs = 8;

template <class Map>
void make_room(Map& cache, std::vector<typename Map::key_type>& order) {
  while (cache.size() >= kCachedCodecs && !order.empty()) {
    cache.erase(order.front());
    order.erase(order.begin());
  }
}

std::shared_ptr<const Codec> codec_for(const std::string& name, unsigned max_bits) {
  static auto* mutex = new std::mutex;
  static auto* cache = new std::map<std::string, std::shared_ptr<const Codec>>;
  static auto* order = new std::vector<std::string>;
  const auto spec = parse_name(name);
  if (!spec) throw ChunkError("normpack: malformed codec name '" + name + "' (want METHOD:BASE:BITS or METHOD:BITS)");
  if (spec->bits > max_bits)
    throw ChunkError("normpack: codec " + name + " has " + std::to_string(spec->bits) + " bits, above the limit of " +
                     std::to_string(max_bits));
  std::lock_guard lock(*mutex);
  if (auto it = cache->find(name); it != cache->end()) return it->second;
  std::shared_ptr<const Codec> codec;
  try {
    codec = make_codec(*spec);
  } catch (const std::invalid_argument& e) {
    throw ChunkError(std::string("normpack: codec '") + name + "': " + e.what());
  }
  // A name that builds a codec of another name (a base given to a method
  // without one) is refused: the chunk names its codec exactly.
  if (codec->name() != name) throw ChunkError("normpack: codec name '" + name + "' is not canonical (" + codec->name() + ")");
  make_room(*cache, *order);
  cache->emplace(name, codec);
  order->push_back(name);
  return codec;
}

std::shared_ptr<const VectorCodec> vector_codec_for(const VectorCodecSpec& spec, unsigned max_bits) {
  static auto* mutex = new std::mutex;
  static auto* cache = new std::map<std::string, std::shared_ptr<const VectorCodec>>;
  static auto* order = new std::vector<std::string>;
  if (spec.direction.bits > max_bits)
    throw ChunkError("normpack: direction codec " + spec.direction.name() + " above the limit of " +
                     std::to_string(max_bits) + " bits");
  // The step is part of the key: bins are rebuilt from the stored step.
  const std::string key = spec.name() + "/" + std::to_string(std::bit_cast<std::uint64_t>(spec.magnitude_step));
  std::lock_guard lock(*mutex);
  if (auto it = cache->find(key); it != cache->end()) return it->second;
  std::shared_ptr<const VectorCodec> codec;
  try {
    codec = std::make_shared<const VectorCodec>(spec);
  } catch (const std::invalid_argument& e) {
    throw ChunkError(std::string("normpack: vector codec '") + spec.name() + "': " + e.what());
  }
  if (codec->direction().name() != spec.direction.name())
    throw ChunkError("normpack: codec name '" + spec.direction.name() + "' is not canonical");
  make_room(*cache, *order);
  cache->emplace(key, codec);
  order->push_back(key);
  return codec;
}

}  // namespace normpack::h5
