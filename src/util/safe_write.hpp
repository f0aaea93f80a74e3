// Replacing a file so that a reader sees the old one or the whole new one,
// never part of either, and so that nobody else's file is written instead.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace normpack::util {

// A write that did not happen; the message names the path and the cause.
struct WriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writes `size` bytes as the file `path`:
//  - into a temporary file created exclusively (O_CREAT | O_EXCL |
//    O_NOFOLLOW, a name with 64 random bits) in path's folder, so that a
//    link or a file planted under any name is never written through or
//    clobbered;
//  - fsync'd, renamed over `path`, then the folder fsync'd: atomic and
//    durable;
//  - keeping an existing file's mode (and owner where the user may), a new
//    one getting 0666 & ~umask;
//  - a symlink at `path` is replaced by the file, as mv does, and its target
//    is left alone (writing through it would let whoever can plant a link
//    in the folder choose what gets overwritten), except where the path (or
//    the link's target) is a FIFO or a character device (/dev/stdout,
//    /dev/null), which is written straight into, as a shell redirection
//    would.
// On failure the temporary file is removed and WriteError thrown.
void write_file_replacing(const std::string& path, const void* data, std::size_t size);

// The same, written piece by piece, for outputs larger than memory: the
// temporary file is created by the constructor, filled by write (and, for a
// header known only at the end, write_at), and renamed into place by commit.
// Destroyed without a commit (an exception, a failed write), it removes the
// temporary file; a signal removes it as for write_file_replacing. Small
// writes are gathered into 1 MiB; large ones go out as they are. Not
// thread-safe: one writer per object.
class ReplacingFile {
 public:
  explicit ReplacingFile(std::string path);
  ~ReplacingFile();
  ReplacingFile(const ReplacingFile&) = delete;
  ReplacingFile& operator=(const ReplacingFile&) = delete;

  void write(const void* data, std::size_t size);
  // Rewrites bytes already written. WriteError for a stream output (a pipe
  // or a device, written in place), which cannot seek: see seekable().
  void write_at(std::uint64_t offset, const void* data, std::size_t size);
  bool seekable() const { return !in_place_; }
  std::uint64_t bytes_written() const { return written_; }
  const std::string& path() const { return path_; }
  // fsync, rename over the path, fsync of its folder.
  void commit();

 private:
  [[noreturn]] void fail(const std::string& message);
  void check_open() const;
  void flush_buffer();

  std::string path_, tmp_;
  int fd_ = -1;
  int slot_ = -1;
  bool in_place_ = false, committed_ = false, failed_ = false;
  std::uint64_t written_ = 0;
  std::vector<char> buffer_;
};

// Makes SIGINT, SIGTERM and SIGHUP remove the temporary files of writes in
// progress before the process dies of the signal (so its exit status still
// says which). Leaves an ignored signal ignored. For programs, not the
// library: it sets process-wide handlers.
void remove_temp_files_on_signals();

}  // namespace normpack::util
