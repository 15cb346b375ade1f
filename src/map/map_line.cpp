#include "map/map_line.hpp"

#include "map/keyframe.hpp"

namespace ilslam {

MapLine::MapLine(std::uint64_t id_, const Eigen::Vector3d& s, const Eigen::Vector3d& e, std::uint64_t first_kf,
                 float response)
    : id(id_), first_keyframe_id(first_kf), start_(s), end_(e), response_(response) {}

Eigen::Vector3d MapLine::start() const {
  std::lock_guard<std::mutex> l(mutex_);
  return start_;
}
Eigen::Vector3d MapLine::end() const {
  std::lock_guard<std::mutex> l(mutex_);
  return end_;
}
void MapLine::setEndpoints(const Eigen::Vector3d& s, const Eigen::Vector3d& e) {
  std::lock_guard<std::mutex> l(mutex_);
  start_ = s;
  end_ = e;
}
float MapLine::response() const {
  std::lock_guard<std::mutex> l(mutex_);
  return response_;
}

void MapLine::addObservation(KeyFrame* kf, std::size_t index) {
  std::lock_guard<std::mutex> l(mutex_);
  observations_[kf] = index;
}

void MapLine::eraseObservation(KeyFrame* kf) {
  bool now_bad = false;
  {
    std::lock_guard<std::mutex> l(mutex_);
    observations_.erase(kf);
    now_bad = observations_.empty();
  }
  if (now_bad) setBad();
}

Observations MapLine::observations() const {
  std::lock_guard<std::mutex> l(mutex_);
  return observations_;
}
int MapLine::observationCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  return static_cast<int>(observations_.size());
}
bool MapLine::observedBy(const KeyFrame* kf) const {
  std::lock_guard<std::mutex> l(mutex_);
  return observations_.count(const_cast<KeyFrame*>(kf)) > 0;
}

void MapLine::increaseVisible(int n) {
  std::lock_guard<std::mutex> l(mutex_);
  visible_ += n;
}
void MapLine::increaseFound(int n) {
  std::lock_guard<std::mutex> l(mutex_);
  found_ += n;
}
double MapLine::foundRatio() const {
  std::lock_guard<std::mutex> l(mutex_);
  return static_cast<double>(found_) / visible_;
}
int MapLine::visibleCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  return visible_;
}
int MapLine::foundCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  return found_;
}
void MapLine::restoreCounts(int visible, int found) {
  std::lock_guard<std::mutex> l(mutex_);
  visible_ = visible, found_ = found;
}

bool MapLine::isBad() const {
  std::lock_guard<std::mutex> l(mutex_);
  return bad_;
}

void MapLine::setBad() {
  Observations obs;
  {
    std::lock_guard<std::mutex> l(mutex_);
    if (bad_) return;
    bad_ = true;
    obs.swap(observations_);
  }
  for (const auto& [kf, idx] : obs) kf->eraseMapLine(idx);
}

}  // namespace ilslam
