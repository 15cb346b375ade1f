#pragma once
// The ilslam SLAM system: feed RGB-D frames, get camera poses. Tracking runs on the caller's thread; local
// mapping on its own (or inline in deterministic mode). See README "Library use". Self-contained: this header and
// those it includes (include/ilslam/) need only Eigen and OpenCV's core module.
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ilslam/detection.hpp"
#include "ilslam/map_snapshot.hpp"
#include "ilslam/pose.hpp"
#include "ilslam/settings.hpp"
#include "ilslam/types.hpp"

namespace ilslam {

class Map;
class SystemImpl;

// Optional per-frame input: detections from elsewhere (a detections file, another detector) or a ready mask.
struct FrameInput {
  const std::vector<Detection>* detections = nullptr;
  cv::Mat dynamic_mask;  // CV_8U, non-zero = dynamic
};

// What became of an extracted keypoint (TrackOutput::removal).
enum class KeypointFate : uint8_t { Kept, InRegion, Geometric };  // Geometric: the epipolar or reprojection check
// What became of an extracted line (TrackOutput::line_status).
enum class LineFate : uint8_t { Kept, InRegion, Geometric, Matched };  // Matched: kept and matched in tracking

struct TrackOutput {
  TrackingState state = TrackingState::NotInitialized;
  Eigen::Isometry3d T_wc = Eigen::Isometry3d::Identity();  // camera-to-world
  bool keyframe = false;
  int inliers = 0;
  double extraction_ms = 0, tracking_ms = 0, mapping_ms = 0, detector_ms = 0;
  int keypoints = 0, removed_by_regions = 0, removed_by_epipolar = 0, removed_by_reprojection = 0;
  int regions_released = 0;  // held moving regions found static in this frame (their keypoints came back)
  EpipolarOutcome epipolar = EpipolarOutcome::NoPreviousFrame;
  bool detection_ran = false;
  bool reextracted = false;             // features extracted again outside the dynamic regions
  std::vector<cv::Point2f> raw_points;  // with collect_removal_details: every extracted keypoint ...
  std::vector<KeypointFate> removal;    // ... and what became of it
  // The feature-aware decision and the lines of a Point-Line frame.
  FeatureMode mode = FeatureMode::Point;
  FeatureQuality quality;
  double lines_ms = 0;  // extraction, removal and depth of lines
  int lines_extracted = 0, lines_removed_by_regions = 0, lines_removed_by_epipolar = 0, lines_with_3d = 0;
  int line_inliers = 0;  // lines that took part in the final pose
  int far_inliers = 0;   // points at infinity that took part in it (tracking.far_points_below_inliers)
  // With collect_removal_details: every extracted line (raw image endpoints) and its fate, the detections used and
  // the dynamic mask.
  std::vector<std::pair<cv::Point2f, cv::Point2f>> line_segments;
  std::vector<LineFate> line_status;
  std::vector<Detection> detections;
  std::vector<Detection> moving_regions;  // found by the reprojection check in this frame (class "moving")
  cv::Mat dynamic_mask;                   // CV_8U, non-zero = dynamic (empty without dynamic removal)
};

struct SystemStats {
  std::size_t frames = 0, frames_tracked = 0, keyframes = 0, map_points = 0, map_lines = 0;
  std::size_t frames_weak = 0;  // of frames_tracked: posed by weak tracking (few inliers or the motion model)
  int lost_events = 0, weak_events = 0, relocalisations = 0, dynamic_points_culled = 0;
  int maps = 0;          // maps of the atlas now: those with keyframes (a loaded file's too), merged ones gone
  int maps_started = 0;  // new maps started after a loss
  // Frame stamps of each relocalisation (the frames whose pose it gave) and of each new map's first frame.
  std::vector<double> relocalisation_stamps, map_start_stamps;
  MappingStats mapping;
  LoopStats loop;
};

class System {
 public:
  explicit System(const SystemSettings& settings);
  ~System();
  System(const System&) = delete;
  System& operator=(const System&) = delete;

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
  const SystemSettings& settings() const;
  // Writes the map (every keyframe, point and line, the graphs and id counters) to a map file, through a temporary
  // file and a rename. Only after shutdown() (std::logic_error before: the map must not change while it is
  // written); throws std::runtime_error naming the file when it cannot be written.
  MapFileInfo saveMap(const std::filesystem::path& file) const;
  // What the constructor loaded from settings.load_map (ms: reading, checks and the keyframe database); none without.
  const std::optional<MapFileInfo>& loadedMap() const;
  // What a map file must match to be loaded by this system: camera, bf, ORB pyramid, vocabulary.
  MapFileHeader mapFileHeader() const;

 private:
  friend const Map& systemMap(const System& system);  // src/system_impl.hpp: the map, for tests and tools
  std::unique_ptr<SystemImpl> impl_;
};

}  // namespace ilslam
