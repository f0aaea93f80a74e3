// The .npk writer: codes bit-packed, invalid normals kept as they were, the
// rest of a mesh as binary PLY without its normals (docs/format.md).
#include <algorithm>
#include <array>
#include <bit>
#include <functional>

#include "container/container_internal.hpp"

namespace normpack {
namespace {

using npk_detail::ByteWriter;

void check_options(const NpkWriteOptions& o) {
  if (o.zstd && (o.zstd_level < 1 || o.zstd_level > 22))
    throw std::invalid_argument("zstd level " + std::to_string(o.zstd_level) + " is outside 1..22");
}

// Where a mesh's normals sit, and their original values (for the invalid ones).
struct NormalColumns {
  std::size_t element = 0;
  std::array<std::size_t, 3> property{};
  std::array<ScalarType, 3> type{ScalarType::float32, ScalarType::float32, ScalarType::float32};
  std::array<std::string, 3> spelling;
};

std::vector<std::byte> build_file(const Codec& codec, std::span<const Float3> normals,
                                  const std::array<ScalarType, 3>& types,
                                  const std::function<void(std::size_t, ByteWriter&)>& raw_value,
                                  const std::vector<std::byte>* mesh_payload, bool computed,
                                  const NpkWriteOptions& o) {
  check_options(o);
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

void put_float32(ByteWriter& w, float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, 4);
  w.u32(b);
}

// The value of scalar row r of p, its bytes little-endian.
void put_raw(ByteWriter& w, const MeshProperty& p, std::size_t r) {
  const std::size_t s = size_of(p.type);
  std::byte b[8];
  std::memcpy(b, p.data.data() + r * s, s);
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + s);
  w.bytes(std::span<const std::byte>(b, s));
}

// Normals that are only float32 values (raw input, computed normals): INVL
// keeps their x y z as float32.
std::vector<std::byte> build_float32_file(const Codec& codec, std::span<const Float3> normals,
                                          const std::vector<std::byte>* mesh_payload, bool computed,
                                          const NpkWriteOptions& o) {
  const std::array<ScalarType, 3> types{ScalarType::float32, ScalarType::float32, ScalarType::float32};
  return build_file(
      codec, normals, types,
      [&](std::size_t i, ByteWriter& w) {
        put_float32(w, normals[i].x);
        put_float32(w, normals[i].y);
        put_float32(w, normals[i].z);
      },
      mesh_payload, computed, o);
}

}  // namespace

std::vector<std::byte> write_npk(const Codec& codec, std::span<const Float3> normals, const NpkWriteOptions& options) {
  return build_float32_file(codec, normals, nullptr, false, options);
}

std::vector<std::byte> write_npk(const Codec& codec, const Mesh& mesh, std::span<const Float3> computed,
                                 bool with_mesh, const NpkWriteOptions& options) {
  check_options(options);
  const bool has = mesh.has_normals();
  std::vector<Float3> normals;
  NormalColumns cols;
  const MeshElement* ne = has ? mesh.normal_element() : nullptr;
  if (has) {
    if (!computed.empty()) throw std::invalid_argument("write_npk: the mesh has normals; pass no computed ones");
    normals = mesh.normals();
    cols.element = static_cast<std::size_t>(ne - mesh.elements.data());
    const char* names[3] = {"nx", "ny", "nz"};
    for (int k = 0; k < 3; ++k) {
      const auto it = std::find_if(ne->properties.begin(), ne->properties.end(),
                                   [&](const MeshProperty& p) { return p.name == names[k]; });
      cols.property[k] = static_cast<std::size_t>(it - ne->properties.begin());
      cols.type[k] = it->type;
      cols.spelling[k] = it->type_spelling;
    }
  } else {
    if (const std::string why = mesh.unusable_normals(); !why.empty()) throw std::invalid_argument("write_npk: " + why);
    if (computed.size() != mesh.vertex_count())
      throw std::invalid_argument("write_npk: the mesh has no normals and " + std::to_string(computed.size()) +
                                  " computed normals were given for " + std::to_string(mesh.vertex_count()) +
                                  " vertices");
    normals.assign(computed.begin(), computed.end());
  }
  std::vector<std::byte> payload;
  if (with_mesh) {
    Mesh m = mesh;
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
      std::array<std::size_t, 3> order = cols.property;
      std::sort(order.rbegin(), order.rend());
      auto& props = m.elements[cols.element].properties;
      for (std::size_t k : order) props.erase(props.begin() + static_cast<std::ptrdiff_t>(k));
    }
    w.u32(static_cast<std::uint32_t>(m.elements.size()));
    for (const MeshElement& e : m.elements) w.u8(e.ascii_trailing_space ? 1 : 0);
    w.text(write_ply_to_string(m, PlyEncoding::binary_little_endian));
    payload = std::move(w.out);
  }
  if (has) {
    return build_file(
        codec, normals, cols.type,
        [&](std::size_t i, ByteWriter& w) {
          for (std::size_t k : cols.property) put_raw(w, ne->properties[k], i);
        },
        with_mesh ? &payload : nullptr, false, options);
  }
  return build_float32_file(codec, normals, with_mesh ? &payload : nullptr, with_mesh, options);
}

}  // namespace normpack
