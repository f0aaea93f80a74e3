// The nearest-vertex encode of the subdivision codec (and of the lattice
// codecs' labelled batches): the nearest of the vertices that the cube-map
// cell of the input lists (NearestVertexGrid, codecs/common/nearest_grid.hpp),
// decided in float and kept only where the float chords show the nearest
// clearly (ClearlyNearer), else deferred. The scalar reference is
// NearestVertexGrid::nearest (codecs/common/nearest_grid.cpp), which the
// codec's encode_unit calls. Kernel: nearest_vertex_encode.cpp
// (block_loops.hpp has the contract).
#pragma once

#include <cstddef>
#include <cstdint>

namespace normpack::simd {

struct SubdivisionTables {
  const float* floats = nullptr;  // the vertices as floats, x, y, z each, one float of padding after (lookup_table)
  std::int32_t resolution = 0;  // CubeGrid
  const std::uint32_t* offsets = nullptr;
  const std::uint32_t* items = nullptr;  // candidate vertices per cell
  // When every list fits, the lists also as fixed slots: kSlots x (x, y, z,
  // index bits) per cell, one 64-byte line, unused slots at (4, 4, 4) (never
  // nearest); a cell whose list does not fit has NaN for slot 0's x and its
  // lanes go to the reference.
  const float* slots = nullptr;
  // What the exact squared chords of the nearest and the second must differ
  // by, beyond the float error, for a lane to be kept (ClearlyNearer's slack).
  float tie_slack = 1e-14f;
};
constexpr int kSlots = 4;

// Encode `count` float triples (x, y, z interleaved, contiguous).
std::size_t subdivision_encode(const SubdivisionTables& t, const float* xyz, std::size_t count, std::uint32_t* out,
                               std::uint32_t* deferred);

}  // namespace normpack::simd
