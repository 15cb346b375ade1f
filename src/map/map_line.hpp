#pragma once
// A 3D line segment of the map (Point-Line mode): two world endpoints, the keyframes that observe it (keyframe ->
// line index), its edge-strength response for the descriptor distance, and the found / visible counts that cull
// lines that are rarely matched.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <mutex>

#include "map/map_point.hpp"

namespace ilslam {

class MapLine {
 public:
  MapLine(std::uint64_t id, const Eigen::Vector3d& start, const Eigen::Vector3d& end, std::uint64_t first_keyframe_id,
          float response);

  const std::uint64_t id;
  const std::uint64_t first_keyframe_id;

  Eigen::Vector3d start() const;
  Eigen::Vector3d end() const;
  void setEndpoints(const Eigen::Vector3d& start, const Eigen::Vector3d& end);
  float response() const;

  void addObservation(KeyFrame* kf, std::size_t index);
  void eraseObservation(KeyFrame* kf);  // marks the line bad when none remain
  Observations observations() const;
  int observationCount() const;
  bool observedBy(const KeyFrame* kf) const;

  void increaseVisible(int n = 1);
  void increaseFound(int n = 1);
  double foundRatio() const;
  int visibleCount() const;
  int foundCount() const;
  void restoreCounts(int visible, int found);  // a line restored from a map file (before it is shared)

  bool isBad() const;
  void setBad();  // removes it from all observing keyframes

 private:
  mutable std::mutex mutex_;
  Eigen::Vector3d start_, end_;
  float response_;
  Observations observations_;
  int visible_ = 1, found_ = 1;
  bool bad_ = false;
};

using MapLinePtr = std::shared_ptr<MapLine>;

}  // namespace ilslam
