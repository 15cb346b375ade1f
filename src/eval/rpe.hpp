#pragma once
// Relative pose error with the semantics of the TUM benchmark's evaluate_rpe.py in --fixed_delta mode: for each
// estimate pose i, j is the pose whose index value (stamp, frame number, distance or angle travelled) is closest
// to index_i + delta; pairs whose ground-truth stamps lie farther than 2 median ground-truth intervals from the
// estimate's are dropped; error = A^-1 B with A = est_j^-1 est_i (translation scaled), B = gt_j^-1 gt_i.
#include <cstdint>
#include <string>
#include <vector>

#include "eval/statistics.hpp"
#include "ilslam/pose.hpp"

namespace ilslam {

enum class DeltaUnit { Seconds, Frames, Metres, Radians, Degrees };
// "s", "f", "m", "rad", "deg"; throws std::invalid_argument otherwise.
DeltaUnit parseDeltaUnit(const std::string& unit);

struct RpeOptions {
  double delta = 1.0;
  DeltaUnit unit = DeltaUnit::Seconds;
  double offset = 0.0;  // s, added to the estimate's stamps
  double scale = 1.0;   // applied to the estimate's relative translations
  // The official tool keeps a random sample of max_pairs when there are more pairs (Python's random module); we
  // sample with a fixed seed instead, so results above that count are reproducible but differ from the tool's.
  // 0 keeps every pair.
  std::size_t max_pairs = 10000;
  std::uint64_t seed = 0;
};

struct RpePair {
  double est_stamp0, est_stamp1, gt_stamp0, gt_stamp1;
  double translation;  // metres
  double rotation;     // radians
};

struct RpeResult {
  ErrorStatistics translation;   // metres
  ErrorStatistics rotation_deg;  // degrees
  std::vector<RpePair> pairs;
};

// Throws std::invalid_argument when fewer than 2 stamps overlap or fewer than 2 pairs are found (as the tool).
RpeResult computeRpe(const Trajectory& ground_truth, const Trajectory& estimate, const RpeOptions& options = {});

}  // namespace ilslam
