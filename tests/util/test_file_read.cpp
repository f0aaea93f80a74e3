// Whole-file reads: every read call checked, a failure or an early end named
// with its byte offset, a file of unknown size read to its end.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "util/file_read.hpp"

using namespace normpack;

namespace {

// A file of `bytes` given `step` bytes a call, which fails with `err` once
// `fail_at` bytes are read (never when fail_at is npos).
struct FakeFile {
  std::string bytes;
  std::size_t step = 1000;
  std::size_t fail_at = std::string::npos;
  int err = EIO;
  std::size_t at = 0;
  ReadSome reader() {
    return [this](char* buf, std::size_t n) -> long {
      if (at >= fail_at) {
        errno = err;
        return -1;
      }
      const std::size_t k = std::min({n, step, bytes.size() - at, fail_at - std::min(fail_at, at)});
      std::memcpy(buf, bytes.data() + at, k);
      at += k;
      return static_cast<long>(k);
    };
  }
};

std::string text(const std::vector<std::uint8_t>& v) { return {v.begin(), v.end()}; }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(FileRead, WholeFileOfKnownSize) {
  FakeFile f{std::string(100'000, 'a')};
  f.bytes[99'999] = 'z';
  EXPECT_EQ(text(read_all("f", f.bytes.size(), f.reader())), f.bytes);
}

TEST(FileRead, FailureMidFileNamesTheOffset) {
  FakeFile f{std::string(100'000, 'a'), 1000, 40'000};
  EXPECT_EQ(error_of([&] { read_all("big.ply", f.bytes.size(), f.reader()); }),
            "big.ply: read failed at byte 40000: " + std::string(std::strerror(EIO)));
}

TEST(FileRead, FailureMidFileOfUnknownSize) {
  FakeFile f{std::string(300'000, 'a'), 4096, 200'000};
  EXPECT_EQ(error_of([&] { read_all("pipe", std::nullopt, f.reader()); }),
            "pipe: read failed at byte 200000: " + std::string(std::strerror(EIO)));
}

TEST(FileRead, EndBeforeTheStatedSizeIsAnError) {
  FakeFile f{std::string(4096, 'a')};
  EXPECT_EQ(error_of([&] { read_all("cut.npk", 6000, f.reader()); }),
            "cut.npk: the file ended at byte 4096 of the 6000 its size says it holds (was it cut short while being "
            "read?)");
}

TEST(FileRead, UnknownSizeIsReadToTheEnd) {
  std::string s;
  for (int i = 0; i < 50'000; ++i) s += std::to_string(i);
  FakeFile f{s, 777};
  EXPECT_EQ(text(read_all("pipe", std::nullopt, f.reader())), s);
  FakeFile empty{""};
  EXPECT_TRUE(read_all("empty", std::nullopt, empty.reader()).empty());
  FakeFile zero{""};
  EXPECT_TRUE(read_all("zero", 0, zero.reader()).empty());
}

TEST(FileRead, AFileThatGrewIsReadWhole) {
  FakeFile f{std::string(10'000, 'b'), 3000};
  EXPECT_EQ(text(read_all("log", 5000, f.reader())), f.bytes);
}

TEST(FileRead, InterruptedReadsAreRetried) {
  FakeFile f{std::string(5000, 'c'), 1000};
  const ReadSome inner = f.reader();
  int calls = 0;
  const ReadSome interrupted_every_other_call = [&](char* buf, std::size_t n) -> long {
    if (calls++ % 2 == 0) {
      errno = EINTR;
      return -1;
    }
    return inner(buf, n);
  };
  EXPECT_EQ(text(read_all("f", std::nullopt, interrupted_every_other_call)), f.bytes);
  EXPECT_GT(calls, 10);
}

TEST(FileRead, RealFiles) {
  const auto dir = std::filesystem::temp_directory_path() / ("normpack-file-read-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string s(70'000, 'q');
  std::ofstream(dir / "a.bin", std::ios::binary) << s;
  EXPECT_EQ(text(read_whole_file((dir / "a.bin").string())), s);
  EXPECT_NE(error_of([&] { read_whole_file((dir / "none").string()); }).find("none: cannot open: "), std::string::npos);
  EXPECT_EQ(error_of([&] { read_whole_file(dir.string()); }), dir.string() + ": is a folder, not a file");
  // /proc files state no size: read to their end.
  EXPECT_NE(text(read_whole_file("/proc/self/status")).find("Name:"), std::string::npos);
  // A read the kernel fails (this process's memory at address 0 is unmapped).
  EXPECT_EQ(error_of([&] { read_whole_file("/proc/self/mem"); }),
            "/proc/self/mem: read failed at byte 0: " + std::string(std::strerror(EIO)));
  std::filesystem::remove_all(dir);
}

}  // namespace
