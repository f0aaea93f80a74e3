// The octahedral kernels alone, on every target: the float filter keeps
// almost every lane, and the double kernel that takes what it defers gives
// the scalar reference's codes. (Both methods' batch paths against the
// reference: test_simd_targets.cpp.)
#include <gtest/gtest.h>

#include <tuple>

#include "kernels/octahedral_encode_decode.hpp"
#include "kernels/targets.hpp"
#include "normpack/codec.hpp"
#include "simd_test_util.hpp"
#include "test_support.hpp"

using namespace normpack;
using namespace simd_test;

namespace {

using normpack_test::label;
using normpack_test::test_name;

// The octahedral float filter keeps what its margins allow: on random unit
// vectors it defers about 16 u s of the lanes for each coordinate's
// rounding (u = 2^-24, s = 2^(k-1) - 1), more for precise's chord test. A
// filter that deferred everything would pass the bit-for-bit tests
// (test_simd_targets.cpp).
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

}  // namespace
