#include "match/matcher.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <set>

#include "feature/orb_extractor.hpp"
#include "map/map_point.hpp"

namespace ilslam {

namespace {
// Triangulation matches between two keypoints without depth: the best descriptor distance on the epipolar line must
// be below this share of the best one at another corner (more than kSameCornerPx away: not the same corner found at
// a neighbouring pyramid level).
constexpr double kTriangulationRatio = 0.75;
constexpr float kSameCornerPx = 5.0f;
}  // namespace

bool projectInFrustum(const MapPoint& p, const Eigen::Isometry3d& T_cw, const SensorModel& s, Projection& out,
                      double min_view_cos) {
  const Eigen::Vector3d pw = p.position();
  const Eigen::Vector3d pc = T_cw * pw;
  if (pc.z() <= 0) return false;
  const double u = s.camera.fx * pc.x() / pc.z() + s.camera.cx, v = s.camera.fy * pc.y() / pc.z() + s.camera.cy;
  if (!s.inImage(u, v)) return false;
  const Eigen::Vector3d centre = T_cw.inverse().translation();
  const Eigen::Vector3d po = pw - centre;
  const double dist = po.norm();
  if (dist < p.minDistance() || dist > p.maxDistance()) return false;
  const Eigen::Vector3d n = p.normal();
  const double view_cos = n.norm() > 0 ? po.dot(n) / (dist * n.norm()) : 1.0;
  if (view_cos < min_view_cos) return false;
  out.u = u;
  out.v = v;
  out.u_right = u - s.bf / pc.z();
  out.level = s.predictLevel(dist, p.maxDistance() / 1.2);
  out.view_cos = view_cos;
  return true;
}

void keepConsistentRotations(std::vector<std::pair<std::size_t, float>>& matched, std::vector<MapPointPtr>& points) {
  constexpr int kBins = 30;
  std::vector<std::vector<std::size_t>> bins(kBins);
  for (const auto& [idx, delta] : matched) {
    float rot = delta;
    if (rot < 0) rot += 360.f;
    bins[std::min(kBins - 1, static_cast<int>(rot * kBins / 360.f))].push_back(idx);
  }
  std::vector<int> order(kBins);
  for (int b = 0; b < kBins; ++b) order[b] = b;
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return bins[a].size() != bins[b].size() ? bins[a].size() > bins[b].size() : a < b; });
  const std::size_t top = bins[order[0]].size();
  for (int k = 0; k < kBins; ++k) {
    // The 2nd and 3rd bins count only when they hold at least a tenth of the first.
    const bool keep = k == 0 || (k < 3 && bins[order[k]].size() >= 0.1 * top);
    if (keep) continue;
    for (std::size_t idx : bins[order[k]]) points[idx] = nullptr;
  }
}

int matchByProjection(Frame& cur, const Frame& last, double th) {
  const SensorModel& s = *cur.sensor;
  int matches = 0;
  std::vector<std::pair<std::size_t, float>> matched;
  for (std::size_t i = 0; i < last.size(); ++i) {
    const MapPointPtr& p = last.points[i];
    if (!p || last.outlier[i] || p->isBad()) continue;
    const Eigen::Vector3d pc = cur.T_cw * p->position();
    if (pc.z() <= 0) continue;
    const double u = s.camera.fx * pc.x() / pc.z() + s.camera.cx, v = s.camera.fy * pc.y() / pc.z() + s.camera.cy;
    if (!s.inImage(u, v)) continue;
    const int level = last.keys[i].octave;
    const double radius = th * s.scales[level];
    const auto candidates = cur.featuresInArea(u, v, radius, std::max(0, level - 1), level + 1);
    const cv::Mat d = p->descriptor();
    if (d.empty()) continue;
    int best = INT_MAX;
    std::size_t best_i = 0;
    const double ur = u - s.bf / pc.z();
    for (std::size_t c : candidates) {
      if (cur.points[c] && cur.points[c]->observationCount() > 0) continue;
      if (cur.u_right[c] >= 0 && std::abs(ur - cur.u_right[c]) > radius) continue;
      const int dist = descriptorDistance(d.ptr(), cur.descriptors.ptr(static_cast<int>(c)));
      if (dist < best) best = dist, best_i = c;
    }
    if (best <= kMatchThresholdHigh) {
      cur.points[best_i] = p;
      matched.emplace_back(best_i, last.keys[i].angle - cur.keys[best_i].angle);
    }
  }
  keepConsistentRotations(matched, cur.points);
  for (const auto& p : cur.points) matches += p != nullptr;
  return matches;
}

int matchByProjection(Frame& f, const std::vector<MapPointPtr>& points, double th) {
  const SensorModel& s = *f.sensor;
  int matches = 0;
  for (const auto& p : points) {
    if (!p || p->isBad()) continue;
    Projection pr;
    if (!projectInFrustum(*p, f.T_cw, s, pr)) continue;
    p->increaseVisible();
    // Points seen nearly head-on are searched in a smaller window.
    const double radius = th * (pr.view_cos > 0.998 ? 2.5 : 4.0) * s.scales[pr.level];
    const auto candidates = f.featuresInArea(pr.u, pr.v, radius, std::max(0, pr.level - 1), pr.level);
    const cv::Mat d = p->descriptor();
    if (d.empty()) continue;
    int best = INT_MAX, second = INT_MAX, best_level = -1, second_level = -1;
    std::size_t best_i = 0;
    for (std::size_t c : candidates) {
      if (f.points[c] && f.points[c]->observationCount() > 0) continue;
      if (f.u_right[c] >= 0 && std::abs(pr.u_right - f.u_right[c]) > radius) continue;
      const int dist = descriptorDistance(d.ptr(), f.descriptors.ptr(static_cast<int>(c)));
      if (dist < best) {
        second = best, second_level = best_level;
        best = dist, best_level = f.keys[c].octave, best_i = c;
      } else if (dist < second) {
        second = dist, second_level = f.keys[c].octave;
      }
    }
    if (best > kMatchThresholdHigh) continue;
    if (best_level == second_level && best > 0.8 * second) continue;  // ambiguous at the same scale
    f.points[best_i] = p;
    ++matches;
  }
  return matches;
}

int matchByProjection(Frame& f, const KeyFrame& kf, const std::vector<char>& already, double th, int max_dist) {
  const SensorModel& s = *f.sensor;
  int matches = 0;
  std::set<const MapPoint*> matched;  // built once: a scan of the frame per point would be quadratic
  for (std::size_t i = 0; i < f.size(); ++i)
    if (already[i] && f.points[i]) matched.insert(f.points[i].get());
  for (const auto& p : kf.validMapPoints()) {
    if (matched.count(p.get())) continue;
    Projection pr;
    if (!projectInFrustum(*p, f.T_cw, s, pr, -1.0)) continue;
    const double radius = th * s.scales[pr.level];
    const auto candidates = f.featuresInArea(pr.u, pr.v, radius, std::max(0, pr.level - 1), pr.level + 1);
    const cv::Mat d = p->descriptor();
    int best = INT_MAX;
    std::size_t best_i = 0;
    for (std::size_t c : candidates) {
      if (f.points[c]) continue;
      const int dist = descriptorDistance(d.ptr(), f.descriptors.ptr(static_cast<int>(c)));
      if (dist < best) best = dist, best_i = c;
    }
    if (best <= max_dist) {
      f.points[best_i] = p;
      ++matches;
    }
  }
  return matches;
}

int matchByDescriptor(const KeyFrame& kf, Frame& f, double ratio, std::vector<MapPointPtr>& matches) {
  matches.assign(f.size(), nullptr);
  std::vector<int> best_for_frame(f.size(), INT_MAX);
  int n = 0;
  const auto points = kf.mapPoints();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPointPtr& p = points[i];
    if (!p || p->isBad()) continue;
    const uint8_t* d = kf.descriptors.ptr(static_cast<int>(i));
    int best = INT_MAX, second = INT_MAX;
    std::size_t best_j = 0;
    for (std::size_t j = 0; j < f.size(); ++j) {
      const int dist = descriptorDistance(d, f.descriptors.ptr(static_cast<int>(j)));
      if (dist < best) second = best, best = dist, best_j = j;
      else if (dist < second) second = dist;
    }
    if (best > kMatchThresholdLow || best > ratio * second) continue;
    if (best >= best_for_frame[best_j]) continue;  // keep the best point per keypoint
    if (!matches[best_j]) ++n;
    matches[best_j] = p;
    best_for_frame[best_j] = best;
  }
  return n;
}

std::vector<std::pair<std::size_t, std::size_t>> matchForTriangulation(const KeyFrame& a, const KeyFrame& b) {
  // Fundamental matrix of b with respect to a: x_b^T F x_a = 0.
  const Eigen::Isometry3d T_ba = b.pose() * a.poseInverse();
  const Eigen::Matrix3d R = T_ba.rotation();
  const Eigen::Vector3d t = T_ba.translation();
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const PinholeCamera& c = a.sensor->camera;
  Eigen::Matrix3d K;
  K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  const Eigen::Matrix3d F = K.inverse().transpose() * tx * R * K.inverse();
  const auto pa = a.mapPoints(), pb = b.mapPoints();
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::vector<int> taken(b.size(), INT_MAX);
  std::vector<int> owner(b.size(), -1);
  std::vector<std::pair<int, std::size_t>> along;  // (distance, keypoint) of the candidates on the epipolar line
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (pa[i]) continue;
    const Eigen::Vector3d xa(a.keys[i].pt.x, a.keys[i].pt.y, 1.0);
    const Eigen::Vector3d line = F * xa;  // epipolar line in b
    const double norm = std::sqrt(line.x() * line.x() + line.y() * line.y());
    const uint8_t* d = a.descriptors.ptr(static_cast<int>(i));
    int best = kMatchThresholdLow + 1;
    int best_j = -1;
    const bool without_depth = a.depth[i] <= 0;  // only such matches are compared with the line's other candidates
    along.clear();
    for (std::size_t j = 0; j < b.size(); ++j) {
      if (pb[j]) continue;
      if (std::abs(b.keys[j].octave - a.keys[i].octave) > 1) continue;
      const double dist_line = std::abs(line.dot(Eigen::Vector3d(b.keys[j].pt.x, b.keys[j].pt.y, 1.0))) / norm;
      if (dist_line * dist_line > 3.84 * b.sensor->sigma2[b.keys[j].octave]) continue;
      const int dist = descriptorDistance(d, b.descriptors.ptr(static_cast<int>(j)));
      if (without_depth) along.emplace_back(dist, j);
      if (dist < best) best = dist, best_j = static_cast<int>(j);
    }
    if (best_j < 0 || best >= taken[best_j]) continue;
    // Without depth on either side nothing else checks the match: on a repeated texture (ceiling tiles, carpet) a
    // copy further along the epipolar line triangulates to a consistent but wrong depth, and many such points bias
    // the camera's translation. Such a match must be clearly better than any other candidate on the line.
    if (without_depth && b.depth[best_j] <= 0) {
      int second = INT_MAX;
      for (auto [dist, j] : along) {
        const cv::Point2f dp = b.keys[j].pt - b.keys[best_j].pt;
        if (dp.dot(dp) > kSameCornerPx * kSameCornerPx) second = std::min(second, dist);
      }
      if (second != INT_MAX && best > kTriangulationRatio * second) continue;
    }
    taken[best_j] = best;
    owner[best_j] = static_cast<int>(i);
  }
  for (std::size_t j = 0; j < b.size(); ++j)
    if (owner[j] >= 0) out.emplace_back(static_cast<std::size_t>(owner[j]), j);
  return out;
}

int fuse(KeyFrame& kf, const std::vector<MapPointPtr>& points, double th) {
  const SensorModel& s = *kf.sensor;
  const Eigen::Isometry3d T = kf.pose();
  int fused = 0;
  for (const auto& p : points) {
    if (!p || p->isBad() || p->observedBy(&kf)) continue;
    Projection pr;
    if (!projectInFrustum(*p, T, s, pr)) continue;
    const double radius = th * s.scales[pr.level];
    const auto candidates = kf.featuresInArea(pr.u, pr.v, radius);
    const cv::Mat d = p->descriptor();
    if (d.empty()) continue;
    int best = INT_MAX;
    std::size_t best_i = 0;
    for (std::size_t c : candidates) {
      const int level = kf.keys[c].octave;
      if (level < pr.level - 1 || level > pr.level) continue;
      // Reprojection consistency with the keypoint's own measurement.
      const double du = pr.u - kf.keys[c].pt.x, dv = pr.v - kf.keys[c].pt.y;
      double e2 = du * du + dv * dv;
      const int dims = kf.u_right[c] >= 0 ? 3 : 2;
      if (dims == 3) e2 += (pr.u_right - kf.u_right[c]) * (pr.u_right - kf.u_right[c]);
      if (e2 * s.inv_sigma2[level] > (dims == 3 ? 7.8 : 5.99)) continue;
      const int dist = descriptorDistance(d.ptr(), kf.descriptors.ptr(static_cast<int>(c)));
      if (dist < best) best = dist, best_i = c;
    }
    if (best > kMatchThresholdLow) continue;
    if (MapPointPtr existing = kf.mapPoint(best_i); existing && !existing->isBad()) {
      if (existing->observationCount() > p->observationCount()) p->replaceWith(existing);
      else existing->replaceWith(p);
    } else {
      p->addObservation(&kf, best_i);
      kf.addMapPoint(p, best_i);
    }
    ++fused;
  }
  return fused;
}

}  // namespace ilslam
