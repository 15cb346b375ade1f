#pragma once
// Wall time for the statistics the system reports (stage times, global BA time).
#include <chrono>

namespace ilslam {

inline double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace ilslam
