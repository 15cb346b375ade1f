#pragma once
// Reprojection residuals of a map point in a camera, as ORB-SLAM's RGB-D edges: (u, v) for a keypoint without
// depth, (u, v, u_right) with depth, where u_right = u - bf / z is the virtual right-image coordinate. (u, v) are
// whitened by 1 / sigma of the keypoint's pyramid level. The depth term is, by default, the disparity bf / z alone
// whitened by its own sigma (a depth sensor's noise is about constant in disparity and does not depend on the
// keypoint's level; a relative depth error adds to it at close range); with disparity_sigma0 = 0 it is ORB-SLAM's
// u_right error at the level's sigma, which counts the u error twice and, at 3 m, weights depth as if it were 15
// times noisier than a Kinect's. The camera pose is T_cw as 6 numbers: angle-axis rotation then translation.
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>

#include "map/camera_model.hpp"

namespace ilslam {

struct Intrinsics {
  double fx, fy, cx, cy, bf;
  // Sigma of the disparity bf / z: sqrt(sigma0^2 + (relative * bf / z)^2) pixels, sensor noise plus a relative
  // depth error (calibration, registration); sigma0 = 0: ORB-SLAM's u_right residual.
  double disparity_sigma0 = 0, disparity_relative = 0;
};

inline Intrinsics intrinsicsOf(const SensorModel& s) {
  return {s.camera.fx, s.camera.fy, s.camera.cx, s.camera.cy, s.bf, s.disparity_sigma_px, s.depth_relative_error};
}

// The third (depth) residual from predicted and observed (u, v, u_right).
template <typename T>
T depthResidual(const T* uvr, const Eigen::Vector3d& obs, double inv_sigma, const Intrinsics& k) {
  if (k.disparity_sigma0 <= 0) return (uvr[2] - T(obs[2])) * T(inv_sigma);
  const double observed = obs[0] - obs[2], relative = k.disparity_relative * observed;
  const double sigma = std::sqrt(k.disparity_sigma0 * k.disparity_sigma0 + relative * relative);
  return ((uvr[0] - uvr[2]) - T(observed)) * T(1.0 / sigma);
}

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
    for (int i = 0; i < 2; ++i) r[i] = (uvr[i] - T(obs[i])) * T(inv_sigma);
    if (Dims == 3) r[2] = depthResidual(uvr, obs, inv_sigma, k);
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
    for (int i = 0; i < 2; ++i) r[i] = (uvr[i] - T(obs[i])) * T(inv_sigma);
    if (Dims == 3) r[2] = depthResidual(uvr, obs, inv_sigma, k);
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

// A point at infinity seen along a world direction (pose-only): only the pose's rotation moves its image, so it
// measures rotation and leaves translation to the other residuals.
struct DirectionResidual {
  DirectionResidual(const Eigen::Vector3d& direction, const Eigen::Vector2d& obs, double inv_sigma, const Intrinsics& k)
      : direction(direction), obs(obs), inv_sigma(inv_sigma), k(k) {}
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    const T d[3] = {T(direction[0]), T(direction[1]), T(direction[2])};
    T pc[3];
    ceres::AngleAxisRotatePoint(pose, d, pc);
    r[0] = (T(k.fx) * pc[0] / pc[2] + T(k.cx) - T(obs[0])) * T(inv_sigma);
    r[1] = (T(k.fy) * pc[1] / pc[2] + T(k.cy) - T(obs[1])) * T(inv_sigma);
    return true;
  }
  static ceres::CostFunction* create(const Eigen::Vector3d& direction, const Eigen::Vector2d& obs, double inv_sigma,
                                     const Intrinsics& k) {
    return new ceres::AutoDiffCostFunction<DirectionResidual, 2, 6>(
        new DirectionResidual(direction, obs, inv_sigma, k));
  }
  Eigen::Vector3d direction;
  Eigen::Vector2d obs;
  double inv_sigma;
  Intrinsics k;
};

// Chi-square gates at 95 % (ORB-SLAM): 2 dof 5.991, 3 dof 7.815.
inline double chi2Gate(int dims) { return dims == 2 ? 5.991 : 7.815; }

// Squared whitened error of a point in a pose (for outlier classification).
double reprojectionChi2(const Eigen::Isometry3d& T_cw, const Eigen::Vector3d& point, const Eigen::Vector3d& obs,
                        int dims, double inv_sigma2, const Intrinsics& k);

}  // namespace ilslam
