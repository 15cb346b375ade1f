#include "eval/odometry_baseline.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>
#include <stdexcept>

namespace ilslam {

Trajectory runOdometryBaseline(const TumDataset& ds, const PinholeCamera& cam, const std::string& method,
                               int* failures) {
  cv::Ptr<cv::rgbd::Odometry> odo;
  if (method == "icp") odo = cv::rgbd::ICPOdometry::create(cam.cameraMatrix());
  else if (method == "rgbdicp") odo = cv::rgbd::RgbdICPOdometry::create(cam.cameraMatrix());
  else if (method == "rgbd") odo = cv::rgbd::RgbdOdometry::create(cam.cameraMatrix());
  else throw std::invalid_argument("unknown odometry method '" + method + "' (expected rgbd, icp or rgbdicp)");
  Trajectory est;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  cv::Mat prev_gray, prev_depth;
  int failed = 0;
  for (std::size_t k = 0; k < ds.size(); ++k) {
    RgbdFrame f;
    try {
      f = ds.load(k);
    } catch (const InputError&) {
      continue;
    }
    cv::Mat gray;
    cv::cvtColor(f.rgb, gray, cv::COLOR_BGR2GRAY);
    if (!prev_gray.empty()) {
      cv::Mat Rt;
      if (odo->compute(prev_gray, prev_depth, cv::Mat(), gray, f.depth, cv::Mat(), Rt)) {
        Eigen::Matrix4d M;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) M(r, c) = Rt.at<double>(r, c);
        T = T * Eigen::Isometry3d(M).inverse();  // Rt maps the previous frame's points into the current frame
      } else {
        ++failed;
      }
    }
    est.push_back(StampedPose::fromIsometry(f.timestamp, T));
    prev_gray = gray;
    prev_depth = f.depth;
  }
  if (failures) *failures = failed;
  return est;
}

}  // namespace ilslam
