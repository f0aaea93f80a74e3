// The dense numbering of the frequency-d barycentric lattice of a base
// polyhedron (include/normpack/research/dense.hpp, docs/codes.md), shared by the
// dense-barycentric codec (directions computed) and the geodesic codec
// (directions from a table). Immutable after construction.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <vector>

#include "codecs/common/find_face.hpp"
#include "normpack/research/dense.hpp"
#include "normpack/research/refine.hpp"

namespace normpack {

// Integer weights of one lattice point on a canonical face's vertices.
using LatticeWeights = std::array<std::int64_t, 3>;

class DenseLattice {
 public:
  DenseLattice(const Polyhedron& base, std::uint32_t d)
      : d_(d), vertices_(base.vertices), locator_(base), faces_(canonical_faces(base)) {
    const std::uint64_t F = faces_.size();
    v0_ = vertices_.size();
    interior_ = std::uint64_t{d_ - 1} * (d_ >= 2 ? d_ - 2 : 0) / 2;
    first_face_code_ = v0_ + 3 * F / 2 * (d_ - 1);
    if (v0_ != F / 2 + 2)
      throw std::invalid_argument("base " + base.name + " is not a closed triangulated sphere (V = F/2 + 2)");
    for (const CanonicalFace& f : faces_) {
      const double s = triple(f.v[0], f.v[1], f.v[2]) > 0 ? 1.0 : -1.0;
      weights_.push_back({s * cross(f.v[1], f.v[2]), s * cross(f.v[2], f.v[0]), s * cross(f.v[0], f.v[1])});
    }
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> index;  // iterates sorted by (p, q)
    for (const CanonicalFace& f : faces_)
      for (int z = 0; z < 3; ++z) index[edge_opposite(f, z)] = 0;
    if (index.size() != 3 * F / 2)
      throw std::invalid_argument("base " + base.name + " has " + std::to_string(index.size()) + " edges, not 3F/2");
    for (auto& [e, i] : index) {
      i = static_cast<std::uint32_t>(edges_.size());
      edges_.push_back(e);
    }
    edge_faces_.assign(edges_.size(), {UINT32_MAX, UINT32_MAX});
    vertex_faces_.resize(v0_);
    for (std::uint32_t f = 0; f < F; ++f) {
      std::array<std::uint32_t, 3> fe{};
      for (int z = 0; z < 3; ++z) {
        fe[z] = index[edge_opposite(faces_[f], z)];
        auto& ef = edge_faces_[fe[z]];
        (ef[0] == UINT32_MAX ? ef[0] : ef[1]) = f;
        vertex_faces_[faces_[f].id[z]].push_back(f);
      }
      face_edges_.push_back(fe);
    }
  }

  std::uint32_t d() const { return d_; }
  std::uint64_t codes() const { return first_face_code_ + faces_.size() * interior_; }
  const std::vector<CanonicalFace>& faces() const { return faces_; }
  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges() const { return edges_; }  // (p, q), p < q
  std::uint64_t first_face_code() const { return first_face_code_; }
  std::uint64_t interior_count() const { return interior_; }  // lattice points inside each face
  const GridFaceLocator& locator() const { return locator_; }
  const std::vector<std::array<Vec3, 3>>& weights() const { return weights_; }  // per face: the edge-plane weight vectors

  // The exact direction of lattice point w of face f (refine.hpp).
  Vec3 point(std::uint32_t f, const LatticeWeights& w) const {
    return barycentric_point(faces_[f], static_cast<double>(w[0]), static_cast<double>(w[1]),
                             static_cast<double>(w[2]));
  }

  // One representation (face, weights) of a valid code, O(1), and the
  // direction it decodes to (bit-identical from every face holding it).
  std::uint32_t face_of(std::uint32_t code, LatticeWeights& w) const {
    if (code < v0_) {
      const std::uint32_t f = vertex_faces_[code][0];
      w = {0, 0, 0};
      for (int s = 0; s < 3; ++s)
        if (faces_[f].id[s] == code) w[s] = d_;
      return f;
    }
    if (code < first_face_code_) {
      const std::uint64_t r = code - v0_;
      const std::uint32_t e = static_cast<std::uint32_t>(r / (d_ - 1));
      const std::int64_t t = static_cast<std::int64_t>(r % (d_ - 1)) + 1;
      const std::uint32_t f = edge_faces_[e][0];
      w = {0, 0, 0};
      for (int s = 0; s < 3; ++s) {
        if (faces_[f].id[s] == edges_[e].first) w[s] = d_ - t;
        if (faces_[f].id[s] == edges_[e].second) w[s] = t;
      }
      return f;
    }
    const std::uint64_t r = code - first_face_code_;
    const auto jk = dense_interior_unrank(r % interior_);
    w = {static_cast<std::int64_t>(d_ - jk.j - jk.k), static_cast<std::int64_t>(jk.j), static_cast<std::int64_t>(jk.k)};
    return static_cast<std::uint32_t>(r / interior_);
  }

  // A valid code as a record: one of faces, then edges, then base vertices
  // (records() in all), the three base vertices it weighs, and their
  // integer weights: the canonical face with (d - j - k, j, k) for a point
  // inside it, (p, q, q) with (d - t, t, 0) for point t of edge (p, q), and
  // (v, v, v) with (d, 0, 0) for base vertex v. direction() is that weighted
  // sum, normalised; the float decode (kernels/lattice_decode.hpp, DenseTables) reads
  // the same records.
  struct Record {
    std::uint32_t index;
    LatticeWeights w;
  };
  std::uint64_t records() const { return faces_.size() + edges_.size() + v0_; }
  std::array<std::uint32_t, 3> record_vertices(std::uint64_t index) const {
    const std::uint64_t F = faces_.size(), E = edges_.size();
    if (index < F) return {faces_[index].id[0], faces_[index].id[1], faces_[index].id[2]};
    if (index < F + E) return {edges_[index - F].first, edges_[index - F].second, edges_[index - F].second};
    const auto v = static_cast<std::uint32_t>(index - F - E);
    return {v, v, v};
  }
  Record record(std::uint32_t code) const {
    const std::int64_t d = d_;
    const std::uint64_t F = faces_.size(), E = edges_.size();
    if (code < v0_) return {static_cast<std::uint32_t>(F + E + code), {d, 0, 0}};
    if (code < first_face_code_) {
      const std::uint64_t r = code - v0_;
      const auto t = static_cast<std::int64_t>(r % (d_ - 1)) + 1;
      return {static_cast<std::uint32_t>(F + r / (d_ - 1)), {d - t, t, 0}};
    }
    const std::uint64_t r = code - first_face_code_;
    const auto jk = dense_interior_unrank(r % interior_);
    return {static_cast<std::uint32_t>(r / interior_),
            {d - static_cast<std::int64_t>(jk.j + jk.k), static_cast<std::int64_t>(jk.j), static_cast<std::int64_t>(jk.k)}};
  }

  Vec3 direction(std::uint32_t code) const {
    const Record r = record(code);
    const std::array<std::uint32_t, 3> id = record_vertices(r.index);
    return barycentric_point(CanonicalFace{{id[0], id[1], id[2]}, {vertices_[id[0]], vertices_[id[1]], vertices_[id[2]]}},
                             static_cast<double>(r.w[0]), static_cast<double>(r.w[1]), static_cast<double>(r.w[2]));
  }

  // The code of lattice point w (weights on face f's canonical vertices).
  std::uint32_t code_of(std::uint32_t f, const LatticeWeights& w) const {
    const CanonicalFace& face = faces_[f];
    const int zeros = (w[0] == 0) + (w[1] == 0) + (w[2] == 0);
    if (zeros == 2) return face.id[w[0] != 0 ? 0 : w[1] != 0 ? 1 : 2];
    if (zeros == 1) {
      const int z = w[0] == 0 ? 0 : w[1] == 0 ? 1 : 2;
      const std::int64_t t = w[z == 2 ? 1 : 2];  // weight on q, the larger vertex index
      return static_cast<std::uint32_t>(v0_ + std::uint64_t{face_edges_[f][z]} * (d_ - 1) +
                                        static_cast<std::uint64_t>(t - 1));
    }
    return static_cast<std::uint32_t>(first_face_code_ + std::uint64_t{f} * interior_ +
                                      dense_interior_rank(static_cast<std::uint64_t>(w[1]),
                                                          static_cast<std::uint64_t>(w[2])));
  }

  // Every (face, weights) naming `code`: one for a face point, two for an
  // edge point, the incident faces for a base vertex. Appends to `out`.
  void representations(std::uint32_t code, std::vector<std::pair<std::uint32_t, LatticeWeights>>& out) const {
    LatticeWeights w;
    const std::uint32_t f = face_of(code, w);
    if (code >= first_face_code_) {
      out.push_back({f, w});
      return;
    }
    const std::vector<std::uint32_t>& fs =
        code < v0_ ? vertex_faces_[code] : std::vector<std::uint32_t>{edge_faces_[(code - v0_) / (d_ - 1)][0],
                                                                     edge_faces_[(code - v0_) / (d_ - 1)][1]};
    for (std::uint32_t g : fs) {
      LatticeWeights m{0, 0, 0};
      for (int s = 0; s < 3; ++s)
        for (int k = 0; k < 3; ++k)
          if (faces_[g].id[s] == faces_[f].id[k]) m[s] = w[k];
      out.push_back({g, m});
    }
  }

  // The base face holding unit n (FIND_FACE, in O(1) through the grid, which
  // returns the scan's face for every input), and the up to three lattice
  // points of the lattice triangle holding its central projection (the
  // paper's Algorithm 4, with the rounding cases next to a lattice point).
  std::uint32_t cell(Vec3 n, LatticeWeights cand[3], int& count) const {
    const std::uint32_t f = static_cast<std::uint32_t>(locator_.find(n));
    const auto& e = weights_[f];
    const double w[3] = {std::max(0.0, dot(e[0], n)), std::max(0.0, dot(e[1], n)), std::max(0.0, dot(e[2], n))};
    const double sum = w[0] + w[1] + w[2];
    const std::int64_t d = d_;
    LatticeWeights fl;
    for (int k = 0; k < 3; ++k) {
      const double scaled = sum > 0 ? w[k] * static_cast<double>(d) / sum : static_cast<double>(d) / 3;
      fl[k] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(scaled)), 0, d);
    }
    count = 0;
    auto add = [&](int a, int b, int c) {
      const LatticeWeights q{fl[0] + a, fl[1] + b, fl[2] + c};
      if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] + q[1] + q[2] != d) return;
      cand[count++] = q;
    };
    switch (d - (fl[0] + fl[1] + fl[2])) {
      case 0: add(0, 0, 0); break;
      case 1: add(1, 0, 0); add(0, 1, 0); add(0, 0, 1); break;
      case 2: add(0, 1, 1); add(1, 0, 1); add(1, 1, 0); break;
      case 3: add(1, 1, 1); break;
      default: add(-1, 0, 0); add(0, -1, 0); add(0, 0, -1); break;
    }
    if (count == 0) cand[count++] = {d, 0, 0};  // cannot happen; keep the encoder total
    return f;
  }

 private:
  static std::pair<std::uint32_t, std::uint32_t> edge_opposite(const CanonicalFace& f, int z) {
    return z == 0 ? std::pair{f.id[1], f.id[2]} : z == 1 ? std::pair{f.id[0], f.id[2]} : std::pair{f.id[0], f.id[1]};
  }

  std::uint32_t d_;
  std::vector<Vec3> vertices_;
  GridFaceLocator locator_;
  std::vector<CanonicalFace> faces_;
  std::vector<std::array<Vec3, 3>> weights_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges_;  // sorted (p, q), p < q
  std::vector<std::array<std::uint32_t, 2>> edge_faces_;       // the two faces of each edge
  std::vector<std::vector<std::uint32_t>> vertex_faces_;       // faces around each base vertex
  std::vector<std::array<std::uint32_t, 3>> face_edges_;       // per face, per slot z: the edge opposite z
  std::uint64_t v0_ = 0, interior_ = 0, first_face_code_ = 0;
};

}  // namespace normpack
