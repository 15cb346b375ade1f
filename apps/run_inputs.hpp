#pragma once
// What a run reads before its first frame, so that a malformed file is reported before minutes of tracking: the
// dataset's index, the detections file, the ground truth and the gaps to evaluate.
#include <optional>
#include <vector>

#include "dynamic/detections_file.hpp"
#include "io/tum_dataset.hpp"
#include "run_settings.hpp"

namespace ilslam::cli {

struct RunInputs {
  TumDataset dataset;
  std::optional<DetectionsFile> detections;  // RunSetup::detections, read
  std::optional<Trajectory> ground_truth;    // camera poses
  bool ground_truth_bonn = false;            // Bonn RGB-D Dynamic marker poses, converted to camera poses
  std::vector<FrameGap> gaps;                // to evaluate: RunOptions::kidnaps, else the sim's (meta.json)
};

RunInputs readInputs(const RunOptions& o, const RunSetup& setup);

}  // namespace ilslam::cli
