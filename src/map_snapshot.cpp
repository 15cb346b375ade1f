// SystemImpl::mapSnapshot and the keypoint colours it shows: kept apart from system.cpp, which is about tracking.
#include <algorithm>

#include "map/keypoint_colours.hpp"
#include "system_impl.hpp"

namespace ilslam {

std::vector<cv::Vec3b> keypointColours(const std::vector<cv::KeyPoint>& raw, const std::vector<char>& keep,
                                       const cv::Mat& image) {
  std::vector<cv::Vec3b> colours;
  if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1)) return colours;
  colours.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (!keep[i]) continue;
    const int x = std::clamp(cvRound(raw[i].pt.x), 0, image.cols - 1),
              y = std::clamp(cvRound(raw[i].pt.y), 0, image.rows - 1);
    if (image.channels() == 3) {
      colours.push_back(image.at<cv::Vec3b>(y, x));
    } else {
      const uchar g = image.at<uchar>(y, x);
      colours.emplace_back(g, g, g);
    }
  }
  return colours;
}

MapSnapshot SystemImpl::mapSnapshot() const {
  // Poses and positions are read under the optimisers' lock, so no half-written bundle adjustment shows.
  std::lock_guard<std::mutex> lock(map_->updateMutex());
  MapSnapshot s;
  s.camera = settings_.camera;
  for (const auto& p : map_->mapPoints()) {
    MapSnapshot::Point q;
    q.id = p->id;
    q.position = p->position();
    q.bgr = p->colour();
    q.observations = p->observationCount();
    s.points.push_back(q);
  }
  for (const auto& l : map_->mapLines()) s.lines.push_back({l->id, l->start(), l->end()});
  for (const auto& kf : map_->keyFrames()) {
    MapSnapshot::KeyFrame k;
    k.id = kf->id;
    k.timestamp = kf->timestamp;
    k.T_wc = kf->poseInverse();
    k.bgr = kf->images.bgr;
    k.depth = kf->images.depth;
    k.mask = kf->images.mask;
    k.image_step = kf->images.step;
    s.keyframes.push_back(k);
  }
  return s;
}

}  // namespace ilslam
