// The progress bar: a carriage return and an erase-to-end-of-line escape
// redraw one line in place, at most ten times a second.
#include "progress.hpp"

#include <algorithm>
#include <cstdio>
#include <unistd.h>

namespace normpack::cli {

Progress::Progress(bool quiet)
    : quiet_(quiet), enabled_(!quiet && ::isatty(2)), start_(std::chrono::steady_clock::now()), last_(start_) {}
Progress::~Progress() { done(); }

void Progress::stage(std::string label) {
  label_ = std::move(label);
  fraction_ = -1;
  draw();
}

void Progress::update(double fraction) {
  fraction_ = std::clamp(fraction, 0.0, 1.0);
  draw();
}

void Progress::draw() {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < std::chrono::seconds(1)) return;
  if (shown_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  shown_ = true;
  std::string line = "\r" + label_;
  if (fraction_ >= 0) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction_ * kWidth);
    line += " [" + std::string(filled, '#') + std::string(kWidth - filled, ' ') + "] " +
            std::to_string(static_cast<int>(fraction_ * 100)) + "%";
  } else {
    line += " ...";
  }
  line += "\033[K";
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
}

void Progress::done() {
  if (shown_) {
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
  }
  shown_ = false;
}

void Progress::note(const std::string& text) {
  if (quiet_) return;
  done();
  std::fprintf(stderr, "note: %s\n", text.c_str());
  std::fflush(stderr);
}

}  // namespace normpack::cli
