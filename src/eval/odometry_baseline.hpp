#pragma once
// The floor every SLAM result is compared with: OpenCV's frame-to-frame RGB-D odometry (cv::rgbd) chained over a
// sequence. Methods: "rgbd" (photometric, cv::rgbd::RgbdOdometry), "icp", "rgbdicp".
#include <string>

#include "ilslam/camera.hpp"
#include "ilslam/pose.hpp"
#include "io/tum_dataset.hpp"

namespace ilslam {

// Camera-to-world poses of every readable frame (the first at identity). Frames where the odometry fails keep the
// previous pose; their count goes to `failures`. Throws std::invalid_argument for an unknown method.
Trajectory runOdometryBaseline(const TumDataset& dataset, const PinholeCamera& camera, const std::string& method,
                               int* failures = nullptr);

}  // namespace ilslam
