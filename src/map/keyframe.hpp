#pragma once
// A keyframe: a frame kept in the map, with its observations, its covisibility links (how many map points it
// shares with each other keyframe) and its place in the spanning tree.
#include <Eigen/Geometry>
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <vector>

#include "map/frame.hpp"
#include "map/map_line.hpp"
#include "map/map_point.hpp"

namespace ilslam {

// Everything a keyframe is made of, as a map file stores it (src/map/map_file): the restore constructor below builds
// a keyframe from it without a Frame. Covisibility, the spanning tree and point associations are set afterwards.
struct KeyFrameData {
  std::uint64_t id = 0, frame_id = 0;
  double timestamp = 0;
  const SensorModel* sensor = nullptr;
  std::vector<cv::KeyPoint> keys;
  cv::Mat descriptors;                // keys.size() x 32 CV_8U
  std::vector<float> depth, u_right;  // keys.size() each
  FeatureMode mode = FeatureMode::Point;
  std::vector<LineFeature> lines;
  std::vector<cv::Vec3b> colours;  // empty or keys.size()
  BowVector bow;
  FeatureVector bow_features;
  float dynamic_fraction = 0;
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();
  int map_id = 0;
  bool anchor = false;
  bool bad = false;  // culled: out of the graphs, placed through T_cp relative to its parent
  Eigen::Isometry3d T_cp = Eigen::Isometry3d::Identity();
};

class KeyFrame {
 public:
  KeyFrame(std::uint64_t id, const Frame& frame);
  // A keyframe restored from a map file (no images kept). Throws std::invalid_argument when the per-keypoint
  // vectors disagree in size or there is no sensor.
  explicit KeyFrame(KeyFrameData data);

  const std::uint64_t id;
  const std::uint64_t frame_id;
  const double timestamp;
  const SensorModel* const sensor;
  // Immutable copies of the frame's measurements.
  const std::vector<cv::KeyPoint> keys;
  const cv::Mat descriptors;
  const std::vector<float> depth;
  const std::vector<float> u_right;
  const FeatureMode mode;
  const std::vector<LineFeature> lines;  // empty unless the frame was in Point-Line mode
  const std::vector<cv::Vec3b> colours;  // BGR per keypoint (may be empty)
  // The frame's colour (CV_8UC3), depth (CV_32F metres) and dynamic mask (CV_8U, may be empty) at 1/step of the
  // image size (step = 0: not kept), for the dense map export; a mask pixel is dynamic if any of its block was.
  struct Images {
    cv::Mat bgr, depth, mask;
    int step = 0;
  };
  const Images images;
  // The frame's bag of words and direct index, computed once before the keyframe is made (empty without a vocabulary).
  const BowVector bow;
  const FeatureVector bow_features;
  // Share of the frame that was dynamic: the larger of the keypoints removed as dynamic (of all extracted) and the
  // dynamic mask's area. Loop closing ignores keyframes that were mostly dynamic.
  const float dynamic_fraction;
  cv::Vec3b colourAt(std::size_t index) const {
    return index < colours.size() ? colours[index] : cv::Vec3b(128, 128, 128);
  }

  // The map of the atlas the keyframe belongs to (tracking starts a new map when it is lost; a merge moves a map's
  // keyframes into the older one), and whether it anchors its map: the first keyframe of every map is never culled
  // and stays fixed in bundle adjustment until its map is merged into another.
  int mapId() const { return map_id_.load(); }
  void setMapId(int id) { map_id_.store(id); }
  bool isAnchor() const { return anchor_.load(); }
  void setAnchor(bool v) { anchor_.store(v); }

  Eigen::Isometry3d pose() const;  // T_cw
  Eigen::Isometry3d poseInverse() const;
  Eigen::Vector3d cameraCentre() const;
  void setPose(const Eigen::Isometry3d& T_cw);

  // Map point associations (index = keypoint).
  void addMapPoint(const MapPointPtr& p, std::size_t index);
  void eraseMapPoint(std::size_t index);
  void replaceMapPoint(std::size_t index, const MapPointPtr& p);
  MapPointPtr mapPoint(std::size_t index) const;
  std::vector<MapPointPtr> mapPoints() const;  // size() entries, null where none
  std::vector<MapPointPtr> validMapPoints() const;
  int trackedMapPoints(int min_observations) const;
  std::size_t size() const { return keys.size(); }
  std::vector<std::size_t> featuresInArea(double x, double y, double r) const { return grid_.query(keys, x, y, r); }

  // Map line associations (index = line).
  void addMapLine(const MapLinePtr& l, std::size_t index);
  void eraseMapLine(std::size_t index);
  MapLinePtr mapLine(std::size_t index) const;
  std::vector<MapLinePtr> mapLines() const;  // lines.size() entries, null where none
  std::vector<MapLinePtr> validMapLines() const;

  // Covisibility graph and spanning tree.
  void updateConnections();  // recount shared points with every other keyframe, link to the best as parent
  std::vector<KeyFrame*> bestCovisible(std::size_t n) const;
  std::vector<KeyFrame*> covisible() const;  // ordered by weight, strongest first
  int weight(KeyFrame* other) const;
  void addConnection(KeyFrame* other, int weight);
  void eraseConnection(KeyFrame* other);
  KeyFrame* parent() const;
  std::set<KeyFrame*, KeyFrameIdLess> children() const;
  void setParent(KeyFrame* p);
  void eraseChild(KeyFrame* c);
  void addChild(KeyFrame* c);

  bool isBad() const;
  // Removes the keyframe from the graphs (children re-attached to the covisible keyframe they share most with) and
  // from its points' observations; keeps its pose relative to its parent so trajectories can still be written.
  void setBad();
  Eigen::Isometry3d poseRelativeToParent() const;  // valid after setBad
  void setNotErase(bool v);                        // protects a keyframe while another thread uses it

 private:
  void sortConnections();

  mutable std::mutex pose_mutex_, points_mutex_, graph_mutex_;
  Eigen::Isometry3d T_cw_ = Eigen::Isometry3d::Identity();
  std::vector<MapPointPtr> points_;
  std::vector<MapLinePtr> map_lines_;
  FeatureGrid grid_;
  std::map<KeyFrame*, int, KeyFrameIdLess> connections_;
  std::vector<KeyFrame*> ordered_;
  KeyFrame* parent_ = nullptr;
  std::set<KeyFrame*, KeyFrameIdLess> children_;
  bool bad_ = false, not_erase_ = false, to_erase_ = false;
  std::atomic<int> map_id_{0};
  std::atomic<bool> anchor_{false};
  Eigen::Isometry3d T_cp_ = Eigen::Isometry3d::Identity();
};

using KeyFramePtr = std::shared_ptr<KeyFrame>;

// T_cw of a keyframe, also of a culled one: placed relative to its parent, recursively up to a live keyframe.
Eigen::Isometry3d resolvedPose(const KeyFrame* kf);

}  // namespace ilslam
