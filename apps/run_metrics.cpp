#include "run_metrics.hpp"

#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>

#include "dynamic/line_filter.hpp"
#include "eval/statistics.hpp"

namespace ilslam::cli {

namespace {

double peakMemoryMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // kilobytes on Linux
}

}  // namespace

double Series::mean() const { return summarize(values_).mean; }

Timing Series::timing() const {
  const ErrorStatistics s = summarize(values_);
  return {s.median, s.mean};
}

void FrameRecords::addFrame(double timestamp, const TrackOutput& out, bool dynamic_enabled) {
  modes.push_back({timestamp, out.quality, out.mode});
  lines_ms.add(out.lines_ms);
  if (out.mode == FeatureMode::PointLine) {
    pl_lines_ms.add(out.lines_ms);
    pl_lines.add(out.lines_extracted);
    pl_lines_3d.add(out.lines_with_3d);
    pl_line_inliers.add(out.line_inliers);
    pl_lines_removed_regions.add(out.lines_removed_by_regions);
    pl_lines_removed_epipolar.add(out.lines_removed_by_epipolar);
  }
  if (out.detection_ran) detector_ms.add(out.detector_ms);
  removed_regions.add(out.removed_by_regions);
  moving_regions_released += out.regions_released;
  removed_epipolar.add(out.removed_by_epipolar);
  removed_reprojection.add(out.removed_by_reprojection);
  if (dynamic_enabled) epipolar_outcomes[toString(out.epipolar)]++;
}

void FrameRecords::addTimes(double timestamp, const TrackOutput& out, double ms) {
  frame_ms.add(ms);
  log.add(timestamp, out, ms);
  extraction_ms.add(out.extraction_ms);
  tracking_ms.add(out.tracking_ms);
  extraction_tracking_ms.add(out.extraction_ms + out.tracking_ms);
}

void FrameRecords::scoreRemoval(const TrackOutput& out, const cv::Mat& mask) {
  // Lines: on a person when 3 of their 5 samples are.
  for (std::size_t k = 0; k < out.line_segments.size(); ++k) {
    LineFeature l;
    l.raw_samples = segmentSamples(out.line_segments[k].first, out.line_segments[k].second);
    const bool dynamic = samplesInMask(l, mask) >= 3;
    const LineFate status = out.line_status[k];
    const bool by_epipolar = status == LineFate::Geometric;
    LineRemovalQuality& q = line_removal;
    ++q.lines;
    q.dynamic += dynamic;
    q.dynamic_removed += dynamic && (by_epipolar || status == LineFate::InRegion);
    if (by_epipolar) ++q.removed_epipolar, q.removed_epipolar_static += !dynamic;
  }
  for (std::size_t k = 0; k < out.raw_points.size(); ++k) {
    const int x = std::clamp(cvRound(out.raw_points[k].x), 0, mask.cols - 1),
              y = std::clamp(cvRound(out.raw_points[k].y), 0, mask.rows - 1);
    const bool dynamic = mask.at<uint8_t>(y, x) != 0;
    RemovalQuality& q = removal;
    ++q.keypoints;
    q.dynamic += dynamic;
    q.dynamic_removed += dynamic && out.removal[k] != KeypointFate::Kept;
    if (out.removal[k] == KeypointFate::InRegion) ++q.removed_step1, q.removed_step1_static += !dynamic;
    if (out.removal[k] == KeypointFate::Geometric) ++q.removed_step2, q.removed_step2_static += !dynamic;
  }
}

void summariseFrames(const FrameRecords& r, bool scored_removal, RunSummary& s) {
  s.extraction = r.extraction_ms.timing();
  s.tracking = r.tracking_ms.timing();
  s.extraction_tracking = r.extraction_tracking_ms.timing();
  s.frame = r.frame_ms.timing();
  s.peak_memory_mb = peakMemoryMb();
  s.detector = r.detector_ms.timing();
  s.mean_removed_step1 = r.removed_regions.mean();
  s.mean_removed_step2 = r.removed_epipolar.mean();
  s.mean_removed_step2b = r.removed_reprojection.mean();
  s.moving_regions_released = r.moving_regions_released;
  s.epipolar_outcomes = r.epipolar_outcomes;
  if (scored_removal) s.removal = r.removal;
  if (scored_removal && r.line_removal.lines > 0) s.line_removal = r.line_removal;
  s.modes = r.modes;
  s.point_line_frames = r.pl_lines_ms.size();
  s.lines_ms_per_frame = r.lines_ms.mean();
  s.lines_ms_point_line = r.pl_lines_ms.timing();
  s.lines_per_pl_frame = r.pl_lines.mean();
  s.lines_3d_per_pl_frame = r.pl_lines_3d.mean();
  s.line_inliers_per_pl_frame = r.pl_line_inliers.mean();
  s.lines_removed_regions_per_pl_frame = r.pl_lines_removed_regions.mean();
  s.lines_removed_epipolar_per_pl_frame = r.pl_lines_removed_epipolar.mean();
}

void evaluateTrajectory(const Trajectory& camera, const std::vector<int>& camera_maps, const RunInputs& in,
                        const std::vector<double>& fed_stamps, RunSummary& s) {
  Trajectory longest;  // the frames of the atlas map with the most frames
  std::map<int, std::size_t> frames_of;
  for (int m : camera_maps) ++frames_of[m];
  for (const auto& [m, count] : frames_of)
    if (count > s.longest_map_frames) s.longest_map = m, s.longest_map_frames = count;
  for (std::size_t k = 0; k < camera.size() && k < camera_maps.size(); ++k)
    if (camera_maps[k] == s.longest_map) longest.push_back(camera[k]);
  const auto& gt = in.ground_truth;
  if (gt && camera.size() >= 3) {
    try {
      s.ate = computeAte(*gt, camera);
      s.rpe = computeRpe(*gt, camera);
      if (longest.size() >= 3 && longest.size() < camera.size()) s.ate_longest_map = computeAte(*gt, longest);
    } catch (const std::invalid_argument& e) {
      spdlog::warn("evaluation against {} failed: {}", in.dataset.groundTruth()->string(), e.what());
    }
  }
  if (gt) {
    s.loop_errors = placeMatchErrors(s.stats.loop.loops, *gt);
    s.merge_errors = placeMatchErrors(s.stats.loop.merges, *gt);
  }
  if (!in.gaps.empty() && in.dataset.size() > 0)
    s.kidnaps = gapRecoveries(in.gaps, in.dataset.record(0).rgb_stamp, fed_stamps, s.stats.relocalisation_stamps,
                              s.stats.map_start_stamps, camera, gt ? *gt : Trajectory{});
}

}  // namespace ilslam::cli
