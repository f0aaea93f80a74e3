// The methods that cut each cube face (cube_faces.hpp) into an n x n grid
// of cells, n = floor(sqrt(2^b / 6)), and code a direction by its face and
// cell, code = face * n^2 + i * n + j, the cell's centre as its direction:
// Cube (cells uniform in the face coordinate) and BIFS (uniform in its
// angle). `Warp` says where cell i's centre lies and which cell a face
// coordinate falls in:
//   static double centre(std::uint32_t i, std::uint32_t n);  // in (-1, 1)
//   static std::uint32_t cell(double u, std::uint32_t n);    // in [0, n)
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "codecs/comparison/cube_faces.hpp"
#include "codecs/factories.hpp"
#include "codecs/common/hull_bound_codec.hpp"

namespace normpack {

template <class Warp>
class CubeGridCodec final : public HullBoundCodec {
 public:
  CubeGridCodec(std::string method, unsigned bits, std::uint32_t n)
      : HullBoundCodec(std::move(method), "", bits, 6ull * n * n), n_(n) {}

  bool is_valid(std::uint32_t code) const override { return code < 6ull * n_ * n_; }

  Vec3 direction(std::uint32_t code) const override {
    const std::uint32_t nn = n_ * n_, face = code / nn, i = (code % nn) / n_, j = code % n_;
    return cube_faces::from_face(face, Warp::centre(i, n_), Warp::centre(j, n_));
  }

  // The method's own encoder: the face of the largest component, then each
  // face coordinate's cell (not the nearest code near cube edges).
  std::uint32_t encode_unit(Vec3 n) const override {
    const auto p = cube_faces::to_face(n);
    return p.face * n_ * n_ + Warp::cell(p.u, n_) * n_ + Warp::cell(p.v, n_);
  }

 private:
  std::uint32_t n_;
};

// The codec of `method` at spec.bits (3 to 32).
template <class Warp>
std::unique_ptr<Codec> make_cube_grid_codec(const std::string& method, const CodecSpec& spec) {
  if (spec.bits < 3 || spec.bits > 32) throw bits_range_error(method, 3, 32, spec.bits);
  const auto n = static_cast<std::uint32_t>(std::floor(std::sqrt(std::ldexp(1.0, static_cast<int>(spec.bits)) / 6)));
  return std::make_unique<CubeGridCodec<Warp>>(method, spec.bits, n);
}

}  // namespace normpack
