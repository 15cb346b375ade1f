#include "dynamic/line_filter.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace ilslam {

int samplesInMask(const LineFeature& l, const cv::Mat& mask) {
  if (mask.empty()) return 0;
  int n = 0;
  for (const auto& p : l.raw_samples) n += inMask(mask, p);
  return n;
}

std::vector<cv::Point2f> lineSamplePoints(const std::vector<LineFeature>& lines) {
  std::vector<cv::Point2f> pts;
  pts.reserve(lines.size() * LineFeature::kSamples);
  for (const auto& l : lines)
    for (const auto& p : l.raw_samples) pts.push_back(p);
  return pts;
}

namespace {
// Unit image direction S -> E of the line's raw samples; false for a degenerate line.
bool rawDirection(const LineFeature& l, cv::Point2f& u) {
  u = l.raw_samples[LineFeature::kSamples - 1] - l.raw_samples[0];
  const double len = std::hypot(u.x, u.y);
  if (len < 1e-6) return false;
  u *= static_cast<float>(1.0 / len);
  return true;
}
}  // namespace

int epipolarCheckLines(const std::vector<LineFeature>& lines, const FlowTracks& flow, const EpipolarResult& model,
                       const DynamicSettings& dyn, const LineEpipolarSettings& ls, std::vector<LineRemoval>& removal) {
  if (flow.empty() || flow.prev.size() != lines.size() * LineFeature::kSamples) return 0;
  const bool checked = model.outcome == EpipolarOutcome::Checked,
             homography = model.outcome == EpipolarOutcome::Degenerate,
             still = model.outcome == EpipolarOutcome::NoMotion;
  if (!checked && !homography && !still) return 0;
  const double max_sine = std::sin(ls.max_line_angle_deg * CV_PI / 180.0);
  int removed = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (removal[i] != LineRemoval::Kept) continue;
    const auto& l = lines[i];
    cv::Point2f u;
    if (!rawDirection(l, u)) continue;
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
                           const cv::Mat& K, const cv::Mat& dist, const ReprojectionResult& result,
                           const DynamicSettings& dyn, const LineEpipolarSettings& ls,
                           std::vector<LineRemoval>& removal) {
  if (!result.checked || flow.empty() || flow.prev.size() != lines.size() * LineFeature::kSamples) return 0;
  // Every tracked sample of a still kept line lifted and moved at once; where[f] = its place in `projected`.
  std::vector<std::size_t> tracked;
  std::vector<cv::Point2f> prev;
  for (std::size_t f = 0; f < flow.prev.size(); ++f)
    if (flow.valid[f] && removal[f / LineFeature::kSamples] == LineRemoval::Kept)
      tracked.push_back(f), prev.push_back(flow.prev[f]);
  std::vector<cv::Point3f> lifted_X, X;
  const std::vector<char> lifted = liftPrevious(prev_depth, prev, K, dist, lifted_X);
  std::vector<int> where(flow.prev.size(), -1);
  for (std::size_t k = 0; k < tracked.size(); ++k)
    if (lifted[k]) where[tracked[k]] = static_cast<int>(X.size()), X.push_back(lifted_X[k]);
  if (X.empty()) return 0;
  std::vector<cv::Point2f> projected;
  cv::projectPoints(X, result.motion.rvec, result.motion.tvec, K, dist, projected);
  int removed = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (removal[i] != LineRemoval::Kept) continue;
    const auto& l = lines[i];
    cv::Point2f u;
    if (!rawDirection(l, u)) continue;
    int beyond = 0;
    for (int k = 0; k < LineFeature::kSamples; ++k) {
      const int j = where[i * LineFeature::kSamples + k];
      if (j < 0) continue;
      const cv::Point2f d = projected[j] - l.raw_samples[k];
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
