// The synthetic sequence generator: layout, determinism, realism of geometry, masks and sensor noise.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "eval/ate.hpp"
#ifdef ILSLAM_HAVE_OPENCV_RGBD
#include "eval/odometry_baseline.hpp"
#endif
#include "helpers/temp_dir.hpp"
#include "io/text_table.hpp"
#include "io/trajectory_io.hpp"
#include "io/tum_dataset.hpp"
#include "sim/camera_motion.hpp"
#include "sim/scene.hpp"
#include "sim/sensor.hpp"
#include "sim/sequence.hpp"

using namespace ilslam;
using namespace ilslam::sim;
namespace fs = std::filesystem;

namespace {

SimOptions shortOptions(const std::string& preset, double seconds) {
  SimOptions o;
  applyPreset(preset, o);
  o.seconds = seconds;
  const auto shared = test::sharedDir();
  if (!shared.empty()) {
    o.person_images = shared / "images";
    o.seg_model = shared / "models" / "yolov8n-seg_deq_fp32_640.onnx";
  }
  return o;
}

// Pose of the camera at a stamp, from the ground truth written with the sequence.
Eigen::Isometry3d gtPose(const Trajectory& gt, double t) { return interpolate(gt, t); }

}  // namespace

TEST(Sim, WritesExactTumLayout) {
  test::TempDir dir;
  const SimResult r = renderSequence(shortOptions("walking_xyz", 0.5), dir.path());
  EXPECT_GE(r.rgb_frames, 13u);
  for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt", "associations.txt", "detections.txt", "meta.json"})
    EXPECT_TRUE(fs::exists(dir.path() / f)) << f;
  // The project's own TUM reader opens it, with no warnings, and every frame loads.
  const auto ds = TumDataset::open(dir.path());
  EXPECT_GE(ds.size(), r.rgb_frames - 2);
  const auto f = ds.load(ds.size() / 2);
  EXPECT_EQ(f.rgb.size(), cv::Size(640, 480));
  EXPECT_GT(cv::countNonZero(f.depth > 0), 640 * 480 / 2);
  const std::string rgb = test::readFile(dir.path() / "rgb.txt");
  EXPECT_EQ(rgb.rfind("# color images\n# file: '", 0), 0u);
  EXPECT_NE(rgb.find("\n# timestamp filename\n"), std::string::npos);
  // Ground truth at 100 Hz spanning all frames.
  const Trajectory gt = readTrajectory(dir.path() / "groundtruth.txt");
  EXPECT_LE(gt.front().timestamp, ds.record(0).rgb_stamp);
  EXPECT_GE(gt.back().timestamp, ds.record(ds.size() - 1).rgb_stamp);
  EXPECT_NEAR(gt[1].timestamp - gt[0].timestamp, 0.01, 1e-6);
  // Depth is a 16-bit PNG in TUM units.
  const cv::Mat raw = cv::imread((dir.path() / ds.record(0).depth).string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(raw.type(), CV_16UC1);
}

TEST(Sim, IsDeterministicWhateverTheThreadCount) {
  test::TempDir a, b;
  SimOptions o = shortOptions("walking_rpy", 0.35);
  o.threads = 1;
  renderSequence(o, a.path());
  o.threads = 2;
  renderSequence(o, b.path());
  const std::size_t files = test::expectSameFiles(a.path(), b.path());
  EXPECT_GT(files, 30u);
  // A different seed changes the sequence.
  test::TempDir c;
  o.seed = 2;
  renderSequence(o, c.path());
  EXPECT_NE(test::readFile(a.path() / "groundtruth.txt"), test::readFile(c.path() / "groundtruth.txt"));
}

TEST(Sim, StaticPixelsWarpIntoNeighboursWithSmallPhotometricError) {
  // Frame j warped into frame i with true depth and poses: static surfaces must agree (near exactly without
  // sensor effects; within the noise with them).
  for (bool noisy : {false, true}) {
    test::TempDir dir;
    SimOptions o = shortOptions("walking_xyz", 0.6);
    o.depth_offset_s = 0;  // depth taken with the rgb image, so that it is its exact depth map
    o.clock_jitter_s = 0;
    o.frame_drop_prob = 0;
    o.depth_sensor.enabled = false;
    o.rgb_sensor.enabled = noisy;
    o.person_images.clear();
    renderSequence(o, dir.path());
    const auto ds = TumDataset::open(dir.path());
    const Trajectory gt = readTrajectory(dir.path() / "groundtruth.txt");
    const PinholeCamera cam = tumCameraPreset("fr3");
    const std::size_t i = 5, j = 9;
    const RgbdFrame fi = ds.load(i), fj = ds.load(j);
    const cv::Mat mi = cv::imread((dir.path() / "masks" / ds.record(i).rgb.filename()).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat mj = cv::imread((dir.path() / "masks" / ds.record(j).rgb.filename()).string(), cv::IMREAD_UNCHANGED);
    const Eigen::Isometry3d T_ji = gtPose(gt, fj.timestamp).inverse() * gtPose(gt, fi.timestamp);
    cv::Mat gi, gj;
    cv::cvtColor(fi.rgb, gi, cv::COLOR_BGR2GRAY);
    cv::cvtColor(fj.rgb, gj, cv::COLOR_BGR2GRAY);
    auto warpError = [&](const Eigen::Isometry3d& T, int& n) {
      double sum = 0;
      n = 0;
      for (int y = 20; y < 460; y += 2)
        for (int x = 20; x < 620; x += 2) {
          const float z = fi.depth.at<float>(y, x);
          if (z <= 0 || mi.at<uint8_t>(y, x) != 0) continue;
          const Eigen::Vector3d p = T * cam.backProject(x, y, z);
          const Eigen::Vector2d uv = cam.project(p);
          const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
          if (u < 1 || v < 1 || u > 638 || v > 478 || mj.at<uint8_t>(v, u) != 0) continue;
          if (std::abs(fj.depth.at<float>(v, u) - p.z()) > 0.02 * p.z()) continue;  // occluded in j
          cv::Mat patch;
          cv::getRectSubPix(gj, {1, 1}, cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y())), patch,
                            CV_32F);
          sum += std::abs(patch.at<float>(0, 0) - gi.at<uint8_t>(y, x));
          ++n;
        }
      return sum / std::max(n, 1);
    };
    int n = 0, n_off = 0;
    const double mean_abs = warpError(T_ji, n);
    // The same with the pose off by 0.1 degree (about 1 pixel): the error must be clearly larger, so the small
    // error above is geometric agreement and not merely smooth images.
    Eigen::Isometry3d off = T_ji;
    off.linear() = Eigen::AngleAxisd(0.1 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix() * off.linear();
    const double mean_abs_off = warpError(off, n_off);
    std::printf(
        "warp photometric error %s sensor effects: %.3f grey levels over %d pixels (%.3f with the pose off "
        "by 0.1 deg)\n",
        noisy ? "with" : "without", mean_abs, n, mean_abs_off);
    ASSERT_GT(n, 10000);
    // Without sensor effects what remains is resampling: bilinear interpolation of the 8-bit image at sub-pixel
    // positions and texture filtering at another distance.
    EXPECT_LT(mean_abs, noisy ? 5.0 : 2.5);
    EXPECT_GT(mean_abs_off, 1.5 * mean_abs);
  }
}

TEST(Sim, MasksAndOracleBoxesAgree) {
  test::TempDir dir;
  renderSequence(shortOptions("walking_static", 0.5), dir.path());
  std::map<std::string, std::vector<cv::Rect>> boxes;
  for (const auto& row : readTextTable(dir.path() / "detections.txt")) {
    ASSERT_EQ(row.fields.size(), 7u);
    EXPECT_EQ(row.fields[1], "person");
    EXPECT_EQ(row.fields[2], "1.0");
    const int x1 = std::stoi(row.fields[3]), y1 = std::stoi(row.fields[4]), x2 = std::stoi(row.fields[5]),
              y2 = std::stoi(row.fields[6]);
    EXPECT_TRUE(x1 >= 0 && y1 >= 0 && x2 <= 640 && y2 <= 480 && x1 < x2 && y1 < y2);
    boxes[row.fields[0]].push_back(cv::Rect(cv::Point(x1, y1), cv::Point(x2, y2)));
  }
  const auto ds = TumDataset::open(dir.path());
  std::size_t with_people = 0;
  for (std::size_t k = 0; k < ds.size(); ++k) {
    const auto name = ds.record(k).rgb.filename();
    const cv::Mat mask = cv::imread((dir.path() / "masks" / name).string(), cv::IMREAD_UNCHANGED);
    std::vector<cv::Rect> expected;
    for (int id = 1; id <= 8; ++id) {
      const cv::Mat m = mask == id;
      if (cv::countNonZero(m) >= 20) expected.push_back(cv::boundingRect(m));
    }
    const std::string stamp = name.stem().string();
    EXPECT_EQ(boxes[stamp], expected) << stamp;
    with_people += !expected.empty();
  }
  EXPECT_GT(with_people, 0u);
}

TEST(Sim, DepthNoiseFollowsTheSensorModel) {
  DepthSensorOptions o;
  o.quantise = false;
  o.dropout_prob = 0;
  for (double z : {1.0, 2.0, 3.5}) {
    const cv::Mat plane(240, 320, CV_32F, cv::Scalar(z));
    const cv::Mat raw = depthSensor(plane, o, 5000.0, 11);
    cv::Mat metres;
    raw.convertTo(metres, CV_64F, 1.0 / 5000.0);
    cv::Scalar mean, stddev;
    cv::meanStdDev(metres, mean, stddev, raw > 0);
    const double expected = depthNoiseSigma(z, o);
    EXPECT_NEAR(stddev[0], expected, 0.05 * expected + 1e-4) << "z = " << z;  // PNG units add 0.06 mm
    EXPECT_NEAR(mean[0], z, 3 * expected / std::sqrt(240.0 * 320.0) + 2e-4);
  }
  EXPECT_NEAR(depthNoiseSigma(2.0, o), 0.006, 0.0005);  // about 6 mm at 2 m, as a Kinect v1
  // Quantisation: disparities lie on the 1/8-pixel grid.
  o.quantise = true;
  o.disparity_sigma_px = 0;
  const cv::Mat q = depthSensor(cv::Mat(4, 4, CV_32F, cv::Scalar(2.0)), o, 5000.0, 1);
  const double fb = o.ir_focal_px * o.baseline_m, d = fb / (q.at<uint16_t>(0, 0) / 5000.0);
  EXPECT_NEAR(d * 8, std::round(d * 8), 0.01);
  // Range limits and holes at depth discontinuities.
  cv::Mat scene(100, 100, CV_32F, cv::Scalar(2.0));
  scene(cv::Rect(0, 0, 50, 100)).setTo(1.0);
  scene.at<float>(5, 5) = 0.3f;
  scene.at<float>(5, 80) = 6.0f;
  o.disparity_sigma_px = 0.065;
  const cv::Mat out = depthSensor(scene, o, 5000.0, 3);
  EXPECT_EQ(out.at<uint16_t>(5, 5), 0);
  EXPECT_EQ(out.at<uint16_t>(5, 80), 0);
  int holes_at_edge = 0;
  for (int y = 0; y < 100; ++y) holes_at_edge += (out.at<uint16_t>(y, 49) == 0) + (out.at<uint16_t>(y, 50) == 0);
  EXPECT_NEAR(holes_at_edge / 200.0, o.edge_hole_prob, 0.15);
  EXPECT_EQ(out.at<uint16_t>(30, 20) > 0, true);
  // Switched off: the exact depth.
  DepthSensorOptions off;
  off.enabled = false;
  EXPECT_EQ(depthSensor(cv::Mat(2, 2, CV_32F, cv::Scalar(1.2345)), off, 5000.0, 1).at<uint16_t>(0, 0), 6173);
}

TEST(Sim, FollowsARealTumTrajectoryRigidlyMoved) {
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  test::TempDir dir;
  SimOptions o = shortOptions("static_xyz", 0.5);
  o.trajectory = shared / "tum_reference/rgbd_dataset_freiburg3_walking_xyz/groundtruth.txt";
  o.clock = shared / "tum_reference/associations/fr3_walking_xyz.txt";
  renderSequence(o, dir.path());
  const Trajectory src = readTrajectory(o.trajectory);
  const Trajectory gt = readTrajectory(dir.path() / "groundtruth.txt");
  const auto ds = TumDataset::open(dir.path());
  // Real clocks: the rgb stamps are those of the associations file that lie within the trajectory (which starts
  // at 1341846313.6378, after the first frame of the recording).
  EXPECT_NEAR(ds.record(0).rgb_stamp, 1341846313.654184, 1e-6);
  EXPECT_NEAR(ds.record(1).rgb_stamp, 1341846313.686156, 1e-6);
  // Rigidly moved: every relative motion between ground-truth samples is the source's.
  ASSERT_GT(gt.size(), 40u);
  const StampedPose &a = gt[3], &b = gt[40];
  const Eigen::Isometry3d rel_src = interpolate(src, a.timestamp).inverse() * interpolate(src, b.timestamp);
  const Eigen::Isometry3d rel_sim = a.isometry().inverse() * b.isometry();
  EXPECT_GT(rel_src.translation().norm(), 0.01);  // the camera did move
  EXPECT_LT((rel_src.translation() - rel_sim.translation()).norm(), 1e-6);
  EXPECT_LT(Eigen::AngleAxisd(rel_src.linear().transpose() * rel_sim.linear()).angle(), 1e-6);
  // ... and the start is the preset's start pose.
  const Scene scene = makeScene("office", 1);
  EXPECT_LT((interpolate(gt, ds.record(0).rgb_stamp).translation() - scene.camera_position).norm(), 0.02);
}

TEST(Sim, BadArgumentsAreClearErrors) {
  SimOptions o;
  EXPECT_THROW(applyPreset("walking_sideways", o), std::invalid_argument);
  test::TempDir dir;
  auto expectInvalid = [&](SimOptions bad, const std::string& needle) {
    try {
      renderSequence(bad, dir.path() / "x");
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  SimOptions s = shortOptions("static_xyz", 0.1);
  s.scene = "garden";
  expectInvalid(s, "unknown scene 'garden'");
  s = shortOptions("static_xyz", 0.1);
  s.motion = "spin";
  expectInvalid(s, "unknown camera motion 'spin'");
  s = shortOptions("walking_xyz", 0.1);
  s.actors.behaviour = "dancing";
  expectInvalid(s, "unknown actor behaviour 'dancing'");
  s = shortOptions("static_xyz", -1);
  expectInvalid(s, "seconds must be positive");
  s = shortOptions("static_xyz", 0.1);
  s.trajectory = dir.write("bad_traj.txt", "1 2 3\n");
  expectInvalid(s, "bad_traj.txt:1: expected 8 values");
}

TEST(Sim, RgbdOdometryDriftsLittleOnStaticScenesAndMoreWithWalkers) {
  // OpenCV's frame-to-frame RGB-D odometry as a realism check of the data: the static room must be easy; people
  // walking close to the camera must disturb it. The walker that does is the photo billboard, which needs the
  // person photos of ../shared; the box figure alone barely moves the odometry.
#ifndef ILSLAM_HAVE_OPENCV_RGBD
  GTEST_SKIP() << "built without OpenCV contrib's rgbd module (the odometry baseline)";
#else
  if (test::sharedDir().empty()) GTEST_SKIP() << "../shared not found (person photos for the billboard walker)";
  auto odometryAte = [](const std::string& preset, std::uint64_t seed) {
    test::TempDir dir;
    SimOptions o = shortOptions(preset, 2.0);
    o.seed = seed;
    renderSequence(o, dir.path());
    // RgbdICPOdometry (photometric + ICP): OpenCV's plain photometric RgbdOdometry drifts 10 mm in 2 s even on
    // exact renders of a still camera, the ICP variants 1.6-1.8 mm (docs/sim.md).
    const Trajectory est = runOdometryBaseline(TumDataset::open(dir.path()), tumCameraPreset("fr3"), "rgbdicp");
    return computeAte(readTrajectory(dir.path() / "groundtruth.txt"), est).stats.rmse;
  };
  const double still = odometryAte("static_static", 1), walking = odometryAte("walking_static", 1);
  std::printf("rgbd odometry ATE: static %.4f m, walking %.4f m\n", still, walking);
  EXPECT_LT(still, 0.015);
  EXPECT_GT(walking, 3.0 * still);
#endif
}
