// Dynamic-object removal: detections files, dynamic regions, the epipolar check and its degenerate cases, and the
// system on a short walking sequence with the sim's oracle boxes.
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "dynamic/detection_memory.hpp"
#include "dynamic/detections_file.hpp"
#include "dynamic/dynamic_filter.hpp"
#include "dynamic/line_filter.hpp"
#include "eval/ate.hpp"
#include "helpers/sim_boxes.hpp"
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
  EXPECT_TRUE(d.at(100.5).empty());      // a frame nobody is in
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
  EXPECT_NE(errorOf("1.0 person 0.9 1 2 3\n").find("bad.txt:1: expected 'timestamp class_name score"),
            std::string::npos);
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

TEST(DynamicRegions, WithDepthABoxKeepsWhatIsClearlyBehindItsObject) {
  // A person (an upright ellipse at 1.5 m) in a box over a wall at 3.5 m, a desk at 1.2 m in front of their legs,
  // and a hole without depth in the wall.
  const cv::Size size(200, 200);
  cv::Mat depth(size, CV_32F, cv::Scalar(3.5f));
  cv::ellipse(depth, {100, 100}, {25, 70}, 0, 0, 360, cv::Scalar(1.5f), -1);
  depth(cv::Rect(50, 140, 100, 30)).setTo(1.2f);
  depth(cv::Rect(55, 40, 8, 8)).setTo(0.0f);
  const Detection person{0, "person", 0.9f, cv::Rect2f(50, 25, 100, 150), cv::Mat()};
  DynamicSettings s;
  EXPECT_NEAR(objectDepth(depth, cv::Rect(50, 25, 100, 150)), 1.5f, 1e-6);
  const cv::Mat m = dynamicRegionMask({person}, size, s, depth);
  auto at = [&](int x, int y) { return m.at<uint8_t>(y, x) != 0; };
  EXPECT_TRUE(at(100, 100));           // the person
  EXPECT_TRUE(at(100, 155));           // the desk in front of them: not behind, so it stays
  EXPECT_TRUE(at(58, 43));             // no depth: unknown, stays
  EXPECT_TRUE(at(100 + 25 + 8, 100));  // the wall within the edge margin of the silhouette
  EXPECT_FALSE(at(140, 40));           // the wall, far from the silhouette, is kept
  EXPECT_FALSE(at(20, 100));           // outside the box
  EXPECT_FALSE(at(145, 120));          // and beside them
  // Without the margin or without depth: the whole box, as the paper.
  EXPECT_EQ(cv::countNonZero(dynamicRegionMask({person}, size, s)), 100 * 150);
  s.box_depth_margin_m = 0;
  EXPECT_EQ(cv::countNonZero(dynamicRegionMask({person}, size, s, depth)), 100 * 150);
  // A box whose centre is mostly unmeasured has nothing to judge by: the whole box.
  s.box_depth_margin_m = 0.5;
  depth(cv::Rect(80, 40, 40, 80)).setTo(0.0f);
  EXPECT_FLOAT_EQ(objectDepth(depth, cv::Rect(50, 25, 100, 150)), 0.0f);
  EXPECT_EQ(cv::countNonZero(dynamicRegionMask({person}, size, s, depth)), 100 * 150);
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
  // homography_ratio 0 (the paper's F-only check): the same views are judged by F.
  s.homography_ratio = 0;
  keep.assign(kps.size(), 1);
  r = epipolarCheck(v.a, cv::Mat(), shifted, kps, keep, s);
  EXPECT_EQ(r.outcome, EpipolarOutcome::Checked);
}

namespace {

// Two views by geometry alone: static points in a room-sized box, the camera moving 3 cm sideways with a small
// yaw, and a "walker" of points moving 4 cm the way the camera moves (so that they stay on their epipolar lines).
// The previous frame's depth holds each point's depth in its 3 x 3 pixels (points kept apart by 5 px).
struct LiftedViews {
  cv::Mat K = (cv::Mat_<double>(3, 3) << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1);
  cv::Mat prev_depth = cv::Mat(480, 640, CV_32F, cv::Scalar(0));
  std::vector<cv::KeyPoint> kps;
  FlowTracks flow;
  std::vector<char> on_walker;
  cv::Matx33d R;
  cv::Vec3d t;
};

// across: the walker steps 4 cm downwards instead, across the epipolar lines, which the epipolar check sees.
LiftedViews makeLiftedViews(bool across = false) {
  LiftedViews v;
  const cv::Vec3d yaw(0, 0.5 * CV_PI / 180.0, 0);
  cv::Rodrigues(yaw, v.R);
  v.t = cv::Vec3d(-0.03, 0.0, 0.002);  // previous camera to current: X_cur = R X_prev + t
  const cv::Vec3d walker_step =        // R d parallel to t: epipolar-consistent
      across ? cv::Vec3d(0, 0.04, 0) : cv::Vec3d(v.R.t() * v.t * (4.0 / 3.0));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-1.6, 1.6), uy(-1.1, 1.1), uz(1.5, 4.0), noise(-0.1, 0.1);
  cv::Mat taken(480, 640, CV_8U, cv::Scalar(0));
  auto project = [&](const cv::Vec3d& X) {
    return cv::Point2f(static_cast<float>(525 * X[0] / X[2] + 319.5), static_cast<float>(525 * X[1] / X[2] + 239.5));
  };
  for (int n = 0; n < 5000 && v.kps.size() < 460; ++n) {
    const bool walker = v.kps.size() < 60;
    cv::Vec3d X =
        walker ? cv::Vec3d(0.4 + 0.3 * ux(rng) / 1.6, 0.6 * uy(rng) / 1.1, 2.0) : cv::Vec3d(ux(rng), uy(rng), uz(rng));
    const cv::Point2f p = project(X);
    cv::Vec3d Xc = v.R * (walker ? X + walker_step : X) + v.t;
    const cv::Point2f c = project(Xc);
    if (p.x < 8 || p.y < 8 || p.x > 631 || p.y > 471 || c.x < 8 || c.y < 8 || c.x > 631 || c.y > 471) continue;
    const cv::Rect around(cvRound(p.x) - 5, cvRound(p.y) - 5, 11, 11);
    if (cv::countNonZero(taken(around)) > 0) continue;
    taken(cv::Rect(cvRound(p.x) - 1, cvRound(p.y) - 1, 3, 3)).setTo(255);
    v.prev_depth(cv::Rect(cvRound(p.x) - 1, cvRound(p.y) - 1, 3, 3)).setTo(static_cast<float>(X[2]));
    v.kps.emplace_back(c + cv::Point2f(static_cast<float>(noise(rng)), static_cast<float>(noise(rng))), 7.f);
    v.flow.prev.push_back(p);
    v.flow.valid.push_back(1);
    v.on_walker.push_back(walker);
  }
  return v;
}

std::pair<int, int> removedOnAndOff(const LiftedViews& v, const std::vector<char>& keep) {
  int on = 0, off = 0;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (!keep[i]) (v.on_walker[i] ? on : off)++;
  return {on, off};
}

}  // namespace

TEST(ReprojectionCheck, SeesMotionAlongTheEpipolarLinesThatTheEpipolarDistanceMisses) {
  const LiftedViews v = makeLiftedViews();
  ASSERT_GE(v.kps.size(), 400u);
  DynamicSettings s;
  std::vector<char> keep(v.kps.size(), 1);
  epipolarCheck(v.flow, cv::Mat(), v.kps, keep, s);
  const auto [epi_on, epi_off] = removedOnAndOff(v, keep);
  EXPECT_LT(epi_on, 20) << "a walker moving along the baseline stays on its epipolar lines";
  keep.assign(v.kps.size(), 1);
  const ReprojectionResult r = reprojectionCheck(v.flow, v.prev_depth, cv::Mat(), v.K, cv::Mat(), v.kps, keep, s);
  ASSERT_TRUE(r.checked);
  const auto [on, off] = removedOnAndOff(v, keep);
  EXPECT_GE(on, 57);  // of 60
  EXPECT_LE(off, 4);  // of 400 static
  EXPECT_EQ(r.removed, on + off);
  EXPECT_LT(cv::norm(r.motion.tvec - v.t), 0.002);  // the camera's motion, not the walker's
  cv::Vec3d rv;
  cv::Rodrigues(v.R, rv);
  EXPECT_LT(cv::norm(r.motion.rvec - rv), 0.001);
}

TEST(ReprojectionCheck, JudgesNothingWithoutDepthOrStaticMatches) {
  const LiftedViews v = makeLiftedViews();
  DynamicSettings s;
  std::vector<char> keep(v.kps.size(), 1);
  // No depth in the previous frame.
  const cv::Mat no_depth(480, 640, CV_32F, cv::Scalar(0));
  EXPECT_FALSE(reprojectionCheck(v.flow, no_depth, cv::Mat(), v.K, cv::Mat(), v.kps, keep, s).checked);
  EXPECT_EQ(std::count(keep.begin(), keep.end(), 0), 0);
  // Static points masked in the previous frame: too few for the motion.
  const cv::Mat all(480, 640, CV_8U, cv::Scalar(255));
  EXPECT_FALSE(reprojectionCheck(v.flow, v.prev_depth, all, v.K, cv::Mat(), v.kps, keep, s).checked);
  EXPECT_EQ(std::count(keep.begin(), keep.end(), 0), 0);
}

TEST(ReprojectionCheck, TheCamerasLastMotionWinsOverAWalkerCoveringMostOfTheImage) {
  // 60 walker points and only 30 static ones: the largest consensus is the walker's motion.
  LiftedViews v = makeLiftedViews();
  v.kps.resize(90);
  v.flow.prev.resize(90);
  v.flow.valid.resize(90);
  v.on_walker.resize(90);
  DynamicSettings s;
  std::vector<char> keep(v.kps.size(), 1);
  reprojectionCheck(v.flow, v.prev_depth, cv::Mat(), v.K, cv::Mat(), v.kps, keep, s);
  const auto [ransac_on, ransac_off] = removedOnAndOff(v, keep);
  EXPECT_GE(ransac_off, 10) << "without a prior the near static points are the outliers (far ones fit either)";
  // With the camera's last motion as the prior, a little off (as a constant-velocity prediction is), the static
  // points define the motion and the walker goes.
  cv::Vec3d rv;
  cv::Rodrigues(v.R, rv);
  const RigidMotion prior{rv + cv::Vec3d(0, 0.002, 0), v.t + cv::Vec3d(0.004, -0.002, 0)};
  keep.assign(v.kps.size(), 1);
  const ReprojectionResult r =
      reprojectionCheck(v.flow, v.prev_depth, cv::Mat(), v.K, cv::Mat(), v.kps, keep, s, prior);
  ASSERT_TRUE(r.checked);
  const auto [on, off] = removedOnAndOff(v, keep);
  EXPECT_GE(on, 57);
  EXPECT_LE(off, 1);
  EXPECT_LT(cv::norm(r.motion.tvec - v.t), 0.002);
  // A group of removed points moving alike becomes one moving region around the walker.
  const std::vector<Detection> regions = movingRegions(r, s);
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_EQ(regions[0].class_name, kMovingClass);
  EXPECT_TRUE(isDynamic(regions[0], s));
  int inside = 0;
  for (std::size_t i = 0; i < v.kps.size(); ++i)
    if (v.on_walker[i]) inside += regions[0].box.contains(v.kps[i].pt);
  EXPECT_EQ(inside, 60);
}

TEST(ReprojectionCheck, ScatteredRemovalsMakeNoMovingRegion) {
  ReprojectionResult r;
  r.checked = true;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> ux(0, 640), uy(0, 480), um(-6, 6);
  // 30 removed points, each moving its own way (depth errors, flow failures): no group of 8 alike.
  for (int i = 0; i < 30; ++i) {
    r.removed_points.emplace_back(ux(rng), uy(rng));
    r.removed_motion.emplace_back(um(rng), um(rng));
  }
  DynamicSettings s;
  EXPECT_TRUE(movingRegions(r, s).empty());
  // The control: the same scattered points plus 10 that lie together and move alike make exactly one region, around
  // those 10 (so the empty result above is the grouping's verdict, not an input the function ignores).
  for (int i = 0; i < 10; ++i) {
    r.removed_points.emplace_back(300.f + 12.f * (i % 5), 200.f + 15.f * (i / 5));
    r.removed_motion.emplace_back(4.0f + 0.1f * (i % 3), -2.0f);
  }
  const auto regions = movingRegions(r, s);
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_TRUE(regions[0].box.contains({324.f, 207.f}));
  EXPECT_LT(regions[0].box.area(), 120.f * 80.f);
}

TEST(ReprojectionCheck, KeypointsTheEpipolarCheckRemovedJoinTheMovingRegion) {
  // A walker crossing the epipolar lines: the epipolar check removes its points, so the reprojection check alone
  // has nothing left to group, and the walker's region (and with it its lines and slower parts) was never found.
  const LiftedViews v = makeLiftedViews(/*across=*/true);
  DynamicSettings s;
  std::vector<char> keep(v.kps.size(), 1);
  epipolarCheck(v.flow, cv::Mat(), v.kps, keep, s);
  const auto [epi_on, epi_off] = removedOnAndOff(v, keep);
  ASSERT_GE(epi_on, 55);
  ASSERT_LE(epi_off, 4);
  std::vector<char> removed_before(v.kps.size());
  for (std::size_t i = 0; i < keep.size(); ++i) removed_before[i] = !keep[i];
  std::vector<char> keep_alone = keep;
  const ReprojectionResult alone =
      reprojectionCheck(v.flow, v.prev_depth, cv::Mat(), v.K, cv::Mat(), v.kps, keep_alone, s);
  ASSERT_TRUE(alone.checked);
  EXPECT_TRUE(movingRegions(alone, s).empty());
  const ReprojectionResult r =
      reprojectionCheck(v.flow, v.prev_depth, cv::Mat(), v.K, cv::Mat(), v.kps, keep, s, std::nullopt, removed_before);
  ASSERT_TRUE(r.checked);
  EXPECT_EQ(r.removed, alone.removed) << "the epipolar check's removals are not counted again";
  EXPECT_EQ(keep, keep_alone);
  EXPECT_LT(cv::norm(r.motion.tvec - v.t), 0.002) << "removed points do not estimate the motion";
  const std::vector<Detection> regions = movingRegions(r, s);
  ASSERT_EQ(regions.size(), 1u);
  std::vector<cv::Point2f> walker;
  for (std::size_t i = 0; i < v.kps.size(); ++i)
    if (v.on_walker[i]) walker.push_back(v.kps[i].pt);
  const cv::Rect2f tight = cv::boundingRect(walker);
  int inside = 0;
  for (const auto& p : walker) inside += regions[0].box.contains(p);
  EXPECT_EQ(inside, 60);
  EXPECT_LT(regions[0].box.area(), 1.25 * tight.area()) << "the walker's box, not the static points' around it";
}

TEST(MovingRegions, FlowConditioningTellsEdgesFromCorners) {
  cv::Mat edge(100, 100, CV_8U, cv::Scalar(40));
  edge(cv::Rect(50, 0, 50, 100)).setTo(200);
  EXPECT_LT(flowConditioning(edge, {50, 50}), 0.01);
  cv::Mat corner = edge.clone();
  corner(cv::Rect(0, 50, 100, 50)) = 240 - corner(cv::Rect(0, 50, 100, 50));
  EXPECT_GT(flowConditioning(corner, {50, 50}), 0.5);
  cv::Mat texture(100, 100, CV_8U);
  cv::randu(texture, 0, 255);
  EXPECT_GT(flowConditioning(texture, {50, 50}), 0.5);
  EXPECT_EQ(flowConditioning(cv::Mat(100, 100, CV_8U, cv::Scalar(90)), {50, 50}), 0.0);
  EXPECT_LT(flowConditioning(edge, {1, 98}), 0.01);  // windows clipped at the image border
}

TEST(MovingRegions, AStaticEdgeWhoseFlowSlidAlongItMakesNoRegionButATexturedMoverDoes) {
  // A vertical edge on the left, 2D texture on the right; 12 removed points on each, all moving 5 px alike.
  cv::Mat gray(240, 320, CV_8U, cv::Scalar(60));
  gray(cv::Rect(80, 0, 80, 240)).setTo(180);
  cv::Mat texture = gray(cv::Rect(200, 40, 100, 160));
  cv::randu(texture, 0, 255);
  cv::GaussianBlur(texture, texture, cv::Size(3, 3), 0);
  ReprojectionResult r;
  r.checked = true;
  for (int k = 0; k < 12; ++k) {
    r.removed_points.emplace_back(80.f, 40.f + 12.f * k);  // along the edge
    r.removed_motion.emplace_back(0.f, 5.f);
    r.removed_points.emplace_back(220.f + 6.f * (k % 4), 80.f + 20.f * (k / 4));  // in the texture
    r.removed_motion.emplace_back(5.f, 0.f);
  }
  DynamicSettings s;
  EXPECT_EQ(movingRegions(r, s).size(), 2u) << "without the image both groups move alike";
  const std::vector<Detection> regions = movingRegions(r, s, gray);
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_GT(regions[0].box.x, 190.f);
  s.moving_region_min_conditioning = 0;
  EXPECT_EQ(movingRegions(r, s, gray).size(), 2u);
}

TEST(ReprojectionCheck, LinesOnTheWalkerGoAndStaticLinesSlidingAlongThemselvesStay) {
  LiftedViews v = makeLiftedViews();
  DynamicSettings s;
  std::vector<char> keep(v.kps.size(), 1);
  const ReprojectionResult motion = reprojectionCheck(v.flow, v.prev_depth, cv::Mat(), v.K, cv::Mat(), v.kps, keep, s);
  ASSERT_TRUE(motion.checked);
  auto project = [](const cv::Vec3d& X) {
    return cv::Point2f(static_cast<float>(525 * X[0] / X[2] + 319.5), static_cast<float>(525 * X[1] / X[2] + 239.5));
  };
  // A line from a to b in the previous camera, moved by `step` (previous frame) and seen in the current one; its
  // samples' flow slid along the line by `slide` px (the aperture problem), depth written where the flow lands.
  auto makeLine = [&](cv::Vec3d a, cv::Vec3d b, cv::Vec3d step, float slide, LineFeature& l, FlowTracks& flow) {
    for (int k = 0; k < LineFeature::kSamples; ++k) {
      const cv::Vec3d X = a + (b - a) * (k / 4.0);
      const cv::Point2f c = project(v.R * (X + step) + v.t);
      l.raw_samples[k] = c;
      cv::Point2f dir = project(b) - project(a);
      dir *= 1.0f / static_cast<float>(cv::norm(dir));
      const cv::Point2f p = project(X) + slide * dir;
      v.prev_depth(cv::Rect(cvRound(p.x) - 1, cvRound(p.y) - 1, 3, 3)).setTo(static_cast<float>(X[2]));
      flow.prev.push_back(p);
      flow.valid.push_back(1);
    }
  };
  std::vector<LineFeature> lines(3);
  FlowTracks flow;
  const cv::Vec3d walker_step = v.R.t() * v.t * (4.0 / 3.0);
  makeLine({0.4, -0.3, 2.0}, {0.4, 0.3, 2.0}, walker_step, 0.0f, lines[0], flow);   // vertical, on the walker
  makeLine({-1.0, -0.5, 3.0}, {-0.2, -0.5, 3.0}, {0, 0, 0}, 3.0f, lines[1], flow);  // horizontal, static
  makeLine({-0.8, -0.4, 2.5}, {-0.8, 0.4, 2.5}, {0, 0, 0}, -3.0f, lines[2], flow);  // vertical, static
  std::vector<LineRemoval> removal(lines.size(), LineRemoval::Kept);
  EXPECT_EQ(
      reprojectionCheckLines(lines, flow, v.prev_depth, v.K, cv::Mat(), motion, s, LineEpipolarSettings{}, removal), 1);
  EXPECT_EQ(removal[0], LineRemoval::Epipolar);
  EXPECT_EQ(removal[1], LineRemoval::Kept);
  EXPECT_EQ(removal[2], LineRemoval::Kept);
}

namespace {

// A short sim sequence of a preset with articulated walkers (the kind the sim's boxes and masks cover best).
void renderWalkers(const std::string& preset, double seconds, const fs::path& dir) {
  sim::SimOptions o;
  sim::applyPreset(preset, o);
  o.seconds = seconds;
  o.actors.kind = "articulated";
  sim::renderSequence(o, dir);
}

using test::trackWithSimBoxes;

}  // namespace

TEST(DynamicSystem, OracleBoxesKeepTrackingAccurateWithPeopleWalking) {
  // walking_xyz with the photographed people (large, textured: tracking without removal follows them).
  const fs::path seg_model = test::sharedModel("yolov8n-seg_deq_fp32_640.onnx");
  if (seg_model.empty()) GTEST_SKIP() << "../shared (photos of people, the -seg model) not found";
  test::TempDir dir;
  const fs::path seq = dir.path();
  sim::SimOptions o;
  sim::applyPreset("walking_xyz", o);
  o.seconds = 2.0;
  o.person_images = test::sharedDir() / "images";
  o.seg_model = seg_model;
  sim::renderSequence(o, seq);
  const auto ds = TumDataset::open(seq);
  const auto detections = DetectionsFile::read(seq / "detections.txt");
  auto run = [&](bool dynamic) {
    SystemSettings settings;
    settings.deterministic = true;
    settings.dynamic.enabled = dynamic;
    System system(settings);
    int removed = 0;
    for (std::size_t i = 0; i < ds.size(); ++i)
      removed += trackWithSimBoxes(system, ds, detections, i).removed_by_regions;
    system.shutdown();
    const Trajectory trajectory = system.cameraTrajectory();
    EXPECT_EQ(system.stats().frames, ds.size());
    if (dynamic) {
      EXPECT_GT(removed, 0);
      // The map starts on the second frame, the first one the geometric checks could see.
      EXPECT_FALSE(trajectory.empty());
      if (!trajectory.empty()) {
        EXPECT_EQ(trajectory.front().timestamp, ds.load(1).timestamp);
      }
    }
    return computeAte(readTrajectory(seq / "groundtruth.txt"), system.cameraTrajectory()).stats.rmse;
  };
  const double with = run(true), without = run(false);
  std::printf("walking_xyz 2 s: ATE %.4f m with removal, %.4f m without\n", with, without);
  EXPECT_LT(with, 0.006);  // measured 3.2 mm (without removal 483 mm)
  EXPECT_GT(without, 5 * with) << "a scene where removal matters";
}

TEST(DynamicSystem, BoxesRefinedByDepthKeepTheBackgroundAndStillRemoveThePeople) {
  // The sim's ground-truth masks tell which keypoints lie on people.
  test::TempDir dir;
  renderWalkers("walking_xyz", 1.0, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const auto detections = DetectionsFile::read(dir.path() / "detections.txt");
  struct Count {
    int static_points = 0, static_in_regions = 0, static_kept = 0, people = 0, people_kept = 0, reextracted = 0;
  };
  auto run = [&](double margin_m) {
    SystemSettings settings;
    settings.deterministic = true;
    settings.collect_removal_details = true;
    settings.dynamic.box_depth_margin_m = margin_m;
    // Without moving regions: they are held as detections, and would make the boxes (and so the re-extractions)
    // depend on each run's own geometric checks.
    settings.dynamic.moving_region_min_points = 0;
    System system(settings);
    Count c;
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const TrackOutput out = trackWithSimBoxes(system, ds, detections, i);
      c.reextracted += out.reextracted;
      const cv::Mat truth =
          cv::imread((dir.path() / "masks" / ds.record(i).rgb.filename()).string(), cv::IMREAD_UNCHANGED);
      EXPECT_FALSE(truth.empty());
      if (truth.empty()) continue;
      for (std::size_t k = 0; k < out.raw_points.size(); ++k) {
        const bool person = inMask(truth, out.raw_points[k]);
        c.static_points += !person;
        c.static_in_regions += !person && out.removal[k] == KeypointFate::InRegion;
        c.static_kept += !person && out.removal[k] == KeypointFate::Kept;
        c.people += person;
        c.people_kept += person && out.removal[k] == KeypointFate::Kept;
      }
    }
    system.shutdown();
    return c;
  };
  const Count boxes = run(0.0), refined = run(0.5);
  std::printf(
      "walking_xyz 1 s: static keypoints removed by regions %d of %d (whole boxes), %d of %d (refined); "
      "keypoints on people kept %d of %d, %d of %d\n",
      boxes.static_in_regions, boxes.static_points, refined.static_in_regions, refined.static_points, boxes.people_kept,
      boxes.people, refined.people_kept, refined.people);
  std::printf("static keypoints kept %d / %d, frames re-extracted %d / %d\n", boxes.static_kept, refined.static_kept,
              boxes.reextracted, refined.reextracted);
  ASSERT_GT(boxes.static_in_regions, 0);
  ASSERT_GT(refined.people, 0);
  // Re-extraction is decided on the whole boxes in both, so the refinement can only give keypoints back.
  EXPECT_EQ(refined.reextracted, boxes.reextracted);
  EXPECT_LT(double(refined.static_in_regions) / refined.static_points,
            0.9 * double(boxes.static_in_regions) / boxes.static_points);
  EXPECT_GT(refined.static_kept, boxes.static_kept);
  EXPECT_LT(double(refined.people_kept) / refined.people, 0.02);
}

TEST(DynamicSystem, SettingsFilesCarryTheBoxRefinementAndReextraction) {
  test::TempDir dir;
  SystemSettings s;
  s.dynamic.box_depth_margin_m = 0.3;
  s.dynamic.box_depth_edge_px = 4;
  s.dynamic.reextract_below = 300;
  s.dynamic.moving_region_epipolar = false;
  s.dynamic.moving_region_min_conditioning = 0.35;
  s.lines.keyframe_after_frames = 9;
  {
    std::ofstream f(dir.path() / "s.yaml");
    f << s.toYaml();
  }
  const SystemSettings r = SystemSettings::load(dir.path() / "s.yaml");
  EXPECT_DOUBLE_EQ(r.dynamic.box_depth_margin_m, 0.3);
  EXPECT_EQ(r.dynamic.box_depth_edge_px, 4);
  EXPECT_EQ(r.dynamic.reextract_below, 300);
  EXPECT_FALSE(r.dynamic.moving_region_epipolar);
  EXPECT_DOUBLE_EQ(r.dynamic.moving_region_min_conditioning, 0.35);
  EXPECT_EQ(r.lines.keyframe_after_frames, 9);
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
