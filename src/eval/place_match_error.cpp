#include "eval/place_match_error.hpp"

#include <cmath>

#include "eval/pose_lookup.hpp"

namespace ilslam {

std::vector<std::optional<PlaceMatchError>> placeMatchErrors(const std::vector<PlaceMatch>& matches,
                                                             const Trajectory& ground_truth_in) {
  const Trajectory ground_truth = sortedByStamp(ground_truth_in);
  std::vector<std::optional<PlaceMatchError>> out;
  for (const auto& m : matches) {
    const auto current = poseNear(ground_truth, m.stamp), matched = poseNear(ground_truth, m.matched_stamp);
    if (!current || !matched) {
      out.emplace_back();
      continue;
    }
    // Camera-to-world truth: the current camera in the matched camera's frame, against the measured one.
    const Eigen::Isometry3d truth = matched->inverse() * *current;
    const Eigen::Isometry3d error = truth.inverse() * m.current_in_matched;
    out.push_back(PlaceMatchError{error.translation().norm(), rotationAngle(error.rotation()) * 180.0 / M_PI});
  }
  return out;
}

}  // namespace ilslam
