#include "feature/line_extractor.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace ilslam {

double angleDifference(double a, double b) {
  double d = std::fmod(std::abs(a - b), 2 * CV_PI);
  return d > CV_PI ? 2 * CV_PI - d : d;
}

double lineDescriptorDistance(float la, float aa, float ra, float lb, float ab, float rb, const LineSettings& s) {
  const double max_angle = s.max_angle_diff_deg * CV_PI / 180.0;
  const double da = angleDifference(aa, ab);
  if (da > max_angle) return std::numeric_limits<double>::infinity();
  const double dl = std::abs(la - lb) / std::max({la, lb, 1e-6f});
  const double dr = std::abs(ra - rb) / std::max({ra, rb, 1e-6f});
  return s.weight_length * dl + s.weight_angle * da / max_angle + s.weight_response * dr;
}

std::array<cv::Point2f, LineFeature::kSamples> segmentSamples(const cv::Point2f& a, const cv::Point2f& b) {
  std::array<cv::Point2f, LineFeature::kSamples> out;
  for (int k = 0; k < LineFeature::kSamples; ++k)
    out[k] = a + (b - a) * (static_cast<float>(k) / (LineFeature::kSamples - 1));
  return out;
}

LineExtractor::LineExtractor(const LineSettings& settings, const PinholeCamera& camera)
    : settings_(settings), camera_(camera) {}

std::vector<LineFeature> LineExtractor::extract(const cv::Mat& gray) const {
  std::vector<LineFeature> out;
  if (gray.empty()) return out;
  if (gray.type() != CV_8UC1) throw std::invalid_argument("LineExtractor: the image must be 8-bit grey");
  const double scale = settings_.half_resolution ? 2.0 : 1.0;
  cv::Mat img = gray;
  if (settings_.half_resolution) cv::resize(gray, img, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  // LSD is not thread-safe to share; creating one is cheap.
  const auto lsd = cv::createLineSegmentDetector(cv::LSD_REFINE_STD);
  std::vector<cv::Vec4f> segments;
  lsd->detect(img, segments);
  std::vector<std::pair<float, cv::Vec4f>> kept;
  for (const auto& v : segments) {
    const float len = static_cast<float>(std::hypot(v[2] - v[0], v[3] - v[1]) * scale);
    if (len >= settings_.min_length_px) kept.emplace_back(len, v);
  }
  std::stable_sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  if (static_cast<int>(kept.size()) > settings_.max_lines) kept.resize(settings_.max_lines);

  // Edge strength: gradient magnitude (central differences) of the full-resolution image, averaged along the
  // segment; computed only where it is sampled.
  auto gradient = [&gray](int x, int y) {
    const double gx = 0.5 * (gray.at<uint8_t>(y, x + 1) - gray.at<uint8_t>(y, x - 1));
    const double gy = 0.5 * (gray.at<uint8_t>(y + 1, x) - gray.at<uint8_t>(y - 1, x));
    return std::hypot(gx, gy);
  };
  const float fx = static_cast<float>(scale), off = static_cast<float>(0.5 * (scale - 1.0));
  for (const auto& [len, v] : kept) {
    LineFeature l;
    // LSD's coordinates sit 1/8 pixel low (measured on step edges at known positions, full and half size).
    constexpr float kLsdOffset = 0.125f;
    const cv::Point2f a((v[0] + kLsdOffset) * fx + off, (v[1] + kLsdOffset) * fx + off),
        b((v[2] + kLsdOffset) * fx + off, (v[3] + kLsdOffset) * fx + off);
    l.raw_samples = segmentSamples(a, b);
    const int steps = std::max(2, static_cast<int>(len / 2));
    double sum = 0;
    int n = 0;
    for (int k = 0; k <= steps; ++k) {
      const cv::Point2f p = a + (b - a) * (static_cast<float>(k) / steps);
      const int x = cvRound(p.x), y = cvRound(p.y);
      if (x < 1 || y < 1 || x >= gray.cols - 1 || y >= gray.rows - 1) continue;
      // The edge lies between pixels: the strongest gradient of the 3 x 3 neighbourhood.
      double g = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (x + dx >= 1 && y + dy >= 1 && x + dx < gray.cols - 1 && y + dy < gray.rows - 1)
            g = std::max(g, gradient(x + dx, y + dy));
      sum += g;
      ++n;
    }
    l.response = n ? static_cast<float>(sum / n) : 0.0f;
    l.s = a;
    l.e = b;
    out.push_back(l);
  }
  if (camera_.distorted() && !out.empty()) {
    std::vector<cv::Point2f> pts, und;
    for (const auto& l : out) {
      pts.push_back(l.s);
      pts.push_back(l.e);
    }
    cv::undistortPoints(pts, und, camera_.cameraMatrix(), camera_.distortionCoeffs(), cv::noArray(),
                        camera_.cameraMatrix());
    for (std::size_t i = 0; i < out.size(); ++i) out[i].s = und[2 * i], out[i].e = und[2 * i + 1];
  }
  for (auto& l : out) {
    l.length = static_cast<float>(cv::norm(l.e - l.s));
    l.angle = static_cast<float>(std::atan2(l.e.y - l.s.y, l.e.x - l.s.x));
  }
  return out;
}

void LineExtractor::attachDepth(LineFeature& l, const cv::Mat& depth) const {
  l.has_3d = false;
  l.depth_samples = 0;
  if (depth.empty()) return;
  // Lines are often depth edges: where the 3 x 3 neighbourhood spans a depth step take its nearest valid depth (the
  // occluding side, which is the surface the image edge belongs to); on a smooth surface the median (the nearest
  // would pull lines on slanted walls towards the camera).
  std::vector<cv::Point2f> raw, und;
  std::vector<int> which;
  std::vector<double> z;
  for (int k = 0; k < LineFeature::kSamples; ++k) {
    const int x = cvRound(l.raw_samples[k].x), y = cvRound(l.raw_samples[k].y);
    float valid[9];
    int n = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int u = x + dx, v = y + dy;
        if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
        const float d = depth.at<float>(v, u);
        if (d > 0 && std::isfinite(d)) valid[n++] = d;
      }
    float best = 0;
    if (n > 0) {
      for (int i = 1; i < n; ++i)  // at most 9 values: insertion sort
        for (int j = i; j > 0 && valid[j] < valid[j - 1]; --j) std::swap(valid[j], valid[j - 1]);
      best = valid[n - 1] - valid[0] > 0.03f * valid[0] ? valid[0] : valid[n / 2];
    }
    if (best > 0) {
      raw.push_back(l.raw_samples[k]);
      which.push_back(k);
      z.push_back(best);
    }
  }
  l.depth_samples = static_cast<int>(which.size());
  if (which.size() < 2) return;
  und = raw;
  if (camera_.distorted())
    cv::undistortPoints(raw, und, camera_.cameraMatrix(), camera_.distortionCoeffs(), cv::noArray(),
                        camera_.cameraMatrix());
  std::vector<Eigen::Vector3d> P;
  for (std::size_t i = 0; i < which.size(); ++i) P.push_back(camera_.backProject(und[i].x, und[i].y, z[i]));
  // Fit: the pair of samples farthest apart in index that every other sample agrees with best (few samples,
  // so all pairs are tried); at least two inliers, spanning at least half the segment.
  int best_inliers = 0, best_span = 0;
  Eigen::Vector3d best_a = Eigen::Vector3d::Zero(), best_b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < P.size(); ++i)
    for (std::size_t j = i + 1; j < P.size(); ++j) {
      const Eigen::Vector3d dir = (P[j] - P[i]).normalized();
      if (!dir.allFinite()) continue;
      int inliers = 0, lo = 99, hi = -1;
      for (std::size_t k = 0; k < P.size(); ++k) {
        const Eigen::Vector3d d = P[k] - P[i];
        if ((d - d.dot(dir) * dir).norm() <= settings_.fit_tolerance * P[k].z()) {
          ++inliers;
          lo = std::min(lo, which[k]);
          hi = std::max(hi, which[k]);
        }
      }
      const int span = hi - lo;
      if (inliers > best_inliers || (inliers == best_inliers && span > best_span)) {
        best_inliers = inliers, best_span = span, best_a = P[i], best_b = P[j];
      }
    }
  if (best_inliers < 2 || best_span < 2) return;
  // Refine on the inliers (principal direction), then place the endpoints where the rays of s and e come closest.
  const Eigen::Vector3d dir0 = (best_b - best_a).normalized();
  std::vector<Eigen::Vector3d> in;
  for (const auto& p : P) {
    const Eigen::Vector3d d = p - best_a;
    if ((d - d.dot(dir0) * dir0).norm() <= settings_.fit_tolerance * p.z()) in.push_back(p);
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : in) c += p;
  c /= static_cast<double>(in.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : in) C += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Eigen::Vector3d dir = es.eigenvectors().col(2);
  if (dir.dot(dir0) < 0) dir = -dir;
  auto onLine = [&](const cv::Point2f& px, Eigen::Vector3d& out) {
    const Eigen::Vector3d r = camera_.backProject(px.x, px.y, 1.0).normalized();
    // Closest points of the ray t*r and the line c + s*dir.
    const double b = r.dot(dir), d = r.dot(c), e = dir.dot(c);
    const double den = 1.0 - b * b;
    if (den < 1e-6) return false;  // the line points at the camera
    const double s = (b * d - e) / den;
    out = c + s * dir;
    return out.z() > 0.05;
  };
  if (onLine(l.s, l.Pc_s) && onLine(l.e, l.Pc_e) && (l.Pc_e - l.Pc_s).norm() > 1e-3) l.has_3d = true;
}

}  // namespace ilslam
