#pragma once
// Tracking: estimates the pose of every frame against the map (constant-velocity prediction and search by
// projection, else the reference keyframe by descriptors, then the local map), decides keyframes, and
// relocalises (PnP-RANSAC against keyframes) when lost. States: NotInitialized -> Ok <-> Lost.
#include <memory>
#include <optional>
#include <vector>

#include "map/frame.hpp"
#include "map/map.hpp"
#include "mapping/local_mapper.hpp"
#include "optimize/line_residual.hpp"

namespace ilslam {

enum class TrackingState { NotInitialized, Ok, Lost };
const char* toString(TrackingState s);

struct TrackingSettings {
  int min_init_keypoints = 500;      // keypoints needed to start the map
  int min_init_depth_keypoints = 150;
  int max_frames_between_keyframes = 30;
  int min_local_map_inliers = 30;    // tracking succeeds with at least this many inliers (50 after relocalising)
  double local_map_radius = 3.0;     // search radius factor for local map points (ORB-SLAM uses 3 for RGB-D)
  std::size_t relocalisation_candidates = 40;
  int close_points_created = 100;    // at least this many depth points per new keyframe
};

struct TrackedFrameRecord {
  double timestamp = 0;
  KeyFrame* reference = nullptr;       // pose stored relative to it, so later map corrections move the frame too
  Eigen::Isometry3d T_c_ref = Eigen::Isometry3d::Identity();
  bool tracked = false;
};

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
    int inliers = 0;
    int line_inliers = 0;  // matched lines kept by the last optimisation (Point-Line frames)
    std::vector<char> line_matched;  // per frame line
  };
  Result track(std::unique_ptr<Frame> frame);

  TrackingState state() const { return state_; }
  const std::vector<TrackedFrameRecord>& records() const { return records_; }
  int lostEvents() const { return lost_events_; }
  int dynamicPointsCulled() const { return dynamic_culled_; }
  int relocalisations() const { return relocalisations_; }

 private:
  bool initialize(Frame& f);
  bool trackWithMotionModel(Frame& f);
  bool trackReferenceKeyFrame(Frame& f);
  bool relocalise(Frame& f);
  int trackLocalMap(Frame& f);
  void updateLocalMap(Frame& f);
  // inliers: points and lines of the final pose (at least 16 for a keyframe); the ratio tests count points only.
  bool needKeyFrame(const Frame& f, int inliers) const;
  void createKeyFrame(Frame& f);
  // A map point at keypoint i's depth, observed by kf and matched to the frame.
  void createPointFromDepth(Frame& f, const KeyFramePtr& kf, std::size_t i);
  int discardOutliers(Frame& f);
  // Lines of the last frame as projection candidates: its map lines, else lines made from its own depth
  // (temporary, like ORB-SLAM's visual-odometry points, not in the map).
  std::vector<MapLinePtr> lastFrameLines() const;
  int matchLines(Frame& f, const std::vector<MapLinePtr>& candidates, double window_px);
  void createLineFromDepth(Frame& f, const KeyFramePtr& kf, std::size_t i);
  // Whether a keyframe made from f would turn line i, if not matched to the map, into a map line.
  static bool lineMakesMapLine(const Frame& f, std::size_t i);

  Map& map_;
  LocalMapper& mapper_;
  TrackingSettings settings_;
  LineSettings line_settings_;
  LineOptimisation line_optimisation_;
  std::vector<MapLinePtr> local_lines_;
  TrackingState state_ = TrackingState::NotInitialized;
  std::unique_ptr<Frame> last_;
  KeyFramePtr reference_;
  std::vector<KeyFrame*> local_keyframes_;
  std::vector<MapPointPtr> local_points_;
  std::optional<Eigen::Isometry3d> velocity_;
  std::uint64_t last_keyframe_frame_ = 0, last_relocalisation_frame_ = 0;
  std::vector<TrackedFrameRecord> records_;
  int lost_events_ = 0, relocalisations_ = 0, dynamic_culled_ = 0;
  int point_line_run_ = 0;  // consecutive Point-Line frames up to the current one
  void cullDynamicPoints(Frame& f);
};

}  // namespace ilslam
