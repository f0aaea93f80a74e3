// Encodes a mesh's vertex normals with one codec and says what it costs.
//
//   example_encode_mesh_normals MESH.ply
//
// Reads the mesh (PLY, OBJ or OFF), takes its normals or, when it has none,
// computes them from its faces, encodes them with the paper's barycentric
// codec on the covering-34 base at 16 bits, and prints how many normals
// there are, the bits of a code, the certified bound in degrees, and the
// bytes of the codes and of an .npk file holding them. Then it decodes the
// codes and exits 1 if a normal came back further from its input than the
// bound allows.
#include <cmath>
#include <cstdio>
#include <vector>

#include <normpack/normpack.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s MESH\n", argv[0]);
    return 2;
  }
  const normpack::Mesh mesh = normpack::read_mesh(argv[1]);
  // The Stanford bunny of examples/ has no normals: area-weighted ones from
  // its triangles. A vertex on no triangle gets (0, 0, 0), which has no
  // direction: the encode report counts it and its code is 0.
  const std::vector<normpack::Float3> normals =
      mesh.has_normals() ? mesh.normals() : normpack::compute_vertex_normals(mesh).normals;

  const auto codec = normpack::make_codec({"barycentric", "covering-34", 16});
  std::vector<std::uint32_t> codes(normals.size());
  const normpack::EncodeReport report = codec->encode(normals, codes);

  const std::size_t code_bytes = (normals.size() * codec->bits() + 7) / 8;
  const std::size_t npk_bytes = normpack::write_npk(*codec, normals).size();
  std::printf("%zu normals (%zu without a direction), codec %s: %u bits a normal, certified bound %.6f degrees\n",
              normals.size(), report.invalid_count, codec->name().c_str(), codec->bits(),
              normpack::degrees(codec->error_bound()));
  std::printf("%zu bytes of codes bit-packed, %zu bytes as an .npk file, %zu bytes as float32 xyz\n", code_bytes,
              npk_bytes, 12 * normals.size());

  // Every normal with a direction comes back within the bound, float
  // rounding included.
  std::vector<normpack::Float3> decoded(normals.size());
  codec->decode(codes, decoded);
  const double allowed = codec->error_bound() + codec->float_allowance();
  double worst = 0;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    if (!normpack::unit_direction(normpack::to_vec3(normals[i]))) continue;
    worst = std::fmax(worst, normpack::angle_between(normpack::to_vec3(normals[i]), normpack::to_vec3(decoded[i])));
  }
  std::printf("measured max error %.6f degrees\n", normpack::degrees(worst));
  return normals.size() == mesh.vertex_count() && worst <= allowed ? 0 : 1;
}
