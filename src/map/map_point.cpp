#include "map/map_point.hpp"

#include <algorithm>
#include <climits>

#include "feature/orb_extractor.hpp"
#include "map/keyframe.hpp"

namespace ilslam {

bool KeyFrameIdLess::operator()(const KeyFrame* a, const KeyFrame* b) const { return a->id < b->id; }

MapPoint::MapPoint(std::uint64_t id_, const Eigen::Vector3d& p, KeyFrame* reference)
    : id(id_), first_keyframe_id(reference ? reference->id : 0), position_(p), reference_(reference) {}

MapPoint::MapPoint(std::uint64_t id_, std::uint64_t first_kf, const Eigen::Vector3d& p, KeyFrame* reference)
    : id(id_), first_keyframe_id(first_kf), position_(p), reference_(reference) {}

Eigen::Vector3d MapPoint::position() const {
  std::lock_guard<std::mutex> l(mutex_);
  return position_;
}

void MapPoint::setPosition(const Eigen::Vector3d& p) {
  std::lock_guard<std::mutex> l(mutex_);
  position_ = p;
}

void MapPoint::addObservation(KeyFrame* kf, std::size_t index) {
  std::lock_guard<std::mutex> l(mutex_);
  if (observations_.count(kf)) return;
  observations_[kf] = index;
  observation_count_ += kf->u_right[index] >= 0 ? 2 : 1;
}

void MapPoint::eraseObservation(KeyFrame* kf) {
  bool now_bad = false;
  {
    std::lock_guard<std::mutex> l(mutex_);
    auto it = observations_.find(kf);
    if (it == observations_.end()) return;
    observation_count_ -= kf->u_right[it->second] >= 0 ? 2 : 1;
    observations_.erase(it);
    if (reference_ == kf) reference_ = observations_.empty() ? nullptr : observations_.begin()->first;
    now_bad = observation_count_ <= 2;
  }
  if (now_bad) setBad();
}

Observations MapPoint::observations() const {
  std::lock_guard<std::mutex> l(mutex_);
  return observations_;
}

int MapPoint::observationCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  return observation_count_;
}

bool MapPoint::observedBy(const KeyFrame* kf) const {
  std::lock_guard<std::mutex> l(mutex_);
  return observations_.count(const_cast<KeyFrame*>(kf)) > 0;
}

int MapPoint::indexIn(const KeyFrame* kf) const {
  std::lock_guard<std::mutex> l(mutex_);
  auto it = observations_.find(const_cast<KeyFrame*>(kf));
  return it == observations_.end() ? -1 : static_cast<int>(it->second);
}

void MapPoint::updateDescriptor() {
  std::vector<cv::Mat> descs;
  for (const auto& [kf, idx] : observations())
    if (!kf->isBad()) descs.push_back(kf->descriptors.row(static_cast<int>(idx)));
  if (descs.empty()) return;
  // The descriptor closest (median distance) to all the others.
  const std::size_t n = descs.size();
  std::vector<std::vector<int>> d(n, std::vector<int>(n, 0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) d[i][j] = d[j][i] = descriptorDistance(descs[i].ptr(), descs[j].ptr());
  int best = INT_MAX;
  std::size_t best_i = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<int> row = d[i];
    std::nth_element(row.begin(), row.begin() + (n - 1) / 2, row.end());
    if (row[(n - 1) / 2] < best) best = row[(n - 1) / 2], best_i = i;
  }
  std::lock_guard<std::mutex> l(mutex_);
  descriptor_ = descs[best_i].clone();
}

void MapPoint::updateNormalAndDepth() {
  Observations obs;
  KeyFrame* ref;
  Eigen::Vector3d p;
  {
    std::lock_guard<std::mutex> l(mutex_);
    if (bad_ || observations_.empty()) return;
    obs = observations_;
    ref = reference_ ? reference_ : observations_.begin()->first;
    p = position_;
  }
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  int count = 0;
  for (const auto& [kf, idx] : obs) {
    n += (p - kf->cameraCentre()).normalized();
    ++count;
  }
  const double dist = (p - ref->cameraCentre()).norm();
  const int level = ref->keys[obs.count(ref) ? obs[ref] : obs.begin()->second].octave;
  const double level_scale = ref->sensor->scales[level];
  const double max_scale = ref->sensor->scales.back();
  std::lock_guard<std::mutex> l(mutex_);
  max_distance_ = dist * level_scale;
  min_distance_ = max_distance_ / max_scale;
  normal_ = n / count;
}

std::shared_ptr<MapPoint> MapPoint::farPoint(const Eigen::Vector3d& position, const cv::Mat& descriptor) {
  auto p = std::make_shared<MapPoint>(0, position, nullptr);
  p->descriptor_ = descriptor.clone();
  p->far_ = true;
  return p;
}

cv::Mat MapPoint::descriptor() const {
  std::lock_guard<std::mutex> l(mutex_);
  return descriptor_;
}

Eigen::Vector3d MapPoint::normal() const {
  std::lock_guard<std::mutex> l(mutex_);
  return normal_;
}

double MapPoint::minDistance() const {
  std::lock_guard<std::mutex> l(mutex_);
  return 0.8 * min_distance_;
}

double MapPoint::maxDistance() const {
  std::lock_guard<std::mutex> l(mutex_);
  return 1.2 * max_distance_;
}

void MapPoint::increaseVisible(int n) {
  std::lock_guard<std::mutex> l(mutex_);
  visible_ += n;
}

void MapPoint::increaseFound(int n) {
  std::lock_guard<std::mutex> l(mutex_);
  found_ += n;
}

double MapPoint::foundRatio() const {
  std::lock_guard<std::mutex> l(mutex_);
  return static_cast<double>(found_) / visible_;
}

void MapPoint::increaseDynamic() {
  std::lock_guard<std::mutex> l(mutex_);
  ++dynamic_;
}

int MapPoint::dynamicCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  return dynamic_;
}

int MapPoint::foundCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  return found_;
}

int MapPoint::visibleCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  return visible_;
}

void MapPoint::restoreCounts(int visible, int found, int dynamic) {
  std::lock_guard<std::mutex> l(mutex_);
  visible_ = visible, found_ = found, dynamic_ = dynamic;
}

bool MapPoint::isBad() const {
  std::lock_guard<std::mutex> l(mutex_);
  return bad_;
}

void MapPoint::setBad() {
  Observations obs;
  {
    std::lock_guard<std::mutex> l(mutex_);
    if (bad_) return;
    bad_ = true;
    obs.swap(observations_);
    observation_count_ = 0;
  }
  for (const auto& [kf, idx] : obs) kf->eraseMapPoint(idx);
}

void MapPoint::replaceWith(const std::shared_ptr<MapPoint>& other) {
  if (!other || other.get() == this) return;
  Observations obs;
  int visible, found;
  {
    std::lock_guard<std::mutex> l(mutex_);
    obs.swap(observations_);
    bad_ = true;
    replaced_by_ = other;
    visible = visible_;
    found = found_;
  }
  for (const auto& [kf, idx] : obs) {
    if (!other->observedBy(kf)) {
      kf->replaceMapPoint(idx, other);
      other->addObservation(kf, idx);
    } else {
      kf->eraseMapPoint(idx);
    }
  }
  other->increaseFound(found);
  other->increaseVisible(visible);
  other->updateDescriptor();
}

std::shared_ptr<MapPoint> MapPoint::replacement() const {
  std::lock_guard<std::mutex> l(mutex_);
  return replaced_by_;
}

}  // namespace ilslam
