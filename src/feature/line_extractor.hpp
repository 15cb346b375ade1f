#pragma once
// Line features for Point-Line mode (paper Sec. II-B): LSD segments above a minimum length, each described by its
// length, angle and edge-strength response, sampled at start, quarter, mid, three-quarter and end
// (S, Q1, M, Q2, E) for dynamic removal and for the 3D line fitted to the samples' depths.
#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "ilslam/camera.hpp"
#include "ilslam/settings.hpp"

namespace ilslam {

struct LineFeature {
  static constexpr int kSamples = 5;
  cv::Point2f s, e;             // endpoints, undistorted
  float length = 0, angle = 0;  // angle of s -> e in (-pi, pi]; LSD orients segments by gradient polarity
  float response = 0;           // mean gradient magnitude along the segment
  std::array<cv::Point2f, kSamples> raw_samples;  // S, Q1, M, Q2, E in the raw (distorted) image
  // The 3D line (camera frame) fitted to the samples with valid depth, endpoints on the rays of s and e.
  bool has_3d = false;
  Eigen::Vector3d Pc_s = Eigen::Vector3d::Zero(), Pc_e = Eigen::Vector3d::Zero();
  int depth_samples = 0;  // samples with valid depth
};

// The five samples S, Q1, M, Q2, E of the segment a -> b.
std::array<cv::Point2f, LineFeature::kSamples> segmentSamples(const cv::Point2f& a, const cv::Point2f& b);

// Normalised descriptor distance (>= 0; infinite when the angle differs more than allowed).
double lineDescriptorDistance(float length_a, float angle_a, float response_a, float length_b, float angle_b,
                              float response_b, const LineSettings& s);
inline double lineDescriptorDistance(const LineFeature& a, const LineFeature& b, const LineSettings& s) {
  return lineDescriptorDistance(a.length, a.angle, a.response, b.length, b.angle, b.response, s);
}

class LineExtractor {
 public:
  LineExtractor(const LineSettings& settings, const PinholeCamera& camera);
  // Segments of a grey image (CV_8U), longest first, with descriptors and samples (no depth yet).
  std::vector<LineFeature> extract(const cv::Mat& gray) const;
  // Looks the samples' depth up (CV_32F metres) and fits the 3D line.
  void attachDepth(LineFeature& line, const cv::Mat& depth) const;

 private:
  LineSettings settings_;
  PinholeCamera camera_;
};

// Angle difference of two directed segments, in [0, pi].
double angleDifference(double a, double b);

}  // namespace ilslam
