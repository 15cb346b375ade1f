#include "frontend/frame_filter.hpp"

#include <algorithm>
#include <chrono>
#include <opencv2/imgproc.hpp>

#include "core/stopwatch.hpp"

namespace ilslam {

FrameFilter::FrameFilter(const SystemSettings& settings)
    : settings_(settings),
      camera_K_(settings.camera.cameraMatrix()),
      extractor_(settings.orb),
      line_extractor_(settings.lines, settings.camera) {
  if (settings.camera.distorted()) camera_dist_ = settings.camera.distortionCoeffs();
}

FilteredFrame FrameFilter::filter(const cv::Mat& bgr, const cv::Mat& depth, const RegionSource& source,
                                  const std::optional<RigidMotion>& prior, TrackOutput& out) {
  const DynamicSettings& dyn = settings_.dynamic;
  FilteredFrame result;
  result.had_previous_frame = !prev_gray_.empty();
  cv::Mat gray;
  if (bgr.channels() == 3) cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  else gray = bgr;
  std::vector<cv::KeyPoint>& raw = result.keypoints;
  cv::Mat& desc = result.descriptors;
  extractor_.extract(gray, raw, desc);
  std::vector<char>& keep = result.keep;
  keep.assign(raw.size(), 1);
  std::vector<char> in_region(raw.size(), 0);  // inside a dynamic region (step 1)
  cv::Mat mask;
  EpipolarResult epipolar;
  ReprojectionResult reprojection;
  std::vector<Detection> dets;
  // Optical flow back to the previous frame, while the detector may still be running.
  FlowTracks flow;
  if (dyn.enabled && dyn.epipolar) flow = trackToPreviousFrame(prev_gray_, gray, raw);
  // Lines do not depend on the detections: while the detector still works on this frame, extract them ahead when
  // this frame will likely need them (lines always, or the last frame was Point-Line); unused if it turns out not to.
  LineCandidates early;
  const bool likely_point_line = settings_.line_use == LineUse::Always ||
                                 (settings_.line_use == LineUse::Aware && last_mode_ == FeatureMode::PointLine);
  if (source.detector_running && likely_point_line) early = lineCandidates(gray);
  if (dyn.enabled) {
    // The regions before their refinement by depth. Re-extraction is decided on them: how much of the feature
    // budget the objects and their surroundings took, not how much depth gave back (else the refinement would
    // re-extract less and keep fewer static keypoints).
    cv::Mat box_mask;
    DynamicSettings region = dyn;
    region.box_margin_px += source.extra_margin_px;
    // The regions of the detections, refined by depth when set (box_mask: the same detections' whole boxes).
    auto regionMask = [&](const std::vector<Detection>& d, const cv::Mat& boxes) {
      return region.box_depth_margin_m > 0 ? dynamicRegionMask(d, bgr.size(), region, depth) : boxes;
    };
    if (!source.mask.empty()) {
      mask = box_mask = source.mask;
    } else {
      if (source.detections) dets = source.detections();
      // The paper's scheme: each frame is cleaned with the detections of the frame before it (a detector running
      // beside tracking), here deterministic.
      if (source.one_frame_late) std::swap(dets, previous_frame_detections_);
      dets = detection_memory_.update(dets, flow, raw, dyn);
      box_mask = dynamicRegionMask(dets, bgr.size(), region);
      mask = regionMask(dets, box_mask);
    }
    auto removeInRegions = [&] {
      in_region.assign(raw.size(), 0);
      for (std::size_t i = 0; i < raw.size(); ++i) in_region[i] = inMask(mask, raw[i].pt);
      keep.assign(in_region.begin(), in_region.end());
      for (auto& k : keep) k = !k;
      return static_cast<int>(std::count(in_region.begin(), in_region.end(), 1));
    };
    out.removed_by_regions = removeInRegions();
    const int in_boxes = static_cast<int>(
        std::count_if(raw.begin(), raw.end(), [&](const cv::KeyPoint& kp) { return inMask(box_mask, kp.pt); }));
    if (static_cast<int>(raw.size()) - in_boxes < dyn.reextract_below && in_boxes > 0) {
      extractor_.extract(gray, raw, desc, mask);  // the feature budget to the static part only
      out.reextracted = true;
      removeInRegions();  // nothing should fall inside now; kept for corners at the mask's border
      if (dyn.epipolar) flow = trackToPreviousFrame(prev_gray_, gray, raw);  // new keypoints, new flow
    }
    std::vector<char> removed_by_epipolar;
    if (dyn.epipolar) {
      epipolar = epipolarCheck(flow, prev_mask_, raw, keep, dyn);
      if (dyn.moving_region_epipolar) {  // before the check, keep was exactly "not in a region"
        removed_by_epipolar.resize(raw.size());
        for (std::size_t i = 0; i < raw.size(); ++i) removed_by_epipolar[i] = !in_region[i] && !keep[i];
      }
      out.epipolar = epipolar.outcome;
      out.removed_by_epipolar = epipolar.removed;
    }
    if (dyn.epipolar && dyn.reprojection) {
      reprojection = reprojectionCheck(flow, prev_depth_, prev_mask_, camera_K_, camera_dist_, raw, keep, dyn, prior,
                                       removed_by_epipolar);
      out.removed_by_reprojection = reprojection.removed;
      // Held moving regions whose keypoints now move with the camera were false ones (blur or noise made static
      // keypoints look alike off the motion once): released, and their keypoints on the motion come back.
      std::vector<Detection> held_moving;
      for (const auto& d : dets)
        if (d.class_name == kMovingClass) held_moving.push_back(d);
      if (!held_moving.empty() && reprojection.checked && source.mask.empty()) {
        std::vector<char> consistent;
        const std::vector<char> with_camera = regionsMovingWithCamera(held_moving, flow, prev_depth_, camera_K_,
                                                                      camera_dist_, raw, reprojection, dyn, consistent);
        std::vector<Detection> released;
        for (std::size_t r = 0; r < held_moving.size(); ++r)
          if (with_camera[r]) released.push_back(held_moving[r]);
        if (!released.empty()) {
          detection_memory_.release(released);
          // The frame's detections as given to the removal, released ones included: fed back as input (a
          // detections file), they give the same frame.
          if (settings_.collect_removal_details) out.detections = dets;
          std::erase_if(dets, [&](const Detection& d) {
            return std::any_of(released.begin(), released.end(), [&](const Detection& r) { return r.box == d.box; });
          });
          mask = regionMask(dets, dynamicRegionMask(dets, bgr.size(), region));
          for (std::size_t i = 0; i < raw.size(); ++i)
            if (in_region[i] && consistent[i] && !inMask(mask, raw[i].pt))
              keep[i] = 1, in_region[i] = 0, --out.removed_by_regions;
          out.regions_released = static_cast<int>(released.size());
        }
      }
      // A group of keypoints moving alike is an object the detector missed: its region goes, and is held.
      const std::vector<Detection> movers = movingRegions(reprojection, dyn, gray);
      if (!movers.empty() && source.mask.empty()) {
        mask = mask | dynamicRegionMask(movers, bgr.size(), dyn, depth);
        for (std::size_t i = 0; i < raw.size(); ++i)
          if (keep[i] && inMask(mask, raw[i].pt)) keep[i] = 0, ++out.removed_by_reprojection;
        detection_memory_.hold(movers);
        if (settings_.collect_removal_details) out.moving_regions = movers;
      }
    }
  }
  // The feature-aware decision on the points that survived, then lines for a Point-Line frame.
  std::vector<cv::Point2f> kept_points;
  for (std::size_t i = 0; i < raw.size(); ++i)
    if (keep[i]) kept_points.push_back(raw[i].pt);
  out.quality = computeFeatureQuality(kept_points, gray.size(), settings_.quality);
  out.mode = decideMode(settings_.line_use, out.quality.score, settings_.quality.threshold);
  if (out.mode == FeatureMode::PointLine) {
    if (!early.ready) early = lineCandidates(gray);
    result.lines = staticLines(std::move(early), depth, mask, epipolar, reprojection, out);
  }
  last_mode_ = out.mode;
  if (dyn.enabled) {  // owned copies: the caller may reuse its buffers (every camera driver does)
    prev_gray_ = gray.data == bgr.data ? gray.clone() : gray;
    prev_mask_ = mask.data == source.mask.data ? mask.clone() : mask;
    prev_depth_ = depth.clone();
    result.depth = prev_depth_;
    result.mask = prev_mask_;
  } else {
    result.depth = depth.clone();
  }
  if (settings_.collect_removal_details && out.detections.empty()) out.detections = dets;
  if (settings_.collect_removal_details) out.dynamic_mask = mask;
  out.keypoints = static_cast<int>(raw.size());
  if (settings_.collect_removal_details) {
    in_region.resize(raw.size(), 0);
    for (std::size_t i = 0; i < raw.size(); ++i) {
      out.raw_points.push_back(raw[i].pt);
      out.removal.push_back(keep[i]        ? KeypointFate::Kept
                            : in_region[i] ? KeypointFate::InRegion
                                           : KeypointFate::Geometric);
    }
  }
  return result;
}

FrameFilter::LineCandidates FrameFilter::lineCandidates(const cv::Mat& gray) const {
  const auto t0 = std::chrono::steady_clock::now();
  LineCandidates c;
  c.lines = line_extractor_.extract(gray);
  const DynamicSettings& dyn = settings_.dynamic;
  if (dyn.enabled && dyn.epipolar && !prev_gray_.empty())
    c.flow = trackToPreviousFrame(prev_gray_, gray, lineSamplePoints(c.lines));
  c.ms = msSince(t0);
  c.ready = true;
  return c;
}

std::vector<LineFeature> FrameFilter::staticLines(LineCandidates candidates, const cv::Mat& depth, const cv::Mat& mask,
                                                  const EpipolarResult& epipolar,
                                                  const ReprojectionResult& reprojection, TrackOutput& out) const {
  const auto t0 = std::chrono::steady_clock::now();
  const DynamicSettings& dyn = settings_.dynamic;
  std::vector<LineFeature>& all = candidates.lines;
  std::vector<LineRemoval> removal(all.size(), LineRemoval::Kept);
  if (dyn.enabled) {
    for (std::size_t i = 0; i < all.size(); ++i)
      if (samplesInMask(all[i], mask) >= settings_.line_epipolar.min_samples) removal[i] = LineRemoval::Region;
    if (!candidates.flow.empty()) {
      out.lines_removed_by_epipolar =
          epipolarCheckLines(all, candidates.flow, epipolar, dyn, settings_.line_epipolar, removal);
      out.lines_removed_by_epipolar +=
          reprojectionCheckLines(all, candidates.flow, prev_depth_, camera_K_, camera_dist_, reprojection, dyn,
                                 settings_.line_epipolar, removal);
    }
  }
  std::vector<LineFeature> kept;
  for (std::size_t i = 0; i < all.size(); ++i) {
    out.lines_removed_by_regions += removal[i] == LineRemoval::Region;
    if (settings_.collect_removal_details) {
      out.line_segments.emplace_back(all[i].raw_samples[0], all[i].raw_samples[4]);
      out.line_status.push_back(removal[i] == LineRemoval::Kept     ? LineFate::Kept
                                : removal[i] == LineRemoval::Region ? LineFate::InRegion
                                                                    : LineFate::Geometric);
    }
    if (removal[i] != LineRemoval::Kept) continue;
    line_extractor_.attachDepth(all[i], depth);
    out.lines_with_3d += all[i].has_3d;
    kept.push_back(all[i]);
  }
  out.lines_extracted = static_cast<int>(all.size());
  out.lines_ms = candidates.ms + msSince(t0);
  return kept;
}

}  // namespace ilslam
