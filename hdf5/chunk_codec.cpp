// The HDF5 filter's chunk layout (docs/hdf5.md, "The chunk"): a 32-byte
// header, the codec's name, the vectors without a direction kept raw, the
// other vectors' codes packed at `bits` bits each, and an XXH3-64 checksum.
#include "chunk_codec.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>

#include <normpack/container.hpp>  // xxh3_64

namespace normpack::h5 {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the chunk layout is little-endian and the filter accepts native-order data only");

constexpr char kMagic[4] = {'N', 'P', 'H', '5'};
constexpr std::uint8_t kChunkVersion = 1;
constexpr std::uint8_t kModeUnit = 0;

void put_u64(std::byte* p, std::uint64_t v) { std::memcpy(p, &v, 8); }
std::uint64_t get_u64(const std::byte* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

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

// Whether vector i has no direction: the codec's own criterion (code 0 and
// counted in the EncodeReport), so that the raw copies are exactly those.
bool no_direction(Vec3 v) { return !unit_direction(v).has_value(); }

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

}  // namespace

std::vector<std::byte> encode_chunk(const Codec& codec, const void* data, std::size_t count,
                                    unsigned elem_size) {
  if (elem_size != 4 && elem_size != 8)
    throw std::invalid_argument("normpack chunk: element size " + std::to_string(elem_size) +
                                " bytes; only float32 (4) and float64 (8) are coded");
  const std::string name = codec.name();
  if (name.empty() || name.size() > 255) throw std::invalid_argument("normpack chunk: codec name too long: " + name);
  const auto* in = static_cast<const std::byte*>(data);
  const std::size_t vec_bytes = 3 * std::size_t{elem_size};
  const unsigned bits = codec.bits();

  std::vector<std::uint32_t> codes(count);
  std::uint64_t invalid = 0;
  if (elem_size == 4) {
    invalid = codec.encode(StridedFloat3{in, vec_bytes, count}, codes).invalid_count;
  } else {
    // Each double vector through the one-vector call, which normalises in
    // double: rounding to float first would move the direction before the
    // codec sees it, outside its certified bound.
    for (std::size_t i = 0; i < count; ++i) {
      const auto c = codec.encode(load_vec(in + i * vec_bytes, 8));
      codes[i] = c.value_or(0);
      invalid += !c.has_value();
    }
  }

  // Which invalid vectors are all zero bytes: marked in a second bitmap, not
  // stored.
  std::vector<bool> is_invalid;
  std::uint64_t zeros = 0;
  if (invalid > 0) {
    is_invalid.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      const std::byte* v = in + i * vec_bytes;
      if (!no_direction(load_vec(v, elem_size))) continue;
      is_invalid[i] = true;
      zeros += all_zero_bytes(v, vec_bytes);
    }
  }
  const std::uint64_t valid = count - invalid;
  const std::size_t raw_bytes =
      invalid > 0 ? ceil_div(count, 8) + ceil_div(invalid, 8) + (invalid - zeros) * vec_bytes : 0;
  const std::size_t code_bytes = ceil_div(valid * bits, 8);
  std::vector<std::byte> out(kChunkHeaderBytes + name.size() + raw_bytes + code_bytes + kChunkChecksumBytes);
  std::byte* p = out.data();
  std::memcpy(p, kMagic, 4);
  p[4] = std::byte{kChunkVersion};
  p[5] = std::byte{kModeUnit};
  p[6] = std::byte(elem_size);
  p[7] = std::byte(name.size());
  put_u64(p + 8, count);
  put_u64(p + 16, invalid);
  put_u64(p + 24, zeros);
  std::memcpy(p + kChunkHeaderBytes, name.data(), name.size());
  p += kChunkHeaderBytes + name.size();

  if (invalid > 0) {
    std::byte* bitmap = p;
    std::byte* zero_map = p + ceil_div(count, 8);
    std::byte* raw = zero_map + ceil_div(invalid, 8);
    std::uint64_t seen = 0;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < count; ++i) {
      if (!is_invalid[i]) {
        codes[kept++] = codes[i];
        continue;
      }
      bitmap[i / 8] |= std::byte(1u << (i % 8));
      const std::byte* v = in + i * vec_bytes;
      if (all_zero_bytes(v, vec_bytes)) {
        zero_map[seen / 8] |= std::byte(1u << (seen % 8));
      } else {
        std::memcpy(raw, v, vec_bytes);
        raw += vec_bytes;
      }
      ++seen;
    }
    if (seen != invalid) throw std::logic_error("normpack chunk: the codec's invalid count differs from the raw copies'");
    p += raw_bytes;
  }

  // Codes least significant bit first, each `bits` wide, the last byte's
  // unused high bits 0.
  std::uint64_t acc = 0;
  unsigned held = 0;
  for (std::uint64_t i = 0; i < valid; ++i) {
    acc |= std::uint64_t{codes[i]} << held;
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

ChunkInfo inspect_chunk(std::span<const std::byte> chunk) {
  const auto fail = [](const std::string& why) { return ChunkError("normpack chunk: " + why); };
  const std::size_t size = chunk.size();
  if (size < kChunkHeaderBytes + 1 + kChunkChecksumBytes)
    throw fail("truncated: " + std::to_string(size) + " bytes, less than a header");
  const std::byte* p = chunk.data();
  if (std::memcmp(p, kMagic, 4) != 0) throw fail("bad magic at offset 0 (not a normpack chunk)");
  if (p[4] != std::byte{kChunkVersion})
    throw fail("unsupported chunk version " + std::to_string(unsigned(p[4])) + " at offset 4 (this reader knows 1)");
  if (p[5] != std::byte{kModeUnit})
    throw fail("unsupported mode " + std::to_string(unsigned(p[5])) + " at offset 5 (this reader knows 0, unit normals)");
  ChunkInfo info;
  info.elem_size = unsigned(p[6]);
  if (info.elem_size != 4 && info.elem_size != 8)
    throw fail("element size " + std::to_string(info.elem_size) + " at offset 6 (want 4 or 8)");
  const std::size_t name_len = std::size_t(p[7]);
  if (name_len == 0) throw fail("empty codec name at offset 7");
  if (size < kChunkHeaderBytes + name_len + kChunkChecksumBytes)
    throw fail("truncated: " + std::to_string(size) + " bytes, less than the header and codec name");
  const std::size_t body = size - kChunkChecksumBytes;
  const std::uint64_t stored = get_u64(p + body);
  const std::uint64_t computed = xxh3_64(chunk.first(body));
  if (stored != computed) throw fail("checksum mismatch (the chunk is corrupt or truncated)");
  info.count = get_u64(p + 8);
  info.invalid = get_u64(p + 16);
  info.zeros = get_u64(p + 24);
  info.codec_name.assign(reinterpret_cast<const char*>(p + kChunkHeaderBytes), name_len);
  const auto spec = parse_name(info.codec_name);
  if (!spec) throw fail("malformed codec name '" + info.codec_name + "'");
  if (info.count > ChunkLimits{}.max_count) throw fail("vector count " + std::to_string(info.count) + " too large");
  if (info.invalid > info.count)
    throw fail("invalid count " + std::to_string(info.invalid) + " above the vector count " + std::to_string(info.count));
  if (info.zeros > info.invalid)
    throw fail("zero count " + std::to_string(info.zeros) + " above the invalid count " + std::to_string(info.invalid));
  const std::uint64_t vec_bytes = 3 * std::uint64_t{info.elem_size};
  const std::uint64_t expected = kChunkHeaderBytes + name_len +
                                 (info.invalid > 0 ? ceil_div(info.count, 8) + ceil_div(info.invalid, 8) +
                                                         (info.invalid - info.zeros) * vec_bytes
                                                   : 0) +
                                 ceil_div((info.count - info.invalid) * spec->bits, 8) + kChunkChecksumBytes;
  if (expected != size)
    throw fail("size " + std::to_string(size) + " bytes, but its header describes " + std::to_string(expected));
  return info;
}

void decode_chunk(std::span<const std::byte> chunk, const ChunkInfo& info, const Codec& codec,
                  std::span<std::byte> out) {
  const auto fail = [](const std::string& why) { return ChunkError("normpack chunk: " + why); };
  if (codec.name() != info.codec_name)
    throw fail("codec " + codec.name() + " given for a chunk of " + info.codec_name);
  const std::size_t vec_bytes = 3 * std::size_t{info.elem_size};
  if (out.size() != info.count * vec_bytes)
    throw fail("output of " + std::to_string(out.size()) + " bytes for " + std::to_string(info.count) + " vectors");
  const std::size_t count = info.count;
  const std::size_t valid = count - info.invalid;
  const unsigned bits = codec.bits();
  const std::byte* p = chunk.data() + kChunkHeaderBytes + info.codec_name.size();
  const std::byte* bitmap = p;
  const std::byte* zero_map = p + ceil_div(count, 8);
  const std::byte* raw = zero_map + ceil_div(info.invalid, 8);
  // A bitmap of `bits` bits: how many are set, refusing set padding bits.
  const auto marked = [&](const std::byte* map, std::uint64_t bits, const char* what) {
    std::uint64_t set = 0;
    for (std::size_t i = 0; i < ceil_div(bits, 8); ++i) set += std::popcount(std::to_integer<unsigned>(map[i]));
    if (bits % 8 != 0 && (std::to_integer<unsigned>(map[bits / 8]) >> (bits % 8)) != 0)
      throw fail(std::string(what) + " padding bits set");
    return set;
  };
  if (info.invalid > 0) {
    if (const auto m = marked(bitmap, count, "invalid bitmap"); m != info.invalid)
      throw fail("invalid bitmap marks " + std::to_string(m) + " vectors, header says " + std::to_string(info.invalid));
    if (const auto m = marked(zero_map, info.invalid, "zero bitmap"); m != info.zeros)
      throw fail("zero bitmap marks " + std::to_string(m) + " vectors, header says " + std::to_string(info.zeros));
    p = raw + (info.invalid - info.zeros) * vec_bytes;
  }

  std::vector<std::uint32_t> codes(valid);
  const std::uint64_t mask = bits == 32 ? 0xffffffffu : (std::uint64_t{1} << bits) - 1;
  std::uint64_t acc = 0;
  unsigned held = 0;
  for (std::size_t i = 0; i < valid; ++i) {
    while (held < bits) {
      acc |= std::uint64_t{std::to_integer<unsigned>(*p++)} << held;
      held += 8;
    }
    codes[i] = std::uint32_t(acc & mask);
    acc >>= bits;
    held -= bits;
  }
  if (acc != 0) throw fail("padding bits after the last code set");

  DecodeReport report;
  if (info.elem_size == 4 && info.invalid == 0) {
    report = codec.decode(codes, MutableStridedFloat3{out.data(), vec_bytes, count});
  } else {
    std::vector<Float3> dirs(valid);
    report = codec.decode(codes, dirs);
    std::size_t next = 0, nth_invalid = 0;
    for (std::size_t i = 0; i < count; ++i) {
      std::byte* dst = out.data() + i * vec_bytes;
      if (info.invalid > 0 && (std::to_integer<unsigned>(bitmap[i / 8]) >> (i % 8) & 1u)) {
        const std::size_t k = nth_invalid++;
        if (std::to_integer<unsigned>(zero_map[k / 8]) >> (k % 8) & 1u) {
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
  if (!report.ok())
    throw fail(std::to_string(report.invalid_count) + " codes " + info.codec_name + " cannot produce (first at code " +
               std::to_string(report.first_invalid) + ")");
}

std::shared_ptr<const Codec> codec_for(const std::string& name, unsigned max_bits) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const Codec>> cache;
  const auto spec = parse_name(name);
  if (!spec) throw ChunkError("normpack: malformed codec name '" + name + "' (want METHOD:BASE:BITS or METHOD:BITS)");
  if (spec->bits > max_bits)
    throw ChunkError("normpack: codec " + name + " has " + std::to_string(spec->bits) + " bits, above the limit of " +
                     std::to_string(max_bits));
  std::lock_guard lock(mutex);
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  std::shared_ptr<const Codec> codec;
  try {
    codec = make_codec(*spec);
  } catch (const std::invalid_argument& e) {
    throw ChunkError(std::string("normpack: codec '") + name + "': " + e.what());
  }
  // A name that builds a codec of another name (a base given to a method
  // without one) is refused: the chunk names its codec exactly.
  if (codec->name() != name) throw ChunkError("normpack: codec name '" + name + "' is not canonical (" + codec->name() + ")");
  cache.emplace(name, codec);
  return codec;
}

}  // namespace normpack::h5
