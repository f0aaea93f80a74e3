// The .npk writers: codes bit-packed, invalid normals kept as they were, the
// rest of a mesh as binary PLY without its normals (docs/format.md). Version
// 2 is written chunk by chunk into a sink; version 1 is built whole.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>

#include <xxhash.h>
#include <zstd.h>

#include "container/container_internal.hpp"
#include "mesh/ply_stream.hpp"

namespace normpack {
namespace {

using npk_detail::ByteWriter;

void check_options(const NpkWriteOptions& o) {
  if (o.zstd && (o.zstd_level < 1 || o.zstd_level > 22))
    throw std::invalid_argument("zstd level " + std::to_string(o.zstd_level) + " is outside 1..22");
  if (o.version != 1 && o.version != 2)
    throw std::invalid_argument("format version " + std::to_string(o.version) + " is not 1 or 2");
  if (o.chunk_normals < 1 || o.chunk_normals > npk_detail::kMaxChunkNormals)
    throw std::invalid_argument("chunk_normals " + std::to_string(o.chunk_normals) + " is outside 1..2^24");
}

// The original x y z of invalid normal `index` (file-wide), appended in
// their stored types.
using RawValue = std::function<void(std::uint64_t index, ByteWriter&)>;

void put_float32(ByteWriter& w, float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, 4);
  w.u32(b);
}

void put_float32s(ByteWriter& w, const Float3& n) {
  put_float32(w, n.x);
  put_float32(w, n.y);
  put_float32(w, n.z);
}

// The value of scalar row r of p, its bytes little-endian.
void put_raw(ByteWriter& w, const MeshProperty& p, std::size_t r) {
  const std::size_t s = size_of(p.type);
  std::byte b[8];
  std::memcpy(b, p.data.data() + r * s, s);
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + s);
  w.bytes(std::span<const std::byte>(b, s));
}

constexpr std::array<ScalarType, 3> kFloat32s{ScalarType::float32, ScalarType::float32, ScalarType::float32};

// Where a mesh's normals sit, and their original values (for the invalid ones).
struct NormalColumns {
  std::size_t element = 0;
  std::array<std::size_t, 3> property{};
  std::array<ScalarType, 3> type = kFloat32s;
  std::array<std::string, 3> spelling;
  std::array<const MeshProperty*, 3> column{};
};

// The mesh's normal columns, or the checks that computed normals fit it.
NormalColumns normal_columns(const Mesh& mesh, std::span<const Float3> computed) {
  NormalColumns cols;
  if (mesh.has_normals()) {
    if (!computed.empty()) throw std::invalid_argument("write_npk: the mesh has normals; pass no computed ones");
    const MeshElement* ne = mesh.normal_element();
    cols.element = static_cast<std::size_t>(ne - mesh.elements.data());
    const char* names[3] = {"nx", "ny", "nz"};
    for (int k = 0; k < 3; ++k) {
      const auto it = std::find_if(ne->properties.begin(), ne->properties.end(),
                                   [&](const MeshProperty& p) { return p.name == names[k]; });
      cols.property[k] = static_cast<std::size_t>(it - ne->properties.begin());
      cols.type[k] = it->type;
      cols.spelling[k] = it->type_spelling;
      cols.column[k] = &*it;
    }
    return cols;
  }
  if (const std::string why = mesh.unusable_normals(); !why.empty()) throw std::invalid_argument("write_npk: " + why);
  if (computed.size() != mesh.vertex_count())
    throw std::invalid_argument("write_npk: the mesh has no normals and " + std::to_string(computed.size()) +
                                " computed normals were given for " + std::to_string(mesh.vertex_count()) +
                                " vertices");
  return cols;
}

// Normals [first, first + out.size()) of the mesh's columns, rounded to
// float as Mesh::normals() rounds them.
void gather_normals(const NormalColumns& cols, std::size_t first, std::span<Float3> out) {
  for (int k = 0; k < 3; ++k) {
    const MeshProperty& p = *cols.column[k];
    for (std::size_t i = 0; i < out.size(); ++i) {
      float v;
      if (p.type == ScalarType::float32) std::memcpy(&v, p.data.data() + 4 * (first + i), 4);
      else v = static_cast<float>(p.value(first + i));
      (k == 0 ? out[i].x : k == 1 ? out[i].y : out[i].z) = v;
    }
  }
}

// The MESH payload up to its PLY part (docs/format.md).
std::vector<std::byte> mesh_preamble(const Mesh& mesh, bool has, const NormalColumns& cols) {
  ByteWriter w;
  const std::uint8_t format = mesh.source_format == MeshFormat::off ? 2 : mesh.source_format == MeshFormat::obj ? 3 : 1;
  w.u8(format);
  w.u8(static_cast<std::uint8_t>(mesh.ply_encoding));
  w.u8(has ? 1 : 0);
  w.u8(0);
  if (has) {
    w.u32(static_cast<std::uint32_t>(cols.element));
    for (std::size_t k : cols.property) w.u32(static_cast<std::uint32_t>(k));
    for (ScalarType t : cols.type) w.u8(static_cast<std::uint8_t>(t));
    for (const std::string& s : cols.spelling) {
      if (s.size() > 255) throw std::invalid_argument("write_npk: a type spelling is over 255 characters");
      w.u8(static_cast<std::uint8_t>(s.size()));
      w.text(s);
    }
  }
  w.u32(static_cast<std::uint32_t>(mesh.elements.size()));
  for (const MeshElement& e : mesh.elements) w.u8(e.ascii_trailing_space ? 1 : 0);
  return std::move(w.out);
}

mesh_detail::PlySkip ply_skip(bool has, const NormalColumns& cols) {
  mesh_detail::PlySkip skip;
  if (has) {
    skip.element = cols.element;
    skip.properties = cols.property;
  }
  return skip;
}

// ---- version 1: the whole file at once ---------------------------------------

std::vector<std::byte> build_v1(const Codec& codec, std::span<const Float3> normals,
                                const std::array<ScalarType, 3>& types, const RawValue& raw_value,
                                const std::vector<std::byte>* mesh_payload, bool computed, const NpkWriteOptions& o) {
  const std::size_t n = normals.size();
  std::vector<std::uint8_t> bitmap((n + 7) / 8, 0);
  std::vector<Float3> valid;
  valid.reserve(n);
  std::vector<std::size_t> invalid;
  for (std::size_t i = 0; i < n; ++i) {
    if (unit_direction(to_vec3(normals[i]))) {
      valid.push_back(normals[i]);
    } else {
      invalid.push_back(i);
      bitmap[i / 8] |= static_cast<std::uint8_t>(1u << (i % 8));
    }
  }
  std::vector<std::uint32_t> codes(valid.size());
  constexpr std::size_t kChunk = 1 << 16;
  for (std::size_t at = 0; at < valid.size(); at += kChunk) {
    const std::size_t m = std::min(kChunk, valid.size() - at);
    const EncodeReport report = codec.encode(std::span<const Float3>(valid).subspan(at, m),
                                             std::span<std::uint32_t>(codes).subspan(at, m));
    if (!report.ok()) throw std::logic_error("npk: a normal with a direction failed to encode");
    if (o.progress) o.progress(0.9 * static_cast<double>(at + m) / static_cast<double>(valid.size()));
  }

  std::uint32_t flags = 0;
  if (mesh_payload) flags |= npk_detail::kFlagMesh;
  if (computed) flags |= npk_detail::kFlagNormalsComputed;
  ByteWriter w;
  npk_detail::append_header(w, codec, n, invalid.size(), flags);
  const std::vector<std::byte> packed = npk_detail::pack_codes(codes, codec.bits());
  npk_detail::append_section(w, "CODE", packed, o);
  if (!invalid.empty()) {
    ByteWriter v;
    for (ScalarType t : types) v.u8(static_cast<std::uint8_t>(t));
    v.bytes(std::as_bytes(std::span(bitmap)));
    for (std::size_t i : invalid) raw_value(i, v);
    npk_detail::append_section(w, "INVL", v.out, o);
  }
  if (mesh_payload) npk_detail::append_section(w, "MESH", *mesh_payload, o);
  return std::move(w.out);
}

std::vector<std::byte> mesh_v1(const Codec& codec, const Mesh& mesh, std::span<const Float3> computed, bool with_mesh,
                               const NpkWriteOptions& o) {
  const NormalColumns cols = normal_columns(mesh, computed);
  const bool has = mesh.has_normals();
  std::vector<std::byte> payload;
  if (with_mesh) {
    ByteWriter w;
    w.out = mesh_preamble(mesh, has, cols);
    mesh_detail::write_ply_pieces(
        mesh, PlyEncoding::binary_little_endian,
        [&](std::string_view piece) { w.bytes(std::as_bytes(std::span(piece.data(), piece.size()))); },
        ply_skip(has, cols));
    payload = std::move(w.out);
  }
  if (has) {
    const std::vector<Float3> normals = mesh.normals();
    const MeshElement& ne = mesh.elements[cols.element];
    return build_v1(
        codec, normals, cols.type,
        [&](std::uint64_t i, ByteWriter& w) {
          for (std::size_t k : cols.property) put_raw(w, ne.properties[k], static_cast<std::size_t>(i));
        },
        with_mesh ? &payload : nullptr, false, o);
  }
  return build_v1(
      codec, computed, kFloat32s, [&](std::uint64_t i, ByteWriter& w) { put_float32s(w, computed[i]); },
      with_mesh ? &payload : nullptr, with_mesh, o);
}

}  // namespace

// ---- version 2: chunk by chunk into a sink -------------------------------------

namespace npk_detail {

class StreamWriter {
 public:
  StreamWriter(const Codec& c, NpkSink& s, const NpkWriteOptions& o, std::uint32_t flags, std::array<ScalarType, 3> t,
       RawValue raw, std::uint64_t expected, const VectorCodec* v = nullptr)
      : codec(c), vectors(v), sink(s), options(o), flags(flags), types(t), raw_value(std::move(raw)),
        expected(expected) {
    if (vectors) {
      NpkWriteOptions chunked = o;  // a vector file is chunked whatever version was asked for
      chunked.version = 2;
      check_options(chunked);
      options.version = kNpkVectorVersion;
    } else {
      check_options(o);
    }
    if (!vectors && o.version != 2)
      throw std::invalid_argument("NpkWriter writes format version 2 only (version 1 is whole-file)");
    const std::vector<std::byte> h = npk_detail::header_v2(codec, 0, 0, flags, o.chunk_normals, vectors);
    sink.append(h);
    offset = h.size();
  }
  ~StreamWriter() {
    if (cctx) ZSTD_freeCCtx(cctx);
    if (hash) XXH3_freeState(hash);
  }

  void add(std::span<const Float3> n) {
    if (normals_ended) throw std::logic_error("NpkWriter: normals added after the mesh section began");
    const std::size_t c = options.chunk_normals;
    while (!n.empty()) {
      if (pending.empty() && n.size() >= c) {  // whole chunks straight from the caller's memory
        write_chunk(n.first(c));
        n = n.subspan(c);
        continue;
      }
      const std::size_t take = std::min(c - pending.size(), n.size());
      pending.insert(pending.end(), n.begin(), n.begin() + static_cast<std::ptrdiff_t>(take));
      n = n.subspan(take);
      if (pending.size() == c) {
        write_chunk(pending);
        pending.clear();
      }
    }
  }

  void end_normals() {
    if (normals_ended) return;
    if (!pending.empty()) write_chunk(pending);
    pending.clear();
    pending.shrink_to_fit();
    normals_ended = true;
  }

  void write_chunk(std::span<const Float3> normals) {
    if (vectors) return write_vector_chunk(normals);
    const std::size_t m = normals.size();
    invalid.clear();
    // Most chunks have no normal without a direction: encoded as they are,
    // the codec's own check says so. Only a chunk with some is sorted out.
    codes.resize(m);
    std::size_t nvalid = m;
    if (!codec.encode(normals, codes).ok()) {
      valid.clear();
      for (std::size_t i = 0; i < m; ++i) {
        if (unit_direction(to_vec3(normals[i]))) valid.push_back(normals[i]);
        else invalid.push_back(i);
      }
      nvalid = valid.size();
      codes.resize(nvalid);
      if (!codec.encode(valid, codes).ok()) throw std::logic_error("npk: a normal with a direction failed to encode");
    }
    ByteWriter p;
    p.out.reserve(4 + npk_detail::packed_bytes(nvalid, codec.bits()) +
                  (invalid.empty() ? 0 : 3 + (m + 7) / 8 + 24 * invalid.size()));
    p.u32(static_cast<std::uint32_t>(invalid.size()));
    if (!invalid.empty()) {
      for (ScalarType t : types) p.u8(static_cast<std::uint8_t>(t));
      std::vector<std::uint8_t> bitmap((m + 7) / 8, 0);
      for (std::size_t i : invalid) bitmap[i / 8] |= static_cast<std::uint8_t>(1u << (i % 8));
      p.bytes(std::as_bytes(std::span(bitmap)));
      for (std::size_t i : invalid) {
        if (raw_value) raw_value(normal_count + i, p);
        else put_float32s(p, normals[i]);
      }
    }
    const std::vector<std::byte> packed = npk_detail::pack_codes(codes, codec.bits());
    p.bytes(packed);
    write_section("NRML", p.out);
    normal_count += m;
    invalid_count += invalid.size();
    if (options.progress && expected > 0)
      options.progress(std::min(1.0, static_cast<double>(normal_count) / static_cast<double>(expected)));
  }

  // Version 3: NaN and infinite vectors kept as they were, the others
  // (zero ones too) coded.
  void write_vector_chunk(std::span<const Float3> in) {
    const std::size_t m = in.size();
    invalid.clear();
    vector_codes.resize(m);
    const VectorEncodeReport r = vectors->encode(in, vector_codes);
    if (r.out_of_range_count) {
      const Float3 v = in[r.first_out_of_range];
      char what[160];
      std::snprintf(what, sizeof what, "vector %llu (%.9g %.9g %.9g): its magnitude %.9g is outside the codec's range [%.9g, %.9g]",
                    static_cast<unsigned long long>(normal_count + r.first_out_of_range), v.x, v.y, v.z,
                    vector_magnitude(v),
                    vectors->spec().min_magnitude, vectors->spec().max_magnitude);
      throw std::invalid_argument(what);
    }
    if (r.invalid_count) {
      std::size_t kept = 0;
      for (std::size_t i = 0; i < m; ++i) {
        const Float3 v = in[i];
        if (std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)) vector_codes[kept++] = vector_codes[i];
        else invalid.push_back(i);
      }
      vector_codes.resize(kept);
    }
    ByteWriter p;
    p.u32(static_cast<std::uint32_t>(invalid.size()));
    if (!invalid.empty()) {
      for (int k = 0; k < 3; ++k) p.u8(static_cast<std::uint8_t>(ScalarType::float32));
      std::vector<std::uint8_t> bitmap((m + 7) / 8, 0);
      for (std::size_t i : invalid) bitmap[i / 8] |= static_cast<std::uint8_t>(1u << (i % 8));
      p.bytes(std::as_bytes(std::span(bitmap)));
      for (std::size_t i : invalid) put_float32s(p, in[i]);
    }
    p.bytes(npk_detail::pack_codes(std::span<const std::uint64_t>(vector_codes), vectors->bits()));
    write_section("NRML", p.out);
    normal_count += m;
    invalid_count += invalid.size();
    if (options.progress && expected > 0)
      options.progress(std::min(1.0, static_cast<double>(normal_count) / static_cast<double>(expected)));
  }

  // A section whose payload is in memory: zstd where it shrinks it.
  void write_section(std::string_view tag, std::span<const std::byte> raw) {
    std::vector<std::byte> packed;
    bool z = false;
    if (options.zstd && !raw.empty()) {
      packed = npk_detail::zstd_compress(raw, options.zstd_level);
      z = packed.size() < raw.size();
    }
    const std::span<const std::byte> payload = z ? std::span<const std::byte>(packed) : raw;
    const std::vector<std::byte> header = npk_detail::section_header(tag, z, payload.size(), raw.size());
    sink.append(header);
    sink.append(payload);
    append_checksum(header, xxh3_64(payload));
    sections.push_back({std::string(tag), static_cast<std::size_t>(offset), payload.size(), raw.size(), z});
    offset += header.size() + payload.size() + npk_detail::kSectionChecksumV2;
  }

  void append_checksum(std::span<const std::byte> header, std::uint64_t payload_hash) {
    const std::uint64_t c = npk_detail::section_checksum_v2(header, payload_hash);
    std::byte b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<std::byte>(c >> (8 * i));
    sink.append(b);
  }

  // A section streamed as it is produced (the mesh): its sizes are written
  // into its header at the end; with zstd on it is one zstd frame, whether
  // or not that is smaller (its raw blocks cost 3 bytes per 128 KiB).
  void begin_stream(std::string_view tag) {
    end_normals();
    stream_tag = std::string(tag);
    stream_start = offset;
    stream_raw = stream_stored = 0;
    sink.append(npk_detail::section_header(tag, options.zstd, 0, 0));
    if (!hash) hash = XXH3_createState();
    if (!hash) throw std::bad_alloc();
    XXH3_64bits_reset(hash);
    if (options.zstd) {
      if (!cctx) cctx = ZSTD_createCCtx();
      if (!cctx) throw std::bad_alloc();
      ZSTD_CCtx_reset(cctx, ZSTD_reset_session_only);
      ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, options.zstd_level);
      zbuf.resize(ZSTD_CStreamOutSize());
    }
  }

  void emit(std::span<const std::byte> stored) {
    sink.append(stored);
    XXH3_64bits_update(hash, stored.data(), stored.size());
    stream_stored += stored.size();
  }

  void stream(std::span<const std::byte> raw) {
    stream_raw += raw.size();
    if (!options.zstd) return emit(raw);
    ZSTD_inBuffer in{raw.data(), raw.size(), 0};
    while (in.pos < in.size) compress_step(in, ZSTD_e_continue);
  }

  std::size_t compress_step(ZSTD_inBuffer& in, ZSTD_EndDirective mode) {
    ZSTD_outBuffer out{zbuf.data(), zbuf.size(), 0};
    const std::size_t left = ZSTD_compressStream2(cctx, &out, &in, mode);
    if (ZSTD_isError(left)) throw std::runtime_error(std::string("zstd compression failed: ") + ZSTD_getErrorName(left));
    emit(std::span<const std::byte>(zbuf.data(), out.pos));
    return left;
  }

  void end_stream() {
    if (options.zstd) {
      ZSTD_inBuffer in{nullptr, 0, 0};
      while (compress_step(in, ZSTD_e_end) != 0) {
      }
    }
    const std::vector<std::byte> header =
        npk_detail::section_header(stream_tag, options.zstd, stream_stored, stream_raw);
    sink.overwrite(stream_start, header);
    append_checksum(header, XXH3_64bits_digest(hash));
    sections.push_back({stream_tag, static_cast<std::size_t>(stream_start), stream_stored, stream_raw, options.zstd});
    offset += header.size() + stream_stored + npk_detail::kSectionChecksumV2;
  }

  NpkInfo finish() {
    end_normals();
    sink.overwrite(0, npk_detail::header_v2(codec, normal_count, invalid_count, flags, options.chunk_normals, vectors));
    NpkInfo info;
    info.version = vectors ? kNpkVectorVersion : 2;
    if (vectors) {
      info.vectors = vectors->spec();
      info.vector_bounds = vectors->bounds();
    }
    info.chunk_normals = options.chunk_normals;
    info.spec = {codec.method(), codec.base(), codec.bits()};
    info.base_fingerprint = base_fingerprint(codec.base());
    info.error_bound = codec.error_bound();
    info.normal_count = normal_count;
    info.invalid_count = invalid_count;
    info.has_mesh = flags & npk_detail::kFlagMesh;
    info.normals_computed = flags & npk_detail::kFlagNormalsComputed;
    info.sections = sections;
    info.file_bytes = static_cast<std::size_t>(offset);
    npk_detail::estimate_memory_v2(info, nullptr);
    return info;
  }

 private:
  const Codec& codec;
  const VectorCodec* vectors;
  NpkSink& sink;
  NpkWriteOptions options;
  std::uint32_t flags;
  std::array<ScalarType, 3> types;
  RawValue raw_value;
  std::uint64_t expected;
  std::uint64_t offset = 0, normal_count = 0, invalid_count = 0;
  bool normals_ended = false;
  std::vector<Float3> pending, valid;
  std::vector<std::size_t> invalid;
  std::vector<std::uint32_t> codes;
  std::vector<std::uint64_t> vector_codes;
  std::vector<NpkSection> sections;
  // The streamed section.
  std::string stream_tag;
  std::uint64_t stream_start = 0, stream_raw = 0, stream_stored = 0;
  XXH3_state_t* hash = nullptr;
  ZSTD_CCtx* cctx = nullptr;
  std::vector<std::byte> zbuf;
};

}  // namespace npk_detail

NpkWriter::NpkWriter(const Codec& codec, NpkSink& sink, const NpkWriteOptions& options)
    : impl_(std::make_unique<npk_detail::StreamWriter>(codec, sink, options, 0, kFloat32s, nullptr, 0)) {}
NpkWriter::NpkWriter(const VectorCodec& codec, NpkSink& sink, const NpkWriteOptions& options)
    : impl_(std::make_unique<npk_detail::StreamWriter>(codec.direction(), sink, options, 0, kFloat32s, nullptr, 0,
                                                       &codec)) {}
NpkWriter::~NpkWriter() = default;
void NpkWriter::add(std::span<const Float3> normals) { impl_->add(normals); }
NpkInfo NpkWriter::finish() { return impl_->finish(); }

NpkInfo write_npk(const Codec& codec, const Mesh& mesh, std::span<const Float3> computed, bool with_mesh,
                  NpkSink& sink, const NpkWriteOptions& options) {
  check_options(options);
  if (options.version == 1) {
    const std::vector<std::byte> bytes = mesh_v1(codec, mesh, computed, with_mesh, options);
    sink.append(bytes);
    NpkReadOptions unlimited;
    unlimited.max_memory = UINT64_MAX;
    return inspect_npk(bytes, unlimited);
  }
  const NormalColumns cols = normal_columns(mesh, computed);
  const bool has = mesh.has_normals();
  std::uint32_t flags = 0;
  if (with_mesh) flags |= npk_detail::kFlagMesh;
  if (with_mesh && !has) flags |= npk_detail::kFlagNormalsComputed;
  const std::size_t n = has ? mesh.elements[cols.element].count : computed.size();
  RawValue raw;
  if (has) {
    raw = [&](std::uint64_t i, ByteWriter& w) {
      for (const MeshProperty* p : cols.column) put_raw(w, *p, static_cast<std::size_t>(i));
    };
  }
  npk_detail::StreamWriter w(codec, sink, options, flags, cols.type, raw, n);
  if (has) {
    std::vector<Float3> chunk(std::min<std::size_t>(n, options.chunk_normals));
    for (std::size_t at = 0; at < n; at += chunk.size()) {
      const std::size_t m = std::min(chunk.size(), n - at);
      gather_normals(cols, at, std::span(chunk).first(m));
      w.add(std::span<const Float3>(chunk).first(m));
    }
  } else {
    w.add(computed);
  }
  if (with_mesh) {
    w.begin_stream("MESH");
    w.stream(mesh_preamble(mesh, has, cols));
    mesh_detail::write_ply_pieces(
        mesh, PlyEncoding::binary_little_endian,
        [&](std::string_view piece) { w.stream(std::as_bytes(std::span(piece.data(), piece.size()))); },
        ply_skip(has, cols));
    w.end_stream();
  }
  return w.finish();
}

std::vector<std::byte> write_npk(const Codec& codec, std::span<const Float3> normals, const NpkWriteOptions& options) {
  check_options(options);
  if (options.version == 1)
    return build_v1(
        codec, normals, kFloat32s, [&](std::uint64_t i, ByteWriter& w) { put_float32s(w, normals[i]); }, nullptr,
        false, options);
  NpkMemorySink sink;
  npk_detail::StreamWriter w(codec, sink, options, 0, kFloat32s, nullptr, normals.size());
  w.add(normals);
  w.finish();
  return std::move(sink.bytes);
}

std::vector<std::byte> write_npk(const VectorCodec& codec, std::span<const Float3> vectors,
                                 const NpkWriteOptions& options) {
  NpkMemorySink sink;
  npk_detail::StreamWriter w(codec.direction(), sink, options, 0, kFloat32s, nullptr, vectors.size(), &codec);
  w.add(vectors);
  w.finish();
  return std::move(sink.bytes);
}

std::vector<std::byte> write_npk(const Codec& codec, const Mesh& mesh, std::span<const Float3> computed,
                                 bool with_mesh, const NpkWriteOptions& options) {
  check_options(options);
  if (options.version == 1) return mesh_v1(codec, mesh, computed, with_mesh, options);
  NpkMemorySink sink;
  write_npk(codec, mesh, computed, with_mesh, sink, options);
  return std::move(sink.bytes);
}

}  // namespace normpack
