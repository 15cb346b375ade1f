#include "system_impl.hpp"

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

#include "core/stopwatch.hpp"
#include "io/binary_io.hpp"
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
    std::vector<cv::Point2f> corners{{0, 0},
                                     {float(s.camera.width), 0},
                                     {0, float(s.camera.height)},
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

SystemImpl::SystemImpl(const SystemSettings& settings) : settings_(settings), frame_filter_(settings_) {
  settings_.camera.validate();
  sensor_ = makeSensor(settings_, frame_filter_.orb());
  map_ = std::make_unique<Map>();
  settings_.mapping.lines = settings_.lines;
  settings_.mapping.line_optimisation = settings_.line_optimisation;
  settings_.loop.line_optimisation = settings_.line_optimisation;
  mapper_ = std::make_unique<LocalMapper>(*map_, settings_.mapping, !settings_.deterministic);
  tracker_ =
      std::make_unique<Tracker>(*map_, *mapper_, settings_.tracking, settings_.lines, settings_.line_optimisation);
  loadVocabulary();
  if (!settings_.load_map.empty()) loadMap(settings_.load_map);
  else if (settings_.tracking.localization_only)
    throw std::invalid_argument(
        "tracking.localization_only needs a map to localise in: set load_map (ilslam run "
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

SystemImpl::~SystemImpl() { shutdown(); }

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
  for (std::size_t w = 0; w < v.wordCount(); ++w)
    feed(std::bit_cast<std::uint64_t>(v.wordWeight(static_cast<WordId>(w))));
  return h;
}
}  // namespace

MapFileHeader SystemImpl::mapFileHeader() const {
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

void SystemImpl::loadMap(const std::filesystem::path& file) {
  const auto t0 = std::chrono::steady_clock::now();
  // Tracking starts in a loaded map by relocalising, which finds the map's keyframes through their bags of words.
  if (!vocabulary_)
    throw InputError(
        file, 0,
        settings_.vocabulary.empty()
            ? "loading a map needs the bag-of-words vocabulary (relocalisation finds the map's "
              "keyframes through it), and none is set (settings: vocabulary)"
            : "loading a map needs the bag-of-words vocabulary, and " + settings_.vocabulary.string() + " is missing");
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

MapFileInfo SystemImpl::saveMap(const std::filesystem::path& file) const {
  if (!shut_down_)
    throw std::logic_error("System::saveMap: call shutdown() first (the map must not change while it is written)");
  const auto t0 = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> map_lock(map_->updateMutex());
  MapFileInfo info = saveMapFile(file, *map_, mapFileHeader());
  info.ms = msSince(t0);
  return info;
}

void SystemImpl::loadVocabulary() {
  const auto& file = settings_.vocabulary;
  std::error_code ec;
  if (file.empty() || !std::filesystem::is_regular_file(file, ec)) {
    const std::string why = file.empty() ? "no vocabulary given" : file.string() + ": no such vocabulary file";
    const std::string what = fmt::format(
        "{}: relocalisation matches descriptors against {} keyframes instead of "
        "bag-of-words candidates",
        why, settings_.tracking.relocalisation_candidates);
    if (file.empty()) spdlog::info("{}", what);
    else spdlog::warn("{}", what);
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  vocabulary_ = std::make_unique<Vocabulary>(Vocabulary::load(file));
  tracker_->setPlaceRecognition(vocabulary_.get(), &keyframe_database_);
  mapper_->setKeyFrameDatabase(&keyframe_database_);
  if (settings_.loop.enabled) {
    loop_closer_ =
        std::make_unique<LoopCloser>(*map_, *mapper_, keyframe_database_, settings_.loop, !settings_.deterministic);
    mapper_->setProcessedSink([closer = loop_closer_.get()](const KeyFramePtr& kf) { closer->insertKeyFrame(kf); });
  }
  spdlog::debug("vocabulary {}: {} words, loaded in {:.0f} ms", file.string(), vocabulary_->wordCount(), msSince(t0));
}

SystemImpl::DetectionResult SystemImpl::runDetector(const cv::Mat& bgr) {
  std::lock_guard<std::mutex> lock(detector_mutex_);
  const auto t0 = std::chrono::steady_clock::now();
  auto dets = detector_->detect(bgr);
  return {std::move(dets), msSince(t0)};
}

void SystemImpl::prefetchDetection(const cv::Mat& bgr, double timestamp) {
  if (!settings_.dynamic.enabled || !detector_ || settings_.detector.asynchronous || shut_down_ || bgr.empty()) return;
  std::future<DetectionResult> dropped;  // declared before the lock: waited for after it is released
  std::lock_guard<std::mutex> lock(prefetch_mutex_);
  dropped = std::move(prefetched_);
  // A copy: the caller may reuse its decode buffer for the next frame while the detector still reads this one.
  prefetched_ = std::async(std::launch::async, [this, image = bgr.clone()] { return runDetector(image); });
  prefetched_stamp_ = timestamp;
}

void SystemImpl::shutdown() {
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

TrackOutput SystemImpl::track(const cv::Mat& bgr, const cv::Mat& depth, double timestamp, const FrameInput& input) {
  if (shut_down_) throw std::logic_error("System::track called after shutdown()");
  if (bgr.empty() || depth.empty()) throw std::invalid_argument("System::track: empty colour or depth image");
  if (bgr.size() != depth.size() || depth.type() != CV_32FC1)
    throw std::invalid_argument(
        fmt::format("System::track: depth must be CV_32F of the colour image's size ({}x{})", bgr.cols, bgr.rows));
  if (bgr.cols != settings_.camera.width || bgr.rows != settings_.camera.height)
    throw std::invalid_argument(fmt::format("System::track: image is {}x{} but the camera is {}x{}", bgr.cols, bgr.rows,
                                            settings_.camera.width, settings_.camera.height));
  TrackOutput out;
  const DynamicSettings& dyn = settings_.dynamic;
  auto detect = [this](cv::Mat image) { return runDetector(image); };
  // Detection runs on its own thread while the filter extracts features on this one (or was started ahead by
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
  RegionSource regions;
  regions.mask = input.dynamic_mask;
  if (input.detections) {
    regions.detections = [&input] { return *input.detections; };
  } else if (sync_detection.valid()) {
    regions.detector_running = true;
    regions.detections = [&sync_detection, &out] {
      auto [dets, ms] = sync_detection.get();
      out.detector_ms = ms;
      out.detection_ran = true;
      return std::move(dets);
    };
  } else if (use_detector) {
    regions.detections = [this] { return latest_detections_; };
    regions.extra_margin_px = settings_.detector.async_margin_px;  // an earlier frame's: people have moved since
  }
  // Asynchronous detections are older already.
  regions.one_frame_late = settings_.detector.previous_frame && (input.detections || !settings_.detector.asynchronous);
  std::optional<RigidMotion> prior;  // constant velocity: tracking's own motion model
  if (tracker_->velocity()) prior = rigidMotionOf(*tracker_->velocity());

  auto t0 = std::chrono::steady_clock::now();
  FilteredFrame filtered = frame_filter_.filter(bgr, depth, regions, prior, out);
  auto frame = std::make_unique<Frame>(next_frame_id_++, timestamp, filtered.keypoints, filtered.descriptors,
                                       filtered.keep, filtered.depth, &sensor_);
  frame->dynamic_mask = filtered.mask;  // empty without dynamic removal
  frame->mode = out.mode;
  frame->quality = out.quality.score;
  frame->setLines(filtered.lines);
  frame->colours = keypointColours(filtered.keypoints, filtered.keep, bgr);  // map points made here take this colour
  if (settings_.keyframe_image_step > 0 && bgr.channels() == 3) {            // read only within this track() call
    frame->colour_image = bgr;
    frame->keyframe_image_step = settings_.keyframe_image_step;
  }
  out.extraction_ms = msSince(t0);
  t0 = std::chrono::steady_clock::now();
  // The map is not started on a frame whose points no geometric check has seen (the very first one): whatever
  // moves there that the detector missed would become map points and drag the next poses along with it.
  const bool wait_for_check =
      dyn.enabled && dyn.epipolar && !filtered.had_previous_frame && tracker_->state() == TrackingState::NotInitialized;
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
  out.far_inliers = r.far_inliers;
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

Trajectory SystemImpl::cameraTrajectory() const {
  std::lock_guard<std::mutex> map_lock(map_->updateMutex());  // no half-written BA result
  Trajectory t;
  const auto& records = tracker_->records();
  for (std::size_t k = 0; k < records.size(); ++k) {
    if (!records[k].tracked || !records[k].reference) continue;
    t.push_back(StampedPose::fromIsometry(records[k].timestamp, tracker_->recordPose(k).inverse()));
  }
  return t;
}

std::vector<int> SystemImpl::cameraTrajectoryMaps() const {
  std::lock_guard<std::mutex> map_lock(map_->updateMutex());
  std::vector<int> maps;
  for (const auto& r : tracker_->records())
    if (r.tracked && r.reference) maps.push_back(r.reference->mapId());
  return maps;
}

Trajectory SystemImpl::keyFrameTrajectory() const {
  std::lock_guard<std::mutex> map_lock(map_->updateMutex());
  Trajectory t;
  for (const auto& kf : map_->keyFrames())
    if (kf->id >= first_own_keyframe_id_) t.push_back(StampedPose::fromIsometry(kf->timestamp, kf->poseInverse()));
  return t;
}

SystemStats SystemImpl::stats() const {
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
  s.maps = static_cast<int>(map_->atlasMapCount());
  return s;
}

// The public class: each call forwards to the implementation.
System::System(const SystemSettings& settings) : impl_(std::make_unique<SystemImpl>(settings)) {}
System::~System() = default;
TrackOutput System::track(const cv::Mat& bgr, const cv::Mat& depth, double timestamp, const FrameInput& input) {
  return impl_->track(bgr, depth, timestamp, input);
}
void System::prefetchDetection(const cv::Mat& bgr, double timestamp) { impl_->prefetchDetection(bgr, timestamp); }
void System::shutdown() { impl_->shutdown(); }
Trajectory System::cameraTrajectory() const { return impl_->cameraTrajectory(); }
std::vector<int> System::cameraTrajectoryMaps() const { return impl_->cameraTrajectoryMaps(); }
Trajectory System::keyFrameTrajectory() const { return impl_->keyFrameTrajectory(); }
SystemStats System::stats() const { return impl_->stats(); }
MapSnapshot System::mapSnapshot() const { return impl_->mapSnapshot(); }
const SystemSettings& System::settings() const { return impl_->settings(); }
MapFileInfo System::saveMap(const std::filesystem::path& file) const { return impl_->saveMap(file); }
const std::optional<MapFileInfo>& System::loadedMap() const { return impl_->loadedMap(); }
MapFileHeader System::mapFileHeader() const { return impl_->mapFileHeader(); }
const Map& systemMap(const System& system) { return system.impl_->map(); }

}  // namespace ilslam
