#include "map/map.hpp"

#include <set>
#include <stdexcept>
#include <string>

namespace ilslam {

void Map::addKeyFrame(const KeyFramePtr& kf) {
  std::lock_guard<std::mutex> l(mutex_);
  if (all_keyframes_.count(kf->id))  // one owner of the insertion (local mapping): a second one is a logic error
    throw std::logic_error("Map::addKeyFrame: keyframe " + std::to_string(kf->id) + " is already in the map");
  keyframes_[kf->id] = kf;
  all_keyframes_[kf->id] = kf;
}
void Map::addMapPoint(const MapPointPtr& p) {
  std::lock_guard<std::mutex> l(mutex_);
  points_.insert(p);
}
void Map::eraseMapPoint(const MapPointPtr& p) {
  std::lock_guard<std::mutex> l(mutex_);
  points_.erase(p);
}
void Map::eraseKeyFrame(const KeyFramePtr& kf) {
  std::lock_guard<std::mutex> l(mutex_);
  keyframes_.erase(kf->id);
}
std::vector<KeyFramePtr> Map::keyFrames() const {
  std::lock_guard<std::mutex> l(mutex_);
  std::vector<KeyFramePtr> v;
  for (auto& [id, kf] : keyframes_) v.push_back(kf);
  return v;
}
std::vector<KeyFramePtr> Map::allKeyFrames() const {
  std::lock_guard<std::mutex> l(mutex_);
  std::vector<KeyFramePtr> v;
  for (auto& [id, kf] : all_keyframes_) v.push_back(kf);
  return v;
}
std::vector<MapPointPtr> Map::mapPoints() const {
  std::lock_guard<std::mutex> l(mutex_);
  std::vector<MapPointPtr> v(points_.begin(), points_.end());
  std::sort(v.begin(), v.end(), [](const MapPointPtr& a, const MapPointPtr& b) { return a->id < b->id; });
  return v;
}
std::size_t Map::keyFrameCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  return keyframes_.size();
}
std::size_t Map::atlasMapCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  std::set<int> ids;
  for (const auto& [id, kf] : keyframes_) ids.insert(kf->mapId());
  return ids.size();
}
std::size_t Map::mapPointCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  return points_.size();
}
void Map::addMapLine(const MapLinePtr& l) {
  std::lock_guard<std::mutex> g(mutex_);
  lines_[l->id] = l;
}
void Map::eraseMapLine(const MapLinePtr& l) {
  std::lock_guard<std::mutex> g(mutex_);
  lines_.erase(l->id);
}
std::vector<MapLinePtr> Map::mapLines() const {
  std::lock_guard<std::mutex> g(mutex_);
  std::vector<MapLinePtr> v;
  for (auto& [id, l] : lines_) v.push_back(l);
  return v;
}
std::size_t Map::mapLineCount() const {
  std::lock_guard<std::mutex> g(mutex_);
  return lines_.size();
}
KeyFramePtr Map::find(const KeyFrame* kf) const {
  std::lock_guard<std::mutex> l(mutex_);
  auto it = all_keyframes_.find(kf->id);
  return it == all_keyframes_.end() ? nullptr : it->second;
}
void Map::clear() {
  std::lock_guard<std::mutex> l(mutex_);
  keyframes_.clear();
  all_keyframes_.clear();
  points_.clear();
  lines_.clear();
  next_line_id_ = 0;
  next_kf_id_ = 0;
  next_point_id_ = 0;
  next_map_id_ = 1;
}

void Map::reserveIds(std::uint64_t keyframe, std::uint64_t point, std::uint64_t line, int map) {
  auto raise = [](auto& counter, auto value) {
    auto current = counter.load();
    while (current < value && !counter.compare_exchange_weak(current, value)) {}
  };
  raise(next_kf_id_, keyframe);
  raise(next_point_id_, point);
  raise(next_line_id_, line);
  raise(next_map_id_, map);
}

}  // namespace ilslam
