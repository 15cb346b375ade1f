#pragma once
// The implementation behind ilslam::System (include/ilslam/system.hpp): the modules it owns and the per-frame
// pipeline state. The public class forwards to it, so that its users see none of these headers (Ceres, OpenCV DNN).
#include <atomic>
#include <future>
#include <memory>
#include <mutex>
#include <optional>

#include "dynamic/yolo_v8.hpp"
#include "frontend/frame_filter.hpp"
#include "ilslam/system.hpp"
#include "loop/keyframe_database.hpp"
#include "loop/loop_closer.hpp"
#include "loop/vocabulary.hpp"
#include "map/map_file.hpp"
#include "mapping/local_mapper.hpp"
#include "track/tracker.hpp"

namespace ilslam {

class SystemImpl {
 public:
  explicit SystemImpl(const SystemSettings& settings);
  ~SystemImpl();
  SystemImpl(const SystemImpl&) = delete;
  SystemImpl& operator=(const SystemImpl&) = delete;

  // System's calls, each documented in include/ilslam/system.hpp.
  TrackOutput track(const cv::Mat& bgr, const cv::Mat& depth, double timestamp, const FrameInput& input);
  void prefetchDetection(const cv::Mat& bgr, double timestamp);
  void shutdown();
  Trajectory cameraTrajectory() const;
  std::vector<int> cameraTrajectoryMaps() const;
  Trajectory keyFrameTrajectory() const;
  SystemStats stats() const;
  MapSnapshot mapSnapshot() const;
  const SystemSettings& settings() const { return settings_; }
  MapFileInfo saveMap(const std::filesystem::path& file) const;
  const std::optional<MapFileInfo>& loadedMap() const { return loaded_map_; }
  MapFileHeader mapFileHeader() const;
  // The map itself, read-only (tests, tools: systemMap below): only after shutdown(), when nothing changes it.
  const Map& map() const { return *map_; }

 private:
  // Loads settings_.vocabulary and hands it with the keyframe database to tracking and mapping; a missing file only
  // warns (brute-force relocalisation), a corrupt one throws InputError.
  void loadVocabulary();
  // settings_.load_map into the empty map and the keyframe database; tracking then starts by relocalising.
  void loadMap(const std::filesystem::path& file);
  SystemSettings settings_;
  FrameFilter frame_filter_;  // extraction, dynamic removal, the feature-aware decision and lines
  SensorModel sensor_;
  // Before the map, mapper and tracker, which hold pointers to them.
  std::unique_ptr<Vocabulary> vocabulary_;  // null: brute-force relocalisation
  KeyFrameDatabase keyframe_database_;
  std::unique_ptr<Map> map_;
  std::unique_ptr<LocalMapper> mapper_;
  std::unique_ptr<Tracker> tracker_;
  std::unique_ptr<LoopCloser> loop_closer_;  // null unless loop.enabled and a vocabulary; after mapper_ (uses it)
  std::uint64_t next_frame_id_ = 0;
  std::size_t frames_before_map_ = 0;   // frames not tracked while the map waited for a checked frame
  std::atomic<bool> shut_down_{false};  // read by prefetchDetection, which may run on another thread
  using DetectionResult = std::pair<std::vector<Detection>, double>;  // detections, milliseconds of inference
  DetectionResult runDetector(const cv::Mat& bgr);                    // one inference at a time (detector_mutex_)
  std::unique_ptr<YoloV8Detector> detector_;
  std::mutex detector_mutex_;
  std::future<DetectionResult> pending_;  // asynchronous detection in flight
  std::mutex prefetch_mutex_;             // guards the two below
  std::future<DetectionResult> prefetched_;
  double prefetched_stamp_ = 0;
  std::vector<Detection> latest_detections_;
  std::optional<MapFileInfo> loaded_map_;
  std::uint64_t first_own_keyframe_id_ = 0;  // keyframes below it came from the loaded map
};

// The system's map, read-only (tests, tools): only after shutdown(), when nothing changes it any more.
const Map& systemMap(const System& system);

}  // namespace ilslam
