#include "optimize/pose_optimizer.hpp"

#include <cmath>

#include "map/map_point.hpp"
#include "optimize/reprojection_residual.hpp"

namespace ilslam {

int optimizePose(Frame& f) {
  const SensorModel& s = *f.sensor;
  const Intrinsics k{s.camera.fx, s.camera.fy, s.camera.cx, s.camera.cy, s.bf};
  struct Obs {
    std::size_t index;
    Eigen::Vector3d point, uvr;
    int dims;
    double inv_sigma2;
  };
  std::vector<Obs> obs;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f.points[i]) continue;
    f.outlier[i] = 0;
    const int dims = f.u_right[i] >= 0 ? 3 : 2;
    obs.push_back({i, f.points[i]->position(), Eigen::Vector3d(f.keys[i].pt.x, f.keys[i].pt.y, f.u_right[i]), dims,
                   s.inv_sigma2[f.keys[i].octave]});
  }
  if (obs.size() < 3) return 0;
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
      ceres::LossFunction* loss = round < 2 ? new ceres::HuberLoss(std::sqrt(chi2Gate(o.dims))) : nullptr;
      ceres::CostFunction* cost = o.dims == 3 ? PoseOnlyResidual<3>::create(o.point, o.uvr, inv_sigma, k)
                                             : PoseOnlyResidual<2>::create(o.point, o.uvr, inv_sigma, k);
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
      const double chi2 = reprojectionChi2(T, o.point, o.uvr, o.dims, o.inv_sigma2, k);
      f.outlier[o.index] = chi2 > chi2Gate(o.dims);
      inliers += !f.outlier[o.index];
    }
    if (inliers < 10) break;
  }
  f.T_cw = parametersToPose(pose);
  return inliers;
}

}  // namespace ilslam
