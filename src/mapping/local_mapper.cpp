#include "mapping/local_mapper.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <set>

#include "loop/keyframe_database.hpp"
#include "match/line_matcher.hpp"
#include "match/matcher.hpp"
#include "optimize/bundle_adjustment.hpp"

namespace ilslam {

LocalMapper::LocalMapper(Map& map, const MappingSettings& settings, bool threaded) : map_(map), settings_(settings) {
  if (threaded) thread_ = std::thread([this] { run(); });
}

LocalMapper::~LocalMapper() { shutdown(); }

void LocalMapper::insertKeyFrame(const KeyFramePtr& kf) {
  {
    std::lock_guard<std::mutex> l(queue_mutex_);
    queue_.push_back(kf);
    idle_ = false;
    // Under the queue lock: the thread resets the flag when it takes a keyframe, under the same lock, so an abort
    // meant for the running BA never reaches the BA of this keyframe.
    if (!settings_.complete_each_keyframe) abort_ba_ = true;
  }
  cv_.notify_one();
}

void LocalMapper::requestCull(const MapPointPtr& p) {
  std::lock_guard<std::mutex> l(queue_mutex_);
  cull_requests_.push_back(p);
}

void LocalMapper::waitUntilQueuedAtMost(std::size_t n) {
  if (!thread_.joinable()) return;
  std::unique_lock<std::mutex> l(queue_mutex_);
  queue_drained_.wait(l, [&] { return queue_.size() <= n || stop_; });
}

void LocalMapper::cullRequestedPoints() {
  std::vector<MapPointPtr> requests;
  {
    std::lock_guard<std::mutex> l(queue_mutex_);
    requests.swap(cull_requests_);
  }
  std::size_t culled = 0;
  for (const auto& p : requests) {
    if (p->isBad()) continue;
    p->setBad();
    map_.eraseMapPoint(p);
    ++culled;
  }
  std::lock_guard<std::mutex> l(stats_mutex_);
  stats_.points_culled_dynamic += culled;
}

std::vector<KeyFramePtr> LocalMapper::queuedKeyFrames() const {
  std::lock_guard<std::mutex> l(queue_mutex_);
  return {queue_.begin(), queue_.end()};
}

std::size_t LocalMapper::queued() const {
  std::lock_guard<std::mutex> l(queue_mutex_);
  return queue_.size();
}

MappingStats LocalMapper::stats() const {
  std::lock_guard<std::mutex> l(stats_mutex_);
  return stats_;
}

void LocalMapper::processQueued() {
  while (true) {
    KeyFramePtr kf;
    {
      std::lock_guard<std::mutex> l(queue_mutex_);
      if (queue_.empty()) break;
      kf = queue_.front();
      queue_.pop_front();
      abort_ba_ = false;
    }
    process(kf);
  }
  idle_ = true;
}

void LocalMapper::pause() {
  if (!thread_.joinable()) return;
  std::unique_lock<std::mutex> l(queue_mutex_);
  ++pause_requests_;
  abort_ba_ = true;
  cv_.notify_all();
  paused_cv_.wait(l, [&] { return paused_ || stop_; });
}

void LocalMapper::resume() {
  {
    std::lock_guard<std::mutex> l(queue_mutex_);
    if (pause_requests_ > 0) --pause_requests_;
  }
  cv_.notify_all();
}

void LocalMapper::run() {
  while (true) {
    KeyFramePtr kf;
    {
      std::unique_lock<std::mutex> l(queue_mutex_);
      if (pause_requests_ > 0 && !stop_) {
        paused_ = true;
        paused_cv_.notify_all();
        cv_.wait(l, [&] { return pause_requests_ == 0 || stop_; });
        paused_ = false;
      }
      cv_.wait(l, [&] { return stop_ || pause_requests_ > 0 || !queue_.empty(); });
      if (pause_requests_ > 0 && !stop_) continue;
      if (queue_.empty()) {
        if (stop_) return;
        continue;
      }
      kf = queue_.front();
      queue_.pop_front();
      abort_ba_ = false;
    }
    queue_drained_.notify_all();
    process(kf);
    std::lock_guard<std::mutex> l(queue_mutex_);
    if (queue_.empty()) idle_ = true;
  }
}

void LocalMapper::shutdown() {
  if (thread_.joinable()) {
    {
      std::lock_guard<std::mutex> l(queue_mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    queue_drained_.notify_all();
    paused_cv_.notify_all();
    thread_.join();
  } else {
    processQueued();
  }
}

void LocalMapper::process(const KeyFramePtr& kf) {
  kf->setNotErase(true);
  // Link the points matched by tracking; the ones the keyframe created itself are "recent" and watched.
  const auto points = kf->mapPoints();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPointPtr& p = points[i];
    if (!p || p->isBad()) continue;
    if (!p->observedBy(kf.get())) {
      p->addObservation(kf.get(), i);
      p->updateNormalAndDepth();
      p->updateDescriptor();
    } else if (p->first_keyframe_id == kf->id) {
      recent_points_.push_back(p);
    }
  }
  kf->updateConnections();
  map_.addKeyFrame(kf);  // the one place a keyframe enters the map
  if (keyframe_database_) keyframe_database_->add(kf);
  if (!kf->lines.empty()) {
    ++line_keyframes_;
    const auto lines = kf->mapLines();
    std::size_t created = 0;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const MapLinePtr& l = lines[i];
      if (!l || l->isBad()) continue;
      if (!l->observedBy(kf.get())) l->addObservation(kf.get(), i);
      else if (l->first_keyframe_id == kf->id) recent_lines_.emplace_back(l, line_keyframes_), ++created;
    }
    std::lock_guard<std::mutex> g(stats_mutex_);
    stats_.lines_created += created;
  }

  cullRequestedPoints();
  cullRecentPoints(kf);
  if (!kf->lines.empty()) cullRecentLines(kf);
  createNewPoints(kf);
  if (!kf->lines.empty()) searchLinesByProjection(kf);
  if (!skipForWaitingKeyFrame()) fuseWithNeighbours(kf);
  if (!skipForWaitingKeyFrame() && map_.keyFrameCount() > 2) {
    const BundleResult r = runBundleAdjustment(
        buildLocalWindow(kf.get(), settings_.ba_window, true, settings_.line_optimisation), map_, &abort_ba_);
    std::lock_guard<std::mutex> l(stats_mutex_);
    ++stats_.ba_runs;
    stats_.ba_aborted += r.aborted;
  }
  if (!skipForWaitingKeyFrame()) cullKeyFrames(kf);
  kf->setNotErase(false);
  {
    std::lock_guard<std::mutex> l(stats_mutex_);
    ++stats_.keyframes_processed;
  }
  if (processed_sink_ && !kf->isBad()) processed_sink_(kf);
}

bool LocalMapper::shouldCullRecentPoint(const MapPoint& p, std::uint64_t current_kf_id, int min_observations) {
  if (p.isBad()) return true;
  if (p.foundRatio() < 0.25) return true;  // predicted visible often, matched rarely
  return current_kf_id >= p.first_keyframe_id + 2 && p.observationCount() <= min_observations;
}

void LocalMapper::cullRecentPoints(const KeyFramePtr& kf) {
  std::size_t culled = 0;
  for (auto it = recent_points_.begin(); it != recent_points_.end();) {
    const MapPointPtr& p = *it;
    if (shouldCullRecentPoint(*p, kf->id, 3)) {
      if (!p->isBad()) p->setBad();
      map_.eraseMapPoint(p);
      ++culled;
      it = recent_points_.erase(it);
    } else if (kf->id >= p->first_keyframe_id + 3) {
      it = recent_points_.erase(it);  // survived its probation
    } else {
      ++it;
    }
  }
  std::lock_guard<std::mutex> l(stats_mutex_);
  stats_.points_culled += culled;
}

void LocalMapper::cullRecentLines(const KeyFramePtr&) {
  std::size_t culled = 0;
  for (auto it = recent_lines_.begin(); it != recent_lines_.end();) {
    const auto& [l, created_at] = *it;
    const bool rare =
        l->isBad() || l->foundRatio() < 0.25 || (line_keyframes_ >= created_at + 3 && l->observationCount() < 2);
    if (rare) {
      if (!l->isBad()) l->setBad();
      map_.eraseMapLine(l);
      ++culled;
      it = recent_lines_.erase(it);
    } else if (line_keyframes_ >= created_at + 3) {
      it = recent_lines_.erase(it);  // survived its probation
    } else {
      ++it;
    }
  }
  std::lock_guard<std::mutex> g(stats_mutex_);
  stats_.lines_culled += culled;
}

void LocalMapper::searchLinesByProjection(const KeyFramePtr& kf) {
  std::vector<MapLinePtr> candidates;
  std::set<MapLine*> seen;
  for (const auto& l : kf->validMapLines()) seen.insert(l.get());
  for (KeyFrame* n : kf->bestCovisible(settings_.triangulation_neighbours))
    for (const auto& l : n->validMapLines())
      if (seen.insert(l.get()).second) candidates.push_back(l);
  if (candidates.empty()) return;
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a->id < b->id; });
  const auto own = kf->mapLines();
  std::vector<char> taken(own.size(), 0);
  // Lines this keyframe created itself may duplicate an older map line: those are searched too.
  auto fresh = [&](const MapLinePtr& l) { return l && l->first_keyframe_id == kf->id && l->observationCount() == 1; };
  for (std::size_t i = 0; i < own.size(); ++i) taken[i] = own[i] && !own[i]->isBad() && !fresh(own[i]);
  const auto match = matchLinesByProjection(kf->lines, taken, kf->pose(), *kf->sensor, candidates, settings_.lines,
                                            settings_.lines.window_px);
  std::size_t added = 0;
  for (std::size_t i = 0; i < match.size(); ++i) {
    if (match[i] < 0) continue;
    const MapLinePtr& l = candidates[match[i]];
    if (fresh(own[i])) {  // the older line replaces the duplicate
      own[i]->setBad();
      map_.eraseMapLine(own[i]);
    }
    l->addObservation(kf.get(), i);
    kf->addMapLine(l, i);
    ++added;
  }
  std::lock_guard<std::mutex> g(stats_mutex_);
  stats_.line_matches_added += added;
}

void LocalMapper::createNewPoints(const KeyFramePtr& kf) {
  const SensorModel& s = *kf->sensor;
  const Eigen::Isometry3d T1 = kf->pose();
  const Eigen::Vector3d c1 = T1.inverse().translation();
  std::size_t created = 0;
  for (KeyFrame* nb : kf->bestCovisible(settings_.triangulation_neighbours)) {
    if (skipForWaitingKeyFrame()) break;
    if (nb->isBad()) continue;
    const Eigen::Isometry3d T2 = nb->pose();
    const Eigen::Vector3d c2 = T2.inverse().translation();
    // Keyframes nearer than the virtual stereo baseline (ORB-SLAM2's mb): depth already gave the close points, and
    // the far ones' rays are too nearly parallel to triangulate (a keyframe per frame, a far wall beyond range).
    if ((c2 - c1).norm() < s.bf / s.camera.fx) continue;
    for (auto [i, j] : matchForTriangulation(*kf, *nb)) {
      const cv::KeyPoint &k1 = kf->keys[i], &k2 = nb->keys[j];
      const Eigen::Vector3d r1 = T1.linear().transpose() * s.camera.backProject(k1.pt.x, k1.pt.y, 1.0).normalized();
      const Eigen::Vector3d r2 = T2.linear().transpose() * s.camera.backProject(k2.pt.x, k2.pt.y, 1.0).normalized();
      const double parallax = r1.dot(r2);
      Eigen::Vector3d x;
      if (parallax < 0.9998 && parallax > 0) {
        // Linear triangulation (DLT) from the two projections.
        Eigen::Matrix<double, 3, 4> P1 = T1.matrix().topRows<3>(), P2 = T2.matrix().topRows<3>();
        const Eigen::Vector2d n1((k1.pt.x - s.camera.cx) / s.camera.fx, (k1.pt.y - s.camera.cy) / s.camera.fy);
        const Eigen::Vector2d n2((k2.pt.x - s.camera.cx) / s.camera.fx, (k2.pt.y - s.camera.cy) / s.camera.fy);
        Eigen::Matrix4d A;
        A.row(0) = n1.x() * P1.row(2) - P1.row(0);
        A.row(1) = n1.y() * P1.row(2) - P1.row(1);
        A.row(2) = n2.x() * P2.row(2) - P2.row(0);
        A.row(3) = n2.y() * P2.row(2) - P2.row(1);
        Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
        const Eigen::Vector4d h = svd.matrixV().col(3);
        if (std::abs(h[3]) < 1e-12) continue;
        x = h.head<3>() / h[3];
      } else if (kf->depth[i] > 0) {
        x = T1.inverse() * s.camera.backProject(k1.pt.x, k1.pt.y, kf->depth[i]);
      } else {
        continue;
      }
      // In front of both cameras, consistent reprojection in both, consistent scale.
      const Eigen::Vector3d p1 = T1 * x, p2 = T2 * x;
      if (p1.z() <= 0 || p2.z() <= 0) continue;
      // A keypoint without depth triangulated this near is, almost always, a mismatch along the epipolar line (rays
      // from keyframes a few centimetres apart that cross just in front of them), and such a point moves a
      // centimetre of translation into pixels tens of times more than the room behind it: a few of them hold the
      // camera still while it moves, and the points triangulated next inherit that (docs/generalisation.md).
      const bool measured = kf->depth[i] > 0 || nb->depth[j] > 0;
      if (!measured && std::min(p1.z(), p2.z()) < settings_.min_triangulated_depth_m) continue;
      auto reprojOk = [&](const Eigen::Vector3d& pc, const cv::KeyPoint& kp, float ur) {
        const double u = s.camera.fx * pc.x() / pc.z() + s.camera.cx, v = s.camera.fy * pc.y() / pc.z() + s.camera.cy;
        double e2 = (u - kp.pt.x) * (u - kp.pt.x) + (v - kp.pt.y) * (v - kp.pt.y);
        if (ur >= 0) {
          const double du = u - s.bf / pc.z() - ur;
          return (e2 + du * du) * s.inv_sigma2[kp.octave] < 7.8;
        }
        return e2 * s.inv_sigma2[kp.octave] < 5.991;
      };
      if (!reprojOk(p1, k1, kf->u_right[i]) || !reprojOk(p2, k2, nb->u_right[j])) continue;
      const double d1 = (x - c1).norm(), d2 = (x - c2).norm();
      const double ratio_dist = d2 / d1, ratio_octave = s.scales[k1.octave] / s.scales[k2.octave];
      if (ratio_dist * 1.8 < ratio_octave || ratio_dist > ratio_octave * 1.8) continue;
      auto p = std::make_shared<MapPoint>(map_.nextMapPointId(), x, kf.get());
      p->setColour(kf->colourAt(i));
      p->addObservation(kf.get(), i);
      p->addObservation(nb, j);
      kf->addMapPoint(p, i);
      nb->addMapPoint(p, j);
      p->updateDescriptor();
      p->updateNormalAndDepth();
      map_.addMapPoint(p);
      recent_points_.push_back(p);
      ++created;
    }
  }
  std::lock_guard<std::mutex> l(stats_mutex_);
  stats_.points_created += created;
}

void LocalMapper::fuseWithNeighbours(const KeyFramePtr& kf) {
  // Neighbours and their best neighbours.
  std::vector<KeyFrame*> targets;
  std::set<KeyFrame*> seen{kf.get()};
  for (KeyFrame* n : kf->bestCovisible(10)) {
    if (n->isBad() || !seen.insert(n).second) continue;
    targets.push_back(n);
    for (KeyFrame* n2 : n->bestCovisible(5))
      if (!n2->isBad() && seen.insert(n2).second) targets.push_back(n2);
  }
  std::size_t fused = 0;
  const auto own = kf->validMapPoints();
  for (KeyFrame* t : targets) fused += fuse(*t, own, 3.0);
  std::vector<MapPointPtr> theirs;
  std::set<MapPoint*> unique;
  for (KeyFrame* t : targets)
    for (const auto& p : t->validMapPoints())
      if (unique.insert(p.get()).second) theirs.push_back(p);
  fused += fuse(*kf, theirs, 3.0);
  for (const auto& p : kf->validMapPoints()) {
    p->updateDescriptor();
    p->updateNormalAndDepth();
  }
  kf->updateConnections();
  std::lock_guard<std::mutex> l(stats_mutex_);
  stats_.points_fused += fused;
}

void LocalMapper::cullKeyFrames(const KeyFramePtr& kf) {
  // A keyframe is redundant when 90 % of its close points are seen at the same or a finer scale by at least 3
  // other keyframes.
  std::size_t culled = 0;
  for (KeyFrame* k : kf->covisible()) {
    if (k->isAnchor() || k->isBad()) continue;
    const auto points = k->mapPoints();
    int total = 0, redundant = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const MapPointPtr& p = points[i];
      if (!p || p->isBad()) continue;
      if (k->depth[i] <= 0 || k->depth[i] > k->sensor->depth_threshold) continue;
      ++total;
      if (p->observationCount() <= 3) continue;
      const int level = k->keys[i].octave;
      int others = 0;
      for (const auto& [o, idx] : p->observations()) {
        if (o == k) continue;
        if (o->keys[idx].octave <= level + 1 && ++others >= 3) break;
      }
      if (others >= 3) ++redundant;
    }
    if (total > 0 && redundant > settings_.redundancy * total) {
      // Culling rewires the spanning tree and the covisibility graph that tracking walks.
      std::lock_guard<std::mutex> map_lock(map_.updateMutex());
      k->setBad();
      if (k->isBad()) {
        if (auto ptr = map_.find(k)) map_.eraseKeyFrame(ptr);
        if (keyframe_database_) keyframe_database_->erase(k);
        ++culled;
      }
    }
  }
  std::lock_guard<std::mutex> l(stats_mutex_);
  stats_.keyframes_culled += culled;
}

}  // namespace ilslam
