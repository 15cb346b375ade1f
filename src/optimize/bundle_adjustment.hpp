#pragma once
// Bundle adjustment of keyframe poses, map points and map lines with Ceres. The problem builder decides what
// takes part: the local window (a keyframe and its covisible keyframes free, the other observers of their points
// fixed) with points and lines; the global problem (every keyframe) with points only: lines help tracking and
// local BA but never global BA (paper Sec. II-D, "hierarchical optimisation").
#include <atomic>
#include <map>
#include <vector>

#include "map/keyframe.hpp"
#include "map/map.hpp"
#include "optimize/line_residual.hpp"

namespace ilslam {

struct BundleProblem {
  std::vector<KeyFrame*> free_keyframes;
  std::vector<KeyFrame*> fixed_keyframes;
  std::vector<MapPointPtr> points;
  std::vector<MapLinePtr> lines;  // empty for the global problem unless asked for (a measurement baseline)
  LineOptimisation line_optimisation;
};

// The local window of ORB-SLAM's local BA around `kf` (at most `max_keyframes` covisible keyframes free).
// With `with_lines`, the map lines the free keyframes observe take part too.
BundleProblem buildLocalWindow(KeyFrame* kf, std::size_t max_keyframes = 20, bool with_lines = true,
                               const LineOptimisation& line_optimisation = {});
// Every active keyframe free (but the first, the map's anchor) and every map point; no lines (the paper), unless
// `with_lines`: the baseline that measures what leaving them out saves (LoopSettings::global_ba_lines).
BundleProblem buildGlobalProblem(const Map& map, bool with_lines = false,
                                 const LineOptimisation& line_optimisation = {});

struct BundleResult {
  bool aborted = false;
  int observations = 0;
  int outliers_removed = 0;
  int line_observations = 0, line_outliers_removed = 0;
};

// 5 iterations with a Huber kernel, then outliers (chi-square gate, or behind the camera) are dropped and 10 more
// iterations run; outlier observations are erased from the map, poses and points written back under the map's
// update mutex. `abort` (may be null) stops it between iterations; an aborted run changes nothing.
// With `output` (global BA), nothing is written to the map and no observation is erased: the optimised poses and
// positions go to `output` for the caller to merge (loop closing merges them as ORB-SLAM does).
struct BundleOutput {
  std::map<KeyFrame*, Eigen::Isometry3d, KeyFrameIdLess> poses;
  std::map<MapPoint*, Eigen::Vector3d> positions;
  std::map<MapLine*, std::pair<Eigen::Vector3d, Eigen::Vector3d>> line_endpoints;  // only when lines took part
};
BundleResult runBundleAdjustment(const BundleProblem& problem, Map& map, const std::atomic<bool>* abort,
                                 BundleOutput* output = nullptr);

}  // namespace ilslam
