// Files as the command line reads and writes them: whole-file reads, atomic
// writes, and the extension that decides a file's kind.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "normpack/container.hpp"

namespace normpack::cli {

// Lower-case extension of a path, with its dot (".ply").
std::string extension_of(const std::string& path);

// The whole file; throws input_error naming the file when it cannot be read.
std::vector<std::uint8_t> read_file(const std::string& path);

// Replaces `path` atomically and durably (util::write_file_replacing: an
// exclusive temporary file beside it, fsync, rename, the mode kept; a symlink
// at `path` is replaced, its target untouched), so a failure or a signal never
// leaves a half-written file. Refuses to overwrite `input` (the same file,
// through any link) unless `allow_overwrite`. Throws output_error.
void write_file_atomic(const std::string& path, const void* data, std::size_t size,
                       const std::string& input = "", bool allow_overwrite = false);

// An input read a piece at a time: by pread for a regular file (never held
// whole), else (a pipe, /dev/stdin) read whole at once. The NpkSource of
// the .npk reader, and sequential reads for raw files. Read failures and a
// file that ends before its size are input_error naming the file and byte.
class InputFile final : public NpkSource {
 public:
  explicit InputFile(const std::string& path);
  ~InputFile() override;
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  std::uint64_t size() const override { return size_; }
  void read(std::uint64_t offset, std::span<std::byte> out) const override;
  // The next bytes in order, as many as fill `out` unless the file ends
  // first: returns how many.
  std::size_t read_next(std::span<std::byte> out);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0, next_ = 0;
  std::vector<std::uint8_t> held_;  // a file that is not regular, read whole
};

// An output written a piece at a time and replaced atomically on commit()
// (util::ReplacingFile); refuses to overwrite `input` as write_file_atomic
// does. As an NpkSink into a stream output (a pipe, /dev/stdout), which
// cannot rewrite its header, the file is held in memory until commit.
// Failures are output_error. Not committed, it leaves nothing behind.
class OutputFile final : public NpkSink {
 public:
  OutputFile(const std::string& path, const std::string& input, bool allow_overwrite);
  ~OutputFile() override;
  void write(const void* data, std::size_t size);
  void append(std::span<const std::byte> bytes) override;
  void overwrite(std::uint64_t offset, std::span<const std::byte> bytes) override;
  void commit();
  std::uint64_t bytes_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace normpack::cli
