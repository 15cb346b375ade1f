#include "optimize/bundle_adjustment.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "optimize/reprojection_residual.hpp"

namespace ilslam {

BundleProblem buildLocalWindow(KeyFrame* kf, std::size_t max_keyframes, bool with_lines, const LineOptimisation& lo) {
  BundleProblem bp;
  bp.line_optimisation = lo;
  std::set<KeyFrame*> free_set{kf};
  bp.free_keyframes.push_back(kf);
  for (KeyFrame* n : kf->bestCovisible(max_keyframes))
    if (!n->isBad() && free_set.insert(n).second) bp.free_keyframes.push_back(n);
  std::set<MapPoint*> seen;
  for (KeyFrame* k : bp.free_keyframes)
    for (const auto& p : k->validMapPoints())
      if (seen.insert(p.get()).second) bp.points.push_back(p);
  std::set<MapLine*> seen_lines;
  if (with_lines)
    for (KeyFrame* k : bp.free_keyframes)
      for (const auto& l : k->validMapLines())
        if (seen_lines.insert(l.get()).second) bp.lines.push_back(l);
  std::set<KeyFrame*> fixed_set;
  auto addFixed = [&](const Observations& obs) {
    for (const auto& [k, idx] : obs)
      if (!k->isBad() && !free_set.count(k) && fixed_set.insert(k).second) bp.fixed_keyframes.push_back(k);
  };
  for (const auto& p : bp.points) addFixed(p->observations());
  for (const auto& l : bp.lines) addFixed(l->observations());
  // Deterministic parameter order.
  std::sort(bp.fixed_keyframes.begin(), bp.fixed_keyframes.end(), [](auto a, auto b) { return a->id < b->id; });
  std::sort(bp.points.begin(), bp.points.end(), [](const auto& a, const auto& b) { return a->id < b->id; });
  std::sort(bp.lines.begin(), bp.lines.end(), [](const auto& a, const auto& b) { return a->id < b->id; });
  return bp;
}

BundleProblem buildGlobalProblem(const Map& map, bool with_lines, const LineOptimisation& lo) {
  BundleProblem bp;
  bp.line_optimisation = lo;
  for (const auto& kf : map.keyFrames()) bp.free_keyframes.push_back(kf.get());
  for (const auto& p : map.mapPoints())
    if (!p->isBad()) bp.points.push_back(p);
  if (with_lines)
    for (const auto& l : map.mapLines())
      if (!l->isBad()) bp.lines.push_back(l);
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

BundleResult runBundleAdjustment(const BundleProblem& bp, Map& map, const std::atomic<bool>* abort,
                                 BundleOutput* output) {
  BundleResult result;
  if (bp.free_keyframes.empty() || bp.points.empty()) return result;
  const SensorModel& s = *bp.free_keyframes.front()->sensor;
  const Intrinsics k = intrinsicsOf(s);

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
      Obs o{i,
            kf,
            idx,
            kf->u_right[idx] >= 0 ? 3 : 2,
            Eigen::Vector3d(kp.pt.x, kp.pt.y, kf->u_right[idx]),
            s.inv_sigma2[kp.octave],
            nullptr};
      const double inv_sigma = std::sqrt(o.inv_sigma2);
      ceres::CostFunction* cost = o.dims == 3 ? ReprojectionResidual<3>::create(o.uvr, inv_sigma, k)
                                              : ReprojectionResidual<2>::create(o.uvr, inv_sigma, k);
      o.id = problem.AddResidualBlock(cost, new ceres::HuberLoss(std::sqrt(chi2Gate(o.dims))), it->second.data(),
                                      points[i].data());
      obs.push_back(o);
    }
  }
  // Lines: endpoints (start, end) as one block; a line seen by a single keyframe of the problem stays fixed (its
  // depth along the viewing rays is not observable from one view).
  const LineOptimisation& lo = bp.line_optimisation;
  const double line_inv_sigma = 1.0 / lo.sigma_px, line_gate = lineChi2Gate(lo.kind);
  std::vector<std::array<double, 6>> line_params(bp.lines.size());
  struct LineObs {
    std::size_t line;
    KeyFrame* kf;
    std::size_t index;
    LineObservation o;
    ceres::ResidualBlockId id = nullptr;
  };
  std::vector<LineObs> line_obs;
  for (std::size_t i = 0; i < bp.lines.size(); ++i) {
    const Eigen::Vector3d a = bp.lines[i]->start(), b = bp.lines[i]->end();
    line_params[i] = {a.x(), a.y(), a.z(), b.x(), b.y(), b.z()};
    int used = 0;
    for (const auto& [kf, idx] : bp.lines[i]->observations()) {
      auto it = poses.find(kf);
      if (it == poses.end() || kf->isBad() || idx >= kf->lines.size()) continue;
      const LineFeature& l = kf->lines[idx];
      LineObs o{i, kf, idx,
                LineObservation::fromEndpoints(Eigen::Vector2d(l.s.x, l.s.y), Eigen::Vector2d(l.e.x, l.e.y))};
      ceres::CostFunction* cost = lo.kind == LineResidualKind::Endpoints
                                      ? BundleLineResidual<4>::create(o.o, line_inv_sigma, k)
                                      : BundleLineResidual<2>::create(o.o, line_inv_sigma, k);
      o.id = problem.AddResidualBlock(cost, new ceres::HuberLoss(std::sqrt(line_gate)), it->second.data(),
                                      line_params[i].data());
      line_obs.push_back(o);
      ++used;
    }
    if (used == 1) problem.SetParameterBlockConstant(line_params[i].data());
  }
  result.observations = static_cast<int>(obs.size());
  result.line_observations = static_cast<int>(line_obs.size());
  if (obs.empty()) return result;
  // A keyframe none of whose observations made it into the problem (all its points elsewhere, or it went bad since
  // the window was built) has no parameter block to hold.
  auto hold = [&](KeyFrame* kf) {
    if (problem.HasParameterBlock(poses[kf].data())) problem.SetParameterBlockConstant(poses[kf].data());
  };
  for (KeyFrame* kf : bp.fixed_keyframes) hold(kf);
  for (KeyFrame* kf : bp.free_keyframes)
    if (kf->isAnchor()) hold(kf);  // its map's anchor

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
  auto lineChi2Of = [&](const LineObs& o) {
    const auto& p = line_params[o.line];
    return lineChi2(lo.kind, parametersToPose(poses[o.kf].data()), Eigen::Vector3d(p[0], p[1], p[2]),
                    Eigen::Vector3d(p[3], p[4], p[5]), o.o, line_inv_sigma, k);
  };
  for (auto& o : line_obs)
    if (lineChi2Of(o) > line_gate) {
      problem.RemoveResidualBlock(o.id);
      o.id = nullptr;
    }
  for (auto& o : obs)
    if (chi2Of(o) > chi2Gate(o.dims)) {
      problem.RemoveResidualBlock(o.id);
      o.id = nullptr;
    }
  opt.max_num_iterations = 10;
  ceres::Solve(opt, &problem, &summary);
  if (output) {
    if (abort && abort->load()) {
      result.aborted = true;
      return result;
    }
    for (KeyFrame* kf : bp.free_keyframes) output->poses[kf] = parametersToPose(poses[kf].data());
    for (std::size_t i = 0; i < bp.points.size(); ++i)
      output->positions[bp.points[i].get()] = Eigen::Vector3d(points[i][0], points[i][1], points[i][2]);
    for (std::size_t i = 0; i < bp.lines.size(); ++i) {
      const auto& p = line_params[i];
      output->line_endpoints[bp.lines[i].get()] = {Eigen::Vector3d(p[0], p[1], p[2]),
                                                   Eigen::Vector3d(p[3], p[4], p[5])};
    }
    return result;
  }

  std::lock_guard<std::mutex> lock(map.updateMutex());
  for (const auto& o : obs)
    if (chi2Of(o) > chi2Gate(o.dims)) {
      o.kf->eraseMapPoint(o.index);
      bp.points[o.point]->eraseObservation(o.kf);
      ++result.outliers_removed;
    }
  for (const auto& o : line_obs)
    if (lineChi2Of(o) > line_gate) {
      o.kf->eraseMapLine(o.index);
      bp.lines[o.line]->eraseObservation(o.kf);
      ++result.line_outliers_removed;
    }
  for (std::size_t i = 0; i < bp.lines.size(); ++i) {
    if (bp.lines[i]->isBad()) continue;
    const auto& p = line_params[i];
    bp.lines[i]->setEndpoints(Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Vector3d(p[3], p[4], p[5]));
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
