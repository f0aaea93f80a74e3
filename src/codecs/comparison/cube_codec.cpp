// The Cube method: Ahn, Kim and Ho 2006 (cited by Griffith et al. 2007 as
// [AKH06], Table 3 "Cube"): a regular grid of points on the faces of the
// unit cube, projected onto the sphere.
//
// Left open by the description, and chosen here (so that the paper's
// Table 3 count is met exactly, 64,896 at 16 bits):
// - n x n cells per face with n = floor(sqrt(2^b / 6)), the largest grid
//   whose six faces fit b bits; the representative of a cell is its centre,
//   so no point lies on a cube edge and no two faces share a point:
//   6 n^2 distinct directions (6 * 104^2 = 64,896 at 16 bits).
// - Code layout: face * n^2 + i * n + j (face order of cube_faces.hpp,
//   i the cell along the first face coordinate, j along the second);
//   codes from 6 n^2 up are invalid.
// - The encoder is the method's own: the face of the largest component,
//   then each face coordinate floored to its cell. That is not the
//   nearest code near cube edges (cells there are far from square on the
//   sphere).
#include <algorithm>
#include <cmath>

#include "codecs/comparison/cube_grid_codec.hpp"

namespace normpack {
namespace {

// Cells uniform in the face coordinate u; a coordinate is floored to its cell.
struct LinearWarp {
  static double centre(std::uint32_t i, std::uint32_t n) { return (2.0 * i + 1.0) / n - 1.0; }
  static std::uint32_t cell(double u, std::uint32_t n) {
    const double t = std::floor((u + 1.0) * 0.5 * n);
    return static_cast<std::uint32_t>(std::clamp(t, 0.0, static_cast<double>(n - 1)));
  }
};

}  // namespace

std::unique_ptr<Codec> make_cube_codec(const CodecSpec& spec) { return make_cube_grid_codec<LinearWarp>("cube", spec); }

}  // namespace normpack
