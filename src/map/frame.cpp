#include "map/frame.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "feature/orb_extractor.hpp"
#include "map/map_line.hpp"

namespace ilslam {

namespace {
std::vector<char> keepOutside(const std::vector<cv::KeyPoint>& raw, const cv::Mat& exclude) {
  std::vector<char> keep(raw.size(), 1);
  if (exclude.empty()) return keep;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const int x = std::clamp(cvRound(raw[i].pt.x), 0, exclude.cols - 1),
              y = std::clamp(cvRound(raw[i].pt.y), 0, exclude.rows - 1);
    keep[i] = exclude.at<uint8_t>(y, x) == 0;
  }
  return keep;
}
}  // namespace

Frame::Frame(std::uint64_t id_, double timestamp_, const cv::Mat& gray, const cv::Mat& depth_image_,
             const cv::Mat& exclude, const OrbExtractor& extractor, const SensorModel* sensor_)
    : id(id_), timestamp(timestamp_), sensor(sensor_), depth_image(depth_image_), dynamic_mask(exclude) {
  std::vector<cv::KeyPoint> raw;
  cv::Mat desc;
  extractor.extract(gray, raw, desc);
  init(raw, desc, keepOutside(raw, exclude));
}

Frame::Frame(std::uint64_t id_, double timestamp_, const std::vector<cv::KeyPoint>& raw, const cv::Mat& desc,
             const std::vector<char>& keep_flags, const cv::Mat& depth_image_, const SensorModel* sensor_)
    : id(id_), timestamp(timestamp_), sensor(sensor_), depth_image(depth_image_) {
  init(raw, desc, keep_flags);
}

void Frame::init(const std::vector<cv::KeyPoint>& raw, const cv::Mat& desc, const std::vector<char>& keep_flags) {
  const cv::Mat& depth_image_ = depth_image;
  std::vector<int> keep;
  keep.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i)
    if (keep_flags[i]) keep.push_back(static_cast<int>(i));
  excluded = static_cast<int>(raw.size() - keep.size());
  keys.resize(keep.size());
  descriptors.create(static_cast<int>(keep.size()), 32, CV_8U);
  depth.assign(keep.size(), -1.0f);
  u_right.assign(keep.size(), -1.0f);
  for (std::size_t k = 0; k < keep.size(); ++k) {
    keys[k] = raw[keep[k]];
    desc.row(keep[k]).copyTo(descriptors.row(static_cast<int>(k)));
    // The depth image is registered to the raw (distorted) colour image: look it up before undistorting.
    const int x = cvRound(keys[k].pt.x), y = cvRound(keys[k].pt.y);
    if (x >= 0 && y >= 0 && x < depth_image_.cols && y < depth_image_.rows) {
      const float d = depth_image_.at<float>(y, x);
      if (d > 0 && std::isfinite(d)) depth[k] = d;
    }
  }
  if (sensor->camera.distorted() && !keys.empty()) {
    std::vector<cv::Point2f> pts, und;
    for (const auto& kp : keys) pts.push_back(kp.pt);
    cv::undistortPoints(pts, und, sensor->camera.cameraMatrix(), sensor->camera.distortionCoeffs(), cv::noArray(),
                        sensor->camera.cameraMatrix());
    for (std::size_t k = 0; k < keys.size(); ++k) keys[k].pt = und[k];
  }
  for (std::size_t k = 0; k < keys.size(); ++k)
    if (depth[k] > 0) u_right[k] = static_cast<float>(keys[k].pt.x - sensor->bf / depth[k]);
  points.assign(keys.size(), nullptr);
  outlier.assign(keys.size(), 0);
  grid.build(keys, *sensor);
}

Frame::Frame(std::uint64_t id_, double timestamp_, std::vector<cv::KeyPoint> keys_, cv::Mat descriptors_,
             std::vector<float> depth_, const SensorModel* sensor_)
    : id(id_),
      timestamp(timestamp_),
      sensor(sensor_),
      keys(std::move(keys_)),
      descriptors(std::move(descriptors_)),
      depth(std::move(depth_)) {
  u_right.assign(keys.size(), -1.0f);
  for (std::size_t k = 0; k < keys.size(); ++k)
    if (depth[k] > 0) u_right[k] = static_cast<float>(keys[k].pt.x - sensor->bf / depth[k]);
  points.assign(keys.size(), nullptr);
  outlier.assign(keys.size(), 0);
  grid.build(keys, *sensor);
}

void FeatureGrid::build(const std::vector<cv::KeyPoint>& keys, const SensorModel& sensor) {
  sensor_ = &sensor;
  cells_.assign(kCols * kRows, {});
  const double cw = (sensor.max_x - sensor.min_x) / kCols, ch = (sensor.max_y - sensor.min_y) / kRows;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const int c = static_cast<int>(std::floor((keys[i].pt.x - sensor.min_x) / cw));
    const int r = static_cast<int>(std::floor((keys[i].pt.y - sensor.min_y) / ch));
    if (c < 0 || r < 0 || c >= kCols || r >= kRows) continue;
    cells_[r * kCols + c].push_back(i);
  }
}

std::vector<std::size_t> FeatureGrid::query(const std::vector<cv::KeyPoint>& keys, double x, double y, double r,
                                            int min_level, int max_level) const {
  std::vector<std::size_t> out;
  const SensorModel& s = *sensor_;
  const double cw = (s.max_x - s.min_x) / kCols, ch = (s.max_y - s.min_y) / kRows;
  const int c0 = std::max(0, static_cast<int>(std::floor((x - r - s.min_x) / cw)));
  const int c1 = std::min(kCols - 1, static_cast<int>(std::floor((x + r - s.min_x) / cw)));
  const int r0 = std::max(0, static_cast<int>(std::floor((y - r - s.min_y) / ch)));
  const int r1 = std::min(kRows - 1, static_cast<int>(std::floor((y + r - s.min_y) / ch)));
  for (int row = r0; row <= r1; ++row)
    for (int col = c0; col <= c1; ++col)
      for (std::size_t i : cells_[row * kCols + col]) {
        const cv::KeyPoint& kp = keys[i];
        if (min_level >= 0 && kp.octave < min_level) continue;
        if (max_level >= 0 && kp.octave > max_level) continue;
        const double dx = kp.pt.x - x, dy = kp.pt.y - y;
        if (dx * dx + dy * dy < r * r) out.push_back(i);
      }
  return out;
}

void Frame::setLines(std::vector<LineFeature> l) {
  lines = std::move(l);
  line_matches.assign(lines.size(), nullptr);
  line_outlier.assign(lines.size(), 0);
}

Eigen::Vector3d Frame::unprojectCamera(std::size_t i) const {
  return sensor->camera.backProject(keys[i].pt.x, keys[i].pt.y, depth[i]);
}

}  // namespace ilslam
