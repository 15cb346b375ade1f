#include "frame_picture.hpp"

#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "dynamic/dynamic_filter.hpp"

namespace ilslam::cli {

cv::Mat drawFramePicture(const cv::Mat& bgr, const TrackOutput& out, double threshold) {
  cv::Mat img = bgr.clone();
  const cv::Scalar green(60, 200, 60), red(40, 40, 230), orange(0, 150, 255), blue(230, 120, 30), cyan(220, 220, 0);
  for (const auto& d : out.detections)  // detector boxes yellow, moving regions found by geometry magenta
    cv::rectangle(img, cv::Rect(d.box),
                  d.class_name == kMovingClass ? cv::Scalar(255, 0, 255) : cv::Scalar(0, 255, 255), 2);
  for (const auto& d : out.moving_regions) cv::rectangle(img, cv::Rect(d.box), cv::Scalar(255, 0, 255), 2);
  for (std::size_t i = 0; i < out.line_segments.size(); ++i) {
    const LineFate s = out.line_status[i];
    const cv::Scalar c = s == LineFate::InRegion    ? red
                         : s == LineFate::Geometric ? orange
                         : s == LineFate::Matched   ? cyan
                                                    : blue;
    cv::line(img, out.line_segments[i].first, out.line_segments[i].second, c, 2, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < out.raw_points.size(); ++i) {
    const KeypointFate r = out.removal[i];
    cv::circle(img, out.raw_points[i], 2,
               r == KeypointFate::Kept       ? green
               : r == KeypointFate::InRegion ? red
                                             : orange,
               -1, cv::LINE_AA);
  }
  const bool point_line = out.mode == FeatureMode::PointLine;
  const std::string text = fmt::format("Q = {:.2f} (th {:.2f})  {}", out.quality.score, threshold,
                                       point_line ? "point-line: bad features" : "point: good features");
  cv::rectangle(img, cv::Rect(0, 0, img.cols, 26), cv::Scalar(0, 0, 0), -1);
  cv::putText(img, text, cv::Point(8, 19), cv::FONT_HERSHEY_SIMPLEX, 0.6, point_line ? red : green, 2, cv::LINE_AA);
  return img;
}

void saveFramePicture(const std::filesystem::path& file, const cv::Mat& bgr, const TrackOutput& out, double threshold) {
  if (!cv::imwrite(file.string(), drawFramePicture(bgr, out, threshold)))
    throw std::runtime_error(file.string() + ": cannot write the frame picture");
}

}  // namespace ilslam::cli
