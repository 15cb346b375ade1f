#include <gtest/gtest.h>

#include <random>

#include "eval/alignment.hpp"
#include "eval/ate.hpp"
#include "eval/rpe.hpp"
#include "eval/statistics.hpp"

using namespace ilslam;

namespace {

Trajectory circle(int n, double dt) {
  Trajectory t;
  for (int k = 0; k < n; ++k) {
    const double a = 0.05 * k;
    StampedPose p;
    p.timestamp = 1000.0 + k * dt;
    p.translation = {std::cos(a), std::sin(a), 0.1 * std::sin(3 * a)};
    p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
    t.push_back(p);
  }
  return t;
}

Eigen::Isometry3d someTransform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(3, -1, 2);
  return T;
}

}  // namespace

TEST(Statistics, FollowsNumpyDefinitions) {
  const auto s = summarize({1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);           // mean of the two middle values
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population std
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 4);
  EXPECT_DOUBLE_EQ(summarize({5, 1, 3}).median, 3);
}

TEST(Alignment, RecoversRigidAndSimilarityTransforms) {
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 1);
  std::vector<Eigen::Vector3d> model, data, scaled;
  const Eigen::Isometry3d T = someTransform();
  for (int k = 0; k < 50; ++k) {
    model.emplace_back(g(rng), g(rng), g(rng));
    data.push_back(T * model.back());
    scaled.push_back(2.5 * (T.linear() * model.back()) + T.translation());
  }
  const Alignment rigid = alignPoints(model, data);
  EXPECT_TRUE(rigid.rotation.isApprox(T.linear(), 1e-9));
  EXPECT_TRUE(rigid.translation.isApprox(T.translation(), 1e-9));
  EXPECT_DOUBLE_EQ(rigid.scale, 1.0);
  const Alignment sim = alignPoints(model, scaled, true);
  EXPECT_NEAR(sim.scale, 2.5, 1e-9);
  EXPECT_TRUE(sim.rotation.isApprox(T.linear(), 1e-9));
  EXPECT_NEAR(sim.rotation.determinant(), 1.0, 1e-12);
}

TEST(Alignment, NeverReturnsAReflection) {
  // Planar, mirrored data: the best orthogonal map is a reflection, which must be refused (det = +1).
  std::vector<Eigen::Vector3d> model{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 0.5, 0}};
  std::vector<Eigen::Vector3d> data;
  for (const auto& p : model) data.emplace_back(p.x(), -p.y(), 0);
  EXPECT_NEAR(alignPoints(model, data).rotation.determinant(), 1.0, 1e-12);
  EXPECT_THROW(alignPoints({}, {}), std::invalid_argument);
}

TEST(Ate, ZeroForARigidlyMovedCopyAndDetectsDrift) {
  const Trajectory gt = circle(200, 0.01);
  Trajectory est = gt;
  const Eigen::Isometry3d T = someTransform();
  for (auto& p : est) p = StampedPose::fromIsometry(p.timestamp + 0.004, T * p.isometry());
  const AteResult r = computeAte(gt, est);
  EXPECT_EQ(r.stats.count, 200u);
  EXPECT_LT(r.stats.rmse, 1e-9);

  // A scaled copy: SE(3) sees an error, Sim(3) none.
  Trajectory big = gt;
  for (auto& p : big) p.translation *= 1.5;
  EXPECT_GT(computeAte(gt, big).stats.rmse, 0.05);
  AteOptions sim;
  sim.sim3 = true;
  const AteResult s = computeAte(gt, big, sim);
  EXPECT_LT(s.stats.rmse, 1e-9);
  EXPECT_NEAR(s.alignment.scale, 1.0 / 1.5, 1e-9);
  // --scale undoes it too
  AteOptions pre;
  pre.scale = 1.0 / 1.5;
  EXPECT_LT(computeAte(gt, big, pre).stats.rmse, 1e-9);
}

TEST(Ate, TooFewPairsIsAnError) {
  const Trajectory gt = circle(10, 0.01);
  Trajectory est = gt;
  for (auto& p : est) p.timestamp += 100.0;
  EXPECT_THROW(computeAte(gt, est), std::invalid_argument);
  AteOptions opt;
  opt.offset = -100.0;
  EXPECT_EQ(computeAte(gt, est, opt).stats.count, 10u);
}

TEST(Rpe, ZeroForACopyInAnotherFrameAndMeasuresAKnownStepError) {
  const Trajectory gt = circle(300, 0.01);
  Trajectory est = gt;
  const Eigen::Isometry3d T = someTransform();
  for (auto& p : est) p = StampedPose::fromIsometry(p.timestamp, T * p.isometry());
  const RpeResult r = computeRpe(gt, est);
  EXPECT_GT(r.translation.count, 100u);
  EXPECT_LT(r.translation.rmse, 1e-9);
  EXPECT_LT(r.rotation_deg.rmse, 1e-6);

  // On a path without rotation, every estimated pose shifted along x by 1 cm per second: the 1 s RPE is 1 cm.
  Trajectory line = gt;
  for (auto& p : line) p.rotation.setIdentity();
  Trajectory drift = line;
  for (auto& p : drift) {
    Eigen::Isometry3d M = p.isometry();
    M.translate(Eigen::Vector3d(0.01 * (p.timestamp - 1000.0), 0, 0));
    p = StampedPose::fromIsometry(p.timestamp, M);
  }
  RpeOptions opt;
  opt.unit = DeltaUnit::Frames;
  opt.delta = 100;
  const RpeResult d = computeRpe(line, drift, opt);
  EXPECT_NEAR(d.translation.median, 0.01, 1e-9);
  EXPECT_LT(d.rotation_deg.max, 1e-6);
}

TEST(Rpe, UnitsAndPairCap) {
  const Trajectory gt = circle(300, 0.01);
  EXPECT_EQ(parseDeltaUnit("m"), DeltaUnit::Metres);
  EXPECT_THROW(parseDeltaUnit("km"), std::invalid_argument);
  for (DeltaUnit u : {DeltaUnit::Seconds, DeltaUnit::Frames, DeltaUnit::Metres, DeltaUnit::Radians}) {
    RpeOptions opt;
    opt.unit = u;
    opt.delta = u == DeltaUnit::Frames ? 10 : 0.1;
    EXPECT_LT(computeRpe(gt, gt, opt).translation.max, 1e-12);
  }
  RpeOptions cap;
  cap.unit = DeltaUnit::Frames;
  cap.delta = 1;
  cap.max_pairs = 50;
  EXPECT_EQ(computeRpe(gt, gt, cap).pairs.size(), 50u);
}
