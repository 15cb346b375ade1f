// `ilslam odometry --dataset DIR --out FILE`: OpenCV's frame-to-frame RGB-D odometry (cv::rgbd), the floor that
// the SLAM system must beat; writes a TUM trajectory.
#include <chrono>

#include "commands.hpp"
#include "eval/ate.hpp"
#ifdef ILSLAM_HAVE_OPENCV_RGBD
#include "eval/odometry_baseline.hpp"
#endif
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
  cmd->add_option("--camera", a->run.camera, "auto, fr1, fr2, fr3 or bonn")->capture_default_str();
  cmd->callback([a] {
#ifndef ILSLAM_HAVE_OPENCV_RGBD
    throw std::runtime_error("odometry needs OpenCV contrib's rgbd module: this build has none");
#else
    const SystemSettings settings = settingsFor(a->run);
    DatasetOptions dopt;
    dopt.depth_factor = settings.camera.depth_factor;
    const auto ds = TumDataset::open(a->run.dataset, dopt);
    int failures = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const Trajectory est = runOdometryBaseline(ds, settings.camera, a->method, &failures);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    writeTrajectory(a->out, est, "cv::rgbd " + a->method + " odometry, frame to frame");
    std::printf("%zu poses, %d failed frames (kept at the previous pose), %.1f ms per frame\n", est.size(), failures,
                1000 * wall / std::max<std::size_t>(1, est.size()));
    if (auto gt = ds.groundTruth()) {
      const AteResult r = computeAte(readTrajectory(*gt), est);
      std::printf("ATE RMSE %.4f m\n", r.stats.rmse);
    }
#endif
  });
}

}  // namespace ilslam::cli
