#include "dynamic/line_filter.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace ilslam {

int samplesInMask(const LineFeature& l, const cv::Mat& mask) {
  if (mask.empty()) return 0;
  int n = 0;
  for (const auto& p : l.raw_samples) {
    const int x = std::clamp(cvRound(p.x), 0, mask.cols - 1), y = std::clamp(cvRound(p.y), 0, mask.rows - 1);
    n += mask.at<uint8_t>(y, x) != 0;
  }
  return n;
}

std::vector<cv::Point2f> lineSamplePoints(const std::vector<LineFeature>& lines) {
  std::vector<cv::Point2f> pts;
  pts.reserve(lines.size() * LineFeature::kSamples);
  for (const auto& l : lines)
    for (const auto& p : l.raw_samples) pts.push_back(p);
  return pts;
}

int epipolarCheckLines(const std::vector<LineFeature>& lines, const FlowTracks& flow, const EpipolarResult& model,
                       const DynamicSettings& dyn, const LineEpipolarSettings& ls, std::vector<LineRemoval>& removal) {
  if (flow.empty() || flow.prev.size() != lines.size() * LineFeature::kSamples) return 0;
  const bool checked = model.outcome == EpipolarOutcome::Checked, homography = model.outcome == EpipolarOutcome::Degenerate,
             still = model.outcome == EpipolarOutcome::NoMotion;
  if (!checked && !homography && !still) return 0;
  const double max_sine = std::sin(ls.max_line_angle_deg * CV_PI / 180.0);
  int removed = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (removal[i] != LineRemoval::Kept) continue;
    const auto& l = lines[i];
    cv::Point2f u = l.raw_samples[4] - l.raw_samples[0];
    const double len = std::hypot(u.x, u.y);
    if (len < 1e-6) continue;
    u *= static_cast<float>(1.0 / len);
    int beyond = 0;
    for (int k = 0; k < LineFeature::kSamples; ++k) {
      const std::size_t f = i * LineFeature::kSamples + k;
      if (!flow.valid[f]) continue;
      const cv::Point2f cur = l.raw_samples[k], prev = flow.prev[f];
      bool dynamic = false;
      if (still) {
        dynamic = cv::norm(cur - prev) > dyn.still_flow_threshold_px;
      } else if (homography) {
        const cv::Vec3d y = model.H * cv::Vec3d(prev.x, prev.y, 1.0);
        // Transfer error measured across the line only (the along-line part is the flow's aperture slide).
        const cv::Point2f t(static_cast<float>(y[0] / y[2]), static_cast<float>(y[1] / y[2]));
        const cv::Point2f d = t - cur;
        dynamic = std::abs(d.x * u.y - d.y * u.x) > 2.0 * dyn.epipolar_threshold_px;
      } else {
        const cv::Vec3d e = model.F * cv::Vec3d(prev.x, prev.y, 1.0);  // epipolar line in the current image
        const double n = std::hypot(e[0], e[1]);
        if (n < 1e-12) continue;
        // The epipolar line's direction is (-e1, e0) / n; its normal (e0, e1) / n.
        // |u . n_e|: the sine of the angle between the image line and the epipolar line.
        const double sine = std::abs(u.x * e[0] + u.y * e[1]) / n;
        if (sine > max_sine) continue;  // line too steep to the epipolar line: cannot be judged
        dynamic = std::abs(e[0] * cur.x + e[1] * cur.y + e[2]) / n > dyn.epipolar_threshold_px;
      }
      beyond += dynamic;
    }
    if (beyond >= ls.min_samples) {
      removal[i] = LineRemoval::Epipolar;
      ++removed;
    }
  }
  return removed;
}

int reprojectionCheckLines(const std::vector<LineFeature>& lines, const FlowTracks& flow, const cv::Mat& prev_depth,
                           const cv::Mat& K, const cv::Mat& dist, const ReprojectionResult& motion,
                           const DynamicSettings& dyn, const LineEpipolarSettings& ls, std::vector<LineRemoval>& removal) {
  if (!motion.checked || flow.empty() || flow.prev.size() != lines.size() * LineFeature::kSamples) return 0;
  int removed = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (removal[i] != LineRemoval::Kept) continue;
    const auto& l = lines[i];
    cv::Point2f u = l.raw_samples[4] - l.raw_samples[0];
    const double len = std::hypot(u.x, u.y);
    if (len < 1e-6) continue;
    u *= static_cast<float>(1.0 / len);
    std::vector<cv::Point3f> X;
    std::vector<cv::Point2f> cur;
    for (int k = 0; k < LineFeature::kSamples; ++k) {
      const std::size_t f = i * LineFeature::kSamples + k;
      cv::Point3f P;
      if (!flow.valid[f] || !liftPrevious(prev_depth, flow.prev[f], K, dist, P)) continue;
      X.push_back(P);
      cur.push_back(l.raw_samples[k]);
    }
    if (static_cast<int>(X.size()) < ls.min_samples) continue;
    std::vector<cv::Point2f> projected;
    cv::projectPoints(X, motion.rvec, motion.tvec, K, dist, projected);
    int beyond = 0;
    for (std::size_t k = 0; k < X.size(); ++k) {
      const cv::Point2f d = projected[k] - cur[k];
      beyond += std::abs(d.x * u.y - d.y * u.x) > dyn.reprojection_threshold_px;
    }
    if (beyond >= ls.min_samples) {
      removal[i] = LineRemoval::Epipolar;
      ++removed;
    }
  }
  return removed;
}

}  // namespace ilslam
