#include "dynamic/detection_memory.hpp"

#include <algorithm>

namespace ilslam {

namespace {

// Median image motion (previous -> current) of the tracked keypoints that were inside `box` in the previous frame.
bool medianShift(const cv::Rect2f& box, const FlowTracks& flow, const std::vector<cv::KeyPoint>& keypoints,
                 cv::Point2f& shift) {
  std::vector<float> dx, dy;
  for (std::size_t i = 0; i < flow.prev.size() && i < keypoints.size(); ++i) {
    if (!flow.valid[i] || !box.contains(flow.prev[i])) continue;
    dx.push_back(keypoints[i].pt.x - flow.prev[i].x);
    dy.push_back(keypoints[i].pt.y - flow.prev[i].y);
  }
  if (dx.size() < 3) return false;
  auto median = [](std::vector<float>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  shift = cv::Point2f(median(dx), median(dy));
  return true;
}

// A detection of the same class overlapping a held one (IoU >= 0.3) is the same object.
bool sameObject(const Detection& a, const Detection& b) {
  return a.class_name == b.class_name && iou(a.box, b.box) >= 0.3f;
}

}  // namespace

std::vector<Detection> DetectionMemory::update(const std::vector<Detection>& current, const FlowTracks& flow,
                                               const std::vector<cv::KeyPoint>& keypoints,
                                               const DynamicSettings& dynamic) {
  std::vector<Detection> out = current;
  if (dynamic.hold_frames <= 0) {
    held_.clear();
    return out;
  }
  std::vector<Held> next;
  for (Held& h : held_) {
    bool seen = false;
    for (const auto& d : current) seen = seen || (isDynamic(d, dynamic) && sameObject(d, h.detection));
    if (seen || h.missed + 1 > dynamic.hold_frames) continue;
    ++h.missed;
    cv::Point2f shift;
    if (medianShift(h.detection.box, flow, keypoints, shift)) h.detection.box += shift;
    h.detection.box = grown(h.detection.box, static_cast<float>(dynamic.hold_grow_px));
    h.detection.mask.release();  // a mask from frames ago no longer fits; the box does, with its margin
    out.push_back(h.detection);
    next.push_back(h);
  }
  for (const auto& d : current)
    if (isDynamic(d, dynamic)) next.push_back({d, 0});
  held_ = std::move(next);
  return out;
}

void DetectionMemory::release(const std::vector<Detection>& detections) {
  for (const auto& d : detections) std::erase_if(held_, [&](const Held& h) { return sameObject(h.detection, d); });
}

void DetectionMemory::hold(const std::vector<Detection>& detections) {
  for (const auto& d : detections) {
    // The same object seen again replaces its held box (else boxes of one walker would pile up frame by frame).
    std::erase_if(held_, [&](const Held& h) { return sameObject(h.detection, d); });
    held_.push_back({d, 0});
  }
}

}  // namespace ilslam
