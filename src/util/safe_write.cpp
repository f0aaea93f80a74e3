// Atomic, exclusive, durable file replacement (safe_write.hpp).
#include "util/safe_write.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>

namespace normpack::util {
namespace {

// The temporary files that exist now, for the signal handler: fixed storage
// and lock-free atomics, as the handler may only make async-signal-safe calls.
constexpr int kSlots = 8;
constexpr std::size_t kPathBytes = 4096;
enum : int { kFree = 0, kClaimed = 1, kLive = 2 };
struct TempSlot {
  std::atomic<int> state{kFree};
  char path[kPathBytes] = {};
};
TempSlot g_slots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free);

int claim_slot(const std::string& tmp) {
  if (tmp.size() >= kPathBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (g_slots[i].state.compare_exchange_strong(expected, kClaimed)) {
      std::memcpy(g_slots[i].path, tmp.c_str(), tmp.size() + 1);
      return i;
    }
  }
  return -1;
}
void release_slot(int i) {
  if (i >= 0) g_slots[i].state.store(kFree);
}

extern "C" void unlink_temps_and_die(int sig) {
  for (TempSlot& s : g_slots) {
    // A claimed slot's thread is between its open() and marking the file
    // live, with these signals blocked (so it is not this thread): it gets
    // there in a moment, and then the file is ours to remove.
    while (s.state.load() == kClaimed) {
    }
    if (s.state.load() == kLive) ::unlink(s.path);
  }
  // SA_RESETHAND restored the default action: the re-raised signal ends the
  // process once this handler returns, with the signal as its status.
  ::raise(sig);
}

std::string why(const std::string& path, const std::string& what, int err) {
  return path + ": " + what + ": " + std::strerror(err);
}

std::string folder_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string random_suffix() {
  unsigned char bytes[8];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = ::getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw WriteError(why("getrandom", "no random bytes for a temporary name", errno));
    got += static_cast<std::size_t>(n);
  }
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (unsigned char b : bytes) {
    s += hex[b >> 4];
    s += hex[b & 15];
  }
  return s;
}

// Returns an error message, empty when every byte went out.
std::string write_all(int fd, const void* data, std::size_t size, const std::string& path) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const std::size_t chunk = size < (std::size_t{1} << 30) ? size : (std::size_t{1} << 30);
    const ssize_t n = ::write(fd, p, chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return why(path, "write failed", errno);
    if (n == 0) return path + ": write failed: no progress";
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return {};
}

bool is_stream(mode_t m) { return S_ISFIFO(m) || S_ISCHR(m); }

constexpr std::size_t kBufferBytes = std::size_t{1} << 20;
// Writes of at least this go straight out, unbuffered.
constexpr std::size_t kDirectBytes = std::size_t{1} << 16;

}  // namespace

ReplacingFile::ReplacingFile(std::string path) : path_(std::move(path)) {
  struct stat existing {};
  bool keep_mode = false;
  if (::lstat(path_.c_str(), &existing) == 0) {
    if (S_ISDIR(existing.st_mode)) throw WriteError(path_ + ": is a folder");
    struct stat target {};
    if (is_stream(existing.st_mode) ||
        (S_ISLNK(existing.st_mode) && ::stat(path_.c_str(), &target) == 0 && is_stream(target.st_mode))) {
      fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
      if (fd_ < 0) throw WriteError(why(path_, "cannot open", errno));
      in_place_ = true;
      return;
    }
    keep_mode = S_ISREG(existing.st_mode);
  } else if (errno != ENOENT) {
    throw WriteError(why(path_, "cannot look at the output", errno));
  }

  // Created and registered with the cleanup signals blocked on this thread,
  // so that no signal finds the file made but not yet registered (the
  // handler, on another thread, waits for the registration) nor a planted
  // file's name registered as if it were ours.
  sigset_t cleanup_signals, old_mask;
  sigemptyset(&cleanup_signals);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&cleanup_signals, sig);
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    tmp_ = path_ + ".tmp-" + random_suffix();
    ::pthread_sigmask(SIG_BLOCK, &cleanup_signals, &old_mask);
    slot_ = claim_slot(tmp_);
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW | O_NOCTTY, 0666);
    const int err = errno;
    if (fd_ >= 0 && slot_ >= 0) g_slots[slot_].state.store(kLive);
    if (fd_ < 0) release_slot(slot_);
    ::pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
    if (fd_ < 0 && err != EEXIST)
      throw WriteError(why(path_, "cannot create a temporary file in " + folder_of(path_), err));
  }
  if (fd_ < 0)
    throw WriteError(path_ + ": cannot create a temporary file in " + folder_of(path_) + ": every name tried exists");
  if (keep_mode) {
    // The owner first: chown clears set-id bits that the chmod then restores.
    // Only root may give a file away, so for others this fails, harmlessly.
    struct stat mine {};
    if (::fstat(fd_, &mine) == 0 && (mine.st_uid != existing.st_uid || mine.st_gid != existing.st_gid))
      (void)::fchown(fd_, existing.st_uid, existing.st_gid);
    if (::fchmod(fd_, existing.st_mode & 07777) != 0) fail(why(path_, "cannot keep the output's mode", errno));
  }
}

ReplacingFile::~ReplacingFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !in_place_ && !tmp_.empty()) ::unlink(tmp_.c_str());
  release_slot(slot_);
}

void ReplacingFile::fail(const std::string& message) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!in_place_ && !tmp_.empty()) ::unlink(tmp_.c_str());
  release_slot(slot_);
  slot_ = -1;
  tmp_.clear();
  failed_ = true;
  throw WriteError(message);
}

void ReplacingFile::check_open() const {
  if (failed_ || committed_ || fd_ < 0) throw WriteError(path_ + ": write after the file was finished or failed");
}

void ReplacingFile::flush_buffer() {
  if (buffer_.empty()) return;
  if (std::string err = write_all(fd_, buffer_.data(), buffer_.size(), path_); !err.empty()) fail(err);
  buffer_.clear();
}

void ReplacingFile::write(const void* data, std::size_t size) {
  check_open();
  // Small pieces gather in the buffer; large ones go straight out, so that
  // no byte is copied twice.
  if (buffer_.size() + size > kBufferBytes || size >= kDirectBytes) flush_buffer();
  if (size >= kDirectBytes) {
    if (std::string err = write_all(fd_, data, size, path_); !err.empty()) fail(err);
  } else {
    if (buffer_.capacity() < kBufferBytes) buffer_.reserve(kBufferBytes);
    const char* p = static_cast<const char*>(data);
    buffer_.insert(buffer_.end(), p, p + size);
  }
  written_ += size;
}

void ReplacingFile::write_at(std::uint64_t offset, const void* data, std::size_t size) {
  check_open();
  if (in_place_) throw WriteError(path_ + ": cannot rewrite bytes of a stream output (a pipe or a device)");
  if (offset + size > written_) throw WriteError(path_ + ": rewrite past the bytes written");
  flush_buffer();
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::pwrite(fd_, p, size, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(why(path_, "write failed", n < 0 ? errno : EIO));
    p += n;
    offset += static_cast<std::uint64_t>(n);
    size -= static_cast<std::size_t>(n);
  }
}

void ReplacingFile::commit() {
  check_open();
  flush_buffer();
  if (in_place_) {
    const int rc = ::close(fd_);
    fd_ = -1;
    committed_ = true;
    if (rc != 0) throw WriteError(why(path_, "write failed", errno));
    return;
  }
  if (::fsync(fd_) != 0) fail(why(path_, "cannot flush the file to disk (fsync)", errno));
  const int close_rc = ::close(fd_);
  fd_ = -1;
  if (close_rc != 0) fail(why(path_, "write failed", errno));
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) fail(why(path_, "cannot rename the finished file into place", errno));
  committed_ = true;
  release_slot(slot_);
  slot_ = -1;

  // The rename is on disk only once the folder is.
  const std::string folder = folder_of(path_);
  const int dfd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) throw WriteError(why(path_, "written, but cannot open its folder to flush it", errno));
  const int sync_rc = ::fsync(dfd);
  const int sync_err = errno;
  ::close(dfd);
  if (sync_rc != 0 && sync_err != EINVAL && sync_err != ENOTSUP)
    throw WriteError(why(path_, "written, but flushing its folder failed (fsync)", sync_err));
}

void write_file_replacing(const std::string& path, const void* data, std::size_t size) {
  ReplacingFile file(path);
  file.write(data, size);
  file.commit();
}

void remove_temp_files_on_signals() {
  // A write past the file-size limit (ulimit -f) would kill the process by
  // SIGXFSZ with its temporary file left behind; ignored, the write fails
  // with EFBIG instead, and the failure removes the file.
  struct sigaction xfsz {};
  if (::sigaction(SIGXFSZ, nullptr, &xfsz) == 0 && xfsz.sa_handler == SIG_DFL) ::signal(SIGXFSZ, SIG_IGN);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    struct sigaction sa {};
    sa.sa_handler = unlink_temps_and_die;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace normpack::util
