// The progress bar of the long file commands, on stderr.
#pragma once

#include <chrono>
#include <string>

namespace normpack::cli {

// A one-line progress bar on stderr, shown only when stderr is a terminal,
// not quiet, and the work has taken over a second. Cleared when done.
class Progress {
 public:
  explicit Progress(bool quiet);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void stage(std::string label);       // a new stage, fraction unknown
  void update(double fraction);        // of the current stage, 0..1
  void done();                         // clears the line
  // A line of its own on stderr (unless quiet, terminal or not), above
  // the bar: what is about to take long, and why.
  void note(const std::string& text);

 private:
  void draw();
  bool quiet_;
  bool enabled_;
  bool shown_ = false;
  std::string label_;
  double fraction_ = -1;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace normpack::cli
