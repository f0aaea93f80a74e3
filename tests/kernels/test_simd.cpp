// The batch paths of the paper's two codecs, the dense-barycentric, table,
// geodesic and octahedral codecs against their scalar reference,
// bit for bit: every SIMD target this binary holds (and the CPU runs), the
// threaded path, the structure-of-arrays and snorm16 layouts; on random and
// adversarial inputs at several budgets. Also: the subdivision encoder's
// grid search returns the nearest vertex (so never farther than the paper's
// Algorithm 3), and the bound holds on every target's batch output.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <tuple>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "kernels/decode_cache.hpp"
#include "codecs/common/find_face.hpp"
#include "codecs/common/nearest_grid.hpp"
#include "kernels/octahedral_simd.hpp"
#include "kernels/paper_simd.hpp"
#include "normpack/research/catalogue.hpp"
#include "codecs/codec_core.hpp"
#include "normpack/research/dense.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/refine.hpp"
#include "test_support.hpp"

using namespace normpack;
using normpack_test::random_unit;

namespace {

using Config = normpack_test::CodecConfig;
using normpack_test::label;
using normpack_test::test_name;

const Config kConfigs[] = {
    {"subdivision", "covering-17", 12}, {"subdivision", "covering-17", 16}, {"subdivision", "tetrahedron", 12},
    {"subdivision", "icosahedron", 18}, {"subdivision", "cube", 20},        {"barycentric", "covering-34", 12},
    {"barycentric", "covering-34", 16}, {"barycentric", "covering-34", 24}, {"barycentric", "covering-34", 32},
    {"barycentric", "octahedron", 10},  {"barycentric", "icosahedron", 20}, {"barycentric", "tetrahedron", 14},
    {"dense-barycentric", "lattice-115", 16}, {"dense-barycentric", "covering-130", 24},
    {"dense-barycentric", "octahedron", 9},   {"dense-barycentric", "covering-130", 28},
    // Faces and weights past 32 bits: the encode kernels' 64-bit codes
    // (covering-130 at 32 bits through the float filter, icosahedron at 30,
    // d = 10362, through the double kernel alone), and the wide decode kernel.
    {"dense-barycentric", "covering-130", 32}, {"dense-barycentric", "icosahedron", 30},
    {"table", "lattice-115", 16},             {"geodesic", "covering-34", 16},
    // The octahedral methods' own kernels (octahedral_simd.hpp), odd and
    // even budgets, the finest where the float filter defers most.
    {"octahedral", "", 4}, {"octahedral", "", 9}, {"octahedral", "", 16}, {"octahedral", "", 24}, {"octahedral", "", 32},
    {"octahedral-precise", "", 4}, {"octahedral-precise", "", 13}, {"octahedral-precise", "", 16},
    {"octahedral-precise", "", 24}, {"octahedral-precise", "", 32},
    // The comparison methods' table decode (hull_bound_codec.hpp).
    {"fibonacci", "", 12}, {"healpix", "", 14}, {"cube", "", 16}, {"deering", "", 16},
};

Float3 jiggle(Vec3 v, std::mt19937_64& rng) {
  Float3 f = to_float3(v);
  std::uniform_int_distribution<int> step(-3, 3);
  for (float* x : {&f.x, &f.y, &f.z}) {
    int s = step(rng);
    for (; s > 0; --s) *x = std::nextafter(*x, std::numeric_limits<float>::infinity());
    for (; s < 0; ++s) *x = std::nextafter(*x, -std::numeric_limits<float>::infinity());
  }
  return f;
}

// Random normals, codes' own directions and the midpoints and circumcentres
// between them (where decisions are closest), cube-map cell boundaries and
// the axes, non-unit lengths, and inputs with no direction.
std::vector<Float3> inputs_for(const Codec& codec, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Float3> in;
  for (std::size_t i = 0; i < n; ++i) in.push_back(to_float3(random_unit(rng)));
  const std::uint64_t codes = std::uint64_t{1} << codec.bits();
  std::vector<Vec3> dirs;
  for (int s = 0; s < 4000; ++s) {
    const auto c = static_cast<std::uint32_t>(rng() % codes);
    if (codec.is_valid(c)) dirs.push_back(codec.direction(c));
  }
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const Vec3 a = dirs[k];
    const Vec3 b = codec.direction(*codec.encode(normalized(a + 1e-3 * random_unit(rng))));
    const Vec3 c = codec.direction(*codec.encode(normalized(a + 1e-3 * random_unit(rng))));
    in.push_back(to_float3(a));
    in.push_back(jiggle(a, rng));
    in.push_back(jiggle(normalized(a + b), rng));
    in.push_back(to_float3(normalized(a + b)));
    if (b != c && a != b && a != c) in.push_back(jiggle(face_normal(a, b, c), rng));
  }
  // Cell and cube-face boundaries: |x| = |y|, u = 0, and a fine grid line.
  for (int s = 0; s < 2000; ++s) {
    const Vec3 r = random_unit(rng);
    in.push_back(to_float3(normalized(Vec3{r.x, std::copysign(r.x, r.y), r.z})));
    in.push_back(to_float3(normalized(Vec3{1, 0, r.z})));
    in.push_back(to_float3(normalized(Vec3{1, r.y, r.y})));
  }
  // The octahedral methods' decision boundaries: grid positions (gx, gy)
  // with a half-integer (octahedral rounds there) or integer (octahedral-
  // precise floors there) coordinate, in both hemispheres, unfolded as
  // octahedral_map.hpp's direction does.
  if (codec.method().starts_with("octahedral")) {
    const double s = static_cast<double>((1u << (codec.bits() / 2 - 1)) - 1);
    std::uniform_real_distribution<double> coord(-(s - 1), s - 1);  // |gx| + 0.5 stays inside the square
    for (int t = 0; t < 3000; ++t) {
      double gx = std::round(coord(rng)) + (t % 2 ? 0.5 : 0.0), gy = coord(rng);
      if (t % 3 == 0) std::swap(gx, gy);
      const double gz = s - std::abs(gx) - std::abs(gy);
      const auto unfold = [&](double g) { return gz >= 0 ? g : g >= 0 ? g + gz : g - gz; };
      const double x = unfold(gx), y = unfold(gy);
      const Vec3 v = normalized(Vec3{x, y, gz});
      in.push_back(to_float3(v));
      in.push_back(jiggle(v, rng));
    }
    // -0 counts as positive in the fold's signs (x >= 0), as +0 does.
    for (int t = 0; t < 200; ++t) {
      const Vec3 r = random_unit(rng);
      const float a = static_cast<float>(std::abs(r.x)), b = -static_cast<float>(std::abs(r.z)) - 1e-3f;
      in.push_back(Float3{-0.0f, a, b});
      in.push_back(Float3{a, -0.0f, b});
      in.push_back(Float3{-0.0f, -a, b});
    }
  }
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) in.push_back(Float3{float(x), float(y), float(z)});  // includes zero
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const float denorm = std::numeric_limits<float>::denorm_min();
  in.push_back({nan, 0, 1});
  in.push_back({0, inf, 0});
  in.push_back({-0.0f, 0, -0.0f});
  in.push_back({denorm, 0, 0});
  in.push_back({3 * denorm, -4 * denorm, denorm});
  in.push_back({3e38f, -3e38f, 3e38f});
  in.push_back({1e-30f, 2e-30f, -1e-30f});
  // Either side of the float filters' magnitude range, [2^-40, 2^40].
  for (const float m : {0x1p-41f, 0x1p-40f, 0x1.000002p-40f, 0x1.fffffep39f, 0x1p40f, 0x1p41f})
    for (int s = 0; s < 20; ++s) {
      const Vec3 r = random_unit(rng);
      const double big = std::max({std::abs(r.x), std::abs(r.y), std::abs(r.z)});
      in.push_back(Float3{float(r.x / big * m), float(r.y / big * m), float(r.z / big * m)});
    }
  std::shuffle(in.begin(), in.end(), rng);
  return in;
}

struct Reference {
  std::vector<std::uint32_t> codes;
  EncodeReport report;
};

// The scalar reference, one item at a time.
Reference reference_encode(const Codec& codec, const std::vector<Float3>& in) {
  Reference r;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto c = codec.encode(in[i]);
    if (!c && r.report.invalid_count++ == 0) r.report.first_invalid = i;
    r.codes.push_back(c.value_or(0));
  }
  return r;
}

std::vector<std::uint32_t> codes_to_decode(const Codec& codec, const std::vector<std::uint32_t>& produced,
                                           std::uint64_t seed) {
  std::vector<std::uint32_t> codes = produced;
  std::mt19937_64 rng(seed);
  const std::uint64_t range = std::uint64_t{1} << codec.bits();
  for (int s = 0; s < 20000; ++s) codes.push_back(static_cast<std::uint32_t>(rng() % range));  // some invalid
  codes.push_back(0xFFFFFFFFu);
  codes.push_back(static_cast<std::uint32_t>(range - 1));
  std::shuffle(codes.begin(), codes.end(), rng);
  return codes;
}

void expect_same_report(const EncodeReport& a, const EncodeReport& b, const std::string& what) {
  EXPECT_EQ(a.invalid_count, b.invalid_count) << what;
  EXPECT_EQ(a.first_invalid, b.first_invalid) << what;
}

class SimdTargets : public ::testing::TestWithParam<Config> {
 protected:
  void TearDown() override {
    simd::force_target(0);
    set_batch_threads(0);
  }
};

TEST_P(SimdTargets, EveryTargetMatchesTheScalarReferenceBitForBit) {
  const Config c = GetParam();
  const auto codec = make_codec({c.method, c.base, c.bits});
  const std::vector<Float3> in = inputs_for(*codec, 60000, c.bits);
  const Reference ref = reference_encode(*codec, in);
  const std::vector<std::uint32_t> codes = codes_to_decode(*codec, ref.codes, c.bits + 1);
  std::vector<Float3> ref_out(codes.size());
  DecodeReport ref_dr;
  for (std::size_t i = 0; i < codes.size(); ++i) {
    const auto f = codec->decode(codes[i]);
    if (!f && ref_dr.invalid_count++ == 0) ref_dr.first_invalid = i;
    ref_out[i] = f.value_or(Float3{});
  }
  ASSERT_GT(ref_dr.invalid_count, 0u);

  // Interleaved in a vertex: the strided path.
  struct Vertex {
    float p[3];
    Float3 n;
    float uv[2];
  };
  std::vector<Vertex> vertices(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) vertices[i] = {{1, 2, 3}, in[i], {4, 5}};

  set_batch_threads(1);
  const auto targets = simd::compiled_targets();
  ASSERT_FALSE(targets.empty());
  for (const std::int64_t target : targets) {
    simd::force_target(target);
    const std::string what = label(c) + " on " + simd::target_name(target);
    ASSERT_EQ(simd::current_target_name(), simd::target_name(target));
    std::vector<std::uint32_t> out(in.size(), 7);
    expect_same_report(codec->encode(in, out), ref.report, what);
    for (std::size_t i = 0; i < in.size(); ++i)
      ASSERT_EQ(out[i], ref.codes[i]) << what << " input " << i << " (" << in[i].x << ", " << in[i].y << ", "
                                      << in[i].z << ")";
    std::vector<std::uint32_t> strided(in.size(), 7);
    expect_same_report(
        codec->encode(StridedFloat3{reinterpret_cast<const std::byte*>(&vertices[0].n), sizeof(Vertex), in.size()},
                      strided),
        ref.report, what);
    ASSERT_EQ(strided, ref.codes) << what;

    // One batch (the lattice codecs' decode cache, where it applies:
    // decode_cache.hpp), and batches too small for the cache (the kernels).
    for (const std::size_t piece : {codes.size(), kDecodeCacheMinBatch - 1}) {
      const std::string how = what + (piece == codes.size() ? ", one batch" : ", small batches");
      std::vector<Float3> back(codes.size(), Float3{9, 9, 9});
      DecodeReport dr;
      for (std::size_t start = 0; start < codes.size(); start += piece) {
        const std::size_t n = std::min(piece, codes.size() - start);
        const DecodeReport r = codec->decode(std::span(codes).subspan(start, n), std::span(back).subspan(start, n));
        if (r.invalid_count != 0 && dr.invalid_count == 0) dr.first_invalid = start + r.first_invalid;
        dr.invalid_count += r.invalid_count;
      }
      EXPECT_EQ(dr.invalid_count, ref_dr.invalid_count) << how;
      EXPECT_EQ(dr.first_invalid, ref_dr.first_invalid) << how;
      for (std::size_t i = 0; i < codes.size(); ++i) {
        ASSERT_EQ(std::bit_cast<std::uint32_t>(back[i].x), std::bit_cast<std::uint32_t>(ref_out[i].x)) << how << " code " << codes[i];
        ASSERT_EQ(std::bit_cast<std::uint32_t>(back[i].y), std::bit_cast<std::uint32_t>(ref_out[i].y)) << how << " code " << codes[i];
        ASSERT_EQ(std::bit_cast<std::uint32_t>(back[i].z), std::bit_cast<std::uint32_t>(ref_out[i].z)) << how << " code " << codes[i];
      }
    }
  }
}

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

INSTANTIATE_TEST_SUITE_P(Codecs, SimdTargets, ::testing::ValuesIn(kConfigs), [](const auto& info) { return test_name(info.param); });

// The dense-barycentric decode kernel's code arithmetic (paper_simd.cpp,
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
    // The numbering of include/normpack/dense.hpp: base vertices, then d - 1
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
    // (paper_simd.cpp, UnrankInterior): the whole first face of octahedron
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

// The octahedral float filter keeps what its margins allow: on random unit
// vectors it defers about 16 u s of the lanes for each coordinate's
// rounding (u = 2^-24, s = 2^(k-1) - 1), more for precise's chord test. A
// filter that deferred everything would pass the bit-for-bit test above.
TEST(OctahedralFilter, KeepsAlmostEveryLaneOnEveryTarget) {
  std::mt19937_64 rng(5);
  std::vector<float> xyz;
  for (int i = 0; i < 100000; ++i) {
    const Float3 f = to_float3(random_unit(rng));
    xyz.insert(xyz.end(), {f.x, f.y, f.z});
  }
  const std::size_t n = xyz.size() / 3;
  std::vector<std::uint32_t> out(n), deferred(n);
  for (const std::int64_t target : simd::compiled_targets()) {
    simd::force_target(target);
    for (const auto& [k, precise, most] :
         {std::tuple{8u, false, 0.001}, std::tuple{12u, false, 0.01}, std::tuple{16u, false, 0.1},
          std::tuple{8u, true, 0.01}, std::tuple{12u, true, 0.03}, std::tuple{16u, true, 0.3}}) {
      const std::size_t kept =
          n - simd::octahedral_encode_float(k, precise, xyz.data(), n, out.data(), deferred.data());
      EXPECT_GE(static_cast<double>(kept) / n, 1 - most)
          << simd::target_name(target) << " k " << k << (precise ? " precise" : "");
    }
  }
  simd::force_target(0);
}

// The double kernel that takes what the float filter defers, alone on every
// input (random, and the decision boundaries of inputs_for): the scalar
// reference's codes wherever it keeps a lane, and it defers only inputs with
// no direction and the tail.
TEST(OctahedralDouble, EveryTargetGivesTheReferenceCodes) {
  for (const Config c : {Config{"octahedral", "", 4}, Config{"octahedral", "", 17}, Config{"octahedral", "", 32},
                         Config{"octahedral-precise", "", 6}, Config{"octahedral-precise", "", 24},
                         Config{"octahedral-precise", "", 32}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    const std::vector<Float3> in = inputs_for(*codec, 20000, c.bits + 3);
    const Reference ref = reference_encode(*codec, in);
    std::vector<float> xyz;
    for (const Float3& f : in) xyz.insert(xyz.end(), {f.x, f.y, f.z});
    for (const std::int64_t target : simd::compiled_targets()) {
      simd::force_target(target);
      const std::string what = label(c) + " on " + simd::target_name(target);
      std::vector<std::uint32_t> out(in.size()), deferred(in.size());
      const std::size_t k = simd::octahedral_encode_double(c.bits / 2, c.method == "octahedral-precise", xyz.data(),
                                                           in.size(), out.data(), deferred.data());
      std::size_t d = 0;
      for (std::size_t i = 0; i < in.size(); ++i) {
        if (d < k && deferred[d] == i) {
          ++d;
          const bool tail = in.size() - i < 8;  // under one vector of doubles
          EXPECT_TRUE(tail || !unit_direction(to_vec3(in[i]))) << what << " deferred input " << i;
          continue;
        }
        ASSERT_EQ(out[i], ref.codes[i]) << what << " input " << i << " (" << in[i].x << ", " << in[i].y << ", "
                                        << in[i].z << ")";
      }
      EXPECT_EQ(d, k) << what;
    }
  }
  simd::force_target(0);
}

// Threads and layouts: the same codes, floats and reports as one thread.
TEST(Threads, ThreadedBatchesAndLayoutsMatchOneThread) {
  for (const Config c : {Config{"subdivision", "covering-17", 16}, Config{"barycentric", "covering-34", 16},
                         Config{"barycentric", "covering-34", 24},
                         Config{"octahedral-precise", "", 24}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    std::vector<Float3> in = inputs_for(*codec, 400000, 77);
    in[300001] = Float3{0, 0, 0};  // invalid inputs inside later chunks
    in[350000] = Float3{std::numeric_limits<float>::quiet_NaN(), 1, 0};
    set_batch_threads(1);
    std::vector<std::uint32_t> one(in.size());
    const EncodeReport r1 = codec->encode(in, one);
    std::vector<Float3> back1(in.size());
    ASSERT_TRUE(codec->decode(one, back1).ok());
    for (const unsigned threads : {0u, 2u, 3u}) {
      set_batch_threads(threads);
      std::vector<std::uint32_t> many(in.size());
      expect_same_report(codec->encode(in, many), r1, label(c));
      ASSERT_EQ(many, one) << label(c) << " threads " << threads;
      std::vector<Float3> back(in.size());
      ASSERT_TRUE(codec->decode(many, back).ok());
      ASSERT_EQ(back, back1) << label(c) << " threads " << threads;

      // Structure of arrays.
      std::vector<float> x(in.size()), y(in.size()), z(in.size());
      for (std::size_t i = 0; i < in.size(); ++i) x[i] = in[i].x, y[i] = in[i].y, z[i] = in[i].z;
      std::vector<std::uint32_t> soa(in.size());
      expect_same_report(codec->encode(SoaFloat3{x.data(), y.data(), z.data(), in.size()}, soa), r1, label(c));
      ASSERT_EQ(soa, one);
      std::fill(x.begin(), x.end(), 0.f);
      ASSERT_TRUE(codec->decode(one, MutableSoaFloat3{x.data(), y.data(), z.data(), in.size()}).ok());
      for (std::size_t i = 0; i < in.size(); ++i) ASSERT_EQ((Float3{x[i], y[i], z[i]}), back1[i]);

      // snorm16: the rounded float output, within the documented allowance
      // (of the bound, where it covers the encoder).
      std::vector<Snorm16x3> sn(in.size());
      ASSERT_TRUE(codec->decode(one, sn).ok());
      for (std::size_t i = 0; i < in.size(); i += 7)
        ASSERT_EQ(sn[i].x, static_cast<std::int16_t>(std::lrint(back1[i].x * 32767.0)));
      if (!codec->bound_covers_encoder()) continue;
      const double bound = codec->error_bound() + codec->float_allowance() + kSnorm16Allowance;
      for (std::size_t i = 0; i < in.size(); i += 7) {
        const auto u = unit_direction(to_vec3(in[i]));
        if (!u) continue;
        const Vec3 s{sn[i].x / 32767.0, sn[i].y / 32767.0, sn[i].z / 32767.0};
        ASSERT_LE(angle_between(*u, s), bound) << label(c) << " input " << i;
      }
    }
    set_batch_threads(0);
  }
}

// The grid search returns the nearest vertex, checked by brute force over
// every code, on bases whose refinements are not all acute too; and so is
// never farther than Algorithm 3 (the face descent of the paper).
// A codec shared by the tasks of the caller's own TBB loop, each encoding on
// its own thread (set_batch_threads(1)), builds its lazy tables (its
// certificate, its nearest grid) inside one of those tasks. The build's own
// TBB loops must not hand the building thread another of them, which would
// wait on the call_once it is inside (once_isolated.hpp): before, this hung
// in three runs of five. The codes are the reference's too.
TEST(Threads, LazyTablesBuiltInsideTheCallersTbbLoopDoNotDeadlock) {
  // More threads than this machine's cores, so that tasks wait to be taken.
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 16);
  for (const Config c : {Config{"barycentric", "covering-34", 16}, Config{"barycentric", "covering-34", 16},
                         Config{"barycentric", "covering-34", 16}, Config{"dense-barycentric", "lattice-115", 16},
                         Config{"subdivision", "covering-17", 16}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    constexpr std::size_t kPer = std::size_t{1} << 17;
    const std::size_t tasks = 2 * kLabelledGridAfter / kPer;  // the grid is built halfway
    std::mt19937_64 rng(5);
    std::vector<Float3> in(kPer);
    for (Float3& f : in) f = to_float3(random_unit(rng));
    std::vector<std::vector<std::uint32_t>> out(tasks, std::vector<std::uint32_t>(kPer));
    set_batch_threads(1);
    tbb::task_arena arena(16);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, tasks, [&](std::size_t t) { ASSERT_TRUE(codec->encode(in, out[t]).ok()); });
    });
    set_batch_threads(0);
    for (std::size_t i = 0; i < kPer; i += 101) ASSERT_EQ(out[0][i], *codec->encode(in[i])) << label(c) << " input " << i;
    for (std::size_t t = 1; t < tasks; ++t) ASSERT_EQ(out[t], out[0]) << label(c) << " task " << t;
  }
}

TEST(Subdivision, GridSearchIsNearestAndNeverFartherThanAlgorithm3) {
  for (const Config c : {Config{"subdivision", "tetrahedron", 10}, Config{"subdivision", "cube", 12},
                         Config{"subdivision", "covering-17", 11}, Config{"subdivision", "octahedron", 12}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    EXPECT_TRUE(codec->encodes_nearest());
    const Polyhedron base = make_polyhedron(c.base);
    const SubdivisionMesh mesh = subdivide(base, *subdivision_level_for_bits(base.faces.size(), c.bits));
    const FaceLocator locator(base);
    const auto algorithm3 = [&](Vec3 n) {
      std::size_t f = locator.find(n);
      for (int l = 0; l < mesh.level(); ++l) {
        const Triangle& inner = mesh.faces[l + 1][4 * f + 3];
        const Vec3 ab = mesh.vertices[inner[0]], bc = mesh.vertices[inner[1]], ca = mesh.vertices[inner[2]];
        std::size_t child = 3;
        if (triple(n, ab, ca) >= 0) child = 0;
        else if (triple(n, bc, ab) >= 0) child = 1;
        else if (triple(n, ca, bc) >= 0) child = 2;
        f = 4 * f + child;
      }
      const Triangle& leaf = mesh.faces.back()[f];
      std::uint32_t best = leaf[0];
      for (int k = 1; k < 3; ++k)
        if (dot(n, mesh.vertices[leaf[k]]) > dot(n, mesh.vertices[best])) best = leaf[k];
      return best;
    };
    std::mt19937_64 rng(11);
    for (int s = 0; s < 20000; ++s) {
      const Vec3 n = random_unit(rng);
      double best = 10;
      for (const Vec3& v : mesh.vertices) best = std::min(best, angle_between(n, v));
      const std::uint32_t got = core(*codec).encode_unit(n);
      ASSERT_LE(angle_between(n, codec->direction(got)), best + 1e-13) << label(c);
      ASSERT_LE(angle_between(n, codec->direction(got)), angle_between(n, mesh.vertices[algorithm3(n)]) + 1e-13)
          << label(c);
    }
  }
}

// Bases whose faces reach more than 90 degrees from a vertex (the
// tetrahedron's, 125 degrees at a far edge's midpoint), at budgets where the
// candidate search's caps are small: a face pruned by its vertices' reach
// alone once left out the nearest vertex, 3x to 258x beyond the bound from
// 14 to 24 bits. Brute force by dot product over every vertex.
TEST(Subdivision, GridSearchIsNearestOnBasesWithWideFaces) {
  for (const Config c : {Config{"subdivision", "tetrahedron", 16}, Config{"subdivision", "triakis-tetrahedron", 16}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    ASSERT_TRUE(codec->encodes_nearest()) << label(c);
    std::vector<Vec3> dirs;
    for (std::uint32_t code = 0; codec->is_valid(code); ++code) dirs.push_back(codec->direction(code));
    std::vector<Vec3> probes{{-0x1.c453d90f057a2p-4, -0x1.fcde5430e6296p-1, 0.0},  // the counterexample
                             {-0x1.43d136248491p-2, -0x1.e5b9d136c6d98p-1, 0.0}};
    const Polyhedron base = make_polyhedron(c.base);
    for (const Triangle& t : base.faces)
      for (int k = 0; k < 3; ++k) {
        const Vec3 a = base.vertices[t[k]], b = base.vertices[t[(k + 1) % 3]], o = base.vertices[t[(k + 2) % 3]];
        for (const double w : {0.3, 0.5, 0.7}) probes.push_back(normalized(normalized(w * a + (1 - w) * b) + 0.05 * o));
      }
    std::mt19937_64 rng(17);
    for (std::size_t s = 0; s < 3000 / normpack_test::scale(); ++s) probes.push_back(random_unit(rng));
    for (const Vec3& n : probes) {
      double best = -2;
      for (const Vec3& v : dirs) best = std::max(best, dot(n, v));
      const Vec3 u = normalized(n);
      EXPECT_GE(dot(u, codec->direction(core(*codec).encode_unit(u))), best / norm(n) - 1e-14)
          << label(c) << " at (" << n.x << ", " << n.y << ", " << n.z << ")";
    }
  }
}

// The grid's FIND_FACE returns the paper's face for every input, including
// those on edges and corners.
TEST(FindFace, GridLocatorMatchesTheScan) {
  for (const char* name : {"covering-34", "icosahedron", "octahedron", "tetrahedron", "disdyakis-triacontahedron"}) {
    const Polyhedron p = make_polyhedron(name);
    const FaceLocator scan(p);
    const GridFaceLocator grid(p);
    std::mt19937_64 rng(5);
    std::vector<Vec3> probes;
    for (int s = 0; s < 100000; ++s) probes.push_back(random_unit(rng));
    for (const Triangle& t : p.faces)
      for (int k = 0; k < 3; ++k) {
        const Vec3 a = p.vertices[t[k]], b = p.vertices[t[(k + 1) % 3]];
        probes.push_back(a);
        for (double w : {0.5, 0.25, 1e-9}) probes.push_back(normalized(w * a + (1 - w) * b));
        probes.push_back(to_vec3(jiggle(normalized(a + b), rng)));
      }
    for (const Vec3& n : probes) ASSERT_EQ(grid.find(n), scan.find(n)) << name;
  }
}

// The certified bound on each target's batch output, at adversarial inputs.
TEST(SimdBound, EveryTargetKeepsTheBound) {
  for (const Config c : {Config{"subdivision", "covering-17", 16}, Config{"barycentric", "covering-34", 16},
                         Config{"barycentric", "covering-34", 24}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    const double bound = codec->error_bound() + codec->float_allowance();
    std::vector<Float3> in = inputs_for(*codec, 100000, 3);
    for (const std::int64_t target : simd::compiled_targets()) {
      simd::force_target(target);
      std::vector<std::uint32_t> codes(in.size());
      codec->encode(in, codes);
      std::vector<Float3> back(in.size());
      codec->decode(codes, back);
      for (std::size_t i = 0; i < in.size(); ++i) {
        const auto u = unit_direction(to_vec3(in[i]));
        if (!u) continue;
        ASSERT_LE(angle_between(to_vec3(in[i]), to_vec3(back[i])), bound) << label(c) << " " << simd::target_name(target);
      }
    }
    simd::force_target(0);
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

// Batches whose output reaches kStreamingDecodeBytes take the non-temporal
// store path: the same bits as the scalar reference on every target, for
// outputs on and off a 64-byte boundary, with invalid codes among them.
// Deering: a comparison method decoding by a table with holes
// (hull_bound_codec.hpp), where the AVX2 streaming and AVX-512 kernels defer
// whole vectors and a hole among them was once counted twice.
TEST(Streaming, LargeDecodesMatchTheReferenceOnEveryTarget) {
  for (const Config c : {Config{"subdivision", "covering-17", 16}, Config{"barycentric", "covering-34", 16},
                         Config{"barycentric", "covering-34", 24},
                         Config{"dense-barycentric", "lattice-115", 16}, Config{"table", "lattice-115", 16},
                         Config{"deering", "", 16}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    const std::size_t n = kStreamingDecodeBytes / sizeof(Float3) + 4099;
    std::mt19937_64 rng(21);
    const std::uint64_t range = std::uint64_t{1} << c.bits;
    std::vector<std::uint32_t> codes(n);
    for (auto& code : codes) code = static_cast<std::uint32_t>(rng() % range);
    for (std::size_t i = 0; i < n; i += 997) codes[i] = 0xFFFFFFFFu;  // invalid for every codec here
    std::vector<Float3> ref(n);
    std::size_t invalid = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto f = codec->decode(codes[i]);
      invalid += !f;
      ref[i] = f.value_or(Float3{});
    }
    ASSERT_GT(invalid, 0u) << label(c);
    std::vector<float> buffer(3 * n + 16);
    set_batch_threads(1);
    for (const std::int64_t target : simd::compiled_targets()) {
      simd::force_target(target);
      for (const std::size_t offset : {std::size_t{0}, std::size_t{1}, std::size_t{7}}) {
        const std::string what = label(c) + " on " + simd::target_name(target) + ", offset " + std::to_string(offset);
        std::fill(buffer.begin(), buffer.end(), 9.0f);
        float* xyz = buffer.data() + offset;
        const DecodeReport dr = codec->decode(codes, std::span<Float3>(reinterpret_cast<Float3*>(xyz), n));
        EXPECT_EQ(dr.invalid_count, invalid) << what;
        ASSERT_EQ(std::memcmp(xyz, ref.data(), n * sizeof(Float3)), 0) << what;
        for (std::size_t k = 0; k < offset; ++k) ASSERT_EQ(buffer[k], 9.0f) << what;
        for (std::size_t k = offset + 3 * n; k < buffer.size(); ++k) ASSERT_EQ(buffer[k], 9.0f) << what;
      }
    }
    simd::force_target(0);
    set_batch_threads(0);
  }
}

}  // namespace
