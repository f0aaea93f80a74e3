// Data larger than the memory the tool is given (issue 24, finding 9): raw
// .f32 to .u32 and .npk and back, under an address-space limit (prlimit
// --as) well below the size of the files, so that any whole-file buffer
// fails the run. A generated input checks the values; sparse inputs (holes
// read as zeros, taking no disk) check the sizes.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <random>

#include "cli/cli_run.hpp"
#include "normpack/codec.hpp"

using namespace cli_test;

namespace {

// The tool needs about 100 MiB of address space for its code, its threads'
// stacks and its chunk buffers; every file below is well over this.
constexpr std::uint64_t kLimitMiB = 160;

std::string limited() { return "prlimit --as=" + std::to_string(kLimitMiB << 20); }

bool can_limit() {
  if (normpack_test::scale() > 1) return false;  // sanitizers reserve terabytes of address space
  return std::system("prlimit --version >/dev/null 2>&1") == 0;
}

#define REQUIRE_LIMITS()                                                                                   \
  if (!can_limit())                                                                                        \
  GTEST_SKIP() << "needs prlimit (util-linux) and a build without sanitizers (their shadow memory takes " \
                  "terabytes of address space, so an address-space limit cannot hold the tool)"

// A sparse file of `bytes` zeros: no disk used.
void sparse(const fs::path& p, std::uint64_t bytes) {
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, static_cast<off_t>(bytes)), 0);
  ::close(fd);
}

// A folder entry named NAME that is /dev/null, for outputs too large to keep.
fs::path null_named(const std::string& name) {
  const fs::path p = scratch() / name;
  fs::remove(p);
  fs::create_symlink("/dev/null", p);
  return p;
}


}  // namespace

TEST(CliStreaming, RawNormalsLargerThanMemoryRoundTripThroughU32AndNpk) {
  REQUIRE_LIMITS();
  // 24 M normals, 288 MB: beside a 160 MiB address space.
  constexpr std::size_t n = 24'000'000;
  const fs::path f32 = scratch() / "big.f32", u32 = scratch() / "big.u32", npk = scratch() / "big.npk",
                 back = scratch() / "big-back.f32";
  {
    std::FILE* f = std::fopen(f32.c_str(), "wb");
    ASSERT_TRUE(f);
    std::mt19937_64 rng(24);
    std::vector<float> block(3 * 1'000'000);
    for (std::size_t at = 0; at < n; at += 1'000'000) {
      for (std::size_t i = 0; i < block.size(); i += 3) {
        const auto u = normpack_test::random_unit(rng);
        block[i] = static_cast<float>(u.x), block[i + 1] = static_cast<float>(u.y), block[i + 2] = static_cast<float>(u.z);
      }
      ASSERT_EQ(std::fwrite(block.data(), 4, block.size(), f), block.size());
    }
    std::fclose(f);
  }
  ASSERT_EQ(fs::file_size(f32), 12 * n);

  CliRun r = run("encode " + q(f32) + " -o " + q(u32) + " --bits 16 -q --json", limited());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(fs::file_size(u32), 4 * n);
  const std::string name = r.out.substr(r.out.find("\"codec\": \"") + 10);
  const std::string full = name.substr(0, name.find('"'));  // method:base:bits
  const std::size_t c1 = full.find(':'), c2 = full.rfind(':');
  const auto picked = normpack::make_codec(
      {full.substr(0, c1), c1 == c2 ? "" : full.substr(c1 + 1, c2 - c1 - 1),
       static_cast<unsigned>(std::stoul(full.substr(c2 + 1)))});
  r = run("decode " + q(u32) + " -o " + q(back) + " --bits 16 -q", limited());
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(fs::file_size(back), 12 * n);

  r = run("encode " + q(f32) + " -o " + q(npk) + " --bits 16 -q", limited());
  ASSERT_EQ(r.code, 0) << r.err;
  r = run("info " + q(npk) + " --json", limited());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"normals\": " + std::to_string(n)), std::string::npos) << r.out.substr(0, 400);
  r = run("decode " + q(npk) + " -o " + q(null_named("npk-back.f32")) + " -q --json", limited());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"output_bytes\": " + std::to_string(12 * n)), std::string::npos) << r.out;

  // The values: every decoded normal within the codec's bound of its input
  // (the first and last million, and a sample between).
  std::FILE* a = std::fopen(f32.c_str(), "rb");
  std::FILE* b = std::fopen(back.c_str(), "rb");
  ASSERT_TRUE(a && b);
  std::vector<float> x(3000), y(3000);
  double worst = 0;
  for (std::size_t at = 0; at < n; at += (at < 1'000'000 || at > n - 1'000'000) ? 1000 : 997'000) {
    std::fseek(a, static_cast<long>(12 * at), SEEK_SET);
    std::fseek(b, static_cast<long>(12 * at), SEEK_SET);
    ASSERT_EQ(std::fread(x.data(), 4, x.size(), a), x.size());
    ASSERT_EQ(std::fread(y.data(), 4, y.size(), b), y.size());
    for (std::size_t i = 0; i < x.size(); i += 3)
      worst = std::max(worst, normpack::angle_between(normpack::to_vec3(normpack::Float3{x[i], x[i + 1], x[i + 2]}),
                                                      normpack::to_vec3(normpack::Float3{y[i], y[i + 1], y[i + 2]})));
  }
  std::fclose(a);
  std::fclose(b);
  EXPECT_LE(worst, picked->error_bound() + picked->float_allowance()) << picked->name();
  EXPECT_GT(worst, 0);
  for (const fs::path& p : {f32, u32, npk, back}) fs::remove(p);
}

TEST(CliStreaming, SparseInputsOfGigabytesStreamInConstantMemory) {
  REQUIRE_LIMITS();
  // 2 GB of zeros: 178 M normals without a direction, each kept as it was;
  // zstd makes the .npk small, and decoding writes 2 GB to /dev/null.
  constexpr std::uint64_t bytes = std::uint64_t{2} << 30;
  const std::uint64_t n = bytes / 12;
  const fs::path zeros = scratch() / "zeros.f32", npk = scratch() / "zeros.npk";
  sparse(zeros, n * 12);
  CliRun r = run("encode " + q(zeros) + " -o " + q(npk) + " --bits 16 --zstd-level 1 -q --json", limited());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"invalid_normals\": " + std::to_string(n)), std::string::npos) << r.out.substr(0, 600);
  EXPECT_LT(fs::file_size(npk), n / 100);
  r = run("decode " + q(npk) + " -o " + q(null_named("zeros-back.f32")) + " -q --json", limited());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"output_bytes\": " + std::to_string(12 * n)), std::string::npos) << r.out;

  // 1 GB of zero codes (code 0 is a direction of the subdivision codec) to
  // 3 GB of normals.
  const fs::path codes = scratch() / "zeros.u32";
  sparse(codes, std::uint64_t{1} << 30);
  r = run("decode " + q(codes) + " -o " + q(null_named("codes-back.f32")) +
              " --codec subdivision:covering-17:16 -q --json",
          limited());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"count\": " + std::to_string((std::uint64_t{1} << 30) / 4)), std::string::npos) << r.out;
  for (const fs::path& p : {zeros, npk, codes}) fs::remove(p);
}

TEST(CliStreaming, TheLimitIsRealAWholeFileBufferWouldFailUnderIt) {
  REQUIRE_LIMITS();
  // The same limit refuses what holds a file whole: the version-1 layout is
  // built in memory (288 MB of normals do not fit in 160 MiB).
  const fs::path zeros = scratch() / "zeros-v1.f32";
  sparse(zeros, 24'000'000 * 12);
  const CliRun r = run("encode " + q(zeros) + " -o " + q(scratch() / "v1.npk") + " --bits 16 -q --format-version 1",
                       limited());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("out of memory encoding it"), std::string::npos) << r.err;
  fs::remove(zeros);
}

// Found by review: a missing raw input was reported as the output's failure
// (exit 4), and a write past the file-size limit (SIGXFSZ) left the
// temporary file behind.
TEST(CliStreaming, AMissingRawInputIsBadInputNotAFailedOutput) {
  const CliRun r = run("encode " + q(scratch() / "no-such.f32") + " -o " + q(scratch() / "no-such-dir" / "x.npk") +
                       " --bits 16 -q");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("no-such.f32: cannot open"), std::string::npos) << r.err;
}

TEST(CliStreaming, AFileSizeLimitFailsTheWriteAndLeavesNoTemporaryFile) {
  const fs::path f32 = scratch() / "xfsz.f32", npk = scratch() / "xfsz.npk", dir = scratch() / "xfsz-out";
  std::string raw;
  for (int i = 0; i < 100'000; ++i) {
    const float v[3] = {1.0f, 0.001f * static_cast<float>(i % 1000), 0.5f};
    raw.append(reinterpret_cast<const char*>(v), sizeof v);
  }
  spit(f32, raw);
  ASSERT_EQ(run("encode " + q(f32) + " -o " + q(npk) + " --bits 16 -q").code, 0);
  fs::create_directories(dir);
  // 1.2 MB of output under a 200 KiB limit (ulimit -f counts 1 KiB blocks).
  const CliRun d = [&] {
    CliRun x;
    const std::string cmd = "bash -c 'ulimit -f 200; exec \"$0\" decode \"$1\" -o \"$2\" -q' '" +
                            normpack_test::cli_path() + "' " + q(npk) + " " + q(dir / "out.f32") + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    char buf[4096];
    std::size_t k;
    while ((k = fread(buf, 1, sizeof buf, p)) > 0) x.err.append(buf, k);
    const int status = pclose(p);
    x.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return x;
  }();
  EXPECT_EQ(d.code, 4) << d.err;
  EXPECT_NE(d.err.find("File too large"), std::string::npos) << d.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0)
      << "a temporary file was left behind";
}
