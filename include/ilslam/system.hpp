#pragma once
// The ilslam SLAM system: feed RGB-D frames, get camera poses. Tracking runs on the caller's thread; local
// mapping on its own (or inline in deterministic mode). See README "Library use".
#include <Eigen/Geometry>
#include <atomic>
#include <filesystem>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/pose.hpp"
#include "aware/feature_quality.hpp"
#include "dynamic/detection_memory.hpp"
#include "dynamic/dynamic_filter.hpp"
#include "dynamic/line_filter.hpp"
#include "feature/line_extractor.hpp"
#include "dynamic/yolo_v8.hpp"
#include "feature/orb_extractor.hpp"
#include "io/camera.hpp"
#include "loop/keyframe_database.hpp"
#include "loop/loop_closer.hpp"
#include "loop/vocabulary.hpp"
#include "map/map_file.hpp"
#include "ilslam/map_snapshot.hpp"
#include "mapping/local_mapper.hpp"
#include "track/tracker.hpp"

namespace ilslam {

struct DetectorSettings {
  std::filesystem::path model;  // YOLOv8 ONNX file; empty: no detector (detections may still come per frame)
  std::string backend = "auto"; // auto | onnxruntime | opencv
  int input_size = 0;           // 0: from the file name (_320 / _640)
  float confidence = 0.25f;
  float nms_iou = 0.45f;
  int threads = 1;
  // Asynchronous: never wait; use the latest finished detections (of an earlier frame), boxes grown by a margin.
  bool asynchronous = false;
  double async_margin_px = 20.0;
  // Each frame's detections are applied to the next frame (the paper's "previous detection results").
  bool previous_frame = false;
};

struct SystemSettings {
  PinholeCamera camera = tumCameraPreset("fr3");
  OrbSettings orb;
  TrackingSettings tracking;
  MappingSettings mapping;
  LoopSettings loop;  // loop closing (needs the vocabulary); docs/slam.md "Loop closing"
  double virtual_baseline_m = 0.08;  // bf = fx * this (ORB-SLAM's TUM settings use bf = 40 at fx = 517)
  // The depth residual: disparity bf / z with sigma sqrt(disparity_sigma_px^2 + (depth_relative_error bf / z)^2)
  // (0: ORB-SLAM's u_right residual at the keypoint's sigma). Kinect v1 disparity noise is ~0.07 px at bf = 40;
  // 0.1 px and 0.5 % leave room for registration and calibration errors of real sensors. Measured in docs/slam.md.
  double disparity_sigma_px = 0.1;
  double depth_relative_error = 0.005;
  double depth_threshold_m = 3.0;    // points farther than this are not created from depth
  bool deterministic = false;        // local mapping inline after each frame: the same input gives the same output
  // Bag-of-words vocabulary (docs/vocabulary.md) for relocalisation; empty or missing: relocalisation matches
  // descriptors against tracking.relocalisation_candidates keyframes instead (with a warning). `ilslam run` defaults
  // to the shipped vocabulary/ilslam_orb_vocab.bin.
  std::filesystem::path vocabulary;
  // A map file (System::saveMap, docs/slam.md "Map files") to start from: the first frames relocalise in it, and
  // mapping goes on into it (tracking.localization_only: tracking only, the map stays as loaded). Needs the
  // vocabulary; a map made with another camera, pyramid or vocabulary is refused (InputError).
  std::filesystem::path load_map;
  DynamicSettings dynamic;           // removal of keypoints on moving objects (enabled = false: ORB-SLAM3-like)
  DetectorSettings detector;
  bool collect_removal_details = false;  // fill TrackOutput::raw_points / removal / lines (evaluation, pictures)
  int keyframe_image_step = 0;  // > 0: keyframes keep colour, depth and mask at 1/step size (MapSnapshot, dense export)
  // Feature-aware line assistance: the score Q decides per frame (aware), or lines never / always.
  LineUse line_use = LineUse::Aware;
  FeatureQualitySettings quality;
  LineSettings lines;
  LineOptimisation line_optimisation;
  LineEpipolarSettings line_epipolar;

  // Reads the `camera:` map (or ORB-SLAM keys) plus optional `orb:`, `tracking:`, `mapping:`, `rgbd:`, `dynamic:`,
  // `detector:` and `lines:` maps.
  static SystemSettings load(const std::filesystem::path& file);
  std::string toYaml() const;
};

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
  bool reextracted = false;  // features extracted again outside the dynamic regions
  std::vector<cv::Point2f> raw_points;  // with collect_removal_details: every extracted keypoint ...
  std::vector<KeypointFate> removal;    // ... and what became of it
  // The feature-aware decision and the lines of a Point-Line frame.
  FeatureMode mode = FeatureMode::Point;
  FeatureQuality quality;
  double lines_ms = 0;                  // extraction, removal and depth of lines
  int lines_extracted = 0, lines_removed_by_regions = 0, lines_removed_by_epipolar = 0, lines_with_3d = 0;
  int line_inliers = 0;                 // lines that took part in the final pose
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
  int maps = 0;  // maps of the atlas now (started, the first included, less those merged into others)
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
  // LSD lines of a frame with their samples' flow into the previous frame (before dynamic removal).
  struct LineCandidates {
    std::vector<LineFeature> lines;
    FlowTracks flow;
    double ms = 0;
    bool ready = false;
  };
  LineCandidates lineCandidates(const cv::Mat& gray) const;
  // The candidates of a Point-Line frame without those on moving objects (regions, then the epipolar and
  // reprojection checks with the points' models), with depth.
  std::vector<LineFeature> extractStaticLines(LineCandidates candidates, const cv::Mat& depth, const cv::Mat& mask,
                                              const EpipolarResult& epipolar, const ReprojectionResult& reprojection,
                                              TrackOutput& out);

  SystemSettings settings_;
  SensorModel sensor_;
  cv::Mat camera_K_, camera_dist_;  // for the geometric checks on raw pixels (dist empty: undistorted camera)
  OrbExtractor extractor_;
  LineExtractor line_extractor_;
  // Before the map, mapper and tracker, which hold pointers to them.
  std::unique_ptr<Vocabulary> vocabulary_;  // null: brute-force relocalisation
  KeyFrameDatabase keyframe_database_;
  std::unique_ptr<Map> map_;
  std::unique_ptr<LocalMapper> mapper_;
  std::unique_ptr<Tracker> tracker_;
  std::unique_ptr<LoopCloser> loop_closer_;  // null unless loop.enabled and a vocabulary; after mapper_ (uses it)
  std::uint64_t next_frame_id_ = 0;
  std::size_t frames_before_map_ = 0;  // frames not tracked while the map waited for a checked frame
  std::atomic<bool> shut_down_{false};  // read by prefetchDetection, which may run on another thread
  using DetectionResult = std::pair<std::vector<Detection>, double>;  // detections, milliseconds of inference
  DetectionResult runDetector(const cv::Mat& bgr);  // one inference at a time (detector_mutex_)
  std::unique_ptr<YoloV8Detector> detector_;
  std::mutex detector_mutex_;
  std::future<DetectionResult> pending_;  // asynchronous detection in flight
  std::mutex prefetch_mutex_;             // guards the two below
  std::future<DetectionResult> prefetched_;
  double prefetched_stamp_ = 0;
  std::vector<Detection> latest_detections_;
  std::vector<Detection> previous_frame_detections_;  // DetectorSettings::previous_frame
  DetectionMemory detection_memory_;  // missed detections held for a few frames
  cv::Mat prev_gray_, prev_mask_, prev_depth_;
  FeatureMode last_mode_ = FeatureMode::Point;
  std::optional<MapFileInfo> loaded_map_;
  std::uint64_t first_own_keyframe_id_ = 0;  // keyframes below it came from the loaded map
};

}  // namespace ilslam
