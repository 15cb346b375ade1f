// Loop closing (src/loop/loop_closer): SE(3) RANSAC on 3D-3D matches, the essential-graph pose graph, global BA
// without map lines, and the whole system closing the loop of a rendered walk around the office.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "eval/ate.hpp"
#include "eval/place_match_error.hpp"
#include "helpers/sensor.hpp"
#include "helpers/temp_dir.hpp"
#include "ilslam/system.hpp"
#include "io/trajectory_io.hpp"
#include "io/tum_dataset.hpp"
#include "loop/loop_closer.hpp"
#include "optimize/bundle_adjustment.hpp"
#include "sim/sequence.hpp"
#include "track/tracker.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

Eigen::Isometry3d makePose(double yaw, double pitch, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = t;
  return T;
}

// ATE bound of the end-to-end test: close above what it measured (docs/slam.md "Loop closing").
constexpr double kAteBound = 0.006;       // measured 4.0 mm (8.9 mm without loop closing)
constexpr double kAtlasAteBound = 0.011;  // the same walk cut at 9-12 s, over all frames: measured 8.7 mm

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180 / M_PI; }

}  // namespace

// 120 matches, 45 of them wrong (random points): RANSAC finds the transform to well under a millimetre and flags
// (almost) exactly the true matches as inliers; a bar above the true count rejects it.
TEST(LoopRansac, RecoversAKnownTransformWithOutliers) {
  const Eigen::Isometry3d T_true = makePose(0.6, -0.2, Eigen::Vector3d(0.4, -0.1, 0.3));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-1.5, 1.5), uz(0.8, 3.5), noise(-0.002, 0.002);
  std::vector<Eigen::Vector3d> a, b;
  std::vector<char> truth;
  for (int i = 0; i < 120; ++i) {
    const Eigen::Vector3d pb(ux(rng), ux(rng) * 0.7, uz(rng));
    Eigen::Vector3d pa = T_true * pb + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const bool outlier = i % 8 < 3;
    if (outlier) pa = Eigen::Vector3d(ux(rng), ux(rng), uz(rng));
    a.push_back(pa), b.push_back(pb), truth.push_back(!outlier);
  }
  RigidRansacResult r;
  ASSERT_TRUE(estimateRigidRansac(a, b, 300, 0.01, 20, r));
  EXPECT_LT((r.T.translation() - T_true.translation()).norm(), 1e-3);
  EXPECT_LT(angleDeg(r.T.linear() * T_true.linear().transpose()), 0.05);
  int wrong = 0;
  for (std::size_t i = 0; i < a.size(); ++i) wrong += r.inlier[i] != truth[i];
  EXPECT_LE(wrong, 1);
  EXPECT_GE(r.inliers, 74);
  // Zero iterations find nothing.
  RigidRansacResult none;
  EXPECT_FALSE(estimateRigidRansac(a, b, 0, 0.01, 20, none));
  // Too strict a bar rejects it.
  RigidRansacResult strict;
  EXPECT_FALSE(estimateRigidRansac(a, b, 300, 0.01, 100, strict));
}

// A ring of 24 poses around a circle; the odometry (chain edges) measured with a drift of 0.4 degrees and 1 cm per
// step, so the chain ends ~0.17 m away from where it started. One loop edge (last to first, the true relative pose)
// and the pose graph spread that error over the chain: the end pose comes back near the truth and no single chain
// edge takes more than a small share of the correction.
// A place match is judged by its measured relative pose against the true one: right within the bounds, wrong
// beyond either of them, and not judged where the truth has no pose near a keyframe's stamp.
TEST(PlaceMatchError, JudgesTheMeasuredRelativePoseAgainstTheTruth) {
  const Eigen::Isometry3d a = makePose(0.3, -0.1, {1.0, 0.2, 0.5}), b = makePose(-0.4, 0.2, {0.4, 0.1, 2.0});
  const Trajectory truth = {StampedPose::fromIsometry(20.0, b), StampedPose::fromIsometry(10.0, a)};
  const Eigen::Isometry3d b_in_a = a.inverse() * b;  // camera-to-world truth: the current camera in the matched one
  Eigen::Isometry3d slightly_off = b_in_a, shifted = b_in_a, turned = b_in_a;
  slightly_off.translation() += Eigen::Vector3d(0.01, 0, 0);
  shifted.translation() += Eigen::Vector3d(0, 0.06, 0);
  turned.linear() = turned.linear() * Eigen::AngleAxisd(4 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto e = placeMatchErrors({{20.0, 10.0, b_in_a},
                                   {20.01, 10.0, slightly_off},
                                   {20.0, 10.0, shifted},
                                   {20.0, 10.0, turned},
                                   {20.0, 15.0, b_in_a}},
                                  truth);
  ASSERT_EQ(e.size(), 5u);
  ASSERT_TRUE(e[0] && e[1] && e[2] && e[3]);
  EXPECT_NEAR(e[0]->translation_m, 0, 1e-9);
  EXPECT_NEAR(e[0]->rotation_deg, 0, 1e-6);
  EXPECT_FALSE(e[0]->wrong());
  EXPECT_NEAR(e[1]->translation_m, 0.01, 1e-9);
  EXPECT_FALSE(e[1]->wrong());
  EXPECT_NEAR(e[2]->translation_m, 0.06, 1e-9);
  EXPECT_TRUE(e[2]->wrong());
  EXPECT_NEAR(e[3]->rotation_deg, 4, 1e-6);
  EXPECT_TRUE(e[3]->wrong());
  EXPECT_FALSE(e[4]);  // no true pose within 20 ms of 15 s
}

TEST(PoseGraph, SpreadsALoopErrorOverAChain) {
  const int n = 24;
  std::vector<Eigen::Isometry3d> truth;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    const Eigen::Isometry3d T_wc = makePose(-a, 0, Eigen::Vector3d(std::sin(a), 0, std::cos(a)));
    truth.push_back(T_wc.inverse());  // T_cw of a camera on a 1 m circle facing outwards
  }
  const Eigen::Isometry3d drift = makePose(0.4 * M_PI / 180, 0, Eigen::Vector3d(0.01, 0, 0.005));
  std::vector<Eigen::Isometry3d> est{truth[0]};
  std::vector<PoseGraphEdge> edges;
  for (int k = 1; k < n; ++k) {
    const Eigen::Isometry3d odometry = drift * truth[k] * truth[k - 1].inverse();  // T_k,k-1 as measured
    est.push_back(odometry * est.back());
    edges.push_back({static_cast<std::size_t>(k), static_cast<std::size_t>(k - 1), odometry});
  }
  auto positionError = [&](const std::vector<Eigen::Isometry3d>& T, int k) {
    return (T[k].inverse().translation() - truth[k].inverse().translation()).norm();
  };
  const double end_before = positionError(est, n - 1);
  ASSERT_GT(end_before, 0.1);
  std::vector<char> fixed(n, 0);
  fixed[0] = 1;
  std::vector<Eigen::Isometry3d> chain_only = est;
  optimisePoseGraph(chain_only, fixed, edges, 20);  // consistent already: nothing to do
  EXPECT_NEAR(positionError(chain_only, n - 1), end_before, 1e-6);
  edges.push_back({static_cast<std::size_t>(n - 1), 0, truth[n - 1] * truth[0].inverse()});  // the loop
  optimisePoseGraph(est, fixed, edges, 20);
  const double end_after = positionError(est, n - 1);
  double max_after = 0;
  for (int k = 0; k < n; ++k) max_after = std::max(max_after, positionError(est, k));
  // How much each chain edge had to give: the change of its relative pose against the measurement.
  double max_edge = 0, sum_edge = 0;
  for (int k = 1; k < n; ++k) {
    const Eigen::Isometry3d e = edges[k - 1].T_ij.inverse() * est[k] * est[k - 1].inverse();
    max_edge = std::max(max_edge, e.translation().norm());
    sum_edge += e.translation().norm();
  }
  std::printf(
      "pose graph: end pose %.1f mm off before, %.1f mm after (max over the chain %.1f mm); chain edges "
      "changed by %.1f mm at most, %.1f mm on average\n",
      1000 * end_before, 1000 * end_after, 1000 * max_after, 1000 * max_edge, 1000 * sum_edge / (n - 1));
  EXPECT_EQ(est[0].matrix(), truth[0].matrix()) << "the fixed pose moved";
  EXPECT_LT(end_after, 0.1 * end_before);
  EXPECT_LT(max_after, 0.6 * end_before);
  EXPECT_LT(max_edge, 3.0 * sum_edge / (n - 1)) << "the correction is not spread over the chain";
}

// Global BA as the loop closer runs it (results returned, not written): keyframes and points only, never a line.
TEST(LoopClosing, GlobalBundleAdjustmentLeavesMapLinesOut) {
  const SensorModel s = test::fr3Sensor();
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
  auto p = std::make_shared<MapPoint>(map.nextMapPointId(), Eigen::Vector3d(0.01, 0, 2), kfs[0].get());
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
  ASSERT_TRUE(global.lines.empty());
  const Eigen::Vector3d start = ml->start(), end = ml->end(), point = p->position();
  BundleOutput out;
  const BundleResult r = runBundleAdjustment(global, map, nullptr, &out);
  EXPECT_GT(r.observations, 0);
  EXPECT_EQ(r.line_observations, 0);
  EXPECT_EQ(out.poses.size(), 3u);
  EXPECT_EQ(out.positions.size(), 1u);
  EXPECT_NE(out.positions.at(p.get()), point) << "the point should have been optimised";
  // Nothing was written: the loop closer merges the result itself.
  EXPECT_EQ(p->position(), point);
  EXPECT_EQ(ml->start(), start);
  EXPECT_EQ(ml->end(), end);
  // The measurement baseline (loop.global_ba_lines) puts the line in and hands its endpoints out, writing nothing.
  BundleOutput with_lines;
  EXPECT_EQ(runBundleAdjustment(buildGlobalProblem(map, true), map, nullptr, &with_lines).line_observations, 3);
  ASSERT_EQ(with_lines.line_endpoints.count(ml.get()), 1u);
  EXPECT_EQ(ml->start(), start);
  // The local window, for contrast, optimises the line.
  EXPECT_EQ(runBundleAdjustment(buildLocalWindow(kfs[2].get(), 20, true), map, nullptr).line_observations, 3);
}

// A fixed keyframe that observes none of the problem's points (after a merge, the welding window's fixed
// keyframes may see only points of the other map) is left out instead of aborting Ceres ("parameter block not
// found").
TEST(BundleAdjustment, AFixedKeyFrameThatSeesNoneOfThePointsIsLeftOut) {
  const SensorModel s = test::fr3Sensor();
  Map map;
  std::vector<cv::KeyPoint> keys{cv::KeyPoint(320, 240, 31.f)};
  std::vector<KeyFramePtr> kfs;
  for (int k = 0; k < 4; ++k) {
    Frame f(k, k, keys, cv::Mat::zeros(1, 32, CV_8U), {2.0f}, &s);
    f.T_cw.translation() = Eigen::Vector3d(0.05 * k, 0, 0);
    kfs.push_back(std::make_shared<KeyFrame>(map.nextKeyFrameId(), f));
    map.addKeyFrame(kfs.back());
  }
  auto p = std::make_shared<MapPoint>(map.nextMapPointId(), Eigen::Vector3d(0.01, 0, 2), kfs[0].get());
  for (int k = 0; k < 3; ++k) {
    p->addObservation(kfs[k].get(), 0);
    kfs[k]->addMapPoint(p, 0);
  }
  map.addMapPoint(p);
  BundleProblem bp;
  bp.free_keyframes = {kfs[1].get(), kfs[2].get()};
  bp.fixed_keyframes = {kfs[0].get(), kfs[3].get()};  // the last sees nothing of the problem
  bp.points = {p};
  BundleOutput out;
  const BundleResult r = runBundleAdjustment(bp, map, nullptr, &out);
  EXPECT_EQ(r.observations, 3);
  EXPECT_FALSE(r.aborted);
  EXPECT_EQ(out.positions.count(p.get()), 1u);
}

namespace {
// The camera walks once around the office (20 s) and on past its start; rendered once, at 10 Hz to keep the tests
// short.
const fs::path& walkAroundTheOffice() {
  static test::TempDir dir;
  static bool rendered = false;
  if (!rendered) {
    sim::SimOptions o;
    sim::applyPreset("loop_static", o);
    o.seconds = 25.0;
    o.rgb_rate_hz = 10.0;
    sim::renderSequence(o, dir.path());
    rendered = true;
  }
  return dir.path();
}
}  // namespace

// With loop closing the system recognises the start, closes the loop and the ATE drops well below that of the same
// run without loop closing.
TEST(LoopClosing, ClosesTheLoopOfARenderedWalkAroundTheRoomAndLowersAte) {
  const fs::path vocabulary = fs::path(ILSLAM_SOURCE_DIR) / "vocab" / "ilslam_orb_vocab.bin";
  ASSERT_TRUE(fs::is_regular_file(vocabulary)) << vocabulary;
  const auto ds = TumDataset::open(walkAroundTheOffice());
  ASSERT_TRUE(ds.groundTruth());
  const Trajectory gt = readTrajectory(*ds.groundTruth());
  auto run = [&](bool loop, SystemStats& st) {
    SystemSettings settings;
    settings.deterministic = true;
    settings.vocabulary = vocabulary;
    settings.loop.enabled = loop;
    System system(settings);
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const RgbdFrame f = ds.load(i);
      system.track(f.rgb, f.depth, f.timestamp);
    }
    system.shutdown();
    st = system.stats();
    return computeAte(gt, system.cameraTrajectory()).stats.rmse;
  };
  SystemStats off_stats, on_stats;
  const double ate_off = run(false, off_stats);
  const double ate_on = run(true, on_stats);
  std::printf(
      "loop_static 25 s at 10 Hz: ATE %.1f mm without loop closing, %.1f mm with (%zu candidates, %zu "
      "rejected, %zu loops, %zu global BAs)\n",
      1000 * ate_off, 1000 * ate_on, on_stats.loop.candidates, on_stats.loop.rejected, on_stats.loop.loops_closed,
      on_stats.loop.global_ba_runs);
  EXPECT_EQ(off_stats.loop.loops_closed, 0u);
  EXPECT_GE(on_stats.loop.loops_closed, 1u);
  EXPECT_EQ(on_stats.loop.global_ba_runs, on_stats.loop.loops_closed);
  ASSERT_FALSE(on_stats.loop.loops.empty());
  // The loop joins the end of the walk (after 20 s) to its beginning, at the relative pose the truth has.
  EXPECT_GT(on_stats.loop.loops.front().stamp - on_stats.loop.loops.front().matched_stamp, 15.0);
  for (const auto& e : placeMatchErrors(on_stats.loop.loops, gt)) {
    ASSERT_TRUE(e);
    EXPECT_FALSE(e->wrong()) << 1000 * e->translation_m << " mm, " << e->rotation_deg << " deg";
  }
  EXPECT_LT(ate_on, 0.6 * ate_off);
  EXPECT_LT(ate_on, kAteBound);
}

// The walk around the office with 3 s cut out after 9 s: the camera reappears at a place it has not mapped yet.
// Tracking starts a new map there within a few frames and keeps going; when the camera comes back to its start, loop
// closing recognises map 0 and merges the new map into it, so that every frame has a pose in one frame and the ATE
// over all of them stays near that of the uncut walk. Without new maps the frames after the cut have no pose until
// relocalisation at the start.
TEST(Atlas, StartsANewMapAfterACutAndMergesItWhenTheStartIsSeenAgain) {
  const fs::path vocabulary = fs::path(ILSLAM_SOURCE_DIR) / "vocab" / "ilslam_orb_vocab.bin";
  const auto ds = TumDataset::open(walkAroundTheOffice());
  const Trajectory gt = readTrajectory(*ds.groundTruth());
  const double t0 = ds.record(0).rgb_stamp;
  struct Outcome {
    SystemStats stats;
    Trajectory trajectory;
    std::size_t fed = 0, after_cut = 0, tracked_after_cut = 0;
    std::vector<int> maps;
  };
  auto run = [&](bool new_maps) {
    SystemSettings settings;
    settings.deterministic = true;
    settings.vocabulary = vocabulary;
    settings.tracking.new_map_on_loss = new_maps;
    System system(settings);
    Outcome o;
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const double t = ds.record(i).rgb_stamp - t0;
      if (t >= 9.0 && t < 12.0) continue;
      const RgbdFrame f = ds.load(i);
      const TrackOutput out = system.track(f.rgb, f.depth, f.timestamp);
      ++o.fed;
      if (t >= 12.0) ++o.after_cut, o.tracked_after_cut += out.state == TrackingState::Ok;
    }
    system.shutdown();
    o.stats = system.stats();
    o.trajectory = system.cameraTrajectory();
    o.maps = system.cameraTrajectoryMaps();
    return o;
  };
  const Outcome atlas = run(true), single = run(false);
  const double ate = computeAte(gt, atlas.trajectory).stats.rmse;
  const double ate_single = computeAte(gt, single.trajectory).stats.rmse;
  std::printf(
      "walk around the office, 9-12 s cut: atlas %d maps started, %zu merged, %zu of %zu frames after the cut "
      "tracked (not weak), ATE %.1f mm over %zu poses; one map: %zu of %zu, ATE %.1f mm over %zu poses\n",
      atlas.stats.maps_started, atlas.stats.loop.maps_merged, atlas.tracked_after_cut, atlas.after_cut, 1000 * ate,
      atlas.trajectory.size(), single.tracked_after_cut, single.after_cut, 1000 * ate_single, single.trajectory.size());
  EXPECT_EQ(atlas.stats.maps_started, 1);
  EXPECT_EQ(atlas.stats.loop.maps_merged, 1u);
  EXPECT_EQ(atlas.stats.maps, 1);
  ASSERT_EQ(atlas.maps.size(), atlas.trajectory.size());
  EXPECT_TRUE(std::all_of(atlas.maps.begin(), atlas.maps.end(), [](int m) { return m == 0; }));
  // The new map starts within half a second of the cut, and every frame from there on is tracked.
  EXPECT_GE(atlas.tracked_after_cut + 5, atlas.after_cut);
  EXPECT_GE(atlas.trajectory.size() + 6, atlas.fed);
  ASSERT_FALSE(atlas.stats.loop.merges.empty());
  EXPECT_GT(atlas.stats.loop.merges.front().stamp - t0, 17.0);  // found on coming back, not before
  for (const auto& e : placeMatchErrors(atlas.stats.loop.merges, gt)) {
    ASSERT_TRUE(e);
    EXPECT_FALSE(e->wrong()) << 1000 * e->translation_m << " mm, " << e->rotation_deg << " deg";
  }
  EXPECT_LT(ate, kAtlasAteBound);
  EXPECT_EQ(single.stats.maps_started, 0);
  EXPECT_LT(single.tracked_after_cut, atlas.tracked_after_cut - 20);  // 3 s predicted, then relocalised
  EXPECT_LT(ate, 0.5 * ate_single);
}

// The camera jumps from its view at 12 s back to its view at 2 s (half a turn away), with lines in tracking. The
// 2 s view is mostly the office's carpet, a texture tiled every 1.2 m: the weak tracker's wide search found 29 matches
// on another tile a metre away and grew them into a confident wrong track (898 inliers). Weak tracking now asks
// relocalisation first, whose bag-of-words candidate is the real 2 s keyframe.
TEST(Relocalisation, AJumpToAMappedViewIsRelocalisedNotTrackedOnACopyOfTheFloorTexture) {
  const fs::path vocabulary = fs::path(ILSLAM_SOURCE_DIR) / "vocab" / "ilslam_orb_vocab.bin";
  const auto ds = TumDataset::open(walkAroundTheOffice());
  const double t0 = ds.record(0).rgb_stamp;
  SystemSettings settings;
  settings.deterministic = true;
  settings.vocabulary = vocabulary;
  settings.line_use = LineUse::Always;
  settings.loop.enabled = false;
  System system(settings);
  std::size_t back_to = 0;
  Eigen::Isometry3d mapped = Eigen::Isometry3d::Identity();
  double t = t0;
  for (std::size_t i = 0; i < ds.size() && ds.record(i).rgb_stamp - t0 < 12.0; ++i) {
    const RgbdFrame f = ds.load(i);
    const TrackOutput out = system.track(f.rgb, f.depth, f.timestamp);
    if (back_to == 0 && f.timestamp - t0 >= 2.0) back_to = i, mapped = out.T_wc;
    t = f.timestamp;
  }
  ASSERT_GT(back_to, 0u);
  ASSERT_EQ(system.stats().lost_events, 0);
  const RgbdFrame q = ds.load(back_to);
  int relocalised_at = -1;
  TrackOutput out;
  for (int k = 1; k <= 6 && relocalised_at < 0; ++k) {
    out = system.track(q.rgb, q.depth, t + 0.1 * k);
    if (system.stats().relocalisations > 0) relocalised_at = k;
  }
  ASSERT_GE(relocalised_at, 1) << "not relocalised within 6 frames of the jump";
  EXPECT_LE(relocalised_at, 2) << "the first frame after the jump is weak; the second relocalises";
  out = system.track(q.rgb, q.depth, t + 0.1 * 7);
  EXPECT_EQ(out.state, TrackingState::Ok);
  EXPECT_LT((out.T_wc.translation() - mapped.translation()).norm(), 0.02);
}

// The check that rejects a relocalisation onto a copy of the place: map points of the recognised keyframe agree with
// the measured depth where it matches them, are seen through where the measured surface lies behind them, and say
// nothing where something nearer hides them.
TEST(Relocalisation, MapPointsInFrontOfTheMeasuredDepthAreSeenThrough) {
  const SensorModel s = test::fr3Sensor();
  Map map;
  std::vector<cv::KeyPoint> keys;
  std::vector<float> depth;
  for (int k = 0; k < 30; ++k) keys.emplace_back(100 + 15 * k, 240, 31.f), depth.push_back(2.0f);
  Frame kf_frame(0, 0, keys, cv::Mat::zeros(30, 32, CV_8U), depth, &s);
  auto kf = std::make_shared<KeyFrame>(map.nextKeyFrameId(), kf_frame);
  map.addKeyFrame(kf);
  for (int k = 0; k < 30; ++k) {
    const Eigen::Vector3d pc = s.camera.backProject(keys[k].pt.x, keys[k].pt.y, 2.0);
    auto p = std::make_shared<MapPoint>(map.nextMapPointId(), pc, kf.get());
    p->addObservation(kf.get(), k);
    kf->addMapPoint(p, k);
    map.addMapPoint(p);
  }
  auto at = [&](float measured) {
    Frame f(1, 1, keys, cv::Mat::zeros(30, 32, CV_8U), depth, &s);
    f.depth_image = cv::Mat(480, 640, CV_32F, cv::Scalar(measured));
    return depthAgreement(f, *kf);
  };
  const DepthAgreement same = at(2.05f), behind = at(3.0f), nearer = at(1.0f), none = at(0.0f);
  EXPECT_EQ(same.agree, 30);
  EXPECT_EQ(same.seen_through, 0);
  EXPECT_EQ(behind.seen_through, 30);
  EXPECT_EQ(behind.agree, 0);
  EXPECT_EQ(nearer.agree + nearer.seen_through, 0);
  EXPECT_EQ(none.agree + none.seen_through, 0);
}
