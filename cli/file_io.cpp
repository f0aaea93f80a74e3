// Files as the command line reads and writes them.
#include "file_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "exit_codes.hpp"
#include "util/file_read.hpp"
#include "util/safe_write.hpp"

namespace normpack::cli {

namespace {
void refuse_input_as_output(const std::string& path, const std::string& input, bool allow_overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!input.empty() && !allow_overwrite && fs::exists(path, ec) && fs::equivalent(path, input, ec))
    throw output_error(path + ": is the input file; refusing to overwrite it (pass --force to allow)");
}
}  // namespace

std::string extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw input_error(path + ": not a regular file");
  try {
    return read_whole_file(path);
  } catch (const std::runtime_error& e) {
    throw input_error(e.what());
  }
}

void write_file_atomic(const std::string& path, const void* data, std::size_t size, const std::string& input,
                       bool allow_overwrite) {
  refuse_input_as_output(path, input, allow_overwrite);
  try {
    util::write_file_replacing(path, data, size);
  } catch (const util::WriteError& e) {
    throw output_error(e.what());
  }
}

InputFile::InputFile(const std::string& path) : path_(path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw input_error(path + ": not a regular file");
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw input_error(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int err = errno;
    ::close(fd_);
    throw input_error(path + ": cannot read its size: " + std::strerror(err));
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw input_error(path + ": is a folder, not a file");
  }
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    size_ = static_cast<std::uint64_t>(st.st_size);
    return;
  }
  // A pipe, or a file whose size the kernel does not know (/proc): read it
  // whole, with every read checked.
  ::close(fd_);
  fd_ = -1;
  held_ = read_file(path);
  size_ = held_.size();
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

void InputFile::read(std::uint64_t offset, std::span<std::byte> out) const {
  if (offset > size_ || out.size() > size_ - offset)
    throw input_error(path_ + ": read past the end (bytes " + std::to_string(offset) + ".." +
                      std::to_string(offset + out.size()) + " of " + std::to_string(size_) + ")");
  if (fd_ < 0) {
    std::memcpy(out.data(), held_.data() + offset, out.size());
    return;
  }
  std::size_t done = 0;
  while (done < out.size()) {
    const std::size_t n = std::min<std::size_t>(out.size() - done, std::size_t{1} << 30);
    const ssize_t got = ::pread(fd_, out.data() + done, n, static_cast<off_t>(offset + done));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0)
      throw input_error(path_ + ": read failed at byte " + std::to_string(offset + done) + ": " + std::strerror(errno));
    if (got == 0)
      throw input_error(path_ + ": the file ended at byte " + std::to_string(offset + done) + " of the " +
                        std::to_string(size_) + " its size says it holds (was it cut short while being read?)");
    done += static_cast<std::size_t>(got);
  }
}

std::size_t InputFile::read_next(std::span<std::byte> out) {
  const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), size_ - next_));
  read(next_, out.first(n));
  next_ += n;
  return n;
}

struct OutputFile::Impl {
  explicit Impl(const std::string& path) : file(path) {}
  util::ReplacingFile file;
  bool holding = false;  // a stream output given .npk bytes: held until commit
  std::vector<std::byte> held;
};

OutputFile::OutputFile(const std::string& path, const std::string& input, bool allow_overwrite) {
  refuse_input_as_output(path, input, allow_overwrite);
  try {
    impl_ = std::make_unique<Impl>(path);
  } catch (const util::WriteError& e) {
    throw output_error(e.what());
  }
  impl_->holding = !impl_->file.seekable();
}

OutputFile::~OutputFile() = default;

void OutputFile::write(const void* data, std::size_t size) {
  if (impl_->holding && !impl_->held.empty()) {
    const auto* p = static_cast<const std::byte*>(data);
    impl_->held.insert(impl_->held.end(), p, p + size);
    return;
  }
  try {
    impl_->file.write(data, size);
  } catch (const util::WriteError& e) {
    throw output_error(e.what());
  }
}

void OutputFile::append(std::span<const std::byte> bytes) {
  if (impl_->holding) {
    impl_->held.insert(impl_->held.end(), bytes.begin(), bytes.end());
    return;
  }
  write(bytes.data(), bytes.size());
}

void OutputFile::overwrite(std::uint64_t offset, std::span<const std::byte> bytes) {
  if (impl_->holding) {
    if (offset > impl_->held.size() || bytes.size() > impl_->held.size() - offset)
      throw output_error("output: rewrite past the bytes written");
    std::copy(bytes.begin(), bytes.end(), impl_->held.begin() + static_cast<std::ptrdiff_t>(offset));
    return;
  }
  try {
    impl_->file.write_at(offset, bytes.data(), bytes.size());
  } catch (const util::WriteError& e) {
    throw output_error(e.what());
  }
}

std::uint64_t OutputFile::bytes_written() const {
  return impl_->file.bytes_written() + impl_->held.size();
}

void OutputFile::commit() {
  try {
    if (impl_->holding) {
      impl_->file.write(impl_->held.data(), impl_->held.size());
      impl_->held = {};
    }
    impl_->file.commit();
  } catch (const util::WriteError& e) {
    throw output_error(e.what());
  }
}

}  // namespace normpack::cli
