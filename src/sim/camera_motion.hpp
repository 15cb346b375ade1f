#pragma once
// Camera paths for synthetic sequences, mirroring the TUM fr3 recordings, all with hand-held jitter:
// xyz (translation along the three axes), rpy (rotation about them), halfsphere (on a ~1 m half sphere looking at
// the scene centre), static (almost still), or any TUM trajectory rigidly moved to the preset's start pose.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>

#include "ilslam/pose.hpp"

namespace ilslam::sim {

struct JitterOptions {
  double translation_m = 0.003;  // RMS of hand-held shake per axis
  double rotation_deg = 0.25;    // RMS of hand-held rotation shake per axis
};

class CameraMotion {
 public:
  virtual ~CameraMotion() = default;
  // Camera-to-world pose of the RGB optical frame (x right, y down, z forward) at time t (seconds since start).
  virtual Eigen::Isometry3d pose(double t) const = 0;
};

// preset: xyz | rpy | halfsphere | static | turn | loop (around the room and back to the start every 20 s). `start` is
// the camera position, `look_at` what it faces; the world's z axis is up. Throws std::invalid_argument for another
// name.
std::unique_ptr<CameraMotion> makeCameraMotion(const std::string& preset, const Eigen::Vector3d& start,
                                               const Eigen::Vector3d& look_at, const JitterOptions& jitter,
                                               std::uint64_t seed);

// Follows a TUM trajectory (interpolated: linear positions, slerp rotations), rigidly moved so that its first pose
// is the start pose; t = 0 is the trajectory's first stamp. Jitter is not added (real paths have their own).
std::unique_ptr<CameraMotion> makeTrajectoryMotion(const Trajectory& trajectory, const Eigen::Isometry3d& start);

// The pose at `position` looking at `target` with the world's z axis up (image y down).
Eigen::Isometry3d lookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& target);

// Interpolated pose of a time-sorted trajectory at stamp t (clamped to its ends).
Eigen::Isometry3d interpolate(const Trajectory& trajectory, double t);

}  // namespace ilslam::sim
