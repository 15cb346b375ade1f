#pragma once
// The feature-aware mechanism (paper Sec. II-A, Eq. 1 and 2): after dynamic removal, are the remaining ORB points
// enough, in number and in spread, or should line features be added? The image is split into G = 3 x 3 cells;
//   Q = (1/G) * sum_i ( c_i / c_base + 1 / (1 + sigma_i) ),
// c_i the surviving keypoints of cell i. The paper calls sigma_i^2 "the variance of the feature distribution";
// we read sigma_i scale-free, as the coefficient of variation (std / mean) of keypoint counts over a fixed
// sub-grid inside cell i: 0 when the cell's points are evenly spread, large when they cluster. An empty cell
// contributes 0 to the sum. See docs/lines.md for the reading and the calibration.
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "ilslam/types.hpp"

namespace ilslam {

// Q of the keypoints at `points` in an image of `size`.
FeatureQuality computeFeatureQuality(const std::vector<cv::Point2f>& points, cv::Size size,
                                     const FeatureQualitySettings& settings);

// Calibration as the paper's (Sec. II-A): on a stable sequence, c_base = the smallest mean keypoint count per cell
// of any frame, then th = the smallest Q of any frame with that c_base, so that the classification is conservative
// (no frame of the calibration sequence is in Point-Line mode). Frames without keypoints (tracking not started,
// unreadable images) are skipped. Throws std::invalid_argument when no frame has keypoints.
struct AwareCalibration {
  double c_base = 0, threshold = 0;
  std::size_t frames = 0;
  double median_mean_count = 0, median_score = 0;  // for the report: how far the typical frame is from the minimum
};
AwareCalibration calibrateFeatureQuality(const std::vector<FeatureQuality>& frames);

// The per-frame decision (Eq. 2): Point-Line when lines are always used, or when aware and Q < threshold.
FeatureMode decideMode(LineUse use, double score, double threshold);

}  // namespace ilslam
