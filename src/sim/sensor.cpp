#include "sim/sensor.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "sim/random.hpp"

namespace ilslam::sim {

double depthNoiseSigma(double z, const DepthSensorOptions& o) {
  return z * z / (o.ir_focal_px * o.baseline_m) * o.disparity_sigma_px;
}

cv::Mat depthSensor(const cv::Mat& depth, const DepthSensorOptions& o, double depth_factor, std::uint64_t seed) {
  return depthSensor(depth, cv::Mat(), o, depth_factor, seed);
}

cv::Mat depthSensor(const cv::Mat& true_depth, const cv::Mat& ir_return, const DepthSensorOptions& o,
                    double depth_factor, std::uint64_t seed) {
  const int W = true_depth.cols, H = true_depth.rows;
  cv::Mat out(H, W, CV_16U, cv::Scalar(0));
  const double fb = o.ir_focal_px * o.baseline_m;
  cv::Mat hole(H, W, CV_8U, cv::Scalar(0));
  const bool fatten = o.enabled && o.fattening_px > 0;
  const cv::Mat depth = fatten ? fattenDepthEdges(true_depth, o, seed) : true_depth;
  if (o.enabled && o.projector_shadow) hole |= projectorShadow(depth, o);
  if (o.enabled && o.ir_dropout && !ir_return.empty()) hole |= irDropout(ir_return, seed);
  if (o.enabled) {
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const float z = depth.at<float>(y, x);
        if (z <= 0) continue;
        float jump = 0;
        if (x > 0) jump = std::max(jump, std::abs(z - depth.at<float>(y, x - 1)));
        if (x + 1 < W) jump = std::max(jump, std::abs(z - depth.at<float>(y, x + 1)));
        if (y > 0) jump = std::max(jump, std::abs(z - depth.at<float>(y - 1, x)));
        if (y + 1 < H) jump = std::max(jump, std::abs(z - depth.at<float>(y + 1, x)));
        if (jump > o.edge_jump * z && uniform01(hash3(seed, 0xED6E, y * W + x)) < o.edge_hole_prob)
          hole.at<uint8_t>(y, x) = 1;
        if (uniform01(hash3(seed, 0xD809, y * W + x)) < o.dropout_prob) {
          const int r = 1 + static_cast<int>(uniform01(hash3(seed, 0xD80A, y * W + x)) * o.dropout_radius);
          cv::circle(hole, {x, y}, r, cv::Scalar(1), -1);
        }
      }
  }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double z = depth.at<float>(y, x);
      if (z <= 0 || hole.at<uint8_t>(y, x)) continue;
      if (o.enabled) {
        if (z < o.min_depth || z > o.max_depth) continue;
        double d = fb / z + o.disparity_sigma_px * normalFast(hash3(seed, 0xD15, y * W + x));
        if (o.quantise) d = std::round(d * o.subpixel_steps) / o.subpixel_steps;
        if (d <= 0) continue;
        z = fb / d;
      }
      out.at<uint16_t>(y, x) = cv::saturate_cast<uint16_t>(std::round(z * depth_factor));
    }
  return out;
}

cv::Mat rgbSensor(const cv::Mat& colour, const cv::Mat& depth, const PinholeCamera& cam, const Eigen::Isometry3d& T_wc,
                  const Eigen::Isometry3d& T_start, const Eigen::Isometry3d& T_end, double time_s,
                  const RgbSensorOptions& o, std::uint64_t seed, const ActorMotion* actors) {
  const int W = colour.cols, H = colour.rows;
  cv::Mat img;
  if (!o.enabled) {
    colour.convertTo(img, CV_8UC3, 255.0);
    return img;
  }
  // Motion blur: average of the sharp image along each pixel's path during the exposure.
  cv::Mat blurred = colour.clone();
  if (o.exposure_s > 0 && o.blur_samples > 1) {
    const Eigen::Isometry3d S = T_start.inverse(), E = T_end.inverse();
    const Eigen::Isometry3d A = S * T_wc, B = E * T_wc;  // current cam -> cam at the exposure's ends
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const float z = depth.at<float>(y, x);
        if (z <= 0) continue;
        const Eigen::Vector3d p = cam.backProject(x, y, z);
        Eigen::Vector3d pa = A * p, pb = B * p;
        if (actors) {
          // A person's surface moves too: where it was at the exposure's ends, seen from the camera then.
          const int id = actors->actor.at<uint8_t>(y, x);
          if (id > 0 && id < static_cast<int>(actors->to_start.size())) {
            const Eigen::Vector3d pw = T_wc * p;
            pa = S * (pw + actors->to_start[id]);
            pb = E * (pw + actors->to_end[id]);
          }
        }
        if (pa.z() <= 0.05 || pb.z() <= 0.05) continue;
        const Eigen::Vector2d ua = cam.project(pa), ub = cam.project(pb);
        if ((ua - ub).squaredNorm() < 0.09) continue;  // under 0.3 px: no visible blur
        cv::Vec3f sum(0, 0, 0);
        for (int k = 0; k < o.blur_samples; ++k) {
          const Eigen::Vector2d q = ua + (ub - ua) * (k / double(o.blur_samples - 1));
          const float qx = static_cast<float>(std::clamp(q.x(), 0.0, W - 1.001));
          const float qy = static_cast<float>(std::clamp(q.y(), 0.0, H - 1.001));
          const int ix = static_cast<int>(qx), iy = static_cast<int>(qy);
          const float ax = qx - ix, ay = qy - iy;
          const int jx = std::min(ix + 1, W - 1), jy = std::min(iy + 1, H - 1);
          sum += (colour.at<cv::Vec3f>(iy, ix) * (1 - ax) + colour.at<cv::Vec3f>(iy, jx) * ax) * (1 - ay) +
                 (colour.at<cv::Vec3f>(jy, ix) * (1 - ax) + colour.at<cv::Vec3f>(jy, jx) * ax) * ay;
        }
        blurred.at<cv::Vec3f>(y, x) = sum / static_cast<float>(o.blur_samples);
      }
  }
  const double gain = 1.0 + o.drift_amplitude * std::sin(2 * M_PI * time_s / o.drift_period_s + 0.7) *
                                (0.7 + 0.3 * std::sin(2 * M_PI * time_s / (0.37 * o.drift_period_s)));
  const double half_diag2 = 0.25 * (W * W + H * H);
  img.create(H, W, CV_8UC3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double r2 = ((x - cam.cx) * (x - cam.cx) + (y - cam.cy) * (y - cam.cy)) / half_diag2;
      const double g = gain * (1.0 - o.vignetting * r2);
      const cv::Vec3f c = blurred.at<cv::Vec3f>(y, x);
      cv::Vec3b& px = img.at<cv::Vec3b>(y, x);
      for (int ch = 0; ch < 3; ++ch) {
        const double v = 255.0 * c[ch] * g;
        const double sigma = o.read_noise + o.shot_noise * v;
        px[ch] = cv::saturate_cast<uint8_t>(v + sigma * normalFast(hash3(seed, 0x26B, (y * W + x) * 3 + ch)));
      }
    }
  return img;
}

}  // namespace ilslam::sim
