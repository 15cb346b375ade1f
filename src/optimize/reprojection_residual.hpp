#pragma once
// Reprojection residuals of a map point in a camera, as ORB-SLAM's RGB-D edges: (u, v) for a keypoint without
// depth, (u, v, u_right) with depth, where u_right = u - bf / z is the virtual right-image coordinate. Residuals
// are whitened by 1 / sigma of the keypoint's pyramid level. The camera pose is T_cw as 6 numbers: angle-axis
// rotation then translation.
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>

namespace ilslam {

struct Intrinsics {
  double fx, fy, cx, cy, bf;
};

// T_cw as angle-axis + translation, and back.
void poseToParameters(const Eigen::Isometry3d& T_cw, double* params);
Eigen::Isometry3d parametersToPose(const double* params);

template <typename T>
void projectPoint(const T* pose, const T* point, const Intrinsics& k, T* uvr) {
  T pc[3];
  ceres::AngleAxisRotatePoint(pose, point, pc);
  pc[0] += pose[3];
  pc[1] += pose[4];
  pc[2] += pose[5];
  const T inv_z = T(1.0) / pc[2];
  uvr[0] = T(k.fx) * pc[0] * inv_z + T(k.cx);
  uvr[1] = T(k.fy) * pc[1] * inv_z + T(k.cy);
  uvr[2] = uvr[0] - T(k.bf) * inv_z;
}

// Residual with the point as a parameter (bundle adjustment). dims = 2 (no depth) or 3 (with depth).
template <int Dims>
struct ReprojectionResidual {
  ReprojectionResidual(const Eigen::Vector3d& obs, double inv_sigma, const Intrinsics& k)
      : obs(obs), inv_sigma(inv_sigma), k(k) {}
  template <typename T>
  bool operator()(const T* pose, const T* point, T* r) const {
    T uvr[3];
    projectPoint(pose, point, k, uvr);
    for (int i = 0; i < Dims; ++i) r[i] = (uvr[i] - T(obs[i])) * T(inv_sigma);
    return true;
  }
  static ceres::CostFunction* create(const Eigen::Vector3d& obs, double inv_sigma, const Intrinsics& k) {
    return new ceres::AutoDiffCostFunction<ReprojectionResidual, Dims, 6, 3>(
        new ReprojectionResidual(obs, inv_sigma, k));
  }
  Eigen::Vector3d obs;
  double inv_sigma;
  Intrinsics k;
};

// Residual with the point fixed (pose-only optimisation).
template <int Dims>
struct PoseOnlyResidual {
  PoseOnlyResidual(const Eigen::Vector3d& point, const Eigen::Vector3d& obs, double inv_sigma, const Intrinsics& k)
      : point(point), obs(obs), inv_sigma(inv_sigma), k(k) {}
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    const T p[3] = {T(point[0]), T(point[1]), T(point[2])};
    T uvr[3];
    projectPoint(pose, p, k, uvr);
    for (int i = 0; i < Dims; ++i) r[i] = (uvr[i] - T(obs[i])) * T(inv_sigma);
    return true;
  }
  static ceres::CostFunction* create(const Eigen::Vector3d& point, const Eigen::Vector3d& obs, double inv_sigma,
                                     const Intrinsics& k) {
    return new ceres::AutoDiffCostFunction<PoseOnlyResidual, Dims, 6>(new PoseOnlyResidual(point, obs, inv_sigma, k));
  }
  Eigen::Vector3d point, obs;
  double inv_sigma;
  Intrinsics k;
};

// Chi-square gates at 95 % (ORB-SLAM): 2 dof 5.991, 3 dof 7.815.
inline double chi2Gate(int dims) { return dims == 2 ? 5.991 : 7.815; }

// Squared whitened error of a point in a pose (for outlier classification).
double reprojectionChi2(const Eigen::Isometry3d& T_cw, const Eigen::Vector3d& point, const Eigen::Vector3d& obs,
                        int dims, double inv_sigma2, const Intrinsics& k);

}  // namespace ilslam
