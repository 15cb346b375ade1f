#pragma once
// Global bundle adjustment after a loop correction (ORB-SLAM2's RunGlobalBundleAdjustment): map points and keyframe
// poses only, never map lines (the paper; loop.global_ba_lines puts them in for the measurement baseline). In
// threaded mode it runs on its own thread while tracking and local mapping go on; its result is merged with local
// mapping paused and under the map-update lock: keyframes made meanwhile follow their parents through the spanning
// tree, points and lines their keyframes. A new correction aborts a running one (its result is never written).
#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <thread>

#include "ilslam/settings.hpp"
#include "map/map.hpp"
#include "mapping/local_mapper.hpp"

namespace ilslam {

// Keyframe poses (T_cw) of a correction, in id order.
using KeyFramePoses = std::map<KeyFrame*, Eigen::Isometry3d, KeyFrameIdLess>;

// The keyframe a point or line moves with in a correction: `preferred` when it has a pose in `poses`, else its first
// observer there (null: none).
KeyFrame* anchorOf(KeyFrame* preferred, const Observations& obs, const KeyFramePoses& poses);

class GlobalBundleAdjuster {
 public:
  GlobalBundleAdjuster(Map& map, LocalMapper& mapper, const LoopSettings& settings, bool threaded);
  ~GlobalBundleAdjuster();  // aborts a running one
  GlobalBundleAdjuster(const GlobalBundleAdjuster&) = delete;
  GlobalBundleAdjuster& operator=(const GlobalBundleAdjuster&) = delete;

  // After the loop correction at keyframe `loop_kf_id`: aborts a running global BA, then runs one (on its thread in
  // threaded mode, here otherwise).
  void start(std::uint64_t loop_kf_id);
  void stop();  // aborts a running one and waits for its thread
  void wait();  // lets a running one finish and merge
  bool running() const { return running_.load(); }

  struct Stats {
    std::size_t runs = 0, aborted = 0;  // merged / aborted (by a newer correction or stop())
    double ms = 0;                      // wall time of the merged ones (optimisation and merge)
  };
  Stats stats() const;

 private:
  void run(std::uint64_t loop_kf_id);

  Map& map_;
  LocalMapper& mapper_;
  LoopSettings settings_;
  bool threaded_;
  std::thread thread_;
  std::atomic<bool> abort_{false}, running_{false};
  mutable std::mutex stats_mutex_;
  Stats stats_;
};

}  // namespace ilslam
