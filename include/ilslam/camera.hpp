#pragma once
// The pinhole RGB-D camera: intrinsics, radial-tangential distortion (OpenCV's k1 k2 p1 p2 k3) and the depth
// scale, from a TUM preset or a YAML settings file.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace ilslam {

struct PinholeCamera {
  std::string name = "custom";
  int width = 640;
  int height = 480;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};  // k1 k2 p1 p2 k3
  double depth_factor = 5000.0;                     // depth PNG value per metre
  // The colour frames' channel order as the input path gets them: false = BGR (what cv::imread gives), true = RGB
  // (ORB-SLAM's Camera.RGB: 1), swapped to BGR before tracking.
  bool rgb_order = false;

  bool distorted() const;
  cv::Mat cameraMatrix() const;      // 3x3 CV_64F
  cv::Mat distortionCoeffs() const;  // 1x5 CV_64F
  // Pixel (undistorted) of a point in camera coordinates; the point must have z > 0.
  Eigen::Vector2d project(const Eigen::Vector3d& p) const { return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy}; }
  // Camera-coordinate point of an undistorted pixel at depth z (metres).
  Eigen::Vector3d backProject(double u, double v, double z) const { return {(u - cx) * z / fx, (v - cy) * z / fy, z}; }
  // Throws std::invalid_argument naming the first bad value.
  void validate() const;
};

// A camera preset by name (any case):
//  - "fr1", "fr2", "fr3" (also "freiburg1"... and "tum1"...): the calibration the TUM RGB-D benchmark publishes
//    for the colour camera of each Kinect; fr3 images are already undistorted;
//  - "bonn": the ASUS Xtion of the Bonn RGB-D Dynamic Dataset (Palazzolo et al., IROS 2019), the intrinsics and
//    distortion its page publishes (https://www.ipb.uni-bonn.de/data/rgbd-dynamic-dataset/), depth factor 5000.
// Throws std::invalid_argument naming the presets.
PinholeCamera tumCameraPreset(const std::string& name);

// The preset a sequence folder's name implies: "fr1", "fr2", "fr3" for a name containing freiburg1, freiburg2,
// freiburg3 (TUM's rgbd_dataset_freiburgN_*), "bonn" for one containing rgbd_bonn (rgbd_bonn_balloon, ...); any
// case. The folder's own name decides first, then its parents' from the nearest up. nullopt: no known camera.
std::optional<std::string> cameraPresetForFolder(const std::filesystem::path& dataset);

// `--camera auto` once a settings file and a sim meta.json are ruled out: the preset cameraPresetForFolder names,
// else fr3 with a warning (spdlog warn) that says which intrinsics are used and how to choose another camera.
PinholeCamera cameraForFolder(const std::filesystem::path& dataset);

// Reads a YAML settings file. Two layouts are accepted:
//  - ours: a `camera:` map with name, width, height, fx, fy, cx, cy, k1, k2, p1, p2, k3, depth_factor;
//  - ORB-SLAM2/3 TUM settings: flat keys Camera.fx or Camera1.fx (fy, cx, cy, k1, k2, p1, p2, k3), Camera.width
//    / Camera.height, DepthMapFactor or RGBD.DepthMapFactor; the OpenCV header line `%YAML:1.0` is allowed.
// Throws InputError naming the file, the line and the key.
PinholeCamera loadCameraSettings(const std::filesystem::path& file);

// The text of a YAML settings file, with OpenCV's `%YAML:1.0` header line blanked (not valid YAML; ORB-SLAM files
// have it). Throws InputError when the file is missing or unreadable.
std::string readSettingsText(const std::filesystem::path& file);

// The camera as the `camera:` map of our settings layout (YAML text, loadable by loadCameraSettings).
std::string cameraSettingsYaml(const PinholeCamera& camera);

}  // namespace ilslam
