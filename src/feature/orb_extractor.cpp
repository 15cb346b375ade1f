#include "feature/orb_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <list>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>

namespace ilslam {
namespace {

constexpr int kPatchSize = 31, kHalfPatch = 15, kEdge = 19;

// The BRIEF test pattern: 256 point pairs drawn once from an isotropic Gaussian (sigma = patch / 5, the BRIEF
// paper's best sampling), clipped to the patch. Seeded, so descriptors are the same in every run and build.
std::vector<cv::Point> makePattern() {
  std::mt19937 rng(0x0B7EF);
  std::normal_distribution<double> g(0.0, kPatchSize / 5.0);
  std::vector<cv::Point> p;
  while (p.size() < 512) {
    const int x = static_cast<int>(std::lround(g(rng))), y = static_cast<int>(std::lround(g(rng)));
    if (x * x + y * y <= 13 * 13) p.emplace_back(x, y);  // rotated points stay inside the 15-px radius
  }
  return p;
}

float centroidAngle(const cv::Mat& img, cv::Point2f pt, const std::vector<int>& umax) {
  int m01 = 0, m10 = 0;
  const uchar* center = &img.at<uchar>(cvRound(pt.y), cvRound(pt.x));
  for (int u = -kHalfPatch; u <= kHalfPatch; ++u) m10 += u * center[u];
  const int step = static_cast<int>(img.step1());
  for (int v = 1; v <= kHalfPatch; ++v) {
    int v_sum = 0;
    const int d = umax[v];
    for (int u = -d; u <= d; ++u) {
      const int val_plus = center[u + v * step], val_minus = center[u - v * step];
      v_sum += val_plus - val_minus;
      m10 += u * (val_plus + val_minus);
    }
    m01 += v * v_sum;
  }
  return cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
}

void describe(const cv::Mat& blurred, const cv::KeyPoint& kp_level, const std::vector<cv::Point>& pattern,
              uint8_t* desc) {
  const float a = kp_level.angle * static_cast<float>(CV_PI / 180.0);
  const float c = std::cos(a), s = std::sin(a);
  const uchar* center = &blurred.at<uchar>(cvRound(kp_level.pt.y), cvRound(kp_level.pt.x));
  const int step = static_cast<int>(blurred.step);
  auto value = [&](const cv::Point& p) {
    return center[cvRound(p.x * s + p.y * c) * step + cvRound(p.x * c - p.y * s)];
  };
  for (int byte = 0; byte < 32; ++byte) {
    uint8_t v = 0;
    for (int bit = 0; bit < 8; ++bit) {
      const int k = (byte * 8 + bit) * 2;
      v |= static_cast<uint8_t>((value(pattern[k]) < value(pattern[k + 1])) << bit);
    }
    desc[byte] = v;
  }
}

// ORB-SLAM's quadtree distribution: split the area into nodes until there are about `n` nodes (or no node has
// more than one corner), then keep the strongest corner of each node.
std::vector<cv::KeyPoint> distributeQuadtree(const std::vector<cv::KeyPoint>& kps, int x0, int x1, int y0, int y1,
                                             int n) {
  struct Node {
    cv::Point2i ul, br;
    std::vector<cv::KeyPoint> kps;
    bool leaf = false;
  };
  std::list<Node> nodes;
  const int initial = std::max(1, static_cast<int>(std::round(static_cast<double>(x1 - x0) / (y1 - y0))));
  const double w = static_cast<double>(x1 - x0) / initial;
  for (int i = 0; i < initial; ++i)
    nodes.push_back({{static_cast<int>(x0 + w * i), y0}, {static_cast<int>(x0 + w * (i + 1)), y1}, {}, false});
  for (const auto& kp : kps) {
    const int i = std::min(initial - 1, static_cast<int>((kp.pt.x - x0) / w));
    auto it = nodes.begin();
    std::advance(it, i);
    it->kps.push_back(kp);
  }
  for (auto it = nodes.begin(); it != nodes.end();) {
    if (it->kps.empty()) it = nodes.erase(it);
    else {
      it->leaf = it->kps.size() == 1;
      ++it;
    }
  }
  bool progress = true;
  while (static_cast<int>(nodes.size()) < n && progress) {
    progress = false;
    // Split the most populated nodes first, so the corners left per node are balanced.
    std::vector<std::list<Node>::iterator> order;
    for (auto it = nodes.begin(); it != nodes.end(); ++it)
      if (!it->leaf) order.push_back(it);
    std::sort(order.begin(), order.end(), [](auto a, auto b) { return a->kps.size() > b->kps.size(); });
    for (auto it : order) {
      if (static_cast<int>(nodes.size()) >= n) break;
      const cv::Point2i ul = it->ul, br = it->br;
      const int hx = (ul.x + br.x) / 2, hy = (ul.y + br.y) / 2;
      if (br.x - ul.x < 2 || br.y - ul.y < 2) {
        it->leaf = true;
        continue;
      }
      Node children[4] = {{ul, {hx, hy}, {}, false},
                          {{hx, ul.y}, {br.x, hy}, {}, false},
                          {{ul.x, hy}, {hx, br.y}, {}, false},
                          {{hx, hy}, br, {}, false}};
      for (const auto& kp : it->kps) {
        const int c = (kp.pt.x >= hx ? 1 : 0) + (kp.pt.y >= hy ? 2 : 0);
        children[c].kps.push_back(kp);
      }
      for (auto& ch : children)
        if (!ch.kps.empty()) {
          ch.leaf = ch.kps.size() == 1;
          nodes.push_back(std::move(ch));
        }
      nodes.erase(it);
      progress = true;
    }
  }
  std::vector<cv::KeyPoint> out;
  for (const auto& node : nodes) {
    const auto best =
        std::max_element(node.kps.begin(), node.kps.end(),
                         [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response < b.response; });
    out.push_back(*best);
  }
  return out;
}

}  // namespace

int descriptorDistance(const uint8_t* a, const uint8_t* b) {
  int d = 0;
  for (int k = 0; k < 32; k += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + k, 8);
    std::memcpy(&y, b + k, 8);
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

OrbExtractor::OrbExtractor(const OrbSettings& s) : settings_(s) {
  // OpenCV's assertions (resize to 0 pixels, FAST thresholds) would otherwise be the only report of bad settings.
  auto fail = [](const std::string& what) { throw std::invalid_argument("orb: " + what); };
  if (s.features < 1 || s.features > 1000000) fail("features must be in 1..1000000, got " + std::to_string(s.features));
  if (!(s.scale_factor > 1.0 && s.scale_factor <= 4.0))
    fail("scale_factor must be a number in (1, 4], got " + std::to_string(s.scale_factor));
  if (s.levels < 1 || s.levels > 32) fail("levels must be in 1..32, got " + std::to_string(s.levels));
  if (s.fast_threshold < 1 || s.fast_threshold > 255 || s.fast_min_threshold < 1 || s.fast_min_threshold > 255)
    fail("fast_threshold and fast_min_threshold must be in 1..255, got " + std::to_string(s.fast_threshold) + " and " +
         std::to_string(s.fast_min_threshold));
  scales_.resize(s.levels);
  sigma2_.resize(s.levels);
  inv_sigma2_.resize(s.levels);
  for (int l = 0; l < s.levels; ++l) {
    scales_[l] = std::pow(s.scale_factor, l);
    sigma2_[l] = scales_[l] * scales_[l];
    inv_sigma2_[l] = 1.0 / sigma2_[l];
  }
  // Features per level in geometric progression, as many on the finest level as the area ratio asks.
  const double f = 1.0 / s.scale_factor;
  double desired = s.features * (1 - f) / (1 - std::pow(f, s.levels));
  int sum = 0;
  for (int l = 0; l < s.levels - 1; ++l) {
    features_per_level_.push_back(static_cast<int>(std::round(desired)));
    sum += features_per_level_.back();
    desired *= f;
  }
  features_per_level_.push_back(std::max(s.features - sum, 0));
  pattern_ = makePattern();
  umax_.resize(kHalfPatch + 1);
  const int vmax = static_cast<int>(std::floor(kHalfPatch * std::sqrt(2.0) / 2 + 1));
  const int vmin = static_cast<int>(std::ceil(kHalfPatch * std::sqrt(2.0) / 2));
  for (int v = 0; v <= vmax; ++v) umax_[v] = static_cast<int>(std::round(std::sqrt(kHalfPatch * kHalfPatch - v * v)));
  for (int v = kHalfPatch, v0 = 0; v >= vmin; --v) {  // make the patch symmetric
    while (umax_[v0] == umax_[v0 + 1]) ++v0;
    umax_[v] = v0;
    ++v0;
  }
}

void OrbExtractor::extract(const cv::Mat& gray, std::vector<cv::KeyPoint>& keypoints, cv::Mat& descriptors,
                           const cv::Mat& exclude) const {
  CV_Assert(gray.type() == CV_8UC1);
  keypoints.clear();
  std::vector<cv::Mat> pyramid(settings_.levels);
  std::vector<std::vector<cv::KeyPoint>> per_level(settings_.levels);
  for (int l = 0; l < settings_.levels; ++l) {
    const cv::Size level_size(static_cast<int>(std::round(gray.cols / scales_[l])),
                              static_cast<int>(std::round(gray.rows / scales_[l])));
    // Levels smaller than the border FAST and the descriptor need have no keypoints (and cannot be resized to 0).
    if (level_size.width < 2 * kEdge || level_size.height < 2 * kEdge) break;
    if (l == 0) pyramid[0] = gray;
    else
      cv::resize(pyramid[l - 1], pyramid[l],
                 cv::Size(static_cast<int>(std::round(gray.cols / scales_[l])),
                          static_cast<int>(std::round(gray.rows / scales_[l]))),
                 0, 0, cv::INTER_LINEAR);
    const cv::Mat& img = pyramid[l];
    const int x0 = kEdge - 3, y0 = kEdge - 3, x1 = img.cols - kEdge + 3, y1 = img.rows - kEdge + 3;
    if (x1 - x0 < 10 || y1 - y0 < 10) continue;
    // FAST per cell (~35 px), with the lower threshold where a cell has nothing at the normal one.
    std::vector<cv::KeyPoint> found;
    const int cell = 35;
    const int cols = std::max(1, (x1 - x0) / cell), rows = std::max(1, (y1 - y0) / cell);
    const int cw = (x1 - x0 + cols - 1) / cols, ch = (y1 - y0 + rows - 1) / rows;
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const int cx0 = x0 + c * cw, cy0 = y0 + r * ch;
        const int cx1 = std::min(cx0 + cw + 6, x1), cy1 = std::min(cy0 + ch + 6, y1);
        if (cx1 - cx0 < 7 || cy1 - cy0 < 7) continue;
        std::vector<cv::KeyPoint> cell_kps;
        const cv::Mat roi = img(cv::Range(cy0, cy1), cv::Range(cx0, cx1));
        cv::FAST(roi, cell_kps, settings_.fast_threshold, true);
        if (cell_kps.empty()) cv::FAST(roi, cell_kps, settings_.fast_min_threshold, true);
        for (auto& kp : cell_kps) {
          kp.pt += cv::Point2f(static_cast<float>(cx0), static_cast<float>(cy0));
          if (kp.pt.x < kEdge || kp.pt.y < kEdge || kp.pt.x >= img.cols - kEdge || kp.pt.y >= img.rows - kEdge)
            continue;
          if (!exclude.empty()) {
            const int x0 = std::min(exclude.cols - 1, static_cast<int>(kp.pt.x * scales_[l]));
            const int y0 = std::min(exclude.rows - 1, static_cast<int>(kp.pt.y * scales_[l]));
            if (exclude.at<uint8_t>(y0, x0)) continue;
          }
          found.push_back(kp);
        }
      }
    auto kept = distributeQuadtree(found, kEdge, img.cols - kEdge, kEdge, img.rows - kEdge, features_per_level_[l]);
    // Deterministic order: by response, ties by position.
    std::sort(kept.begin(), kept.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
      if (a.response != b.response) return a.response > b.response;
      return std::make_pair(a.pt.y, a.pt.x) < std::make_pair(b.pt.y, b.pt.x);
    });
    if (static_cast<int>(kept.size()) > features_per_level_[l]) kept.resize(features_per_level_[l]);
    for (auto& kp : kept) {
      kp.octave = l;
      kp.size = static_cast<float>(kPatchSize * scales_[l]);
      kp.angle = centroidAngle(img, kp.pt, umax_);
    }
    per_level[l] = std::move(kept);
  }
  std::size_t total = 0;
  for (const auto& v : per_level) total += v.size();
  descriptors.create(static_cast<int>(total), 32, CV_8U);
  int row = 0;
  for (int l = 0; l < settings_.levels; ++l) {
    if (per_level[l].empty()) continue;
    cv::Mat blurred;
    cv::GaussianBlur(pyramid[l], blurred, cv::Size(7, 7), 2, 2, cv::BORDER_REFLECT_101);
    for (auto& kp : per_level[l]) {
      describe(blurred, kp, pattern_, descriptors.ptr<uint8_t>(row++));
      kp.pt *= static_cast<float>(scales_[l]);
      keypoints.push_back(kp);
    }
  }
}

}  // namespace ilslam
