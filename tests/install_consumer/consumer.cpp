// Tracks a camera sliding sideways over a textured wall 2 m away through the installed library's public API only.
// Exit status 0 when every frame is tracked and the last pose has moved the way the camera did.
#include <cmath>
#include <cstdio>
#include <ilslam/system.hpp>
#include <opencv2/core.hpp>

int main() {
  ilslam::SystemSettings settings;  // fr3 camera, 640 x 480, no detector, no vocabulary
  settings.deterministic = true;
  settings.dynamic.enabled = false;  // nothing moves (with removal the map would wait for a second, checked frame)
  const ilslam::PinholeCamera& cam = settings.camera;
  // A wall of 3 x 3 pixel noise blocks, wider than the image, seen at 2 m; the camera moves 1 cm right per frame.
  // (Made with OpenCV's core module alone: the package promises no more.)
  cv::Mat wall(cam.height + 40, cam.width + 200, CV_8U);
  cv::RNG rng(7);
  for (int y = 0; y < wall.rows; ++y)
    for (int x = 0; x < wall.cols; ++x)
      wall.at<uchar>(y, x) =
          (y % 3 == 0 && x % 3 == 0) ? static_cast<uchar>(rng.uniform(0, 256)) : wall.at<uchar>(y - y % 3, x - x % 3);
  const double depth_m = 2.0, step_m = 0.01;
  const cv::Mat depth(cam.height, cam.width, CV_32F, cv::Scalar(depth_m));
  ilslam::System system(settings);
  int tracked = 0;
  const int frames = 8;
  for (int k = 0; k < frames; ++k) {
    const int shift = static_cast<int>(std::lround(k * step_m * cam.fx / depth_m));  // pixels
    cv::Mat gray = wall(cv::Rect(20 + shift, 20, cam.width, cam.height)), bgr;
    cv::merge(std::vector<cv::Mat>{gray, gray, gray}, bgr);
    const ilslam::TrackOutput out = system.track(bgr, depth, 100.0 + k / 30.0);
    tracked += out.state == ilslam::TrackingState::Ok;
  }
  system.shutdown();
  const ilslam::Trajectory trajectory = system.cameraTrajectory();
  const double moved = trajectory.empty() ? 0 : trajectory.back().translation.x() - trajectory.front().translation.x();
  std::printf("tracked %d of %d frames, moved %.4f m (camera: %.4f m)\n", tracked, frames, moved,
              (frames - 1) * step_m);
  const bool ok = tracked == frames && static_cast<int>(trajectory.size()) == frames &&
                  std::abs(moved - (frames - 1) * step_m) < 0.02;
  return ok ? 0 : 1;
}
