#include "aware/feature_quality.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ilslam {

const char* toString(FeatureMode m) { return m == FeatureMode::Point ? "point" : "point_line"; }

const char* toString(LineUse u) {
  switch (u) {
    case LineUse::Never: return "never";
    case LineUse::Always: return "always";
    case LineUse::Aware: return "aware";
  }
  return "?";
}

LineUse parseLineUse(const std::string& s) {
  if (s == "never") return LineUse::Never;
  if (s == "always") return LineUse::Always;
  if (s == "aware") return LineUse::Aware;
  throw std::invalid_argument("lines: '" + s + "' is not one of never, always, aware");
}

double FeatureQuality::meanCount() const {
  double sum = 0;
  for (int c : counts) sum += c;
  return sum / kG;
}

double FeatureQuality::scoreWith(double c_base) const {
  double sum = 0;
  for (int i = 0; i < kG; ++i)
    if (counts[i] > 0) sum += counts[i] / c_base + 1.0 / (1.0 + sigma[i]);
  return sum / kG;
}

FeatureQuality computeFeatureQuality(const std::vector<cv::Point2f>& points, cv::Size size,
                                     const FeatureQualitySettings& s) {
  constexpr int G = FeatureQualitySettings::kCells;
  const int sub = std::max(1, s.sub_grid), n = G * sub;  // n x n fine bins over the image
  std::vector<int> bins(n * n, 0);
  FeatureQuality q;
  for (const auto& p : points) {
    if (!(p.x >= 0 && p.y >= 0 && p.x < size.width && p.y < size.height)) continue;
    const int bx = std::min(n - 1, static_cast<int>(p.x * n / size.width));
    const int by = std::min(n - 1, static_cast<int>(p.y * n / size.height));
    ++bins[by * n + bx];
  }
  for (int cy = 0; cy < G; ++cy)
    for (int cx = 0; cx < G; ++cx) {
      double sum = 0, sum2 = 0;
      for (int y = 0; y < sub; ++y)
        for (int x = 0; x < sub; ++x) {
          const double c = bins[(cy * sub + y) * n + cx * sub + x];
          sum += c;
          sum2 += c * c;
        }
      const int cell = cy * G + cx;
      q.counts[cell] = static_cast<int>(sum);
      if (sum <= 0) continue;
      const double mean = sum / (sub * sub);
      const double var = std::max(0.0, sum2 / (sub * sub) - mean * mean);
      q.sigma[cell] = std::sqrt(var) / mean;
    }
  q.score = q.scoreWith(s.c_base);
  return q;
}

AwareCalibration calibrateFeatureQuality(const std::vector<FeatureQuality>& frames) {
  AwareCalibration c;
  std::vector<const FeatureQuality*> used;
  std::vector<double> means;
  for (const auto& q : frames)
    if (q.meanCount() > 0) {
      used.push_back(&q);
      means.push_back(q.meanCount());
    }
  if (used.empty()) throw std::invalid_argument("calibration: no frame with keypoints");
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  c.frames = used.size();
  c.c_base = *std::min_element(means.begin(), means.end());
  c.median_mean_count = median(means);
  std::vector<double> scores;
  for (const auto* q : used) scores.push_back(q->scoreWith(c.c_base));
  c.threshold = *std::min_element(scores.begin(), scores.end());
  c.median_score = median(scores);
  return c;
}

FeatureMode decideMode(LineUse use, double score, double threshold) {
  if (use == LineUse::Always) return FeatureMode::PointLine;
  if (use == LineUse::Aware && score < threshold) return FeatureMode::PointLine;
  return FeatureMode::Point;
}

}  // namespace ilslam
