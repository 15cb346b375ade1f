#pragma once
// A picture of one frame as the paper's Fig. 3: kept points (green), removed points (red: dynamic region, orange:
// epipolar check), detection boxes, lines (blue: kept, cyan: matched, red/orange: removed) and the score Q with
// the mode (green "point", red "point-line").
#include <filesystem>
#include <opencv2/core.hpp>

#include "ilslam/system.hpp"

namespace ilslam::cli {

cv::Mat drawFramePicture(const cv::Mat& bgr, const TrackOutput& out, double threshold);
void saveFramePicture(const std::filesystem::path& file, const cv::Mat& bgr, const TrackOutput& out, double threshold);

}  // namespace ilslam::cli
