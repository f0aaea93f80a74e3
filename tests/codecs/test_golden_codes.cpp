// Every registered method, at a spread of bases and budgets, against hashes
// recorded before a change: its codes, reports, decoded floats, exact
// directions and snorm16 decodes on a fixed input set must stay bit for bit
// what they were. This is the check that a refactoring changed no behaviour.
//
// To record (only when a change of codes is intended and documented):
//   NORMPACK_GOLDEN_RECORD=tests/data/golden/codec_hashes.txt build/tests/test_golden_codes
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/codec_core.hpp"
#include "test_support.hpp"

using namespace normpack;

namespace {

using Config = normpack_test::CodecConfig;

const std::vector<Config>& golden_configs() {
  static const std::vector<Config> configs{
      {"subdivision", "covering-17", 12},      {"subdivision", "covering-17", 16},
      {"subdivision", "tetrahedron", 12},      {"subdivision", "octahedron", 14},
      {"subdivision", "icosahedron", 18},      {"subdivision", "cube", 20},
      {"barycentric", "covering-34", 12},      {"barycentric", "covering-34", 16},
      {"barycentric", "covering-34", 24},      {"barycentric", "covering-34", 32},
      {"barycentric", "octahedron", 10},       {"barycentric", "icosahedron", 20},
      {"barycentric", "tetrahedron", 14},      {"barycentric", "tetrahedron", 32},
      {"dense-barycentric", "lattice-115", 16}, {"dense-barycentric", "octahedron", 9},
      {"dense-barycentric", "covering-65", 24}, {"dense-barycentric", "covering-130", 24},
      {"dense-barycentric", "covering-130", 28}, {"dense-barycentric", "covering-130", 32},
      {"dense-barycentric", "icosahedron", 30}, {"dense-barycentric", "lattice-70", 20},
      {"geodesic", "covering-34", 12},         {"geodesic", "covering-34", 16},
      {"table", "lattice-115", 16},            {"bifs", "", 16},
      {"healpix", "", 14},                     {"cube", "", 16},
      {"spherical", "", 16},                   {"deering", "", 16},
      {"octahedron", "", 12},                  {"3dmc", "", 12},
      {"pnorms", "", 12},                      {"projection", "", 16},
      {"octahedral", "", 4},                   {"octahedral", "", 9},
      {"octahedral", "", 16},                  {"octahedral", "", 24},
      {"octahedral", "", 32},                  {"octahedral-precise", "", 4},
      {"octahedral-precise", "", 13},          {"octahedral-precise", "", 16},
      {"octahedral-precise", "", 24},          {"octahedral-precise", "", 32},
      {"fibonacci", "", 12},                   {"fibonacci", "", 16},
  };
  return configs;
}

// A fixed, portable stream of numbers (splitmix64): the inputs must not
// depend on a standard library's distributions.
struct SplitMix {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float unit_interval() { return float(next() >> 40) * 0x1p-24f; }  // [0, 1)
  float symmetric() { return 2.0f * unit_interval() - 1.0f; }
};

// Random vectors of many lengths, the axes and diagonals with signed zeros,
// vectors a few ulps off them, and invalid inputs (zero, NaN, infinities).
// More than kParallelBatch of them, so that batches run on threads.
std::vector<Float3> golden_inputs() {
  std::vector<Float3> in;
  SplitMix rng{20070704};
  const float lengths[] = {1.0f, 1e-30f, 3e30f, 0.5f, 1e-40f /* denormal */, 7.0f};
  for (std::size_t i = 0; i < kParallelBatch + 4463; ++i) {
    const float s = lengths[i % 6];
    in.push_back({s * rng.symmetric(), s * rng.symmetric(), s * rng.symmetric()});
  }
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) {
        const Float3 f{float(x), float(y), float(z)};
        in.push_back(f);
        in.push_back({std::nextafter(f.x, 2.0f), f.y, std::nextafter(f.z, -2.0f)});
        in.push_back({-0.0f * f.x, f.y == 0 ? -0.0f : f.y, f.z});
      }
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const Float3 f : {Float3{0, 0, 0}, Float3{-0.0f, 0, -0.0f}, Float3{nan, 0, 1}, Float3{0, inf, 0},
                         Float3{-inf, inf, 1}, Float3{1, 1, nan}})
    in.push_back(f);
  return in;
}

struct Fnv {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  }
  template <class T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
};

void hash_report(Fnv& f, std::size_t invalid, std::size_t first) {
  f.value(std::uint64_t(invalid));
  f.value(std::uint64_t(first));
}

// The codes to decode: the encoder's, the first codes in order, and random
// codes of the budget (some invalid for codecs with holes).
std::vector<std::uint32_t> codes_to_decode(const Codec& c, const std::vector<std::uint32_t>& encoded) {
  std::vector<std::uint32_t> codes(encoded.begin(), encoded.begin() + 8192);
  const std::uint64_t space = std::uint64_t{1} << c.bits();
  for (std::uint64_t k = 0; k < std::min<std::uint64_t>(space, 4096); ++k) codes.push_back(std::uint32_t(k));
  SplitMix rng{c.bits()};
  for (int k = 0; k < 4096; ++k) codes.push_back(std::uint32_t(rng.next() % space));
  return codes;
}

std::string hashes_of(const Codec& c, const std::vector<Float3>& in) {
  std::vector<std::uint32_t> codes(in.size());
  Fnv enc_batch, enc_single, dec_batch, dec_single, dir, snorm;
  const EncodeReport er = c.encode(std::span<const Float3>(in), std::span<std::uint32_t>(codes));
  enc_batch.bytes(codes.data(), codes.size() * 4);
  hash_report(enc_batch, er.invalid_count, er.first_invalid);
  for (const Float3 f : in) enc_single.value(c.encode(f).value_or(0xFFFFFFFFu));

  const std::vector<std::uint32_t> dcodes = codes_to_decode(c, codes);
  std::vector<Float3> out(dcodes.size());
  const DecodeReport dr = c.decode(std::span<const std::uint32_t>(dcodes), std::span<Float3>(out));
  dec_batch.bytes(out.data(), out.size() * sizeof(Float3));
  hash_report(dec_batch, dr.invalid_count, dr.first_invalid);
  std::vector<Snorm16x3> sn(dcodes.size());
  const DecodeReport sr = c.decode(std::span<const std::uint32_t>(dcodes), std::span<Snorm16x3>(sn));
  snorm.bytes(sn.data(), sn.size() * sizeof(Snorm16x3));
  hash_report(snorm, sr.invalid_count, sr.first_invalid);
  for (const std::uint32_t code : dcodes) {
    const auto f = c.decode(code);
    dec_single.value(f.has_value());
    if (f) dec_single.value(*f);
    if (c.is_valid(code)) dir.value(c.direction(code));
  }
  std::ostringstream s;
  s << std::hex << std::setfill('0');
  for (const Fnv* f : {&enc_batch, &enc_single, &dec_batch, &dec_single, &dir, &snorm})
    s << ' ' << std::setw(16) << f->h;
  return s.str().substr(1);
}

std::string golden_path() { return normpack_test::source_dir() + "/tests/data/golden/codec_hashes.txt"; }

std::map<std::string, std::string> recorded_hashes() {
  std::map<std::string, std::string> m;
  std::ifstream f(golden_path());
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto sp = line.find(' ');
    m[line.substr(0, sp)] = line.substr(sp + 1);
  }
  return m;
}

std::string key(const Config& c) { return std::string(c.method) + ":" + c.base + ":" + std::to_string(c.bits); }

TEST(GoldenCodes, EveryRegisteredMethodIsCovered) {
  for (const MethodInfo& m : codec_methods()) {
    bool found = false;
    for (const Config& c : golden_configs()) found = found || m.name == c.method;
    EXPECT_TRUE(found) << "method '" << m.name << "' has no golden configuration";
  }
}

TEST(GoldenCodes, CodesAndFloatsAreBitIdenticalToTheRecording) {
  const std::vector<Float3> in = golden_inputs();
  if (const char* record = std::getenv("NORMPACK_GOLDEN_RECORD")) {
    std::ofstream out(record);
    out << "# method:base:bits, then FNV-1a 64 of: batch codes and report, single codes, batch float\n"
           "# decodes and report, single decodes, exact directions, snorm16 decodes (test_golden_codes.cpp)\n";
    for (const Config& c : golden_configs()) out << key(c) << ' ' << hashes_of(*make_codec({c.method, c.base, c.bits}), in) << '\n';
    GTEST_SKIP() << "recorded to " << record;
  }
  const auto recorded = recorded_hashes();
  ASSERT_FALSE(recorded.empty()) << "no recording at " << golden_path();
  for (const Config& c : golden_configs()) {
    SCOPED_TRACE(key(c));
    const auto it = recorded.find(key(c));
    ASSERT_NE(it, recorded.end()) << "not recorded";
    EXPECT_EQ(hashes_of(*make_codec({c.method, c.base, c.bits}), in), it->second);
  }
}

}  // namespace
