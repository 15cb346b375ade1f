#pragma once
// The Kinect v1 sensor model of the synthetic sequences (the camera of TUM RGB-D). Every effect has a switch and
// documented numbers; with `enabled = false` the images are the exact renders (for tests).
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "ilslam/camera.hpp"

namespace ilslam::sim {

struct DepthSensorOptions {
  bool enabled = true;
  double min_depth = 0.5;  // m: nearer surfaces give no measurement (Kinect v1 minimum range)
  double max_depth = 4.5;  // m: farther surfaces give no measurement
  // Structured-light triangulation: disparity d = f_ir * b / z is measured with Gaussian noise and quantised to
  // 1/8 pixel, so the depth error grows with z^2: sigma_z = z^2 / (f_ir b) * sigma_d = 1.5 mm at 1 m, 6 mm at 2 m
  // (Khoshelham and Elberink 2012 report about 1.4e-3 z^2 m for the Kinect v1).
  double baseline_m = 0.075;
  double ir_focal_px = 580.0;
  double disparity_sigma_px = 0.065;
  bool quantise = true;  // 1/8-pixel disparity steps (11 mm at 2 m)
  double subpixel_steps = 8.0;
  // Holes: at depth discontinuities (jump > edge_jump * z to a 4-neighbour) with probability edge_hole_prob, and
  // random dropout blobs (seeds with probability dropout_prob per pixel, radius 1..dropout_radius px).
  double edge_jump = 0.05;
  double edge_hole_prob = 0.6;
  double dropout_prob = 0.0003;
  int dropout_radius = 3;
  // Kinect effects of the harder presets (off by default, so the older presets render as before):
  // - projector shadow: the IR projector sits beside the IR camera (baseline_m), so background just beside a
  //   foreground object (on its left in the image) gets no pattern and no depth: a band f_ir b (1/z_fg - 1/z_bg)
  //   pixels wide (29 px for a person at 1 m before a wall at 3 m).
  bool projector_shadow = false;
  // - edge fattening and flying pixels: the correlation window of the stereo matcher lets the foreground grow
  //   by up to fattening_px at discontinuities (with probability fattening_prob per pixel) and gives some pixels
  //   a depth between the two surfaces (flying_prob).
  int fattening_px = 0;
  double fattening_prob = 0.7;
  double flying_prob = 0.15;
  // - IR dropout: dark, shiny and glass surfaces (Quad::ir_return < 1) return too little of the pattern: a pixel
  //   is measured with probability ir_return (in blobs of about 2 px, as the correlation window is).
  bool ir_dropout = false;
};

// The world motion of each person during the exposure, so that moving people blur along their own image path:
// entry k (actor id k) is the displacement of that person's surface from the frame's time to the start and the end
// of the exposure (entry 0, the static scene, stays zero).
struct ActorMotion {
  cv::Mat actor;  // CV_8U actor id per pixel (the render's)
  std::vector<Eigen::Vector3d> to_start, to_end;
};

struct RgbSensorOptions {
  bool enabled = true;
  double read_noise = 1.8;    // Gaussian noise, 8-bit levels
  double shot_noise = 0.012;  // additional noise std as a fraction of the intensity
  double exposure_s = 0.012;  // motion blur: the image integrates the camera's motion over this time
  int blur_samples = 7;
  double drift_amplitude = 0.05;  // slow auto-exposure drift: gain 1 +- this
  double drift_period_s = 13.0;
  double vignetting = 0.22;  // brightness falls by this fraction at the image corners
};

// True depth (CV_32F metres, 0 = nothing) to the 16-bit PNG image (value = z * depth_factor, 0 = no measurement).
cv::Mat depthSensor(const cv::Mat& depth, const DepthSensorOptions& options, double depth_factor,
                    std::uint64_t frame_seed);
// The same with the IR return of each pixel (CV_8U, the render's `ir`; empty: all matte) for ir_dropout.
cv::Mat depthSensor(const cv::Mat& depth, const cv::Mat& ir_return, const DepthSensorOptions& options,
                    double depth_factor, std::uint64_t frame_seed);

// The Kinect effects alone, on true depth (CV_32F metres): fattening and flying pixels change depth values;
// projector shadows and IR dropout are returned as holes (CV_8U, 1 = no measurement). Used by depthSensor.
cv::Mat fattenDepthEdges(const cv::Mat& depth, const DepthSensorOptions& options, std::uint64_t frame_seed);
cv::Mat projectorShadow(const cv::Mat& depth, const DepthSensorOptions& options);
cv::Mat irDropout(const cv::Mat& ir_return, std::uint64_t frame_seed);

// Shaded render (CV_32FC3 0..1) to the 8-bit image. Motion blur reprojects each pixel's surface point (from the
// true depth) through the camera poses over the exposure; T_start/T_end are camera-to-world at its ends.
cv::Mat rgbSensor(const cv::Mat& colour, const cv::Mat& depth, const PinholeCamera& camera,
                  const Eigen::Isometry3d& T_wc, const Eigen::Isometry3d& T_start, const Eigen::Isometry3d& T_end,
                  double time_s, const RgbSensorOptions& options, std::uint64_t frame_seed,
                  const ActorMotion* actor_motion = nullptr);

// The standard deviation of the depth noise at depth z for these options (without quantisation).
double depthNoiseSigma(double z, const DepthSensorOptions& options);

}  // namespace ilslam::sim
