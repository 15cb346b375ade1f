#pragma once
// Local mapping: takes new keyframes from tracking and maintains the map around them: links observations, culls
// recent points that are rarely found, triangulates new points with neighbouring keyframes, fuses duplicates,
// runs local bundle adjustment (aborted when another keyframe arrives) and culls redundant keyframes.
// It runs on its own thread, fed through a queue; in deterministic mode tracking calls processQueued() instead.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <list>
#include <mutex>
#include <thread>

#include "feature/line_extractor.hpp"
#include "ilslam/types.hpp"
#include "map/map.hpp"
#include "optimize/line_residual.hpp"

namespace ilslam {

class KeyFrameDatabase;

class LocalMapper {
 public:
  LocalMapper(Map& map, const MappingSettings& settings, bool threaded);
  ~LocalMapper();
  LocalMapper(const LocalMapper&) = delete;
  LocalMapper& operator=(const LocalMapper&) = delete;

  void insertKeyFrame(const KeyFramePtr& kf);  // also asks a running BA to stop
  // Keyframes join this database as they enter the map and leave it when culled (it must outlive the mapper).
  void setKeyFrameDatabase(KeyFrameDatabase* database) { keyframe_database_ = database; }
  // Tracking found the point on a moving object; it is culled with the next keyframe (tracking writes no map
  // structure, it ignores such points meanwhile).
  void requestCull(const MapPointPtr& p);
  // Back-pressure: blocks the caller until at most n keyframes wait (threaded mode), so that a slow machine drops
  // no mapping work that a fast one does.
  void waitUntilQueuedAtMost(std::size_t n);
  bool idle() const { return idle_.load(); }
  std::size_t queued() const;
  std::vector<KeyFramePtr> queuedKeyFrames() const;  // waiting, not in the map yet (loop correction moves them too)
  void processQueued();  // deterministic mode: do all queued work now, on the caller's thread
  // Called with each keyframe after it was processed (loop closing's queue), on the mapping thread; set before the
  // first keyframe arrives.
  void setProcessedSink(std::function<void(const KeyFramePtr&)> sink) { processed_sink_ = std::move(sink); }
  // Loop closing: stops local mapping between two keyframes (a running BA is aborted) and returns once it has
  // stopped; keyframes queue meanwhile. resume() lets it go on. Inline (deterministic) mode is always stopped
  // between calls of processQueued, so both return at once there. One pauser at a time.
  void pause();
  void resume();
  void shutdown();  // finishes the queue and joins the thread
  MappingStats stats() const;

  // Culling rule for points created recently: returns true when the point should be removed.
  static bool shouldCullRecentPoint(const MapPoint& p, std::uint64_t current_kf_id, int min_observations);

 private:
  void run();
  void process(const KeyFramePtr& kf);
  void cullRecentPoints(const KeyFramePtr& kf);
  void cullRequestedPoints();
  void createNewPoints(const KeyFramePtr& kf);
  void fuseWithNeighbours(const KeyFramePtr& kf);
  void cullKeyFrames(const KeyFramePtr& kf);
  // A keyframe waits, so the one being processed skips what the next one's processing does again (ORB-SLAM's rule);
  // never with MappingSettings::complete_each_keyframe.
  bool skipForWaitingKeyFrame() const { return !settings_.complete_each_keyframe && queued() > 0; }
  // Map lines of the neighbouring keyframes projected into the new keyframe and matched to its lines.
  void searchLinesByProjection(const KeyFramePtr& kf);
  // Lines created recently are culled when rarely matched: found in under 25 % of the Point-Line frames that
  // predicted them, or seen by a single keyframe after 3 more keyframes with lines.
  void cullRecentLines(const KeyFramePtr& kf);

  Map& map_;
  KeyFrameDatabase* keyframe_database_ = nullptr;
  MappingSettings settings_;
  mutable std::mutex queue_mutex_;
  std::condition_variable cv_;
  std::deque<KeyFramePtr> queue_;
  std::condition_variable queue_drained_;
  std::vector<MapPointPtr> cull_requests_;  // guarded by queue_mutex_
  std::list<MapPointPtr> recent_points_;
  std::list<std::pair<MapLinePtr, std::size_t>> recent_lines_;  // with the count of line keyframes at creation
  std::size_t line_keyframes_ = 0;
  std::atomic<bool> abort_ba_{false}, stop_{false}, idle_{true};
  int pause_requests_ = 0;  // pausers (loop correction, global BA merge); guarded by queue_mutex_
  bool paused_ = false;
  std::condition_variable paused_cv_;
  std::function<void(const KeyFramePtr&)> processed_sink_;
  mutable std::mutex stats_mutex_;
  MappingStats stats_;
  std::thread thread_;
};

}  // namespace ilslam
