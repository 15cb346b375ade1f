#pragma once
// Closed-form alignment of two corresponding point sets: data ~ s * R * model + t.
#include <Eigen/Core>
#include <vector>

namespace ilslam {

struct Alignment {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return scale * (rotation * p) + translation; }
};

// Least-squares rigid (with_scale = false: Horn's method, as the TUM evaluate_ate.py) or similarity
// (with_scale = true: Umeyama 1991) transform taking model onto data. Needs at least 3 pairs (1 gives a
// translation only); throws std::invalid_argument for mismatched or empty inputs.
Alignment alignPoints(const std::vector<Eigen::Vector3d>& model, const std::vector<Eigen::Vector3d>& data,
                      bool with_scale = false);

}  // namespace ilslam
