#pragma once
// The ground truth of the Bonn RGB-D Dynamic Dataset (Palazzolo et al., "ReFusion", IROS 2019; folders
// rgbd_bonn_*) in the camera frame. Its groundtruth.txt is in TUM format but holds the poses of the
// motion-capture markers, not of the camera: the dataset's page
//   https://www.ipb.uni-bonn.de/data/rgbd-dynamic-dataset/ (section on the ground truth)
// gives the fixed transforms below and the camera pose of a ground-truth pose T_gt as
//   T_cam = T_ros^-1 * T_gt * T_ros * T_m.
// T_ros is an axis permutation (its own inverse); T_m is the camera's pose in the marker frame. The T_m published
// is not rigid: its 3x3 block is a rotation times 1.0593 (columns orthogonal to 5e-5, equal norms to 1e-4), so we
// use the nearest rotation (SVD: U V^T) with the published translation (the lever arm, 1.9 cm). The positions of
// the converted poses do not depend on that scale, only the orientations would. docs/cli.md "Datasets and cameras".
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "ilslam/pose.hpp"

namespace ilslam {

// The two matrices exactly as the dataset's page prints them, row-major 4x4.
inline constexpr std::array<double, 16> kBonnTRos{-1, 0, 0, 0,  //
                                                  0,  0, 1, 0,  //
                                                  0,  1, 0, 0,  //
                                                  0,  0, 0, 1};
inline constexpr std::array<double, 16> kBonnTMarker{1.0157,  0.1828,  -0.2389, 0.0113,   //
                                                     0.0009,  -0.8431, -0.6413, -0.0098,  //
                                                     -0.3009, 0.6147,  -0.8085, 0.0111,   //
                                                     0,       0,       0,       1};

// A row-major 4x4 as a matrix.
Eigen::Matrix4d bonnMatrix(const std::array<double, 16>& row_major);
// T_ros as a rigid transform.
Eigen::Isometry3d bonnTRos();
// T_m made rigid: the nearest rotation to its 3x3 block, its translation as published.
Eigen::Isometry3d bonnCameraInMarker();

// The camera pose of one ground-truth (marker) pose: T_ros^-1 * T_gt * T_ros * camera_in_marker.
Eigen::Isometry3d bonnMarkerPoseToCamera(const Eigen::Isometry3d& T_gt,
                                         const Eigen::Isometry3d& camera_in_marker = bonnCameraInMarker());

// Every pose of a Bonn groundtruth.txt turned into the camera's pose (same stamps, camera-to-world as the TUM
// format). `camera_in_marker` is the Bonn T_m unless given (tests give others).
Trajectory bonnGroundTruthToCamera(const Trajectory& marker_poses,
                                   const Eigen::Isometry3d& camera_in_marker = bonnCameraInMarker());

}  // namespace ilslam
