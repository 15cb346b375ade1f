#pragma once
// Loop closing for RGB-D (ORB-SLAM2's LoopClosing with the scale fixed): keyframes come from local mapping after it
// processed them; loop candidates from the keyframe database by bag of words, kept when covisibility-consistent over
// several consecutive keyframes; geometric verification by SE(3) RANSAC on 3D-3D matches (Horn / Umeyama closed form)
// and guided matching by projection; correction of the current keyframe's neighbourhood with local mapping paused,
// loop fusion, an essential-graph pose-graph optimisation (Ceres), then global BA (points only, no map lines) on its
// own thread, merged through the spanning tree. Threads and locks: docs/slam.md "Who writes the map", "Loop closing".
#include <Eigen/Geometry>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "ilslam/types.hpp"
#include "loop/global_bundle_adjuster.hpp"
#include "loop/keyframe_database.hpp"
#include "map/map.hpp"
#include "mapping/local_mapper.hpp"
#include "optimize/line_residual.hpp"

namespace ilslam {

// A rigid transform T (X_a ~ T X_b) from 3D-3D matches by RANSAC over 3-point Umeyama fits, then refitted on the
// inliers; inlier when |X_a - T X_b| < threshold * max(z_a, 0.5) (z_a: depth of X_a, the points in a's camera
// frame). Deterministic (fixed seed). Returns false with fewer than min_inliers.
struct RigidRansacResult {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::vector<char> inlier;
  int inliers = 0;
};
bool estimateRigidRansac(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, int iterations,
                         double threshold, int min_inliers, RigidRansacResult& out, std::uint64_t seed = 1);

// A relative-pose edge of the pose graph: measured T_ij = T_iw T_jw^-1 (j's pose in i's camera frame).
struct PoseGraphEdge {
  std::size_t i, j;
  Eigen::Isometry3d T_ij;
};
// SE(3) pose graph on T_cw poses (angle-axis and translation, identity information), Levenberg-Marquardt; poses with
// fixed[k] stay. Returns the final cost.
double optimisePoseGraph(std::vector<Eigen::Isometry3d>& T_cw, const std::vector<char>& fixed,
                         const std::vector<PoseGraphEdge>& edges, int iterations);

// For each keypoint of `a` with a map point, the nearest keypoint of `b` with a map point under the same direct-index
// node (ORB-SLAM's keyframe-to-keyframe SearchByBoW, ratio test and rotation histogram). `matches` gets a.size()
// entries: b's map point, null where none.
int searchByBoW(const KeyFrame& a, const KeyFrame& b, double ratio, std::vector<MapPointPtr>& matches);

class LoopCloser {
 public:
  LoopCloser(Map& map, LocalMapper& mapper, KeyFrameDatabase& database, const LoopSettings& settings, bool threaded);
  ~LoopCloser();
  LoopCloser(const LoopCloser&) = delete;
  LoopCloser& operator=(const LoopCloser&) = delete;

  void insertKeyFrame(const KeyFramePtr& kf);  // from local mapping, after it processed the keyframe
  void processQueued();  // deterministic mode: detection, correction and global BA now, on the caller's thread
  void shutdown();       // finishes the queue, waits for a running global BA and joins the threads
  LoopStats stats() const;
  bool globalBaRunning() const { return gba_.running(); }

 private:
  void run();
  void process(const KeyFramePtr& kf);
  bool detectLoop(const KeyFramePtr& kf);
  bool computeCorrection(const KeyFramePtr& kf);
  // Distance along the camera path of map `map_id` from keyframe from_id to to_id: the sum over its active keyframes
  // between them, in id (creation) order, of the distances between consecutive camera centres.
  double pathLength(std::uint64_t from_id, std::uint64_t to_id, int map_id) const;
  void correctLoop(const KeyFramePtr& kf);
  // A verified match between two maps: the newer map moves rigidly into the older one's frame and takes its id, its
  // spanning tree re-rooted at its keyframe of the match and hung below the other; correctLoop then welds them
  // (fusion, essential graph, global BA). Under the map-update lock, local mapping paused.
  void alignMapsForMerge(const KeyFramePtr& kf);
  void releaseCandidates();

  Map& map_;
  LocalMapper& mapper_;
  KeyFrameDatabase& database_;
  LoopSettings settings_;
  bool threaded_;

  mutable std::mutex queue_mutex_;
  std::condition_variable cv_;
  std::deque<KeyFramePtr> queue_;
  bool stop_ = false;
  std::thread thread_;

  // Covisibility consistency (ORB-SLAM2's consistent groups): groups of the previous keyframe's candidates and how
  // many consecutive keyframes they have been consistent for.
  std::vector<std::pair<std::set<KeyFrame*>, int>> consistent_groups_;
  std::vector<KeyFramePtr> enough_consistent_;
  std::uint64_t last_loop_kf_id_ = 0;
  // The accepted loop: keyframe, corrected pose of the current keyframe, matched points (current keypoint -> loop
  // point) and the loop neighbourhood's points.
  KeyFramePtr match_kf_;
  bool merge_ = false;  // match_kf_ is in another map than the current keyframe
  Eigen::Isometry3d corrected_T_cw_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d current_in_match_ = Eigen::Isometry3d::Identity();  // as verified, for the stats
  std::vector<MapPointPtr> current_matches_;
  std::vector<MapPointPtr> loop_points_;
  std::set<std::pair<std::uint64_t, std::uint64_t>> loop_edges_;  // (smaller id, larger id) of closed loops

  mutable std::mutex stats_mutex_;
  LoopStats stats_;  // without the global BA's figures, which gba_ keeps

  GlobalBundleAdjuster gba_;  // last: destroyed (a running one aborted) first
};

}  // namespace ilslam
