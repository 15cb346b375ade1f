#pragma once
// A 3D point of the map: its position, the keyframes that observe it, a representative descriptor, the mean
// viewing direction and the distance range over which ORB can detect it (scale invariance).
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>

namespace ilslam {

class KeyFrame;

// Keyframes ordered by id, not by address, so that iterating observations is the same in every run.
struct KeyFrameIdLess {
  bool operator()(const KeyFrame* a, const KeyFrame* b) const;
};
using Observations = std::map<KeyFrame*, std::size_t, KeyFrameIdLess>;

class MapPoint {
 public:
  MapPoint(std::uint64_t id, const Eigen::Vector3d& position, KeyFrame* reference);
  // A point restored from a map file: its first keyframe may differ from its reference one (culled since).
  MapPoint(std::uint64_t id, std::uint64_t first_keyframe_id, const Eigen::Vector3d& position, KeyFrame* reference);

  const std::uint64_t id;
  const std::uint64_t first_keyframe_id;

  Eigen::Vector3d position() const;
  void setPosition(const Eigen::Vector3d& p);
  // BGR of the image at the keypoint the point was created from (for map export and the report); set once, before
  // the point is shared with the map.
  cv::Vec3b colour() const { return colour_; }
  void setColour(const cv::Vec3b& bgr) { colour_ = bgr; }

  // Observations: keyframe -> keypoint index. KeyFrames stay alive as long as the Map (see Map).
  void addObservation(KeyFrame* kf, std::size_t index);
  void eraseObservation(KeyFrame* kf);  // marks the point bad when fewer than 2 observations remain
  Observations observations() const;
  int observationCount() const;
  bool observedBy(const KeyFrame* kf) const;
  int indexIn(const KeyFrame* kf) const;  // -1 when not observed

  // Recompute descriptor (the one with least median distance to the others), normal and distance range.
  void updateDescriptor();
  void updateNormalAndDepth();
  cv::Mat descriptor() const;
  // Tracking's temporary point at infinity (tracking.far_points_below_inliers): `position` lies far along the ray
  // of the keypoint whose descriptor it takes; no keyframe observes it, and pose optimisation uses its direction only.
  static std::shared_ptr<MapPoint> farPoint(const Eigen::Vector3d& position, const cv::Mat& descriptor);
  bool isFar() const { return far_; }
  Eigen::Vector3d normal() const;
  double minDistance() const;
  double maxDistance() const;

  // Tracking statistics for culling: how often the point was predicted visible and how often it was matched.
  void increaseVisible(int n = 1);
  void increaseFound(int n = 1);
  double foundRatio() const;
  // Times the point was predicted visible on a moving object's surface (inside a dynamic region, at the depth the
  // sensor measured there): such points belong to the object and are culled.
  void increaseDynamic();
  int dynamicCount() const;
  // Seen on a moving object's surface at least 3 times and more often than matched: the point belongs to the object.
  static bool onMovingObject(const MapPoint& p) { return p.dynamicCount() >= 3 && p.dynamicCount() > p.foundCount(); }
  int foundCount() const;
  int visibleCount() const;
  // The tracking statistics of a point restored from a map file (before it is shared).
  void restoreCounts(int visible, int found, int dynamic);

  bool isBad() const;
  void setBad();  // removes it from all observing keyframes
  // Replace this point by `other` in all keyframes that observe it (fusion of duplicates).
  void replaceWith(const std::shared_ptr<MapPoint>& other);
  std::shared_ptr<MapPoint> replacement() const;
  // The keyframe that created the point (it may have been culled since); loop correction moves the point with it.
  KeyFrame* reference() const { return reference_; }

 private:
  mutable std::mutex mutex_;
  Eigen::Vector3d position_;
  Observations observations_;
  int observation_count_ = 0;  // depth observations count twice (monocular + virtual right), as ORB-SLAM
  cv::Mat descriptor_;
  Eigen::Vector3d normal_ = Eigen::Vector3d::Zero();
  double min_distance_ = 0, max_distance_ = 0;
  int visible_ = 1, found_ = 1, dynamic_ = 0;
  bool bad_ = false;
  bool far_ = false;
  cv::Vec3b colour_{128, 128, 128};
  std::shared_ptr<MapPoint> replaced_by_;
  KeyFrame* reference_;
};

using MapPointPtr = std::shared_ptr<MapPoint>;

}  // namespace ilslam
