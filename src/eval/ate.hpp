#pragma once
// Absolute trajectory error with the semantics of the TUM benchmark's evaluate_ate.py: stamps associated with
// the associate.py rule, estimate positions scaled by `scale`, aligned to ground truth in closed form (SE(3) by
// default, Sim(3) on request), error = distance of aligned estimate to ground truth per pair.
#include <vector>

#include "eval/alignment.hpp"
#include "eval/statistics.hpp"
#include "ilslam/pose.hpp"

namespace ilslam {

struct AteOptions {
  double max_difference = 0.02;  // s, association window
  double offset = 0.0;           // s, added to the estimate's stamps
  double scale = 1.0;            // applied to the estimate's positions before alignment
  bool sim3 = false;             // also estimate a scale (Umeyama)
};

struct AteResult {
  ErrorStatistics stats;
  Alignment alignment;                   // estimate -> ground truth
  std::vector<double> stamps;            // ground-truth stamp of each pair
  std::vector<Eigen::Vector3d> gt;       // ground-truth positions of the pairs
  std::vector<Eigen::Vector3d> aligned;  // aligned estimate positions of the pairs
  std::vector<double> errors;            // metres, per pair
};

// Throws std::invalid_argument when fewer than 3 pairs are associated (the alignment is then undetermined).
AteResult computeAte(const Trajectory& ground_truth, const Trajectory& estimate, const AteOptions& options = {});

}  // namespace ilslam
