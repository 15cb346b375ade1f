#pragma once
// ORB features as ORB-SLAM extracts them: an image pyramid (8 levels, scale 1.2), FAST corners found cell by cell
// with a lower threshold where a cell has none, spread evenly over each level by a quadtree, oriented by the
// intensity centroid, and described by 256-bit steered BRIEF on the smoothed level image.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "ilslam/settings.hpp"

namespace ilslam {

class OrbExtractor {
 public:
  explicit OrbExtractor(const OrbSettings& settings = {});
  // gray: CV_8UC1. Keypoints in level-0 pixels (octave = level, size = 31 * scale, angle in degrees, response =
  // FAST score); descriptors: N x 32 CV_8U. Deterministic.
  // exclude (optional, CV_8U, image size): corners where it is non-zero are not kept, so the whole feature budget
  // goes to the rest of the image.
  void extract(const cv::Mat& gray, std::vector<cv::KeyPoint>& keypoints, cv::Mat& descriptors,
               const cv::Mat& exclude = cv::Mat()) const;

  const OrbSettings& settings() const { return settings_; }
  const std::vector<double>& scales() const { return scales_; }  // scale of each level (1, 1.2, 1.44, ...)
  const std::vector<double>& sigma2() const { return sigma2_; }  // scale^2: variance of a level's position
  const std::vector<double>& invSigma2() const { return inv_sigma2_; }

 private:
  OrbSettings settings_;
  std::vector<double> scales_, sigma2_, inv_sigma2_;
  std::vector<int> features_per_level_;
  std::vector<cv::Point> pattern_;  // 512 points: 256 pairs
  std::vector<int> umax_;           // half-widths of the circular patch for the intensity centroid
};

// Hamming distance of two 32-byte descriptors.
int descriptorDistance(const uint8_t* a, const uint8_t* b);

}  // namespace ilslam
