// Every codec's batch paths against its scalar reference, bit for bit, on
// every SIMD target this binary holds (and the CPU runs): the contiguous
// and strided encodes, decodes in one batch and in batches too small for
// the decode cache, on random and adversarial inputs at several budgets;
// the threaded path and the structure-of-arrays and snorm16 layouts; the
// streaming decode; and the certified bound on every target's output.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <limits>
#include <span>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "codecs/common/nearest_grid.hpp"
#include "kernels/decode_cache.hpp"
#include "kernels/targets.hpp"
#include "core/codec_core.hpp"
#include "simd_test_util.hpp"
#include "test_support.hpp"

using namespace normpack;
using namespace simd_test;

namespace {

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
    // The octahedral methods' own kernels (octahedral_encode_decode.hpp), odd and
    // even budgets, the finest where the float filter defers most.
    {"octahedral", "", 4}, {"octahedral", "", 9}, {"octahedral", "", 16}, {"octahedral", "", 24}, {"octahedral", "", 32},
    {"octahedral-precise", "", 4}, {"octahedral-precise", "", 13}, {"octahedral-precise", "", 16},
    {"octahedral-precise", "", 24}, {"octahedral-precise", "", 32},
    // The comparison methods' table decode (hull_bound_codec.hpp).
    {"fibonacci", "", 12}, {"healpix", "", 14}, {"cube", "", 16}, {"deering", "", 16},
};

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

INSTANTIATE_TEST_SUITE_P(Codecs, SimdTargets, ::testing::ValuesIn(kConfigs), [](const auto& info) { return test_name(info.param); });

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
