#pragma once
// Pose-only optimisation of a frame against its matched map points, and in Point-Line mode its matched map lines
// (ORB-SLAM's PoseOptimization with line edges): 4 rounds of 10 Levenberg-Marquardt iterations; after each round
// every match is classified by the chi-square gate and the outliers are left out of the next round; a Huber
// kernel in the first rounds only. Tracking's far points (MapPoint::isFar) enter by their direction alone: they
// measure the rotation, never the translation.
#include "map/frame.hpp"
#include "optimize/line_residual.hpp"

namespace ilslam {

// Optimises frame.T_cw in place, sets frame.outlier and frame.line_outlier; returns the number of inlier points
// plus inlier lines.
int optimizePose(Frame& frame, const LineOptimisation& lines = {});

}  // namespace ilslam
