// The harder sim of issue 17: close walkers, people at the start, photo people with bodies that turn, Kinect
// shadows / fattening / IR dropout, windows without depth, people's motion blur, real TUM paths, determinism.
// Renders are short and at half resolution (coverage shares do not depend on it) to keep the tests fast.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "helpers/temp_dir.hpp"
#include "io/trajectory_io.hpp"
#include "io/tum_dataset.hpp"
#include "sim/actors.hpp"
#include "sim/camera_motion.hpp"
#include "sim/cutouts.hpp"
#include "sim/photo_people.hpp"
#include "sim/photo_textures.hpp"
#include "sim/renderer.hpp"
#include "sim/scene.hpp"
#include "sim/sensor.hpp"
#include "sim/sequence.hpp"

using namespace ilslam;
using namespace ilslam::sim;
namespace fs = std::filesystem;

namespace {

PinholeCamera halfResolution() {
  PinholeCamera c = tumCameraPreset("fr3");
  c.width /= 2, c.height /= 2, c.fx /= 2, c.fy /= 2, c.cx /= 2, c.cy /= 2;
  return c;
}

// A harder preset, short, half resolution, with the shared photos, model and TUM paths.
SimOptions hardOptions(const std::string& preset, double seconds) {
  SimOptions o;
  applyPreset(preset, o);
  o.seconds = seconds;
  o.camera = halfResolution();
  const auto shared = test::sharedDir();
  o.person_images = shared / "images";
  o.seg_model = shared / "models" / "yolov8n-seg_deq_fp32_640.onnx";
  o.tum_reference = shared / "tum_reference";
  return o;
}

bool haveShared() { return !test::sharedDir().empty() && fs::exists(test::sharedDir() / "models"); }

cv::Mat mask(const fs::path& dir, const TumDataset& ds, std::size_t k) {
  return cv::imread((dir / "masks" / ds.record(k).rgb.filename()).string(), cv::IMREAD_UNCHANGED);
}

}  // namespace

TEST(SimHard, CloseWalkerBoxesCoverMostOfTheImageForOverASecond) {
  if (!haveShared()) GTEST_SKIP() << "../shared not found (person photos)";
  test::TempDir dir;
  SimOptions o = hardOptions("close_walkers", 15.0);
  o.rgb_sensor.enabled = false;  // coverage only: skip the sensor work
  o.depth_sensor.enabled = false;
  const SimResult r = renderSequence(o, dir.path());
  std::printf(
      "close_walkers: masks: max %.1f %%, longest stretch >= 60 %% %.2f s; boxes: max %.1f %%, longest "
      "stretch >= 60 %% %.2f s\n",
      100 * r.max_coverage, r.longest_over_60_s, 100 * r.max_box_coverage, r.longest_box_over_60_s);
  // The measure: boxes over 60 % of the image for a second or more. 15 s, so that the camera's real path
  // moves towards the people standing close: before they kept their distance from it, the masks covered the whole
  // image for seconds (max 100 %).
  EXPECT_GE(r.longest_box_over_60_s, 1.0);
  EXPECT_GE(r.max_box_coverage, 0.6);
  EXPECT_GE(r.max_coverage, 0.6);
  // People, not a wall of pixels: with the stands at 0.55-0.75 m the camera's path brought the torso below the depth
  // sensor's range and the masks to 90-97 % of the image (seed 3: over 90 % for 1.5 s).
  EXPECT_LE(r.max_coverage, 0.85);
  // The masks agree with the reported coverage.
  const auto ds = TumDataset::open(dir.path());
  int over_half = 0;
  for (std::size_t k = 0; k < ds.size(); ++k) over_half += cv::countNonZero(mask(dir.path(), ds, k)) >= 0.5 * 320 * 240;
  EXPECT_GE(over_half, 10);
}

TEST(SimHard, AStandingWalkerKeepsItsDistanceWhenTheCameraComesAtIt) {
  // Close stands are planned around the camera's start; a real path that then moves the camera 0.3 m towards the
  // standing person put the lens inside them (the whole image one person for seconds, 5 of 7 harder 15 s
  // sequences). Seen from where the camera is, the person steps back to keep_from_camera_m along the line of sight.
  const StageArea area{-1.5, 1.5, 0.5, 3.0};
  WalkStyle st;
  st.realistic = true;
  st.first_close_s = 0;  // walker 0 comes close at once
  st.close_min_m = 0.36, st.close_max_m = 0.52;
  st.camera_xy = {0, -0.3}, st.camera_dir = {0, 1};
  for (const double keep : {0.0, 0.36}) {
    st.keep_from_camera_m = keep;
    const WalkPath w = WalkPath::realistic(area, st, 10.0, 0.0, 0, 7);
    const WalkPath::Leg* stand = nullptr;
    for (const auto& l : w.legs())
      if (!stand && (l.to - l.from).norm() < 1e-9 && (l.from - st.camera_xy).norm() < 0.6) stand = &l;
    ASSERT_NE(stand, nullptr) << "no close stand";
    const double t = 0.5 * (stand->t0 + stand->t1);
    const Eigen::Vector2d planned = w.position(t);
    EXPECT_LT((w.positionSeenFrom(t, st.camera_xy) - planned).norm(), 1e-12) << "from the start: as planned";
    const Eigen::Vector2d camera = st.camera_xy + 0.3 * (planned - st.camera_xy).normalized();
    ASSERT_LT((planned - camera).norm(), 0.25);
    const Eigen::Vector2d seen = w.positionSeenFrom(t, camera);
    if (keep == 0) {
      EXPECT_LT((seen - planned).norm(), 1e-12) << "no limit: as planned";
      continue;
    }
    EXPECT_NEAR((seen - camera).norm(), keep, 1e-9);
    const Eigen::Vector2d a = (planned - camera).normalized(), b = (seen - camera).normalized();
    EXPECT_NEAR(a.x() * b.y() - a.y() * b.x(), 0, 1e-9) << "not along the line of sight";
    EXPECT_GT(a.dot(b), 0);
  }
}

TEST(SimHard, PeopleAreInViewInTheFirstFrame) {
  if (!haveShared()) GTEST_SKIP() << "../shared not found (person photos)";
  test::TempDir dir;
  SimOptions o = hardOptions("people_at_start", 0.2);
  const SimResult r = renderSequence(o, dir.path());
  EXPECT_GT(r.first_frame_coverage, 0.02);
  const auto ds = TumDataset::open(dir.path());
  const cv::Mat m = mask(dir.path(), ds, 0);
  int people = 0;
  for (int id = 1; id <= 3; ++id) people += cv::countNonZero(m == id) >= 50;
  EXPECT_GE(people, 2) << "of 3 walkers";
  // Photo people: the first frame's oracle boxes list them.
  std::ifstream det(dir.path() / "detections.txt");
  std::string line;
  int boxes_frame0 = 0;
  const std::string stamp0 = ds.record(0).rgb.stem().string();
  while (std::getline(det, line)) boxes_frame0 += line.rfind(stamp0, 0) == 0;
  EXPECT_EQ(boxes_frame0, people);
}

TEST(SimHard, ProjectorShadowLeavesAHoleBandLeftOfAForegroundObject) {
  DepthSensorOptions o;
  o.edge_hole_prob = 0;
  o.dropout_prob = 0;
  o.projector_shadow = true;
  cv::Mat depth(120, 400, CV_32F, cv::Scalar(3.0));
  depth(cv::Rect(200, 0, 60, 120)).setTo(1.0);  // a person at 1 m before a wall at 3 m
  const cv::Mat out = depthSensor(depth, o, 5000.0, 5);
  // Band width f b (1/1 - 1/3) = 29 px at 640 px (here 400 px wide: 18 px), on the left only.
  const double band = o.ir_focal_px * o.baseline_m * (1.0 - 1.0 / 3.0) * 400 / 640.0;
  int left = 0, right = 0;
  for (int x = 200 - static_cast<int>(band) + 1; x < 200; ++x) left += out.at<uint16_t>(60, x) == 0;
  for (int x = 260; x < 260 + static_cast<int>(band); ++x) right += out.at<uint16_t>(60, x) == 0;
  EXPECT_EQ(left, static_cast<int>(band) - 1);
  EXPECT_EQ(right, 0);
  EXPECT_GT(out.at<uint16_t>(60, 200 - static_cast<int>(band) - 3), 0);  // beyond the band: measured
  EXPECT_GT(out.at<uint16_t>(60, 230), 0);                               // the person itself
  // Off: no band.
  o.projector_shadow = false;
  EXPECT_GT(depthSensor(depth, o, 5000.0, 5).at<uint16_t>(60, 190), 0);
}

TEST(SimHard, ShadowBandAppearsBesideARenderedPerson) {
  if (!haveShared()) GTEST_SKIP() << "../shared not found (person photos)";
  test::TempDir dir;
  SimOptions o = hardOptions("people_at_start", 0.1);
  o.scene = "office";  // a background within range on both sides (the lab's far wall is beyond it)
  // Depth at the rgb frame's instant (a synthetic clock without offset), so that the mask fits the depth image.
  o.motion = o.synthetic_motion;
  o.depth_offset_s = 0, o.clock_jitter_s = 0;
  o.depth_sensor.edge_hole_prob = 0, o.depth_sensor.dropout_prob = 0, o.depth_sensor.fattening_px = 0;
  renderSequence(o, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const cv::Mat m = mask(dir.path(), ds, 0);
  const RgbdFrame f = ds.load(0);
  // Holes 2-3 px left / right of the people's silhouettes (on static pixels).
  int left_holes = 0, left_n = 0, right_holes = 0, right_n = 0;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 8; x < m.cols - 8; ++x) {
      if (m.at<uint8_t>(y, x) != 0) continue;
      const bool person_right = m.at<uint8_t>(y, x + 3) != 0 && m.at<uint8_t>(y, x + 1) == 0;
      const bool person_left = m.at<uint8_t>(y, x - 3) != 0 && m.at<uint8_t>(y, x - 1) == 0;
      if (person_right) left_n++, left_holes += f.depth.at<float>(y, x) == 0;
      if (person_left) right_n++, right_holes += f.depth.at<float>(y, x) == 0;
    }
  ASSERT_GT(left_n, 50);
  ASSERT_GT(right_n, 50);
  std::printf("holes left of people %.2f, right %.2f\n", double(left_holes) / left_n, double(right_holes) / right_n);
  // Left: the shadow band; right: only the holes other effects leave (IR dropout, other edges).
  EXPECT_GT(double(left_holes) / left_n, 0.6);
  EXPECT_GT(double(left_holes) / left_n, double(right_holes) / right_n + 0.3);
}

TEST(SimHard, FatteningGrowsTheForegroundAndAddsFlyingPixels) {
  DepthSensorOptions o;
  o.fattening_px = 2;
  cv::Mat depth(100, 100, CV_32F, cv::Scalar(3.0));
  depth(cv::Rect(40, 0, 20, 100)).setTo(1.0);
  const cv::Mat fat = fattenDepthEdges(depth, o, 9);
  int grown = 0, flying = 0, n = 0;
  for (int y = 0; y < 100; ++y)
    for (int x : {38, 39, 60, 61}) {
      const float z = fat.at<float>(y, x);
      grown += z == 1.0f;
      flying += z > 1.0f && z < 3.0f;
      ++n;
    }
  EXPECT_NEAR(double(grown) / n, o.fattening_prob, 0.1);
  EXPECT_NEAR(double(flying) / n, o.flying_prob, 0.08);
  EXPECT_EQ(fat.at<float>(50, 36), 3.0f);  // beyond the window: unchanged
  EXPECT_EQ(fat.at<float>(50, 50), 1.0f);
}

TEST(SimHard, WindowViewAndGlassHaveNoDepth) {
  // The lab's window wall, seen from where the window_turn camera stands: the view outside is far beyond range.
  const Scene lab = makeScene("lab", 1, nullptr);
  const PinholeCamera cam = halfResolution();
  const Eigen::Isometry3d T = lookAt(lab.turn_position, lab.turn_position + Eigen::Vector3d(1, 0, 0));
  RenderOptions ro;
  ro.shade = false;
  const RenderOutput r = render(lab.quads, lab.lights, lab.ambient, T, cam, ro);
  DepthSensorOptions d;
  d.ir_dropout = true;
  const cv::Mat raw = depthSensor(r.depth, r.ir, d, 5000.0, 3);
  const int far = cv::countNonZero(r.depth > 10.0f);
  EXPECT_GT(far, 0.15 * cam.width * cam.height) << "the window fills part of the view";
  EXPECT_EQ(cv::countNonZero((r.depth > 10.0f) & (raw > 0)), 0);
  // The office's windows are glass on the wall (ir_return 0): no depth with IR dropout, depth without it.
  const Scene office = makeScene("office", 1, nullptr);
  const Eigen::Isometry3d Tw = lookAt(Eigen::Vector3d(0.3, 0.5, 1.6), Eigen::Vector3d(2.5, -0.7, 1.65));
  const RenderOutput w = render(office.quads, office.lights, office.ambient, Tw, cam, ro);
  const cv::Mat glass = (w.ir == 0) & (w.depth > 0);
  ASSERT_GT(cv::countNonZero(glass), 500);
  EXPECT_EQ(cv::countNonZero(glass & (depthSensor(w.depth, w.ir, d, 5000.0, 3) > 0)), 0);
  d.ir_dropout = false;
  EXPECT_GT(cv::countNonZero(glass & (depthSensor(w.depth, w.ir, d, 5000.0, 3) > 0)), 400);
}

TEST(SimHard, MovingPeopleBlurAlongTheirOwnMotion) {
  const PinholeCamera cam = halfResolution();
  cv::Mat colour(cam.height, cam.width, CV_32FC3, cv::Scalar(0.2, 0.2, 0.2));
  colour(cv::Rect(150, 0, 2, cam.height)).setTo(cv::Scalar(1, 1, 1));  // a bright stripe on the person
  const cv::Mat depth(cam.height, cam.width, CV_32F, cv::Scalar(1.0));
  ActorMotion people;
  people.actor = cv::Mat(cam.height, cam.width, CV_8U, cv::Scalar(1));
  people.to_start = {Eigen::Vector3d::Zero(), Eigen::Vector3d(-0.01, 0, 0)};  // 1.2 m/s over a 16 ms exposure
  people.to_end = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0.01, 0, 0)};
  RgbSensorOptions o;
  o.read_noise = o.shot_noise = 0, o.drift_amplitude = 0, o.vignetting = 0;
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const cv::Mat still = rgbSensor(colour, depth, cam, T, T, T, 0, o, 1);
  const cv::Mat moving = rgbSensor(colour, depth, cam, T, T, T, 0, o, 1, &people);
  EXPECT_EQ(still.at<cv::Vec3b>(100, 150)[0], 255);   // a still camera alone: sharp
  EXPECT_LT(moving.at<cv::Vec3b>(100, 150)[0], 140);  // spread over about 5 px
  EXPECT_GT(moving.at<cv::Vec3b>(100, 147)[0], still.at<cv::Vec3b>(100, 147)[0] + 10);
}

TEST(SimHard, PhotoPeopleTurnWithTheirWalkAndHaveDepth) {
  if (!haveShared()) GTEST_SKIP() << "../shared not found (person photos)";
  const auto shared = test::sharedDir();
  const auto cutouts = findPersonCutouts(shared / "images", shared / "models/yolov8n-seg_deq_fp32_640.onnx", 80, 32);
  const auto classic = findPersonCutouts(shared / "images", shared / "models/yolov8n-seg_deq_fp32_640.onnx");
  std::printf("%zu photo people (%zu with the classic limits)\n", cutouts.size(), classic.size());
  EXPECT_GT(cutouts.size(), classic.size());
  SimOptions o;
  applyPreset("walking_xyz_hard", o);
  const Scene scene = makeScene("office", 1);
  const auto actors = makeActors(scene, o.actors, 0, 20, 4, cutouts, nullptr);
  ASSERT_EQ(actors.size(), 2u);
  // Over the walk: the silhouette's width across the line of sight varies (narrow when crossing), and the body
  // has depth (slabs at different distances along the line of sight).
  double narrow = 1e9, wide = 0, depth_span = 0;
  for (double t = 0; t < 20; t += 0.25) {
    std::vector<Quad> q;
    actors[0]->emit(t, scene.camera_position, q);
    ASSERT_GE(q.size(), 4u);
    // The upper body only (the legs' stride widens a walker seen from the side, as it should).
    q.erase(std::remove_if(q.begin(), q.end(), [](const Quad& x) { return x.origin.z() < 0.5; }), q.end());
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& x : q) centre += x.origin;
    centre /= q.size();
    Eigen::Vector3d sight = centre - scene.camera_position;
    sight.z() = 0;
    sight.normalize();
    const Eigen::Vector3d across(-sight.y(), sight.x(), 0);
    double lo = 1e9, hi = -1e9, near = 1e9, far = -1e9;
    for (const auto& x : q)
      for (const Eigen::Vector3d& p : {x.origin, Eigen::Vector3d(x.origin + x.edge_u)}) {
        lo = std::min(lo, p.dot(across)), hi = std::max(hi, p.dot(across));
        near = std::min(near, p.dot(sight)), far = std::max(far, p.dot(sight));
      }
    narrow = std::min(narrow, hi - lo), wide = std::max(wide, hi - lo);
    depth_span = std::max(depth_span, far - near);
  }
  EXPECT_LT(narrow, 0.75 * wide);  // a billboard facing the camera keeps its width: 1.0
  EXPECT_GT(depth_span, 0.08);
}

TEST(SimHard, HardPresetsFollowTheRealTumPathAndClock) {
  if (!haveShared()) GTEST_SKIP() << "../shared not found (TUM reference)";
  test::TempDir dir;
  SimOptions o = hardOptions("walking_xyz_hard", 0.3);
  o.rgb_sensor.enabled = false, o.depth_sensor.enabled = false;
  renderSequence(o, dir.path());
  const auto ds = TumDataset::open(dir.path());
  EXPECT_NEAR(ds.record(0).rgb_stamp, 1341846313.654184, 1e-6);  // the real clock of fr3/walking_xyz
  const auto meta = nlohmann::json::parse(test::readFile(dir.path() / "meta.json"));
  EXPECT_NE(meta["settings"]["trajectory"].get<std::string>().find("walking_xyz"), std::string::npos);
  // Without the reference: the synthetic path, and a note saying so.
  test::TempDir dir2;
  o.tum_reference = dir2.path() / "nothing";
  const SimResult r = renderSequence(o, dir2.path());
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes.front().find("synthetic motion xyz"), std::string::npos) << r.notes.front();
}

TEST(SimHard, SameArgumentsGiveByteIdenticalFiles) {
  if (!haveShared()) GTEST_SKIP() << "../shared not found (person photos)";
  test::TempDir a, b;
  SimOptions o = hardOptions("close_walkers", 0.25);
  o.threads = 1;
  renderSequence(o, a.path());
  o.threads = 2;
  renderSequence(o, b.path());
  const std::size_t files = test::expectSameFiles(a.path(), b.path());
  EXPECT_GT(files, 20u);
}
