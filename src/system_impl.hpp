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

  // bgr: CV_8UC3; depth: CV_32F metres (0 = none), registered to the colour image; timestamp in seconds.
  // With dynamic removal on, keypoints on moving objects (from `input`, else the configured detector) and those
  // failing the epipolar check are removed before tracking. Throws std::invalid_argument for empty or mismatched
  // images. The detector model is loaded by the constructor (a bad path fails there, not mid-run).
  TrackOutput track(const cv::Mat& bgr, const cv::Mat& depth, double timestamp, const FrameInput& input = {});
  // Starts the detector on the frame that track() will be given next (e.g. from the thread that decodes it), so that
  // its detection overlaps with the tracking of the current frame; track() with the same timestamp uses the result
  // (any other prefetched frame is dropped). Same detections as without it. Does nothing without a detector or in
  // asynchronous mode. May be called from another thread than track().
  void prefetchDetection(const cv::Mat& bgr, double timestamp);
  // Finishes the local mapper's queue and joins it; idempotent (the destructor calls it).
  void shutdown();

  // Every tracked frame, camera-to-world, composed with the final pose of its reference keyframe.
  Trajectory cameraTrajectory() const;
  // The atlas map of each cameraTrajectory() entry (after merges), in the same order.
  std::vector<int> cameraTrajectoryMaps() const;
  // The keyframes made in this run (a loaded map's own keyframes are in its file, not in this run's trajectory).
  Trajectory keyFrameTrajectory() const;
  SystemStats stats() const;
  // A copy of the map as it is now: points with their colour, lines, keyframe poses (and images with
  // keyframe_image_step), for export and viewers; safe while the system runs.
  MapSnapshot mapSnapshot() const;
  const SystemSettings& settings() const { return settings_; }
  // Writes the map (every keyframe, point and line, the graphs and id counters) to a map file, through a temporary
  // file and a rename. Only after shutdown() (std::logic_error before: the map must not change while it is
  // written); throws std::runtime_error naming the file when it cannot be written.
  MapFileInfo saveMap(const std::filesystem::path& file) const;
  // What the constructor loaded from settings.load_map (ms: reading, checks and the keyframe database); none without.
  const std::optional<MapFileInfo>& loadedMap() const { return loaded_map_; }
  // What a map file must match to be loaded by this system: camera, bf, ORB pyramid, vocabulary.
  MapFileHeader mapFileHeader() const;
  // The map itself, read-only (tests, tools): only after shutdown(), when nothing changes it any more.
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
