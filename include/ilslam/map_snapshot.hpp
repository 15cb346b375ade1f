#pragma once
// A copy of the map at one moment (System::mapSnapshot): what exporters (PLY files) and viewers (the HTML report)
// need, detached from the live map so that it can be read while the system keeps running.
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "ilslam/camera.hpp"

namespace ilslam {

struct MapSnapshot {
  struct Point {
    std::uint64_t id = 0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world
    cv::Vec3b bgr{128, 128, 128};  // the keyframe's colour at the keypoint the point was created from
    int observations = 0;
  };
  struct Line {
    std::uint64_t id = 0;
    Eigen::Vector3d start = Eigen::Vector3d::Zero(), end = Eigen::Vector3d::Zero();  // world
  };
  struct KeyFrame {
    std::uint64_t id = 0;
    double timestamp = 0;
    Eigen::Isometry3d T_wc = Eigen::Isometry3d::Identity();  // camera-to-world
    // With SystemSettings::keyframe_image_step > 0 (else empty): colour, depth (metres) and dynamic mask at
    // 1/image_step of the camera's size (shared with the keyframe: read-only).
    cv::Mat bgr, depth, mask;
    int image_step = 0;
  };
  PinholeCamera camera;
  std::vector<Point> points;        // the active map points, by id
  std::vector<Line> lines;          // the active map lines, by id
  std::vector<KeyFrame> keyframes;  // the active keyframes, by id
};

}  // namespace ilslam
