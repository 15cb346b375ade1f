#include "map/keyframe.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace ilslam {

namespace {
// Nearest-neighbour depth (averaging across an object's edge would make points in mid-air), area-averaged colour,
// and a mask pixel set where any pixel of its block is dynamic (a dense cloud must not keep bits of people).
float dynamicFraction(const Frame& f) {
  const std::size_t all = f.keys.size() + static_cast<std::size_t>(std::max(0, f.excluded));
  double share = all > 0 ? double(f.excluded) / double(all) : 0.0;
  if (!f.dynamic_mask.empty() && f.dynamic_mask.type() == CV_8U)
    share = std::max(share, double(cv::countNonZero(f.dynamic_mask)) / double(f.dynamic_mask.total()));
  return static_cast<float>(share);
}

KeyFrame::Images keptImages(const Frame& f) {
  KeyFrame::Images im;
  if (f.keyframe_image_step <= 0 || f.colour_image.empty() || f.depth_image.empty()) return im;
  im.step = f.keyframe_image_step;
  const cv::Size size(f.colour_image.cols / im.step, f.colour_image.rows / im.step);
  cv::resize(f.colour_image, im.bgr, size, 0, 0, cv::INTER_AREA);
  cv::resize(f.depth_image, im.depth, size, 0, 0, cv::INTER_NEAREST);
  if (!f.dynamic_mask.empty()) {
    cv::Mat dilated;
    cv::dilate(f.dynamic_mask, dilated, cv::Mat::ones(im.step, im.step, CV_8U));
    cv::resize(dilated, im.mask, size, 0, 0, cv::INTER_NEAREST);
  }
  return im;
}
}  // namespace

KeyFrame::KeyFrame(std::uint64_t id_, const Frame& f)
    : id(id_),
      frame_id(f.id),
      timestamp(f.timestamp),
      sensor(f.sensor),
      keys(f.keys),
      descriptors(f.descriptors.clone()),
      depth(f.depth),
      u_right(f.u_right),
      mode(f.mode),
      lines(f.lines),
      colours(f.colours),
      images(keptImages(f)),
      bow(f.bow),
      bow_features(f.bow_features),
      dynamic_fraction(dynamicFraction(f)),
      T_cw_(f.T_cw),
      points_(f.keys.size()),
      map_lines_(f.lines.size()) {
  grid_.build(keys, *sensor);
  anchor_ = id == 0;
}

KeyFrame::KeyFrame(KeyFrameData d)
    : id(d.id),
      frame_id(d.frame_id),
      timestamp(d.timestamp),
      sensor(d.sensor),
      keys(std::move(d.keys)),
      descriptors(d.descriptors),
      depth(std::move(d.depth)),
      u_right(std::move(d.u_right)),
      mode(d.mode),
      lines(std::move(d.lines)),
      colours(std::move(d.colours)),
      images(),
      bow(std::move(d.bow)),
      bow_features(std::move(d.bow_features)),
      dynamic_fraction(d.dynamic_fraction),
      T_cw_(d.T_cw),
      points_(keys.size()),
      map_lines_(lines.size()),
      bad_(d.bad),
      T_cp_(d.T_cp) {
  const std::size_t n = keys.size();
  if (!sensor || depth.size() != n || u_right.size() != n || (!colours.empty() && colours.size() != n) ||
      (n > 0 && (descriptors.rows != static_cast<int>(n) || descriptors.cols != 32 || descriptors.type() != CV_8U)))
    throw std::invalid_argument("KeyFrame " + std::to_string(id) + ": inconsistent keyframe data");
  grid_.build(keys, *sensor);
  map_id_ = d.map_id;
  anchor_ = d.anchor;
}

Eigen::Isometry3d KeyFrame::pose() const {
  std::lock_guard<std::mutex> l(pose_mutex_);
  return T_cw_;
}
Eigen::Isometry3d KeyFrame::poseInverse() const { return pose().inverse(); }
Eigen::Vector3d KeyFrame::cameraCentre() const { return poseInverse().translation(); }
void KeyFrame::setPose(const Eigen::Isometry3d& T) {
  std::lock_guard<std::mutex> l(pose_mutex_);
  T_cw_ = T;
}

void KeyFrame::addMapPoint(const MapPointPtr& p, std::size_t i) {
  std::lock_guard<std::mutex> l(points_mutex_);
  points_[i] = p;
}
void KeyFrame::eraseMapPoint(std::size_t i) {
  std::lock_guard<std::mutex> l(points_mutex_);
  if (i < points_.size()) points_[i] = nullptr;
}
void KeyFrame::replaceMapPoint(std::size_t i, const MapPointPtr& p) { addMapPoint(p, i); }
MapPointPtr KeyFrame::mapPoint(std::size_t i) const {
  std::lock_guard<std::mutex> l(points_mutex_);
  return points_[i];
}
std::vector<MapPointPtr> KeyFrame::mapPoints() const {
  std::lock_guard<std::mutex> l(points_mutex_);
  return points_;
}
std::vector<MapPointPtr> KeyFrame::validMapPoints() const {
  std::vector<MapPointPtr> out;
  for (auto& p : mapPoints())
    if (p && !p->isBad()) out.push_back(p);
  return out;
}
int KeyFrame::trackedMapPoints(int min_obs) const {
  int n = 0;
  for (auto& p : mapPoints())
    if (p && !p->isBad() && p->observationCount() >= min_obs) ++n;
  return n;
}

void KeyFrame::addMapLine(const MapLinePtr& l, std::size_t i) {
  std::lock_guard<std::mutex> g(points_mutex_);
  if (i < map_lines_.size()) map_lines_[i] = l;
}
void KeyFrame::eraseMapLine(std::size_t i) {
  std::lock_guard<std::mutex> g(points_mutex_);
  if (i < map_lines_.size()) map_lines_[i] = nullptr;
}
MapLinePtr KeyFrame::mapLine(std::size_t i) const {
  std::lock_guard<std::mutex> g(points_mutex_);
  return i < map_lines_.size() ? map_lines_[i] : nullptr;
}
std::vector<MapLinePtr> KeyFrame::mapLines() const {
  std::lock_guard<std::mutex> g(points_mutex_);
  return map_lines_;
}
std::vector<MapLinePtr> KeyFrame::validMapLines() const {
  std::vector<MapLinePtr> out;
  for (auto& l : mapLines())
    if (l && !l->isBad()) out.push_back(l);
  return out;
}

void KeyFrame::addConnection(KeyFrame* other, int w) {
  {
    std::lock_guard<std::mutex> l(graph_mutex_);
    connections_[other] = w;
  }
  sortConnections();
}

void KeyFrame::eraseConnection(KeyFrame* other) {
  bool erased;
  {
    std::lock_guard<std::mutex> l(graph_mutex_);
    erased = connections_.erase(other) > 0;
  }
  if (erased) sortConnections();
}

void KeyFrame::sortConnections() {
  std::lock_guard<std::mutex> l(graph_mutex_);
  std::vector<std::pair<int, KeyFrame*>> v;
  for (auto& [kf, w] : connections_) v.emplace_back(w, kf);
  // Strongest first; ties by id so that the order never depends on pointer values.
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second->id < b.second->id;
  });
  ordered_.clear();
  for (auto& [w, kf] : v) ordered_.push_back(kf);
}

void KeyFrame::updateConnections() {
  std::map<KeyFrame*, int, KeyFrameIdLess> counter;
  for (const auto& p : mapPoints()) {
    if (!p || p->isBad()) continue;
    for (const auto& [kf, idx] : p->observations())
      if (kf != this && !kf->isBad()) counter[kf]++;
  }
  if (counter.empty()) return;
  // Link to every keyframe sharing at least 15 points (or the best one when none does).
  KeyFrame* best = nullptr;
  int best_w = 0;
  std::map<KeyFrame*, int, KeyFrameIdLess> kept;
  for (auto& [kf, w] : counter) {
    if (w > best_w || (w == best_w && best && kf->id < best->id)) best = kf, best_w = w;
    if (w >= 15) kept[kf] = w;
  }
  if (kept.empty()) kept[best] = best_w;
  for (auto& [kf, w] : kept) kf->addConnection(this, w);
  bool first_link;
  {
    std::lock_guard<std::mutex> l(graph_mutex_);
    connections_ = kept;
    first_link = parent_ == nullptr && id != 0;
  }
  sortConnections();
  if (first_link) {
    setParent(best);
    best->addChild(this);
  }
}

std::vector<KeyFrame*> KeyFrame::bestCovisible(std::size_t n) const {
  std::lock_guard<std::mutex> l(graph_mutex_);
  return std::vector<KeyFrame*>(ordered_.begin(), ordered_.begin() + std::min(n, ordered_.size()));
}
std::vector<KeyFrame*> KeyFrame::covisible() const {
  std::lock_guard<std::mutex> l(graph_mutex_);
  return ordered_;
}
int KeyFrame::weight(KeyFrame* other) const {
  std::lock_guard<std::mutex> l(graph_mutex_);
  auto it = connections_.find(other);
  return it == connections_.end() ? 0 : it->second;
}
KeyFrame* KeyFrame::parent() const {
  std::lock_guard<std::mutex> l(graph_mutex_);
  return parent_;
}
std::set<KeyFrame*, KeyFrameIdLess> KeyFrame::children() const {
  std::lock_guard<std::mutex> l(graph_mutex_);
  return children_;
}
void KeyFrame::setParent(KeyFrame* p) {
  std::lock_guard<std::mutex> l(graph_mutex_);
  parent_ = p;
}
void KeyFrame::addChild(KeyFrame* c) {
  std::lock_guard<std::mutex> l(graph_mutex_);
  children_.insert(c);
}
void KeyFrame::eraseChild(KeyFrame* c) {
  std::lock_guard<std::mutex> l(graph_mutex_);
  children_.erase(c);
}

bool KeyFrame::isBad() const {
  std::lock_guard<std::mutex> l(graph_mutex_);
  return bad_;
}

void KeyFrame::setNotErase(bool v) {
  bool erase_now = false;
  {
    std::lock_guard<std::mutex> l(graph_mutex_);
    not_erase_ = v;
    erase_now = !v && to_erase_;
  }
  if (erase_now) setBad();
}

void KeyFrame::setBad() {
  std::map<KeyFrame*, int, KeyFrameIdLess> connections;
  std::set<KeyFrame*, KeyFrameIdLess> children;
  KeyFrame* parent;
  {
    std::lock_guard<std::mutex> l(graph_mutex_);
    if (isAnchor() || bad_) return;  // the first keyframe of a map anchors it
    if (not_erase_) {
      to_erase_ = true;
      return;
    }
    connections = connections_;
    children = children_;
    parent = parent_;
  }
  for (auto& [kf, w] : connections) kf->eraseConnection(this);
  for (std::size_t i = 0; i < size(); ++i)
    if (auto p = mapPoint(i)) p->eraseObservation(this);
  for (const auto& l : mapLines())
    if (l) l->eraseObservation(this);
  // Re-attach children: each to the candidate parent (this one's parent or an already re-attached sibling) with
  // which it shares the most points.
  std::set<KeyFrame*, KeyFrameIdLess> candidates;
  if (parent) candidates.insert(parent);
  while (!children.empty()) {
    KeyFrame *best_child = nullptr, *best_parent = nullptr;
    int best_w = -1;
    for (KeyFrame* c : children) {
      if (c->isBad()) continue;
      for (KeyFrame* cand : candidates) {
        const int w = c->weight(cand);
        if (w > best_w) best_w = w, best_child = c, best_parent = cand;
      }
    }
    if (!best_child) break;
    best_child->setParent(best_parent);
    best_parent->addChild(best_child);
    candidates.insert(best_child);
    children.erase(best_child);
  }
  for (KeyFrame* c : children) {  // no shared points with any candidate: hang them on the parent
    if (!parent) break;
    c->setParent(parent);
    parent->addChild(c);
  }
  if (parent) parent->eraseChild(this);
  std::lock_guard<std::mutex> l(graph_mutex_);
  connections_.clear();
  ordered_.clear();
  children_.clear();
  if (parent) T_cp_ = pose() * parent->poseInverse();
  bad_ = true;
}

Eigen::Isometry3d KeyFrame::poseRelativeToParent() const {
  std::lock_guard<std::mutex> l(graph_mutex_);
  return T_cp_;
}

Eigen::Isometry3d resolvedPose(const KeyFrame* kf) {
  Eigen::Isometry3d T_rel = Eigen::Isometry3d::Identity();
  int guard = 0;
  while (kf->isBad() && kf->parent() && guard++ < 10000) {
    T_rel = T_rel * kf->poseRelativeToParent();
    kf = kf->parent();
  }
  return T_rel * kf->pose();
}

}  // namespace ilslam
