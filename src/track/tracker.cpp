#include "track/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <set>

#include <spdlog/spdlog.h>

#include "loop/keyframe_database.hpp"
#include "loop/vocabulary.hpp"
#include "match/bow_matcher.hpp"
#include "match/line_matcher.hpp"
#include "match/matcher.hpp"
#include "optimize/pose_optimizer.hpp"

namespace ilslam {

namespace {
// Tracking's tuning constants, by stage. Most are ORB-SLAM2's (Tracking.cc; Mur-Artal and Tardos 2017); the ones a
// user tunes are TrackingSettings (include/ilslam/settings.hpp).

// Motion model (constant velocity, the last frame's points by projection).
// Search radius at pyramid level 0 (scaled by the level): ORB-SLAM2's stereo value th = 7 (it uses 15 for
// monocular and RGB-D); this tracker's value since its first version, no measurement recorded.
constexpr double kMotionModelRadiusPx = 7.0;
// Too few matches: search again with the window widened by this factor, points and lines (ORB-SLAM2's 2 * th).
constexpr int kMotionModelWideFactor = 2;
// Matches (points and lines) needed before the pose is optimised: ORB-SLAM2's nmatches < 20.
constexpr int kMotionModelMinMatches = 20;
// Matches left after the optimisation for the motion model to succeed: ORB-SLAM2's nmatchesMap >= 10.
constexpr int kMotionModelMinInliers = 10;
// Search radius factor for the local map's points when the last frame passed on too few matches (a predicted pose
// after frames that people filled): the prediction is older than one frame, hence wider than the local map's 3.
constexpr double kPredictedLocalMapRadius = 5.0;

// Reference keyframe (its points by descriptor, from the last frame's pose).
// Nearest-neighbour ratio test: ORB-SLAM2's TrackReferenceKeyFrame matcher (0.7).
constexpr double kReferenceRatio = 0.7;
// Descriptor matches needed to try the pose: ORB-SLAM2's nmatches < 15.
constexpr int kReferenceMinMatches = 15;
// Matches left after the optimisation: ORB-SLAM2's nmatchesMap >= 10.
constexpr int kReferenceMinInliers = 10;
// Line window: the pose guess is the last frame's, without a motion prediction, so the wide window of the motion
// model's second search (2 x lines.window_px).
constexpr int kReferenceLineWindowFactor = 2;

// Local map.
// At most this many local keyframes: ORB-SLAM2's UpdateLocalKeyFrames (80).
constexpr std::size_t kMaxLocalKeyFrames = 80;
// Best covisible keyframes of each local keyframe that join the local map: ORB-SLAM2's (10).
constexpr std::size_t kLocalMapCovisible = 10;
// For this many frames after a relocalisation the local map is searched with the wider radius factor below
// (ORB-SLAM2's mnLastRelocFrameId + 2, th = 5; tracking.local_map_radius otherwise).
constexpr int kWideLocalMapFramesAfterRelocalisation = 2;
constexpr double kLocalMapRadiusAfterRelocalisation = 5.0;
// For this many frames after a relocalisation tracking needs this many local-map inliers instead of
// tracking.min_local_map_inliers: ORB-SLAM2's mMaxFrames (the frame rate: 1 s at 30 Hz) and 50.
constexpr int kRecentRelocalisationFrames = 30;
constexpr int kMinLocalMapInliersAfterRelocalisation = 50;
// Temporary lines (from the last frame's depth) stay in the final pose while fewer map lines than this are matched
// (docs/lines.md, "Map lines"; the lines' first value, no measurement recorded).
constexpr int kMinMapLinesWithoutTemporary = 10;
// A local map point that projects into a dynamic region, within this share of its depth of the depth measured
// there, lies on the moving object (docs/dynamic.md; the dynamic removal's first value, no measurement recorded).
constexpr double kDynamicDepthShare = 0.05;

// Keyframe decision (ORB-SLAM2's NeedNewKeyFrame, RGB-D).
// A map with at most this many keyframes is young: its reference keyframe's points count with
// kYoungMapMinObservations observations (else kMinObservations), and with fewer keyframes than this the
// ratio is kYoungMapRefRatio (ORB-SLAM2's nKFs <= 2 for nMinObs and nKFs < 2 for thRefRatio).
constexpr std::size_t kYoungMapKeyFrames = 2;
constexpr int kYoungMapMinObservations = 2;
constexpr int kMinObservations = 3;
// Tracked point inliers below this share of the reference keyframe's tracked points ask for a keyframe (condition
// 2: ORB-SLAM2's thRefRatio 0.75 for RGB-D, 0.4 for the first keyframe; docs/lines.md keeps 0.75 on purpose) ...
constexpr double kRefRatio = 0.75;
constexpr double kYoungMapRefRatio = 0.4;
// ... and below this share force one whatever else (condition 1c: ORB-SLAM2's 0.25).
constexpr double kWeakRefRatio = 0.25;
// Fewer close points (nearer than the depth threshold) tracked than this while more than that many could be
// created: a keyframe is needed (ORB-SLAM2's nTrackedClose < 100 && nNonTrackedClose > 70).
constexpr int kMaxTrackedClose = 100;
constexpr int kMinUntrackedClose = 70;
// Point-Line frames: fewer map lines tracked than this while more than that many new mappable lines are in view
// ask for a keyframe (docs/lines.md, "Keyframes for lines"; the lines' first values, no measurement recorded).
constexpr int kMaxTrackedLines = 15;
constexpr int kMinNewLines = 20;
// A keyframe needs more inliers (points and lines) than this: ORB-SLAM2's mnMatchesInliers > 15.
constexpr int kKeyFrameInliersAbove = 15;
// Far points (tracking.far_points_below_inliers) sit this far along their keypoint's ray: at 1 km a metre of
// translation moves one by half a pixel, so they measure rotation only.
constexpr double kFarPointDistance = 1000.0;

// While local mapping is busy, a keyframe only while fewer than this many wait for it: ORB-SLAM2's
// KeyframesInQueue() < 3.
constexpr std::size_t kMaxQueuedForKeyFrame = 3;

// Relocalisation.
// Nearest-neighbour ratio test for the candidate keyframe's points: ORB-SLAM2's Relocalization matcher (0.75).
constexpr double kRelocRatio = 0.75;
// Matches needed to try a candidate: ORB-SLAM2's nmatches < 15.
constexpr int kRelocMinMatches = 15;
// PnP-RANSAC: ORB-SLAM2's PnPsolver iterations (300) and probability (0.99). The reprojection threshold is
// OpenCV's (solvePnPRansac's default is 8 px): 4 px since the first version, no measurement recorded; the refined
// pose keeps the inliers it explains within the same 4 px (docs/slam.md, "Kidnapped camera").
constexpr int kPnpIterations = 300;
constexpr float kPnpReprojectionErrorPx = 4.0f;
constexpr double kPnpConfidence = 0.99;
// PnP inliers, and inliers of the first pose optimisation, needed to go on: ORB-SLAM2's minimum of 10 (its
// PnPsolver's minInliers and nGood < 10).
constexpr int kPnpMinInliers = 10;
// Inliers that make a relocalisation (ORB-SLAM2's nGood >= 50; docs/slam.md: "50 verified inliers").
constexpr int kRelocMinInliers = 50;
// Guided search by projection with the pose found, wide then narrow: ORB-SLAM2's 10 px / 100 bits, then, when the
// optimisation kept more than 30 inliers (but fewer than 50), 3 px / 64 bits.
constexpr double kRelocWideRadiusPx = 10.0;
constexpr int kRelocWideMaxDistance = kMatchThresholdHigh;  // 100
constexpr int kRelocNarrowInliersAbove = 30;
constexpr double kRelocNarrowRadiusPx = 3.0;
constexpr int kRelocNarrowMaxDistance = 64;
// Relocalisation's check against the measured depth (depthAgreement): measured on the kidnap trials, right
// relocalisations had 0 of 159 points seen through, one onto a copy of the place 82 of 728.
constexpr int kMinSeenThroughToReject = 20;
constexpr double kMaxSeenThroughShare = 0.05;
// ... judged on the recognised keyframe's points and those of its best covisible keyframes (this many), where a
// point agrees with the measured depth d within max(kDepthAgreeMinM, kDepthAgreeShare * d) (docs/slam.md,
// "Kidnapped camera"; the check's first values, no measurement recorded) ...
constexpr std::size_t kDepthCheckCovisible = 10;
constexpr double kDepthAgreeMinM = 0.1;
constexpr double kDepthAgreeShare = 0.05;
// ... skipping points nearer than this to the camera (the check's first value, no measurement recorded).
constexpr double kDepthCheckMinDepthM = 0.3;
// A fraction of a motion: the rotation's angle and the translation scaled alike.
Eigen::Isometry3d scaledMotion(const Eigen::Isometry3d& m, double factor) {
  Eigen::AngleAxisd turn(m.rotation());
  turn.angle() *= factor;
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() = turn.toRotationMatrix();
  scaled.translation() = factor * m.translation();
  return scaled;
}
}  // namespace

const char* toString(TrackingState s) {
  switch (s) {
    case TrackingState::NotInitialized: return "not_initialized";
    case TrackingState::Ok: return "ok";
    case TrackingState::Weak: return "weak";
    case TrackingState::Lost: return "lost";
  }
  return "?";
}

Tracker::Tracker(Map& map, LocalMapper& mapper, const TrackingSettings& settings, const LineSettings& lines,
                 const LineOptimisation& line_optimisation)
    : map_(map), mapper_(mapper), settings_(settings), line_settings_(lines), line_optimisation_(line_optimisation) {
  if (settings_.localization_only) settings_.new_map_on_loss = false;  // no map is made, so weak tracking lasts
}

void Tracker::startFromLoadedMap() {
  state_ = TrackingState::Lost;
  reference_.reset();
  last_.reset();
  resetVelocity();
}

Tracker::Result Tracker::track(std::unique_ptr<Frame> frame) {
  // The whole of tracking reads one consistent map: optimisations write their results, and keyframes leave the
  // graphs, only under this lock (docs/slam.md, "Who writes the map").
  std::lock_guard<std::mutex> map_lock(map_.updateMutex());
  Frame& f = *frame;
  Result r;
  bool ok = false, weak = false, predicted = false, rotation_held = false;
  point_line_run_ = f.mode == FeatureMode::PointLine ? point_line_run_ + 1 : 0;
  if (state_ == TrackingState::NotInitialized) {
    ok = initialize(f);
    r.keyframe = ok;
  } else {
    updateLastFrame();
    const bool had_track = state_ == TrackingState::Ok || state_ == TrackingState::Weak;
    bool matched = false;  // a pose from matches, before the local map decides whether it is good enough
    // Weak or lost, or after a gap in time: relocalisation first (ORB-SLAM3's "recently lost"). After a jump the
    // motion model's or reference keyframe's wide search can lock onto a repeated texture (a tiled floor) a metre
    // away and grow into a confident wrong track; relocalisation's 50 verified inliers from a recognised keyframe
    // are the stronger evidence.
    const bool time_gap = last_ && settings_.relocalise_after_gap_s > 0 &&
                          f.timestamp - last_->timestamp > settings_.relocalise_after_gap_s;
    if (time_gap) resetVelocity();
    if (state_ != TrackingState::Ok || time_gap) {
      matched = relocalise(f);
      r.relocalised = matched;
    }
    // Without a velocity (a map's first frames, the first measured frame after a weak stretch) the camera is
    // predicted where it was last seen: a pose that jumps from there is as suspect as one from the motion model's.
    std::optional<Eigen::Isometry3d> prediction;
    if (last_ && velocity_) prediction = *velocity_ * last_->T_cw;
    else if (last_ && had_track && !time_gap) prediction = last_->T_cw;
    if (!matched && had_track) matched = (velocity_ && trackWithMotionModel(f)) || trackReferenceKeyFrame(f);
    if (matched) r.inliers = trackLocalMap(f);
    bool jumped = false;  // matched the map, but the pose is refused
    if (matched && !r.relocalised && prediction && jumpedFromPrediction(f, *prediction)) {
      matched = false;
      jumped = true;
      r.inliers = 0;
    }
    if (matched) {
      const bool recently_relocalised =
          f.id < last_relocalisation_frame_ + kRecentRelocalisationFrames && relocalisations_ > 0;
      ok = r.inliers >=
           (recently_relocalised ? kMinLocalMapInliersAfterRelocalisation : settings_.min_local_map_inliers);
      // Far points measure the rotation, a few map points with depth the translation (tracking.good_with_far_inliers).
      ok = ok || (!recently_relocalised && !r.relocalised && settings_.good_with_far_inliers > 0 &&
                  r.inliers >= settings_.weak_min_inliers && farInliers(f) >= settings_.good_with_far_inliers);
    }
    // Weak tracking: too few inliers, or no pose at all (people fill the view, a blurred frame), shortly after good
    // tracking. The frame keeps a pose (its own when enough inliers support it, else the motion model's) and makes
    // no keyframe; tracking is lost only when this lasts longer than weak_max_frames.
    // A frame rich enough to start a map that neither tracks nor relocalises shows a place the atlas does not know
    // (the camera jumped, or turned to an unmapped view): after a few such frames in a row a new map starts at once
    // instead of predicting poses for the rest of the weak stretch. A frame whose pose was refused as a jump did
    // match the map, and is not one of them.
    unmapped_frames_ = !matched && !jumped && had_track && canStartMap(f) ? unmapped_frames_ + 1 : 0;
    const bool unmapped = settings_.new_map_on_loss && settings_.new_map_after_unmapped_frames > 0 &&
                          unmapped_frames_ >= settings_.new_map_after_unmapped_frames;
    const bool blind = static_cast<int>(f.size()) < settings_.min_local_map_inliers;
    blind_frames_ = blind ? blind_frames_ + 1 : 0;
    const bool within_blind = blind && blind_frames_ <= settings_.weak_max_blind_frames;
    const bool own_pose = matched && !r.relocalised && r.inliers >= settings_.weak_min_inliers;
    // A view (nearly) without depth, e.g. a window filling it: too few map points for a pose, but far points still
    // measure the rotation. The frame keeps that rotation at the predicted position, and does not use up weak
    // tracking: the camera may face the window for as long as it likes.
    rotation_held = !ok && !own_pose && had_track && last_ && !unmapped && holdRotationWithFarPoints(f);
    weak = !ok && had_track && last_ && settings_.weak_max_frames > 0 &&
           (weak_frames_ < settings_.weak_max_frames || within_blind || rotation_held) && !unmapped;
    if (weak) {
      if (!within_blind && !rotation_held) ++weak_frames_;
      predicted = !own_pose;
      if (!own_pose) {
        if (!rotation_held) f.T_cw = weakPrediction();
        if (frames_since_measured_ == 0) velocity_ = mean_velocity_;  // the stretch predicts with the mean motion
        if (velocity_ && settings_.predicted_velocity_decay_s > 0) {
          const double decay = std::exp(-(f.timestamp - last_->timestamp) / settings_.predicted_velocity_decay_s);
          *velocity_ = scaledMotion(*velocity_, decay);
          if (mean_velocity_) *mean_velocity_ = scaledMotion(*mean_velocity_, decay);
        }
        if (!rotation_held) std::fill(f.points.begin(), f.points.end(), nullptr);  // its far points go on
        std::fill(f.line_matches.begin(), f.line_matches.end(), nullptr);
      } else if (followsMeasuredFrame(f)) {
        measureVelocity(f);
      }
      for (std::size_t i = 0; i < f.size(); ++i)
        if (f.outlier[i]) f.points[i] = nullptr;
      for (std::size_t i = 0; i < f.lines.size(); ++i)
        if (f.line_outlier[i]) f.line_matches[i] = nullptr;
      if (state_ == TrackingState::Ok) ++weak_events_;
    }
    if (ok) {
      weak_frames_ = blind_frames_ = 0;
      // A velocity only between consecutive measured frames: after a loss the last tracked frame is an older one,
      // and after a weak stretch its pose is a prediction, whose difference to this measured pose (a relocalisation
      // after people blocked the view) is the prediction's error, not a motion.
      if (followsMeasuredFrame(f)) measureVelocity(f);
      else resetVelocity();
      if (needKeyFrame(f, r.inliers)) {
        createKeyFrame(f);
        r.keyframe = true;
      }
      for (std::size_t i = 0; i < f.size(); ++i)
        if (f.outlier[i]) f.points[i] = nullptr;
      for (std::size_t i = 0; i < f.lines.size(); ++i)
        if (f.line_outlier[i]) f.line_matches[i] = nullptr;
      for (const auto& l : f.line_matches) {
        r.line_inliers += l != nullptr;
        r.line_matched.push_back(l != nullptr);
      }
    } else if (!weak) {
      if (had_track) {
        ++lost_events_;
        int matched = 0;
        for (const auto& p : f.points) matched += p != nullptr;
        spdlog::debug(
            "frame {} ({:.3f}): tracking lost with {} keypoints ({} removed as dynamic), {} matches, {} "
            "local-map inliers",
            f.id, f.timestamp, f.size(), f.excluded, matched, r.inliers);
      }
      resetVelocity();
      // The old map stays in the atlas for relocalisation and merging; the new one starts where the camera was last
      // seen, so that the trajectory stays in one frame until a merge puts the new map in its true place.
      if (settings_.new_map_on_loss && startNewMap(f)) {
        ok = true;
        r.keyframe = r.new_map = true;
      }
    }
  }
  if (ok) state_ = TrackingState::Ok;
  else if (weak) state_ = TrackingState::Weak;
  else if (state_ != TrackingState::NotInitialized) state_ = TrackingState::Lost;

  TrackedFrameRecord rec;
  rec.timestamp = f.timestamp;
  rec.tracked = ok || weak;
  rec.weak = weak;
  rec.predicted = predicted;
  rec.rotation_held = rotation_held;
  rec.relocalised = r.relocalised && ok;
  rec.new_map = r.new_map;
  if (rec.tracked && reference_) {
    rec.reference = reference_.get();
    rec.T_c_ref = f.T_cw * reference_->poseInverse();
    f.reference = reference_;
  }
  records_.push_back(rec);
  if (ok) interpolateWeakStretch();
  r.far_inliers = farInliers(f);
  if (spdlog::should_log(spdlog::level::debug)) {
    int without_depth = 0, keypoints_without_depth = 0;  // map points at keypoints the sensor gave no depth
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f.depth[i] > 0) continue;
      ++keypoints_without_depth;
      without_depth += f.points[i] && !f.outlier[i] && !f.points[i]->isFar();
    }
    spdlog::debug(
        "frame {} ({:.3f}) {}: {} keypoints ({} without depth), {} lines, {} inliers ({} lines, {} without depth, {} "
        "far){}",
        f.id, f.timestamp, toString(f.mode), f.size(), keypoints_without_depth, f.lines.size(), r.inliers,
        r.line_inliers, without_depth, r.far_inliers, r.keyframe ? ", keyframe" : "");
  }
  r.state = state_;
  r.T_cw = f.T_cw;
  if (rec.tracked) {
    last_ = std::move(frame);
    frames_since_measured_ = predicted ? frames_since_measured_ + 1 : 0;
    last_T_c_ref_ = rec.T_c_ref;
  }
  return r;
}

void Tracker::measureVelocity(const Frame& f) {
  // The motion model searches from the last motion (a turn that speeds up is followed at once), predicted poses go
  // on with the mean of the last velocity_frames motions (tracking.velocity_frames).
  recent_motions_.push_back(f.T_cw * last_->T_cw.inverse());
  while (static_cast<int>(recent_motions_.size()) > std::max(1, settings_.velocity_frames)) recent_motions_.pop_front();
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero(), translation = Eigen::Vector3d::Zero();
  for (const auto& m : recent_motions_) {
    const Eigen::AngleAxisd turn(m.rotation());
    rotation += turn.angle() * turn.axis();
    translation += m.translation();
  }
  const double n = static_cast<double>(recent_motions_.size());
  rotation /= n;
  Eigen::Isometry3d v = Eigen::Isometry3d::Identity();
  if (rotation.norm() > 0) v.linear() = Eigen::AngleAxisd(rotation.norm(), rotation.normalized()).toRotationMatrix();
  v.translation() = translation / n;
  velocity_ = recent_motions_.back();
  mean_velocity_ = v;
}

void Tracker::resetVelocity() {
  velocity_.reset();
  mean_velocity_.reset();
  recent_motions_.clear();
}

bool Tracker::jumpedFromPrediction(const Frame& f, const Eigen::Isometry3d& prediction) const {
  // The prediction's error grows with the frames predicted since the last measured pose; the bound with their
  // square root (a pull by a person builds up over a few frames, which a linear bound let through).
  const double frames = std::sqrt(1.0 + frames_since_measured_);
  const Eigen::Isometry3d d = f.T_cw * prediction.inverse();
  const double moved_m = (f.T_cw.inverse().translation() - prediction.inverse().translation()).norm();
  const double turned_deg = Eigen::AngleAxisd(d.rotation()).angle() * 180.0 / M_PI;
  const bool jumped = (settings_.max_jump_m > 0 && moved_m > settings_.max_jump_m * frames) ||
                      (settings_.max_jump_deg > 0 && turned_deg > settings_.max_jump_deg * frames);
  if (jumped)
    spdlog::debug(
        "frame {} ({:.3f}): pose {:.0f} mm, {:.1f} deg from the prediction ({} frames since a measured pose): "
        "not taken",
        f.id, f.timestamp, 1000 * moved_m, turned_deg, frames_since_measured_);
  return jumped;
}

void Tracker::interpolateWeakStretch() {
  // The poses of a weak stretch were the best guess while it lasted; once tracking is good again the stretch lies
  // between two measured poses, and the trajectory takes the poses interpolated between them (by time: linear in
  // position, slerp in rotation). Live outputs of those frames stayed the guesses. A weak frame's own pose (a dozen
  // inliers) is no anchor: after a prediction it was searched and bounded around a pose that may be far off, and its
  // few matches confirm that pose rather than correct it; before one, interpolating it too measured better
  // (docs/generalisation.md, "Weak frames' own poses").
  const std::size_t end = records_.size() - 1;
  std::size_t first = end;
  while (first > 0 && records_[first - 1].weak && !records_[first - 1].rotation_held) --first;
  if (first == end || first == 0 || !records_[first - 1].tracked || !records_[first - 1].reference) return;
  const double ta = records_[first - 1].timestamp, tb = records_[end].timestamp;
  for (std::size_t k = first; k < end; ++k) {
    TrackedFrameRecord& r = records_[k];
    r.interpolated_from = first - 1;
    r.interpolated_to = end;
    r.interpolated_share = tb > ta ? (r.timestamp - ta) / (tb - ta) : 0;
    r.reference = records_[end].reference;
    r.predicted = false;
  }
}

Eigen::Isometry3d Tracker::recordPose(std::size_t k) const {
  const TrackedFrameRecord& r = records_[k];
  if (r.interpolated_from == TrackedFrameRecord::kNotInterpolated) return r.T_c_ref * resolvedPose(r.reference);
  const Eigen::Isometry3d Ta = recordPose(r.interpolated_from).inverse();  // camera-to-world
  const Eigen::Isometry3d Tb = recordPose(r.interpolated_to).inverse();
  const double s = r.interpolated_share;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(Ta.linear()).slerp(s, Eigen::Quaterniond(Tb.linear())).toRotationMatrix();
  T.translation() = (1 - s) * Ta.translation() + s * Tb.translation();
  return T.inverse();
}

void Tracker::updateLastFrame() {
  if (!last_) return;
  for (auto& p : last_->points) {  // points fused or culled since the last frame
    if (p && p->isBad()) p = p->replacement();
    if (p && MapPoint::onMovingObject(*p)) p = nullptr;  // its culling is pending in local mapping
  }
  // Local BA (or a loop correction) may have moved the reference keyframe since: the last frame moves with it, as
  // its trajectory entry does, so that the motion model predicts from where the map now puts it.
  if (last_->reference) last_->T_cw = last_T_c_ref_ * resolvedPose(last_->reference.get());
  addFarPoints(*last_);
}

void Tracker::addFarPoints(Frame& last) const {
  int tracked = 0;
  for (std::size_t i = 0; i < last.size(); ++i)
    tracked += last.points[i] && !last.outlier[i] && last.points[i]->observationCount() > 0;
  const bool wanted = tracked < settings_.far_points_below_inliers;
  const Eigen::Isometry3d T_wc = last.T_cw.inverse();
  for (std::size_t i = 0; i < last.size(); ++i) {
    MapPointPtr& p = last.points[i];
    if (p && p->isFar() && !wanted) p = nullptr;  // a far point carried from an earlier frame
    if (!wanted || p || last.depth[i] > 0) continue;
    // A far point carried on from frame to frame keeps its first direction: rotation does not drift while it is seen.
    const cv::KeyPoint& k = last.keys[i];
    p = MapPoint::farPoint(
        T_wc * (last.sensor->camera.backProject(k.pt.x, k.pt.y, 1.0).normalized() * kFarPointDistance),
        last.descriptors.row(static_cast<int>(i)));
    last.outlier[i] = 0;
  }
}

bool Tracker::holdRotationWithFarPoints(Frame& f) const {
  if (settings_.good_with_far_inliers <= 0) return false;
  const Frame& last = *last_;
  const int far = static_cast<int>(
      std::count_if(last.points.begin(), last.points.end(), [](const auto& p) { return p && p->isFar(); }));
  if (far < settings_.good_with_far_inliers) return false;
  // Searched around the pose the weak stretch predicts, in the motion model's wide window, for the last frame's far
  // points only: optimised with them alone, the position stays the prediction. (Temporary points at the last frame's
  // depth, to measure the position too, were tried: they helped facing a window and pulled the poses in the
  // people_at_start test, docs/generalisation.md.)
  const Eigen::Isometry3d predicted = weakPrediction();
  f.T_cw = predicted;
  std::fill(f.points.begin(), f.points.end(), nullptr);
  std::fill(f.line_matches.begin(), f.line_matches.end(), nullptr);
  matchByProjection(f, last, kMotionModelWideFactor * kMotionModelRadiusPx);
  for (auto& p : f.points)
    if (p && !p->isFar()) p = nullptr;
  if (farInliers(f) >= settings_.good_with_far_inliers) {
    optimizePose(f, line_optimisation_);
    if (farInliers(f) >= settings_.good_with_far_inliers) return true;
  }
  f.T_cw = predicted;
  std::fill(f.points.begin(), f.points.end(), nullptr);
  return false;
}

Eigen::Isometry3d Tracker::weakPrediction() const {
  // A weak stretch predicts with the mean motion from its first frame on (then decayed in velocity_).
  const std::optional<Eigen::Isometry3d>& motion = frames_since_measured_ == 0 ? mean_velocity_ : velocity_;
  return motion ? *motion * last_->T_cw : last_->T_cw;
}

int Tracker::farInliers(const Frame& f) {
  int n = 0;
  for (std::size_t i = 0; i < f.size(); ++i) n += f.points[i] && f.points[i]->isFar() && !f.outlier[i];
  return n;
}

void Tracker::createPointFromDepth(Frame& f, const KeyFramePtr& kf, std::size_t i) {
  auto p = std::make_shared<MapPoint>(map_.nextMapPointId(), f.T_cw.inverse() * f.unprojectCamera(i), kf.get());
  p->setColour(kf->colourAt(i));
  p->addObservation(kf.get(), i);
  kf->addMapPoint(p, i);
  p->updateDescriptor();
  p->updateNormalAndDepth();
  map_.addMapPoint(p);
  f.points[i] = p;
  f.outlier[i] = 0;
}

bool Tracker::startNewMap(Frame& f) {
  if (!last_) return false;
  const int id = map_.mapsCreated();  // only tracking takes map ids: this one is taken once the frame makes the map
  if (!initialize(f, last_->T_cw, id)) return false;
  map_.newMapId();
  ++maps_started_;
  weak_frames_ = blind_frames_ = unmapped_frames_ = 0;
  spdlog::info("frame {} ({:.3f} s): tracking lost, map {} started", f.id, f.timestamp, id);
  return true;
}

bool Tracker::canStartMap(const Frame& f) const {
  int with_depth = 0;
  for (float d : f.depth) with_depth += d > 0;
  return static_cast<int>(f.size()) >= settings_.min_init_keypoints && with_depth >= settings_.min_init_depth_keypoints;
}

bool Tracker::initialize(Frame& f, const Eigen::Isometry3d& T_cw, int map_id) {
  if (settings_.localization_only || !canStartMap(f)) return false;
  f.T_cw = T_cw;
  computeBoW(f);
  auto kf = std::make_shared<KeyFrame>(map_.nextKeyFrameId(), f);
  kf->setMapId(map_id);
  kf->setAnchor(true);
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.depth[i] > 0) createPointFromDepth(f, kf, i);
  for (std::size_t i = 0; i < f.lines.size(); ++i)
    if (f.lines[i].has_3d) createLineFromDepth(f, kf, i);
  mapper_.insertKeyFrame(kf);
  reference_ = kf;
  local_keyframes_ = {kf.get()};
  local_points_ = kf->validMapPoints();
  last_keyframe_frame_ = f.id;
  return true;
}

int Tracker::discardOutliers(Frame& f) {
  int kept = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f.points[i]) continue;
    if (f.outlier[i]) {
      f.points[i] = nullptr;
      f.outlier[i] = 0;
    } else if (f.points[i]->observationCount() > 0) {  // not a far point
      ++kept;
    }
  }
  for (std::size_t i = 0; i < f.lines.size(); ++i) {
    if (!f.line_matches[i]) continue;
    if (f.line_outlier[i]) {
      f.line_matches[i] = nullptr;
      f.line_outlier[i] = 0;
    } else {
      ++kept;
    }
  }
  return kept;
}

std::vector<MapLinePtr> Tracker::lastFrameLines() const {
  std::vector<MapLinePtr> out;
  if (!last_) return out;
  const Eigen::Isometry3d T_wc = last_->T_cw.inverse();
  for (std::size_t i = 0; i < last_->lines.size(); ++i) {
    const auto& m = last_->line_matches[i];
    if (m && !m->isBad() && m->observationCount() > 0) out.push_back(m);
    else if (last_->lines[i].has_3d)
      out.push_back(std::make_shared<MapLine>(0, T_wc * last_->lines[i].Pc_s, T_wc * last_->lines[i].Pc_e, 0,
                                              last_->lines[i].response));
  }
  return out;
}

int Tracker::matchLines(Frame& f, const std::vector<MapLinePtr>& candidates, double window_px) {
  if (f.mode != FeatureMode::PointLine || f.lines.empty()) return 0;
  return matchLinesByProjection(f, candidates, line_settings_, window_px);
}

bool Tracker::trackWithMotionModel(Frame& f) {
  f.T_cw = *velocity_ * last_->T_cw;
  std::fill(f.points.begin(), f.points.end(), nullptr);
  std::fill(f.line_matches.begin(), f.line_matches.end(), nullptr);
  const auto last_lines = f.mode == FeatureMode::PointLine ? lastFrameLines() : std::vector<MapLinePtr>{};
  int n = matchByProjection(f, *last_, kMotionModelRadiusPx) + matchLines(f, last_lines, line_settings_.window_px);
  if (n < kMotionModelMinMatches) {
    std::fill(f.points.begin(), f.points.end(), nullptr);
    std::fill(f.line_matches.begin(), f.line_matches.end(), nullptr);
    n = matchByProjection(f, *last_, kMotionModelWideFactor * kMotionModelRadiusPx) +
        matchLines(f, last_lines, kMotionModelWideFactor * line_settings_.window_px);
  }
  if (n < kMotionModelMinMatches && !local_points_.empty()) {
    // The last frame passed on (almost) no matches: its pose was predicted (people filled the view) or it tracked
    // too little. The local map's points, searched around the predicted pose, are what the frame can still find.
    std::fill(f.points.begin(), f.points.end(), nullptr);
    std::fill(f.line_matches.begin(), f.line_matches.end(), nullptr);
    std::vector<MapPointPtr> candidates;
    for (const auto& p : local_points_)
      if (!MapPoint::onMovingObject(*p)) candidates.push_back(p);
    n = matchByProjection(f, candidates, kPredictedLocalMapRadius) +
        matchLines(f, local_lines_, kMotionModelWideFactor * line_settings_.window_px);
  }
  if (n < kMotionModelMinMatches) return false;
  optimizePose(f, line_optimisation_);
  return discardOutliers(f) >= kMotionModelMinInliers;
}

bool Tracker::trackReferenceKeyFrame(Frame& f) {
  if (!reference_ || reference_->isBad()) return false;
  std::vector<MapPointPtr> matches;
  if (matchByDescriptor(*reference_, f, kReferenceRatio, matches) < kReferenceMinMatches) return false;
  f.points = matches;
  f.T_cw = last_ ? last_->T_cw : reference_->pose();
  std::fill(f.line_matches.begin(), f.line_matches.end(), nullptr);
  if (f.mode == FeatureMode::PointLine)
    matchLines(f, lastFrameLines(), kReferenceLineWindowFactor * line_settings_.window_px);
  optimizePose(f, line_optimisation_);
  return discardOutliers(f) >= kReferenceMinInliers;
}

void Tracker::updateLocalMap(Frame& f) {
  // Keyframes that see the frame's points, weighted by how many; plus their best neighbours and tree relatives.
  std::map<KeyFrame*, int, KeyFrameIdLess> counter;
  for (const auto& p : f.points) {
    if (!p || p->isBad()) continue;
    for (const auto& [kf, idx] : p->observations())
      if (!kf->isBad()) counter[kf]++;
  }
  if (counter.empty()) return;
  std::vector<std::pair<int, KeyFrame*>> ranked;
  for (auto& [kf, n] : counter) ranked.emplace_back(n, kf);
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second->id < b.second->id;
  });
  std::set<KeyFrame*, KeyFrameIdLess> in;
  local_keyframes_.clear();
  auto add = [&](KeyFrame* kf) {
    if (kf && !kf->isBad() && local_keyframes_.size() < kMaxLocalKeyFrames && in.insert(kf).second)
      local_keyframes_.push_back(kf);
  };
  for (auto& [n, kf] : ranked) add(kf);
  const std::size_t first_ring = local_keyframes_.size();
  for (std::size_t k = 0; k < first_ring; ++k) {
    KeyFrame* kf = local_keyframes_[k];
    for (KeyFrame* n : kf->bestCovisible(kLocalMapCovisible)) add(n);
    for (KeyFrame* c : kf->children()) add(c);
    add(kf->parent());
  }
  if (auto ref = map_.find(ranked.front().second)) {
    reference_ = ref;
  }
  std::set<MapPoint*> seen;
  local_points_.clear();
  for (KeyFrame* kf : local_keyframes_)
    for (const auto& p : kf->validMapPoints())
      if (seen.insert(p.get()).second) local_points_.push_back(p);
  std::set<MapLine*> seen_lines;
  local_lines_.clear();
  for (KeyFrame* kf : local_keyframes_)
    for (const auto& l : kf->validMapLines())
      if (seen_lines.insert(l.get()).second) local_lines_.push_back(l);
}

void Tracker::cullDynamicPoints(Frame& f) {
  // A map point seen where a moving object is, at the depth measured there, lies on the object (a point behind
  // the object is occluded, not dynamic: its depth is larger than the measured one).
  if (f.dynamic_mask.empty() || f.depth_image.empty()) return;
  for (const auto& p : local_points_) {
    if (!p || p->isBad()) continue;
    Projection pr;
    if (!projectInFrustum(*p, f.T_cw, *f.sensor, pr, -1.0)) continue;
    const int u = cvRound(pr.u), v = cvRound(pr.v);
    if (u < 0 || v < 0 || u >= f.dynamic_mask.cols || v >= f.dynamic_mask.rows) continue;
    if (!f.dynamic_mask.at<uint8_t>(v, u)) continue;
    const float measured = f.depth_image.at<float>(v, u);
    const double z = (f.T_cw * p->position()).z();
    if (measured <= 0 || std::abs(measured - z) > kDynamicDepthShare * z) continue;
    p->increaseDynamic();
    if (MapPoint::onMovingObject(*p) && !settings_.localization_only) mapper_.requestCull(p);
  }
}

int Tracker::trackLocalMap(Frame& f) {
  updateLocalMap(f);
  cullDynamicPoints(f);
  // Points already matched are not searched again.
  std::set<MapPoint*> matched;
  for (const auto& p : f.points)
    if (p) matched.insert(p.get());
  std::vector<MapPointPtr> candidates;
  for (const auto& p : local_points_)  // points on moving objects wait for local mapping to cull them
    if (!matched.count(p.get()) && !MapPoint::onMovingObject(*p)) candidates.push_back(p);
  for (const auto& p : f.points)
    if (p) {
      p->increaseVisible();
    }
  const bool recently =
      relocalisations_ > 0 && f.id < last_relocalisation_frame_ + kWideLocalMapFramesAfterRelocalisation;
  matchByProjection(f, candidates, recently ? kLocalMapRadiusAfterRelocalisation : settings_.local_map_radius);
  if (f.mode == FeatureMode::PointLine && !f.lines.empty()) {
    for (const auto& l : local_lines_) {
      LineProjection pr;
      if (!l->isBad() && projectLine(l->start(), l->end(), f.T_cw, *f.sensor, pr)) l->increaseVisible();
    }
    // Lines from the last frame's depth only bridge frames until map lines exist: the final pose uses map lines
    // where there are enough of them (each temporary line carries the last frame's pose error along).
    std::vector<MapLinePtr> temporary(f.lines.size());
    for (std::size_t i = 0; i < f.lines.size(); ++i)
      if (f.line_matches[i] && f.line_matches[i]->observationCount() == 0) temporary[i] = std::move(f.line_matches[i]);
    const int in_map = static_cast<int>(std::count_if(f.line_matches.begin(), f.line_matches.end(),
                                                      [](const auto& m) { return m != nullptr; })) +
                       matchLines(f, local_lines_, line_settings_.window_px);
    if (in_map < kMinMapLinesWithoutTemporary)
      for (std::size_t i = 0; i < f.lines.size(); ++i)
        if (!f.line_matches[i] && temporary[i]) f.line_matches[i] = temporary[i];
  }
  optimizePose(f, line_optimisation_);
  int inliers = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f.points[i]) continue;
    if (!f.outlier[i]) {
      f.points[i]->increaseFound();
      if (f.points[i]->observationCount() > 0) ++inliers;  // not a far point
    }
  }
  for (std::size_t i = 0; i < f.lines.size(); ++i) {
    if (!f.line_matches[i] || f.line_outlier[i]) continue;
    if (f.line_matches[i]->observationCount() > 0) f.line_matches[i]->increaseFound();
    ++inliers;  // a line constrains the pose like a point does (lines from the last frame's depth included)
  }
  return inliers;
}

bool Tracker::needKeyFrame(const Frame& f, int inliers) const {
  if (settings_.localization_only) return false;
  const std::size_t kfs = map_.keyFrameCount();
  const int ref_matches =
      reference_ ? reference_->trackedMapPoints(kfs <= kYoungMapKeyFrames ? kYoungMapMinObservations : kMinObservations)
                 : 0;
  // The ratio tests compare like with like: the frame's tracked map points against the reference's. Counting the
  // frame's lines too would delay keyframes in Point-Line frames against a reference made without lines (each
  // short dip of the score below the threshold shifted the keyframes that follow; sitting_halfsphere).
  int point_inliers = 0, tracked_close = 0, untracked_close = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    point_inliers += f.points[i] && !f.outlier[i] && f.points[i]->observationCount() > 0;
    if (f.depth[i] <= 0 || f.depth[i] > f.sensor->depth_threshold) continue;
    if (f.points[i] && !f.outlier[i]) ++tracked_close;
    else ++untracked_close;
  }
  bool need_close = tracked_close < kMaxTrackedClose && untracked_close > kMinUntrackedClose;
  if (f.mode == FeatureMode::PointLine && point_line_run_ >= line_settings_.keyframe_after_frames) {
    // Point-Line frames also need map lines to track against: new ones come with keyframes. Not for a score
    // that dips below the threshold for a few frames (sitting_xyz: each such keyframe cost accuracy, docs/lines.md).
    int tracked_lines = 0, new_lines = 0;
    for (std::size_t i = 0; i < f.lines.size(); ++i) {
      const bool in_map = f.line_matches[i] && f.line_matches[i]->observationCount() > 0;
      tracked_lines += in_map;
      // Only lines a keyframe would map: far ones (a wall beyond the depth threshold) never become map lines, so
      // counting them asked for a keyframe in every frame while they were in view (fr3 walking_xyz's real path).
      new_lines += !in_map && lineMakesMapLine(f, i);
    }
    need_close = need_close || (tracked_lines < kMaxTrackedLines && new_lines > kMinNewLines);
  }
  const double ratio = kfs < kYoungMapKeyFrames ? kYoungMapRefRatio : kRefRatio;
  const bool c1a = f.id >= last_keyframe_frame_ + settings_.max_frames_between_keyframes;
  const bool c1b = mapper_.idle();
  const bool c1c = point_inliers < kWeakRefRatio * ref_matches || need_close;
  const bool c2 = (point_inliers < ratio * ref_matches || need_close) && inliers > kKeyFrameInliersAbove;
  if (!((c1a || c1b || c1c) && c2)) return false;
  return mapper_.idle() || mapper_.queued() < kMaxQueuedForKeyFrame;
}

void Tracker::createKeyFrame(Frame& f) {
  computeBoW(f);
  auto kf = std::make_shared<KeyFrame>(map_.nextKeyFrameId(), f);
  kf->setMapId(reference_ ? reference_->mapId() : 0);  // the map tracking is in (relocalisation may have changed it)
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.points[i] && !f.outlier[i] && !f.points[i]->isFar()) kf->addMapPoint(f.points[i], i);
  // New points from depth, nearest first: all close ones, and at least `close_points_created` in any case.
  std::vector<std::pair<float, std::size_t>> by_depth;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.depth[i] > 0) by_depth.emplace_back(f.depth[i], i);
  std::sort(by_depth.begin(), by_depth.end());
  int created = 0, considered = 0;
  for (auto [d, i] : by_depth) {
    const bool has = f.points[i] && !f.outlier[i] && f.points[i]->observationCount() > 0;
    if (!has) {
      createPointFromDepth(f, kf, i);
      ++created;
    }
    ++considered;
    if (d > f.sensor->depth_threshold && considered > settings_.close_points_created) break;
  }
  for (std::size_t i = 0; i < f.lines.size(); ++i) {
    const auto& m = f.line_matches[i];
    if (m && !f.line_outlier[i] && m->observationCount() > 0) kf->addMapLine(m, i);
    else if (lineMakesMapLine(f, i)) createLineFromDepth(f, kf, i);
  }
  mapper_.insertKeyFrame(kf);
  reference_ = kf;
  last_keyframe_frame_ = f.id;
}

bool Tracker::lineMakesMapLine(const Frame& f, std::size_t i) {
  const LineFeature& l = f.lines[i];
  return l.has_3d && l.Pc_s.z() < f.sensor->depth_threshold && l.Pc_e.z() < f.sensor->depth_threshold;
}

void Tracker::createLineFromDepth(Frame& f, const KeyFramePtr& kf, std::size_t i) {
  const Eigen::Isometry3d T_wc = f.T_cw.inverse();
  const LineFeature& l = f.lines[i];
  auto ml = std::make_shared<MapLine>(map_.nextMapLineId(), T_wc * l.Pc_s, T_wc * l.Pc_e, kf->id, l.response);
  ml->addObservation(kf.get(), i);
  kf->addMapLine(ml, i);
  map_.addMapLine(ml);
  f.line_matches[i] = ml;
  f.line_outlier[i] = 0;
}

void Tracker::setPlaceRecognition(const Vocabulary* vocabulary, KeyFrameDatabase* database) {
  vocabulary_ = vocabulary && !vocabulary->empty() ? vocabulary : nullptr;
  keyframe_database_ = database;
}

void Tracker::computeBoW(Frame& f) const {
  if (vocabulary_ && f.bow.empty()) vocabulary_->transform(f.descriptors, f.bow, f.bow_features, kDirectIndexLevel);
}

std::vector<KeyFramePtr> Tracker::bruteForceRelocalisationCandidates() const {
  // The most recent keyframes and an even sample of the older ones.
  const auto kfs = map_.keyFrames();
  const std::size_t n = settings_.relocalisation_candidates;
  if (n == 0) return {};
  if (kfs.size() <= n) return kfs;
  std::vector<KeyFramePtr> candidates;
  for (std::size_t k = 0; k < n / 2; ++k) candidates.push_back(kfs[kfs.size() - 1 - k]);
  const double step = static_cast<double>(kfs.size() - n / 2) / (n - n / 2);
  for (std::size_t k = 0; k < n - n / 2; ++k) candidates.push_back(kfs[static_cast<std::size_t>(k * step)]);
  return candidates;
}

bool Tracker::relocalise(Frame& f) {
  // With a vocabulary: the keyframes the database finds similar (ORB-SLAM's rules), matched through the direct
  // index; without: a fixed sample of keyframes, matched exhaustively.
  const bool bow = vocabulary_ && keyframe_database_;
  std::vector<KeyFramePtr> candidates;
  if (bow) {
    computeBoW(f);
    candidates = keyframe_database_->relocalisationCandidates(f.bow, settings_.relocalisation_best_single);
  } else {
    candidates = bruteForceRelocalisationCandidates();
  }
  spdlog::debug("frame {}: relocalisation, {} candidate keyframes", f.id, candidates.size());
  for (const auto& kf : candidates) {
    if (kf->isBad()) continue;
    std::vector<MapPointPtr> matches;
    const int n = bow ? searchByBoW(*kf, f, kRelocRatio, matches) : matchByDescriptor(*kf, f, kRelocRatio, matches);
    bool found = n >= kRelocMinMatches && relocaliseFromMatches(f, *kf, matches);
    DepthAgreement depth;
    if (found) depth = depthAgreement(f, *kf);
    // A copy of the place (the sim's carpet and walls repeat every 1.2 m; tiled floors do too) agrees with most of
    // the measured depth, but some of the recognised neighbourhood's points then lie in free space: at the right
    // place (nearly) none do.
    const bool copy = depth.seen_through >= kMinSeenThroughToReject &&
                      depth.seen_through > kMaxSeenThroughShare * (depth.agree + depth.seen_through);
    spdlog::debug(
        "frame {}: relocalisation against keyframe {} (t {:.2f}): {} matches{} (map against depth: {} "
        "agree, {} seen through{})",
        f.id, kf->id, kf->timestamp, n, found ? ", relocalised" : "", depth.agree, depth.seen_through,
        found && copy ? ": a copy of the place, rejected" : "");
    found = found && !copy;
    if (!found) continue;
    reference_ = kf;
    last_relocalisation_frame_ = f.id;
    ++relocalisations_;
    return true;
  }
  // Nothing of a failed (or rejected) attempt stays on the frame.
  std::fill(f.points.begin(), f.points.end(), nullptr);
  std::fill(f.line_matches.begin(), f.line_matches.end(), nullptr);
  return false;
}

DepthAgreement depthAgreement(const Frame& f, const KeyFrame& kf) {
  DepthAgreement a;
  if (f.depth_image.empty()) return a;
  const PinholeCamera& c = f.sensor->camera;
  std::set<MapPoint*> seen;
  std::vector<KeyFrame*> kfs = kf.bestCovisible(kDepthCheckCovisible);
  kfs.push_back(const_cast<KeyFrame*>(&kf));
  for (KeyFrame* k : kfs) {
    if (k->isBad()) continue;
    for (const auto& p : k->validMapPoints()) {
      if (!seen.insert(p.get()).second) continue;
      const Eigen::Vector3d pc = f.T_cw * p->position();
      if (pc.z() < kDepthCheckMinDepthM) continue;
      const int u = static_cast<int>(std::lround(c.fx * pc.x() / pc.z() + c.cx)),
                v = static_cast<int>(std::lround(c.fy * pc.y() / pc.z() + c.cy));
      if (u < 0 || v < 0 || u >= f.depth_image.cols || v >= f.depth_image.rows) continue;
      const float d = f.depth_image.at<float>(v, u);
      if (!(d > 0)) continue;
      const double tolerance = std::max(kDepthAgreeMinM, kDepthAgreeShare * d);
      if (std::abs(pc.z() - d) <= tolerance) ++a.agree;
      else if (pc.z() < d - tolerance) ++a.seen_through;  // farther: occluded by something nearer, no evidence
    }
  }
  return a;
}

bool Tracker::relocaliseFromMatches(Frame& f, const KeyFrame& kf, const std::vector<MapPointPtr>& matches) {
  std::vector<cv::Point3f> obj;
  std::vector<cv::Point2f> img;
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (matches[i]) {
      const Eigen::Vector3d p = matches[i]->position();
      obj.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      img.push_back(f.keys[i].pt);
      idx.push_back(i);
    }
  cv::Mat rvec, tvec;
  std::vector<int> inl;
  const PinholeCamera& c = f.sensor->camera;
  if (!cv::solvePnPRansac(obj, img, c.cameraMatrix(), cv::noArray(), rvec, tvec, false, kPnpIterations,
                          kPnpReprojectionErrorPx, kPnpConfidence, inl) ||
      inl.size() < kPnpMinInliers)
    return false;
  // OpenCV refines the RANSAC model on its inliers with an iterative solver that can run off to a degenerate pose
  // (every point hundreds of metres ahead) and still reports the RANSAC inliers: keep only the inliers the
  // returned pose really explains, and solve once more from them by EPnP (no iteration to diverge) when it lost some.
  auto explained = [&](const cv::Mat& rv, const cv::Mat& tv) {
    std::vector<cv::Point2f> proj;
    cv::projectPoints(obj, rv, tv, c.cameraMatrix(), cv::noArray(), proj);
    std::vector<int> kept;
    for (int k : inl) {
      const cv::Point2f d = proj[k] - img[k];
      if (d.dot(d) <= kPnpReprojectionErrorPx * kPnpReprojectionErrorPx) kept.push_back(k);
    }
    return kept;
  };
  std::vector<int> kept = explained(rvec, tvec);
  if (kept.size() < inl.size()) {
    std::vector<cv::Point3f> inl_obj;
    std::vector<cv::Point2f> inl_img;
    for (int k : inl) {
      inl_obj.push_back(obj[k]);
      inl_img.push_back(img[k]);
    }
    cv::Mat rv, tv;
    if (cv::solvePnP(inl_obj, inl_img, c.cameraMatrix(), cv::noArray(), rv, tv, false, cv::SOLVEPNP_EPNP)) {
      std::vector<int> again = explained(rv, tv);
      if (again.size() > kept.size()) {
        kept = std::move(again);
        rvec = rv;
        tvec = tv;
      }
    }
  }
  if (kept.size() < kPnpMinInliers) return false;
  inl = std::move(kept);
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) T.linear()(a, b) = R.at<double>(a, b);
    T.translation()[a] = tvec.at<double>(a);
  }
  f.T_cw = T;
  // The pose rests on these point matches alone: no match of an earlier attempt on this frame (lines included, which
  // would pull the optimisation towards that attempt's pose) may stay.
  std::fill(f.points.begin(), f.points.end(), nullptr);
  std::fill(f.line_matches.begin(), f.line_matches.end(), nullptr);
  for (int k : inl) f.points[idx[k]] = matches[idx[k]];
  int good = optimizePose(f);
  if (good < kPnpMinInliers) return false;
  discardOutliers(f);
  auto matched = [&] {
    std::vector<char> already(f.size(), 0);
    for (std::size_t i = 0; i < f.size(); ++i) already[i] = f.points[i] != nullptr;
    return already;
  };
  // Too few inliers: more of the keyframe's points by projection with the pose found, wide then narrow (ORB-SLAM's
  // 10 px / 100 bits, then 3 px / 64 bits once the pose is better).
  if (good < kRelocMinInliers &&
      matchByProjection(f, kf, matched(), kRelocWideRadiusPx, kRelocWideMaxDistance) + good >= kRelocMinInliers) {
    good = optimizePose(f);
    if (good > kRelocNarrowInliersAbove && good < kRelocMinInliers &&
        matchByProjection(f, kf, matched(), kRelocNarrowRadiusPx, kRelocNarrowMaxDistance) + good >= kRelocMinInliers)
      good = optimizePose(f);
    discardOutliers(f);
  }
  return good >= kRelocMinInliers;
}

}  // namespace ilslam
