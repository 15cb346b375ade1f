#include "optimize/pose_optimizer.hpp"

#include <cmath>

#include "map/map_line.hpp"
#include "map/map_point.hpp"
#include "optimize/reprojection_residual.hpp"

namespace ilslam {

namespace {

double directionChi2(const Eigen::Isometry3d& T_cw, const Eigen::Vector3d& direction, const Eigen::Vector3d& obs,
                     double inv_sigma2, const Intrinsics& k) {
  const Eigen::Vector3d pc = T_cw.linear() * direction;
  if (pc.z() <= 0) return 1e9;
  const double du = k.fx * pc.x() / pc.z() + k.cx - obs[0], dv = k.fy * pc.y() / pc.z() + k.cy - obs[1];
  return (du * du + dv * dv) * inv_sigma2;
}

}  // namespace

int optimizePose(Frame& f, const LineOptimisation& lo) {
  const SensorModel& s = *f.sensor;
  const Intrinsics k = intrinsicsOf(s);
  struct Obs {
    std::size_t index;
    Eigen::Vector3d point, uvr;  // point: a world direction for a point at infinity
    int dims;                    // 0: a point at infinity
    double inv_sigma2;
  };
  std::vector<Obs> obs;
  // Tracking's far points lie 1 km along their rays: their direction from the frame's predicted centre is taken as
  // one at infinity.
  const Eigen::Vector3d centre = f.T_cw.inverse().translation();
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f.points[i]) continue;
    f.outlier[i] = 0;
    const bool far = f.points[i]->isFar();
    const int dims = far ? 0 : (f.u_right[i] >= 0 ? 3 : 2);
    const Eigen::Vector3d x = f.points[i]->position();
    obs.push_back({i, far ? Eigen::Vector3d((x - centre).normalized()) : x,
                   Eigen::Vector3d(f.keys[i].pt.x, f.keys[i].pt.y, f.u_right[i]), dims,
                   s.inv_sigma2[f.keys[i].octave]});
  }
  struct LineObs {
    std::size_t index;
    Eigen::Vector3d Ps, Pe;
    LineObservation o;
  };
  std::vector<LineObs> lines;
  for (std::size_t i = 0; i < f.line_matches.size(); ++i) {
    const auto& ml = f.line_matches[i];
    if (!ml) continue;
    f.line_outlier[i] = 0;
    const LineFeature& l = f.lines[i];
    lines.push_back({i, ml->start(), ml->end(),
                     LineObservation::fromEndpoints(Eigen::Vector2d(l.s.x, l.s.y), Eigen::Vector2d(l.e.x, l.e.y))});
  }
  if (obs.size() + lines.size() < 3) return 0;
  const double line_inv_sigma = 1.0 / lo.sigma_px, line_gate = lineChi2Gate(lo.kind);
  double pose[6];
  poseToParameters(f.T_cw, pose);
  int inliers = 0;
  for (int round = 0; round < 4; ++round) {
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    problem.AddParameterBlock(pose, 6);
    int used = 0;
    for (const auto& o : obs) {
      if (f.outlier[o.index]) continue;
      const double inv_sigma = std::sqrt(o.inv_sigma2);
      ceres::LossFunction* loss = round < 2 ? new ceres::HuberLoss(std::sqrt(chi2Gate(o.dims == 3 ? 3 : 2))) : nullptr;
      ceres::CostFunction* cost = o.dims == 3   ? PoseOnlyResidual<3>::create(o.point, o.uvr, inv_sigma, k)
                                  : o.dims == 2 ? PoseOnlyResidual<2>::create(o.point, o.uvr, inv_sigma, k)
                                                : DirectionResidual::create(o.point, o.uvr.head<2>(), inv_sigma, k);
      problem.AddResidualBlock(cost, loss, pose);
      ++used;
    }
    for (const auto& l : lines) {
      if (f.line_outlier[l.index]) continue;
      ceres::LossFunction* loss = round < 2 ? new ceres::HuberLoss(std::sqrt(line_gate)) : nullptr;
      ceres::CostFunction* cost = lo.kind == LineResidualKind::Endpoints
                                      ? PoseOnlyLineResidual<4>::create(l.Ps, l.Pe, l.o, line_inv_sigma, k)
                                      : PoseOnlyLineResidual<2>::create(l.Ps, l.Pe, l.o, line_inv_sigma, k);
      problem.AddResidualBlock(cost, loss, pose);
      ++used;
    }
    if (used < 3) break;
    ceres::Solver::Options opt;
    opt.linear_solver_type = ceres::DENSE_QR;
    opt.max_num_iterations = 10;
    opt.num_threads = 1;
    opt.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(opt, &problem, &summary);
    const Eigen::Isometry3d T = parametersToPose(pose);
    inliers = 0;
    for (const auto& o : obs) {
      const double chi2 = o.dims == 0 ? directionChi2(T, o.point, o.uvr, o.inv_sigma2, k)
                                      : reprojectionChi2(T, o.point, o.uvr, o.dims, o.inv_sigma2, k);
      f.outlier[o.index] = chi2 > chi2Gate(o.dims == 3 ? 3 : 2);
      inliers += !f.outlier[o.index];
    }
    for (const auto& l : lines) {
      f.line_outlier[l.index] = lineChi2(lo.kind, T, l.Ps, l.Pe, l.o, line_inv_sigma, k) > line_gate;
      inliers += !f.line_outlier[l.index];
    }
    if (inliers < 10) break;
  }
  f.T_cw = parametersToPose(pose);
  return inliers;
}

}  // namespace ilslam
