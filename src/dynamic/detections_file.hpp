#pragma once
// Precomputed detections, one line per object per frame: `timestamp class_name score x1 y1 x2 y2` (pixels; '#'
// comments). The format `ilslam sim` writes for its oracle boxes, and what any other detector can produce.
#include <filesystem>
#include <map>
#include <vector>

#include "ilslam/detection.hpp"

namespace ilslam {

class DetectionsFile {
 public:
  // Throws InputError naming the file and line for a malformed line (too few fields, non-numbers, x2 < x1, ...).
  static DetectionsFile read(const std::filesystem::path& file);
  // Detections of the frame at `timestamp` (the nearest listed stamp within `tolerance` seconds; none otherwise).
  std::vector<Detection> at(double timestamp, double tolerance = 0.005) const;
  std::size_t frames() const { return by_stamp_.size(); }

 private:
  std::map<double, std::vector<Detection>> by_stamp_;
};

}  // namespace ilslam
