// The BIFS method: MPEG-4 BInary Format for Scenes (ISO/IEC 14496-11,
// normal quantization; also QSplat, Rusinkiewicz and Levoy 2000), as
// Griffith et al. 2007 compare it in Table 3: points on the faces of the
// cube with non-linearly warped coordinates.
//
// The warp: a face coordinate u = n[k+1] / |n[k]| in [-1, 1] is mapped to
// w = (4 / pi) atan(u), also in [-1, 1], and w is quantized uniformly; the
// decoder maps back with u = tan(w pi / 4). Equal steps in w are equal
// angles seen from the cube centre, which evens out the cells near the cube
// edges that the linear Cube method leaves large. Lines of constant w are
// great circles, so each cell is a spherical quadrilateral.
//
// Left open by the paper, and chosen here (to meet its 64,896 at 16 bits):
// - BIFS stores a 3-bit orientation and two nbBits fields; the paper's
//   count is 6 * 104^2, the largest n x n grid per face that fits 16 bits,
//   so, as for Cube, n = floor(sqrt(2^b / 6)) cells per face coordinate,
//   cell centres as representatives (no shared edge points), code
//   face * n^2 + i * n + j; codes from 6 n^2 up are invalid.
// - The encoder floors w to its cell (the method's own, not a nearest
//   search).
#include <algorithm>
#include <cmath>

#include "codecs/comparison/cube_grid_codec.hpp"

namespace normpack {
namespace {

// Cells uniform in w = (4 / pi) atan(u); a coordinate is floored to its cell.
struct AngleWarp {
  static double centre(std::uint32_t i, std::uint32_t n) { return std::tan(((2.0 * i + 1.0) / n - 1.0) * (kPi / 4)); }
  static std::uint32_t cell(double u, std::uint32_t n) {
    const double w = std::atan(u) * (4 / kPi);
    const double t = std::floor((w + 1.0) * 0.5 * n);
    return static_cast<std::uint32_t>(std::clamp(t, 0.0, static_cast<double>(n - 1)));
  }
};

}  // namespace

std::unique_ptr<Codec> make_bifs_codec(const CodecSpec& spec) { return make_cube_grid_codec<AngleWarp>("bifs", spec); }

}  // namespace normpack
