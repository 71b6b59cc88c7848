#pragma once
// A progress bar on stderr: scans done, rate and time left. On a terminal it redraws one line; in a log it
// prints a line every 10 %.
#include <chrono>
#include <cstdio>
#include <unistd.h>

namespace slict::offline {

class ProgressBar {
 public:
  ProgressBar(size_t total, bool enabled) : total_(total), enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0) {}

  void update(size_t done, double data_seconds) {
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
    const double left = rate > 0 && total_ > done ? static_cast<double>(total_ - done) / rate : 0.0;
    const double frac = total_ ? static_cast<double>(done) / static_cast<double>(total_) : 0.0;
    if (tty_) {
      if (elapsed - last_draw_ < 0.2 && done < total_) return;
      last_draw_ = elapsed;
      const int width = 30, filled = static_cast<int>(frac * width);
      std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu scans  %.1f scans/s  %.1fx real time  %.0f s left ", filled,
                   "##############################", width - filled, "", done, total_, rate,
                   elapsed > 0 ? data_seconds / elapsed : 0.0, left);
    } else if (frac >= next_mark_) {
      next_mark_ += 0.1;
      std::fprintf(stderr, "slict_offline: %zu/%zu scans, %.1f scans/s, %.0f s left\n", done, total_, rate, left);
    }
  }
  void finish() {
    if (enabled_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  size_t total_;
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_draw_ = -1.0;
  double next_mark_ = 0.1;
};

}  // namespace slict::offline
