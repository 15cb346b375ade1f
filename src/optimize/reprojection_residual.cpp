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
  const double e2 = ((u - obs[0]) * (u - obs[0]) + (v - obs[1]) * (v - obs[1])) * inv_sigma2;
  if (dims != 3) return e2;
  const double uvr[3] = {u, v, ur};
  const double d = depthResidual(uvr, obs, std::sqrt(inv_sigma2), k);
  return e2 + d * d;
}

}  // namespace ilslam

#include "optimize/line_residual.hpp"

namespace ilslam {

const char* toString(LineResidualKind k) { return k == LineResidualKind::Endpoints ? "endpoints" : "line"; }

LineResidualKind parseLineResidualKind(const std::string& s) {
  if (s == "endpoints") return LineResidualKind::Endpoints;
  if (s == "line") return LineResidualKind::InfiniteLine;
  throw std::invalid_argument("line residual: '" + s + "' is not one of endpoints, line");
}

LineObservation LineObservation::fromEndpoints(const Eigen::Vector2d& s, const Eigen::Vector2d& e) {
  LineObservation o{s, e, Eigen::Vector3d(s.x(), s.y(), 1.0).cross(Eigen::Vector3d(e.x(), e.y(), 1.0))};
  const double n = std::hypot(o.line[0], o.line[1]);
  if (n > 1e-12) o.line /= n;
  return o;
}

double lineChi2(LineResidualKind kind, const Eigen::Isometry3d& T_cw, const Eigen::Vector3d& Ps,
                const Eigen::Vector3d& Pe, const LineObservation& o, double inv_sigma, const Intrinsics& k) {
  const Eigen::Vector3d a = T_cw * Ps, b = T_cw * Pe;
  if (a.z() <= 0 || b.z() <= 0) return 1e9;
  const double ua[2] = {k.fx * a.x() / a.z() + k.cx, k.fy * a.y() / a.z() + k.cy};
  const double ub[2] = {k.fx * b.x() / b.z() + k.cx, k.fy * b.y() / b.z() + k.cy};
  double r[4] = {0, 0, 0, 0};
  if (kind == LineResidualKind::Endpoints) lineErrors<4>(ua, ub, o, inv_sigma, r);
  else lineErrors<2>(ua, ub, o, inv_sigma, r);
  return r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
}

}  // namespace ilslam
