#pragma once
// The pose of a trajectory at a frame's stamp, for measures that compare single frames with the truth (kidnap
// recoveries, place matches) rather than whole trajectories.
#include <optional>

#include "ilslam/pose.hpp"

namespace ilslam {

// The pose of `sorted` (ascending stamps) stamped nearest to `stamp`, if within `tolerance_s`.
std::optional<Eigen::Isometry3d> poseNear(const Trajectory& sorted, double stamp, double tolerance_s = 0.02);

// `t` in ascending order of stamps (stable: equal stamps keep their order).
Trajectory sortedByStamp(Trajectory t);

}  // namespace ilslam
