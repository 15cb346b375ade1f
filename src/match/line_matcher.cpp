#include "match/line_matcher.hpp"

#include <cmath>
#include <limits>
#include <set>

namespace ilslam {

double distanceToLine(const cv::Point2f& p, const cv::Point2f& a, const cv::Point2f& b) {
  const cv::Point2f d = b - a;
  const double n = std::hypot(d.x, d.y);
  if (n < 1e-9) return cv::norm(p - a);
  return std::abs(d.x * (p.y - a.y) - d.y * (p.x - a.x)) / n;
}

bool projectLine(const Eigen::Vector3d& Pw_s, const Eigen::Vector3d& Pw_e, const Eigen::Isometry3d& T_cw,
                 const SensorModel& s, LineProjection& out) {
  const Eigen::Vector3d a = T_cw * Pw_s, b = T_cw * Pw_e;
  if (a.z() < 0.1 || b.z() < 0.1) return false;
  const PinholeCamera& c = s.camera;
  out.s = cv::Point2f(static_cast<float>(c.fx * a.x() / a.z() + c.cx), static_cast<float>(c.fy * a.y() / a.z() + c.cy));
  out.e = cv::Point2f(static_cast<float>(c.fx * b.x() / b.z() + c.cx), static_cast<float>(c.fy * b.y() / b.z() + c.cy));
  const cv::Point2f m = 0.5f * (out.s + out.e);
  if (!s.inImage(m.x, m.y)) return false;
  out.length = static_cast<float>(cv::norm(out.e - out.s));
  out.angle = static_cast<float>(std::atan2(out.e.y - out.s.y, out.e.x - out.s.x));
  return out.length > 5.0f;
}

namespace {

// The projected segment and the observed one overlap when projected onto the projected line's direction.
bool overlaps(const LineProjection& p, const LineFeature& o) {
  const cv::Point2f d = p.e - p.s;
  const double len2 = d.dot(d);
  if (len2 < 1e-9) return false;
  const double t1 = (o.s - p.s).dot(d) / len2, t2 = (o.e - p.s).dot(d) / len2;
  return std::max(t1, t2) > 0.0 && std::min(t1, t2) < 1.0;
}

// One-to-one assignment of (candidate, observed, distance) triples that passed threshold and ratio: the lowest
// distance wins an observed line.
std::vector<int> assign(std::size_t n_observed, const std::vector<std::tuple<int, int, double>>& accepted) {
  std::vector<int> match(n_observed, -1);
  std::vector<double> best(n_observed, std::numeric_limits<double>::infinity());
  for (const auto& [cand, obs, d] : accepted)
    if (d < best[obs]) best[obs] = d, match[obs] = cand;
  return match;
}

}  // namespace

std::vector<int> matchLinesByProjection(const std::vector<LineFeature>& observed, const std::vector<char>& taken,
                                        const Eigen::Isometry3d& T_cw, const SensorModel& sensor,
                                        const std::vector<MapLinePtr>& candidates, const LineSettings& ls,
                                        double window_px) {
  std::vector<std::tuple<int, int, double>> accepted;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const MapLinePtr& ml = candidates[c];
    if (!ml || ml->isBad()) continue;
    LineProjection pr;
    if (!projectLine(ml->start(), ml->end(), T_cw, sensor, pr)) continue;
    const float response = ml->response();
    double d1 = std::numeric_limits<double>::infinity(), d2 = d1;
    int best = -1;
    for (std::size_t i = 0; i < observed.size(); ++i) {
      if (!taken.empty() && taken[i]) continue;
      const LineFeature& o = observed[i];
      const cv::Point2f om = 0.5f * (o.s + o.e), pm = 0.5f * (pr.s + pr.e);
      if (distanceToLine(om, pr.s, pr.e) > window_px || distanceToLine(pm, o.s, o.e) > window_px) continue;
      if (!overlaps(pr, o)) continue;
      const double d = lineDescriptorDistance(pr.length, pr.angle, response, o.length, o.angle, o.response, ls);
      if (d < d1) d2 = d1, d1 = d, best = static_cast<int>(i);
      else if (d < d2) d2 = d;
    }
    if (best >= 0 && d1 < ls.match_threshold && (std::isinf(d2) || d1 < ls.ratio * d2))
      accepted.emplace_back(static_cast<int>(c), best, d1);
  }
  return assign(observed.size(), accepted);
}

int matchLinesByProjection(Frame& f, const std::vector<MapLinePtr>& candidates, const LineSettings& ls,
                           double window_px) {
  if (f.lines.empty()) return 0;
  std::vector<char> taken(f.lines.size(), 0);
  for (std::size_t i = 0; i < f.lines.size(); ++i) taken[i] = f.line_matches[i] != nullptr;
  // Map lines already matched are not candidates again.
  const std::set<MapLine*> used = [&] {
    std::set<MapLine*> u;
    for (const auto& m : f.line_matches)
      if (m) u.insert(m.get());
    return u;
  }();
  std::vector<MapLinePtr> free;
  for (const auto& c : candidates)
    if (!used.count(c.get())) free.push_back(c);
  const auto match = matchLinesByProjection(f.lines, taken, f.T_cw, *f.sensor, free, ls, window_px);
  int n = 0;
  for (std::size_t i = 0; i < match.size(); ++i)
    if (match[i] >= 0) {
      f.line_matches[i] = free[match[i]];
      f.line_outlier[i] = 0;
      ++n;
    }
  return n;
}

std::vector<int> matchLinesInWindow(const std::vector<LineFeature>& a, const std::vector<LineFeature>& b,
                                    const LineSettings& ls, double window_px, const cv::Mat* lbd_a,
                                    const cv::Mat* lbd_b) {
  std::vector<std::tuple<int, int, double>> accepted;
  const bool lbd = lbd_a && lbd_b && !lbd_a->empty() && !lbd_b->empty();
  for (std::size_t i = 0; i < a.size(); ++i) {
    double d1 = std::numeric_limits<double>::infinity(), d2 = d1;
    int best = -1;
    const cv::Point2f am = 0.5f * (a[i].s + a[i].e);
    for (std::size_t j = 0; j < b.size(); ++j) {
      if (cv::norm(am - 0.5f * (b[j].s + b[j].e)) > window_px) continue;
      const double d =
          lbd ? cv::norm(lbd_a->row(static_cast<int>(i)), lbd_b->row(static_cast<int>(j)), cv::NORM_HAMMING)
              : lineDescriptorDistance(a[i], b[j], ls);
      if (d < d1) d2 = d1, d1 = d, best = static_cast<int>(j);
      else if (d < d2) d2 = d;
    }
    const double threshold = lbd ? 60.0 : ls.match_threshold;  // LBD: Hamming bits of 256
    if (best >= 0 && d1 < threshold && (std::isinf(d2) || d1 < ls.ratio * d2))
      accepted.emplace_back(static_cast<int>(i), best, d1);
  }
  const std::vector<int> by_b = assign(b.size(), accepted);  // one a line per b line
  std::vector<int> match(a.size(), -1);
  for (std::size_t j = 0; j < by_b.size(); ++j)
    if (by_b[j] >= 0) match[by_b[j]] = static_cast<int>(j);
  return match;
}

}  // namespace ilslam
