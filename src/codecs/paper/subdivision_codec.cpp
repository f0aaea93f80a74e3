// The subdivision method: Griffith, Koutek and Post 2007, section 4.2,
// Algorithm 3 (COMPRESS_SUBDIVISION).
//
// The code is the index of a vertex of the level-l refinement in the normal
// table (numbering: refine.hpp, SubdivisionMesh). Decoding is one table
// lookup.
//
// Encoding returns the nearest vertex, always: what Algorithm 3 returns when
// every refined face is acute (Theorem 3), and nearer than it otherwise, by
// the exact nearest-vertex grid search of nearest_grid.hpp (its error is at
// most eps_max: the nearest vertex is at least as near as the nearest
// vertex of the face holding the input). Its candidate lists are gathered
// through the subdivision hierarchy, which prunes every face too far from a
// block of cells with a radius per level.
#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "codecs/factories.hpp"
#include "codecs/common/find_face.hpp"
#include "codecs/common/nearest_grid.hpp"
#include "kernels/lookup_decode.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "normpack/research/refine.hpp"
#include "util/once_isolated.hpp"

namespace normpack {
namespace {

inline double chord2(Vec3 n, Vec3 v) {
  const double dx = n.x - v.x, dy = n.y - v.y, dz = n.z - v.z;
  return (dx * dx + dy * dy) + dz * dz;
}


// The vertices near a cap, through the hierarchy: per level, a radius about
// each face's first vertex that holds the face, so that a face farther than
// the query plus that radius holds no vertex within the query, nor do its
// children (they tile it).
//
// The radius is the farthest any point of the face lies from its first
// vertex a. When the other two vertices are within 90 degrees of a, that is
// the farther of them (the directions within an angle under 90 degrees of a
// make a convex cone, which then holds the face); otherwise it can be a point
// inside the far edge: a tetrahedron's face reaches 125.3 degrees from a at
// the far edge's midpoint, with 109.5-degree edges. Taking the farther
// vertex there pruned faces that held the nearest vertex, so that 14- to
// 24-bit subdivision on the tetrahedron encoded far beyond its bound.
struct HierarchyQuery {
  const SubdivisionMesh* mesh;
  std::shared_ptr<std::vector<double>> level_radius;

  explicit HierarchyQuery(const SubdivisionMesh& m)
      : mesh(&m), level_radius(std::make_shared<std::vector<double>>(m.level() + 1)) {
    for (int l = 0; l <= m.level(); ++l) {
      const auto& faces = m.faces[l];
      const double r = tbb::parallel_reduce(
          tbb::blocked_range<std::size_t>(0, faces.size(), 4096), 0.0,
          [&](const tbb::blocked_range<std::size_t>& range, double most) {
            for (std::size_t f = range.begin(); f != range.end(); ++f) {
              const Vec3 a = m.vertices[faces[f][0]], b = m.vertices[faces[f][1]], c = m.vertices[faces[f][2]];
              const double c2 = std::max(chord2(a, b), chord2(a, c));
              double reach = 2 * std::asin(std::min(1.0, 0.5 * std::sqrt(c2)));
              if (!(c2 < 2))  // a vertex at 90 degrees or more: the far edge's farthest point
                reach = std::max(reach, std::numbers::pi - distance_to_arc(-a, b, c));
              most = std::max(most, reach);
            }
            return most;
          },
          [](double x, double y) { return std::max(x, y); });
      (*level_radius)[l] = r + CubeGrid::kAngleMargin;
    }
  }

  // Every direction is within this of a vertex (of its leaf face).
  double leaf_radius() const { return level_radius->back(); }

  void operator()(Vec3 center, double radius, std::vector<std::uint32_t>& out) const {
    const int levels = mesh->level();
    // Per level, the squared chord beyond which a face's first vertex puts
    // the face out of reach (angle > radius + the level's radius), rounded
    // up by far more than its rounding: one product per face, not an asin.
    std::vector<double> beyond(levels + 1);
    for (int l = 0; l <= levels; ++l) beyond[l] = chord2_bound(radius + (*level_radius)[l]);
    std::vector<std::pair<int, std::uint32_t>> stack;
    for (std::uint32_t f = 0; f < mesh->faces[0].size(); ++f) stack.push_back({0, f});
    while (!stack.empty()) {
      const auto [l, f] = stack.back();
      stack.pop_back();
      const Triangle& t = mesh->faces[l][f];
      if (chord2(center, mesh->vertices[t[0]]) > beyond[l]) continue;
      if (l == levels) out.insert(out.end(), t.begin(), t.end());
      else
        for (std::uint32_t k = 0; k < 4; ++k) stack.push_back({l + 1, 4 * f + k});
    }
  }
};

class SubdivisionCodec final : public CodecCore {
 public:
  SubdivisionCodec(Polyhedron base, unsigned bits, int level)
      : CodecCore("subdivision", base.name, bits, subdivision_vertex_count(base.faces.size(), level)),
        mesh_(subdivide(base, level)),
        table_(simd::lookup_table(mesh_.vertices)),
        nearest_(mesh_.vertices, table_, [this] {
          HierarchyQuery query(mesh_);
          const double covering = query.leaf_radius();
          return NearestVertexGrid::Source{covering, std::move(query)};
        }) {}

  int level() const { return mesh_.level(); }

  double error_bound() const override { return certificate().error_bound; }
  // The grid search returns the nearest vertex whatever the faces' shapes.
  bool encodes_nearest() const override { return true; }
  bool is_valid(std::uint32_t code) const override { return code < mesh_.vertices.size(); }
  Vec3 direction(std::uint32_t code) const override { return mesh_.vertices[code]; }

  // The scalar reference of the SIMD kernel (kernels/lookup_decode.cpp).
  std::uint32_t encode_unit(Vec3 n) const override { return nearest_.nearest(n); }

 protected:
  void encode_strided(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                      EncodeReport& report) const override {
    nearest_.encode_batch(in, stride, count, out, report);
  }

  void decode_strided(const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                      DecodeReport& report, bool streaming) const override {
    simd::lookup_decode_blocks(*this, table_, in, count, out, stride, report, streaming);
  }

 private:
  const Certificate& certificate() const {
    call_once_isolated(certified_, [&] { certificate_ = certify_mesh(mesh_.vertices, mesh_.faces.back()); });
    return certificate_;
  }

  SubdivisionMesh mesh_;
  HugePageVector<float> table_;  // the vertices as floats (simd::lookup_table)
  NearestVertexGrid nearest_;
  mutable std::once_flag certified_;
  mutable Certificate certificate_;
};

}  // namespace

std::unique_ptr<Codec> make_subdivision_codec(const CodecSpec& spec) {
  if (spec.base.empty()) throw std::invalid_argument("the subdivision method needs a base polyhedron (--base)");
  Polyhedron base = make_polyhedron(spec.base);
  const auto level = subdivision_level_for_bits(base.faces.size(), spec.bits);
  constexpr unsigned kMaxBits = 24;
  if (!level || spec.bits > kMaxBits) {
    unsigned lo = 1;
    while (!subdivision_level_for_bits(base.faces.size(), lo)) ++lo;
    throw std::invalid_argument("subdivision on " + spec.base + " takes " + std::to_string(lo) + " to " +
                                std::to_string(kMaxBits) + " bits, not " + std::to_string(spec.bits));
  }
  return std::make_unique<SubdivisionCodec>(std::move(base), spec.bits, *level);
}

}  // namespace normpack
