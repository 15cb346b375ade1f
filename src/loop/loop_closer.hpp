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

#include "loop/keyframe_database.hpp"
#include "map/map.hpp"
#include "mapping/local_mapper.hpp"
#include "optimize/line_residual.hpp"

namespace ilslam {

struct LoopSettings {
  bool enabled = true;              // needs a vocabulary; measured in docs/slam.md "Loop closing"
  int min_keyframes = 10;           // no loop before the map has this many keyframes, nor within this many of the last
  int consistency = 3;              // consecutive keyframes whose candidate groups must be covisibility-consistent
  double max_dynamic_fraction = 0.4;  // keyframes more dynamic than this (KeyFrame::dynamic_fraction) make no loops
  int min_bow_matches = 20;         // bag-of-words matches between the two keyframes before RANSAC
  int ransac_iterations = 300;
  double ransac_threshold = 0.01;   // 3D inlier distance per metre of depth (0.01: 1 cm at 1 m, 3 cm at 3 m)
  int min_inliers = 20;             // RANSAC inliers
  int min_projection_matches = 40;  // matches after guided matching by projection (ORB-SLAM's 40)
  bool global_ba = true;            // global BA (points only) after the pose graph
  // Map lines as global BA parameters too. Not the paper's method (lines never take part in global BA): the baseline
  // that measures what leaving them out saves (docs/slam.md). Uses line_optimisation, which System copies from lines.*.
  bool global_ba_lines = false;
  LineOptimisation line_optimisation;
  int essential_min_weight = 100;   // covisibility edges of the essential graph
  int pose_graph_iterations = 20;
};

struct LoopStats {
  std::size_t candidates = 0;       // consistent candidates that went to geometric verification
  std::size_t rejected = 0;         // of them, rejected by it
  std::size_t loops_closed = 0;
  std::size_t maps_merged = 0;      // verified matches between two maps of the atlas: the newer one merged
  std::vector<std::pair<double, double>> merges;  // (current keyframe's stamp, matched keyframe's stamp) of each merge
  std::size_t global_ba_runs = 0, global_ba_aborted = 0;
  double global_ba_ms = 0;          // total wall time of the finished global BAs (optimisation and merge)
  std::vector<std::pair<double, double>> loops;  // (current keyframe's stamp, loop keyframe's stamp) of each loop
};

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
  bool globalBaRunning() const { return gba_running_.load(); }

 private:
  void run();
  void process(const KeyFramePtr& kf);
  bool detectLoop(const KeyFramePtr& kf);
  bool computeCorrection(const KeyFramePtr& kf);
  void correctLoop(const KeyFramePtr& kf);
  // A verified match between two maps: the newer map moves rigidly into the older one's frame and takes its id, its
  // spanning tree re-rooted at its keyframe of the match and hung below the other; correctLoop then welds them
  // (fusion, essential graph, global BA). Under the map-update lock, local mapping paused.
  void alignMapsForMerge(const KeyFramePtr& kf);
  void runGlobalBundleAdjustment(std::uint64_t loop_kf_id);
  void stopGlobalBundleAdjustment();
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
  std::vector<MapPointPtr> current_matches_;
  std::vector<MapPointPtr> loop_points_;
  std::set<std::pair<std::uint64_t, std::uint64_t>> loop_edges_;  // (smaller id, larger id) of closed loops

  std::thread gba_thread_;
  std::atomic<bool> gba_abort_{false}, gba_running_{false};

  mutable std::mutex stats_mutex_;
  LoopStats stats_;
};

}  // namespace ilslam
