// Feature-aware line assistance: the score (Eq. 1) and its calibration, LSD lines with samples and 3D fit, line
// matching, dynamic removal of lines, line residuals in pose-only optimisation, points-only global BA, and the
// system in never / always / aware.
#include <gtest/gtest.h>

#include <map>

#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "aware/feature_quality.hpp"
#include "dynamic/detections_file.hpp"
#include "dynamic/line_filter.hpp"
#include "eval/ate.hpp"
#include "feature/line_extractor.hpp"
#include "feature/orb_extractor.hpp"
#include "helpers/sensor.hpp"
#include "helpers/sim_boxes.hpp"
#include "helpers/temp_dir.hpp"
#include "ilslam/system.hpp"
#include "io/trajectory_io.hpp"
#include "io/tum_dataset.hpp"
#include "map/map.hpp"
#include "match/line_matcher.hpp"
#include "optimize/bundle_adjustment.hpp"
#include "optimize/pose_optimizer.hpp"
#include "sim/sequence.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

SensorModel lineSensor() { return test::fr3Sensor(); }

// A grey image with dark bars: horizontal ones at the given rows, over a faint texture (for optical flow).
cv::Mat barsImage(int shift_x = 0, int bar_shift_y = 0) {
  cv::Mat img(480, 640, CV_8U);
  cv::RNG rng(3);
  cv::Mat noise(480 + 40, 640 + 40, CV_8U);
  rng.fill(noise, cv::RNG::UNIFORM, 150, 210);
  cv::GaussianBlur(noise, noise, cv::Size(5, 5), 1.5);
  noise(cv::Rect(20 - shift_x, 20, 640, 480)).copyTo(img);
  cv::rectangle(img, cv::Rect(100 + shift_x, 100, 300, 12), cv::Scalar(30), -1);                // static bar
  cv::rectangle(img, cv::Rect(150 + shift_x, 300 + bar_shift_y, 320, 12), cv::Scalar(40), -1);  // maybe moving
  return img;
}

std::vector<cv::Point2f> gridPoints(int step) {
  std::vector<cv::Point2f> pts;
  for (int y = step; y < 480; y += step)
    for (int x = step; x < 640; x += step) pts.emplace_back(static_cast<float>(x), static_cast<float>(y));
  return pts;
}

// A sim preset with articulated people only (no segmentation model needed to render), into dir.
void renderArticulated(const std::string& preset, double seconds, const fs::path& dir) {
  sim::SimOptions o;
  sim::applyPreset(preset, o);
  o.seconds = seconds;
  o.person_images.clear();
  sim::renderSequence(o, dir);
}

using test::trackSequenceWithSimBoxes;

// Keyframes a deterministic run makes on a rendered sequence with the sim's boxes, `configure` applied to the
// settings first.
template <typename Configure>
std::size_t keyframesWithSimBoxes(const TumDataset& ds, const DetectionsFile& dets, Configure configure) {
  SystemSettings s;
  s.deterministic = true;
  configure(s);
  System system(s);
  trackSequenceWithSimBoxes(system, ds, dets, [](const TrackOutput&) {});
  return system.stats().keyframes;
}

}  // namespace

TEST(FeatureQuality, EvenSpreadScoresHigherThanClusteredAndEmptyCellsCountZero) {
  FeatureQualitySettings s;
  s.c_base = 20;
  const auto even = computeFeatureQuality(gridPoints(16), cv::Size(640, 480), s);
  for (double sigma : even.sigma) EXPECT_NEAR(sigma, 0.0, 0.35);  // a regular grid: nearly the same count per bin
  std::vector<cv::Point2f> clustered;
  for (const auto& p : gridPoints(16)) clustered.emplace_back(p.x * 0.2f, p.y * 0.2f);  // all in the first cell
  const auto cl = computeFeatureQuality(clustered, cv::Size(640, 480), s);
  for (int i = 1; i < FeatureQuality::kG; ++i) EXPECT_EQ(cl.counts[i], 0);
  EXPECT_EQ(cl.counts[0], static_cast<int>(clustered.size()));
  // Only cell 0 contributes: (c_0 / c_base + 1 / (1 + sigma_0)) / 9.
  EXPECT_NEAR(cl.score, (cl.counts[0] / 20.0 + 1.0 / (1.0 + cl.sigma[0])) / 9.0, 1e-12);
  // The same number of points spread evenly scores higher than clustered.
  EXPECT_GT(even.score, cl.score);
  // Clustered within a cell raises its sigma: half the bins empty.
  std::vector<cv::Point2f> half;
  for (const auto& p : gridPoints(8))
    if (p.x < 106 && p.y < 160) half.push_back(p);  // the left half of cell 0: half its bins empty
  const auto hq = computeFeatureQuality(half, cv::Size(640, 480), s);
  EXPECT_GT(hq.sigma[0], 0.5);
  EXPECT_EQ(computeFeatureQuality({}, cv::Size(640, 480), s).score, 0.0);
}

TEST(FeatureQuality, ModeFollowsTheThresholdOnlyWhenAware) {
  EXPECT_EQ(decideMode(LineUse::Aware, 1.0, 1.5), FeatureMode::PointLine);
  EXPECT_EQ(decideMode(LineUse::Aware, 1.5, 1.5), FeatureMode::Point);  // Q >= th: points suffice
  EXPECT_EQ(decideMode(LineUse::Never, 0.1, 1.5), FeatureMode::Point);
  EXPECT_EQ(decideMode(LineUse::Always, 9.0, 1.5), FeatureMode::PointLine);
  EXPECT_EQ(parseLineUse("aware"), LineUse::Aware);
  EXPECT_THROW(parseLineUse("sometimes"), std::invalid_argument);
}

TEST(FeatureQuality, CalibrationTakesTheMinimaSoNoCalibrationFrameIsPointLine) {
  FeatureQualitySettings s;
  std::vector<FeatureQuality> frames;
  for (int step : {16, 20, 24, 18}) frames.push_back(computeFeatureQuality(gridPoints(step), cv::Size(640, 480), s));
  frames.push_back(FeatureQuality{});  // a frame without keypoints is skipped
  const AwareCalibration c = calibrateFeatureQuality(frames);
  EXPECT_EQ(c.frames, 4u);
  EXPECT_NEAR(c.c_base, frames[2].meanCount(), 1e-12);  // step 24: the fewest points
  double min_q = 1e9;
  for (int i = 0; i < 4; ++i) min_q = std::min(min_q, frames[i].scoreWith(c.c_base));
  EXPECT_NEAR(c.threshold, min_q, 1e-12);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(decideMode(LineUse::Aware, frames[i].scoreWith(c.c_base), c.threshold), FeatureMode::Point);
  EXPECT_THROW(calibrateFeatureQuality({FeatureQuality{}}), std::invalid_argument);
}

TEST(LineExtractor, FindsTheBarEdgesWithFiveSamplesAndADescriptor) {
  const PinholeCamera cam = lineSensor().camera;
  LineSettings ls;
  LineExtractor ex(ls, cam);
  const auto lines = ex.extract(barsImage());
  ASSERT_GE(lines.size(), 4u);  // two long edges per bar
  int long_horizontal = 0;
  for (const auto& l : lines) {
    EXPECT_GE(l.length, ls.min_length_px);
    EXPECT_GT(l.response, 10.0f);
    EXPECT_NEAR(cv::norm(l.raw_samples[2] - 0.5f * (l.raw_samples[0] + l.raw_samples[4])), 0.0, 1e-3);
    EXPECT_NEAR(cv::norm(l.raw_samples[1] - 0.75f * l.raw_samples[0] - 0.25f * l.raw_samples[4]), 0.0, 1e-3);
    if (l.length > 250 && std::abs(std::sin(l.angle)) < 0.05) ++long_horizontal;
  }
  EXPECT_GE(long_horizontal, 4);
  // Opposite edges of a bar have opposite polarity: their directed angles differ by pi, so they never match.
  LineFeature a = lines[0], b = lines[0];
  b.angle = static_cast<float>(a.angle + CV_PI);
  EXPECT_TRUE(std::isinf(lineDescriptorDistance(a, b, ls)));
  EXPECT_NEAR(lineDescriptorDistance(a, a, ls), 0.0, 1e-12);
  EXPECT_THROW(ex.extract(cv::Mat(10, 10, CV_32F)), std::invalid_argument);
}

TEST(LineExtractor, FitsThe3DLineFromValidDepthOnly) {
  const SensorModel s = lineSensor();
  LineExtractor ex(LineSettings{}, s.camera);
  LineFeature l;
  l.s = cv::Point2f(100, 200);
  l.e = cv::Point2f(500, 260);
  l.raw_samples = segmentSamples(l.s, l.e);
  // A plane tilted in depth, z = 1.5 + 0.3 x: along the ray of pixel u, z = 1.5 / (1 - 0.3 (u - cx) / fx).
  auto planeDepth = [&](double u) { return 1.5 / (1.0 - 0.3 * (u - s.camera.cx) / s.camera.fx); };
  cv::Mat depth(480, 640, CV_32F);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) depth.at<float>(v, u) = static_cast<float>(planeDepth(u));
  ex.attachDepth(l, depth);
  ASSERT_TRUE(l.has_3d);
  EXPECT_EQ(l.depth_samples, 5);
  // The median depth of the 3 x 3 neighbourhood (a smooth surface): within a pixel's worth of the plane.
  EXPECT_NEAR(l.Pc_s.z(), planeDepth(100), 0.01);
  EXPECT_NEAR(l.Pc_e.z(), planeDepth(500), 0.01);
  const Eigen::Vector2d ps = s.camera.project(l.Pc_s), pe = s.camera.project(l.Pc_e);
  EXPECT_NEAR(ps.x(), 100, 0.5);
  EXPECT_NEAR(pe.y(), 260, 0.5);
  // Depth only around S and Q1: not well separated, no 3D line.
  cv::Mat sparse(480, 640, CV_32F, cv::Scalar(0));
  depth(cv::Rect(0, 0, 250, 480)).copyTo(sparse(cv::Rect(0, 0, 250, 480)));
  LineFeature m = l;
  ex.attachDepth(m, sparse);
  EXPECT_EQ(m.depth_samples, 2);
  EXPECT_FALSE(m.has_3d);
  // No depth at all.
  ex.attachDepth(m, cv::Mat(480, 640, CV_32F, cv::Scalar(0)));
  EXPECT_FALSE(m.has_3d);
}

TEST(LineDynamicRemoval, ThreeSamplesInADynamicRegionRemoveALine) {
  LineFeature l;
  for (int k = 0; k < 5; ++k) l.raw_samples[k] = cv::Point2f(100.0f + 50 * k, 200);
  cv::Mat mask(480, 640, CV_8U, cv::Scalar(0));
  mask(cv::Rect(180, 150, 200, 100)).setTo(255);  // covers the samples at x = 200, 250, 300
  EXPECT_EQ(samplesInMask(l, mask), 3);
  mask.setTo(0);
  mask(cv::Rect(180, 150, 90, 100)).setTo(255);  // x = 200, 250
  EXPECT_EQ(samplesInMask(l, mask), 2);
}

TEST(LineDynamicRemoval, EpipolarCheckRemovesAMovingLineAndKeepsStaticOnesWithOtherEndpoints) {
  // Camera translating sideways: F = K^-T [t]x K^-1 with t = x, epipolar lines horizontal.
  const SensorModel s = lineSensor();
  const cv::Matx33d K = s.camera.cameraMatrix();
  const cv::Matx33d tx(0, 0, 0, 0, 0, -1, 0, 1, 0);
  EpipolarResult model;
  model.outcome = EpipolarOutcome::Checked;
  model.F = K.inv().t() * tx * K.inv();
  DynamicSettings dyn;
  auto lineAt = [](float x0, float x1, float y) {
    LineFeature l;
    l.raw_samples = segmentSamples(cv::Point2f(x0, y), cv::Point2f(x1, y));
    return l;
  };
  // Static line: its samples move along the epipolar lines (any amount: parallax or the flow sliding along the
  // edge). In the current frame LSD cut it longer than in the previous one: the samples differ, and still match.
  std::vector<LineFeature> lines{lineAt(100, 420, 120), lineAt(150, 470, 300), lineAt(200, 220, 50)};
  FlowTracks flow;
  for (std::size_t i = 0; i < lines.size(); ++i)
    for (int k = 0; k < 5; ++k) {
      cv::Point2f p = lines[i].raw_samples[k];
      const float dx = 6.0f + 3.0f * k;  // a slide that grows along the line
      p.x -= dx;
      if (i == 1) p.y -= 4.0f;  // the second line moved down by 4 px: off its epipolar lines
      flow.prev.push_back(p);
      flow.valid.push_back(1);
    }
  flow.valid[2 * 5 + 0] = flow.valid[2 * 5 + 1] = flow.valid[2 * 5 + 2] = 0;  // third: too few tracked samples
  std::vector<LineRemoval> removal(lines.size(), LineRemoval::Kept);
  EXPECT_EQ(epipolarCheckLines(lines, flow, model, dyn, LineEpipolarSettings{}, removal), 1);
  EXPECT_EQ(removal[0], LineRemoval::Kept);
  EXPECT_EQ(removal[1], LineRemoval::Epipolar);
  EXPECT_EQ(removal[2], LineRemoval::Kept);
  // Lines steep to the epipolar direction cannot be judged (aperture): a vertical line is kept whatever its flow.
  std::vector<LineFeature> vertical{lineAt(0, 0, 0)};
  for (int k = 0; k < 5; ++k) vertical[0].raw_samples[k] = cv::Point2f(300, 100.0f + 40 * k);
  FlowTracks vflow;
  for (const auto& p : vertical[0].raw_samples) vflow.prev.push_back(p + cv::Point2f(0, 5)), vflow.valid.push_back(1);
  std::vector<LineRemoval> vr(1, LineRemoval::Kept);
  EXPECT_EQ(epipolarCheckLines(vertical, vflow, model, dyn, LineEpipolarSettings{}, vr), 0);
}

TEST(LineDynamicRemoval, RealFlowOnImagesKeepsTheStaticBarAndRemovesTheMovedOne) {
  // The whole image shifts 4 px (a homography: the Degenerate branch); the lower bar also moves down 5 px.
  const cv::Mat prev = barsImage(0, 0), cur = barsImage(4, 5);
  LineExtractor ex(LineSettings{}, lineSensor().camera);
  const auto lines = ex.extract(cur);
  DynamicSettings dyn;
  std::vector<char> keep;
  OrbExtractor orb;
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  orb.extract(cur, kps, desc);
  keep.assign(kps.size(), 1);
  const EpipolarResult model = epipolarCheck(prev, cv::Mat(), cur, kps, keep, dyn);
  ASSERT_TRUE(model.outcome == EpipolarOutcome::Degenerate || model.outcome == EpipolarOutcome::Checked)
      << toString(model.outcome);
  const FlowTracks flow = trackToPreviousFrame(prev, cur, lineSamplePoints(lines));
  std::vector<LineRemoval> removal(lines.size(), LineRemoval::Kept);
  epipolarCheckLines(lines, flow, model, dyn, LineEpipolarSettings{}, removal);
  int upper_kept = 0, upper = 0, lower_removed = 0, lower = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].length < 250 || std::abs(std::sin(lines[i].angle)) > 0.05) continue;
    const float y = lines[i].raw_samples[2].y;
    if (y < 200) ++upper, upper_kept += removal[i] == LineRemoval::Kept;
    else ++lower, lower_removed += removal[i] == LineRemoval::Epipolar;
  }
  ASSERT_GE(upper, 2);
  ASSERT_GE(lower, 2);
  EXPECT_EQ(upper_kept, upper);
  // The moved bar is found; an edge whose flow window mixes the bar's and the background's motion fails the
  // forward-backward check on most samples and is then kept for want of evidence.
  EXPECT_GE(lower_removed, 1);
}

TEST(LineMatcher, MatchesAProjectedMapLineToItsObservationWithRatioTest) {
  const SensorModel s = lineSensor();
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  auto observe = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, float response) {
    LineFeature l;
    const Eigen::Vector2d pa = s.camera.project(a), pb = s.camera.project(b);
    l.s = cv::Point2f(static_cast<float>(pa.x()), static_cast<float>(pa.y()));
    l.e = cv::Point2f(static_cast<float>(pb.x()), static_cast<float>(pb.y()));
    l.length = static_cast<float>(cv::norm(l.e - l.s));
    l.angle = static_cast<float>(std::atan2(l.e.y - l.s.y, l.e.x - l.s.x));
    l.response = response;
    return l;
  };
  const Eigen::Vector3d a(-0.3, -0.2, 2.0), b(0.4, -0.1, 2.2), c(-0.2, 0.3, 1.8), d(-0.2, -0.2, 1.7);
  std::vector<LineFeature> obs{observe(c, d, 60), observe(a, b, 80)};
  obs[1].s += cv::Point2f(3, 2);  // a little off, and cut shorter by LSD
  obs[1].e = obs[1].s + 0.7f * (obs[1].e - obs[1].s);
  obs[1].length *= 0.7f;
  auto ml = std::make_shared<MapLine>(1, a, b, 0, 80.0f);
  auto other = std::make_shared<MapLine>(2, c, d, 0, 60.0f);
  LineSettings ls;
  auto m = matchLinesByProjection(obs, {}, T, s, {ml, other}, ls, ls.window_px);
  EXPECT_EQ(m[1], 0);
  EXPECT_EQ(m[0], 1);
  // Two identical observations of the same line: ambiguous, the ratio test refuses.
  std::vector<LineFeature> twice{observe(a, b, 80), observe(a, b, 80)};
  m = matchLinesByProjection(twice, {}, T, s, {ml}, ls, ls.window_px);
  EXPECT_EQ(m[0], -1);
  EXPECT_EQ(m[1], -1);
  // Out of the window: no match.
  Eigen::Isometry3d moved = T;
  moved.translation().y() = 0.1;  // ~27 px at 2 m
  m = matchLinesByProjection(obs, {}, moved, s, {ml}, ls, ls.window_px);
  EXPECT_EQ(m[1], -1);
}

TEST(LineOptimisation, PoseFromFewPointsAndManyLinesForBothResidualKinds) {
  const SensorModel s = lineSensor();
  Eigen::Isometry3d T_true = Eigen::Isometry3d::Identity();
  T_true.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.3, 1, 0.1).normalized()).toRotationMatrix();
  T_true.translation() = Eigen::Vector3d(0.1, -0.05, 0.2);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-1.0, 1.0), uz(1.5, 3.5);
  for (const auto kind : {LineResidualKind::InfiniteLine, LineResidualKind::Endpoints}) {
    // Four points (too few alone for the 4-round optimisation to be trusted), 25 lines.
    std::vector<cv::KeyPoint> keys;
    std::vector<float> depth;
    std::vector<Eigen::Vector3d> world;
    while (keys.size() < 4) {
      const Eigen::Vector3d pc(ux(rng), ux(rng) * 0.7, uz(rng));
      const Eigen::Vector2d uv = s.camera.project(pc);
      if (!s.inImage(uv.x(), uv.y())) continue;
      keys.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()), 31.f);
      depth.push_back(static_cast<float>(pc.z()));
      world.push_back(T_true.inverse() * pc);
    }
    Frame f(0, 0.0, keys, cv::Mat::zeros(4, 32, CV_8U), depth, &s);
    for (std::size_t i = 0; i < keys.size(); ++i) f.points[i] = std::make_shared<MapPoint>(i, world[i], nullptr);
    std::vector<LineFeature> lines;
    std::vector<MapLinePtr> maplines;
    while (lines.size() < 25) {
      const Eigen::Vector3d a(ux(rng), ux(rng) * 0.7, uz(rng)),
          b = a + Eigen::Vector3d(ux(rng), ux(rng), ux(rng) * 0.3) * 0.5;
      const Eigen::Vector2d pa = s.camera.project(a), pb = s.camera.project(b);
      if (!s.inImage(pa.x(), pa.y()) || !s.inImage(pb.x(), pb.y()) || (pa - pb).norm() < 40) continue;
      LineFeature l;
      l.s = cv::Point2f(static_cast<float>(pa.x()), static_cast<float>(pa.y()));
      l.e = cv::Point2f(static_cast<float>(pb.x()), static_cast<float>(pb.y()));
      lines.push_back(l);
      maplines.push_back(std::make_shared<MapLine>(lines.size(), T_true.inverse() * a, T_true.inverse() * b, 0, 50.f));
    }
    f.setLines(lines);
    for (std::size_t i = 0; i < lines.size(); ++i) f.line_matches[i] = maplines[i];
    Eigen::Isometry3d start = T_true;
    start.translation() += Eigen::Vector3d(0.03, -0.02, 0.03);
    start.linear() = Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitX()).toRotationMatrix() * start.linear();
    f.T_cw = start;
    LineOptimisation lo;
    lo.kind = kind;
    const int inliers = optimizePose(f, lo);
    EXPECT_EQ(inliers, 29) << toString(kind);
    EXPECT_LT((f.T_cw.translation() - T_true.translation()).norm(), 1e-3) << toString(kind);
    EXPECT_LT(Eigen::AngleAxisd(f.T_cw.linear() * T_true.linear().transpose()).angle(), 1e-3) << toString(kind);
  }
}

TEST(BundleAdjustment, GlobalProblemIsPointsOnlyWhileTheLocalWindowHasLines) {
  const SensorModel s = lineSensor();
  Map map;
  std::vector<cv::KeyPoint> keys{cv::KeyPoint(320, 240, 31.f), cv::KeyPoint(100, 100, 31.f)};
  std::vector<KeyFramePtr> kfs;
  for (int k = 0; k < 3; ++k) {
    Frame f(k, k, keys, cv::Mat::zeros(2, 32, CV_8U), {2.0f, 2.0f}, &s);
    f.T_cw.translation() = Eigen::Vector3d(0.05 * k, 0, 0);
    LineFeature l;
    l.s = cv::Point2f(200, 200);
    l.e = cv::Point2f(400, 210);
    f.setLines({l});
    kfs.push_back(std::make_shared<KeyFrame>(map.nextKeyFrameId(), f));
    map.addKeyFrame(kfs.back());
  }
  auto p = std::make_shared<MapPoint>(map.nextMapPointId(), Eigen::Vector3d(0, 0, 2), kfs[0].get());
  auto ml = std::make_shared<MapLine>(map.nextMapLineId(), Eigen::Vector3d(-0.5, -0.1, 2),
                                      Eigen::Vector3d(0.3, -0.1, 2), 0, 50.f);
  for (auto& kf : kfs) {
    p->addObservation(kf.get(), 0);
    kf->addMapPoint(p, 0);
    ml->addObservation(kf.get(), 0);
    kf->addMapLine(ml, 0);
  }
  map.addMapPoint(p);
  map.addMapLine(ml);
  for (auto& kf : kfs) kf->updateConnections();
  const BundleProblem global = buildGlobalProblem(map);
  EXPECT_EQ(global.free_keyframes.size(), 3u);
  EXPECT_EQ(global.points.size(), 1u);
  EXPECT_TRUE(global.lines.empty());
  const BundleProblem local = buildLocalWindow(kfs[2].get(), 20, true);
  EXPECT_EQ(local.lines.size(), 1u);
  EXPECT_TRUE(buildLocalWindow(kfs[2].get(), 20, false).lines.empty());
  // Running the global problem leaves the map line untouched.
  const Eigen::Vector3d before = ml->start();
  const BundleResult r = runBundleAdjustment(global, map, nullptr);
  EXPECT_EQ(r.line_observations, 0);
  EXPECT_EQ(ml->start(), before);
  const BundleResult rl = runBundleAdjustment(local, map, nullptr);
  EXPECT_EQ(rl.line_observations, 3);
}

TEST(LineSettingsFile, ReadsTheLinesMapAndNamesBadValues) {
  test::TempDir dir;
  const auto good = dir.path() / "good.yaml";
  std::ofstream(good) << "camera:\n  name: fr3\n  width: 640\n  height: 480\n  fx: 535.4\n  fy: 539.2\n  cx: 320.1\n  "
                         "cy: 247.6\nlines:\n  use: always\n  c_base: 80\n  threshold: 1.2\n  residual: endpoints\n";
  const SystemSettings s = SystemSettings::load(good);
  EXPECT_EQ(s.line_use, LineUse::Always);
  EXPECT_DOUBLE_EQ(s.quality.c_base, 80);
  EXPECT_DOUBLE_EQ(s.quality.threshold, 1.2);
  EXPECT_EQ(s.line_optimisation.kind, LineResidualKind::Endpoints);
  const auto bad = dir.path() / "bad.yaml";
  std::ofstream(bad) << "camera:\n  name: fr3\n  width: 640\n  height: 480\n  fx: 535.4\n  fy: 539.2\n  cx: 320.1\n  "
                        "cy: 247.6\nlines:\n  use: sometimes\n";
  try {
    SystemSettings::load(bad);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.yaml:10"), std::string::npos) << msg;
    EXPECT_NE(msg.find("never, always, aware"), std::string::npos) << msg;
  }
}

TEST(LinesSystem, LowTextureWithPeopleTracksWithLinesAndNeverMode) {
  test::TempDir dir;
  sim::SimOptions o;
  sim::applyPreset("lowtex_walking", o);
  o.seconds = 4.0;
  sim::renderSequence(o, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const DetectionsFile dets = DetectionsFile::read(dir.path() / "detections.txt");
  const Trajectory gt = readTrajectory(dir.path() / "groundtruth.txt");
  std::map<LineUse, double> ate_of;
  for (const auto use : {LineUse::Always, LineUse::Never, LineUse::Aware}) {
    SystemSettings settings;
    settings.camera.distortion = {0, 0, 0, 0, 0};
    settings.deterministic = true;
    settings.line_use = use;
    System system(settings);
    std::size_t point_line = 0, with_line_inliers = 0;
    trackSequenceWithSimBoxes(system, ds, dets, [&](const TrackOutput& out) {
      point_line += out.mode == FeatureMode::PointLine;
      with_line_inliers += out.line_inliers > 0;
      if (use == LineUse::Never) {
        EXPECT_EQ(out.lines_extracted, 0);
      }
    });
    const auto st = system.stats();
    if (use == LineUse::Never) {
      EXPECT_EQ(point_line, 0u);
    }
    if (use == LineUse::Always) {
      EXPECT_EQ(point_line, st.frames);
      EXPECT_GE(with_line_inliers, st.frames * 8 / 10);  // lines take part in most frames' poses
      EXPECT_GT(st.map_lines, 0u);
      EXPECT_GE(st.frames_tracked, st.frames * 97 / 100);
    }
    // Few corners on the plain walls: the score sends (nearly) every frame to Point-Line mode.
    if (use == LineUse::Aware) {
      EXPECT_GE(point_line, st.frames * 9 / 10);
    }
    const AteResult ate = computeAte(gt, system.cameraTrajectory());
    std::printf("lowtex_walking 4 s, lines %s: %zu of %zu frames Point-Line, %zu tracked, ATE %.4f m\n", toString(use),
                point_line, st.frames, st.frames_tracked, ate.stats.rmse);
    ate_of[use] = ate.stats.rmse;
  }
  // Measured: always and aware 11.5 mm, never 18.9 mm (14.0 before the bound on pose jumps and the decaying
  // predicted velocity; docs/generalisation.md). The first seconds, two people crossing close to the camera, are
  // the hardest of the sequence; docs/lines.md has the whole of it. Lines must beat points here.
  EXPECT_LT(ate_of[LineUse::Always], 0.015);
  EXPECT_LT(ate_of[LineUse::Aware], 0.015);
  EXPECT_LT(ate_of[LineUse::Never], 0.021);
  EXPECT_LT(ate_of[LineUse::Aware], ate_of[LineUse::Never]);
  EXPECT_LT(ate_of[LineUse::Always], ate_of[LineUse::Never]);
}

TEST(LineExtractor, StepEdgesComeOutWhereTheyAreAtFullAndHalfResolution) {
  // A vertical step between columns 299 and 300: the edge is at x = 299.5 (pixel centres at integers).
  cv::Mat img(480, 640, CV_8U, cv::Scalar(50));
  img(cv::Rect(300, 0, 340, 480)).setTo(200);
  for (bool half : {false, true}) {
    LineSettings ls;
    ls.half_resolution = half;
    const auto lines = LineExtractor(ls, lineSensor().camera).extract(img);
    ASSERT_FALSE(lines.empty());
    EXPECT_NEAR(lines[0].s.x, 299.5, 0.06) << (half ? "half" : "full");
    EXPECT_NEAR(lines[0].e.x, 299.5, 0.06) << (half ? "half" : "full");
  }
}

TEST(LinesSystem, LinesExtractedAheadOfTheDetectorGiveTheSameResult) {
  // With a detector, a frame that will likely need lines extracts them while the detector runs; feeding the same
  // detections from outside takes the other path (lines after the decision). Both must give the same trajectory.
  const fs::path model = test::sharedModel("yolov8n_deq_fp32_320.onnx");
  if (model.empty()) GTEST_SKIP() << "../shared/models/yolov8n_deq_fp32_320.onnx not found";
  test::TempDir dir;
  renderArticulated("walking_xyz", 1.0, dir.path());
  const auto ds = TumDataset::open(dir.path());
  auto run = [&](bool with_detector, std::vector<std::vector<Detection>>& dets) {
    SystemSettings s;
    s.deterministic = true;
    s.line_use = LineUse::Always;
    s.collect_removal_details = true;
    if (with_detector) s.detector.model = model;
    else s.dynamic.hold_frames = 0;  // the detections recorded already include the held ones
    System system(s);
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const RgbdFrame f = ds.load(i);
      FrameInput in;
      if (!with_detector) in.detections = &dets[i];
      const TrackOutput out = system.track(f.rgb, f.depth, f.timestamp, in);
      if (with_detector) dets.push_back(out.detections);
      EXPECT_GT(out.lines_extracted, 0);
    }
    system.shutdown();
    return system.cameraTrajectory();
  };
  std::vector<std::vector<Detection>> dets;
  const Trajectory early = run(true, dets), late = run(false, dets);
  ASSERT_EQ(early.size(), late.size());
  for (std::size_t i = 0; i < early.size(); ++i) EXPECT_EQ(early[i].translation, late[i].translation) << i;
}

TEST(LinesSystem, KeyframesAreMadeForLinesOnlyOncePointLineModeHasLasted) {
  // lines.keyframe_after_frames: a Point-Line frame with too few map lines asks for a keyframe only once the mode
  // has lasted that many frames, so that a score dipping below the threshold for a frame or two leaves no extra
  // keyframe, while a lasting stretch (lines in every frame here) still gets the keyframes its map lines come from.
  // The requests need many lines a keyframe would map and few map lines tracked: many of the office's lines are
  // farther than the default 3 m (never mapped), so the threshold is 8 m, and a 1 px search window keeps map lines
  // from being found, as when the camera turns to new structure. (Until far lines stopped counting, lowtex_walking
  // at the defaults made these requests; now it makes none there.)
  test::TempDir dir;
  renderArticulated("walking_xyz", 3.0, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const DetectionsFile dets = DetectionsFile::read(dir.path() / "detections.txt");
  auto keyframes = [&](int after_frames) {
    return keyframesWithSimBoxes(ds, dets, [&](SystemSettings& s) {
      s.line_use = LineUse::Always;
      s.lines.keyframe_after_frames = after_frames;
      s.depth_threshold_m = 8.0;
      s.lines.window_px = 1.0;
    });
  };
  // Lines in every frame: Point-Line mode lasts from the first frame, so with N = 20 the first 20 frames, where the
  // map has the fewest lines, make no keyframes for lines; N = 0 and N = infinity bracket it (measured 14 / 13 /
  // 13 since keyframes closer than the virtual stereo baseline triangulate nothing, which makes the points ask for
  // keyframes more often; 15 / 14 / 11 before), and an N that behaved as 0 gives the upper bracket.
  const auto immediately = keyframes(0), after_twenty = keyframes(20), never_for_lines = keyframes(1000000);
  std::printf(
      "walking_xyz 3 s, lines always: %zu keyframes with keyframes for lines at once, %zu after 20 "
      "Point-Line frames, %zu with none\n",
      immediately, after_twenty, never_for_lines);
  EXPECT_GT(immediately, never_for_lines);
  EXPECT_LT(after_twenty, immediately);
  EXPECT_GE(after_twenty, never_for_lines);
}

TEST(LinesSystem, AwareWithoutPointLineFramesRunsExactlyAsNever) {
  // Where the score never falls below the threshold, aware must be never: no line work leaks into a Point frame
  // (the lines extracted ahead, keyframe decisions, the line counts). The benchmark's reading of the sitting
  // sequences rests on it (docs/bench_lines.md: aware differs from never only through its Point-Line frames). With
  // the threshold at the calibrated value some frames of this walking sequence are Point-Line and the trajectory
  // differs: the comparison can fail.
  test::TempDir dir;
  renderArticulated("walking_xyz", 2.0, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const DetectionsFile dets = DetectionsFile::read(dir.path() / "detections.txt");
  auto run = [&](LineUse use, double threshold, std::size_t& point_line) {
    SystemSettings s;
    s.deterministic = true;
    s.line_use = use;
    s.quality.threshold = threshold;
    System system(s);
    point_line = 0;
    trackSequenceWithSimBoxes(system, ds, dets,
                              [&](const TrackOutput& out) { point_line += out.mode == FeatureMode::PointLine; });
    return system.cameraTrajectory();
  };
  std::size_t pl_never = 0, pl_aware_low = 0, pl_aware = 0;
  const Trajectory never = run(LineUse::Never, SystemSettings{}.quality.threshold, pl_never);
  const Trajectory aware_low = run(LineUse::Aware, -1.0, pl_aware_low);  // no score is below -1
  const Trajectory aware = run(LineUse::Aware, SystemSettings{}.quality.threshold, pl_aware);
  EXPECT_EQ(pl_never, 0u);
  EXPECT_EQ(pl_aware_low, 0u);
  EXPECT_GT(pl_aware, 0u);
  ASSERT_EQ(never.size(), aware_low.size());
  for (std::size_t i = 0; i < never.size(); ++i) {
    EXPECT_EQ(never[i].translation, aware_low[i].translation) << i;
    EXPECT_EQ(never[i].rotation.coeffs(), aware_low[i].rotation.coeffs()) << i;
  }
  double largest = 0;
  const std::size_t n = std::min(never.size(), aware.size());
  for (std::size_t i = 0; i < n; ++i) largest = std::max(largest, (never[i].translation - aware[i].translation).norm());
  EXPECT_GT(largest, 0.0) << "Point-Line frames left the trajectory unchanged";
}

TEST(LinesSystem, LinesDoNotDelayTheKeyframesPointsAskFor) {
  // The keyframe ratio tests count tracked points against the reference's points: lines in every frame (with no
  // keyframes asked for lines) must leave about the keyframes points alone make. When lines counted too, 30-60
  // line inliers held the ratio up and always made about half of never's keyframes (sitting_xyz, 300 frames: 8
  // against 14; now 17 against 14).
  test::TempDir dir;
  renderArticulated("walking_xyz", 4.0, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const DetectionsFile dets = DetectionsFile::read(dir.path() / "detections.txt");
  auto keyframes = [&](LineUse use) {
    return keyframesWithSimBoxes(ds, dets, [&](SystemSettings& s) {
      s.line_use = use;
      s.lines.keyframe_after_frames = 1000000;  // no keyframes for lines: only the points' tests
    });
  };
  const std::size_t never = keyframes(LineUse::Never), always = keyframes(LineUse::Always);
  std::printf("walking_xyz 4 s: %zu keyframes with points only, %zu with lines in every frame\n", never, always);
  EXPECT_GE(never, 5u);
  EXPECT_GE(4 * always, 3 * never);
  EXPECT_LE(4 * always, 5 * never);
}

TEST(LinesSystem, LinesBeyondTheDepthThresholdDoNotAskForKeyframes) {
  // A Point-Line frame asks for a keyframe when it has many lines a keyframe would map and few map lines. Lines
  // beyond the depth threshold never become map lines, so counting them asked for a keyframe in every frame while
  // a far wall was in view (fr3 walking_xyz's real path: aware made 92 keyframes where never made 67, and drifted).
  // With every line made far by a 1 m threshold, lines in every frame must leave about the keyframes of points alone.
  test::TempDir dir;
  renderArticulated("walking_xyz", 4.0, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const DetectionsFile dets = DetectionsFile::read(dir.path() / "detections.txt");
  auto keyframes = [&](LineUse use) {
    return keyframesWithSimBoxes(ds, dets, [&](SystemSettings& s) {
      s.line_use = use;
      s.depth_threshold_m = 1.0;
    });
  };
  const std::size_t never = keyframes(LineUse::Never), always = keyframes(LineUse::Always);
  std::printf("walking_xyz 4 s, depth threshold 1 m: %zu keyframes with points only, %zu with lines\n", never, always);
  EXPECT_GE(never, 5u);
  EXPECT_LE(2 * always, 3 * never);
}
