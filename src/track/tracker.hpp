#pragma once
// Tracking: estimates the pose of every frame against the map (constant-velocity prediction and search by
// projection, else the reference keyframe by descriptors, then the local map), decides keyframes, and
// relocalises (PnP-RANSAC against keyframes) when lost. States: NotInitialized -> Ok <-> Lost.
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "ilslam/types.hpp"
#include "map/frame.hpp"
#include "map/map.hpp"
#include "mapping/local_mapper.hpp"
#include "optimize/line_residual.hpp"

namespace ilslam {

class Vocabulary;
class KeyFrameDatabase;

struct TrackedFrameRecord {
  double timestamp = 0;
  KeyFrame* reference = nullptr;  // pose stored relative to it, so later map corrections move the frame too
  Eigen::Isometry3d T_c_ref = Eigen::Isometry3d::Identity();
  bool tracked = false;        // the frame has a pose
  bool weak = false;           // ... from weak tracking (TrackingState::Weak)
  bool predicted = false;      // ... predicted by the motion model alone (until tracking recovers and interpolates it)
  bool rotation_held = false;  // ... its rotation measured by far points, its position predicted (not interpolated)
  bool relocalised = false;    // the pose came from relocalisation
  bool new_map = false;        // the frame started a new map of the atlas
  // A frame of a weak stretch that ended in a measured pose: its pose is this share of the way (by time) from the
  // pose of record interpolated_from to that of record interpolated_to, both read when the pose is, so that it
  // follows later corrections of either end (T_c_ref is then unused; reference is the end's keyframe, for its map).
  static constexpr std::size_t kNotInterpolated = static_cast<std::size_t>(-1);
  std::size_t interpolated_from = kNotInterpolated, interpolated_to = kNotInterpolated;
  double interpolated_share = 0;
};

// A pose (f.T_cw) against the measured depth (f.depth_image): of the map points of `kf` and its 10 best covisible
// keyframes that project into the frame where it has depth, those within max(0.1 m, 5 %) of it agree, and those in
// front of it are seen through (the camera would see them and does not: after relocalisation, the matches came from
// a copy of the place, e.g. a repeated texture). Points behind the measured surface are occluded: no evidence.
struct DepthAgreement {
  int agree = 0, seen_through = 0;
};
DepthAgreement depthAgreement(const Frame& f, const KeyFrame& kf);

class Tracker {
 public:
  // In Point-Line frames (frame.mode) lines are matched and optimised with the points, with these settings.
  Tracker(Map& map, LocalMapper& mapper, const TrackingSettings& settings, const LineSettings& lines = {},
          const LineOptimisation& line_optimisation = {});

  struct Result {
    TrackingState state = TrackingState::NotInitialized;
    Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();
    bool keyframe = false;
    bool relocalised = false;
    bool new_map = false;  // the frame started a new map of the atlas
    int inliers = 0;
    int far_inliers = 0;             // points at infinity kept by it (rotation only)
    int line_inliers = 0;            // matched lines kept by the last optimisation (Point-Line frames)
    std::vector<char> line_matched;  // per frame line
  };
  Result track(std::unique_ptr<Frame> frame);

  TrackingState state() const { return state_; }
  const std::vector<TrackedFrameRecord>& records() const { return records_; }
  // World-to-camera pose of records()[k] (a tracked one) in the map as it is now.
  Eigen::Isometry3d recordPose(std::size_t k) const;
  int lostEvents() const { return lost_events_; }
  int weakEvents() const { return weak_events_; }  // times good tracking became weak
  // The constant-velocity motion into the last tracked frame (none after a loss or a relocalisation); in a weak
  // stretch, the mean motion it predicts with (tracking.velocity_frames), decaying.
  const std::optional<Eigen::Isometry3d>& velocity() const { return velocity_; }
  // The mean motion between the last measured poses, up to tracking.velocity_frames of them.
  const std::optional<Eigen::Isometry3d>& meanVelocity() const { return mean_velocity_; }
  // Re-anchors the last frame to its reference keyframe's current pose (ORB-SLAM's UpdateLastFrame); track() calls
  // it first. Public for tests.
  void updateLastFrame();
  const Frame* lastFrame() const { return last_.get(); }
  int relocalisations() const { return relocalisations_; }
  int mapsStarted() const { return maps_started_; }  // new maps after a loss (the first map not counted)
  // Bag-of-words place recognition: new keyframes get their BoW vectors and join the database, and relocalise()
  // takes its candidates from it (without: descriptor matching against `relocalisation_candidates` keyframes).
  // Both must outlive the tracker; call before the first frame.
  void setPlaceRecognition(const Vocabulary* vocabulary, KeyFrameDatabase* database);
  // The map was loaded from a file (before the first frame): tracking starts lost, so that the first frames
  // relocalise in that map (bag-of-words candidates) instead of starting a new one.
  void startFromLoadedMap();

 private:
  // The first keyframe of a map (map_id) from a frame with enough keypoints with depth, at pose T_cw.
  bool initialize(Frame& f, const Eigen::Isometry3d& T_cw = Eigen::Isometry3d::Identity(), int map_id = 0);
  // A new map from f at the last frame's pose, under a new map id (false: f cannot start a map).
  bool startNewMap(Frame& f);
  bool canStartMap(const Frame& f) const;  // enough keypoints, with depth, for a map's first keyframe
  bool trackWithMotionModel(Frame& f);
  bool trackReferenceKeyFrame(Frame& f);
  bool relocalise(Frame& f);
  std::vector<KeyFramePtr> bruteForceRelocalisationCandidates() const;  // without a vocabulary
  // The frame's pose from its matches with a keyframe's points: PnP-RANSAC, pose optimisation, guided search by
  // projection in the keyframe and again optimisation (ORB-SLAM's); true with at least 50 inliers.
  bool relocaliseFromMatches(Frame& f, const KeyFrame& kf, const std::vector<MapPointPtr>& matches);

  void computeBoW(Frame& f) const;  // bag of words and direct index, when there is a vocabulary
  // After a weak stretch ends in good tracking: its poses (predicted, or weak frames' own) become the interpolation
  // between the measured poses before and after it.
  void interpolateWeakStretch();
  int trackLocalMap(Frame& f);
  void updateLocalMap(Frame& f);
  // inliers: points and lines of the final pose (at least 16 for a keyframe); the ratio tests count points only.
  bool needKeyFrame(const Frame& f, int inliers) const;
  void createKeyFrame(Frame& f);
  // A map point at keypoint i's depth, observed by kf and matched to the frame.
  void createPointFromDepth(Frame& f, const KeyFramePtr& kf, std::size_t i);
  int discardOutliers(Frame& f);  // map points and lines kept (far points stay, uncounted)
  // The frame's pose left the motion model's prediction further than a hand-held camera moves in that time
  // (tracking.max_jump_m, max_jump_deg).
  bool jumpedFromPrediction(const Frame& f, const Eigen::Isometry3d& prediction) const;
  // The motion from the last frame to f (both measured) becomes the velocity, and joins the mean velocity.
  void measureVelocity(const Frame& f);
  void resetVelocity();
  // The last frame is the one just before f, and its pose was measured: their difference is a motion.
  bool followsMeasuredFrame(const Frame& f) const {
    return last_ && last_->id + 1 == f.id && frames_since_measured_ == 0;
  }
  // Temporary points at infinity for the last frame's keypoints without depth (tracking.far_points_below_inliers).
  void addFarPoints(Frame& last) const;
  static int farInliers(const Frame& f);  // far points matched to f and kept by its pose
  // A weak frame's rotation from the last frame's far points at the predicted position (true with at least
  // tracking.good_with_far_inliers of them kept; f keeps its far matches), else f is left at the prediction.
  bool holdRotationWithFarPoints(Frame& f) const;
  // The pose of a frame that weak tracking predicts: the last frame's moved by the stretch's motion.
  Eigen::Isometry3d weakPrediction() const;
  // Lines of the last frame as projection candidates: its map lines, else lines made from its own depth
  // (temporary, like ORB-SLAM's visual-odometry points, not in the map).
  std::vector<MapLinePtr> lastFrameLines() const;
  int matchLines(Frame& f, const std::vector<MapLinePtr>& candidates, double window_px);
  void createLineFromDepth(Frame& f, const KeyFramePtr& kf, std::size_t i);
  // Whether a keyframe made from f would turn line i, if not matched to the map, into a map line.
  static bool lineMakesMapLine(const Frame& f, std::size_t i);

  Map& map_;
  LocalMapper& mapper_;
  const Vocabulary* vocabulary_ = nullptr;
  KeyFrameDatabase* keyframe_database_ = nullptr;
  TrackingSettings settings_;
  LineSettings line_settings_;
  LineOptimisation line_optimisation_;
  std::vector<MapLinePtr> local_lines_;
  TrackingState state_ = TrackingState::NotInitialized;
  std::unique_ptr<Frame> last_;
  int frames_since_measured_ = 0;  // 0: last_'s pose came from matches; else last_ and as many before it predicted
  KeyFramePtr reference_;
  std::vector<KeyFrame*> local_keyframes_;
  std::vector<MapPointPtr> local_points_;
  std::optional<Eigen::Isometry3d> velocity_;       // the last motion between two measured poses
  std::optional<Eigen::Isometry3d> mean_velocity_;  // the mean of recent_motions_
  std::deque<Eigen::Isometry3d> recent_motions_;    // between consecutive measured poses, the newest last
  std::uint64_t last_keyframe_frame_ = 0, last_relocalisation_frame_ = 0;
  std::vector<TrackedFrameRecord> records_;
  Eigen::Isometry3d last_T_c_ref_ = Eigen::Isometry3d::Identity();  // the last frame relative to its reference
  int lost_events_ = 0, relocalisations_ = 0, weak_events_ = 0, maps_started_ = 0;
  int weak_frames_ = 0;      // consecutive weak frames up to the current one
  int blind_frames_ = 0;     // consecutive blind frames (too few keypoints to track) up to the current one
  int unmapped_frames_ = 0;  // consecutive frames that could start a map but neither tracked nor relocalised
  int point_line_run_ = 0;   // consecutive Point-Line frames up to the current one
  void cullDynamicPoints(Frame& f);
};

}  // namespace ilslam
