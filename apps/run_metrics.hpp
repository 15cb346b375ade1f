#pragma once
// The figures of a run: what the frame loop records per frame (FrameRecords), turned into RunSummary's timings and
// means; removal of keypoints and lines against the sim's masks; ATE, RPE and the kidnap recoveries.
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "report/run_outputs.hpp"
#include "run_inputs.hpp"
#include "run_pipeline.hpp"

namespace ilslam::cli {

// Values collected one per frame: their count, sum, mean and median (eval/statistics.hpp's definitions).
class Series {
 public:
  void add(double v) { values_.push_back(v); }
  std::size_t size() const { return values_.size(); }
  double mean() const;    // 0 when empty
  Timing timing() const;  // median and mean; zeros when empty

 private:
  std::vector<double> values_;
};

// What the frame loop keeps of each tracked frame.
struct FrameRecords {
  // Every tracked frame.
  Series extraction_ms, tracking_ms, extraction_tracking_ms, frame_ms, lines_ms;
  Series removed_regions, removed_epipolar, removed_reprojection;
  Series detector_ms;  // the frames the detector ran on
  // The Point-Line frames.
  Series pl_lines_ms, pl_lines, pl_lines_3d, pl_line_inliers, pl_lines_removed_regions, pl_lines_removed_epipolar;
  std::size_t moving_regions_released = 0;
  std::map<std::string, std::size_t> epipolar_outcomes;  // with dynamic removal on
  std::vector<FrameModeRecord> modes;
  RemovalQuality removal;  // against the sim's masks (RunSetup::masks)
  LineRemovalQuality line_removal;
  FrameLog log;  // OUT/frames.csv

  // The frame's modes, lines and removal (the figures that are not times).
  void addFrame(double timestamp, const TrackOutput& out, bool dynamic_enabled);
  // The frame's times, once it is through (frame_ms: from before tracking to now).
  void addTimes(double timestamp, const TrackOutput& out, double frame_ms);
  // The frame's keypoints and lines against its mask of people (non-zero: a person).
  void scoreRemoval(const TrackOutput& out, const cv::Mat& mask);
};

// Timings, means per frame, removal quality (when the masks were there) and peak memory into the summary.
void summariseFrames(const FrameRecords& r, bool scored_removal, RunSummary& s);
// ATE and RPE against the ground truth (over every posed frame, and over the atlas map with the most frames), and
// per gap how tracking came back, per loop and merge how right it was. fed_stamps: the stamps of the frames given to
// the system.
void evaluateTrajectory(const Trajectory& camera, const std::vector<int>& camera_maps, const RunInputs& in,
                        const std::vector<double>& fed_stamps, RunSummary& s);

}  // namespace ilslam::cli
