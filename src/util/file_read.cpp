#include "util/file_read.hpp"
#include "util/huge_pages.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace normpack {
namespace {

// Growth step for reads past the stated size: doubling keeps the reads of a
// pipe linear in its length.
constexpr std::size_t kChunk = std::size_t{1} << 16;

struct Fd {
  int fd;
  ~Fd() { ::close(fd); }
};

}  // namespace

std::vector<std::uint8_t> read_all(const std::string& name, std::optional<std::uint64_t> size, const ReadSome& read_some) {
  if (size && *size > std::numeric_limits<std::size_t>::max() / 2)
    throw std::runtime_error(name + ": its size, " + std::to_string(*size) + " bytes, is more than memory can hold");
  std::vector<std::uint8_t> out = util::huge_vector<std::uint8_t>(size ? static_cast<std::size_t>(*size) : kChunk);
  std::size_t have = 0;
  // Past the stated size, a small probe asks whether the file goes on, so
  // that a file read whole costs no second buffer of its size.
  char probe[4096];
  for (;;) {
    const bool at_size = size && have >= *size;
    if (!at_size && have == out.size()) out.resize(out.size() * 2);
    char* dst = at_size ? probe : reinterpret_cast<char*>(out.data()) + have;
    const std::size_t room = at_size ? sizeof probe : out.size() - have;
    const long got = read_some(dst, room);
    if (got < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      throw std::runtime_error(name + ": read failed at byte " + std::to_string(have) + ": " + std::strerror(err));
    }
    if (got == 0) break;
    if (at_size) {
      out.resize(have + static_cast<std::size_t>(got));
      std::memcpy(out.data() + have, probe, static_cast<std::size_t>(got));
      size.reset();  // it grew: read on to its end
    }
    have += static_cast<std::size_t>(got);
  }
  if (size && have < *size)
    throw std::runtime_error(name + ": the file ended at byte " + std::to_string(have) + " of the " +
                             std::to_string(*size) + " its size says it holds (was it cut short while being read?)");
  out.resize(have);
  return out;
}

std::vector<std::uint8_t> read_whole_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw std::runtime_error(path + ": cannot open: " + std::strerror(err));
  }
  const Fd closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    throw std::runtime_error(path + ": cannot read its size: " + std::strerror(err));
  }
  if (S_ISDIR(st.st_mode)) throw std::runtime_error(path + ": is a folder, not a file");
  // A regular file's size is known, except where the kernel makes its
  // contents up as it is read (/proc files say 0).
  std::optional<std::uint64_t> size;
  if (S_ISREG(st.st_mode) && st.st_size > 0) size = static_cast<std::uint64_t>(st.st_size);
  return read_all(path, size, [fd](char* buf, std::size_t n) {
    return static_cast<long>(::read(fd, buf, std::min<std::size_t>(n, std::size_t{1} << 30)));
  });
}

}  // namespace normpack
