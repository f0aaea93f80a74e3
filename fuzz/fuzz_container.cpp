// Fuzz target: the .npk decoder (inspect_npk, read_npk) on arbitrary bytes.
// Bad input must throw NpkError and nothing else; what decodes must be
// self-consistent and write out as a mesh.
#include <span>
#include <string>

#include "fuzz_common.hpp"
#include "normpack/container.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace normpack;
  const auto bytes = std::as_bytes(std::span(data, size));
  NpkReadOptions options;
  options.max_section_bytes = std::uint64_t{1} << 24;  // keep each run small
  options.max_bits = 20;                              // codecs with tables of up to 2^20 directions
  options.max_memory = std::uint64_t{1} << 28;        // a bomb is refused, not decoded
  NpkInfo info;
  try {
    info = inspect_npk(bytes, options);
  } catch (const NpkError&) {
    return 0;
  }
  NORMPACK_FUZZ_CHECK(info.invalid_count <= info.normal_count);
  NORMPACK_FUZZ_CHECK(info.file_bytes == size);
  try {
    const NpkContent c = read_npk(bytes, options);
    NORMPACK_FUZZ_CHECK(c.normals.size() == c.info.normal_count);
    NORMPACK_FUZZ_CHECK(c.invalid.size() == c.info.invalid_count);
    NORMPACK_FUZZ_CHECK(c.mesh.has_value() == c.info.has_mesh);
    if (c.mesh) {
      NORMPACK_FUZZ_CHECK(c.mesh->has_normals());
      (void)write_ply_to_string(*c.mesh, PlyEncoding::ascii);
    }
  } catch (const NpkError&) {
  }
  return 0;
}
