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

namespace ilslam {

enum class FeatureMode { Point, PointLine };
const char* toString(FeatureMode m);

// How line features are used: never (points only), always (every frame: the continuous multi-feature methods,
// "O3L"), aware (IL-SLAM: only in frames whose score Q is below the threshold).
enum class LineUse { Never, Always, Aware };
const char* toString(LineUse u);
LineUse parseLineUse(const std::string& s);  // throws std::invalid_argument naming the accepted values

struct FeatureQualitySettings {
  static constexpr int kCells = 3;  // G = 3 x 3
  int sub_grid = 4;                 // sigma_i from a 4 x 4 sub-grid inside each cell
  // Calibrated with `ilslam calibrate-aware` (docs/lines.md gives the command that produced these).
  double c_base = 107.556;
  double threshold = 1.4919;
};

struct FeatureQuality {
  static constexpr int kG = FeatureQualitySettings::kCells * FeatureQualitySettings::kCells;
  double score = 0;                 // Q with the settings' c_base
  std::array<int, kG> counts{};     // c_i, row-major cells
  std::array<double, kG> sigma{};   // sigma_i (0 for an empty cell)
  double meanCount() const;
  // Q of these counts and spreads with another c_base (calibration recomputes it).
  double scoreWith(double c_base) const;
};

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
