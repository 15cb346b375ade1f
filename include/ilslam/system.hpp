#pragma once
// The ilslam SLAM system: feed RGB-D frames, get camera poses. Tracking runs on the caller's thread; local
// mapping on its own (or inline in deterministic mode). See README "Library use".
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/pose.hpp"
#include "feature/orb_extractor.hpp"
#include "io/camera.hpp"
#include "mapping/local_mapper.hpp"
#include "track/tracker.hpp"

namespace ilslam {

struct SystemSettings {
  PinholeCamera camera = tumCameraPreset("fr3");
  OrbSettings orb;
  TrackingSettings tracking;
  MappingSettings mapping;
  double virtual_baseline_m = 0.08;  // bf = fx * this (ORB-SLAM's TUM settings use bf = 40 at fx = 517)
  double depth_threshold_m = 3.0;    // points farther than this are not created from depth
  bool deterministic = false;        // local mapping inline after each frame: the same input gives the same output

  // Reads the `camera:` map (or ORB-SLAM keys) plus optional `orb:`, `tracking:`, `mapping:` and `rgbd:` maps.
  static SystemSettings load(const std::filesystem::path& file);
  std::string toYaml() const;
};

struct TrackOutput {
  TrackingState state = TrackingState::NotInitialized;
  Eigen::Isometry3d T_wc = Eigen::Isometry3d::Identity();  // camera-to-world
  bool keyframe = false;
  int inliers = 0;
  double extraction_ms = 0, tracking_ms = 0, mapping_ms = 0;
};

struct SystemStats {
  std::size_t frames = 0, frames_tracked = 0, keyframes = 0, map_points = 0;
  int lost_events = 0, relocalisations = 0;
  MappingStats mapping;
};

class System {
 public:
  explicit System(const SystemSettings& settings);
  ~System();
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  // bgr: CV_8UC3; depth: CV_32F metres (0 = none), registered to the colour image; timestamp in seconds.
  // dynamic_mask (optional, CV_8U, non-zero = dynamic): keypoints there are removed before tracking.
  // Throws std::invalid_argument for empty or mismatched images.
  TrackOutput track(const cv::Mat& bgr, const cv::Mat& depth, double timestamp, const cv::Mat& dynamic_mask = cv::Mat());
  // Finishes the local mapper's queue and joins it; idempotent (the destructor calls it).
  void shutdown();

  // Every tracked frame, camera-to-world, composed with the final pose of its reference keyframe.
  Trajectory cameraTrajectory() const;
  Trajectory keyFrameTrajectory() const;
  SystemStats stats() const;
  const SystemSettings& settings() const { return settings_; }

 private:
  Eigen::Isometry3d keyFramePose(const KeyFrame* kf) const;  // T_cw, also for culled keyframes

  SystemSettings settings_;
  SensorModel sensor_;
  OrbExtractor extractor_;
  std::unique_ptr<Map> map_;
  std::unique_ptr<LocalMapper> mapper_;
  std::unique_ptr<Tracker> tracker_;
  std::uint64_t next_frame_id_ = 0;
  bool shut_down_ = false;
};

}  // namespace ilslam
