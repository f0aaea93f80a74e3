// PLY written piece by piece, for outputs larger than one copy of the mesh
// should take (not installed): the .npk writer streams a mesh section
// straight from the mesh, and the command line a decoded mesh to its file.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <limits>
#include <string_view>

#include "normpack/mesh.hpp"

namespace normpack::mesh_detail {

// Receives the file in order, in pieces of about 1 MiB.
using PlyOut = std::function<void(std::string_view piece)>;

// Properties to write as if the element did not have them (the .npk writer
// stores the normals apart): indices into element `element`'s properties.
struct PlySkip {
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::size_t element = kNone;
  std::array<std::size_t, 3> properties{kNone, kNone, kNone};
};

// write_ply's bytes (with `skip`'s properties left out: the bytes that
// erasing them from a copy and writing that would give), and its checks
// and errors, before any byte goes out. O(mesh size) time, O(1) memory
// beyond the pieces.
void write_ply_pieces(const Mesh& mesh, PlyEncoding encoding, const PlyOut& out, const PlySkip& skip = {});

}  // namespace normpack::mesh_detail
