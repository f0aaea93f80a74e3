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

void write_in_place(const std::string& path, const void* data, std::size_t size) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) throw WriteError(why(path, "cannot open", errno));
  const std::string err = write_all(fd, data, size, path);
  const int close_rc = ::close(fd);
  if (!err.empty()) throw WriteError(err);
  if (close_rc != 0) throw WriteError(why(path, "write failed", errno));
}

bool is_stream(mode_t m) { return S_ISFIFO(m) || S_ISCHR(m); }

}  // namespace

void write_file_replacing(const std::string& path, const void* data, std::size_t size) {
  struct stat existing {};
  bool keep_mode = false;
  if (::lstat(path.c_str(), &existing) == 0) {
    if (S_ISDIR(existing.st_mode)) throw WriteError(path + ": is a folder");
    struct stat target {};
    if (is_stream(existing.st_mode) ||
        (S_ISLNK(existing.st_mode) && ::stat(path.c_str(), &target) == 0 && is_stream(target.st_mode)))
      return write_in_place(path, data, size);
    keep_mode = S_ISREG(existing.st_mode);
  } else if (errno != ENOENT) {
    throw WriteError(why(path, "cannot look at the output", errno));
  }

  std::string tmp;
  int fd = -1, slot = -1;
  // Created and registered with the cleanup signals blocked on this thread,
  // so that no signal finds the file made but not yet registered (the
  // handler, on another thread, waits for the registration) nor a planted
  // file's name registered as if it were ours.
  sigset_t cleanup_signals, old_mask;
  sigemptyset(&cleanup_signals);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&cleanup_signals, sig);
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = path + ".tmp-" + random_suffix();
    ::pthread_sigmask(SIG_BLOCK, &cleanup_signals, &old_mask);
    slot = claim_slot(tmp);
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW | O_NOCTTY, 0666);
    const int err = errno;
    if (fd >= 0 && slot >= 0) g_slots[slot].state.store(kLive);
    if (fd < 0) release_slot(slot);
    ::pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
    if (fd < 0 && err != EEXIST)
      throw WriteError(why(path, "cannot create a temporary file in " + folder_of(path), err));
  }
  if (fd < 0)
    throw WriteError(path + ": cannot create a temporary file in " + folder_of(path) + ": every name tried exists");

  auto fail = [&](const std::string& message) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    release_slot(slot);
    throw WriteError(message);
  };
  if (keep_mode) {
    // The owner first: chown clears set-id bits that the chmod then restores.
    // Only root may give a file away, so for others this fails, harmlessly.
    struct stat mine {};
    if (::fstat(fd, &mine) == 0 && (mine.st_uid != existing.st_uid || mine.st_gid != existing.st_gid))
      (void)::fchown(fd, existing.st_uid, existing.st_gid);
    if (::fchmod(fd, existing.st_mode & 07777) != 0) fail(why(path, "cannot keep the output's mode", errno));
  }
  if (std::string err = write_all(fd, data, size, path); !err.empty()) fail(err);
  if (::fsync(fd) != 0) fail(why(path, "cannot flush the file to disk (fsync)", errno));
  const int close_rc = ::close(fd);
  fd = -1;
  if (close_rc != 0) fail(why(path, "write failed", errno));
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    fail(why(path, "cannot rename the finished file into place", errno));
  release_slot(slot);

  // The rename is on disk only once the folder is.
  const std::string folder = folder_of(path);
  const int dfd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) throw WriteError(why(path, "written, but cannot open its folder to flush it", errno));
  const int sync_rc = ::fsync(dfd);
  const int sync_err = errno;
  ::close(dfd);
  if (sync_rc != 0 && sync_err != EINVAL && sync_err != ENOTSUP)
    throw WriteError(why(path, "written, but flushing its folder failed (fsync)", sync_err));
}

void remove_temp_files_on_signals() {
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
