#pragma once
// What the SLAM core needs to know about the RGB-D camera and the feature pyramid, shared by all frames.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "ilslam/camera.hpp"

namespace ilslam {

struct SensorModel {
  PinholeCamera camera;
  // Virtual stereo baseline times fx (ORB-SLAM's "bf"): depth z becomes a right-image coordinate u - bf / z, so
  // that depth enters the optimisation as a pixel measurement with pixel-like noise.
  double bf = 40.0;
  // Noise of the depth sensor as a disparity bf / z in pixels (constant for a structured-light or stereo sensor:
  // a Kinect v1's ~1.5 mm at 1 m, 18 mm at 3.5 m is about 0.07 px at bf = 40); <= 0: ORB-SLAM's u_right residual.
  double disparity_sigma_px = 0.0;
  double depth_relative_error = 0.0;  // plus this share of the depth (calibration, registration), in quadrature
  double depth_threshold = 3.0;       // m: nearer points are "close" (reliable depth); farther ones are not created
  std::vector<double> scales, sigma2, inv_sigma2;
  double log_scale_factor = std::log(1.2);
  int levels = 8;
  // Image bounds of undistorted keypoints.
  double min_x = 0, max_x = 640, min_y = 0, max_y = 480;

  int predictLevel(double distance, double max_distance) const {
    const double ratio = max_distance / distance;
    int level = static_cast<int>(std::ceil(std::log(ratio) / log_scale_factor));
    return std::clamp(level, 0, levels - 1);
  }
  bool inImage(double u, double v) const { return u >= min_x && u < max_x && v >= min_y && v < max_y; }
};

}  // namespace ilslam
