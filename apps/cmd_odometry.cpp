// `ilslam odometry --dataset DIR --out FILE`: OpenCV's frame-to-frame RGB-D odometry (cv::rgbd), the floor that
// the SLAM system must beat; writes a TUM trajectory.
#include <chrono>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>

#include "commands.hpp"
#include "eval/ate.hpp"
#include "io/trajectory_io.hpp"
#include "io/tum_dataset.hpp"
#include "run_pipeline.hpp"

namespace ilslam::cli {

void addOdometryCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("odometry", "OpenCV RGB-D odometry (cv::rgbd) frame to frame: the baseline");
  struct Args {
    RunOptions run;
    std::string out, method = "rgbd";
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--dataset", a->run.dataset, "sequence folder")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a->out, "trajectory file to write (TUM format)")->required();
  cmd->add_option("--method", a->method, "rgbd (photometric, cv::rgbd::RgbdOdometry), icp or rgbdicp")
      ->capture_default_str()
      ->check(CLI::IsMember({"rgbd", "icp", "rgbdicp"}));
  cmd->add_option("--camera", a->run.camera, "auto, fr1, fr2 or fr3")->capture_default_str();
  cmd->callback([a] {
    const SystemSettings settings = settingsFor(a->run);
    const PinholeCamera& cam = settings.camera;
    DatasetOptions dopt;
    dopt.depth_factor = cam.depth_factor;
    const auto ds = TumDataset::open(a->run.dataset, dopt);
    cv::Ptr<cv::rgbd::Odometry> odo;
    if (a->method == "icp") odo = cv::rgbd::ICPOdometry::create(cam.cameraMatrix());
    else if (a->method == "rgbdicp") odo = cv::rgbd::RgbdICPOdometry::create(cam.cameraMatrix());
    else odo = cv::rgbd::RgbdOdometry::create(cam.cameraMatrix());
    Trajectory est;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    cv::Mat prev_gray, prev_depth;
    int failures = 0;
    const auto t0 = std::chrono::steady_clock::now();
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
          T = T * Eigen::Isometry3d(M).inverse();  // Rt maps previous-frame points into the current frame
        } else {
          ++failures;  // keep the last pose: the frame counts as tracked at a stale pose
        }
      }
      est.push_back(StampedPose::fromIsometry(f.timestamp, T));
      prev_gray = gray;
      prev_depth = f.depth;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    writeTrajectory(a->out, est, "cv::rgbd " + a->method + " odometry, frame to frame");
    std::printf("%zu poses, %d failed frames, %.1f ms per frame\n", est.size(), failures, 1000 * wall / est.size());
    if (auto gt = ds.groundTruth()) {
      const AteResult r = computeAte(readTrajectory(*gt), est);
      std::printf("ATE RMSE %.4f m\n", r.stats.rmse);
    }
  });
}

}  // namespace ilslam::cli
