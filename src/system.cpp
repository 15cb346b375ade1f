#include "ilslam/system.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "io/errors.hpp"
#include "map/keypoint_colours.hpp"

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

System::System(const SystemSettings& settings)
    : settings_(settings), extractor_(settings.orb), line_extractor_(settings.lines, settings.camera) {
  settings_.camera.validate();
  sensor_ = makeSensor(settings_, extractor_);
  camera_K_ = settings_.camera.cameraMatrix();
  if (settings_.camera.distorted()) camera_dist_ = settings_.camera.distortionCoeffs();
  map_ = std::make_unique<Map>();
  settings_.mapping.lines = settings_.lines;
  settings_.mapping.line_optimisation = settings_.line_optimisation;
  settings_.loop.line_optimisation = settings_.line_optimisation;
  mapper_ = std::make_unique<LocalMapper>(*map_, settings_.mapping, !settings_.deterministic);
  tracker_ = std::make_unique<Tracker>(*map_, *mapper_, settings_.tracking, settings_.lines, settings_.line_optimisation);
  loadVocabulary();
  if (!settings_.load_map.empty()) loadMap(settings_.load_map);
  else if (settings_.tracking.localization_only)
    throw std::invalid_argument("tracking.localization_only needs a map to localise in: set load_map (ilslam run "
                                "--load-map FILE)");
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

namespace {
// Identifies a vocabulary by its shape and word weights (FNV-1a over their little-endian bytes): two vocabularies
// with the same word count but other words give other bags of words.
std::uint64_t vocabularyFingerprint(const Vocabulary& v) {
  std::uint64_t h = fnv1a64(nullptr, 0);
  auto feed = [&h](std::uint64_t x) {
    std::uint8_t b[8];
    for (int k = 0; k < 8; ++k) b[k] = static_cast<std::uint8_t>(x >> (8 * k));
    h = fnv1a64(b, 8, h);
  };
  feed(static_cast<std::uint64_t>(v.branching()));
  feed(static_cast<std::uint64_t>(v.levels()));
  feed(v.wordCount());
  for (std::size_t w = 0; w < v.wordCount(); ++w) feed(std::bit_cast<std::uint64_t>(v.wordWeight(static_cast<WordId>(w))));
  return h;
}
}  // namespace

MapFileHeader System::mapFileHeader() const {
  MapFileHeader h;
  const PinholeCamera& c = settings_.camera;
  h.width = c.width, h.height = c.height;
  h.fx = c.fx, h.fy = c.fy, h.cx = c.cx, h.cy = c.cy;
  h.distortion = c.distortion;
  h.bf = sensor_.bf;
  h.orb_levels = settings_.orb.levels;
  h.orb_scale_factor = settings_.orb.scale_factor;
  if (vocabulary_) {
    h.vocabulary_words = vocabulary_->wordCount();
    h.vocabulary_fingerprint = vocabularyFingerprint(*vocabulary_);
  }
  return h;
}

void System::loadMap(const std::filesystem::path& file) {
  const auto t0 = std::chrono::steady_clock::now();
  // Tracking starts in a loaded map by relocalising, which finds the map's keyframes through their bags of words.
  if (!vocabulary_)
    throw InputError(file, 0, settings_.vocabulary.empty()
                                  ? "loading a map needs the bag-of-words vocabulary (relocalisation finds the map's "
                                    "keyframes through it), and none is set (settings: vocabulary)"
                                  : "loading a map needs the bag-of-words vocabulary, and " +
                                        settings_.vocabulary.string() + " is missing");
  MapFileInfo info = loadMapFile(file, *map_, &sensor_, mapFileHeader(),
                                 [this](const cv::Mat& d, BowVector& bow, FeatureVector& features) {
                                   vocabulary_->transform(d, bow, features, kDirectIndexLevel);
                                 });
  for (const auto& kf : map_->keyFrames()) keyframe_database_.add(kf);
  tracker_->startFromLoadedMap();
  first_own_keyframe_id_ = map_->peekNextKeyFrameId();
  info.ms = msSince(t0);
  spdlog::info("map {}: {} keyframes ({} culled), {} points, {} lines, {:.1f} MB, loaded in {:.0f} ms{}", file.string(),
               info.keyframes, info.keyframes_culled, info.points, info.lines, info.bytes / 1e6, info.ms,
               settings_.tracking.localization_only ? "; localisation only" : "");
  loaded_map_ = std::move(info);
}

MapFileInfo System::saveMap(const std::filesystem::path& file) const {
  if (!shut_down_)
    throw std::logic_error("System::saveMap: call shutdown() first (the map must not change while it is written)");
  const auto t0 = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> map_lock(map_->updateMutex());
  MapFileInfo info = saveMapFile(file, *map_, mapFileHeader());
  info.ms = msSince(t0);
  return info;
}

void System::loadVocabulary() {
  const auto& file = settings_.vocabulary;
  std::error_code ec;
  if (file.empty() || !std::filesystem::is_regular_file(file, ec)) {
    const std::string why = file.empty() ? "no vocabulary given" : file.string() + ": no such vocabulary file";
    const std::string what = fmt::format("{}: relocalisation matches descriptors against {} keyframes instead of "
                                         "bag-of-words candidates", why, settings_.tracking.relocalisation_candidates);
    if (file.empty()) spdlog::info("{}", what);
    else spdlog::warn("{}", what);
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  vocabulary_ = std::make_unique<Vocabulary>(Vocabulary::load(file));
  tracker_->setPlaceRecognition(vocabulary_.get(), &keyframe_database_);
  mapper_->setKeyFrameDatabase(&keyframe_database_);
  if (settings_.loop.enabled) {
    loop_closer_ = std::make_unique<LoopCloser>(*map_, *mapper_, keyframe_database_, settings_.loop,
                                                !settings_.deterministic);
    mapper_->setProcessedSink([closer = loop_closer_.get()](const KeyFramePtr& kf) { closer->insertKeyFrame(kf); });
  }
  spdlog::debug("vocabulary {}: {} words, loaded in {:.0f} ms", file.string(), vocabulary_->wordCount(), msSince(t0));
}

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
  // A copy: the caller may reuse its decode buffer for the next frame while the detector still reads this one.
  prefetched_ = std::async(std::launch::async, [this, image = bgr.clone()] { return runDetector(image); });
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
  if (loop_closer_) loop_closer_->shutdown();  // after the mapper: its last keyframes reach the loop closer first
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
    DynamicSettings region = dyn;
    // The regions of the detections, refined by depth when set (box_mask: the same detections' whole boxes).
    auto regionMask = [&](const std::vector<Detection>& d, const cv::Mat& boxes) {
      return region.box_depth_margin_m > 0 ? dynamicRegionMask(d, bgr.size(), region, depth) : boxes;
    };
    if (!input.dynamic_mask.empty()) {
      mask = box_mask = input.dynamic_mask;
    } else {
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
      // The paper's scheme: each frame is cleaned with the detections of the frame before it (a detector running
      // beside tracking), here deterministic. Asynchronous detections are older already.
      if (settings_.detector.previous_frame && (input.detections || !settings_.detector.asynchronous))
        std::swap(dets, previous_frame_detections_);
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
      std::optional<RigidMotion> prior;  // constant velocity: tracking's own motion model
      if (tracker_->velocity()) prior = rigidMotionOf(*tracker_->velocity());
      reprojection = reprojectionCheck(flow, prev_depth_, prev_mask_, camera_K_, camera_dist_, raw, keep, dyn, prior,
                                       removed_by_epipolar);
      out.removed_by_reprojection = reprojection.removed;
      // Held moving regions whose keypoints now move with the camera were false ones (blur or noise made static
      // keypoints look alike off the motion once): released, and their keypoints on the motion come back.
      std::vector<Detection> held_moving;
      for (const auto& d : dets)
        if (d.class_name == kMovingClass) held_moving.push_back(d);
      if (!held_moving.empty() && reprojection.checked && input.dynamic_mask.empty()) {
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
  if (dyn.enabled) {  // owned copies: the caller may reuse its buffers (every camera driver does)
    prev_gray_ = gray.data == bgr.data ? gray.clone() : gray;
    prev_mask_ = mask.data == input.dynamic_mask.data ? mask.clone() : mask;
    prev_depth_ = depth.clone();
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
  auto frame = std::make_unique<Frame>(next_frame_id_++, timestamp, raw, desc, keep,
                                       dyn.enabled ? prev_depth_ : depth.clone(), &sensor_);
  frame->dynamic_mask = prev_mask_;  // empty without dynamic removal
  frame->mode = out.mode;
  frame->quality = out.quality.score;
  frame->setLines(lines);
  frame->colours = keypointColours(raw, keep, bgr);  // map points made from this frame take their colour here
  if (settings_.keyframe_image_step > 0 && bgr.channels() == 3) {  // read only within this track() call
    frame->colour_image = bgr;
    frame->keyframe_image_step = settings_.keyframe_image_step;
  }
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
  if (r.keyframe) mapper_->waitUntilQueuedAtMost(settings_.tracking.max_queued_keyframes);
  if (settings_.deterministic) {
    t0 = std::chrono::steady_clock::now();
    mapper_->processQueued();
    if (loop_closer_) loop_closer_->processQueued();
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
      if (out.line_status[i] == LineFate::Kept) {
        if (k < r.line_matched.size() && r.line_matched[k]) out.line_status[i] = LineFate::Matched;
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

Trajectory System::cameraTrajectory() const {
  std::lock_guard<std::mutex> map_lock(map_->updateMutex());  // no half-written BA result
  Trajectory t;
  for (const auto& r : tracker_->records()) {
    if (!r.tracked || !r.reference) continue;
    const Eigen::Isometry3d T_cw = r.T_c_ref * resolvedPose(r.reference);
    t.push_back(StampedPose::fromIsometry(r.timestamp, T_cw.inverse()));
  }
  return t;
}

std::vector<int> System::cameraTrajectoryMaps() const {
  std::lock_guard<std::mutex> map_lock(map_->updateMutex());
  std::vector<int> maps;
  for (const auto& r : tracker_->records())
    if (r.tracked && r.reference) maps.push_back(r.reference->mapId());
  return maps;
}

Trajectory System::keyFrameTrajectory() const {
  std::lock_guard<std::mutex> map_lock(map_->updateMutex());
  Trajectory t;
  for (const auto& kf : map_->keyFrames())
    if (kf->id >= first_own_keyframe_id_) t.push_back(StampedPose::fromIsometry(kf->timestamp, kf->poseInverse()));
  return t;
}

SystemStats System::stats() const {
  SystemStats s;
  s.frames = tracker_->records().size() + frames_before_map_;
  for (const auto& r : tracker_->records()) {
    s.frames_tracked += r.tracked, s.frames_weak += r.weak;
    if (r.relocalised) s.relocalisation_stamps.push_back(r.timestamp);
    if (r.new_map) s.map_start_stamps.push_back(r.timestamp);
  }
  s.weak_events = tracker_->weakEvents();
  s.keyframes = map_->keyFrameCount();
  s.map_points = map_->mapPointCount();
  s.map_lines = map_->mapLineCount();
  s.lost_events = tracker_->lostEvents();
  s.relocalisations = tracker_->relocalisations();
  s.mapping = mapper_->stats();
  if (loop_closer_) s.loop = loop_closer_->stats();
  s.dynamic_points_culled = static_cast<int>(s.mapping.points_culled_dynamic);
  s.maps_started = tracker_->mapsStarted();
  s.maps = tracker_->state() == TrackingState::NotInitialized ? 0 : 1 + s.maps_started - int(s.loop.maps_merged);
  return s;
}

}  // namespace ilslam
