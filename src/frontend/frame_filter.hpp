#pragma once
// The per-frame front end before tracking: ORB extraction, removal of keypoints on moving objects (dynamic regions
// from the detections, held and refined by depth, then the epipolar and reprojection checks, moving regions the
// detector missed), the feature-aware decision (Q, paper Eq. 1-2) and, in Point-Line frames, the static lines with
// depth. It keeps the previous frame the geometric checks compare with. Detection itself stays with the caller
// (System runs the detector on its own threads): the filter asks for the frame's detections once its own work that
// does not need them (features, flow, early lines) is done, so that the two overlap.
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "aware/feature_quality.hpp"
#include "dynamic/detection_memory.hpp"
#include "dynamic/dynamic_filter.hpp"
#include "dynamic/line_filter.hpp"
#include "feature/line_extractor.hpp"
#include "feature/orb_extractor.hpp"
#include "ilslam/system.hpp"

namespace ilslam {

// Where a frame's dynamic regions come from.
struct RegionSource {
  cv::Mat mask;  // a ready dynamic mask (CV_8U, non-zero = dynamic), used as it is; else the detections below
  // The frame's detections; called once, after the features are extracted (it may wait for a detector). Null: none.
  std::function<std::vector<Detection>()> detections;
  bool detector_running = false;  // detections() waits for a detector: do the work that does not need them first
  double extra_margin_px = 0;     // the detections are of an earlier frame (asynchronous detection): grow the boxes
  bool one_frame_late = false;    // apply them to the next frame instead (DetectorSettings::previous_frame)
};

// A frame after the filter: every extracted keypoint with its descriptor, which of them are static (keep), and what
// tracking needs besides. TrackOutput gets the counts and, with collect_removal_details, the per-feature fates.
struct FilteredFrame {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  std::vector<char> keep;           // 1: static, goes to tracking
  cv::Mat depth;                    // the frame's depth, owned (the caller may reuse its buffer)
  cv::Mat mask;                     // the dynamic mask, owned (empty without dynamic removal)
  std::vector<LineFeature> lines;   // Point-Line frames: the static lines, with depth where it fits them
  bool had_previous_frame = false;  // the geometric checks had a frame to compare with
};

class FrameFilter {
 public:
  explicit FrameFilter(const SystemSettings& settings);

  // bgr: the colour image, depth: CV_32F metres; prior: the camera's predicted motion since the previous frame
  // (tracking's motion model), for the reprojection check. Fills out's removal counts, mode, quality, lines and,
  // with collect_removal_details, the per-keypoint and per-line fates, detections, moving regions and mask.
  FilteredFrame filter(const cv::Mat& bgr, const cv::Mat& depth, const RegionSource& regions,
                       const std::optional<RigidMotion>& prior, TrackOutput& out);

  const OrbExtractor& orb() const { return extractor_; }

 private:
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
  std::vector<LineFeature> staticLines(LineCandidates candidates, const cv::Mat& depth, const cv::Mat& mask,
                                       const EpipolarResult& epipolar, const ReprojectionResult& reprojection,
                                       TrackOutput& out) const;

  const SystemSettings& settings_;  // the System's, which outlives the filter
  cv::Mat camera_K_, camera_dist_;  // for the geometric checks on raw pixels (dist empty: undistorted camera)
  OrbExtractor extractor_;
  LineExtractor line_extractor_;
  DetectionMemory detection_memory_;                  // missed detections held for a few frames
  std::vector<Detection> previous_frame_detections_;  // RegionSource::one_frame_late
  cv::Mat prev_gray_, prev_mask_, prev_depth_;
  FeatureMode last_mode_ = FeatureMode::Point;
};

}  // namespace ilslam
