// Dynamic-object removal: detections files, dynamic regions, the epipolar check and its degenerate cases, and the
// system on a short walking sequence with the sim's oracle boxes.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "dynamic/detection_memory.hpp"
#include "dynamic/detections_file.hpp"
#include "dynamic/dynamic_filter.hpp"
#include "eval/ate.hpp"
#include "helpers/temp_dir.hpp"
#include "ilslam/system.hpp"
#include "io/errors.hpp"
#include "io/trajectory_io.hpp"
#include "io/tum_dataset.hpp"
#include "sim/sequence.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

TEST(DetectionsFile, ParsesTheSimFormatAndFindsFramesByStamp) {
  test::TempDir dir;
  const auto f = dir.write("det.txt",
                           "# timestamp class_name score x1 y1 x2 y2\n"
                           "100.000000 person 1.0 10 20 110 220\n"
                           "100.000000 traffic light 0.5 0 0 5 5\n"
                           "100.033333 person 0.9 12 20 112 220\n");
  const auto d = DetectionsFile::read(f);
  EXPECT_EQ(d.frames(), 2u);
  const auto a = d.at(100.0);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].class_name, "person");
  EXPECT_EQ(a[0].class_id, 0);
  EXPECT_FLOAT_EQ(a[0].box.width, 100.f);
  EXPECT_EQ(a[1].class_name, "traffic light");
  EXPECT_EQ(d.at(100.0333).size(), 1u);  // nearest stamp within 5 ms
  EXPECT_TRUE(d.at(100.5).empty());       // a frame nobody is in
}

TEST(DetectionsFile, RejectsMalformedLinesWithFileAndLine) {
  test::TempDir dir;
  auto errorOf = [&](const std::string& text) -> std::string {
    try {
      DetectionsFile::read(dir.write("bad.txt", text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(errorOf("1.0 person 0.9 1 2 3\n").find("bad.txt:1: expected 'timestamp class_name score"), std::string::npos);
  EXPECT_NE(errorOf("# c\n1.0 person high 1 2 3 4\n").find("bad.txt:2: expected a number for the score"),
            std::string::npos);
  EXPECT_NE(errorOf("1.0 person 0.9 10 2 3 4\n").find("expected x1 <= x2"), std::string::npos);
  EXPECT_NE(errorOf("1.0 person 1.5 1 2 3 4\n").find("score must be between 0 and 1"), std::string::npos);
  EXPECT_THROW(DetectionsFile::read(dir.path() / "none.txt"), InputError);
}

TEST(DynamicRegions, BoxesOfDynamicClassesAboveTheScore) {
  DynamicSettings s;
  Detection person{0, "person", 0.9f, cv::Rect2f(10, 10, 20, 30), cv::Mat()};
  Detection weak{0, "person", 0.1f, cv::Rect2f(50, 50, 10, 10), cv::Mat()};
  Detection chair{56, "chair", 0.9f, cv::Rect2f(70, 10, 10, 10), cv::Mat()};
  const cv::Mat m = dynamicRegionMask({person, weak, chair}, cv::Size(100, 100), s);
  EXPECT_EQ(cv::countNonZero(m), 20 * 30);
  s.box_margin_px = 2;
  EXPECT_EQ(cv::countNonZero(dynamicRegionMask({person}, cv::Size(100, 100), s)), 24 * 34);
  // With masks: only the instance's pixels.
  s.box_margin_px = 0;
  s.use_masks = true;
  person.mask = cv::Mat(100, 100, CV_8U, cv::Scalar(0));
  cv::circle(person.mask, {20, 25}, 5, cv::Scalar(255), -1);
  EXPECT_EQ(cv::countNonZero(dynamicRegionMask({person}, cv::Size(100, 100), s)), cv::countNonZero(person.mask));
}

namespace {

// Two views of a textured scene of two depth layers, with one patch moving on its own: the epipolar check must
// find the patch's keypoints and leave the static ones.
struct TwoViews {
  cv::Mat a, b;
  std::vector<cv::KeyPoint> kps;
  std::vector<char> on_mover;
};

TwoViews makeViews(double baseline_px, bool move_patch) {
  std::mt19937 rng(3);
  cv::Mat tex(480, 640, CV_8U);
  cv::randu(tex, 0, 255);
  cv::GaussianBlur(tex, tex, cv::Size(0, 0), 2.0);
  TwoViews v;
  v.a = tex.clone();
  // View b: the far half shifts by baseline/2, the near half by baseline (a translation with parallax), the
  // patch by 6 px vertically as well.
  v.b = cv::Mat(480, 640, CV_8U);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const double shift = x < 320 ? baseline_px * 0.5 : baseline_px;
      double sx = x - shift, sy = y;
      if (move_patch && x >= 400 && x < 520 && y >= 150 && y < 300) sy = y - 6.0, sx = x - shift;
      sx = std::clamp(sx, 0.0, 639.0), sy = std::clamp(sy, 0.0, 479.0);
      v.b.at<uint8_t>(y, x) = tex.at<uint8_t>(static_cast<int>(sy), static_cast<int>(sx));
    }
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(v.b, corners, 800, 0.01, 8);
  for (const auto& c : corners) {
    v.kps.emplace_back(c, 7.f);
    v.on_mover.push_back(move_patch && c.x >= 405 && c.x < 515 && c.y >= 155 && c.y < 295);
  }
  return v;
}

}  // namespace

TEST(EpipolarCheck, RemovesIndependentlyMovingPointsAndKeepsStaticOnes) {
  const TwoViews v = makeViews(4.0, true);
  DynamicSettings s;
  std::vector<char> keep(v.kps.size(), 1);
  const EpipolarResult r = epipolarCheck(v.a, cv::Mat(), v.b, v.kps, keep, s);
  EXPECT_NE(r.outcome, EpipolarOutcome::TooFewMatches);
  int mover = 0, mover_removed = 0, still = 0, still_removed = 0;
  for (std::size_t i = 0; i < v.kps.size(); ++i) {
    if (v.on_mover[i]) ++mover, mover_removed += !keep[i];
    else ++still, still_removed += !keep[i];
  }
  ASSERT_GT(mover, 20);
  EXPECT_GT(mover_removed, 0.8 * mover);
  EXPECT_LT(still_removed, 0.1 * still);
  EXPECT_EQ(r.removed, mover_removed + still_removed);
}

TEST(EpipolarCheck, DegenerateCasesDoNotWipeOutThePoints) {
  DynamicSettings s;
  // No previous frame.
  TwoViews v = makeViews(0.0, false);
  std::vector<char> keep(v.kps.size(), 1);
  EXPECT_EQ(epipolarCheck(cv::Mat(), cv::Mat(), v.b, v.kps, keep, s).outcome, EpipolarOutcome::NoPreviousFrame);
  // A still camera: "no motion", nothing static removed.
  EpipolarResult r = epipolarCheck(v.a, cv::Mat(), v.b, v.kps, keep, s);
  EXPECT_EQ(r.outcome, EpipolarOutcome::NoMotion);
  EXPECT_LT(r.removed, 0.05 * v.kps.size());
  // Too few matches: everything masked in the previous frame.
  v = makeViews(4.0, false);
  keep.assign(v.kps.size(), 1);
  const cv::Mat all(480, 640, CV_8U, cv::Scalar(255));
  EXPECT_EQ(epipolarCheck(v.a, all, v.b, v.kps, keep, s).outcome, EpipolarOutcome::TooFewMatches);
  EXPECT_EQ(std::count(keep.begin(), keep.end(), 0), 0);
  // A pure image shift (one homography, as for a rotation): handled as degenerate, static points kept.
  cv::Mat shifted;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 3.0, 0, 1, 1.5);
  cv::warpAffine(v.a, shifted, M, v.a.size());
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(shifted, corners, 600, 0.01, 8);
  std::vector<cv::KeyPoint> kps;
  for (const auto& c : corners)
    if (c.x > 10 && c.y > 10) kps.emplace_back(c, 7.f);
  keep.assign(kps.size(), 1);
  r = epipolarCheck(v.a, cv::Mat(), shifted, kps, keep, s);
  EXPECT_EQ(r.outcome, EpipolarOutcome::Degenerate);
  EXPECT_LT(r.removed, 0.05 * kps.size());
}

TEST(DynamicSystem, OracleBoxesKeepTrackingAccurateWithPeopleWalking) {
  test::TempDir dir;
  sim::SimOptions o;
  sim::applyPreset("walking_static", o);
  o.seconds = 2.0;
  o.actors.kind = "articulated";
  sim::renderSequence(o, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const auto detections = DetectionsFile::read(dir.path() / "detections.txt");
  auto run = [&](bool dynamic) {
    SystemSettings settings;
    settings.deterministic = true;
    settings.dynamic.enabled = dynamic;
    System system(settings);
    int removed = 0;
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const RgbdFrame f = ds.load(i);
      const auto dets = detections.at(f.timestamp);
      FrameInput in;
      in.detections = &dets;
      removed += system.track(f.rgb, f.depth, f.timestamp, in).removed_by_regions;
    }
    system.shutdown();
    if (dynamic) {
      EXPECT_GT(removed, 0);
    }
    return computeAte(readTrajectory(dir.path() / "groundtruth.txt"), system.cameraTrajectory()).stats.rmse;
  };
  const double with = run(true), without = run(false);
  std::printf("walking_static 2 s: ATE %.4f m with removal, %.4f m without\n", with, without);
  EXPECT_LT(with, 0.015);
  EXPECT_LT(with, without);
}

TEST(DynamicSystem, MissingDetectorModelFailsAtStartUp) {
  SystemSettings settings;
  settings.detector.model = "/nonexistent/yolo.onnx";
  try {
    System system(settings);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/yolo.onnx: detector model not found"), std::string::npos);
  }
}

TEST(DetectionMemory, HoldsAMissedPersonForAFewFramesMovingWithTheFlow) {
  DynamicSettings s;
  s.hold_frames = 3;
  s.hold_grow_px = 2.0;
  auto person = [](float x) {
    Detection d;
    d.class_name = "person";
    d.class_id = 0;
    d.score = 0.8f;
    d.box = cv::Rect2f(x, 100, 60, 150);
    return d;
  };
  Detection chair = person(400);
  chair.class_name = "chair";
  // Keypoints inside the person's box moving 5 px right between frames; one outside standing still.
  std::vector<cv::KeyPoint> kps;
  FlowTracks flow;
  for (int k = 0; k < 6; ++k) {
    kps.emplace_back(cv::Point2f(115.f + 8 * k, 150.f + 10 * k), 31.f);
    flow.prev.push_back(kps.back().pt - cv::Point2f(5, 0));
    flow.valid.push_back(1);
  }
  kps.emplace_back(cv::Point2f(500, 400), 31.f);
  flow.prev.push_back(kps.back().pt);
  flow.valid.push_back(1);

  DetectionMemory memory;
  EXPECT_EQ(memory.update({person(100), chair}, flow, kps, s).size(), 2u);
  // Missed: held, moved by the median flow inside it and grown; the chair (not a dynamic class) is not held.
  auto held = memory.update({}, flow, kps, s);
  ASSERT_EQ(held.size(), 1u);
  EXPECT_NEAR(held[0].box.x, 100 + 5 - 2, 1e-4);
  EXPECT_NEAR(held[0].box.width, 60 + 4, 1e-4);
  // Detected again: the current detection only, not twice.
  EXPECT_EQ(memory.update({person(110)}, flow, kps, s).size(), 1u);
  // Missed three times: held three frames, then dropped.
  for (int k = 0; k < 3; ++k) EXPECT_EQ(memory.update({}, {}, kps, s).size(), 1u) << k;
  EXPECT_TRUE(memory.update({}, {}, kps, s).empty());
  // Without flow the box stays where it was (only grows); hold 0 passes the detections through.
  memory.update({person(100)}, {}, kps, s);
  EXPECT_NEAR(memory.update({}, {}, kps, s)[0].box.x, 98, 1e-4);
  s.hold_frames = 0;
  EXPECT_TRUE(memory.update({}, flow, kps, s).empty());
}

TEST(DynamicSystem, PrefetchedDetectionGivesTheSameResult) {
  // The run pipeline starts the detector on the next frame while the current one is tracked; that must not change
  // what is detected or tracked, and a prefetch of a frame that never comes must be dropped.
  const fs::path model = test::sharedModel("yolov8n_deq_fp32_320.onnx");
  if (model.empty()) GTEST_SKIP() << "../shared/models/yolov8n_deq_fp32_320.onnx not found";
  test::TempDir dir;
  sim::SimOptions o;
  sim::applyPreset("walking_static", o);
  o.seconds = 0.7;
  o.person_images.clear();
  sim::renderSequence(o, dir.path());
  const auto ds = TumDataset::open(dir.path());
  auto run = [&](bool prefetch, std::vector<std::vector<Detection>>& dets) {
    SystemSettings s;
    s.deterministic = true;
    s.line_use = LineUse::Never;
    s.collect_removal_details = true;
    s.detector.model = model;
    System system(s);
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const RgbdFrame f = ds.load(i);
      if (prefetch) {
        if (i == 3) system.prefetchDetection(f.rgb, f.timestamp + 1.0);  // a frame that never comes
        system.prefetchDetection(f.rgb, f.timestamp);
        if (i == 7) system.prefetchDetection(f.rgb, f.timestamp);  // twice: the second replaces the first
      }
      const TrackOutput out = system.track(f.rgb, f.depth, f.timestamp);
      EXPECT_TRUE(out.detection_ran);
      dets.push_back(out.detections);
    }
    if (prefetch) system.prefetchDetection(ds.load(0).rgb, 0.0);  // left pending at shutdown
    system.shutdown();
    return system.cameraTrajectory();
  };
  std::vector<std::vector<Detection>> plain_dets, prefetched_dets;
  const Trajectory plain = run(false, plain_dets), prefetched = run(true, prefetched_dets);
  ASSERT_EQ(plain.size(), prefetched.size());
  for (std::size_t i = 0; i < plain.size(); ++i) EXPECT_EQ(plain[i].translation, prefetched[i].translation) << i;
  ASSERT_EQ(plain_dets.size(), prefetched_dets.size());
  for (std::size_t i = 0; i < plain_dets.size(); ++i) {
    ASSERT_EQ(plain_dets[i].size(), prefetched_dets[i].size()) << i;
    for (std::size_t k = 0; k < plain_dets[i].size(); ++k) EXPECT_EQ(plain_dets[i][k].box, prefetched_dets[i][k].box);
  }
}
