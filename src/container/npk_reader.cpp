// The .npk reader: checks everything before it allocates or decodes
// (docs/format.md). Safe on untrusted input.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>

#include "container/container_internal.hpp"
#include "normpack/frontier.hpp"
#include "normpack/research/frontier.hpp"
#include "normpack/research/catalogue.hpp"
#include "util/huge_pages.hpp"
#include "util/quote_token.hpp"

namespace normpack {
namespace {

using npk_detail::ByteReader;
using npk_detail::Invalid;
using npk_detail::is_float_type;
using npk_detail::raw_offset;
using npk_detail::where;

Invalid parse_invalid(const NpkInfo& info, const NpkSection& sec, std::span<const std::byte> raw) {
  Invalid inv;
  ByteReader r(raw, raw_offset(sec, 0), "section INVL");
  for (int k = 0; k < 3; ++k) {
    const std::uint8_t t = r.u8("component type");
    if (!is_float_type(t))
      throw NpkError(raw_offset(sec, k), "section INVL: component type " + std::to_string(t) +
                                             " is not float32 (6) or float64 (7)" + where(sec, k));
    inv.type[k] = static_cast<ScalarType>(t);
    inv.value_size += size_of(inv.type[k]);
  }
  const std::uint64_t nb = (info.normal_count + 7) / 8;
  const auto bitmap = r.take(nb, "bitmap");
  const std::uint64_t want = 3 + nb + inv.value_size * info.invalid_count;
  if (raw.size() != want)
    throw NpkError(raw_offset(sec, 0), "section INVL: " + std::to_string(raw.size()) + " bytes, not the " +
                                           std::to_string(want) + " that its bitmap and " +
                                           std::to_string(info.invalid_count) + " values need");
  inv.index.reserve(static_cast<std::size_t>(info.invalid_count));
  for (std::uint64_t i = 0; i < info.normal_count; ++i)
    if (static_cast<std::uint8_t>(bitmap[i / 8]) >> (i % 8) & 1u) {
      if (inv.index.size() == info.invalid_count)
        throw NpkError(raw_offset(sec, 3 + i / 8), "section INVL: the bitmap marks more than the " +
                                                       std::to_string(info.invalid_count) + " invalid normals stated" +
                                                       where(sec, 3 + i / 8));
      inv.index.push_back(static_cast<std::size_t>(i));
    }
  if (inv.index.size() != info.invalid_count)
    throw NpkError(raw_offset(sec, 3), "section INVL: the bitmap marks " + std::to_string(inv.index.size()) +
                                           " normals, the header says " + std::to_string(info.invalid_count) +
                                           " are invalid" + where(sec, 3));
  if (info.normal_count % 8 && static_cast<std::uint8_t>(bitmap[nb - 1]) >> (info.normal_count % 8))
    throw NpkError(raw_offset(sec, 3 + nb - 1), "section INVL: padding bits of the bitmap are not 0" +
                                                    where(sec, 3 + nb - 1));
  inv.values = r.take(inv.value_size * info.invalid_count, "values");
  return inv;
}

// Component k of invalid value j, as stored (little-endian) into p (host order).
void load_component(const Invalid& inv, std::size_t j, int k, std::byte* p) {
  std::size_t at = j * inv.value_size;
  for (int c = 0; c < k; ++c) at += size_of(inv.type[c]);
  const std::size_t s = size_of(inv.type[k]);
  std::memcpy(p, inv.values.data() + at, s);
  if constexpr (std::endian::native == std::endian::big) std::reverse(p, p + s);
}

// The compiled bound of spec, when a frontier table holds it.
std::optional<double> compiled_bound(const CodecSpec& spec) {
  for (const auto* rows : {&frontier_table(), &frontier_reference()})
    if (const FrontierEntry* e = find_frontier_row(*rows, spec)) return e->error_bound;
  return std::nullopt;
}

void check_max_bits(const NpkInfo& info, const NpkReadOptions& options) {
  if (info.spec.bits > options.max_bits)
    throw NpkError(9, std::to_string(info.spec.bits) + " bits is over this reader's limit of " +
                          std::to_string(options.max_bits));
}

std::unique_ptr<Codec> build_codec(const NpkInfo& info) {
  try {
    return make_codec(info.spec);
  } catch (const std::invalid_argument& e) {
    throw NpkError(9, std::string("the file's codec cannot be built: ") + e.what());
  }
}

bool is_files_codec(const Codec* codec, const CodecSpec& spec) {
  return codec && codec->method() == spec.method && codec->base() == spec.base && codec->bits() == spec.bits;
}

double compare_bound(const NpkInfo& info, double certified, bool exact) {
  // The compiled table holds run-time certificates to within 1e-11
  // (tests/codecs/test_frontier.cpp); a built codec's bound is the very
  // value the writer stored.
  const double stated = info.error_bound;
  if (exact ? stated == certified : std::abs(stated - certified) <= 1e-11 * certified) return certified;
  char b[256];
  std::snprintf(b, sizeof b, "the file states a certified bound of %.9g degrees (%.17g rad), but %s", degrees(stated),
                stated, info.spec.name().c_str());
  char c[128];
  std::snprintf(c, sizeof c, "'s certified bound is %.9g degrees (%.17g rad)", degrees(certified), certified);
  throw NpkError(40, std::string("error bound: ") + b + c + ": the stated bound is wrong");
}

}  // namespace

namespace npk_detail {

bool is_float_type(std::uint8_t t) {
  return t == static_cast<std::uint8_t>(ScalarType::float32) || t == static_cast<std::uint8_t>(ScalarType::float64);
}

std::size_t raw_offset(const NpkSection& s, std::uint64_t at) {
  return s.offset + kSectionHeader + (s.zstd ? 0 : static_cast<std::size_t>(at));
}
std::string where(const NpkSection& s, std::uint64_t at) {
  return s.zstd ? " (byte " + std::to_string(at) + " of the decompressed payload)" : "";
}

// Component k of invalid value j, rounded to float (out-of-range values to
// infinity, NaN kept).
float component_value(const Invalid& inv, std::size_t j, int k) {
  std::byte b[8];
  load_component(inv, j, k, b);
  if (inv.type[k] == ScalarType::float32) {
    float f;
    std::memcpy(&f, b, 4);
    return f;
  }
  double d;
  std::memcpy(&d, b, 8);
  if (std::isnan(d)) return std::numeric_limits<float>::quiet_NaN();
  if (std::abs(d) > std::numeric_limits<float>::max()) return d > 0 ? std::numeric_limits<float>::infinity()
                                                                   : -std::numeric_limits<float>::infinity();
  return static_cast<float>(d);
}

Mesh decode_mesh(const NpkInfo& info, std::span<const Float3> normals, const NpkSection& sec,
                 std::span<const std::byte> raw, const Invalid* inv) {
  ByteReader r(raw, raw_offset(sec, 0), "section MESH");
  auto fail = [&](std::size_t at, const std::string& why) -> void {
    throw NpkError(raw_offset(sec, at), "section MESH: " + why + where(sec, at));
  };
  const std::uint8_t format = r.u8("source format");
  if (format < 1 || format > 3) fail(0, "unknown source format " + std::to_string(format));
  const std::uint8_t encoding = r.u8("PLY encoding");
  if (encoding > 2) fail(1, "unknown PLY encoding " + std::to_string(encoding));
  const std::uint8_t placement = r.u8("normal placement");
  if (placement > 1) fail(2, "unknown normal placement " + std::to_string(placement));
  if ((placement == 0) != info.normals_computed)
    fail(2, placement == 0 ? "normals absent from the source, but the header's 'normals computed' flag is not set"
                           : "normals stored in the source, but the header's 'normals computed' flag is set");
  if (r.u8("reserved") != 0) fail(3, "reserved byte is not 0");
  std::uint32_t element = 0;
  std::array<std::uint32_t, 3> prop{};
  std::array<ScalarType, 3> type{};
  std::array<std::string, 3> spelling;
  if (placement == 1) {
    element = r.u32("normal element");
    for (auto& p : prop) p = r.u32("normal property index");
    for (int k = 0; k < 3; ++k) {
      const std::size_t at = r.position();
      const std::uint8_t t = r.u8("normal type");
      if (!is_float_type(t)) fail(at, "normal component type " + std::to_string(t) + " is not float32 or float64");
      type[k] = static_cast<ScalarType>(t);
    }
    for (auto& s : spelling) {
      const std::size_t at = r.position();
      s = r.text(r.u8("spelling length"), "type spelling");
      if (!s.empty() && parse_scalar_type(s) != type[&s - spelling.data()])
        fail(at, "type spelling " + quote_token(s) + " does not name the normal's type");
    }
    if (prop[0] == prop[1] || prop[0] == prop[2] || prop[1] == prop[2]) fail(8, "normal property indices repeat");
  }
  const std::size_t flags_at = r.position();
  const std::uint32_t ne = r.u32("element count");
  const auto trailing = r.take(ne, "element flags");
  const std::size_t ply_at = r.position();
  const auto ply = r.take(r.remaining(), "PLY");
  Mesh m;
  try {
    m = read_mesh_from_memory(std::string_view(reinterpret_cast<const char*>(ply.data()), ply.size()), "mesh section",
                              MeshFormat::ply);
  } catch (const MeshError& e) {
    fail(ply_at + e.byte_offset().value_or(0), "the stored PLY is bad: " + e.reason() +
                                                   (e.line() ? " (PLY line " + std::to_string(e.line()) + ")" : ""));
  }
  if (m.ply_encoding != PlyEncoding::binary_little_endian) fail(ply_at, "the stored PLY is not binary_little_endian");
  if (m.elements.size() != ne)
    fail(flags_at, "flags for " + std::to_string(ne) + " elements, the PLY has " + std::to_string(m.elements.size()));
  for (std::uint32_t i = 0; i < ne; ++i) {
    const auto f = static_cast<std::uint8_t>(trailing[i]);
    if (f > 1) fail(flags_at + 4 + i, "element flag " + std::to_string(f) + " is not 0 or 1");
    m.elements[i].ascii_trailing_space = f == 1;
  }
  m.source_format = format == 1 ? MeshFormat::ply : format == 2 ? MeshFormat::off : MeshFormat::obj;
  m.ply_encoding = static_cast<PlyEncoding>(encoding);
  m.source_name.clear();
  if (placement == 1) {
    if (element >= m.elements.size())
      fail(4, "normal element " + std::to_string(element) + " is not one of the PLY's " +
                  std::to_string(m.elements.size()));
    MeshElement& e = m.elements[element];
    if (e.count != info.normal_count)
      fail(4, "element " + quote_token(e.name) + " has " + std::to_string(e.count) + " rows, the header says " +
                  std::to_string(info.normal_count) + " normals");
    const std::size_t total = e.properties.size() + 3;
    for (int k = 0; k < 3; ++k)
      if (prop[k] >= total)
        fail(8 + 4 * k, "normal property index " + std::to_string(prop[k]) + " is past the element's " +
                            std::to_string(total) + " properties");
    for (const MeshProperty& p : e.properties)
      if (p.name == "nx" || p.name == "ny" || p.name == "nz")
        fail(ply_at, "the stored PLY still has a property " + quote_token(p.name) + " on element " + quote_token(e.name));
    std::array<int, 3> order{0, 1, 2};
    std::sort(order.begin(), order.end(), [&](int a, int b) { return prop[a] < prop[b]; });
    const char* names[3] = {"nx", "ny", "nz"};
    for (int k : order) {
      MeshProperty p;
      p.name = names[k];
      p.type = type[k];
      p.type_spelling = spelling[k];
      util::reserve_huge(p.data, e.count * size_of(type[k]));
      p.data.resize(e.count * size_of(type[k]));
      e.properties.insert(e.properties.begin() + prop[k], std::move(p));
    }
    if (inv && inv->type != type) fail(4, "the normal types differ from those of section INVL");
    if (!m.has_normals() || m.normal_element() != &e)
      fail(4, "the restored normals on element " + quote_token(e.name) + " are not the mesh's normals");
  } else {
    if (m.has_normals()) fail(2, "the mesh has normals, but normals were to be appended");
    if (m.vertex_count() != info.normal_count || !m.find("vertex"))
      fail(2, "the mesh has " + std::to_string(m.vertex_count()) + " vertices, the header says " +
                  std::to_string(info.normal_count) + " normals");
    if (m.find("vertex")->find("nx") || m.find("vertex")->find("ny") || m.find("vertex")->find("nz"))
      fail(2, "the vertex element already has a property nx, ny or nz");
  }
  m.set_normals(normals);
  if (inv && !inv->index.empty()) {
    MeshElement& e = placement == 1 ? m.elements[element] : *m.find("vertex");
    const char* names[3] = {"nx", "ny", "nz"};
    for (int k = 0; k < 3; ++k) {
      MeshProperty& p = *e.find(names[k]);
      const std::size_t s = size_of(p.type);
      if (p.type != inv->type[k]) fail(2, "the normal types differ from those of section INVL");
      for (std::size_t j = 0; j < inv->index.size(); ++j) load_component(*inv, j, k, p.data.data() + inv->index[j] * s);
    }
  }
  return m;
}


void precheck_file_codec(NpkInfo& info, const NpkReadOptions& options) {
  check_max_bits(info, options);
  if (!info.spec.base.empty()) {
    std::uint64_t fp = 0;
    try {
      fp = base_fingerprint(info.spec.base);
    } catch (const std::invalid_argument& e) {
      throw NpkError(9, std::string("the file's codec cannot be built: ") + e.what());
    }
    if (fp != info.base_fingerprint) {
      char b[64];
      std::snprintf(b, sizeof b, "0x%016llx, this build's is 0x%016llx",
                    static_cast<unsigned long long>(info.base_fingerprint), static_cast<unsigned long long>(fp));
      throw NpkError(32, "base polyhedron '" + info.spec.base + "' fingerprint mismatch: the file's is " + b +
                             ": its vertices differ, so the codes would decode to wrong directions");
    }
  }
  if (const auto compiled = compiled_bound(info.spec)) {
    compare_bound(info, *compiled, false);
    info.bound_checked = true;
  }
}

bool uses_given_codec(const NpkInfo& info, const NpkReadOptions& options) {
  return is_files_codec(options.codec, info.spec);
}

const Codec* file_codec(NpkInfo& info, const NpkReadOptions& options, std::unique_ptr<Codec>& built) {
  precheck_file_codec(info, options);
  const Codec* codec = options.codec;
  if (info.normal_count == info.invalid_count && !is_files_codec(codec, info.spec)) {
    // No code to decode: the codec (a table codec's 2^bits directions) is
    // not built for nothing. The bound is checked as `info` checks it.
    NpkReadOptions cheap = options;
    cheap.max_bound_build_bits = std::min(options.max_bound_build_bits, 20u);
    info.bound_checked = check_npk_bound(info, cheap).has_value();
    return nullptr;
  }
  if (!is_files_codec(codec, info.spec)) {
    built = build_codec(info);
    codec = built.get();
  }
  NpkReadOptions with_codec = options;
  with_codec.codec = codec;  // so that it is always checked
  check_npk_bound(info, with_codec);
  info.bound_checked = true;
  return codec;
}

std::unique_ptr<Codec> build_file_codec(const NpkInfo& info) { return build_codec(info); }

void throw_bad_codes(const NpkSection& sec, std::uint64_t raw_at_first_code, const Codec& codec,
                     std::span<const std::uint32_t> codes, const DecodeReport& report) {
  const std::uint64_t at = raw_at_first_code + static_cast<std::uint64_t>(report.first_invalid) * codec.bits() / 8;
  char b[16];
  std::snprintf(b, sizeof b, "0x%x", codes[report.first_invalid]);
  throw NpkError(raw_offset(sec, at), "section " + sec.tag + ": " + std::to_string(report.invalid_count) +
                                          " code(s) that " + codec.name() + " cannot produce; the first is code " + b +
                                          " (code " + std::to_string(report.first_invalid) + ")" +
                                          where(sec, at));
}

NpkContent read_v1(std::span<const std::byte> bytes, const NpkReadOptions& options, std::unique_ptr<Codec>* codec_out) {
  Parsed parsed = parse(bytes, options);
  NpkContent c;
  c.info = std::move(parsed.info);
  NpkInfo& info = c.info;
  std::unique_ptr<Codec> built;
  const Codec* codec = file_codec(info, options, built);
  // Codes.
  const NpkSection& code_sec = info.sections[0];
  const std::vector<std::byte> packed = section_raw(code_sec, parsed.payloads[0]);
  const std::uint64_t nvalid = info.normal_count - info.invalid_count;
  if (packed.size() != packed_bytes(nvalid, info.spec.bits))
    throw NpkError(raw_offset(code_sec, 0), "section CODE: wrong size");
  std::vector<std::uint32_t> codes(static_cast<std::size_t>(nvalid));
  if (!unpack_codes(packed, info.spec.bits, codes))
    throw NpkError(raw_offset(code_sec, packed.size() - 1), "section CODE: padding bits after the last code are not 0" +
                                                               where(code_sec, packed.size() - 1));
  // Invalid normals.
  Invalid inv;
  std::vector<std::byte> inv_raw;  // inv.values points into it
  std::size_t next = 1;
  if (info.invalid_count > 0) {
    const NpkSection& s = info.sections[next];
    inv_raw = section_raw(s, parsed.payloads[next]);
    inv = parse_invalid(info, s, inv_raw);
    ++next;
  }
  // Directions: valid codes fill the positions the bitmap leaves free.
  std::vector<Float3> decoded(codes.size());
  if (!codes.empty()) {  // a codec is built whenever there are codes (nvalid > 0)
    const DecodeReport report = codec->decode(codes, decoded);
    if (!report.ok()) throw_bad_codes(code_sec, 0, *codec, codes, report);
  }
  c.normals.resize(static_cast<std::size_t>(info.normal_count));
  c.invalid = inv.index;
  {
    std::size_t j = 0, v = 0;
    for (std::size_t i = 0; i < c.normals.size(); ++i) {
      if (j < inv.index.size() && inv.index[j] == i) {
        c.normals[i] = {component_value(inv, j, 0), component_value(inv, j, 1), component_value(inv, j, 2)};
        ++j;
      } else {
        c.normals[i] = decoded[v++];
      }
    }
  }
  if (info.has_mesh) {
    const NpkSection& s = info.sections[next];
    c.mesh = decode_mesh(info, c.normals, s, section_raw(s, parsed.payloads[next]), info.invalid_count ? &inv : nullptr);
  }
  if (codec_out) *codec_out = built ? std::move(built) : nullptr;
  return c;
}

}  // namespace npk_detail

std::optional<double> check_npk_bound(const NpkInfo& info, const NpkReadOptions& options) {
  if (const auto compiled = compiled_bound(info.spec)) return compare_bound(info, *compiled, false);
  if (is_files_codec(options.codec, info.spec)) return compare_bound(info, options.codec->error_bound(), true);
  check_max_bits(info, options);
  if (info.spec.bits > options.max_bound_build_bits) return std::nullopt;
  return compare_bound(info, build_codec(info)->error_bound(), true);
}

NpkInfo inspect_npk(std::span<const std::byte> bytes, const NpkReadOptions& options) {
  if (npk_detail::is_version2(NpkMemorySource(bytes))) return inspect_npk(NpkMemorySource(bytes), options);
  return npk_detail::parse(bytes, options).info;
}

NpkContent read_npk(std::span<const std::byte> bytes, const NpkReadOptions& options) {
  if (npk_detail::is_version2(NpkMemorySource(bytes))) {
    const NpkMemorySource source(bytes);
    NpkReader reader(source, options);
    NpkContent c;
    c.info = reader.info();
    npk_detail::check_memory_terms({{"decoding the whole file", c.info.decode_memory, 16}}, options.max_memory);
    c.normals.reserve(static_cast<std::size_t>(c.info.normal_count));
    std::vector<Float3> chunk;
    while (reader.next(chunk, &c.invalid)) c.normals.insert(c.normals.end(), chunk.begin(), chunk.end());
    c.mesh = reader.mesh(c.normals);
    return c;
  }
  return npk_detail::read_v1(bytes, options, nullptr);
}

}  // namespace normpack
