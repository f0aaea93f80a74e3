// The guarantees of the paper's two codecs (subdivision and barycentric):
// exhaustive round trips, the certified bound under random and adversarial
// inputs, nearest-code optimality (Theorem 3), and the input policy.
#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <unordered_set>

#include "normpack/research/catalogue.hpp"
#include "core/codec_core.hpp"
#include "normpack/research/refine.hpp"
#include "test_support.hpp"

using namespace normpack;
using normpack_test::random_unit;
using normpack_test::scale;

namespace {

using Config = normpack_test::CodecConfig;
using normpack_test::label;
using normpack_test::test_name;

// Float round trip error of one input, as a user measures it: the float input
// against the float output.
double round_trip_error(const Codec& codec, Float3 in) {
  const auto code = codec.encode(in);
  EXPECT_TRUE(code.has_value());
  const auto out = codec.decode(*code);
  EXPECT_TRUE(out.has_value());
  return angle_between(to_vec3(in), to_vec3(*out));
}

// Moves v by a few float ulps in random directions, keeping it a float.
Float3 jiggle(Vec3 v, std::mt19937_64& rng) {
  Float3 f = to_float3(v);
  std::uniform_int_distribution<int> step(-4, 4);
  float* c[3] = {&f.x, &f.y, &f.z};
  for (float* x : c) {
    int s = step(rng);
    for (; s > 0; --s) *x = std::nextafter(*x, std::numeric_limits<float>::infinity());
    for (; s < 0; ++s) *x = std::nextafter(*x, -std::numeric_limits<float>::infinity());
  }
  return f;
}

std::vector<Float3> axis_and_diagonal_directions() {
  std::vector<Float3> out;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) out.push_back(to_float3(normalized(Vec3{double(x), double(y), double(z)})));
  // Signed zeros on the axes.
  out.push_back({-0.0f, -0.0f, 1.0f});
  out.push_back({0.0f, -0.0f, -1.0f});
  out.push_back({-0.0f, 1.0f, -0.0f});
  out.push_back({1.0f, -0.0f, 0.0f});
  return out;
}

// The worst error over inputs, in parallel.
double worst_error(const Codec& codec, const std::vector<Float3>& inputs) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, inputs.size()), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double worst) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const auto code = codec.encode(inputs[i]);
          if (!code) return std::numeric_limits<double>::infinity();
          const Float3 out = *codec.decode(*code);
          worst = std::max(worst, angle_between(to_vec3(inputs[i]), to_vec3(out)));
        }
        return worst;
      },
      [](double a, double b) { return std::max(a, b); });
}

// Adversarial inputs from the refined polyhedron itself: every vertex, every
// edge midpoint and every face circumcentre (the worst point of a face), each
// moved a few ulps.
std::vector<Float3> adversarial_inputs(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                                       std::mt19937_64& rng) {
  std::vector<Float3> out;
  for (const Vec3& v : vertices) out.push_back(jiggle(v, rng));
  for (const Triangle& t : faces) {
    const Vec3 a = vertices[t[0]], b = vertices[t[1]], c = vertices[t[2]];
    out.push_back(jiggle(face_normal(a, b, c), rng));
    out.push_back(to_float3(face_normal(a, b, c)));
    out.push_back(jiggle(normalized(a + b), rng));
    out.push_back(jiggle(normalized(b + c), rng));
    out.push_back(jiggle(normalized(c + a), rng));
  }
  return out;
}

Polyhedron refined_mesh(const Config& c) {
  const Polyhedron base = make_polyhedron(c.base);
  if (std::string(c.method) == "subdivision") {
    SubdivisionMesh m = subdivide(base, *subdivision_level_for_bits(base.faces.size(), c.bits));
    return {"refined", m.vertices, m.faces.back()};
  }
  return barycentric_mesh(base, barycentric_layout_for_bits(base.faces.size(), c.bits)->d);
}

const Config kExhaustive[] = {
    {"subdivision", "icosahedron", 12},  {"subdivision", "covering-17", 12}, {"subdivision", "cube", 16},
    {"subdivision", "covering-17", 16},  {"subdivision", "tetrahedron", 12}, {"barycentric", "octahedron", 12},
    {"barycentric", "covering-34", 12},  {"barycentric", "icosahedron", 16}, {"barycentric", "covering-34", 16},
    {"barycentric", "disdyakis-triacontahedron", 16},
};

}  // namespace

TEST(Codec, RejectsBadSpecsWithClearMessages) {
  EXPECT_THROW(make_codec({"nonsense", "icosahedron", 16}), std::invalid_argument);
  try {
    make_codec({"subdivision", "no-such-base", 16});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-base"), std::string::npos);
  }
  try {
    make_codec({"barycentric", "covering-34", 7});  // 64 faces need 6 + 2 bits at least
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("8 to 32"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_codec({"subdivision", "covering-17", 3}), std::invalid_argument);
  EXPECT_THROW(make_codec({"subdivision", "covering-17", 25}), std::invalid_argument);
  EXPECT_THROW(make_codec({"barycentric", "covering-34", 33}), std::invalid_argument);
  EXPECT_THROW(make_codec({"subdivision", "", 16}), std::invalid_argument);
}

TEST(Codec, EveryBudgetOfBothMethodsBuilds) {
  for (unsigned b = 4; b <= 20; ++b) {
    const auto c = make_codec({"subdivision", "octahedron", b});
    EXPECT_EQ(c->bits(), b);
    EXPECT_LE(c->unique_normals(), std::uint64_t{1} << b);
  }
  for (unsigned b = 5; b <= 32; ++b) {  // the octahedron's 8 faces need 3 + 2 bits
    const auto c = make_codec({"barycentric", "octahedron", b});
    EXPECT_EQ(c->bits(), b);
    EXPECT_TRUE(c->is_valid(0));
    EXPECT_FALSE(c->is_valid(std::uint32_t(std::uint64_t{1} << b) - 1)) << b;  // i + j > d
  }
}

class Exhaustive : public ::testing::TestWithParam<Config> {};

// Every code: the decoded vector is unit length, and the encoder maps it back
// to the same code (for barycentric codes naming a lattice point shared by
// faces, to its canonical code, whose decoded bits are the same).
TEST_P(Exhaustive, EveryCodeRoundTrips) {
  const Config c = GetParam();
  const auto codec = make_codec({c.method, c.base, c.bits});
  const std::uint64_t codes = std::uint64_t{1} << c.bits;
  std::unordered_set<std::uint32_t> produced;
  std::uint64_t valid = 0, mismatches = 0;
  for (std::uint64_t i = 0; i < codes; ++i) {
    const auto code = static_cast<std::uint32_t>(i);
    const auto f = codec->decode(code);
    if (!f) continue;
    ++valid;
    const Vec3 v = to_vec3(*f);
    ASSERT_NEAR(norm(v), 1.0, 2e-7) << label(c) << " code " << code;
    ASSERT_NEAR(norm(codec->direction(code)), 1.0, 1e-15);
    const std::uint32_t back = *codec->encode(*f);
    if (back != code) {
      // Only a duplicate of a shared lattice point may map elsewhere, and then
      // to a code with bit-identical direction.
      ++mismatches;
      ASSERT_EQ(std::string(c.method), "barycentric") << label(c) << " code " << code << " -> " << back;
      ASSERT_EQ(codec->direction(back), codec->direction(code)) << label(c) << " code " << code;
      ASSERT_EQ(*codec->encode(*codec->decode(back)), back) << "canonical code must be a fixed point";
    }
    produced.insert(back);
  }
  EXPECT_EQ(produced.size(), codec->unique_normals()) << label(c);
  if (std::string(c.method) == "subdivision") EXPECT_EQ(valid, codec->unique_normals());
  else EXPECT_GT(mismatches, 0u);  // shared edges exist on every base
}

INSTANTIATE_TEST_SUITE_P(Codecs, Exhaustive, ::testing::ValuesIn(kExhaustive),
                         [](const auto& info) { return test_name(info.param); });

class Bound : public ::testing::TestWithParam<Config> {};

// The certified bound holds for random inputs, and for adversarial ones where
// it is tight (face circumcentres), within the derived float allowance.
TEST_P(Bound, NeverExceededAndTight) {
  const Config c = GetParam();
  const auto codec = make_codec({c.method, c.base, c.bits});
  const double bound = codec->error_bound();
  std::mt19937_64 rng(1234 + c.bits);
  const Polyhedron mesh = refined_mesh(c);
  std::vector<Float3> inputs = adversarial_inputs(mesh.vertices, mesh.faces, rng);
  const double adversarial = worst_error(*codec, inputs);
  EXPECT_LE(adversarial, bound + codec->float_allowance()) << label(c);
  // The circumcentre of the worst face is at the bound itself.
  EXPECT_GE(adversarial, bound * (1 - 1e-4)) << label(c);
  const double axes = worst_error(*codec, axis_and_diagonal_directions());
  EXPECT_LE(axes, bound + codec->float_allowance());

  inputs.clear();
  const std::size_t n = 2'000'000 / scale();
  for (std::size_t i = 0; i < n; ++i) inputs.push_back(to_float3(random_unit(rng)));
  const double random = worst_error(*codec, inputs);
  EXPECT_LE(random, bound + codec->float_allowance()) << label(c);
  EXPECT_GE(random, bound * 0.8) << label(c);  // a dense sample comes close
}

INSTANTIATE_TEST_SUITE_P(Codecs, Bound, ::testing::ValuesIn(kExhaustive),
                         [](const auto& info) { return test_name(info.param); });

// Table 2's two configurations at full size: ten million random normals each.
TEST(Bound, TenMillionRandomNormalsOnTable2Configurations) {
  for (const Config c : {Config{"subdivision", "covering-17", 16}, Config{"barycentric", "covering-34", 24}}) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    std::vector<Float3> inputs(10'000'000 / scale());
    std::mt19937_64 rng(99);
    for (Float3& f : inputs) f = to_float3(random_unit(rng));
    const double worst = worst_error(*codec, inputs);
    EXPECT_LE(worst, codec->error_bound() + codec->float_allowance()) << label(c);
    EXPECT_GE(worst, codec->error_bound() * 0.9) << label(c);
  }
}

// Barycentric at 24 and 32 bits, where the explicit mesh is too large to
// enumerate here: random lattice triangles, each checked against its own
// circumradius. A point well inside a triangle (its circumcentre, a random
// interior point) is located in that triangle, so its error can be at most
// that triangle's circumradius; and never more than the codec's bound.
TEST(Bound, LatticeTrianglesAt24And32BitsAgainstTheirOwnCircumradius) {
  for (unsigned bits : {24u, 32u}) {
    const auto codec = make_codec({"barycentric", "covering-34", bits});
    const Polyhedron base = make_polyhedron("covering-34");
    const auto faces = canonical_faces(base);
    const std::uint32_t d = barycentric_layout_for_bits(base.faces.size(), bits)->d;
    std::mt19937_64 rng(bits);
    std::uniform_real_distribution<double> unit(0.1, 1.0);
    double worst_ratio = 0;
    for (int s = 0; s < 100000 / static_cast<int>(scale()); ++s) {
      const CanonicalFace& f = faces[rng() % faces.size()];
      const std::uint32_t i = static_cast<std::uint32_t>(rng() % d);
      const std::uint32_t j = static_cast<std::uint32_t>(rng() % (d - i));
      const std::uint32_t k = d - 1 - i - j;  // lower triangle (i+1,j,k),(i,j+1,k),(i,j,k+1)
      const Vec3 a = barycentric_point(f, i + 1, j, k), b = barycentric_point(f, i, j + 1, k),
                 c = barycentric_point(f, i, j, k + 1);
      const double radius = spherical_circumradius(a, b, c);
      const double wa = unit(rng), wb = unit(rng), wc = unit(rng);
      // The canonical vertex order may run clockwise: take the circumcentre
      // on the triangle's side of the sphere.
      Vec3 centre = face_normal(a, b, c);
      if (dot(centre, a) < 0) centre = -centre;
      for (const Vec3 p : {centre, normalized(wa * a + wb * b + wc * c)}) {
        const Float3 in = to_float3(p);
        const double err = round_trip_error(*codec, in);
        ASSERT_LE(err, radius + codec->float_allowance()) << bits << " bits, face triangle " << i << "," << j;
        worst_ratio = std::max(worst_ratio, err / radius);
      }
    }
    EXPECT_GT(worst_ratio, 0.999);  // the circumcentres reach their radius
    if (bits == 24) {
      std::vector<Float3> inputs;
      for (int s = 0; s < 100000; ++s) inputs.push_back(to_float3(random_unit(rng)));
      EXPECT_LE(worst_error(*codec, inputs), codec->error_bound() + codec->float_allowance());
    }
  }
}

// Theorem 3: where the refined faces are acute and the refinement convex, the
// encoder returns the nearest code. Checked against brute force over all codes.
TEST(Optimality, NearestCodeWhereTheoremThreeApplies) {
  const Config configs[] = {{"subdivision", "icosahedron", 10}, {"subdivision", "covering-17", 11},
                            {"subdivision", "cube", 12},        {"barycentric", "icosahedron", 11},
                            {"barycentric", "covering-34", 12}, {"barycentric", "octahedron", 10},
                            {"subdivision", "tetrahedron", 10}};
  int claimed = 0;
  for (const Config& c : configs) {
    const auto codec = make_codec({c.method, c.base, c.bits});
    if (!codec->encodes_nearest()) {
      // Not acute or not convex: only the bound is promised (tested above).
      EXPECT_EQ(std::string(c.base), "tetrahedron") << label(c) << " unexpectedly lost Theorem 3";
      continue;
    }
    ++claimed;
    std::vector<Vec3> dirs;
    for (std::uint64_t i = 0; i < (std::uint64_t{1} << c.bits); ++i)
      if (codec->is_valid(static_cast<std::uint32_t>(i))) dirs.push_back(codec->direction(static_cast<std::uint32_t>(i)));
    std::mt19937_64 rng(7);
    for (int s = 0; s < 20000 / static_cast<int>(scale()); ++s) {
      const Vec3 n = random_unit(rng);
      double best = -2;
      for (const Vec3& v : dirs) best = std::max(best, dot(n, v));
      const double got = dot(n, codec->direction(core(*codec).encode_unit(n)));
      ASSERT_GE(got, best - 1e-14) << label(c);
    }
  }
  EXPECT_GE(claimed, 6);
}

TEST(InputPolicy, ZeroNanInfiniteAreReportedNotEncoded) {
  const auto codec = make_codec({"barycentric", "covering-34", 16});
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(codec->encode(Float3{0, 0, 0}).has_value());
  EXPECT_FALSE(codec->encode(Float3{-0.0f, 0, -0.0f}).has_value());
  EXPECT_FALSE(codec->encode(Float3{nan, 0, 1}).has_value());
  EXPECT_FALSE(codec->encode(Float3{0, inf, 0}).has_value());
  EXPECT_FALSE(codec->encode(Float3{-inf, inf, 0}).has_value());

  std::vector<Float3> in{{1, 0, 0}, {0, 0, 0}, {0, 1, 0}, {nan, nan, nan}, {0, 0, inf}};
  std::vector<std::uint32_t> out(in.size(), 12345);
  const EncodeReport r = codec->encode(in, out);
  EXPECT_EQ(r.invalid_count, 3u);
  EXPECT_EQ(r.first_invalid, 1u);
  EXPECT_EQ(out[1], 0u);
  EXPECT_EQ(out[0], *codec->encode(Float3{1, 0, 0}));
  EXPECT_EQ(out[2], *codec->encode(Float3{0, 1, 0}));
}

TEST(InputPolicy, NonUnitAndDenormalInputsKeepTheirDirection) {
  const auto codec = make_codec({"subdivision", "covering-17", 16});
  std::mt19937_64 rng(3);
  const float denorm = std::numeric_limits<float>::denorm_min();
  for (int s = 0; s < 2000; ++s) {
    const Vec3 u = random_unit(rng);
    const std::uint32_t expect = core(*codec).encode_unit(u);
    for (double len : {1e-30, 1e-3, 7.0, 1e30})
      EXPECT_EQ(*codec->encode(Vec3{u.x * len, u.y * len, u.z * len}), expect);
  }
  // Denormal float components: (denorm, 0, 0) is the +x axis.
  EXPECT_EQ(*codec->encode(Float3{denorm, 0, 0}), *codec->encode(Float3{1, 0, 0}));
  EXPECT_EQ(*codec->encode(Float3{0, -denorm, 0}), *codec->encode(Float3{0, -1, 0}));
  const Float3 tiny{3 * denorm, 4 * denorm, 0};
  EXPECT_LE(round_trip_error(*codec, tiny), codec->error_bound() + codec->float_allowance());
  EXPECT_LE(round_trip_error(*codec, Float3{3e38f, -3e38f, 3e38f}), codec->error_bound() + codec->float_allowance());
}

TEST(Batch, StridedAndContiguousAgreeAndSizesAreChecked) {
  const auto codec = make_codec({"barycentric", "covering-34", 24});
  struct Vertex { float px, py, pz; Float3 n; float uv[2]; };
  std::vector<Vertex> buffer(1000);
  std::vector<Float3> normals(buffer.size());
  std::mt19937_64 rng(5);
  for (std::size_t i = 0; i < buffer.size(); ++i) {
    normals[i] = to_float3(random_unit(rng));
    buffer[i] = {1, 2, 3, normals[i], {4, 5}};
  }
  std::vector<std::uint32_t> a(buffer.size()), b(buffer.size());
  ASSERT_TRUE(codec->encode(normals, a).ok());
  ASSERT_TRUE(codec->encode(StridedFloat3{reinterpret_cast<const std::byte*>(&buffer[0].n), sizeof(Vertex), buffer.size()}, b).ok());
  EXPECT_EQ(a, b);
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], *codec->encode(normals[i]));

  std::vector<Float3> back(a.size());
  ASSERT_TRUE(codec->decode(a, back).ok());
  std::vector<Vertex> out = buffer;
  ASSERT_TRUE(codec->decode(a, MutableStridedFloat3{reinterpret_cast<std::byte*>(&out[0].n), sizeof(Vertex), out.size()}).ok());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(out[i].n, back[i]);
    ASSERT_EQ(out[i].px, 1.0f);  // neighbours in the vertex untouched
    ASSERT_EQ(out[i].uv[1], 5.0f);
  }
  std::vector<std::uint32_t> short_out(10);
  EXPECT_THROW(codec->encode(normals, short_out), std::invalid_argument);
  EXPECT_THROW(codec->encode(StridedFloat3{reinterpret_cast<const std::byte*>(normals.data()), 8, 10}, short_out),
               std::invalid_argument);
}

TEST(Batch, InvalidCodesAreReported) {
  const auto sub = make_codec({"subdivision", "covering-17", 16});
  std::vector<std::uint32_t> codes{0, 61441, 61442, 65535, 5};
  std::vector<Float3> out(codes.size());
  const DecodeReport r = sub->decode(codes, out);
  EXPECT_EQ(r.invalid_count, 2u);
  EXPECT_EQ(r.first_invalid, 2u);
  EXPECT_EQ(out[2], (Float3{0, 0, 0}));
  EXPECT_FALSE(sub->decode(61442).has_value());

  const auto bary = make_codec({"barycentric", "covering-34", 16});  // 6 face bits, c = 5, d = 31
  EXPECT_TRUE(bary->is_valid((63u << 10) | (31u << 5) | 0u));
  EXPECT_FALSE(bary->is_valid((63u << 10) | (31u << 5) | 1u));  // i + j = 32 > d
  EXPECT_FALSE(bary->is_valid((64u << 10)));                    // face 64 of 64
}
