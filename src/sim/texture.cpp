#include "sim/texture.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "sim/random.hpp"

namespace ilslam::sim {

Texture::Texture(const cv::Mat& image, double metres_u, double metres_v, const cv::Mat& alpha)
    : alpha_(alpha), metres_u_(metres_u), metres_v_(metres_v) {
  CV_Assert(image.type() == CV_8UC3 && !image.empty());
  cv::Mat level;
  image.convertTo(level, CV_32FC3, 1.0 / 255.0);
  levels_.push_back(level);
  while (level.cols > 1 || level.rows > 1) {
    cv::Mat next;
    cv::resize(level, next, cv::Size(std::max(1, level.cols / 2), std::max(1, level.rows / 2)), 0, 0, cv::INTER_AREA);
    levels_.push_back(next);
    level = next;
  }
}

cv::Vec3f Texture::sampleLevel(int level, double x, double y) const {
  const cv::Mat& img = levels_[level];
  const int w = img.cols, h = img.rows;
  x -= 0.5;
  y -= 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const float ax = static_cast<float>(x - fx), ay = static_cast<float>(y - fy);
  auto wrap = [&](long v, int n) -> int {
    if (tiled) {
      v %= n;
      return static_cast<int>(v < 0 ? v + n : v);
    }
    return static_cast<int>(std::clamp<long>(v, 0, n - 1));
  };
  const int x0 = wrap(static_cast<long>(fx), w), x1 = wrap(static_cast<long>(fx) + 1, w);
  const int y0 = wrap(static_cast<long>(fy), h), y1 = wrap(static_cast<long>(fy) + 1, h);
  const auto* r0 = img.ptr<cv::Vec3f>(y0);
  const auto* r1 = img.ptr<cv::Vec3f>(y1);
  return (r0[x0] * (1 - ax) + r0[x1] * ax) * (1 - ay) + (r1[x0] * (1 - ax) + r1[x1] * ax) * ay;
}

cv::Vec3f Texture::sample(double u_m, double v_m, double footprint_m) const {
  const double texels_per_m = levels_[0].cols / metres_u_;
  const double lod = std::log2(std::max(1.0, footprint_m * texels_per_m));
  const int max_level = static_cast<int>(levels_.size()) - 1;
  const int l0 = std::min(static_cast<int>(lod), max_level), l1 = std::min(l0 + 1, max_level);
  const float a = static_cast<float>(std::min(1.0, lod - l0));
  auto at = [&](int l) {
    const cv::Mat& img = levels_[l];
    return sampleLevel(l, u_m / metres_u_ * img.cols, v_m / metres_v_ * img.rows);
  };
  const cv::Vec3f c0 = at(l0);
  return a > 0.0f && l1 != l0 ? c0 * (1 - a) + at(l1) * a : c0;
}

bool Texture::opaque(double s, double t) const {
  if (alpha_.empty()) return true;
  const int x = std::clamp(static_cast<int>(s * alpha_.cols), 0, alpha_.cols - 1);
  const int y = std::clamp(static_cast<int>(t * alpha_.rows), 0, alpha_.rows - 1);
  return alpha_.at<uint8_t>(y, x) >= 128;
}

namespace textures {
namespace {

cv::Vec3b toBgr(const cv::Vec3f& c) {
  return {cv::saturate_cast<uint8_t>(c[0] * 255), cv::saturate_cast<uint8_t>(c[1] * 255),
          cv::saturate_cast<uint8_t>(c[2] * 255)};
}

// Periodic value noise in [0, 1]: lattice values hashed from (seed, octave, cell mod period), smooth interpolation.
cv::Mat periodicNoise(int size, std::uint64_t seed, int base_period, int octaves, double persistence) {
  cv::Mat out(size, size, CV_32F, cv::Scalar(0));
  double amplitude = 1.0, total = 0.0;
  for (int o = 0; o < octaves; ++o) {
    const int period = base_period << o;
    const double cell = static_cast<double>(size) / period;
    for (int y = 0; y < size; ++y) {
      float* row = out.ptr<float>(y);
      const double gy = y / cell;
      const int iy = static_cast<int>(gy);
      const double ty = gy - iy, sy = ty * ty * (3 - 2 * ty);
      for (int x = 0; x < size; ++x) {
        const double gx = x / cell;
        const int ix = static_cast<int>(gx);
        const double tx = gx - ix, sx = tx * tx * (3 - 2 * tx);
        auto lattice = [&](int cx, int cy) { return uniform01(hash3(seed, o * 7919 + (cx % period), cy % period)); };
        const double v = (lattice(ix, iy) * (1 - sx) + lattice(ix + 1, iy) * sx) * (1 - sy) +
                         (lattice(ix, iy + 1) * (1 - sx) + lattice(ix + 1, iy + 1) * sx) * sy;
        row[x] += static_cast<float>(amplitude * v);
      }
    }
    total += amplitude;
    amplitude *= persistence;
  }
  out /= total;
  return out;
}

cv::Mat ramp(const cv::Mat& t, cv::Vec3f dark, cv::Vec3f light) {
  cv::Mat img(t.size(), CV_8UC3);
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) {
      const float v = std::clamp(t.at<float>(y, x), 0.0f, 1.0f);
      img.at<cv::Vec3b>(y, x) = toBgr(dark * (1 - v) + light * v);
    }
  return img;
}

// Contrast stretch of noise around its mean, so that every generator gets usable texture.
cv::Mat stretch(const cv::Mat& n, double gain) {
  cv::Scalar mean = cv::mean(n);
  cv::Mat s = (n - mean[0]) * gain + 0.5;
  return s;
}

std::string randomWord(Rng& rng, int min_len, int max_len) {
  static const char* letters = "abcdefghijklmnopqrstuvwxyzaeiouetaoinshr";
  std::string w;
  const int n = rng.integer(min_len, max_len);
  for (int k = 0; k < n; ++k) w.push_back(letters[rng.integer(0, 39)]);
  return w;
}

cv::Scalar scalarOf(const cv::Vec3f& c) { return cv::Scalar(c[0] * 255, c[1] * 255, c[2] * 255); }

}  // namespace

cv::Mat fractalNoise(int size, std::uint64_t seed, cv::Vec3f dark, cv::Vec3f light, int base_period, int octaves,
                     double persistence) {
  return ramp(stretch(periodicNoise(size, seed, base_period, octaves, persistence), 2.2), dark, light);
}

cv::Mat wood(int size, std::uint64_t seed, cv::Vec3f dark, cv::Vec3f light) {
  const cv::Mat warp = periodicNoise(size, seed, 2, 3, 0.5);
  const cv::Mat grain = periodicNoise(size, seed + 1, 32, 3, 0.6);
  cv::Mat t(size, size, CV_32F);
  const int rings = 9;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double f = static_cast<double>(y) / size * rings + 1.6 * warp.at<float>(y, x);
      const double r = f - std::floor(f);
      const double ring = std::pow(std::sin(M_PI * r), 0.4);
      t.at<float>(y, x) = static_cast<float>(0.75 * ring + 0.25 * grain.at<float>(y, x));
    }
  return ramp(t, dark, light);
}

cv::Mat fabric(int size, std::uint64_t seed, cv::Vec3f colour) {
  const cv::Mat n = periodicNoise(size, seed, 4, 4, 0.55);
  cv::Mat img(size, size, CV_8UC3);
  const int thread = 4;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const bool warp_on_top = ((x / thread) + (y / thread)) % 2 == 0;
      const double phase = warp_on_top ? (x % thread + 0.5) / thread : (y % thread + 0.5) / thread;
      const double weave = 0.75 + 0.25 * std::sin(M_PI * phase);
      const double v = weave * (0.7 + 0.6 * n.at<float>(y, x));
      img.at<cv::Vec3b>(y, x) = toBgr(colour * static_cast<float>(v));
    }
  return img;
}

cv::Mat carpet(int size, std::uint64_t seed, cv::Vec3f colour) {
  const cv::Mat coarse = periodicNoise(size, seed, 8, 3, 0.5), fine = periodicNoise(size, seed + 5, 64, 2, 0.5);
  cv::Mat img(size, size, CV_8UC3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double v = 0.55 + 0.5 * (coarse.at<float>(y, x) - 0.5) + 0.8 * (fine.at<float>(y, x) - 0.5) + 0.35;
      img.at<cv::Vec3b>(y, x) = toBgr(colour * static_cast<float>(v));
    }
  return img;
}

cv::Mat paint(int size, std::uint64_t seed, cv::Vec3f colour, double amplitude) {
  const cv::Mat n = periodicNoise(size, seed, 2, 4, 0.5);
  cv::Mat img(size, size, CV_8UC3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      img.at<cv::Vec3b>(y, x) = toBgr(colour * static_cast<float>(1.0 + amplitude * (n.at<float>(y, x) - 0.5)));
  return img;
}

cv::Mat ceilingTiles(int size, std::uint64_t seed) {
  cv::Mat img = fractalNoise(size, seed, {0.78f, 0.78f, 0.76f}, {0.93f, 0.93f, 0.92f}, 32, 3, 0.5);
  const int tile = size / 2;
  for (int k = 0; k <= 2; ++k) {
    cv::line(img, {k * tile, 0}, {k * tile, size}, cv::Scalar(120, 120, 120), 3);
    cv::line(img, {0, k * tile}, {size, k * tile}, cv::Scalar(120, 120, 120), 3);
  }
  return img;
}

cv::Mat textPage(int width, int height, std::uint64_t seed, cv::Vec3f paper, cv::Vec3f ink, double font_scale) {
  Rng rng(seed);
  cv::Mat img =
      fractalNoise(std::max(width, height), seed, paper * 0.94f, paper, 8, 3, 0.5)(cv::Rect(0, 0, width, height))
          .clone();
  const int line_height = static_cast<int>(std::max(8.0, 28 * font_scale));
  for (int y = line_height + 4; y < height - 4; y += line_height) {
    int x = 6 + rng.integer(0, 10);
    while (x < width - 20) {
      const std::string w = randomWord(rng, 2, 9);
      cv::putText(img, w, {x, y}, cv::FONT_HERSHEY_SIMPLEX, font_scale, scalarOf(ink), std::max(1, int(font_scale * 2)),
                  cv::LINE_AA);
      x += static_cast<int>((w.size() + 1) * 19 * font_scale) + rng.integer(0, 6);
    }
    if (rng.uniform() < 0.15) y += line_height / 2;  // paragraph gap
  }
  return img;
}

cv::Mat poster(int width, int height, std::uint64_t seed) {
  Rng rng(seed);
  const cv::Vec3f bg(rng.uniform(0.3f, 0.95f), rng.uniform(0.3f, 0.95f), rng.uniform(0.3f, 0.95f));
  cv::Mat img =
      fractalNoise(std::max(width, height), seed, bg * 0.8f, bg, 4, 4, 0.6)(cv::Rect(0, 0, width, height)).clone();
  for (int k = 0; k < 14; ++k) {
    const cv::Scalar c(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255));
    const cv::Point p(rng.integer(0, width), rng.integer(0, height));
    if (rng.uniform() < 0.5)
      cv::circle(img, p, rng.integer(8, width / 5), c, rng.uniform() < 0.5 ? -1 : 3, cv::LINE_AA);
    else
      cv::rectangle(img, p, p + cv::Point(rng.integer(10, width / 3), rng.integer(10, height / 4)), c,
                    rng.uniform() < 0.6 ? -1 : 3);
  }
  cv::putText(img, randomWord(rng, 4, 7), {width / 12, height / 6}, cv::FONT_HERSHEY_DUPLEX, width / 180.0,
              cv::Scalar(20, 20, 20), std::max(2, width / 120), cv::LINE_AA);
  cv::Mat body =
      textPage(width - width / 6, height / 3, seed + 9, {0.95f, 0.95f, 0.93f}, {0.1f, 0.1f, 0.1f}, width / 900.0);
  body.copyTo(img(cv::Rect(width / 12, height - height / 3 - height / 12, body.cols, body.rows)));
  return img;
}

cv::Mat screen(int width, int height, std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(60, 40, 30));
  for (int k = 0; k < 4; ++k) {
    const cv::Rect r(rng.integer(0, width / 2), rng.integer(0, height / 2), rng.integer(width / 4, width / 2),
                     rng.integer(height / 4, height / 2));
    const cv::Rect clipped = r & cv::Rect(0, 0, width, height);
    cv::Mat page = textPage(clipped.width, clipped.height, seed + k, {0.92f, 0.9f, 0.85f}, {0.15f, 0.1f, 0.1f}, 0.35);
    page.copyTo(img(clipped));
    cv::rectangle(img, clipped, cv::Scalar(140, 90, 40), 4);
  }
  return img;
}

cv::Mat bookSpines(int width, int height, std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(30, 30, 30));
  int x = 0;
  while (x < width) {
    const int w = rng.integer(width / 40, width / 14);
    const int h = rng.integer(height * 7 / 10, height);
    const cv::Scalar c(rng.uniform(20, 230), rng.uniform(20, 230), rng.uniform(20, 230));
    cv::rectangle(img, {x, height - h}, {x + w - 2, height}, c, -1);
    cv::rectangle(img, {x, height - h + h / 8}, {x + w - 2, height - h + h / 8 + 6}, cv::Scalar(220, 220, 200), -1);
    cv::putText(img, randomWord(rng, 2, 4), {x + 2, height - h / 3}, cv::FONT_HERSHEY_PLAIN, 0.8,
                cv::Scalar(240, 240, 240), 1, cv::LINE_AA);
    x += w;
  }
  return img;
}

cv::Mat keyboard(int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(35, 35, 35));
  const int rows = 5, cols = 15;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int kw = width / cols, kh = height / rows;
      cv::rectangle(img, {c * kw + 2, r * kh + 2}, {(c + 1) * kw - 2, (r + 1) * kh - 2}, cv::Scalar(200, 200, 200), -1);
      cv::putText(img, std::string(1, static_cast<char>('A' + (r * cols + c) % 26)),
                  {c * kw + kw / 3, r * kh + 2 * kh / 3}, cv::FONT_HERSHEY_PLAIN, 0.7, cv::Scalar(30, 30, 30), 1,
                  cv::LINE_AA);
    }
  return img;
}

cv::Mat cardboard(int size, std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat img = fractalNoise(size, seed, {0.25f, 0.42f, 0.55f}, {0.42f, 0.62f, 0.78f}, 8, 5, 0.55);
  cv::putText(img, "FRAGILE", {size / 10, size / 3}, cv::FONT_HERSHEY_DUPLEX, size / 260.0, cv::Scalar(20, 20, 120),
              std::max(2, size / 100), cv::LINE_AA);
  cv::arrowedLine(img, {size / 2, size * 9 / 10}, {size / 2, size * 6 / 10}, cv::Scalar(20, 20, 20), size / 60);
  cv::rectangle(img, {size / 10, size / 2}, {size * 4 / 10, size * 7 / 10}, cv::Scalar(30, 30, 30), 2);
  cv::putText(img, std::to_string(rng.integer(100, 999)), {size / 8, size * 13 / 20}, cv::FONT_HERSHEY_SIMPLEX,
              size / 500.0, cv::Scalar(30, 30, 30), 2, cv::LINE_AA);
  return img;
}

cv::Mat face(int size, std::uint64_t seed, cv::Vec3f skin) {
  cv::Mat img = fractalNoise(size, seed, skin * 0.85f, skin, 4, 3, 0.5);
  const int s = size;
  cv::rectangle(img, {0, 0}, {s, s / 5}, cv::Scalar(25, 30, 40), -1);  // hair line
  cv::ellipse(img, {s * 3 / 10, s * 9 / 20}, {s / 12, s / 24}, 0, 0, 360, cv::Scalar(245, 245, 245), -1);
  cv::ellipse(img, {s * 7 / 10, s * 9 / 20}, {s / 12, s / 24}, 0, 0, 360, cv::Scalar(245, 245, 245), -1);
  cv::circle(img, {s * 3 / 10, s * 9 / 20}, s / 30, cv::Scalar(40, 30, 20), -1);
  cv::circle(img, {s * 7 / 10, s * 9 / 20}, s / 30, cv::Scalar(40, 30, 20), -1);
  cv::line(img, {s / 2, s / 2}, {s / 2 - s / 20, s * 13 / 20}, cv::Scalar(90, 100, 150), 2);
  cv::ellipse(img, {s / 2, s * 3 / 4}, {s / 7, s / 22}, 0, 0, 180, cv::Scalar(60, 60, 150), 3);
  return img;
}

}  // namespace textures
}  // namespace ilslam::sim
