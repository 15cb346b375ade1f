#include "optimize/bundle_adjustment.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "optimize/reprojection_residual.hpp"

namespace ilslam {

BundleProblem buildLocalWindow(KeyFrame* kf, std::size_t max_keyframes) {
  BundleProblem bp;
  std::set<KeyFrame*> free_set{kf};
  bp.free_keyframes.push_back(kf);
  for (KeyFrame* n : kf->bestCovisible(max_keyframes))
    if (!n->isBad() && free_set.insert(n).second) bp.free_keyframes.push_back(n);
  std::set<MapPoint*> seen;
  for (KeyFrame* k : bp.free_keyframes)
    for (const auto& p : k->validMapPoints())
      if (seen.insert(p.get()).second) bp.points.push_back(p);
  std::set<KeyFrame*> fixed_set;
  for (const auto& p : bp.points)
    for (const auto& [k, idx] : p->observations())
      if (!k->isBad() && !free_set.count(k) && fixed_set.insert(k).second) bp.fixed_keyframes.push_back(k);
  // Deterministic parameter order.
  std::sort(bp.fixed_keyframes.begin(), bp.fixed_keyframes.end(), [](auto a, auto b) { return a->id < b->id; });
  std::sort(bp.points.begin(), bp.points.end(), [](const auto& a, const auto& b) { return a->id < b->id; });
  return bp;
}

namespace {
class AbortCallback : public ceres::IterationCallback {
 public:
  explicit AbortCallback(const std::atomic<bool>* flag) : flag_(flag) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return flag_ && flag_->load() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* flag_;
};
}  // namespace

BundleResult runBundleAdjustment(const BundleProblem& bp, Map& map, const std::atomic<bool>* abort) {
  BundleResult result;
  if (bp.free_keyframes.empty() || bp.points.empty()) return result;
  const SensorModel& s = *bp.free_keyframes.front()->sensor;
  const Intrinsics k{s.camera.fx, s.camera.fy, s.camera.cx, s.camera.cy, s.bf};

  std::map<KeyFrame*, std::array<double, 6>> poses;
  for (KeyFrame* kf : bp.free_keyframes) poseToParameters(kf->pose(), poses[kf].data());
  for (KeyFrame* kf : bp.fixed_keyframes) poseToParameters(kf->pose(), poses[kf].data());
  std::vector<std::array<double, 3>> points(bp.points.size());
  for (std::size_t i = 0; i < bp.points.size(); ++i) {
    const Eigen::Vector3d p = bp.points[i]->position();
    points[i] = {p.x(), p.y(), p.z()};
  }

  struct Obs {
    std::size_t point;
    KeyFrame* kf;
    std::size_t index;
    int dims;
    Eigen::Vector3d uvr;
    double inv_sigma2;
    ceres::ResidualBlockId id;
  };
  std::vector<Obs> obs;
  ceres::Problem problem;
  for (std::size_t i = 0; i < bp.points.size(); ++i) {
    for (const auto& [kf, idx] : bp.points[i]->observations()) {
      auto it = poses.find(kf);
      if (it == poses.end() || kf->isBad()) continue;
      const cv::KeyPoint& kp = kf->keys[idx];
      Obs o{i, kf, idx, kf->u_right[idx] >= 0 ? 3 : 2, Eigen::Vector3d(kp.pt.x, kp.pt.y, kf->u_right[idx]),
            s.inv_sigma2[kp.octave], nullptr};
      const double inv_sigma = std::sqrt(o.inv_sigma2);
      ceres::CostFunction* cost = o.dims == 3 ? ReprojectionResidual<3>::create(o.uvr, inv_sigma, k)
                                             : ReprojectionResidual<2>::create(o.uvr, inv_sigma, k);
      o.id = problem.AddResidualBlock(cost, new ceres::HuberLoss(std::sqrt(chi2Gate(o.dims))), it->second.data(),
                                      points[i].data());
      obs.push_back(o);
    }
  }
  result.observations = static_cast<int>(obs.size());
  if (obs.empty()) return result;
  for (KeyFrame* kf : bp.fixed_keyframes) problem.SetParameterBlockConstant(poses[kf].data());
  for (KeyFrame* kf : bp.free_keyframes)
    if (kf->id == 0) problem.SetParameterBlockConstant(poses[kf].data());  // the map's anchor

  AbortCallback callback(abort);
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::SPARSE_SCHUR;
  opt.num_threads = 1;
  opt.logging_type = ceres::SILENT;
  opt.callbacks.push_back(&callback);
  opt.max_num_iterations = 5;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  if (summary.termination_type == ceres::USER_FAILURE || (abort && abort->load())) {
    result.aborted = true;
    return result;
  }
  auto chi2Of = [&](const Obs& o) {
    return reprojectionChi2(parametersToPose(poses[o.kf].data()),
                            Eigen::Vector3d(points[o.point][0], points[o.point][1], points[o.point][2]), o.uvr, o.dims,
                            o.inv_sigma2, k);
  };
  for (auto& o : obs)
    if (chi2Of(o) > chi2Gate(o.dims)) {
      problem.RemoveResidualBlock(o.id);
      o.id = nullptr;
    }
  opt.max_num_iterations = 10;
  ceres::Solve(opt, &problem, &summary);

  std::lock_guard<std::mutex> lock(map.updateMutex());
  for (const auto& o : obs)
    if (chi2Of(o) > chi2Gate(o.dims)) {
      o.kf->eraseMapPoint(o.index);
      bp.points[o.point]->eraseObservation(o.kf);
      ++result.outliers_removed;
    }
  for (KeyFrame* kf : bp.free_keyframes) kf->setPose(parametersToPose(poses[kf].data()));
  for (std::size_t i = 0; i < bp.points.size(); ++i) {
    if (bp.points[i]->isBad()) continue;
    bp.points[i]->setPosition(Eigen::Vector3d(points[i][0], points[i][1], points[i][2]));
    bp.points[i]->updateNormalAndDepth();
  }
  return result;
}

}  // namespace ilslam
