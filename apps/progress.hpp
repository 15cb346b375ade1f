#pragma once
// A one-line progress bar on stderr, drawn only when stderr is a terminal (logs and CI output stay clean).
#include <chrono>
#include <cstddef>
#include <string>

namespace ilslam::cli {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  void update(std::size_t done, std::size_t total);
  void finish();

 private:
  std::string label_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace ilslam::cli
