#pragma once
// Reprojection residuals of a map line (two 3D endpoints) against an observed 2D segment, two forms:
//  - Endpoints (the paper's Eq.): image distances of the projected endpoints to the observed endpoints (4 values);
//  - InfiniteLine (the usual choice of PL-SLAM and its successors): distances of the projected endpoints to the
//    observed infinite line (2 values), which do not penalise LSD cutting the same edge at other places.
// Whitened by 1 / sigma_px. Endpoints are a parameter block of 6 (start, end) in bundle adjustment.
#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "ilslam/settings.hpp"
#include "optimize/reprojection_residual.hpp"

namespace ilslam {

inline int lineResidualDims(LineResidualKind k) { return k == LineResidualKind::Endpoints ? 4 : 2; }
// Chi-square gate at 95 %: 2 dof 5.991, 4 dof 9.488.
inline double lineChi2Gate(LineResidualKind k) { return k == LineResidualKind::Endpoints ? 9.488 : 5.991; }

struct LineObservation {
  Eigen::Vector2d s, e;
  Eigen::Vector3d line;  // a u + b v + c = 0 with a^2 + b^2 = 1
  static LineObservation fromEndpoints(const Eigen::Vector2d& s, const Eigen::Vector2d& e);
};

template <int Dims, typename T>
void lineErrors(const T* uv_s, const T* uv_e, const LineObservation& o, double inv_sigma, T* r) {
  if constexpr (Dims == 2) {
    r[0] = (T(o.line[0]) * uv_s[0] + T(o.line[1]) * uv_s[1] + T(o.line[2])) * T(inv_sigma);
    r[1] = (T(o.line[0]) * uv_e[0] + T(o.line[1]) * uv_e[1] + T(o.line[2])) * T(inv_sigma);
  } else {
    r[0] = (uv_s[0] - T(o.s[0])) * T(inv_sigma);
    r[1] = (uv_s[1] - T(o.s[1])) * T(inv_sigma);
    r[2] = (uv_e[0] - T(o.e[0])) * T(inv_sigma);
    r[3] = (uv_e[1] - T(o.e[1])) * T(inv_sigma);
  }
}

// Endpoints fixed (pose-only optimisation).
template <int Dims>
struct PoseOnlyLineResidual {
  PoseOnlyLineResidual(const Eigen::Vector3d& Ps, const Eigen::Vector3d& Pe, const LineObservation& o, double inv_sigma,
                       const Intrinsics& k)
      : Ps(Ps), Pe(Pe), o(o), inv_sigma(inv_sigma), k(k) {}
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    const T a[3] = {T(Ps[0]), T(Ps[1]), T(Ps[2])}, b[3] = {T(Pe[0]), T(Pe[1]), T(Pe[2])};
    T ua[3], ub[3];
    projectPoint(pose, a, k, ua);
    projectPoint(pose, b, k, ub);
    lineErrors<Dims>(ua, ub, o, inv_sigma, r);
    return true;
  }
  static ceres::CostFunction* create(const Eigen::Vector3d& Ps, const Eigen::Vector3d& Pe, const LineObservation& o,
                                     double inv_sigma, const Intrinsics& k) {
    return new ceres::AutoDiffCostFunction<PoseOnlyLineResidual, Dims, 6>(
        new PoseOnlyLineResidual(Ps, Pe, o, inv_sigma, k));
  }
  Eigen::Vector3d Ps, Pe;
  LineObservation o;
  double inv_sigma;
  Intrinsics k;
};

// Endpoints as parameters (bundle adjustment).
template <int Dims>
struct BundleLineResidual {
  BundleLineResidual(const LineObservation& o, double inv_sigma, const Intrinsics& k)
      : o(o), inv_sigma(inv_sigma), k(k) {}
  template <typename T>
  bool operator()(const T* pose, const T* endpoints, T* r) const {
    T ua[3], ub[3];
    projectPoint(pose, endpoints, k, ua);
    projectPoint(pose, endpoints + 3, k, ub);
    lineErrors<Dims>(ua, ub, o, inv_sigma, r);
    return true;
  }
  static ceres::CostFunction* create(const LineObservation& o, double inv_sigma, const Intrinsics& k) {
    return new ceres::AutoDiffCostFunction<BundleLineResidual, Dims, 6, 6>(new BundleLineResidual(o, inv_sigma, k));
  }
  LineObservation o;
  double inv_sigma;
  Intrinsics k;
};

// Whitened squared error (for outlier classification); 1e9 when an endpoint is behind the camera.
double lineChi2(LineResidualKind kind, const Eigen::Isometry3d& T_cw, const Eigen::Vector3d& Ps,
                const Eigen::Vector3d& Pe, const LineObservation& o, double inv_sigma, const Intrinsics& k);

}  // namespace ilslam
