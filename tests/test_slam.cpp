// The SLAM core: maths, residuals, pose optimisation, ORB extraction, matching, mapping rules, and the whole
// system on a short synthetic sequence.
#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "eval/ate.hpp"
#include "feature/orb_extractor.hpp"
#include "helpers/rendered_sequence.hpp"
#include "helpers/sensor.hpp"
#include "helpers/temp_dir.hpp"
#include "ilslam/system.hpp"
#include "io/trajectory_io.hpp"
#include "io/tum_dataset.hpp"
#include "map/map.hpp"
#include "mapping/local_mapper.hpp"
#include "match/matcher.hpp"
#include "optimize/pose_optimizer.hpp"
#include "optimize/reprojection_residual.hpp"
#include "sim/camera_motion.hpp"
#include "sim/sequence.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

SensorModel testSensor() { return test::fr3Sensor(); }

Eigen::Isometry3d somePose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, -0.3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.2, -0.1, 0.4);
  return T;
}

// A sequence rendered once for the tests that need real images.
const fs::path& staticSequence() { return test::renderedSequence("static_xyz", 3.0); }

}  // namespace

TEST(SlamMaths, PoseParametersRoundTrip) {
  const Eigen::Isometry3d T = somePose();
  double p[6];
  poseToParameters(T, p);
  EXPECT_TRUE(parametersToPose(p).isApprox(T, 1e-12));
  const Intrinsics k{535.4, 539.2, 320.1, 247.6, 42.8};
  const double point[3] = {0.3, -0.2, 2.0};
  double uvr[3];
  projectPoint(p, point, k, uvr);
  const Eigen::Vector3d pc = T * Eigen::Vector3d(0.3, -0.2, 2.0);
  EXPECT_NEAR(uvr[0], k.fx * pc.x() / pc.z() + k.cx, 1e-9);
  EXPECT_NEAR(uvr[1], k.fy * pc.y() / pc.z() + k.cy, 1e-9);
  EXPECT_NEAR(uvr[2], uvr[0] - k.bf / pc.z(), 1e-9);
}

TEST(SlamMaths, ResidualJacobiansMatchNumericDifferentiation) {
  const Intrinsics k{535.4, 539.2, 320.1, 247.6, 42.8};
  double pose[6];
  poseToParameters(somePose(), pose);
  double point[3] = {0.3, -0.2, 2.0};
  const Eigen::Vector3d obs(300, 250, 280);
  auto compare = [](ceres::CostFunction* a, ceres::CostFunction* b, std::vector<double*> params, int residuals) {
    std::vector<int> sizes(a->parameter_block_sizes().begin(), a->parameter_block_sizes().end());
    std::vector<std::vector<double>> ja(params.size()), jb(params.size());
    std::vector<double*> pa, pb;
    for (std::size_t i = 0; i < params.size(); ++i) {
      ja[i].resize(residuals * sizes[i]);
      jb[i].resize(residuals * sizes[i]);
      pa.push_back(ja[i].data());
      pb.push_back(jb[i].data());
    }
    std::vector<double> ra(residuals), rb(residuals);
    ASSERT_TRUE(a->Evaluate(params.data(), ra.data(), pa.data()));
    ASSERT_TRUE(b->Evaluate(params.data(), rb.data(), pb.data()));
    for (int r = 0; r < residuals; ++r) EXPECT_NEAR(ra[r], rb[r], 1e-9);
    for (std::size_t i = 0; i < params.size(); ++i)
      for (std::size_t j = 0; j < ja[i].size(); ++j)
        EXPECT_NEAR(ja[i][j], jb[i][j], 1e-4 * (1 + std::abs(jb[i][j]))) << "block " << i << " entry " << j;
    delete a;
    delete b;
  };
  using R3 = ReprojectionResidual<3>;
  using R2 = ReprojectionResidual<2>;
  using P3 = PoseOnlyResidual<3>;
  compare(R3::create(obs, 0.8, k), new ceres::NumericDiffCostFunction<R3, ceres::CENTRAL, 3, 6, 3>(new R3(obs, 0.8, k)),
          {pose, point}, 3);
  compare(R2::create(obs, 0.8, k), new ceres::NumericDiffCostFunction<R2, ceres::CENTRAL, 2, 6, 3>(new R2(obs, 0.8, k)),
          {pose, point}, 2);
  const Eigen::Vector3d pw(point[0], point[1], point[2]);
  compare(P3::create(pw, obs, 0.8, k),
          new ceres::NumericDiffCostFunction<P3, ceres::CENTRAL, 3, 6>(new P3(pw, obs, 0.8, k)), {pose}, 3);
  const Eigen::Vector3d direction = pw.normalized();
  compare(DirectionResidual::create(direction, obs.head<2>(), 0.8, k),
          new ceres::NumericDiffCostFunction<DirectionResidual, ceres::CENTRAL, 2, 6>(
              new DirectionResidual(direction, obs.head<2>(), 0.8, k)),
          {pose}, 2);
}

TEST(PoseOptimizer, RecoversAKnownPoseWithThirtyPercentOutliers) {
  const SensorModel s = testSensor();
  const Eigen::Isometry3d T_true = somePose();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-1.5, 1.5), uz(1.0, 4.0);
  std::normal_distribution<double> noise(0, 1.0);
  std::vector<cv::KeyPoint> keys;
  std::vector<float> depth;
  std::vector<Eigen::Vector3d> world;
  while (keys.size() < 300) {
    const Eigen::Vector3d pc(ux(rng), ux(rng) * 0.7, uz(rng));
    const Eigen::Vector2d uv = s.camera.project(pc);
    if (!s.inImage(uv.x(), uv.y())) continue;
    const bool outlier = keys.size() % 10 < 3;  // 30 %
    cv::KeyPoint kp(static_cast<float>(uv.x() + noise(rng)), static_cast<float>(uv.y() + noise(rng)), 31.f);
    if (outlier) kp.pt += cv::Point2f(40.f + 30.f * (keys.size() % 7), -25.f);
    keys.push_back(kp);
    depth.push_back(static_cast<float>(pc.z() * (1 + 0.003 * noise(rng))));
    world.push_back(T_true.inverse() * pc);
  }
  Frame f(0, 0.0, keys, cv::Mat::zeros(static_cast<int>(keys.size()), 32, CV_8U), depth, &s);
  for (std::size_t i = 0; i < keys.size(); ++i) f.points[i] = std::make_shared<MapPoint>(i, world[i], nullptr);
  Eigen::Isometry3d start = T_true;
  start.translation() += Eigen::Vector3d(0.05, -0.03, 0.04);
  start.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix() * start.linear();
  f.T_cw = start;
  const int inliers = optimizePose(f);
  // 210 true inliers; with 1 px noise the (u, v, u_right) gate rejects a few of them too (u's noise enters twice).
  EXPECT_GE(inliers, 180);
  EXPECT_LE(inliers, 212);
  EXPECT_LT((f.T_cw.translation() - T_true.translation()).norm(), 0.005);
  EXPECT_LT(Eigen::AngleAxisd(f.T_cw.linear() * T_true.linear().transpose()).angle(), 0.002);
  int flagged = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) flagged += f.outlier[i] && i % 10 < 3;
  EXPECT_GE(flagged, 85);  // nearly every planted outlier found
}

// A plain wall seen head-on is the weak case of pose estimation: sideways translation and yaw move its image
// almost alike. The depth residual in disparity with the sensor's sigma tells them apart (the wall's depth changes
// with yaw); ORB-SLAM's u_right residual at the keypoint's sigma barely does.
// Tracking's far points (keypoints without depth, e.g. the view through a window) constrain rotation only: with 20
// map points besides, rotation comes out right from a 3 degree error; with far points alone, the translation is left
// exactly where it started (a point 1 km away would still pull it a little).
TEST(PoseOptimizer, FarPointsMeasureRotationAndLeaveTranslationAlone) {
  const SensorModel s = testSensor();
  const Eigen::Isometry3d T_true = somePose();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-1.5, 1.5), uz(1.0, 3.0);
  std::normal_distribution<double> noise(0, 0.5);
  std::vector<cv::KeyPoint> keys;
  std::vector<float> depth;
  std::vector<Eigen::Vector3d> world;
  std::vector<char> far;
  while (keys.size() < 320) {
    const bool is_far = keys.size() >= 20;
    // Far: a view 60 m away (through a window): no depth, and not at the 1 km the far point assumes.
    const Eigen::Vector3d pc =
        is_far ? Eigen::Vector3d(40 * ux(rng), 28 * ux(rng), 60.0) : Eigen::Vector3d(ux(rng), 0.7 * ux(rng), uz(rng));
    const Eigen::Vector2d uv = s.camera.project(pc);
    if (!s.inImage(uv.x(), uv.y())) continue;
    keys.emplace_back(static_cast<float>(uv.x() + noise(rng)), static_cast<float>(uv.y() + noise(rng)), 31.f);
    depth.push_back(is_far ? 0.f : static_cast<float>(pc.z()));
    // A far point as tracking makes it: 1 km along the keypoint's ray from the (true) camera centre.
    world.push_back(T_true.inverse() * (is_far ? Eigen::Vector3d(pc.normalized() * 1000.0) : pc));
    far.push_back(is_far);
  }
  auto solve = [&](bool with_map_points, Eigen::Isometry3d& start) {
    Frame f(0, 0.0, keys, cv::Mat::zeros(static_cast<int>(keys.size()), 32, CV_8U), depth, &s);
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (far[i]) f.points[i] = MapPoint::farPoint(world[i], cv::Mat::zeros(1, 32, CV_8U));
      else if (with_map_points) f.points[i] = std::make_shared<MapPoint>(i, world[i], nullptr);
    }
    start = T_true;
    start.translation() += Eigen::Vector3d(0.04, -0.03, 0.05);
    start.linear() =
        Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix() * start.linear();
    f.T_cw = start;
    optimizePose(f);
    int far_inliers = 0;
    for (std::size_t i = 0; i < keys.size(); ++i) far_inliers += far[i] && !f.outlier[i];
    EXPECT_GE(far_inliers, 280);
    return f.T_cw;
  };
  Eigen::Isometry3d start;
  const Eigen::Isometry3d both = solve(true, start);
  EXPECT_LT(Eigen::AngleAxisd(both.linear() * T_true.linear().transpose()).angle(), 0.0005);
  EXPECT_LT((both.inverse().translation() - T_true.inverse().translation()).norm(), 0.01);
  const Eigen::Isometry3d far_only = solve(false, start);
  EXPECT_LT(Eigen::AngleAxisd(far_only.linear() * T_true.linear().transpose()).angle(), 0.0005);
  EXPECT_LT((far_only.translation() - start.translation()).norm(), 1e-9);
}

TEST(PoseOptimizer, DisparityDepthResidualResolvesTranslationVersusYawOnAWall) {
  SensorModel s = testSensor();
  const Eigen::Isometry3d T_true = Eigen::Isometry3d::Identity();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-1.8, 1.8), uy(-1.3, 1.3);
  std::normal_distribution<double> pixel(0, 1.0), disparity(0, 0.07);
  std::vector<cv::KeyPoint> keys;
  std::vector<float> depth;
  std::vector<Eigen::Vector3d> world;
  while (keys.size() < 300) {
    const Eigen::Vector3d pc(ux(rng), uy(rng), 3.3);
    const Eigen::Vector2d uv = s.camera.project(pc);
    if (!s.inImage(uv.x(), uv.y())) continue;
    keys.emplace_back(static_cast<float>(uv.x() + pixel(rng)), static_cast<float>(uv.y() + pixel(rng)), 31.f);
    depth.push_back(static_cast<float>(s.bf / (s.bf / pc.z() + disparity(rng))));
    world.push_back(pc);
  }
  auto error = [&](double disparity_sigma) {
    s.disparity_sigma_px = disparity_sigma;
    Frame f(0, 0.0, keys, cv::Mat::zeros(static_cast<int>(keys.size()), 32, CV_8U), depth, &s);
    for (std::size_t i = 0; i < keys.size(); ++i) f.points[i] = std::make_shared<MapPoint>(i, world[i], nullptr);
    f.T_cw = T_true;
    f.T_cw.translation() += Eigen::Vector3d(0.03, 0, 0);
    optimizePose(f);
    return (f.T_cw.translation() - T_true.translation()).norm();
  };
  const double orb_slam = error(0.0), disparity_residual = error(0.1);
  EXPECT_LT(disparity_residual, 0.002);
  EXPECT_LT(disparity_residual, 0.5 * orb_slam) << "ORB-SLAM residual " << orb_slam;
}

TEST(OrbExtractor, ExtractsAboutTheRequestedNumberSpreadOverImageAndLevels) {
  const auto ds = TumDataset::open(staticSequence());
  const RgbdFrame f = ds.load(10);
  cv::Mat gray;
  cv::cvtColor(f.rgb, gray, cv::COLOR_BGR2GRAY);
  OrbExtractor orb;
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  orb.extract(gray, kps, desc);
  EXPECT_GE(kps.size(), 900u);
  EXPECT_LE(kps.size(), 1000u);
  EXPECT_EQ(desc.rows, static_cast<int>(kps.size()));
  std::vector<int> per_level(8, 0), per_cell(9, 0);
  for (const auto& kp : kps) {
    per_level[kp.octave]++;
    per_cell[std::min(2, int(kp.pt.y / 160)) * 3 + std::min(2, int(kp.pt.x / 213.4))]++;
  }
  for (int l = 0; l < 8; ++l) EXPECT_GT(per_level[l], 10) << "level " << l;
  EXPECT_GT(per_level[0], per_level[7]);
  for (int c = 0; c < 9; ++c) EXPECT_GT(per_cell[c], 30) << "cell " << c;  // spread, not clustered
  // Deterministic.
  std::vector<cv::KeyPoint> again;
  cv::Mat desc2;
  orb.extract(gray, again, desc2);
  ASSERT_EQ(again.size(), kps.size());
  EXPECT_EQ(cv::norm(desc, desc2, cv::NORM_HAMMING), 0);
}

TEST(Matcher, MatchesByProjectionToTheRightKeypoints) {
  const auto dir = staticSequence();
  const auto ds = TumDataset::open(dir);
  const Trajectory gt = readTrajectory(dir / "groundtruth.txt");
  SystemSettings settings;
  OrbExtractor orb;
  SensorModel s = testSensor();
  auto makeFrame = [&](std::size_t i) {
    const RgbdFrame f = ds.load(i);
    cv::Mat gray;
    cv::cvtColor(f.rgb, gray, cv::COLOR_BGR2GRAY);
    auto fr = std::make_unique<Frame>(i, f.timestamp, gray, f.depth, cv::Mat(), orb, &s);
    fr->T_cw = sim::interpolate(gt, f.timestamp).inverse();
    return fr;
  };
  auto a = makeFrame(5), b = makeFrame(20);
  // Map points from frame a's depth, observed by a keyframe made of it (that gives them descriptors).
  auto kf = std::make_shared<KeyFrame>(0, *a);
  std::vector<MapPointPtr> points;
  for (std::size_t i = 0; i < a->size(); ++i)
    if (a->depth[i] > 0) {
      auto p = std::make_shared<MapPoint>(i, a->T_cw.inverse() * a->unprojectCamera(i), kf.get());
      p->addObservation(kf.get(), i);
      kf->addMapPoint(p, i);
      p->updateDescriptor();
      p->updateNormalAndDepth();
      a->points[i] = p;
      points.push_back(p);
    }
  const int n = matchByProjection(*b, *a, 7.0);
  EXPECT_GT(n, 0.5 * points.size());
  int correct = 0, total = 0;
  for (std::size_t j = 0; j < b->size(); ++j) {
    if (!b->points[j]) continue;
    ++total;
    const Eigen::Vector2d uv = s.camera.project(b->T_cw * b->points[j]->position());
    correct += (uv - Eigen::Vector2d(b->keys[j].pt.x, b->keys[j].pt.y)).norm() < 3.0 * s.scales[b->keys[j].octave];
  }
  // Not all: a corner on an object's outline may take its depth from the surface behind it, which misplaces the
  // point, and repeated texture (text) can fool a descriptor. Random matches would be almost all wrong.
  EXPECT_GT(correct, 0.8 * total);
}

TEST(LocalMapper, CullsRecentPointsThatAreRarelyFoundOrObserved) {
  MapPoint fresh(1, Eigen::Vector3d(0, 0, 1), nullptr);
  EXPECT_FALSE(LocalMapper::shouldCullRecentPoint(fresh, 0, 3));  // just created: on probation
  MapPoint rarely_found(2, Eigen::Vector3d(0, 0, 1), nullptr);
  rarely_found.increaseVisible(20);  // predicted visible 21 times, found once
  EXPECT_TRUE(LocalMapper::shouldCullRecentPoint(rarely_found, 0, 3));
  MapPoint few_obs(3, Eigen::Vector3d(0, 0, 1), nullptr);
  EXPECT_FALSE(LocalMapper::shouldCullRecentPoint(few_obs, 1, 3));  // one keyframe later: still waiting
  EXPECT_TRUE(LocalMapper::shouldCullRecentPoint(few_obs, 2, 3));   // two keyframes later, too few observations
  MapPoint bad(4, Eigen::Vector3d(0, 0, 1), nullptr);
  bad.setBad();
  EXPECT_TRUE(LocalMapper::shouldCullRecentPoint(bad, 0, 3));
}

// Six keyframes waiting at once, each seeing the same 200 points: ORB-SLAM's rule skips fusion, local BA and
// keyframe culling for a keyframe while the next one waits, so only the last gets its BA; with
// mapping.complete_each_keyframe every keyframe from the third on gets one, as in a --deterministic run.
TEST(LocalMapper, CompleteEachKeyFrameRunsTheLocalBaOfEveryKeyFrameWhileOthersWait) {
  auto run = [](bool complete) {
    const SensorModel sensor = test::fr3Sensor();
    Map map;
    MappingSettings settings;
    settings.complete_each_keyframe = complete;
    LocalMapper mapper(map, settings, false);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> ux(-1.0, 1.0), uy(-0.8, 0.8), uz(2.0, 3.0);
    std::vector<Eigen::Vector3d> world;
    for (int i = 0; i < 200; ++i) world.emplace_back(ux(rng), uy(rng), uz(rng));
    std::vector<MapPointPtr> points;
    for (int k = 0; k < 6; ++k) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(-0.05 * k, 0, 0);
      std::vector<cv::KeyPoint> keys;
      std::vector<float> depth;
      for (const auto& X : world) {
        const Eigen::Vector3d x = T * X;
        const Eigen::Vector2d uv = sensor.camera.project(x);
        keys.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()), 31.f);
        depth.push_back(static_cast<float>(x.z()));
      }
      Frame f(k, k, keys, cv::Mat::zeros(static_cast<int>(keys.size()), 32, CV_8U), depth, &sensor);
      f.T_cw = T;
      auto kf = std::make_shared<KeyFrame>(map.nextKeyFrameId(), f);
      if (k == 0) {
        kf->setAnchor(true);
        for (std::size_t i = 0; i < world.size(); ++i) {
          points.push_back(std::make_shared<MapPoint>(map.nextMapPointId(), world[i], kf.get()));
          points.back()->addObservation(kf.get(), i);
          map.addMapPoint(points.back());
        }
      }
      for (std::size_t i = 0; i < points.size(); ++i) kf->addMapPoint(points[i], i);
      mapper.insertKeyFrame(kf);
    }
    mapper.processQueued();
    return mapper.stats();
  };
  const MappingStats skipping = run(false), complete = run(true);
  EXPECT_EQ(skipping.keyframes_processed, 6u);
  EXPECT_EQ(skipping.ba_runs, 1u);  // the last keyframe's, with nothing waiting
  EXPECT_EQ(complete.keyframes_processed, 6u);
  EXPECT_GE(complete.ba_runs, 3u);
  EXPECT_EQ(complete.ba_aborted, 0u);
}

TEST(System, TracksAShortStaticSequenceAccurately) {
  const auto dir = staticSequence();
  const auto ds = TumDataset::open(dir);
  SystemSettings settings;
  settings.deterministic = true;
  System system(settings);
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const RgbdFrame f = ds.load(i);
    system.track(f.rgb, f.depth, f.timestamp);
  }
  system.shutdown();
  const auto stats = system.stats();
  EXPECT_GE(stats.frames_tracked, static_cast<std::size_t>(0.99 * stats.frames));
  EXPECT_EQ(stats.lost_events, 0);
  EXPECT_GE(stats.keyframes, 2u);
  const AteResult ate = computeAte(readTrajectory(dir / "groundtruth.txt"), system.cameraTrajectory());
  std::printf("static_xyz 3 s: ATE %.4f m over %zu poses, %zu keyframes\n", ate.stats.rmse, ate.stats.count,
              stats.keyframes);
  EXPECT_LT(ate.stats.rmse, 0.01);
  EXPECT_EQ(system.keyFrameTrajectory().size(), stats.keyframes);
}

TEST(System, ShutsDownCleanlyWithTheMappingThreadRunning) {
  const auto dir = staticSequence();
  const auto ds = TumDataset::open(dir);
  for (int variant = 0; variant < 2; ++variant) {
    SystemSettings settings;
    auto system = std::make_unique<System>(settings);
    for (std::size_t i = 0; i < 12; ++i) {
      const RgbdFrame f = ds.load(i);
      system->track(f.rgb, f.depth, f.timestamp);
    }
    if (variant == 0) {
      system->shutdown();
      system->shutdown();  // idempotent
      EXPECT_THROW(system->track(cv::Mat(480, 640, CV_8UC3), cv::Mat(480, 640, CV_32F), 1.0), std::logic_error);
    }
    system.reset();  // the destructor joins the thread when shutdown() was not called
  }
}

TEST(System, BadInputIsRejectedOrSurvived) {
  SystemSettings settings;
  settings.deterministic = true;
  System system(settings);
  EXPECT_THROW(system.track(cv::Mat(), cv::Mat(), 0.0), std::invalid_argument);
  EXPECT_THROW(system.track(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), cv::Mat(240, 320, CV_32F), 0.0),
               std::invalid_argument);
  EXPECT_THROW(system.track(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), cv::Mat(480, 640, CV_16U), 0.0),
               std::invalid_argument);
  // A frame without any depth, and a black frame: no initialisation, no crash.
  const auto ds = TumDataset::open(staticSequence());
  const RgbdFrame f = ds.load(0);
  EXPECT_EQ(system.track(f.rgb, cv::Mat(480, 640, CV_32F, cv::Scalar(0)), 0.0).state, TrackingState::NotInitialized);
  EXPECT_EQ(system.track(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), f.depth, 0.03).state,
            TrackingState::NotInitialized);
  EXPECT_EQ(system.track(f.rgb, f.depth, 0.06).state, TrackingState::Ok);
  // Then a few black frames: weak tracking keeps a pose (the motion model's), and tracking resumes without a loss.
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(system.track(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), f.depth, 0.1 + k * 0.03).state,
              TrackingState::Weak);
  const RgbdFrame g = ds.load(1);
  EXPECT_EQ(system.track(g.rgb, g.depth, 0.2).state, TrackingState::Ok);
  EXPECT_EQ(system.stats().lost_events, 0);
  EXPECT_EQ(system.stats().weak_events, 1);
  EXPECT_EQ(system.stats().frames_weak, 3u);
  // Black frames are blind (no keypoints: a person right in front of the lens): weak tracking goes on through them
  // beyond weak_max_frames, up to weak_max_blind_frames, and tracking resumes without a loss.
  const int blind = settings.tracking.weak_max_frames + 10;
  ASSERT_LT(blind, settings.tracking.weak_max_blind_frames);
  for (int k = 0; k < blind; ++k)
    EXPECT_EQ(system.track(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), f.depth, 0.23 + k * 0.03).state,
              TrackingState::Weak);
  const double after_blind = 0.23 + blind * 0.03;
  EXPECT_EQ(system.track(g.rgb, g.depth, after_blind).state, TrackingState::Ok);
  EXPECT_EQ(system.stats().lost_events, 0);
  EXPECT_EQ(system.stats().frames_weak, 3u + blind);
  // Black for longer than that: lost, and found again by relocalisation when the images return (the frame after
  // the short stretch may have been relocalised already: weak tracking asks relocalisation first).
  const int relocalisations = system.stats().relocalisations;
  const int black = settings.tracking.weak_max_blind_frames + settings.tracking.weak_max_frames + 2;
  const double start = after_blind + 0.03;
  for (int k = 0; k < black; ++k) system.track(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), f.depth, start + k * 0.03);
  EXPECT_EQ(system.stats().lost_events, 1);
  const RgbdFrame h = ds.load(2);
  EXPECT_EQ(system.track(h.rgb, h.depth, start + black * 0.03).state, TrackingState::Ok);
  EXPECT_EQ(system.stats().relocalisations, relocalisations + 1);
}

TEST(System, DeterministicModeGivesTheSameTrajectoryRunAfterRun) {
  const auto ds = TumDataset::open(staticSequence());
  auto run = [&] {
    SystemSettings settings;
    settings.deterministic = true;
    System system(settings);
    for (std::size_t i = 0; i < 45; ++i) {
      const RgbdFrame f = ds.load(i);
      system.track(f.rgb, f.depth, f.timestamp);
    }
    system.shutdown();
    return system.cameraTrajectory();
  };
  const Trajectory a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].timestamp, b[i].timestamp);
    EXPECT_EQ(a[i].translation, b[i].translation) << i;
    EXPECT_EQ(a[i].rotation.coeffs(), b[i].rotation.coeffs()) << i;
  }
}
