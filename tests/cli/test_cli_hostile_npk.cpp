// Hostile .npk files at the command line (issue 24, findings 2, 3, 4 and the
// out-of-memory half of 8): decompression bombs refused before they allocate,
// --max-memory, a stated bound that is not the codec's, input bytes escaped
// in messages, and verify going on past an input that ran out of memory.
#include <gtest/gtest.h>

#include <cstring>
#include <span>

#include "cli_run.hpp"
#include "normpack/codec.hpp"
#include "normpack/container.hpp"

namespace {

using namespace cli_test;

std::string le(std::uint64_t v, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += static_cast<char>(v >> (8 * i) & 0xff);
  return s;
}

std::uint32_t crc_of(const std::string& s) {
  return normpack::crc32(std::as_bytes(std::span(s.data(), s.size())));
}

// These tests edit version 1's layout: their files are encoded with
// --format-version 1 (tests/container/test_npk_v2.cpp covers version 2).
// A version-1 header as docs/format.md lays it out, with its checksum.
std::string header(const normpack::CodecSpec& codec, std::uint64_t normals, double bound) {
  std::string h = "\x89NPK\r\n\x1a\n";
  h += static_cast<char>(1);
  h += static_cast<char>(codec.bits);
  h += static_cast<char>(codec.method.size());
  h += static_cast<char>(codec.base.size());
  h += le(0, 4) + le(normals, 8) + le(0, 8) + le(normpack::base_fingerprint(codec.base), 8);
  std::uint64_t b;
  std::memcpy(&b, &bound, 8);
  h += le(b, 8) + codec.method + codec.base;
  return h + le(crc_of(h), 4);
}

std::string section(const std::string& tag, bool zstd, const std::string& payload, std::uint64_t raw) {
  std::string s = tag + static_cast<char>(zstd ? 1 : 0) + std::string(3, '\0') + le(payload.size(), 8) + le(raw, 8) +
                  payload;
  return s + le(crc_of(s), 4);
}

// One zstd frame of `size` zero bytes, all RLE blocks of 128 KiB: 4 bytes
// of frame per 128 KiB of output.
std::string zero_frame(std::uint64_t size) {
  std::string f = le(0xFD2FB528u, 4);
  f += '\xC0';  // 8-byte content size, not single-segment
  f += '\x38';  // window 2^17
  f += le(size, 8);
  for (std::uint64_t left = size; left > 0;) {
    const std::uint64_t n = std::min<std::uint64_t>(left, 1u << 17);
    left -= n;
    f += le((n << 3) | (1u << 1) | (left == 0 ? 1u : 0u), 3) + '\0';
  }
  return f;
}

const normpack::Codec& codec8() {
  static const auto c = normpack::make_codec({"dense-barycentric", "covering-65", 8});
  return *c;
}

// A file of `normals` 8-bit codes, all 0, in one zstd frame of zeros.
fs::path bomb(const std::string& name, std::uint64_t normals) {
  const fs::path p = scratch() / name;
  spit(p, header({codec8().method(), codec8().base(), 8}, normals, codec8().error_bound()) + section("CODE", true, zero_frame(normals), normals));
  return p;
}

// `normpack ARGS` with its address space limited to `mib` MiB, where the
// build allows it (the sanitizers reserve terabytes of address space).
CliRun run_limited(const std::string& args, int mib) {
  if (normpack_test::scale() != 1) return run(args);
  return run(args, "prlimit --as=" + std::to_string(std::uint64_t(mib) << 20) + " --");
}

fs::path good_npk() {
  static const fs::path p = [] {
    const fs::path f32 = scratch() / "good.f32", npk = scratch() / "good.npk";
    std::string raw;
    for (int i = 0; i < 100; ++i) {
      const float v[3] = {1.0f, 0.01f * static_cast<float>(i), -0.5f};
      raw.append(reinterpret_cast<const char*>(v), sizeof v);
    }
    spit(f32, raw);
    const CliRun r = run("encode " + q(f32) + " -o " + q(npk) + " -q --format-version 1 " + kMeshCodec);
    EXPECT_EQ(r.code, 0) << r.err;
    return npk;
  }();
  return p;
}

TEST(HostileNpk, BombFilesAreRefusedBeforeTheyAllocate) {
  // 2^27 normals in 4 KB, and 2^30 in 33 KB: about 28 bytes a normal to
  // decode, so gigabytes; each is refused naming the file and the section,
  // well within a 512 MiB address space.
  for (const auto& [name, n] : {std::pair{"bomb4k.npk", std::uint64_t{1} << 27}, {"bomb33k.npk", std::uint64_t{1} << 30}}) {
    const fs::path f = bomb(name, n);
    EXPECT_LT(fs::file_size(f), 40000u);
    for (const std::string cmd : {"info " + q(f), "decode " + q(f) + " -o " + q(scratch() / "bomb.f32"),
                                  "verify " + q(f)}) {
      const CliRun r = run_limited(cmd, 512);
      EXPECT_EQ(r.code, 2) << cmd << "\n" << r.err;
      EXPECT_NE(r.err.find(f.string()), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("section CODE"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("memory limit"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
      EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
    }
  }
  EXPECT_FALSE(fs::exists(scratch() / "bomb.f32"));
}

TEST(HostileNpk, MaxMemoryRaisesAndLowersTheLimit) {
  const fs::path f = good_npk();
  CliRun r = run("decode " + q(f) + " -o " + q(scratch() / "g.f32") + " --max-memory 1K");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("memory limit of 0.0 MiB"), std::string::npos) << r.err;
  r = run("info " + q(f) + " --max-memory 1k");
  EXPECT_EQ(r.code, 2) << r.err;
  r = run("decode " + q(f) + " -o " + q(scratch() / "g.f32") + " --max-memory 64M");
  EXPECT_EQ(r.code, 0) << r.err;
  r = run("verify " + q(f) + " --max-memory 1G");
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* bad : {"12X", "G", "-1", "1.5G", "99999999999999999999"}) {
    r = run("info " + q(f) + " --max-memory " + bad);
    EXPECT_EQ(r.code, 1) << bad << "\n" << r.err;
    EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
  }
  // The bomb decodes with a limit that allows it: the limit is the only
  // thing that refused it.
  const fs::path small = bomb("bomb-small.npk", 1u << 20);
  EXPECT_EQ(run("decode " + q(small) + " -o " + q(scratch() / "s.f32") + " --max-memory 16M").code, 2);
  EXPECT_EQ(run("decode " + q(small) + " -o " + q(scratch() / "s.f32") + " --max-memory 64M").code, 0);
  EXPECT_EQ(fs::file_size(scratch() / "s.f32"), 12u << 20);
}

TEST(HostileNpk, VerifyGoesOnPastAnInputThatFails) {
  const fs::path b = bomb("bomb-v.npk", std::uint64_t{1} << 27), g = good_npk();
  CliRun r = run("verify " + q(b) + " " + q(g));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(b.string() + ": byte "), std::string::npos) << r.err;
  EXPECT_NE(r.out.find(g.string() + ": OK"), std::string::npos) << r.out;
  if (normpack_test::scale() != 1) GTEST_SKIP() << "no address-space limit under the sanitizers";
  // Let past the estimate, the bomb runs out of a 512 MiB address space:
  // said naming the file, and the next input is still verified.
  r = run_limited("verify " + q(b) + " " + q(g) + " --max-memory 100G", 512);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(b.string() + ": out of memory"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("134217728 normals"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find(g.string() + ": OK"), std::string::npos) << r.out;
  r = run_limited("decode " + q(b) + " -o " + q(scratch() / "b.f32") + " --max-memory 100G", 512);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(b.string() + ": out of memory"), std::string::npos) << r.err;
}

// `bytes` (an .npk) with its stated bound replaced and the header checksum
// made right again.
std::string with_bound(std::string bytes, double bound) {
  const std::size_t end = 48 + static_cast<unsigned char>(bytes[10]) + static_cast<unsigned char>(bytes[11]);
  std::uint64_t b;
  std::memcpy(&b, &bound, 8);
  bytes.replace(40, 8, le(b, 8));
  bytes.replace(end, 4, le(crc_of(bytes.substr(0, end)), 4));
  return bytes;
}

TEST(HostileNpk, AStatedBoundThatIsNotTheCodecsIsRefused) {
  // One file whose codec is built to check it, one whose codec is a row of
  // the compiled frontier table (--bits alone picks it).
  good_npk();
  const fs::path built = scratch() / "built.npk", frontier = scratch() / "frontier.npk";
  ASSERT_EQ(run("encode " + q(scratch() / "good.f32") + " -o " + q(built) + " -q --format-version 1 " + kCodec).code, 0);
  ASSERT_EQ(run("encode " + q(scratch() / "good.f32") + " -o " + q(frontier) + " -q --format-version 1 --bits 12").code, 0);
  for (const fs::path& f : {built, frontier}) {
    const std::string bytes = slurp(f);
    double stated;
    std::memcpy(&stated, bytes.data() + 40, 8);
    ASSERT_GT(stated, 0);
    for (const double lie : {0.0, stated * (1 - 1e-9), std::nextafter(stated, 1.0) * (f == built ? 1 : 1.01)}) {
      const fs::path bad = scratch() / ("lie-" + f.filename().string());
      spit(bad, with_bound(bytes, lie));
      char want[64];
      std::snprintf(want, sizeof want, "states a certified bound of %.9g degrees", normpack::degrees(lie));
      for (const std::string cmd : {"info " + q(bad), "info --json " + q(bad), "verify " + q(bad),
                                    "decode " + q(bad) + " -o " + q(scratch() / "lie.f32")}) {
        const CliRun r = run(cmd);
        EXPECT_EQ(r.code, 2) << cmd << " " << lie << "\n" << r.err;
        EXPECT_NE(r.err.find(bad.string() + ": byte 40: error bound: "), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(want), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("certified bound is "), std::string::npos) << r.err;
      }
    }
    EXPECT_EQ(run("info " + q(f)).code, 0);
  }
}

TEST(HostileNpk, InfoDoesNotBuildABigTableToCheckABound) {
  // No normals, and a codec whose bound only its 2^24-direction table
  // certifies (0.75 GB): info says the bound is unchecked, in a 512 MiB
  // address space; verify and decode would check it.
  const fs::path f = scratch() / "empty-sub24.npk";
  spit(f, header({"subdivision", "icosahedron", 24}, 0, 0.001) + section("CODE", false, "", 0));
  CliRun r = run_limited("info " + q(f), 512);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("stated bound 0.057296 degrees"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not checked here"), std::string::npos) << r.out;
  r = run_limited("info --json " + q(f), 512);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"bound_checked\": false"), std::string::npos) << r.out;
  // Nor does decode build it: a file without codes needs no table (issue
  // 24, finding 11: it took 0.75 GB), so it decodes in a 256 MiB address
  // space, saying that the bound was not checked.
  r = run_limited("decode " + q(f) + " -o " + q(scratch() / "e.f32"), 256);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("stated bound 0.057296 degrees, not checked"), std::string::npos) << r.err;
}

// A mesh .npk (stored uncompressed) with the first type spelling of its
// MESH section replaced by `spelling`, sizes and checksum made right.
std::string with_spelling(const std::string& spelling) {
  const fs::path ply = scratch() / "tri.ply", npk = scratch() / "tri.npk";
  spit(ply,
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "property float nx\nproperty float ny\nproperty float nz\nend_header\n"
       "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n");
  EXPECT_EQ(run("encode " + q(ply) + " -o " + q(npk) + " -q --format-version 1 " + kMeshCodec).code, 0);
  std::string bytes = slurp(npk);
  const auto info = normpack::inspect_npk(std::as_bytes(std::span(bytes.data(), bytes.size())));
  const normpack::NpkSection& m = info.sections.back();
  EXPECT_EQ(m.tag, "MESH");
  EXPECT_FALSE(m.zstd);
  std::string payload = bytes.substr(m.offset + 24, m.stored_bytes);
  constexpr std::size_t kSpelling = 23;  // source, encoding, placement, reserved, element, 3 indices, 3 types
  const std::size_t old_length = static_cast<unsigned char>(payload[kSpelling]);
  EXPECT_EQ(payload.substr(kSpelling + 1, old_length), "float");
  payload.replace(kSpelling, 1 + old_length, static_cast<char>(spelling.size()) + spelling);
  return bytes.substr(0, m.offset) + section("MESH", false, payload, payload.size());
}

TEST(HostileNpk, InputBytesInMessagesAreEscaped) {
  const std::string esc = std::string("\x1b[31m") + '\0';
  const fs::path spelled = scratch() / "spelled.npk";
  spit(spelled, with_spelling(esc));
  // A section tag that is an escape sequence.
  std::string tagged = slurp(good_npk());
  const std::size_t code_at = 48 + static_cast<unsigned char>(tagged[10]) + static_cast<unsigned char>(tagged[11]) + 4;
  tagged.replace(code_at, 4, "\x1b[2J");
  const fs::path retagged = scratch() / "tagged.npk";
  spit(retagged, tagged);
  const std::pair<fs::path, std::string> cases[] = {{spelled, "type spelling '\\x1b[31m\\x00'"},
                                                    {retagged, "found '\\x1b[2J'"}};
  for (const auto& [f, shown] : cases)
    for (const std::string cmd : {"decode " + q(f) + " -o " + q(scratch() / "e.ply"), "verify " + q(f),
                                  "verify --json " + q(f) + " " + q(good_npk())}) {
      const CliRun r = run(cmd);
      EXPECT_EQ(r.code, 2) << cmd << "\n" << r.err;
      const std::string all = r.err + r.out;
      EXPECT_EQ(all.find('\x1b'), std::string::npos) << cmd << "\n" << all;
      EXPECT_EQ(all.find('\0'), std::string::npos) << cmd;
      if (cmd.find("--json") == std::string::npos) EXPECT_NE(r.err.find(shown), std::string::npos) << r.err;
    }
}

}  // namespace
