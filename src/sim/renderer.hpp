#pragma once
// Renders textured quads into a pinhole camera: exact z-buffer depth, actor ids, and Lambertian-shaded colour with
// mip-mapped texture sampling (texture footprint from distance and incidence angle).
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "ilslam/camera.hpp"
#include "sim/scene.hpp"

namespace ilslam::sim {

struct RenderOutput {
  cv::Mat colour;  // CV_32FC3 BGR in 0..1 (empty when not shaded)
  cv::Mat depth;   // CV_32F, z in metres along the optical axis; 0 where nothing was hit
  cv::Mat actor;   // CV_8U, actor id of the visible surface (0 = static scene)
  cv::Mat ir;      // CV_8U, 255 x Quad::ir_return of the visible surface (0 where nothing was hit)
};

struct RenderOptions {
  bool shade = true;         // false: depth and actor ids only (the depth camera pass)
  double near_plane = 0.05;  // metres
};

// T_wc: camera-to-world pose of the optical frame (x right, y down, z forward). Lens distortion is not applied:
// images are as an undistorted (fr3-like) camera sees them.
RenderOutput render(const std::vector<Quad>& quads, const std::vector<Light>& lights, double ambient,
                    const Eigen::Isometry3d& T_wc, const PinholeCamera& camera, const RenderOptions& options = {});

}  // namespace ilslam::sim
