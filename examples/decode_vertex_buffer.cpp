// Decodes normal codes straight into an interleaved vertex buffer.
//
//   example_decode_vertex_buffer
//
// A renderer keeps position, normal and texture coordinate of a vertex side
// by side (32 bytes a vertex here). The strided batch calls read normals out
// of such a buffer and write them into one, field by field, without a copy
// into a separate array. This builds a UV sphere in one buffer, encodes its
// normals, decodes the codes into the normal field of a second buffer that
// already holds the positions and uvs, and exits 1 if a decoded normal is
// further from the original than error_bound() + float_allowance(), or if
// the decode wrote outside the normal field.
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <vector>

#include <normpack/normpack.hpp>

struct Vertex {
  normpack::Float3 position;
  normpack::Float3 normal;
  float u, v;
};

int main() {
  constexpr int kRings = 16, kSegments = 32;
  std::vector<Vertex> sphere;
  for (int r = 0; r <= kRings; ++r)
    for (int s = 0; s <= kSegments; ++s) {
      const double theta = normpack::kPi * r / kRings, phi = 2 * normpack::kPi * s / kSegments;
      const normpack::Vec3 n{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
      sphere.push_back({normpack::to_float3(2.0 * n), normpack::to_float3(n), float(s) / kSegments,
                        float(r) / kRings});
    }

  const auto codec = normpack::make_codec({"subdivision", "covering-17", 16});
  // The normal field of every vertex: its address and the vertex's size.
  const normpack::StridedFloat3 normals_in{reinterpret_cast<const std::byte*>(&sphere[0].normal), sizeof(Vertex),
                                           sphere.size()};
  std::vector<std::uint32_t> codes(sphere.size());
  if (!codec->encode(normals_in, codes).ok()) return 1;

  // The buffer a decoder fills: positions and uvs already there, normals
  // from the codes.
  std::vector<Vertex> buffer = sphere;
  for (Vertex& v : buffer) v.normal = {0, 0, 0};
  const normpack::MutableStridedFloat3 normals_out{reinterpret_cast<std::byte*>(&buffer[0].normal), sizeof(Vertex),
                                                   buffer.size()};
  if (!codec->decode(codes, normals_out).ok()) return 1;

  const double allowed = codec->error_bound() + codec->float_allowance();
  double worst = 0;
  for (std::size_t i = 0; i < buffer.size(); ++i) {
    const Vertex &a = sphere[i], &b = buffer[i];
    if (std::memcmp(&a.position, &b.position, sizeof a.position) != 0 || a.u != b.u || a.v != b.v) {
      std::fprintf(stderr, "vertex %zu: the decode wrote outside the normal field\n", i);
      return 1;
    }
    worst = std::fmax(worst, normpack::angle_between(normpack::to_vec3(a.normal), normpack::to_vec3(b.normal)));
  }
  std::printf("%zu vertices of %zu bytes, codec %s: max error %.6f degrees, allowed %.6f\n", buffer.size(),
              sizeof(Vertex), codec->name().c_str(), normpack::degrees(worst), normpack::degrees(allowed));
  return worst <= allowed ? 0 : 1;
}
