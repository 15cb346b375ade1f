#pragma once
// Pose-only optimisation of a frame against its matched map points (ORB-SLAM's PoseOptimization): 4 rounds of
// 10 Levenberg-Marquardt iterations; after each round every match is classified by the chi-square gate and the
// outliers are left out of the next round; a Huber kernel in the first rounds only.
#include "map/frame.hpp"

namespace ilslam {

// Optimises frame.T_cw in place, sets frame.outlier; returns the number of inliers.
int optimizePose(Frame& frame);


}  // namespace ilslam
