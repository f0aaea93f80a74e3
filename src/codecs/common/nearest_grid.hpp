// Exact nearest-vertex search over a fixed set of unit vectors, in O(1):
// the encoder of every codec whose code indexes a table of directions
// (subdivision, the stored table, geodesic).
//
// A cube-map grid (find_face.hpp) lists, for each cell, every vertex that
// can be nearest to some point of the cell; nearest() is the cell lookup
// and the comparison of squared chords |n - v|^2 (in double) among its few
// candidates. The lists are complete: for x in a cell with centre c and cap
// radius r, and w0 the vertex nearest c, x's nearest vertex w has
// angle(c, w) <= angle(c, w0) + 2r (triangle inequality), and every vertex
// within that is listed except those a listed vertex w beats at all four
// corners of the cell by a margin (x . (w - v) > 1e-12 there, hence in the
// whole cell, which is their convex hull): v is then farther than w from
// every point of the cell, by more than the double rounding of the
// comparison. So nearest() is the argmin of the computed squared chord over
// all vertices (the first listed, on an exact tie).
//
// The SIMD kernel (kernels/nearest_vertex_encode.cpp, subdivision_encode) decides in float and
// hands every lane whose decision its rounding could have changed to the
// reference, so its batches give nearest()'s codes. Where every list has at
// most 4 candidates (16 bits and below, about), the lists are also laid out
// as one 64-byte line per cell, fetched ahead of use.
//
// Built on first use (O(cells x candidates): a fraction of a second at 16
// bits, tens of seconds for the 24-bit subdivision; docs/performance.md,
// "Memory and first-use costs"), then immutable; thread-safe. Constructing
// one costs nothing, so a codec that only decodes never pays for it.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <vector>

#include "codecs/common/find_face.hpp"
#include "kernels/block_loops.hpp"
#include "kernels/nearest_vertex_encode.hpp"
#include "util/huge_page_allocator.hpp"
#include "normpack/vec3.hpp"

namespace normpack {

// A codec whose batch encoder could use a labelled grid (encode_labelled)
// builds it once it has batch-encoded this many normals its own way: about
// as long as the build takes (docs/performance.md, "Memory and first-use
// costs"), so that a codec that encodes
// little never pays for it, and one that encodes much pays at most twice
// what it needed.
constexpr std::uint64_t kLabelledGridAfter = std::uint64_t{1} << 22;

class NearestVertexGrid {
 public:
  // Appends every vertex within angle `radius` of unit `center` to `out`
  // (more may be appended: each is measured again).
  using NearQuery = std::function<void(Vec3 center, double radius, std::vector<std::uint32_t>& out)>;

  // What the build needs from the codec, asked for on first use: an angle
  // within which every direction has a vertex (the table's covering radius,
  // which the codecs give as their error_bound()), and a NearQuery.
  struct Source {
    double covering_radius;
    NearQuery near;
  };

  // `vertices` (unit) and `floats` (simd::lookup_table(vertices)) must
  // outlive the grid, unmoved, and be filled before its first use (at the
  // latest by `source`, which that use calls first).
  // `labels`, when given (one per vertex, outliving the grid like them):
  // what encode_labelled writes for each vertex.
  NearestVertexGrid(const std::vector<Vec3>& vertices, const HugePageVector<float>& floats,
                    std::function<Source()> source, const std::vector<std::uint32_t>* labels = nullptr);

  // The nearest vertex of unit n, as above.
  std::uint32_t nearest(Vec3 n) const;

  // nearest() of each of `count` float triples `stride` bytes apart, by the
  // SIMD kernel and nearest() for what it defers: a codec's encode_strided
  // when its encode_unit is nearest(). Unlabelled grids only.
  void encode_batch(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                    EncodeReport& report) const;

  // For a codec whose encode_unit is not nearest() but returns the label
  // of the nearest vertex whenever that vertex is nearer than every other
  // by more than `slack` in exact squared chord (the barycentric codec
  // under Theorem 3): the kernel's lanes whose nearest clears the float
  // error by `slack` get their vertex's label, and the rest exact(unit).
  // Without labels, each vertex's index is its label.
  void encode_labelled(const std::byte* in, std::size_t stride, std::size_t count, std::uint32_t* out,
                       EncodeReport& report, const std::function<std::uint32_t(Vec3)>& exact, float slack) const;

  // Whether a codec about to batch-encode `count` normals should do it by
  // encode_labelled: true once the normals counted here, these included,
  // reach kLabelledGridAfter. Thread-safe.
  bool worth_building(std::size_t count) const {
    return batch_encoded_.fetch_add(count, std::memory_order_relaxed) + count >= kLabelledGridAfter;
  }

 private:
  const CellLists& lists() const;
  void build() const;
  simd::SubdivisionTables tables() const;  // what the SIMD kernel reads

  const std::vector<Vec3>& vertices_;
  const HugePageVector<float>& floats_;
  std::function<Source()> source_;
  const std::vector<std::uint32_t>* labels_;  // or null
  mutable std::atomic<std::uint64_t> batch_encoded_{0};  // worth_building's count
  mutable CubeGrid grid_{1};  // sized by build()
  mutable std::once_flag built_;
  mutable CellLists lists_;
  mutable HugePageVector<float> slots_;  // the slot layout (kernels/nearest_vertex_encode.hpp), or empty
};

// The slack of the lattice codecs' labelled grids (barycentric and
// dense-barycentric encode, at 16 bits and below, where it is certified
// that their reference, Algorithm 4, encodes nearest). Why the grid gives
// the reference's codes: under Theorem 3 (the refinement convex, every
// refined face acute) Algorithm 4 in exact arithmetic returns the nearest
// lattice point. The reference rounds its unit vector, FIND_FACE's plane
// tests, the scaled weights' floors (d < 2^8 at 16 bits) and its squared
// chords (double, a few units of 2^-53 each), so each of its decisions is
// the exact one for some direction n' within e = 1e-14 of the input n: a
// rounding that crosses a boundary lands in a triangle sharing it, whose
// shared edge or vertex holds the points nearest there. Its candidates so
// include the point nearest n'. Moving n by e moves the difference of two
// squared chords |n - p|^2 - |n - q|^2 by 2 e |p - q| <= 4e, so if the point
// p nearest n beats every other by more than 4e, p is the point nearest n'
// and wins the reference's double comparison (off by 3e-15). The grid's
// kernel keeps a lane only when its nearest beats every listed vertex by
// the float error plus this slack (ClearlyNearer), far above 4e; a vertex
// left off the cell's list loses to a listed one by 2e-12 in squared chord
// everywhere in the cell (NearestVertexGrid's pruning margin), also above
// 4e. So each kept lane's point is p and its label p's code; the other
// lanes go to the reference. (The float error term is about a hundred
// times the slack, so the tests pass with no slack at all: only this
// argument rests on it.)
constexpr float kLatticeTieSlack = 0x1p-30f;

// A NearQuery for any vertex set: the vertices bucketed by the cells of a
// coarse cube-map grid, and every bucket whose cap reaches the query's
// visited. `vertices` must outlive the query.
NearestVertexGrid::NearQuery bucketed_near_query(const std::vector<Vec3>& vertices);

}  // namespace normpack
