// The barycentric encode and the lattice decode kernels (and the decode
// cache of the lattice codecs) against the scalar reference on every
// target: the near-ties of every lattice triangle, every code of small
// budgets, user-built bases, the dense decode's code arithmetic at the
// codes where an off-by-one would show; and the float decode within its
// allowance of the exact direction.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>

#include "codecs/common/nearest_grid.hpp"
#include "kernels/decode_cache.hpp"
#include "kernels/targets.hpp"
#include "normpack/codec.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/dense.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/refine.hpp"
#include "simd_test_util.hpp"
#include "test_support.hpp"

using namespace normpack;
using namespace simd_test;

namespace {

using normpack_test::label;
using normpack_test::test_name;

// The lattice codecs' batch encoders by the nearest grid (nearest_grid.hpp,
// encode_labelled, kLatticeTieSlack), which a codec builds once it has
// batch-encoded kLabelledGridAfter normals, where Theorem 3 holds: on that
// many random normals, then on the near-ties of every lattice triangle (its
// circumcentre, equidistant from its three points, and its edges'
// midpoints, exactly and a few ulps off), every target and the threaded
// path give the scalar reference's codes.
TEST(LatticeNearestGrid, EveryLatticeTrianglesTiesGiveTheReferenceCodes) {
  for (const Config c : {Config{"barycentric", "covering-34", 16}, Config{"barycentric", "covering-34", 12},
                         Config{"barycentric", "octahedron", 16}, Config{"dense-barycentric", "lattice-115", 16},
                         Config{"dense-barycentric", "octahedron", 9}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    ASSERT_TRUE(codec->encodes_nearest()) << label(c);  // else the grid is never used and this tests nothing
    const std::vector<CanonicalFace> faces = canonical_faces(make_polyhedron(c.base));
    const auto F = static_cast<std::uint32_t>(faces.size());
    std::uint32_t d = 0;
    if (c.method == "barycentric") {
      unsigned face_bits = 0;
      while ((1u << face_bits) < F) ++face_bits;
      d = (1u << (c.bits - face_bits) / 2) - 1;
    } else {
      d = *dense_frequency_for_bits(F, c.bits);
    }
    std::mt19937_64 rng(c.bits);
    set_batch_threads(1);
    std::vector<Float3> warm(kLabelledGridAfter);
    for (Float3& f : warm) f = to_float3(random_unit(rng));
    std::vector<std::uint32_t> warm_out(warm.size());
    ASSERT_TRUE(codec->encode(warm, warm_out).ok());
    for (std::size_t i = 0; i < warm.size(); i += 13)
      ASSERT_EQ(warm_out[i], *codec->encode(warm[i])) << label(c) << " random input " << i;

    std::vector<Float3> in;
    const auto point = [&](std::uint32_t f, std::uint32_t i, std::uint32_t j) {
      return barycentric_point(faces[f], i, j, d - i - j);
    };
    const auto ties = [&](Vec3 a, Vec3 b, Vec3 q) {
      for (const Vec3 v : {face_normal(a, b, q), normalized(a + b), normalized(b + q), normalized(a + q)}) {
        in.push_back(to_float3(v));
        in.push_back(jiggle(v, rng));
      }
    };
    for (std::uint32_t f = 0; f < F; ++f)
      for (std::uint32_t i = 0; i < d; ++i)
        for (std::uint32_t j = 0; i + j < d; ++j) {
          ties(point(f, i, j), point(f, i + 1, j), point(f, i, j + 1));
          if (i + j + 1 < d) ties(point(f, i + 1, j), point(f, i, j + 1), point(f, i + 1, j + 1));
        }
    const Reference ref = reference_encode(*codec, in);
    for (const std::int64_t target : simd::compiled_targets()) {
      simd::force_target(target);
      std::vector<std::uint32_t> out(in.size(), 7);
      expect_same_report(codec->encode(in, out), ref.report, label(c));
      for (std::size_t i = 0; i < in.size(); ++i)
        ASSERT_EQ(out[i], ref.codes[i]) << label(c) << " on " << simd::target_name(target) << " input " << i << " ("
                                        << in[i].x << ", " << in[i].y << ", " << in[i].z << ")";
    }
    simd::force_target(0);
    set_batch_threads(0);
    std::vector<std::uint32_t> threaded(in.size(), 7);
    expect_same_report(codec->encode(in, threaded), ref.report, label(c) + " threaded");
    EXPECT_EQ(threaded, ref.codes) << label(c) << " threaded";
  }
}

// The decode cache of the lattice and octahedral codecs (decode_cache.hpp), exhaustively:
// every code of the budget, and some past it, in one shuffled batch (each
// code several times where the code space is smaller than the least cached
// batch) decodes to the scalar reference's bits, and every invalid code
// (i + j > d, a face past the last, codes past the dense count: the cache's
// NaN entries and its size) is reported. A fresh codec per target, so that
// each target's kernel fills its own cache.
TEST(DecodeCache, EveryCodeDecodesAsTheReferenceOnEveryTarget) {
  for (const Config c : {Config{"barycentric", "covering-34", 16}, Config{"barycentric", "octahedron", 10},
                         Config{"barycentric", "tetrahedron", 14}, Config{"barycentric", "icosahedron", 15},
                         Config{"dense-barycentric", "lattice-115", 16}, Config{"dense-barycentric", "octahedron", 9},
                         Config{"octahedral", "", 16}, Config{"octahedral", "", 11}, Config{"octahedral-precise", "", 14}}) {
    set_batch_threads(1);
    for (const std::int64_t target : simd::compiled_targets()) {
      simd::force_target(target);
      const std::string what = label(c) + " on " + simd::target_name(target);
      const auto codec = make_codec({c.method, c.base, c.bits});
      const std::uint32_t space = 1u << c.bits;
      std::vector<std::uint32_t> codes;
      while (codes.size() < kDecodeCacheMinBatch)
        for (std::uint32_t code = 0; code < space + 64; ++code) codes.push_back(code);
      std::shuffle(codes.begin(), codes.end(), std::mt19937_64(c.bits));
      std::vector<Float3> back(codes.size(), Float3{9, 9, 9});
      const DecodeReport dr = codec->decode(codes, back);
      std::size_t invalid = 0;
      for (std::size_t i = 0; i < codes.size(); ++i) {
        const std::optional<Float3> f = codec->decode(codes[i]);
        if (!f && invalid++ == 0) EXPECT_EQ(dr.first_invalid, i) << what;
        const Float3 want = f.value_or(Float3{});
        ASSERT_EQ(std::memcmp(&back[i], &want, sizeof want), 0) << what << " code " << codes[i];
      }
      EXPECT_GT(invalid, 0u) << what;
      EXPECT_EQ(dr.invalid_count, invalid) << what;
      // Structure of arrays, which decodes in blocks of kDecodeCacheMinBatch.
      std::vector<float> x(codes.size()), y(codes.size()), z(codes.size());
      const DecodeReport sr = codec->decode(codes, MutableSoaFloat3{x.data(), y.data(), z.data(), codes.size()});
      EXPECT_EQ(sr.invalid_count, invalid) << what << ", SoA";
      for (std::size_t i = 0; i < codes.size(); ++i) {
        const Float3 got{x[i], y[i], z[i]};
        ASSERT_EQ(std::memcmp(&got, &back[i], sizeof got), 0) << what << ", SoA, code " << codes[i];
      }
    }
    simd::force_target(0);
    set_batch_threads(0);
  }
}

// Bases a user builds: convex hulls of 4 to 6 random unit points (the
// origin inside, else the codec refuses them), with faces far larger than
// any catalogue base's, at frequencies 1 to 40, on every target. A review
// found the float filter's squared sines wrong here: they order candidates
// as chords do only within 90 degrees of the input (a seventh of the codes
// wrong at d = 1 to 3, until coarse lattices on large faces were kept from
// the filter; this test fails without that).
TEST(IrregularBases, RandomHullsEncodeAsTheReferenceOnEveryTarget) {
  std::mt19937_64 rng(11);
  int built = 0;
  for (int t = 0; t < 300 && built < 50; ++t) {
    const int count = 4 + static_cast<int>(rng() % 3);
    std::vector<Vec3> points;
    for (int k = 0; k < count; ++k) points.push_back(random_unit(rng));
    constexpr std::uint32_t kFrequencies[] = {1, 2, 3, 8, 40};
    const std::uint32_t d = kFrequencies[t % 5];
    std::unique_ptr<Codec> codec;
    try {
      codec = make_dense_barycentric_codec(hull_polyhedron("hull", points), d > 8 ? 16 : 12, d);
    } catch (const std::invalid_argument&) {
      continue;  // the origin outside (about half of them)
    }
    ++built;
    std::vector<Float3> in(4000);
    for (Float3& f : in) f = to_float3(random_unit(rng));
    const Reference ref = reference_encode(*codec, in);
    for (const std::int64_t target : simd::compiled_targets()) {
      simd::force_target(target);
      std::vector<std::uint32_t> out(in.size(), 7);
      codec->encode(in, out);
      ASSERT_EQ(out, ref.codes) << "hull " << t << " (" << count << " points), d = " << d << " on "
                                << simd::target_name(target);
    }
    simd::force_target(0);
  }
  EXPECT_GE(built, 40);
}

// A base that does not surround the origin has no radial tiling: the
// codec refuses it, naming the face (the same review found one accepted,
// with codes up to 179 degrees off a bound of 15, and a cell of the face
// grid listing no face, which the double kernel now defers as well).
TEST(IrregularBases, ABaseNotAroundTheOriginIsRefused) {
  const std::vector<Vec3> hemisphere = {normalized(Vec3{1, 0.1, 0.2}), normalized(Vec3{1, -0.5, 0.1}),
                                        normalized(Vec3{1, 0.3, -0.6}), normalized(Vec3{0.4, 0.2, 0.3})};
  try {
    (void)make_dense_barycentric_codec(hull_polyhedron("cap", hemisphere), 12, 2);
    FAIL() << "accepted a base that does not surround the origin";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not a sound base polyhedron: face"), std::string::npos) << e.what();
  }
}

// The dense-barycentric decode kernel's code arithmetic (lattice_decode.cpp,
// DivideSmall and UnrankInterior: a float division corrected by one step,
// and a float square root, corrected in the wide kernel), on every target,
// bit for bit as the scalar reference, at the codes where an off-by-one
// would show: the first 2^18
// (every base vertex, the first edges' points, at 24 bits the first faces'
// interiors), the first 2^16 face codes, the last 2^18 (the last faces'
// highest ranks), 16 past the end, each interior row's first and last rank
// (triangular numbers, where the square root's floor turns) in the first,
// a middle and the last face, the codes either side of each face's start,
// 2^31 and its neighbours, and random codes. At 24 bits (codes below 2^24,
// the narrow kernel) covering-65 has 132,355 interior points a face,
// icosahedron 836,571 and octahedron 2,092,035 (the narrow limit is 2^21),
// covering-130 64,980; past 2^24 codes (the wide kernel, up to 2^29)
// covering-130 at 32 bits has 16,764,945, octahedron at 32 bits 536,788,995
// (2^29 is 536,870,912), icosahedron at 30 bits 53,669,980. Octahedron's
// first face at 24 bits is decoded whole: 2,092,035 of the narrow kernel's
// 2^21 ranks.
TEST(DenseDecode, CodeRangesAndRowBoundariesDecodeAsTheReferenceOnEveryTarget) {
  for (const Config c : {Config{"dense-barycentric", "covering-65", 24}, Config{"dense-barycentric", "icosahedron", 24},
                         Config{"dense-barycentric", "octahedron", 24}, Config{"dense-barycentric", "covering-130", 24},
                         Config{"dense-barycentric", "covering-130", 32}, Config{"dense-barycentric", "octahedron", 32},
                         Config{"dense-barycentric", "icosahedron", 30}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    const std::uint64_t total = codec->unique_normals();
    // The numbering of include/normpack/research/dense.hpp: base vertices, then d - 1
    // points an edge, then each face's interior.
    const std::uint64_t faces = make_polyhedron(c.base).faces.size();
    const std::uint64_t d = *dense_frequency_for_bits(faces, c.bits);
    const std::uint64_t first_face = faces / 2 + 2 + 3 * faces / 2 * (d - 1), interior = (d - 1) * (d - 2) / 2;
    ASSERT_EQ(first_face + faces * interior, total) << label(c);
    constexpr std::uint64_t kRange = std::uint64_t{1} << 18;
    ASSERT_GT(total, 2 * kRange) << label(c);
    std::vector<std::uint64_t> wanted;
    const auto span = [&](std::uint64_t from, std::uint64_t to) {
      for (std::uint64_t k = from; k < to; ++k) wanted.push_back(k);
    };
    span(0, kRange);
    span(first_face, first_face + (1 << 16));
    // The narrow kernel's unrank takes the float floor without correction
    // (lattice_decode.cpp, UnrankInterior): the whole first face of octahedron
    // at 24 bits, whose 2,092,035 ranks come within 0.3% of the narrow
    // limit, 2^21.
    if (total < (std::uint64_t{1} << 24) && interior > (std::uint64_t{1} << 20)) span(first_face, first_face + interior);
    span(total - kRange, total + 16);
    for (const std::uint64_t f : {std::uint64_t{0}, faces / 2, faces - 1})
      for (std::uint64_t n = 0; n + 1 < d - 1; ++n) {
        const std::uint64_t row = first_face + f * interior + n * (n + 1) / 2;
        wanted.insert(wanted.end(), {row, row + n, row + n + 1});  // row n's first and last, row n + 1's first
      }
    for (std::uint64_t f = 1; f < faces; ++f) span(first_face + f * interior - 2, first_face + f * interior + 2);
    span(std::uint64_t{1} << 31, (std::uint64_t{1} << 31) + 4);
    span((std::uint64_t{1} << 31) - 4, std::uint64_t{1} << 31);
    std::mt19937_64 rng(17);
    for (int r = 0; r < (1 << 16); ++r) wanted.push_back(rng() % total);
    std::vector<std::uint32_t> codes;
    for (const std::uint64_t k : wanted)
      if (k <= UINT32_MAX) codes.push_back(static_cast<std::uint32_t>(k));
    std::vector<std::optional<Float3>> ref(codes.size());
    std::size_t invalid = 0;
    for (std::size_t i = 0; i < codes.size(); ++i) invalid += !(ref[i] = codec->decode(codes[i]));
    ASSERT_GE(invalid, c.bits == 32 ? 1u : 16u) << label(c);
    set_batch_threads(1);
    for (const std::int64_t target : simd::compiled_targets()) {
      simd::force_target(target);
      const std::string what = label(c) + " on " + simd::target_name(target);
      std::vector<Float3> back(codes.size(), Float3{9, 9, 9});
      const DecodeReport dr = codec->decode(codes, back);
      EXPECT_EQ(dr.invalid_count, invalid) << what;
      for (std::size_t i = 0; i < codes.size(); ++i) {
        if (!ref[i]) continue;
        ASSERT_EQ(std::bit_cast<std::uint32_t>(back[i].x), std::bit_cast<std::uint32_t>(ref[i]->x)) << what << " code " << codes[i];
        ASSERT_EQ(std::bit_cast<std::uint32_t>(back[i].y), std::bit_cast<std::uint32_t>(ref[i]->y)) << what << " code " << codes[i];
        ASSERT_EQ(std::bit_cast<std::uint32_t>(back[i].z), std::bit_cast<std::uint32_t>(ref[i]->z)) << what << " code " << codes[i];
      }
    }
    simd::force_target(0);
    set_batch_threads(0);
  }
}

// The barycentric (and dense-barycentric) float decode stays within
// float_allowance() of the exact
// double direction, for every code at 16 bits and more (every face's worst
// corner weights) at 24 and 32; on the bases with the flattest (smallest h)
// and the least flat faces. The allowance is what the round-trip tests add to
// the certified bound, so an allowance below the decode's real error fails
// here first. (Measured: 0.7 u to 2.6 u, against allowances of 5.3 u to 13 u,
// u = 2^-24: recorded as test properties.)
TEST(BarycentricDecode, FloatDecodeWithinItsAllowanceOfTheDoubleDirection) {
  for (const Config c : {Config{"barycentric", "covering-34", 16}, Config{"barycentric", "tetrahedron", 16},
                         Config{"barycentric", "octahedron", 16}, Config{"barycentric", "icosahedron", 15},
                         Config{"barycentric", "covering-34", 24}, Config{"barycentric", "covering-34", 32},
                         Config{"barycentric", "tetrahedron", 32}, Config{"dense-barycentric", "lattice-115", 16},
                         Config{"dense-barycentric", "tetrahedron", 16}, Config{"dense-barycentric", "covering-130", 24},
                         Config{"dense-barycentric", "covering-130", 32}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    const double decode_allowance = codec->float_allowance() - 1e-12;  // the encoder's share is not decode's
    EXPECT_GT(codec->float_allowance(), kFloatAllowance) << label(c);
    const std::uint64_t codes = std::uint64_t{1} << c.bits;
    std::mt19937_64 rng(c.bits);
    double worst = 0;
    std::uint64_t checked = 0;
    const auto check = [&](std::uint32_t code) {
      if (!codec->is_valid(code)) return;
      const Vec3 exact = codec->direction(code);
      const double e = angle_between(exact, to_vec3(*codec->decode(code)));
      worst = std::max(worst, e);
      ++checked;
      ASSERT_LE(e, decode_allowance) << label(c) << " code " << code;
    };
    if (c.bits <= 16) {
      for (std::uint64_t code = 0; code < codes; ++code) check(static_cast<std::uint32_t>(code));
    } else {
      for (int s = 0; s < 400000; ++s) check(static_cast<std::uint32_t>(rng() % codes));
    }
    EXPECT_GT(checked, 1000u);
    // Float arithmetic errs by more than rounding the exact direction would:
    // the allowance above kFloatAllowance is needed, and not by a wide margin.
    EXPECT_GT(worst, 0.5 * 0x1p-24) << label(c);
    EXPECT_LT(worst, decode_allowance) << label(c);
    // The figures docs/bounds.md quotes, in units of 2^-24 (--gtest_output=xml).
    RecordProperty(label(c) + " worst_u", std::to_string(worst / 0x1p-24));
    RecordProperty(label(c) + " allowance_u", std::to_string(decode_allowance / 0x1p-24));
  }
}

}  // namespace
