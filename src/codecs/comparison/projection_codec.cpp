// The Projection method of Isenburg and Snoeyink 2002 (Griffith et al.
// 2007, Table 3 "Projection"): keep which component is largest in magnitude
// and its sign, and quantize the other two, the two smallest, uniformly;
// the decoder recovers the largest as sqrt(1 - a^2 - b^2).
//
// Code layout: face = 2k + (negative) in the top 3 bits (k the axis of the
// largest component; faces 6 and 7 invalid), then a (the component after k,
// cyclically) in ka = ceil((b - 3) / 2) bits and b (the one after that) in
// kb = floor((b - 3) / 2) bits: a = -r + 2r i / (2^ka - 1), i = 0 .. 2^ka - 1,
// likewise b, with r = 1/sqrt 2, the largest value the two smallest
// components can take.
//
// Left open by the paper, and chosen here:
// - The range [-1/sqrt 2, 1/sqrt 2] with both ends on the grid, and the odd
//   bit to the first component. (The paper's 41,712 directions at 16 bits
//   are not this layout's 41,640 plus its boundary cells; its exact layout is
//   not given.)
// - A code is valid when some input can reach it: its rounding cell holds a
//   point where both of a, b are at most the largest component, i.e. with
//   a0, b0 the cell's corner nearest the origin (in magnitude),
//   a0^2 + b0^2 + max(a0, b0)^2 <= 1. Valid codes decode to distinct
//   directions; unique_normals() counts them.
// - The encoder rounds a and b to the nearest grid value (ties away from
//   zero); the face is the largest component's (ties to the lower axis).
#include <algorithm>
#include <cmath>

#include "codecs/comparison/cube_faces.hpp"
#include "codecs/factories.hpp"
#include "codecs/common/hull_bound_codec.hpp"

namespace normpack {
namespace {

const double kR = 1 / std::sqrt(2.0);

struct Axis {
  unsigned bits;
  std::uint32_t levels;  // 2^bits
  double value(std::uint32_t i) const { return -kR + 2 * kR * i / (levels - 1); }
  double half_step() const { return kR / (levels - 1); }
  std::uint32_t round(double a) const {
    const double t = std::round((a + kR) / (2 * kR) * (levels - 1));
    return static_cast<std::uint32_t>(std::clamp(t, 0.0, static_cast<double>(levels - 1)));
  }
  double inner(std::uint32_t i) const { return std::max(std::abs(value(i)) - half_step(), 0.0); }
};

bool reachable(double a0, double b0) {
  const double m = std::max(a0, b0);
  return a0 * a0 + b0 * b0 + m * m <= 1;
}

class ProjectionCodec final : public HullBoundCodec {
 public:
  ProjectionCodec(unsigned bits, Axis a, Axis b)
      : HullBoundCodec("projection", "", bits, 6 * count_valid(a, b)), a_(a), b_(b) {}

  bool is_valid(std::uint32_t code) const override {
    if (std::uint64_t{code} >> (3 + a_.bits + b_.bits)) return false;
    const std::uint32_t face = code >> (a_.bits + b_.bits);
    const std::uint32_t i = (code >> b_.bits) & (a_.levels - 1), j = code & (b_.levels - 1);
    return face < 6 && reachable(a_.inner(i), b_.inner(j));
  }

  Vec3 direction(std::uint32_t code) const override {
    const std::uint32_t face = code >> (a_.bits + b_.bits);
    const std::uint32_t i = (code >> b_.bits) & (a_.levels - 1), j = code & (b_.levels - 1);
    const double a = a_.value(i), b = b_.value(j);
    const double c = std::sqrt(std::max(0.0, 1 - a * a - b * b));
    const int k = static_cast<int>(face / 2);
    double v[3];
    v[k] = (face & 1) ? -c : c;
    v[(k + 1) % 3] = a;
    v[(k + 2) % 3] = b;
    return normalized(Vec3{v[0], v[1], v[2]});
  }

  std::uint32_t encode_unit(Vec3 n) const override {
    const auto p = cube_faces::to_face(n);  // only for the face: the largest component and its sign
    const int k = static_cast<int>(p.face / 2);
    const double a = cube_faces::component(n, (k + 1) % 3), b = cube_faces::component(n, (k + 2) % 3);
    return (p.face << (a_.bits + b_.bits)) | (a_.round(a) << b_.bits) | b_.round(b);
  }

 private:
  // Valid (i, j) of one face; each row's valid j form one run around the
  // middle, so a row is counted by stepping in from the ends.
  static std::uint64_t count_valid(const Axis& a, const Axis& b) {
    std::uint64_t total = 0;
    for (std::uint32_t i = 0; i < a.levels; ++i) {
      const double a0 = a.inner(i);
      // b.inner(j) is symmetric and decreasing towards the middle: find the
      // first j from the low end that is reachable, by bisection.
      std::uint32_t lo = 0, hi = b.levels / 2;  // [lo, hi): the answer lies in [0, levels/2]
      if (!reachable(a0, b.inner(b.levels / 2 - 1 + (b.levels == 1)))) continue;
      while (lo < hi) {
        const std::uint32_t mid = (lo + hi) / 2;
        if (reachable(a0, b.inner(mid))) hi = mid;
        else lo = mid + 1;
      }
      total += b.levels - 2 * lo;
    }
    return total;
  }
  Axis a_, b_;
};

}  // namespace

std::unique_ptr<Codec> make_projection_codec(const CodecSpec& spec) {
  if (spec.bits < 5 || spec.bits > 32) throw bits_range_error("projection", 5, 32, spec.bits);
  const unsigned rest = spec.bits - 3, kb = rest / 2, ka = rest - kb;
  return std::make_unique<ProjectionCodec>(spec.bits, Axis{ka, 1u << ka}, Axis{kb, 1u << kb});
}

}  // namespace normpack
