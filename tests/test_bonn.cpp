// The Bonn RGB-D Dynamic Dataset: its camera preset, the choice of it by folder name, the warning when no camera
// is known, and its ground truth (motion-capture marker poses) turned into camera poses, in the library, in
// `ilslam eval` and in `ilslam run`.
#include <gtest/gtest.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>

#include "eval/bonn_groundtruth.hpp"
#include "helpers/temp_dir.hpp"
#include "ilslam/camera.hpp"
#include "ilslam/system.hpp"
#include "io/trajectory_io.hpp"
#include "report/report_data.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

std::string program() { return std::string(ILSLAM_CLI); }

// Every message logged through spdlog's default logger while it lives, with its level.
class LogCapture {
 public:
  struct Message {
    spdlog::level::level_enum level;
    std::string text;
  };
  LogCapture() : sink_(std::make_shared<Sink>()), previous_(spdlog::default_logger()) {
    auto logger = std::make_shared<spdlog::logger>("capture", sink_);
    logger->set_level(spdlog::level::trace);
    spdlog::set_default_logger(logger);
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  std::vector<Message> messages() const {
    std::lock_guard<std::mutex> lock(sink_->mutex_);
    return sink_->messages;
  }

 private:
  struct Sink : spdlog::sinks::base_sink<std::mutex> {
    std::vector<Message> messages;
    void sink_it_(const spdlog::details::log_msg& m) override {
      messages.push_back({m.level, std::string(m.payload.data(), m.payload.size())});
    }
    void flush_() override {}
    using spdlog::sinks::base_sink<std::mutex>::mutex_;
  };
  std::shared_ptr<Sink> sink_;
  std::shared_ptr<spdlog::logger> previous_;
};

// T_ros written out here from the dataset's page, independently of the library's constant.
Eigen::Isometry3d tRos() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  return T;
}

Eigen::Isometry3d rigid(const Eigen::Vector3d& axis_angle, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (axis_angle.norm() > 0)
    T.linear() = Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

// A camera trajectory with real rotation (tens of degrees about every axis) and translation, 30 Hz.
Trajectory syntheticCameraTrajectory(std::size_t n = 300) {
  Trajectory c;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = 0.1 * static_cast<double>(i);
    const Eigen::Isometry3d T =
        rigid({0.5 * std::sin(0.7 * s), 0.4 * std::cos(0.3 * s) - 0.2, 0.6 * std::sin(0.2 * s + 1)},
              {1.5 * std::sin(0.25 * s), 0.8 * std::cos(0.4 * s), 1.2 + 0.3 * std::sin(0.9 * s)});
    c.push_back(StampedPose::fromIsometry(1548266469.0 + i / 30.0, T));
  }
  return c;
}

// Marker poses of a camera trajectory, from the dataset's formula T_cam = T_ros^-1 T_gt T_ros T_m solved for T_gt:
// T_gt = T_ros T_cam T_m^-1 T_ros^-1.
Trajectory markerPoses(const Trajectory& camera, const Eigen::Isometry3d& camera_in_marker) {
  Trajectory g;
  for (const auto& p : camera)
    g.push_back(
        StampedPose::fromIsometry(p.timestamp, tRos() * p.isometry() * camera_in_marker.inverse() * tRos().inverse()));
  return g;
}

void expectSamePoses(const Trajectory& a, const Trajectory& b, double tolerance) {
  ASSERT_EQ(a.size(), b.size());
  double worst_t = 0, worst_r = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].timestamp, b[i].timestamp);
    worst_t = std::max(worst_t, (a[i].translation - b[i].translation).norm());
    worst_r = std::max(worst_r, a[i].rotation.angularDistance(b[i].rotation));
  }
  EXPECT_LT(worst_t, tolerance) << "translation, m";
  EXPECT_LT(worst_r, tolerance) << "rotation, rad";
}

double jsonNumber(const std::string& text, const char* key) {
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.contains(key)) return NAN;
  return j[key].get<double>();
}

}  // namespace

TEST(BonnGroundTruth, RecoversASyntheticCameraTrajectoryFromMarkerPoses) {
  const Trajectory camera = syntheticCameraTrajectory();
  // A marker-to-camera transform of our own (large, so that a conversion ignoring it cannot pass) and Bonn's.
  for (const Eigen::Isometry3d& camera_in_marker :
       {rigid({0.3, -1.2, 0.7}, {0.12, -0.05, 0.31}), bonnCameraInMarker()}) {
    const Trajectory markers = markerPoses(camera, camera_in_marker);
    expectSamePoses(bonnGroundTruthToCamera(markers, camera_in_marker), camera, 1e-9);
  }
}

TEST(BonnGroundTruth, FollowsThePublishedFormulaOnFixedPoses) {
  // T_gt = I: the camera pose is T_m itself, at the published lever arm.
  const Eigen::Isometry3d at_origin = bonnMarkerPoseToCamera(Eigen::Isometry3d::Identity());
  EXPECT_LT((at_origin.translation() - Eigen::Vector3d(0.0113, -0.0098, 0.0111)).norm(), 1e-12);
  // T_gt = a translation (1, 2, 3): T_ros^-1 moves it to (-1, 3, 2), then the lever arm is added.
  const Eigen::Isometry3d moved = bonnMarkerPoseToCamera(rigid({0, 0, 0}, {1, 2, 3}));
  EXPECT_LT((moved.translation() - Eigen::Vector3d(-1 + 0.0113, 3 - 0.0098, 2 + 0.0111)).norm(), 1e-12)
      << moved.translation().transpose();
  // The orientation: R_ros^-1 R_gt R_ros R_m.
  const Eigen::Isometry3d turned = rigid({0, 0, M_PI / 2}, {0, 0, 0});
  const Eigen::Matrix3d expected =
      tRos().linear().transpose() * turned.linear() * tRos().linear() * bonnCameraInMarker().linear();
  EXPECT_LT((bonnMarkerPoseToCamera(turned).linear() - expected).norm(), 1e-12);
}

TEST(BonnGroundTruth, PublishedMarkerTransformIsMadeRigidKeepingItsTranslation) {
  const Eigen::Matrix4d published = bonnMatrix(kBonnTMarker);
  EXPECT_DOUBLE_EQ(published(0, 0), 1.0157);
  EXPECT_DOUBLE_EQ(published(2, 3), 0.0111);
  // The published 3x3 block is a rotation scaled by about 1.0593.
  const double scale = std::cbrt(published.topLeftCorner<3, 3>().determinant());
  EXPECT_NEAR(scale, 1.0593, 1e-3);
  const Eigen::Isometry3d T = bonnCameraInMarker();
  EXPECT_LT((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
  EXPECT_LT((T.linear() - published.topLeftCorner<3, 3>() / scale).norm(), 1e-3);
  EXPECT_EQ(T.translation(), Eigen::Vector3d(0.0113, -0.0098, 0.0111));
  // T_ros is the published permutation, a proper rotation and its own inverse.
  EXPECT_EQ(bonnTRos().matrix(), tRos().matrix());
  EXPECT_EQ((bonnTRos() * bonnTRos()).matrix(), Eigen::Matrix4d::Identity());
}

TEST(BonnCamera, PresetHasThePublishedIntrinsics) {
  const PinholeCamera c = tumCameraPreset("bonn");
  EXPECT_EQ(c.name, "bonn");
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_DOUBLE_EQ(c.fx, 542.822841);
  EXPECT_DOUBLE_EQ(c.fy, 542.576870);
  EXPECT_DOUBLE_EQ(c.cx, 315.593520);
  EXPECT_DOUBLE_EQ(c.cy, 237.756098);
  const std::array<double, 5> d{0.039903, -0.099343, -0.000730, -0.000144, 0.0};
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(c.distortion[k], d[k]) << k;
  EXPECT_DOUBLE_EQ(c.depth_factor, 5000.0);
  EXPECT_FALSE(c.rgb_order);
  EXPECT_EQ(tumCameraPreset("BONN").fx, c.fx);
  // The shipped copy of the preset.
  const PinholeCamera file = loadCameraSettings(fs::path(ILSLAM_SOURCE_DIR) / "config" / "camera_bonn.yaml");
  EXPECT_EQ(file.name, c.name);
  for (auto [a, b] : {std::pair{file.fx, c.fx},
                      {file.fy, c.fy},
                      {file.cx, c.cx},
                      {file.cy, c.cy},
                      {file.depth_factor, c.depth_factor}})
    EXPECT_DOUBLE_EQ(a, b);
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(file.distortion[k], c.distortion[k]) << k;
  try {
    tumCameraPreset("bonn2");
    ADD_FAILURE() << "no error for an unknown preset";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bonn"), std::string::npos) << e.what();
  }
}

TEST(BonnCamera, AutoChoosesBonnByFolderName) {
  EXPECT_EQ(cameraPresetForFolder("/data/rgbd_bonn_balloon"), "bonn");
  EXPECT_EQ(cameraPresetForFolder("/data/rgbd_bonn_person_tracking/"), "bonn");
  EXPECT_EQ(cameraPresetForFolder("/data/RGBD_BONN_CROWD2"), "bonn");
  EXPECT_EQ(cameraPresetForFolder("/data/rgbd_bonn_dataset/sequence_07"), "bonn");  // a parent names it
  EXPECT_EQ(cameraPresetForFolder("/data/rgbd_dataset_freiburg1_xyz"), "fr1");
  EXPECT_EQ(cameraPresetForFolder("/data/rgbd_dataset_freiburg3_walking_xyz"), "fr3");
  // The folder's own name before its parents'.
  EXPECT_EQ(cameraPresetForFolder("/data/rgbd_bonn_all/rgbd_dataset_freiburg2_desk"), "fr2");
  EXPECT_EQ(cameraPresetForFolder("/data/freiburg1_runs/rgbd_bonn_balloon2"), "bonn");
  EXPECT_EQ(cameraPresetForFolder("/data/office"), std::nullopt);
  EXPECT_EQ(cameraPresetForFolder("/data/bonn_office"), std::nullopt);  // "bonn" alone is not the dataset's name
  LogCapture log;
  EXPECT_EQ(cameraForFolder("/data/rgbd_bonn_balloon").name, "bonn");
  EXPECT_EQ(cameraForFolder("/data/rgbd_dataset_freiburg2_desk").name, "fr2");
  for (const auto& m : log.messages()) EXPECT_LT(m.level, spdlog::level::warn) << m.text;
}

TEST(BonnCamera, GuessedCameraLogsAWarningNamingTheIntrinsicsAndTheOptions) {
  LogCapture log;
  const PinholeCamera c = cameraForFolder("/data/my_office_sequence");
  EXPECT_EQ(c.name, "fr3");
  std::vector<std::string> warnings;
  for (const auto& m : log.messages())
    if (m.level == spdlog::level::warn) warnings.push_back(m.text);
  ASSERT_EQ(warnings.size(), 1u);
  for (const char* needle :
       {"my_office_sequence", "fr3", "535.4", "539.2", "320.1", "247.6", "--camera", "bonn", "--settings"})
    EXPECT_NE(warnings[0].find(needle), std::string::npos) << needle << " in: " << warnings[0];
}

TEST(BonnCli, EvalGtFormatBonnEvaluatesAgainstCameraPoses) {
  test::TempDir dir;
  const Trajectory camera = syntheticCameraTrajectory();
  // The estimate: the exact camera poses in another world frame, so only the ground truth's frame matters.
  const Eigen::Isometry3d world = rigid({0.2, 0.1, -0.4}, {3, -1, 0.5});
  Trajectory estimate;
  for (const auto& p : camera) estimate.push_back(StampedPose::fromIsometry(p.timestamp, world * p.isometry()));
  writeTrajectory(dir.path() / "camera.txt", camera);
  writeTrajectory(dir.path() / "markers.txt", markerPoses(camera, bonnCameraInMarker()));
  writeTrajectory(dir.path() / "estimate.txt", estimate);
  const std::string est = " " + (dir.path() / "estimate.txt").string();
  const std::string markers = " " + (dir.path() / "markers.txt").string();
  const std::string cam = " " + (dir.path() / "camera.txt").string();
  for (const auto& [what, key] : {std::pair<std::string, const char*>{"ate", "rmse"}, {"rpe", "trans_rmse"}}) {
    std::string converted, reference, raw;
    ASSERT_EQ(test::runCommand(program() + " eval " + what + markers + est + " --gt-format bonn --json", converted), 0)
        << converted;
    ASSERT_EQ(test::runCommand(program() + " eval " + what + cam + est + " --json", reference), 0) << reference;
    ASSERT_EQ(test::runCommand(program() + " eval " + what + markers + est + " --json", raw), 0) << raw;
    const double c = jsonNumber(converted, key), r = jsonNumber(reference, key), m = jsonNumber(raw, key);
    EXPECT_LT(r, 1e-6) << what;       // the estimate is exact
    EXPECT_NEAR(c, r, 1e-6) << what;  // converted marker poses are the camera poses
    EXPECT_GT(m, 1e-3) << what;       // unconverted they are not (the lever arm), so the test can fail
  }
  std::string out;
  EXPECT_NE(test::runCommand(program() + " eval ate" + markers + est + " --gt-format kitti", out, true), 0);
  EXPECT_NE(out.find("gt-format"), std::string::npos) << out;
}

TEST(BonnCli, RunConvertsTheGroundTruthOfABonnFolderAndSaysSo) {
  test::TempDir dir;
  std::string out;
  const fs::path seq = dir.path() / "rgbd_bonn_synthetic";
  ASSERT_EQ(test::runCommand(program() + " sim --preset static_rpy --seconds 1.5 --out " + seq.string(), out), 0)
      << out;
  // As a real Bonn folder: no sim meta.json, marker poses in groundtruth.txt (the camera poses kept aside).
  fs::remove(seq / "meta.json");
  fs::rename(seq / "groundtruth.txt", dir.path() / "camera_groundtruth.txt");
  writeTrajectory(seq / "groundtruth.txt",
                  markerPoses(readTrajectory(dir.path() / "camera_groundtruth.txt"), bonnCameraInMarker()));
  const fs::path res = dir.path() / "res";
  ASSERT_EQ(test::runCommand(program() + " run --dataset " + seq.string() + " --out " + res.string() +
                                 " --no-dynamic --deterministic",
                             out, true),
            0)
      << out;
  EXPECT_EQ(out.find("camera guessed"), std::string::npos) << out;
  EXPECT_NE(out.find("converted to camera poses"), std::string::npos) << out;
  std::ifstream in(res / "stats.json");
  const auto stats = nlohmann::json::parse(in);
  ASSERT_TRUE(stats.contains("ground_truth")) << stats.dump(2);
  EXPECT_EQ(stats["ground_truth"]["format"], "bonn");
  EXPECT_EQ(stats["ground_truth"]["converted_to_camera"], true);
  EXPECT_EQ(SystemSettings::load(res / "settings.yaml").camera.name, "bonn");
  // The run's ATE and RPE are those against the camera poses, not against the marker poses it was given.
  const std::string files = " " + (dir.path() / "camera_groundtruth.txt").string() + " " +
                            (res / "CameraTrajectory.txt").string() + " --json";
  std::string ate, rpe;
  ASSERT_EQ(test::runCommand(program() + " eval ate" + files, ate), 0) << ate;
  ASSERT_EQ(test::runCommand(program() + " eval rpe" + files, rpe), 0) << rpe;
  ASSERT_TRUE(stats.contains("ate") && stats.contains("rpe")) << stats.dump(2);
  EXPECT_NEAR(stats["ate"]["rmse"].get<double>(), jsonNumber(ate, "rmse"), 1e-6);
  EXPECT_NEAR(stats["rpe"]["trans_rmse"].get<double>(), jsonNumber(rpe, "trans_rmse"), 1e-6);
  // The copy for the report stays as given (marker poses); the report converts it as the run did.
  EXPECT_EQ(test::readFile(res / "groundtruth.txt"), test::readFile(seq / "groundtruth.txt"));
  const auto report = ilslam::cli::loadRunForReport(res);
  ASSERT_TRUE(report.contains("ate")) << "no ATE in the report data";
  EXPECT_NEAR(report["ate"]["rmse"].get<double>(), stats["ate"]["rmse"].get<double>(), 1e-9);
}
