#pragma once
// Detectors miss people now and then (motion blur, a person half out of view, an unusual pose), and one missed
// frame lets a whole person's keypoints into tracking and the map. The memory keeps each dynamic detection for a
// few frames after it was last seen, moved along with the optical flow of the keypoints inside it and grown a
// little per frame, unless a current detection already covers it.
#include <opencv2/core.hpp>
#include <vector>

#include "dynamic/dynamic_filter.hpp"
#include "ilslam/detection.hpp"

namespace ilslam {

class DetectionMemory {
 public:
  // The current dynamic detections plus the held ones not detected again (DynamicSettings::hold_frames,
  // hold_grow_px). `flow` gives, for each of `keypoints` (this frame), its position in the previous frame (empty:
  // held boxes stay where they were). A current detection of the same class with IoU >= 0.3 is the same object.
  std::vector<Detection> update(const std::vector<Detection>& current, const FlowTracks& flow,
                                const std::vector<cv::KeyPoint>& keypoints, const DynamicSettings& dynamic);
  // Detections found after update() (the geometric checks' moving regions): held from the next frame on.
  void hold(const std::vector<Detection>& detections);
  // Held detections found static after all (the geometric checks' regionsMovingWithCamera) are dropped.
  void release(const std::vector<Detection>& detections);

 private:
  struct Held {
    Detection detection;
    int missed = 0;  // frames since it was last detected
  };
  std::vector<Held> held_;
};

}  // namespace ilslam
