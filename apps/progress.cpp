#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace ilslam::cli {

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void ProgressBar::update(std::size_t done, std::size_t total) {
  if (!tty_ || total == 0) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const int width = 30, filled = static_cast<int>(width * done / total);
  std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% %zu/%zu %.1f/s ", label_.c_str(), filled, "##############################",
               width - filled, "", static_cast<int>(100 * done / total), done, total,
               elapsed > 0 ? done / elapsed : 0.0);
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace ilslam::cli
