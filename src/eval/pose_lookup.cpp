#include "eval/pose_lookup.hpp"

#include <algorithm>
#include <cmath>

namespace ilslam {

std::optional<Eigen::Isometry3d> poseNear(const Trajectory& sorted, double stamp, double tolerance_s) {
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), stamp,
                                   [](const StampedPose& p, double s) { return p.timestamp < s; });
  const StampedPose* best = nullptr;
  if (it != sorted.end()) best = &*it;
  if (it != sorted.begin() && (!best || stamp - (it - 1)->timestamp < best->timestamp - stamp)) best = &*(it - 1);
  if (!best || std::abs(best->timestamp - stamp) > tolerance_s) return std::nullopt;
  return best->isometry();
}

Trajectory sortedByStamp(Trajectory t) {
  std::stable_sort(t.begin(), t.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.timestamp < b.timestamp; });
  return t;
}

}  // namespace ilslam
