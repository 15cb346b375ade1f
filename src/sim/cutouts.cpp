#include "sim/cutouts.hpp"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dynamic/yolo_v8.hpp"

namespace ilslam::sim {

std::vector<PersonCutout> findPersonCutouts(const std::filesystem::path& images_dir,
                                            const std::filesystem::path& seg_model, int min_height,
                                            std::size_t max_count) {
  YoloSettings settings;
  settings.model = seg_model;
  settings.confidence = 0.5f;
  settings.classes = {0};
  YoloV8Detector detector(settings);

  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(images_dir, ec)) {
    const auto ext = e.path().extension().string();
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());

  std::vector<PersonCutout> cutouts;
  for (const auto& f : files) {
    const cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
    if (img.empty()) continue;
    for (const auto& d : detector.detect(img)) {
      if (d.mask.empty() || d.box.height < min_height) continue;
      if (d.box.y < 2 || d.box.br().y > img.rows - 2) continue;  // feet or head cut off
      const cv::Rect r = cv::Rect(d.box) & cv::Rect(0, 0, img.cols, img.rows);
      cv::Mat alpha = d.mask(r).clone();
      if (cv::countNonZero(alpha) < 0.25 * r.area()) continue;
      cv::erode(alpha, alpha, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));  // no background fringe
      cutouts.push_back({img(r).clone(), alpha, f.filename().string()});
      if (cutouts.size() >= max_count) return cutouts;
    }
  }
  return cutouts;
}

}  // namespace ilslam::sim
