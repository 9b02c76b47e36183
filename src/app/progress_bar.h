#pragma once
// The progress line of a long command on a terminal: a bar when the total is known, the count,
// the rate and the time left, redrawn in place on stderr. Silent when stderr is not a terminal
// (logs and CI keep only the summary line).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace rw::app {

class ProgressBar {
 public:
  // `unit` names what is counted ("frames").
  ProgressBar(std::string label, std::string unit, bool quiet)
      : label_(std::move(label)), unit_(std::move(unit)), on_(!quiet && isatty(STDERR_FILENO)),
        start_(std::chrono::steady_clock::now()) {}
  // Ends the line also when an error unwinds past it, so that the message starts a line.
  ~ProgressBar() { finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // `total` ≤ 0: not known.
  void update(int done, int total) {
    if (!on_) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = s > 0 ? done / s : 0.0;
    if (total > 0) {
      constexpr int width = 30;
      const int filled = done >= total ? width : done * width / total;
      const std::string bar = std::string(size_t(filled), '#') + std::string(size_t(width - filled), '.');
      const int left = rate > 0 && total > done ? int((total - done) / rate + 0.5) : 0;
      std::fprintf(stderr, "\r%s [%s] %d/%d %s, %.1f %s/s, %d:%02d left ", label_.c_str(), bar.c_str(), done, total,
                   unit_.c_str(), rate, unit_.c_str(), left / 60, left % 60);
    } else {
      std::fprintf(stderr, "\r%s %d %s, %.1f %s/s ", label_.c_str(), done, unit_.c_str(), rate, unit_.c_str());
    }
    drawn_ = true;
  }

  // Ends the line, once something was drawn.
  void finish() {
    if (drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  std::string label_, unit_;
  bool on_, drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace rw::app
