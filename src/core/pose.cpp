#include "ilslam/pose.hpp"

#include <algorithm>
#include <cmath>

namespace ilslam {

Eigen::Isometry3d StampedPose::isometry() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation.normalized().toRotationMatrix();
  T.translation() = translation;
  return T;
}

StampedPose StampedPose::fromIsometry(double timestamp, const Eigen::Isometry3d& T) {
  StampedPose p;
  p.timestamp = timestamp;
  p.translation = T.translation();
  p.rotation = Eigen::Quaterniond(T.rotation()).normalized();
  return p;
}

double rotationAngle(const Eigen::Matrix3d& R) {
  const double c = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

}  // namespace ilslam
