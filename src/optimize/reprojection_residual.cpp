#include "optimize/reprojection_residual.hpp"

namespace ilslam {

void poseToParameters(const Eigen::Isometry3d& T, double* p) {
  const Eigen::Matrix3d R = T.rotation();
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(R.data()), p);
  p[3] = T.translation().x();
  p[4] = T.translation().y();
  p[5] = T.translation().z();
}

Eigen::Isometry3d parametersToPose(const double* p) {
  Eigen::Matrix3d R;
  ceres::AngleAxisToRotationMatrix(p, ceres::ColumnMajorAdapter3x3(R.data()));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(p[3], p[4], p[5]);
  return T;
}

double reprojectionChi2(const Eigen::Isometry3d& T_cw, const Eigen::Vector3d& point, const Eigen::Vector3d& obs,
                        int dims, double inv_sigma2, const Intrinsics& k) {
  const Eigen::Vector3d pc = T_cw * point;
  if (pc.z() <= 0) return 1e9;
  const double u = k.fx * pc.x() / pc.z() + k.cx, v = k.fy * pc.y() / pc.z() + k.cy, ur = u - k.bf / pc.z();
  double e2 = (u - obs[0]) * (u - obs[0]) + (v - obs[1]) * (v - obs[1]);
  if (dims == 3) e2 += (ur - obs[2]) * (ur - obs[2]);
  return e2 * inv_sigma2;
}

}  // namespace ilslam
