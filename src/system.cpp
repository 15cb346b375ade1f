#include "ilslam/system.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "io/errors.hpp"

namespace ilslam {
namespace {

// A pose change in the form the reprojection check takes (OpenCV rotation vector and translation).
RigidMotion rigidMotionOf(const Eigen::Isometry3d& T) {
  cv::Mat R, rvec;
  cv::eigen2cv(Eigen::Matrix3d(T.rotation()), R);
  cv::Rodrigues(R, rvec);
  const Eigen::Vector3d t = T.translation();
  return {cv::Vec3d(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)), cv::Vec3d(t.x(), t.y(), t.z())};
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

SensorModel makeSensor(const SystemSettings& s, const OrbExtractor& orb) {
  SensorModel m;
  m.camera = s.camera;
  m.bf = s.camera.fx * s.virtual_baseline_m;
  m.depth_threshold = s.depth_threshold_m;
  m.disparity_sigma_px = s.disparity_sigma_px;
  m.depth_relative_error = s.depth_relative_error;
  m.scales = orb.scales();
  m.sigma2 = orb.sigma2();
  m.inv_sigma2 = orb.invSigma2();
  m.levels = s.orb.levels;
  m.log_scale_factor = std::log(s.orb.scale_factor);
  m.min_x = 0, m.max_x = s.camera.width, m.min_y = 0, m.max_y = s.camera.height;
  if (s.camera.distorted()) {  // bounds of the undistorted image
    std::vector<cv::Point2f> corners{{0, 0}, {float(s.camera.width), 0}, {0, float(s.camera.height)},
                                     {float(s.camera.width), float(s.camera.height)}},
        und;
    cv::undistortPoints(corners, und, s.camera.cameraMatrix(), s.camera.distortionCoeffs(), cv::noArray(),
                        s.camera.cameraMatrix());
    m.min_x = std::min(und[0].x, und[2].x), m.max_x = std::max(und[1].x, und[3].x);
    m.min_y = std::min(und[0].y, und[1].y), m.max_y = std::max(und[2].y, und[3].y);
  }
  return m;
}

}  // namespace

SystemSettings SystemSettings::load(const std::filesystem::path& file) {
  SystemSettings s;
  s.camera = loadCameraSettings(file);
  YAML::Node root;
  try {
    root = YAML::Load(readSettingsText(file));
  } catch (const YAML::Exception& e) {
    throw InputError(file, e.mark.line + 1, "invalid YAML: " + e.msg);
  }
  // A default-constructed YAML::Node is a defined null, not "absent": test the section and the key apart.
  auto lookup = [&](const char* section, const char* key) {
    const YAML::Node& croot = root;
    if (!croot[section]) return YAML::Node();
    const YAML::Node n = croot[section][key];
    return !n || n.IsNull() ? YAML::Node() : n;
  };
  auto get = [&](const char* section, const char* key, auto& value) {
    const YAML::Node n = lookup(section, key);
    if (n.IsNull()) return;
    try {
      value = n.as<std::decay_t<decltype(value)>>();
    } catch (const YAML::Exception&) {
      throw InputError(file, n.Mark().line + 1, fmt::format("key '{}.{}' has a wrong type", section, key));
    }
  };
  // A value named by a word: `parse` throws std::invalid_argument saying what it accepts.
  auto getParsed = [&](const char* section, const char* key, auto parse, auto& value) {
    std::string word;
    get(section, key, word);
    if (word.empty()) return;
    try {
      value = parse(word);
    } catch (const std::invalid_argument& e) {
      throw InputError(file, lookup(section, key).Mark().line + 1, e.what());
    }
  };
  get("orb", "features", s.orb.features);
  get("orb", "scale_factor", s.orb.scale_factor);
  get("orb", "levels", s.orb.levels);
  get("orb", "fast_threshold", s.orb.fast_threshold);
  get("orb", "fast_min_threshold", s.orb.fast_min_threshold);
  get("tracking", "max_frames_between_keyframes", s.tracking.max_frames_between_keyframes);
  get("tracking", "min_local_map_inliers", s.tracking.min_local_map_inliers);
  get("tracking", "local_map_radius", s.tracking.local_map_radius);
  get("mapping", "ba_window", s.mapping.ba_window);
  get("mapping", "triangulation_neighbours", s.mapping.triangulation_neighbours);
  get("mapping", "redundancy", s.mapping.redundancy);
  get("rgbd", "virtual_baseline_m", s.virtual_baseline_m);
  get("rgbd", "disparity_sigma_px", s.disparity_sigma_px);
  get("rgbd", "depth_relative_error", s.depth_relative_error);
  get("rgbd", "depth_threshold_m", s.depth_threshold_m);
  get("dynamic", "enabled", s.dynamic.enabled);
  get("dynamic", "min_score", s.dynamic.min_score);
  get("dynamic", "use_masks", s.dynamic.use_masks);
  get("dynamic", "box_depth_margin_m", s.dynamic.box_depth_margin_m);
  get("dynamic", "box_depth_edge_px", s.dynamic.box_depth_edge_px);
  get("dynamic", "reextract_below", s.dynamic.reextract_below);
  get("dynamic", "hold_frames", s.dynamic.hold_frames);
  get("dynamic", "hold_grow_px", s.dynamic.hold_grow_px);
  get("dynamic", "epipolar", s.dynamic.epipolar);
  get("dynamic", "epipolar_threshold_px", s.dynamic.epipolar_threshold_px);
  get("dynamic", "reprojection", s.dynamic.reprojection);
  get("dynamic", "reprojection_threshold_px", s.dynamic.reprojection_threshold_px);
  get("dynamic", "prior_gate_px", s.dynamic.prior_gate_px);
  get("dynamic", "moving_region_min_points", s.dynamic.moving_region_min_points);
  get("dynamic", "moving_region_epipolar", s.dynamic.moving_region_epipolar);
  get("dynamic", "moving_region_min_conditioning", s.dynamic.moving_region_min_conditioning);
  if (root["dynamic"] && root["dynamic"]["classes"]) {
    s.dynamic.classes.clear();
    for (const auto& c : root["dynamic"]["classes"]) {
      const auto name = c.as<std::string>();
      if (cocoClassIndex(name) < 0)
        throw InputError(file, c.Mark().line + 1, "dynamic.classes: '" + name + "' is not a COCO class name");
      s.dynamic.classes.insert(name);
    }
  }
  std::string model;
  get("detector", "model", model);
  if (!model.empty()) s.detector.model = model;
  get("detector", "backend", s.detector.backend);
  get("detector", "input_size", s.detector.input_size);
  get("detector", "confidence", s.detector.confidence);
  get("detector", "nms_iou", s.detector.nms_iou);
  get("detector", "asynchronous", s.detector.asynchronous);
  get("detector", "async_margin_px", s.detector.async_margin_px);
  getParsed("lines", "use", parseLineUse, s.line_use);
  get("lines", "c_base", s.quality.c_base);
  get("lines", "threshold", s.quality.threshold);
  get("lines", "sub_grid", s.quality.sub_grid);
  get("lines", "min_length_px", s.lines.min_length_px);
  get("lines", "half_resolution", s.lines.half_resolution);
  get("lines", "max_lines", s.lines.max_lines);
  get("lines", "match_threshold", s.lines.match_threshold);
  get("lines", "ratio", s.lines.ratio);
  get("lines", "window_px", s.lines.window_px);
  get("lines", "keyframe_after_frames", s.lines.keyframe_after_frames);
  get("lines", "weight_length", s.lines.weight_length);
  get("lines", "weight_angle", s.lines.weight_angle);
  get("lines", "weight_response", s.lines.weight_response);
  get("lines", "sigma_px", s.line_optimisation.sigma_px);
  getParsed("lines", "residual", parseLineResidualKind, s.line_optimisation.kind);
  if (s.quality.c_base <= 0 || s.quality.sub_grid < 1 || s.lines.min_length_px < 0 ||
      s.line_optimisation.sigma_px <= 0 || s.lines.keyframe_after_frames < 0)
    throw InputError(file, 0,
                     "lines: c_base and sigma_px must be > 0, sub_grid >= 1, min_length_px and keyframe_after_frames >= 0");
  // ORB-SLAM keys users already have.
  if (root["ORBextractor.nFeatures"]) s.orb.features = root["ORBextractor.nFeatures"].as<int>();
  if (root["ORBextractor.scaleFactor"]) s.orb.scale_factor = root["ORBextractor.scaleFactor"].as<double>();
  if (root["ORBextractor.nLevels"]) s.orb.levels = root["ORBextractor.nLevels"].as<int>();
  if (root["ORBextractor.iniThFAST"]) s.orb.fast_threshold = root["ORBextractor.iniThFAST"].as<int>();
  if (root["ORBextractor.minThFAST"]) s.orb.fast_min_threshold = root["ORBextractor.minThFAST"].as<int>();
  if (s.orb.features < 100 || s.orb.levels < 1 || s.orb.scale_factor <= 1.0)
    throw InputError(file, 0, "orb: features must be >= 100, levels >= 1 and scale_factor > 1");
  return s;
}

std::string SystemSettings::toYaml() const {
  std::string classes;
  for (const auto& c : dynamic.classes) classes += (classes.empty() ? "" : ", ") + ("\"" + c + "\"");
  const std::string dyn = fmt::format(
      "dynamic:\n  enabled: {}\n  classes: [{}]\n  min_score: {}\n  use_masks: {}\n  box_depth_margin_m: {}\n"
      "  box_depth_edge_px: {}\n  reextract_below: {}\n  hold_frames: {}\n  hold_grow_px: {}\n"
      "  epipolar: {}\n"
      "  epipolar_threshold_px: {}\n  reprojection: {}\n  reprojection_threshold_px: {}\n  prior_gate_px: {}\n"
      "  moving_region_min_points: {}\n  moving_region_epipolar: {}\n  moving_region_min_conditioning: {}\ndetector:\n  model: \"{}\"\n  backend: {}\n  input_size: {}\n  confidence: {}\n"
      "  nms_iou: {}\n  asynchronous: {}\n  async_margin_px: {}\n",
      dynamic.enabled, classes, dynamic.min_score, dynamic.use_masks, dynamic.box_depth_margin_m,
      dynamic.box_depth_edge_px, dynamic.reextract_below, dynamic.hold_frames, dynamic.hold_grow_px,
      dynamic.epipolar, dynamic.epipolar_threshold_px, dynamic.reprojection, dynamic.reprojection_threshold_px,
      dynamic.prior_gate_px, dynamic.moving_region_min_points, dynamic.moving_region_epipolar,
      dynamic.moving_region_min_conditioning, detector.model.string(), detector.backend,
      detector.input_size, detector.confidence, detector.nms_iou,
      detector.asynchronous, detector.async_margin_px);
  const std::string lin = fmt::format(
      "lines:\n  use: {}\n  c_base: {}\n  threshold: {}\n  sub_grid: {}\n  min_length_px: {}\n  half_resolution: {}\n"
      "  max_lines: {}\n  match_threshold: {}\n  ratio: {}\n  window_px: {}\n  weight_length: {}\n  weight_angle: {}\n"
      "  weight_response: {}\n  residual: {}\n  sigma_px: {}\n  keyframe_after_frames: {}\n",
      toString(line_use), quality.c_base, quality.threshold, quality.sub_grid, lines.min_length_px, lines.half_resolution,
      lines.max_lines, lines.match_threshold, lines.ratio, lines.window_px, lines.weight_length, lines.weight_angle,
      lines.weight_response, toString(line_optimisation.kind), line_optimisation.sigma_px, lines.keyframe_after_frames);
  return dyn + lin + cameraSettingsYaml(camera) +
         fmt::format("orb:\n  features: {}\n  scale_factor: {}\n  levels: {}\n  fast_threshold: {}\n"
                     "  fast_min_threshold: {}\ntracking:\n  max_frames_between_keyframes: {}\n"
                     "  min_local_map_inliers: {}\n  local_map_radius: {}\nmapping:\n  ba_window: {}\n"
                     "  triangulation_neighbours: {}\n  redundancy: {}\nrgbd:\n  virtual_baseline_m: {}\n"
                     "  depth_threshold_m: {}\n  disparity_sigma_px: {}\n  depth_relative_error: {}\ndeterministic: {}\n",
                     orb.features, orb.scale_factor, orb.levels, orb.fast_threshold, orb.fast_min_threshold,
                     tracking.max_frames_between_keyframes, tracking.min_local_map_inliers, tracking.local_map_radius,
                     mapping.ba_window, mapping.triangulation_neighbours, mapping.redundancy, virtual_baseline_m,
                     depth_threshold_m, disparity_sigma_px, depth_relative_error, deterministic);
}

System::System(const SystemSettings& settings)
    : settings_(settings), extractor_(settings.orb), line_extractor_(settings.lines, settings.camera) {
  settings_.camera.validate();
  sensor_ = makeSensor(settings_, extractor_);
  camera_K_ = settings_.camera.cameraMatrix();
  if (settings_.camera.distorted()) camera_dist_ = settings_.camera.distortionCoeffs();
  map_ = std::make_unique<Map>();
  settings_.mapping.lines = settings_.lines;
  settings_.mapping.line_optimisation = settings_.line_optimisation;
  mapper_ = std::make_unique<LocalMapper>(*map_, settings_.mapping, !settings_.deterministic);
  tracker_ = std::make_unique<Tracker>(*map_, *mapper_, settings_.tracking, settings_.lines, settings_.line_optimisation);
  if (settings_.dynamic.enabled && !settings_.detector.model.empty()) {
    YoloSettings y;
    y.model = settings_.detector.model;
    y.backend = settings_.detector.backend;
    y.input_size = settings_.detector.input_size;
    y.confidence = settings_.detector.confidence;
    y.nms_iou = settings_.detector.nms_iou;
    y.threads = settings_.detector.threads;
    for (const auto& c : settings_.dynamic.classes) y.classes.insert(cocoClassIndex(c));
    detector_ = std::make_unique<YoloV8Detector>(y);
  }
}

System::~System() { shutdown(); }

System::DetectionResult System::runDetector(const cv::Mat& bgr) {
  std::lock_guard<std::mutex> lock(detector_mutex_);
  const auto t0 = std::chrono::steady_clock::now();
  auto dets = detector_->detect(bgr);
  return {std::move(dets), msSince(t0)};
}

void System::prefetchDetection(const cv::Mat& bgr, double timestamp) {
  if (!settings_.dynamic.enabled || !detector_ || settings_.detector.asynchronous || shut_down_ || bgr.empty()) return;
  std::future<DetectionResult> dropped;  // declared before the lock: waited for after it is released
  std::lock_guard<std::mutex> lock(prefetch_mutex_);
  dropped = std::move(prefetched_);
  prefetched_ = std::async(std::launch::async, [this, image = bgr] { return runDetector(image); });
  prefetched_stamp_ = timestamp;
}

void System::shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  if (pending_.valid()) pending_.wait();
  {
    std::lock_guard<std::mutex> lock(prefetch_mutex_);
    if (prefetched_.valid()) prefetched_.wait();
  }
  mapper_->shutdown();
}

TrackOutput System::track(const cv::Mat& bgr, const cv::Mat& depth, double timestamp, const FrameInput& input) {
  if (shut_down_) throw std::logic_error("System::track called after shutdown()");
  if (bgr.empty() || depth.empty()) throw std::invalid_argument("System::track: empty colour or depth image");
  if (bgr.size() != depth.size() || depth.type() != CV_32FC1)
    throw std::invalid_argument(fmt::format("System::track: depth must be CV_32F of the colour image's size ({}x{})",
                                            bgr.cols, bgr.rows));
  if (bgr.cols != settings_.camera.width || bgr.rows != settings_.camera.height)
    throw std::invalid_argument(fmt::format("System::track: image is {}x{} but the camera is {}x{}", bgr.cols, bgr.rows,
                                            settings_.camera.width, settings_.camera.height));
  TrackOutput out;
  const DynamicSettings& dyn = settings_.dynamic;
  const bool unchecked_frame = prev_gray_.empty();  // no previous frame for the geometric checks
  auto detect = [this](cv::Mat image) { return runDetector(image); };
  // Detection runs on its own thread while ORB features are extracted on this one (or was started ahead by
  // prefetchDetection).
  std::future<DetectionResult> sync_detection, dropped;
  const bool use_detector = dyn.enabled && detector_ && !input.detections && input.dynamic_mask.empty();
  if (use_detector && !settings_.detector.asynchronous) {
    {
      std::lock_guard<std::mutex> lock(prefetch_mutex_);
      if (prefetched_.valid() && prefetched_stamp_ == timestamp) sync_detection = std::move(prefetched_);
      else dropped = std::move(prefetched_);
    }
    if (!sync_detection.valid()) sync_detection = std::async(std::launch::async, detect, bgr);
  } else if (use_detector) {
    if (pending_.valid() && pending_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      auto [dets, ms] = pending_.get();
      latest_detections_ = std::move(dets);
      out.detector_ms = ms;
      out.detection_ran = true;
    }
    if (!pending_.valid()) pending_ = std::async(std::launch::async, detect, bgr.clone());
  }

  auto t0 = std::chrono::steady_clock::now();
  cv::Mat gray;
  if (bgr.channels() == 3) cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  else gray = bgr;
  std::vector<cv::KeyPoint> raw;
  cv::Mat desc;
  extractor_.extract(gray, raw, desc);
  std::vector<char> keep(raw.size(), 1);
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
  if (sync_detection.valid() && likely_point_line) early = lineCandidates(gray);
  if (dyn.enabled) {
    // The regions before their refinement by depth. Re-extraction is decided on them: how much of the feature
    // budget the objects and their surroundings took, not how much depth gave back (else the refinement would
    // re-extract less and keep fewer static keypoints).
    cv::Mat box_mask;
    if (!input.dynamic_mask.empty()) {
      mask = box_mask = input.dynamic_mask;
    } else {
      DynamicSettings region = dyn;
      if (input.detections) {
        dets = *input.detections;
      } else if (sync_detection.valid()) {
        auto [d, ms] = sync_detection.get();
        dets = std::move(d);
        out.detector_ms = ms;
        out.detection_ran = true;
      } else if (use_detector) {
        dets = latest_detections_;  // an earlier frame's: people have moved since, grow the boxes
        region.box_margin_px += settings_.detector.async_margin_px;
      }
      dets = detection_memory_.update(dets, flow, raw, dyn);
      box_mask = dynamicRegionMask(dets, bgr.size(), region);
      mask = region.box_depth_margin_m > 0 ? dynamicRegionMask(dets, bgr.size(), region, depth) : box_mask;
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
      std::optional<RigidMotion> prior;  // constant velocity, as tracking predicts it
      if (last_motion_) prior = rigidMotionOf(*last_motion_);
      reprojection = reprojectionCheck(flow, prev_depth_, prev_mask_, camera_K_, camera_dist_, raw, keep, dyn, prior,
                                       removed_by_epipolar);
      out.removed_by_reprojection = reprojection.removed;
      // A group of keypoints moving alike is an object the detector missed: its region goes, and is held.
      const std::vector<Detection> movers = movingRegions(reprojection, dyn, gray);
      if (!movers.empty() && input.dynamic_mask.empty()) {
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
  std::vector<LineFeature> lines;
  if (out.mode == FeatureMode::PointLine) {
    if (!early.ready) early = lineCandidates(gray);
    lines = extractStaticLines(std::move(early), depth, mask, epipolar, reprojection, out);
  }
  last_mode_ = out.mode;
  if (dyn.enabled) {
    prev_gray_ = gray;
    prev_mask_ = mask;
    prev_depth_ = depth;
  }
  if (settings_.collect_removal_details) out.detections = dets;
  out.keypoints = static_cast<int>(raw.size());
  if (settings_.collect_removal_details) {
    in_region.resize(raw.size(), 0);
    for (std::size_t i = 0; i < raw.size(); ++i) {
      out.raw_points.push_back(raw[i].pt);
      out.removal.push_back(keep[i] ? 0 : (in_region[i] ? 1 : 2));
    }
  }
  auto frame = std::make_unique<Frame>(next_frame_id_++, timestamp, raw, desc, keep, depth, &sensor_);
  frame->dynamic_mask = mask;
  frame->mode = out.mode;
  frame->quality = out.quality.score;
  frame->setLines(lines);
  out.extraction_ms = msSince(t0);
  t0 = std::chrono::steady_clock::now();
  // The map is not started on a frame whose points no geometric check has seen (the very first one): whatever
  // moves there that the detector missed would become map points and drag the next poses along with it.
  const bool wait_for_check = dyn.enabled && dyn.epipolar && unchecked_frame &&
                              tracker_->state() == TrackingState::NotInitialized;
  Tracker::Result r;
  if (!wait_for_check) r = tracker_->track(std::move(frame));
  else ++frames_before_map_;
  out.tracking_ms = msSince(t0);
  // The camera's last frame-to-frame motion, the prior of the next frame's reprojection check.
  const bool tracked = r.state == TrackingState::Ok && !r.relocalised;
  last_motion_.reset();
  if (tracked && last_T_cw_) last_motion_ = r.T_cw * last_T_cw_->inverse();
  last_T_cw_.reset();
  if (tracked) last_T_cw_ = r.T_cw;
  if (settings_.deterministic) {
    t0 = std::chrono::steady_clock::now();
    mapper_->processQueued();
    out.mapping_ms = msSince(t0);
  }
  out.state = r.state;
  out.T_wc = r.T_cw.inverse();
  out.keyframe = r.keyframe;
  out.inliers = r.inliers;
  out.line_inliers = r.line_inliers;
  if (settings_.collect_removal_details && r.line_inliers > 0) {
    // Kept lines matched to the map (or the last frame) are drawn as matched.
    std::size_t k = 0;
    for (std::size_t i = 0; i < out.line_status.size(); ++i)
      if (out.line_status[i] == 0) {
        if (k < r.line_matched.size() && r.line_matched[k]) out.line_status[i] = 3;
        ++k;
      }
  }
  return out;
}

System::LineCandidates System::lineCandidates(const cv::Mat& gray) const {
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

std::vector<LineFeature> System::extractStaticLines(LineCandidates candidates, const cv::Mat& depth, const cv::Mat& mask,
                                                    const EpipolarResult& epipolar,
                                                    const ReprojectionResult& reprojection, TrackOutput& out) {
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
      out.lines_removed_by_epipolar += reprojectionCheckLines(all, candidates.flow, prev_depth_, camera_K_, camera_dist_,
                                                              reprojection, dyn, settings_.line_epipolar, removal);
    }
  }
  std::vector<LineFeature> kept;
  for (std::size_t i = 0; i < all.size(); ++i) {
    out.lines_removed_by_regions += removal[i] == LineRemoval::Region;
    if (settings_.collect_removal_details) {
      out.line_segments.emplace_back(all[i].raw_samples[0], all[i].raw_samples[4]);
      out.line_status.push_back(static_cast<uint8_t>(removal[i]));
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

Eigen::Isometry3d System::keyFramePose(const KeyFrame* kf) const {
  // A culled keyframe is placed relative to its parent (recursively up to a live one).
  Eigen::Isometry3d T_rel = Eigen::Isometry3d::Identity();
  int guard = 0;
  while (kf->isBad() && kf->parent() && guard++ < 10000) {
    T_rel = T_rel * kf->poseRelativeToParent();
    kf = kf->parent();
  }
  return T_rel * kf->pose();
}

Trajectory System::cameraTrajectory() const {
  Trajectory t;
  for (const auto& r : tracker_->records()) {
    if (!r.tracked || !r.reference) continue;
    const Eigen::Isometry3d T_cw = r.T_c_ref * keyFramePose(r.reference);
    t.push_back(StampedPose::fromIsometry(r.timestamp, T_cw.inverse()));
  }
  return t;
}

Trajectory System::keyFrameTrajectory() const {
  Trajectory t;
  for (const auto& kf : map_->keyFrames()) t.push_back(StampedPose::fromIsometry(kf->timestamp, kf->poseInverse()));
  return t;
}

SystemStats System::stats() const {
  SystemStats s;
  s.frames = tracker_->records().size() + frames_before_map_;
  for (const auto& r : tracker_->records()) s.frames_tracked += r.tracked;
  s.keyframes = map_->keyFrameCount();
  s.map_points = map_->mapPointCount();
  s.map_lines = map_->mapLineCount();
  s.lost_events = tracker_->lostEvents();
  s.relocalisations = tracker_->relocalisations();
  s.dynamic_points_culled = tracker_->dynamicPointsCulled();
  s.mapping = mapper_->stats();
  return s;
}

}  // namespace ilslam
