// Choices that cost nothing, and reads that fail loudly, through the real
// CLI: raw mode chooses its codec as .npk output does and names it so that
// decode can follow; the frontier's codecs are ready at once (their bounds
// compiled in: tests/CMakeLists.txt gives this file a TIMEOUT that a 32-bit
// certification at run time would overrun); a costly named method says so
// in its help and on stderr before the wait; exit codes match each help;
// a read the kernel fails is an error naming the byte, exit 2.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "normpack/codec.hpp"
#include "normpack/frontier.hpp"
#include "test_support.hpp"

using namespace normpack;
using namespace cli_test;

namespace {

const std::vector<Float3> kNormals{{0, 0, 1}, {0.6f, 0, 0.8f}, {0, -1, 0}, {0.48f, 0.6f, 0.64f}};

fs::path raw_normals(const std::string& name) {
  const fs::path f = scratch() / name;
  spit(f, std::string(reinterpret_cast<const char*>(kNormals.data()), kNormals.size() * 12));
  return f;
}

std::string bytes_of(const void* p, std::size_t n) { return {static_cast<const char*>(p), n}; }

std::string frontier_name(unsigned bits) {
  const auto c = best_codec(bits, false);
  return make_codec(c->spec)->name();
}

// frontier --png draws no text: it must say so, and where the readable plot comes from.
TEST(CliChoices, FrontierPngNamesTheReadablePlot) {
  const fs::path png = scratch() / "frontier.png";
  const CliRun r = run("frontier --from 8 --to 10 --png " + q(png));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(png));
  EXPECT_NE(r.err.find("python3 -m normpack.plots frontier -o " + png.string()), std::string::npos) << r.err;
}

TEST(CliChoices, RawModeChoosesAsNpkOutputDoesAndNamesItsCodec) {
  const fs::path f32 = raw_normals("choice.f32"), u32 = scratch() / "choice.u32", npk = scratch() / "choice.npk";
  const std::string want = frontier_name(24);
  CliRun r = run("encode " + q(f32) + " -o " + q(u32) + " --bits 24");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("codec " + want + " ("), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("decode with --codec " + want), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("note:"), std::string::npos) << r.err;
  r = run("encode -q --json " + q(f32) + " -o " + q(u32) + " --bits 24");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["codec"], want);
  r = run("encode -q --json " + q(f32) + " -o " + q(npk) + " --bits 24");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["codec"]["codec"], want);

  const auto codec = make_codec(best_codec(24, false)->spec);
  std::vector<std::uint32_t> codes(kNormals.size());
  codec->encode(kNormals, codes);
  EXPECT_EQ(slurp(u32), bytes_of(codes.data(), codes.size() * 4));
  std::vector<Float3> decoded(kNormals.size());
  codec->decode(codes, decoded);
  const std::string want_back = bytes_of(decoded.data(), decoded.size() * 12);
  // The printed name, as it is, and the same flags both decode the codes.
  const fs::path back = scratch() / "choice-back.f32", back2 = scratch() / "choice-back2.f32";
  r = run("decode -q " + q(u32) + " -o " + q(back) + " --codec " + want);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(back), want_back);
  r = run("decode -q " + q(u32) + " -o " + q(back2) + " --bits 24");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(back2), want_back);
}

TEST(CliChoices, CodecNamesOfEveryShape) {
  const fs::path f32 = raw_normals("names.f32"), u32 = scratch() / "names.u32";
  // A method without a base: METHOD:BITS.
  CliRun r = run("encode -q --json " + q(f32) + " -o " + q(u32) + " --codec octahedral:16");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["codec"], "octahedral:16");
  r = run("encode -q --json " + q(f32) + " -o " + q(u32) + " --codec subdivision:covering-17:16");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["codec"], "subdivision:covering-17:16");
  for (const char* bad : {"subdivision", ":16", "subdivision:covering-17:x", "subdivision::16", "subdivision:0",
                          "no-such-method:16"}) {
    r = run("encode -q " + q(f32) + " -o " + q(u32) + " --codec " + bad);
    EXPECT_EQ(r.code, 1) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("Error: "), std::string::npos) << r.err;
  }
  r = run("encode -q " + q(f32) + " -o " + q(u32) + " --codec octahedral:16 --bits 16");
  EXPECT_EQ(r.code, 1) << r.err;
  const fs::path npk = scratch() / "names.npk";
  ASSERT_EQ(run("encode -q " + q(f32) + " -o " + q(npk) + " --codec octahedral:16").code, 0);
  EXPECT_EQ(run("decode -q " + q(npk) + " -o " + q(scratch() / "names-back.f32") + " --codec octahedral:16").code, 1);
}

// 32 bits: the frontier's codec certifies 2^32 codes in about a minute; its
// compiled bound makes it as quick as any other.
TEST(CliChoices, TheFrontiersWidestCodecIsReadyAtOnce) {
  const fs::path f32 = raw_normals("wide.f32");
  for (const char* out : {"wide.npk", "wide.u32"}) {
    const CliRun r = run("encode --json " + q(f32) + " -o " + q(scratch() / out) + " --bits 32");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err.find("note:"), std::string::npos) << r.err;
  }
  const CliRun r = run("encode -q --json " + q(f32) + " -o " + q(scratch() / "wide2.npk") + " --bits 32");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out)["codec"];
  EXPECT_EQ(j["eps_max_rad"].get<double>(), best_codec(32, false)->error_bound);
  EXPECT_TRUE(j["encodes_nearest"].is_null()) << j;  // known only from the full certificate
}

TEST(CliChoices, CostlyConstructionsSaySoFirst) {
  for (const char* cmd : {"encode", "decode", "verify"}) {
    const CliRun h = run(std::string(cmd) + " --help");
    EXPECT_NE(h.out.find("fibonacci at 24 bits: over a minute"), std::string::npos) << cmd << ": " << h.out;
  }
  // A named method at many bits: the note comes before the wait (here the
  // construction then fails fast, as this budget is past the method's).
  const fs::path f32 = raw_normals("costly.f32");
  CliRun r = run("encode " + q(f32) + " -o " + q(scratch() / "costly.npk") + " --method subdivision --base octahedron --bits 31");
  EXPECT_NE(r.err.find("note: subdivision on octahedron at 31 bits is no frontier row"), std::string::npos) << r.err;
  r = run("encode -q " + q(f32) + " -o " + q(scratch() / "costly.npk") + " --method subdivision --base octahedron --bits 31");
  EXPECT_EQ(r.err.find("note:"), std::string::npos) << r.err;
}

TEST(CliChoices, ExitCodesMatchTheHelp) {
  EXPECT_NE(run("decode --help").out.find("3 --max-error not reachable"), std::string::npos);
  const fs::path f32 = raw_normals("exit.f32"), u32 = scratch() / "exit.u32";
  ASSERT_EQ(run("encode -q " + q(f32) + " -o " + q(u32)).code, 0);
  CliRun r = run("decode -q " + q(u32) + " -o " + q(scratch() / "exit-back.f32") + " --max-error 0.00001");
  EXPECT_EQ(r.code, 3) << r.err;
  // A fine input with a codec that cannot be built at that budget: usage.
  r = run("encode -q " + q(f32) + " -o " + q(scratch() / "exit.npk") + " --method fibonacci --bits 25");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("fibonacci:25: the code-set bound is computed up to 24 bits; choose fewer bits"),
            std::string::npos) << r.err;
  r = run("encode -q " + q(f32) + " -o " + q(scratch() / "exit.u32") + " --method fibonacci --bits 25");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(run("encode --help").out.find("1 usage (bad options, or a codec that cannot be built"), std::string::npos);
}

// This process's memory at address 0 is unmapped: reading /proc/PID/mem there
// fails with EIO, a read failure the kernel makes for real.
TEST(CliChoices, AFailedReadIsAnErrorNamingTheByte) {
  const fs::path ply = scratch() / "mem.ply", npk = scratch() / "mem.npk", f32 = scratch() / "mem.f32";
  for (const fs::path& p : {ply, npk, f32}) {
    fs::remove(p);
    fs::create_symlink("/proc/self/mem", p);
  }
  const std::string eio = std::strerror(EIO);
  CliRun r = run("encode -q " + q(ply) + " -o " + q(scratch() / "mem-out.npk"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(ply.string() + ": read failed at byte 0: " + eio), std::string::npos) << r.err;
  r = run("encode -q " + q(f32) + " -o " + q(scratch() / "mem-out.u32"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(f32.string() + ": read failed at byte 0: " + eio), std::string::npos) << r.err;
  r = run("info " + q(npk));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(npk.string() + ": read failed at byte 0: " + eio), std::string::npos) << r.err;
}

}  // namespace
