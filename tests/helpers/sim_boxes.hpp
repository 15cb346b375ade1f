#pragma once
// Tracking a rendered sim sequence with the sim's recorded boxes (detections.txt) as the detections.
#include <cstddef>

#include "dynamic/detections_file.hpp"
#include "ilslam/system.hpp"
#include "io/tum_dataset.hpp"

namespace ilslam::test {

// Frame i tracked with the sim's boxes as the detections.
inline TrackOutput trackWithSimBoxes(System& system, const TumDataset& ds, const DetectionsFile& detections,
                                     std::size_t i) {
  const RgbdFrame f = ds.load(i);
  const auto boxes = detections.at(f.timestamp);
  FrameInput in;
  in.detections = &boxes;
  return system.track(f.rgb, f.depth, f.timestamp, in);
}

// The whole sequence, then shutdown; `each` sees every frame's output.
template <typename Each>
void trackSequenceWithSimBoxes(System& system, const TumDataset& ds, const DetectionsFile& detections, Each each) {
  for (std::size_t i = 0; i < ds.size(); ++i) each(trackWithSimBoxes(system, ds, detections, i));
  system.shutdown();
}

}  // namespace ilslam::test
