#pragma once
// Rigid-body poses on Eigen: the one representation every module uses for a camera pose with a time stamp.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace ilslam {

// A pose at a time: camera-to-world (the TUM trajectory convention) unless a name says otherwise.
struct StampedPose {
  double timestamp = 0.0;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();

  Eigen::Isometry3d isometry() const;
  static StampedPose fromIsometry(double timestamp, const Eigen::Isometry3d& T);
};

using Trajectory = std::vector<StampedPose>;

// Rotation angle of R in radians, robust near 0 and pi (clamped acos of (trace-1)/2, as the TUM tools do).
double rotationAngle(const Eigen::Matrix3d& R);

}  // namespace ilslam
