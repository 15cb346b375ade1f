// Kinect v1 depth effects beyond noise and quantisation: projector shadows, edge fattening / flying pixels and
// IR dropout on dark or shiny surfaces (docs/sim.md, sensor table). Each is a pure function of the true depth
// (and the frame seed), so frames render the same on any thread.
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "sim/random.hpp"
#include "sim/sensor.hpp"

namespace ilslam::sim {

cv::Mat fattenDepthEdges(const cv::Mat& depth, const DepthSensorOptions& o, std::uint64_t seed) {
  const int W = depth.cols, H = depth.rows, r = o.fattening_px;
  cv::Mat out = depth.clone();
  if (r <= 0) return out;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float z = depth.at<float>(y, x);
      if (z <= 0) continue;
      // The nearest surface within r pixels along the rows and columns: a window that straddles an edge
      // correlates best with the (brighter, nearer) foreground pattern.
      float nearest = z;
      for (int d = 1; d <= r; ++d) {
        const int xs[4] = {x - d, x + d, x, x}, ys[4] = {y, y, y - d, y + d};
        for (int k = 0; k < 4; ++k) {
          if (xs[k] < 0 || ys[k] < 0 || xs[k] >= W || ys[k] >= H) continue;
          const float zn = depth.at<float>(ys[k], xs[k]);
          if (zn > 0 && zn < nearest) nearest = zn;
        }
      }
      if (nearest >= z * (1.0 - o.edge_jump)) continue;
      const double u = uniform01(hash3(seed, 0xFA77, y * W + x));
      if (u < o.fattening_prob) out.at<float>(y, x) = nearest;
      else if (u < o.fattening_prob + o.flying_prob)  // a flying pixel between the two surfaces
        out.at<float>(y, x) = static_cast<float>(nearest + (z - nearest) * uniform01(hash3(seed, 0xF1E, y * W + x)));
    }
  return out;
}

cv::Mat projectorShadow(const cv::Mat& depth, const DepthSensorOptions& o) {
  // The projector is baseline_m to the side of the IR camera, with parallel axes: on an image row, the pattern
  // ray through a point of depth z lands at projector column u = x - f b / z. Walking the row from the right,
  // a point is lit only if no point to its right lies on the same or an earlier projector column (that nearer
  // surface intercepted its ray). Half a pixel of slack keeps slanted planes lit.
  const int W = depth.cols, H = depth.rows;
  // Disparities are in the IR camera's 640-pixel-wide image; an image of another width sees them scaled.
  const double fb = o.ir_focal_px * o.baseline_m * W / 640.0;
  cv::Mat shadow(H, W, CV_8U, cv::Scalar(0));
  for (int y = 0; y < H; ++y) {
    const float* row = depth.ptr<float>(y);
    uint8_t* out = shadow.ptr<uint8_t>(y);
    double min_u = std::numeric_limits<double>::infinity();
    for (int x = W - 1; x >= 0; --x) {
      if (row[x] <= 0) continue;
      const double u = x - fb / row[x];
      if (u > min_u + 0.5) out[x] = 1;
      min_u = std::min(min_u, u);
    }
  }
  return shadow;
}

cv::Mat irDropout(const cv::Mat& ir_return, std::uint64_t seed) {
  // Decided per 2 x 2 block (the correlation window sees blocks, not single pixels).
  const int W = ir_return.cols, H = ir_return.rows;
  cv::Mat hole(H, W, CV_8U, cv::Scalar(0));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int ir = ir_return.at<uint8_t>(y, x);
      if (ir >= 255) continue;  // matte (0: glass, or nothing hit, which has no depth anyway)
      const double u = uniform01(hash3(seed, 0x1D70, (y / 2) * W + x / 2));
      if (u * 255.0 >= ir) hole.at<uint8_t>(y, x) = 1;
    }
  return hole;
}

}  // namespace ilslam::sim
