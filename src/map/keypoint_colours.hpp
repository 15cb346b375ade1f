#pragma once
// The colour at each kept keypoint, sampled from the raw image where the keypoint was detected (before
// undistortion moves it), so that map points can carry the colour of the surface they lie on.
#include <opencv2/core.hpp>
#include <vector>

namespace ilslam {

// raw: every extracted keypoint (raw image positions); keep: 1 for those the frame keeps (same order as the
// frame's keys); image: CV_8UC3 BGR or CV_8UC1 grey (replicated). Empty image: empty result.
std::vector<cv::Vec3b> keypointColours(const std::vector<cv::KeyPoint>& raw, const std::vector<char>& keep,
                                       const cv::Mat& image);

}  // namespace ilslam
