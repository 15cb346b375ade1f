#pragma once
// The Kinect v1 sensor model of the synthetic sequences (the camera of TUM RGB-D). Every effect has a switch and
// documented numbers; with `enabled = false` the images are the exact renders (for tests).
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>

#include "io/camera.hpp"

namespace ilslam::sim {

struct DepthSensorOptions {
  bool enabled = true;
  double min_depth = 0.5;   // m: nearer surfaces give no measurement (Kinect v1 minimum range)
  double max_depth = 4.5;   // m: farther surfaces give no measurement
  // Structured-light triangulation: disparity d = f_ir * b / z is measured with Gaussian noise and quantised to
  // 1/8 pixel, so the depth error grows with z^2: sigma_z = z^2 / (f_ir b) * sigma_d = 1.5 mm at 1 m, 6 mm at 2 m
  // (Khoshelham and Elberink 2012 report about 1.4e-3 z^2 m for the Kinect v1).
  double baseline_m = 0.075;
  double ir_focal_px = 580.0;
  double disparity_sigma_px = 0.065;
  bool quantise = true;               // 1/8-pixel disparity steps (11 mm at 2 m)
  double subpixel_steps = 8.0;
  // Holes: at depth discontinuities (jump > edge_jump * z to a 4-neighbour) with probability edge_hole_prob, and
  // random dropout blobs (seeds with probability dropout_prob per pixel, radius 1..dropout_radius px).
  double edge_jump = 0.05;
  double edge_hole_prob = 0.6;
  double dropout_prob = 0.0003;
  int dropout_radius = 3;
};

struct RgbSensorOptions {
  bool enabled = true;
  double read_noise = 1.8;    // Gaussian noise, 8-bit levels
  double shot_noise = 0.012;  // additional noise std as a fraction of the intensity
  double exposure_s = 0.012;  // motion blur: the image integrates the camera's motion over this time
  int blur_samples = 7;
  double drift_amplitude = 0.05;  // slow auto-exposure drift: gain 1 +- this
  double drift_period_s = 13.0;
  double vignetting = 0.22;       // brightness falls by this fraction at the image corners
};

// True depth (CV_32F metres, 0 = nothing) to the 16-bit PNG image (value = z * depth_factor, 0 = no measurement).
cv::Mat depthSensor(const cv::Mat& depth, const DepthSensorOptions& options, double depth_factor,
                    std::uint64_t frame_seed);

// Shaded render (CV_32FC3 0..1) to the 8-bit image. Motion blur reprojects each pixel's surface point (from the
// true depth) through the camera poses over the exposure; T_start/T_end are camera-to-world at its ends.
cv::Mat rgbSensor(const cv::Mat& colour, const cv::Mat& depth, const PinholeCamera& camera,
                  const Eigen::Isometry3d& T_wc, const Eigen::Isometry3d& T_start, const Eigen::Isometry3d& T_end,
                  double time_s, const RgbSensorOptions& options, std::uint64_t frame_seed);

// The standard deviation of the depth noise at depth z for these options (without quantisation).
double depthNoiseSigma(double z, const DepthSensorOptions& options);

}  // namespace ilslam::sim
