#include "loop/loop_closer.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <spdlog/spdlog.h>

#include <Eigen/Dense>
#include <algorithm>
#include <climits>
#include <random>

#include "feature/orb_extractor.hpp"
#include "loop/vocabulary.hpp"
#include "match/bow_matcher.hpp"
#include "match/matcher.hpp"

namespace ilslam {
namespace {

Eigen::Isometry3d umeyamaFit(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                             const std::vector<int>& idx) {
  Eigen::Matrix3Xd src(3, idx.size()), dst(3, idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) src.col(k) = b[idx[k]], dst.col(k) = a[idx[k]];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = Eigen::umeyama(src, dst, false);
  return T;
}

int countInliers(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                 const Eigen::Isometry3d& T, double threshold, std::vector<char>& inlier) {
  inlier.assign(a.size(), 0);
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double th = threshold * std::max(a[i].z(), 0.5);
    if ((a[i] - T * b[i]).squaredNorm() < th * th) inlier[i] = 1, ++n;
  }
  return n;
}

// r = log(T_ij_measured^-1 T_iw T_jw^-1): rotation (angle-axis) and translation of the error.
struct RelativePoseResidual {
  explicit RelativePoseResidual(const Eigen::Isometry3d& T_ij) {
    R_m = T_ij.rotation();
    t_m = T_ij.translation();
  }
  template <typename T>
  bool operator()(const T* pi, const T* pj, T* r) const {
    T Ri[9], Rj[9];
    ceres::AngleAxisToRotationMatrix(pi, Ri);  // column-major
    ceres::AngleAxisToRotationMatrix(pj, Rj);
    const Eigen::Map<const Eigen::Matrix<T, 3, 3>> R_i(Ri), R_j(Rj);
    const Eigen::Matrix<T, 3, 1> t_i(pi[3], pi[4], pi[5]), t_j(pj[3], pj[4], pj[5]);
    const Eigen::Matrix<T, 3, 3> R_ij = R_i * R_j.transpose();
    const Eigen::Matrix<T, 3, 1> t_ij = t_i - R_ij * t_j;
    const Eigen::Matrix<T, 3, 3> R_e = R_m.cast<T>().transpose() * R_ij;
    const Eigen::Matrix<T, 3, 1> t_e = R_m.cast<T>().transpose() * (t_ij - t_m.cast<T>());
    ceres::RotationMatrixToAngleAxis(R_e.data(), r);
    r[3] = t_e.x(), r[4] = t_e.y(), r[5] = t_e.z();
    return true;
  }
  static ceres::CostFunction* create(const Eigen::Isometry3d& T_ij) {
    return new ceres::AutoDiffCostFunction<RelativePoseResidual, 6, 6, 6>(new RelativePoseResidual(T_ij));
  }
  Eigen::Matrix3d R_m;
  Eigen::Vector3d t_m;
};

// Loop points into a keyframe with a given pose: the nearest unmatched keypoint at the predicted scale within
// th x scale pixels, at most kMatchThresholdLow bits away (ORB-SLAM's SearchByProjection for loops).
int searchByProjection(const KeyFrame& kf, const Eigen::Isometry3d& T_cw, const std::vector<MapPointPtr>& points,
                       std::vector<MapPointPtr>& matched, double th) {
  std::set<const MapPoint*> already;
  for (const auto& m : matched)
    if (m) already.insert(m.get());
  int n = 0;
  for (const auto& p : points) {
    if (!p || p->isBad() || already.count(p.get()) || p->observedBy(&kf)) continue;
    Projection pr;
    if (!projectInFrustum(*p, T_cw, *kf.sensor, pr)) continue;
    const cv::Mat d = p->descriptor();
    if (d.empty()) continue;
    int best = INT_MAX;
    std::size_t best_i = 0;
    for (std::size_t c : kf.featuresInArea(pr.u, pr.v, th * kf.sensor->scales[pr.level])) {
      if (matched[c]) continue;
      const int level = kf.keys[c].octave;
      if (level < pr.level - 1 || level > pr.level) continue;
      const int dist = descriptorDistance(d.ptr(), kf.descriptors.ptr(static_cast<int>(c)));
      if (dist < best) best = dist, best_i = c;
    }
    if (best > kMatchThresholdLow) continue;
    matched[best_i] = p;
    already.insert(p.get());
    ++n;
  }
  return n;
}

}  // namespace

bool estimateRigidRansac(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, int iterations,
                         double threshold, int min_inliers, RigidRansacResult& out, std::uint64_t seed) {
  out = {};
  const std::size_t n = a.size();
  if (n < 3 || n != b.size() || static_cast<int>(n) < min_inliers) return false;
  std::mt19937_64 rng(seed);
  std::vector<char> inlier, best_inlier;
  int best = 0;
  Eigen::Isometry3d best_T = Eigen::Isometry3d::Identity();
  for (int it = 0; it < iterations; ++it) {
    std::vector<int> idx;
    while (idx.size() < 3) {
      const int k = static_cast<int>(rng() % n);
      if (std::find(idx.begin(), idx.end(), k) == idx.end()) idx.push_back(k);
    }
    // A degenerate (almost collinear) sample fixes no rotation.
    if ((b[idx[1]] - b[idx[0]]).cross(b[idx[2]] - b[idx[0]]).norm() < 1e-4) continue;
    const Eigen::Isometry3d T = umeyamaFit(a, b, idx);
    const int c = countInliers(a, b, T, threshold, inlier);
    if (c > best) best = c, best_T = T, best_inlier = inlier;
  }
  if (best < 3) return false;
  // Refit on the inliers (least squares), twice.
  for (int round = 0; round < 2; ++round) {
    std::vector<int> idx;
    for (std::size_t i = 0; i < n; ++i)
      if (best_inlier[i]) idx.push_back(static_cast<int>(i));
    if (idx.size() < 3) break;
    const Eigen::Isometry3d T = umeyamaFit(a, b, idx);
    const int c = countInliers(a, b, T, threshold, inlier);
    if (c < best) break;
    best = c, best_T = T, best_inlier = inlier;
  }
  out.T = best_T;
  out.inlier = best_inlier;
  out.inliers = best;
  return best >= min_inliers;
}

double optimisePoseGraph(std::vector<Eigen::Isometry3d>& T_cw, const std::vector<char>& fixed,
                         const std::vector<PoseGraphEdge>& edges, int iterations) {
  std::vector<std::array<double, 6>> params(T_cw.size());
  for (std::size_t k = 0; k < T_cw.size(); ++k) poseToParameters(T_cw[k], params[k].data());
  ceres::Problem problem;
  for (const auto& e : edges) {
    if (e.i == e.j || e.i >= T_cw.size() || e.j >= T_cw.size()) continue;
    problem.AddResidualBlock(RelativePoseResidual::create(e.T_ij), nullptr, params[e.i].data(), params[e.j].data());
  }
  for (std::size_t k = 0; k < T_cw.size(); ++k)
    if (k < fixed.size() && fixed[k] && problem.HasParameterBlock(params[k].data()))
      problem.SetParameterBlockConstant(params[k].data());
  if (problem.NumResidualBlocks() == 0) return 0;
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  opt.max_num_iterations = iterations;
  opt.num_threads = 1;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  for (std::size_t k = 0; k < T_cw.size(); ++k) T_cw[k] = parametersToPose(params[k].data());
  return summary.final_cost;
}

int searchByBoW(const KeyFrame& a, const KeyFrame& b, double ratio, std::vector<MapPointPtr>& matches) {
  matches.assign(a.size(), nullptr);
  const std::vector<MapPointPtr> pa = a.mapPoints(), pb = b.mapPoints();
  std::vector<char> used(b.size(), 0);
  std::vector<std::pair<std::size_t, float>> rotations;
  forEachSharedNode(a.bow_features, b.bow_features, [&](const auto& in_a, const auto& in_b) {
    for (std::uint32_t i : in_a) {
      if (!pa[i] || pa[i]->isBad()) continue;
      const uint8_t* d = a.descriptors.ptr(static_cast<int>(i));
      int best = 256, second = 256;
      std::size_t best_j = 0;
      for (std::uint32_t j : in_b) {
        if (used[j] || !pb[j] || pb[j]->isBad()) continue;
        const int dist = descriptorDistance(d, b.descriptors.ptr(static_cast<int>(j)));
        if (dist < best) second = best, best = dist, best_j = j;
        else if (dist < second) second = dist;
      }
      if (best > kMatchThresholdLow || best >= ratio * second) continue;
      matches[i] = pb[best_j];
      used[best_j] = 1;
      rotations.emplace_back(i, a.keys[i].angle - b.keys[best_j].angle);
    }
  });
  keepConsistentRotations(rotations, matches);
  int n = 0;
  for (const auto& m : matches) n += m != nullptr;
  return n;
}

LoopCloser::LoopCloser(Map& map, LocalMapper& mapper, KeyFrameDatabase& database, const LoopSettings& settings,
                       bool threaded)
    : map_(map),
      mapper_(mapper),
      database_(database),
      settings_(settings),
      threaded_(threaded),
      gba_(map, mapper, settings, threaded) {
  if (threaded_) thread_ = std::thread([this] { run(); });
}

LoopCloser::~LoopCloser() { shutdown(); }

void LoopCloser::insertKeyFrame(const KeyFramePtr& kf) {
  {
    std::lock_guard<std::mutex> l(queue_mutex_);
    if (stop_) return;
    queue_.push_back(kf);
  }
  cv_.notify_one();
}

void LoopCloser::processQueued() {
  while (true) {
    KeyFramePtr kf;
    {
      std::lock_guard<std::mutex> l(queue_mutex_);
      if (queue_.empty()) return;
      kf = queue_.front();
      queue_.pop_front();
    }
    process(kf);
  }
}

void LoopCloser::run() {
  while (true) {
    KeyFramePtr kf;
    {
      std::unique_lock<std::mutex> l(queue_mutex_);
      cv_.wait(l, [&] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stop_ and nothing left
      kf = queue_.front();
      queue_.pop_front();
    }
    process(kf);
  }
}

void LoopCloser::shutdown() {
  if (thread_.joinable()) {
    {
      std::lock_guard<std::mutex> l(queue_mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  } else {
    processQueued();
    std::lock_guard<std::mutex> l(queue_mutex_);
    stop_ = true;
  }
  gba_.wait();  // a running global BA finishes and merges
}

LoopStats LoopCloser::stats() const {
  LoopStats s;
  {
    std::lock_guard<std::mutex> l(stats_mutex_);
    s = stats_;
  }
  const GlobalBundleAdjuster::Stats g = gba_.stats();
  s.global_ba_runs = g.runs;
  s.global_ba_aborted = g.aborted;
  s.global_ba_ms = g.ms;
  return s;
}

void LoopCloser::process(const KeyFramePtr& kf) {
  if (kf->isBad()) return;
  kf->setNotErase(true);
  if (detectLoop(kf) && computeCorrection(kf)) correctLoop(kf);
  enough_consistent_.push_back(kf);  // released with the candidates
  releaseCandidates();
}

void LoopCloser::releaseCandidates() {
  std::vector<KeyFramePtr> erased;
  {
    // A keyframe culled while protected is erased now; culling rewires the graphs, under the update lock.
    std::lock_guard<std::mutex> lock(map_.updateMutex());
    for (const auto& k : enough_consistent_) {
      const bool was_bad = k->isBad();
      k->setNotErase(false);
      if (!was_bad && k->isBad()) erased.push_back(k);
    }
    for (const auto& k : erased) {
      if (auto ptr = map_.find(k.get())) map_.eraseKeyFrame(ptr);
      database_.erase(k.get());
    }
  }
  enough_consistent_.clear();
}

bool LoopCloser::detectLoop(const KeyFramePtr& kf) {
  enough_consistent_.clear();
  if (kf->bow.empty()) return false;
  if (map_.keyFrameCount() < static_cast<std::size_t>(settings_.min_keyframes) ||
      (last_loop_kf_id_ > 0 && kf->id < last_loop_kf_id_ + static_cast<std::uint64_t>(settings_.min_keyframes))) {
    consistent_groups_.clear();
    return false;
  }
  // A keyframe of mostly moving people neither makes a loop nor breaks the consistency of the others.
  if (kf->dynamic_fraction > settings_.max_dynamic_fraction) {
    spdlog::debug("loop: keyframe {} (t {:.2f}) skipped: {:.0f} % dynamic", kf->id, kf->timestamp,
                  100 * kf->dynamic_fraction);
    return false;
  }
  // The bar: the lowest score of the keyframe against its covisible keyframes.
  double min_score = 1.0;
  bool any = false;
  for (KeyFrame* n : kf->covisible()) {
    if (n->isBad() || n->bow.empty()) continue;
    min_score = std::min(min_score, Vocabulary::score(kf->bow, n->bow));
    any = true;
  }
  if (!any) return false;
  std::vector<KeyFramePtr> candidates;
  for (const auto& c : database_.loopCandidates(*kf, min_score))
    if (!c->isBad() && c->dynamic_fraction <= settings_.max_dynamic_fraction) candidates.push_back(c);
  if (candidates.empty()) {
    spdlog::debug("loop: keyframe {} (t {:.2f}): bar {:.4f}, no candidate", kf->id, kf->timestamp, min_score);
    consistent_groups_.clear();
    return false;
  }
  // Covisibility consistency (ORB-SLAM2): a candidate's group (it and its covisible keyframes) is consistent with a
  // group of the previous keyframe when they share a keyframe; accepted after `consistency` consecutive keyframes.
  std::vector<std::pair<std::set<KeyFrame*>, int>> current_groups;
  std::vector<char> group_taken(consistent_groups_.size(), 0);
  for (const auto& c : candidates) {
    std::set<KeyFrame*> group;
    for (KeyFrame* n : c->covisible()) group.insert(n);
    group.insert(c.get());
    bool enough = false, consistent_for_some = false;
    for (std::size_t g = 0; g < consistent_groups_.size(); ++g) {
      const auto& previous = consistent_groups_[g].first;
      const bool consistent =
          std::any_of(group.begin(), group.end(), [&](KeyFrame* k) { return previous.count(k) > 0; });
      if (!consistent) continue;
      consistent_for_some = true;
      const int consistency = consistent_groups_[g].second + 1;
      if (!group_taken[g]) {
        current_groups.emplace_back(group, consistency);
        group_taken[g] = 1;
      }
      if (consistency >= settings_.consistency && !enough) {
        enough_consistent_.push_back(c);
        enough = true;
      }
    }
    if (!consistent_for_some) current_groups.emplace_back(group, 0);
  }
  consistent_groups_ = std::move(current_groups);
  spdlog::debug("loop: keyframe {} (t {:.2f}): bar {:.4f}, {} candidates, {} consistent enough", kf->id, kf->timestamp,
                min_score, candidates.size(), enough_consistent_.size());
  for (const auto& c : enough_consistent_) c->setNotErase(true);
  return !enough_consistent_.empty();
}

double LoopCloser::pathLength(std::uint64_t from_id, std::uint64_t to_id, int map_id) const {
  if (from_id > to_id) std::swap(from_id, to_id);
  double length = 0;
  const KeyFrame* previous = nullptr;
  for (const auto& k : map_.keyFrames()) {
    if (k->id < from_id || k->id > to_id || k->mapId() != map_id) continue;
    if (previous) length += (k->poseInverse().translation() - previous->poseInverse().translation()).norm();
    previous = k.get();
  }
  return length;
}

bool LoopCloser::computeCorrection(const KeyFramePtr& kf) {
  const Eigen::Isometry3d T_kw = kf->pose();
  const SensorModel& s = *kf->sensor;
  for (const auto& cand : enough_consistent_) {
    if (cand->isBad()) continue;
    {
      std::lock_guard<std::mutex> l(stats_mutex_);
      ++stats_.candidates;
    }
    auto reject = [&](const char* why, int n) {
      spdlog::debug("loop: keyframe {} -> {} rejected: {} ({})", kf->id, cand->id, why, n);
      std::lock_guard<std::mutex> l(stats_mutex_);
      ++stats_.rejected;
    };
    std::vector<MapPointPtr> matches;
    const int n_bow = searchByBoW(*kf, *cand, 0.75, matches);
    if (n_bow < settings_.min_bow_matches) {
      reject("bag-of-words matches", n_bow);
      continue;
    }
    // Both sides' 3D points in their own camera frames.
    const Eigen::Isometry3d T_cw = cand->pose();
    const auto own = kf->mapPoints();
    std::vector<Eigen::Vector3d> a, b;
    std::vector<std::size_t> index;
    for (std::size_t i = 0; i < matches.size(); ++i) {
      const MapPointPtr& q = matches[i];
      const MapPointPtr& p = own[i];
      if (!q || !p || p->isBad() || q->isBad() || p == q) continue;
      if (MapPoint::onMovingObject(*p) || MapPoint::onMovingObject(*q)) continue;
      a.push_back(T_kw * p->position());
      b.push_back(T_cw * q->position());
      index.push_back(i);
    }
    RigidRansacResult r;
    if (!estimateRigidRansac(a, b, settings_.ransac_iterations, settings_.ransac_threshold, settings_.min_inliers, r,
                             kf->id + 1)) {
      reject("RANSAC inliers", r.inliers);
      continue;
    }
    // r.T: the candidate's camera frame to the current one; the current keyframe's pose in the candidate's world.
    Eigen::Isometry3d T_corr = r.T * T_cw;
    std::vector<MapPointPtr> current(kf->size());
    for (std::size_t k = 0; k < index.size(); ++k)
      if (r.inlier[k]) current[index[k]] = matches[index[k]];
    // Guided matching: the points of the candidate and its covisible keyframes projected with the estimate.
    std::vector<MapPointPtr> loop_points;
    {
      std::set<MapPoint*> seen;
      std::vector<KeyFrame*> loop_kfs = cand->covisible();
      loop_kfs.push_back(cand.get());
      for (KeyFrame* k : loop_kfs) {
        if (k->isBad()) continue;
        for (const auto& p : k->validMapPoints())
          if (!MapPoint::onMovingObject(*p) && seen.insert(p.get()).second) loop_points.push_back(p);
      }
    }
    searchByProjection(*kf, T_corr, loop_points, current, 10.0);
    // Refinement: the current keypoints' depth against the loop points' world positions, inliers refitted.
    std::vector<Eigen::Vector3d> xa, xb;
    std::vector<std::size_t> xi;
    for (std::size_t i = 0; i < current.size(); ++i) {
      if (!current[i] || current[i]->isBad() || kf->depth[i] <= 0) continue;
      const double z = kf->depth[i];
      xa.emplace_back((kf->keys[i].pt.x - s.camera.cx) * z / s.camera.fx,
                      (kf->keys[i].pt.y - s.camera.cy) * z / s.camera.fy, z);
      xb.push_back(current[i]->position());
      xi.push_back(i);
    }
    std::vector<char> in;
    int inliers = countInliers(xa, xb, T_corr, settings_.ransac_threshold, in);
    for (int round = 0; round < 2 && inliers >= 3; ++round) {
      std::vector<int> idx;
      for (std::size_t k = 0; k < xa.size(); ++k)
        if (in[k]) idx.push_back(static_cast<int>(k));
      const Eigen::Isometry3d T = umeyamaFit(xa, xb, idx);
      std::vector<char> in2;
      const int c = countInliers(xa, xb, T, settings_.ransac_threshold, in2);
      if (c < inliers) break;
      T_corr = T, inliers = c, in = in2;
    }
    std::vector<MapPointPtr> kept(kf->size());
    int total = 0;
    for (std::size_t k = 0; k < xi.size(); ++k)
      if (in[k]) kept[xi[k]] = current[xi[k]], ++total;
    if (total < settings_.min_projection_matches) {
      reject("matches after guided matching", total);
      continue;
    }
    // In one map the correction undoes the drift accumulated between the two keyframes, which grows with the path
    // travelled between them; a correction far beyond that is a match on a look-alike place (repeated textures
    // agree in 3D too), not a revisit. Between two maps any transform is possible.
    const bool same_map = cand->mapId() == kf->mapId();
    const double travelled = same_map ? pathLength(cand->id, kf->id, kf->mapId()) : 0.0;
    const double shift = (T_corr.inverse().translation() - kf->poseInverse().translation()).norm();
    const double turn = Eigen::AngleAxisd((T_corr * kf->poseInverse()).rotation()).angle() * 180.0 / M_PI;
    spdlog::debug("loop: keyframe {} -> {}: correction {:.3f} m, {:.2f} deg after {:.2f} m travelled{}", kf->id,
                  cand->id, shift, turn, travelled, same_map ? "" : " (another map)");
    if (same_map && settings_.max_drift_share > 0 &&
        shift > settings_.max_drift_m + settings_.max_drift_share * travelled) {
      reject("correction beyond the drift of the path between them (mm)", static_cast<int>(1000 * shift));
      continue;
    }
    spdlog::debug("loop: keyframe {} (t {:.2f}) -> {} (t {:.2f}): {} bow, {} ransac, {} final matches", kf->id,
                  kf->timestamp, cand->id, cand->timestamp, n_bow, r.inliers, total);
    match_kf_ = cand;
    merge_ = cand->mapId() != kf->mapId();
    corrected_T_cw_ = T_corr;
    current_in_match_ = cand->pose() * T_corr.inverse();
    current_matches_ = std::move(kept);
    loop_points_ = std::move(loop_points);
    return true;
  }
  return false;
}

void LoopCloser::correctLoop(const KeyFramePtr& kf) {
  mapper_.pause();
  gba_.stop();
  KeyFramePoses corrected, uncorrected;
  std::map<MapPoint*, KeyFrame*> point_corrected_by;
  std::map<MapLine*, KeyFrame*> line_corrected_by;
  std::map<KeyFrame*, std::set<KeyFrame*, KeyFrameIdLess>, KeyFrameIdLess> loop_connections;
  std::vector<KeyFrame*> connected;
  // Keyframes tracking made that local mapping has not taken yet move rigidly with the current keyframe.
  auto moveQueued = [&](const Eigen::Isometry3d& before, const Eigen::Isometry3d& after) {
    for (const auto& q : mapper_.queuedKeyFrames()) {
      const Eigen::Isometry3d T_q = q->pose(), T_q_new = T_q * before.inverse() * after;
      const Eigen::Isometry3d move = T_q_new.inverse() * T_q;
      for (const auto& p : q->validMapPoints())
        if (p->reference() == q.get()) p->setPosition(move * p->position());
      for (const auto& l : q->validMapLines())
        if (l->first_keyframe_id == q->id) l->setEndpoints(move * l->start(), move * l->end());
      q->setPose(T_q_new);
    }
  };
  {
    std::lock_guard<std::mutex> lock(map_.updateMutex());
    if (merge_) alignMapsForMerge(kf);
    kf->updateConnections();
    connected = kf->covisible();
    connected.push_back(kf.get());
    const Eigen::Isometry3d T_wk = kf->poseInverse(), T_kw_old = kf->pose();
    for (KeyFrame* k : connected) {
      const Eigen::Isometry3d T = k->pose();
      uncorrected[k] = T;
      corrected[k] = k == kf.get() ? corrected_T_cw_ : T * T_wk * corrected_T_cw_;
    }
    // Points and lines of the neighbourhood move with the first of its keyframes that sees them.
    for (KeyFrame* k : connected) {
      const Eigen::Isometry3d move = corrected[k].inverse() * uncorrected[k];
      for (const auto& p : k->validMapPoints()) {
        if (!point_corrected_by.emplace(p.get(), k).second) continue;
        p->setPosition(move * p->position());
      }
      for (const auto& l : k->validMapLines()) {
        if (!line_corrected_by.emplace(l.get(), k).second) continue;
        l->setEndpoints(move * l->start(), move * l->end());
      }
    }
    for (KeyFrame* k : connected) k->setPose(corrected[k]);
    for (const auto& [p, k] : point_corrected_by)
      if (!p->isBad()) p->updateNormalAndDepth();
    moveQueued(T_kw_old, corrected_T_cw_);
    // Loop fusion: the verified matches replace the current keyframe's duplicates, then the loop neighbourhood's
    // points are fused into every corrected keyframe.
    for (std::size_t i = 0; i < current_matches_.size(); ++i) {
      const MapPointPtr& loop_point = current_matches_[i];
      if (!loop_point || loop_point->isBad()) continue;
      if (MapPointPtr mine = kf->mapPoint(i); mine && !mine->isBad()) {
        if (mine != loop_point) mine->replaceWith(loop_point);
      } else if (!loop_point->observedBy(kf.get())) {
        kf->addMapPoint(loop_point, i);
        loop_point->addObservation(kf.get(), i);
        loop_point->updateDescriptor();
      }
    }
    for (KeyFrame* k : connected) fuse(*k, loop_points_, 4.0);
    // New links made by the fusion: the loop connections of the essential graph.
    std::set<KeyFrame*> connected_set(connected.begin(), connected.end());
    for (KeyFrame* k : connected) {
      const auto previous = k->covisible();
      k->updateConnections();
      auto& links = loop_connections[k];
      for (KeyFrame* n : k->covisible())
        if (!connected_set.count(n) && std::find(previous.begin(), previous.end(), n) == previous.end())
          links.insert(n);
    }
  }

  // Essential graph of the current keyframe's map: spanning tree, loop connections, earlier loops, strong
  // covisibility. The atlas's other maps are not concerned.
  std::vector<KeyFramePtr> kfs;
  for (const auto& f : map_.keyFrames())
    if (f->mapId() == kf->mapId()) kfs.push_back(f);
  std::map<KeyFrame*, std::size_t, KeyFrameIdLess> index;
  std::vector<Eigen::Isometry3d> T(kfs.size()), before(kfs.size());
  std::vector<char> fixed(kfs.size(), 0);
  for (std::size_t k = 0; k < kfs.size(); ++k) {
    KeyFrame* f = kfs[k].get();
    index[f] = k;
    T[k] = f->pose();  // corrected ones carry their correction already
    fixed[k] = f == match_kf_.get();
  }
  before = T;
  auto measuredPose = [&](KeyFrame* f) {
    auto it = uncorrected.find(f);
    return it != uncorrected.end() ? it->second : f->pose();
  };
  std::vector<PoseGraphEdge> edges;
  std::set<std::pair<std::size_t, std::size_t>> inserted;
  auto addEdge = [&](KeyFrame* i, KeyFrame* j, const Eigen::Isometry3d& T_iw, const Eigen::Isometry3d& T_jw) {
    auto ii = index.find(i), jj = index.find(j);
    if (ii == index.end() || jj == index.end() || i == j) return;
    const auto key = std::minmax(ii->second, jj->second);
    if (!inserted.insert(key).second) return;
    edges.push_back({ii->second, jj->second, T_iw * T_jw.inverse()});
  };
  for (const auto& [k, links] : loop_connections)
    for (KeyFrame* n : links) {
      const bool the_loop = (k == kf.get() && n == match_kf_.get());
      if (!the_loop && k->weight(n) < settings_.essential_min_weight) continue;
      addEdge(k, n, T[index.count(k) ? index[k] : 0], T[index.count(n) ? index[n] : 0]);
    }
  for (const auto& f : kfs) {
    if (KeyFrame* p = f->parent(); p && !p->isBad()) addEdge(f.get(), p, measuredPose(f.get()), measuredPose(p));
  }
  for (const auto& [ia, ib] : loop_edges_) {
    KeyFrame *fa = nullptr, *fb = nullptr;
    for (const auto& [f, k] : index) {
      if (f->id == ia) fa = f;
      if (f->id == ib) fb = f;
    }
    if (fa && fb) addEdge(fa, fb, measuredPose(fa), measuredPose(fb));
  }
  for (const auto& f : kfs)
    for (KeyFrame* n : f->covisible()) {
      if (n->isBad() || n->id >= f->id || f->weight(n) < settings_.essential_min_weight) continue;
      addEdge(f.get(), n, measuredPose(f.get()), measuredPose(n));
    }
  optimisePoseGraph(T, fixed, edges, settings_.pose_graph_iterations);

  {
    std::lock_guard<std::mutex> lock(map_.updateMutex());
    KeyFramePoses before_map;
    for (std::size_t k = 0; k < kfs.size(); ++k) before_map[kfs[k].get()] = before[k];
    const Eigen::Isometry3d T_kw_before = kf->pose();
    for (std::size_t k = 0; k < kfs.size(); ++k) kfs[k]->setPose(T[k]);
    auto moveOf = [&](KeyFrame* a) { return T[index[a]].inverse() * before_map[a]; };
    for (const auto& p : map_.mapPoints()) {
      if (p->isBad()) continue;
      auto it = point_corrected_by.find(p.get());
      KeyFrame* a =
          anchorOf(it != point_corrected_by.end() ? it->second : p->reference(), p->observations(), before_map);
      if (!a) continue;
      p->setPosition(moveOf(a) * p->position());
      p->updateNormalAndDepth();
    }
    std::map<std::uint64_t, KeyFrame*> by_id;
    for (const auto& [f, k] : index) by_id[f->id] = f;
    for (const auto& l : map_.mapLines()) {
      if (l->isBad()) continue;
      auto it = line_corrected_by.find(l.get());
      KeyFrame* preferred = it != line_corrected_by.end()
                                ? it->second
                                : (by_id.count(l->first_keyframe_id) ? by_id[l->first_keyframe_id] : nullptr);
      KeyFrame* a = anchorOf(preferred, l->observations(), before_map);
      if (!a) continue;
      const Eigen::Isometry3d move = moveOf(a);
      l->setEndpoints(move * l->start(), move * l->end());
    }
    moveQueued(T_kw_before, kf->pose());
    loop_edges_.insert(std::minmax(kf->id, match_kf_->id));
  }
  {
    std::lock_guard<std::mutex> l(stats_mutex_);
    if (merge_) {
      ++stats_.maps_merged;
      stats_.merges.push_back({kf->timestamp, match_kf_->timestamp, current_in_match_});
    } else {
      ++stats_.loops_closed;
      stats_.loops.push_back({kf->timestamp, match_kf_->timestamp, current_in_match_});
    }
  }
  spdlog::info(
      "{}: keyframe {} (t {:.2f} s) with keyframe {} (t {:.2f} s), {} keyframes corrected, {} pose-graph "
      "edges",
      merge_ ? "maps merged" : "loop closed", kf->id, kf->timestamp, match_kf_->id, match_kf_->timestamp,
      connected.size(), edges.size());
  merge_ = false;
  last_loop_kf_id_ = kf->id;
  match_kf_.reset();
  current_matches_.clear();
  loop_points_.clear();
  mapper_.resume();

  if (settings_.global_ba) gba_.start(kf->id);
}

void LoopCloser::alignMapsForMerge(const KeyFramePtr& kf) {
  const int older = std::min(kf->mapId(), match_kf_->mapId()), newer = std::max(kf->mapId(), match_kf_->mapId());
  const bool current_moves = kf->mapId() == newer;
  // X_match_map = S X_current_map: the current keyframe's pose in its own map against its pose in the match's map.
  const Eigen::Isometry3d S_cm = corrected_T_cw_.inverse() * kf->pose();
  const Eigen::Isometry3d S = current_moves ? S_cm : S_cm.inverse();  // the newer map's frame to the older one's
  std::vector<KeyFramePtr> moving;
  std::set<const KeyFrame*> moving_set;
  std::set<std::uint64_t> moving_ids;
  auto take = [&](const KeyFramePtr& k) {
    if (k->mapId() != newer || !moving_set.insert(k.get()).second) return;
    moving.push_back(k);
    moving_ids.insert(k->id);
  };
  for (const auto& k : map_.allKeyFrames()) take(k);
  for (const auto& k : mapper_.queuedKeyFrames()) take(k);  // made by tracking, not yet in the map
  for (const auto& p : map_.mapPoints())
    if (!p->isBad() && moving_set.count(p->reference())) p->setPosition(S * p->position());
  for (const auto& l : map_.mapLines())
    if (!l->isBad() && moving_ids.count(l->first_keyframe_id)) l->setEndpoints(S * l->start(), S * l->end());
  for (const auto& k : moving) {
    k->setPose(k->pose() * S.inverse());
    k->setMapId(older);
    k->setAnchor(false);  // the older map's anchor holds the merged map
  }
  for (const auto& k : moving)
    if (!k->isBad())
      for (const auto& p : k->validMapPoints()) p->updateNormalAndDepth();
  // Re-root the moved map's spanning tree at its keyframe of the match, below the other one.
  KeyFrame* b = current_moves ? kf.get() : match_kf_.get();
  KeyFrame* a = current_moves ? match_kf_.get() : kf.get();
  std::vector<KeyFrame*> path{b};
  while (KeyFrame* up = path.back()->parent()) path.push_back(up);
  for (std::size_t i = path.size() - 1; i > 0; --i) {
    KeyFrame *up = path[i], *down = path[i - 1];
    up->eraseChild(down);
    up->setParent(down);
    down->addChild(up);
  }
  b->setParent(a);
  a->addChild(b);
  corrected_T_cw_ = kf->pose();  // both maps in one frame now: the match leaves no correction for the keyframe
  spdlog::debug("merge: map {} moved into map {} ({} keyframes, {:.3f} m, {:.2f} deg)", newer, older, moving.size(),
                S.translation().norm(), Eigen::AngleAxisd(S.rotation()).angle() * 180 / M_PI);
}

}  // namespace ilslam
