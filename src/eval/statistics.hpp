#pragma once
// Summary statistics of an error series, with numpy's definitions (std: population; median: mean of the two
// middle values for an even count), as the TUM evaluation tools print them.
#include <cstddef>
#include <vector>

namespace ilslam {

struct ErrorStatistics {
  std::size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
};

ErrorStatistics summarize(const std::vector<double>& values);

}  // namespace ilslam
