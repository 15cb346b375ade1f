#pragma once
// Bundle adjustment of keyframe poses and map points with Ceres. The problem builder decides what takes part:
// the local window (a keyframe and its covisible keyframes free, the other observers of their points fixed).
#include <atomic>
#include <vector>

#include "map/keyframe.hpp"
#include "map/map.hpp"

namespace ilslam {

struct BundleProblem {
  std::vector<KeyFrame*> free_keyframes;
  std::vector<KeyFrame*> fixed_keyframes;
  std::vector<MapPointPtr> points;
};

// The local window of ORB-SLAM's local BA around `kf` (at most `max_keyframes` covisible keyframes free).
BundleProblem buildLocalWindow(KeyFrame* kf, std::size_t max_keyframes = 20);

struct BundleResult {
  bool aborted = false;
  int observations = 0;
  int outliers_removed = 0;
};

// 5 iterations with a Huber kernel, then outliers (chi-square gate, or behind the camera) are dropped and 10 more
// iterations run; outlier observations are erased from the map, poses and points written back under the map's
// update mutex. `abort` (may be null) stops it between iterations; an aborted run changes nothing.
BundleResult runBundleAdjustment(const BundleProblem& problem, Map& map, const std::atomic<bool>* abort);

}  // namespace ilslam
