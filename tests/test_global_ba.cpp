// Global bundle adjustment on its own thread (src/loop/global_bundle_adjuster): a newer correction, or stop(), aborts
// a running one and nothing of it is written; one left to finish merges its result into the map.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "helpers/sensor.hpp"
#include "loop/global_bundle_adjuster.hpp"

using namespace ilslam;

namespace {

// 30 keyframes 4 cm apart along x, each seeing all of 600 points 2-4 m ahead at their exact projections (with depth);
// the poses (except the first, the map's anchor) and the points are then disturbed, so that a finished global BA
// moves every one of them. About 18,000 observations: a global BA takes well over 100 ms on one core.
struct DisturbedMap {
  SensorModel sensor = test::fr3Sensor();
  Map map;
  std::vector<KeyFramePtr> kfs;
  std::vector<MapPointPtr> points;
  std::vector<Eigen::Isometry3d> true_poses;

  DisturbedMap() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(-1.2, 1.2), uy(-0.9, 0.9), uz(2.0, 4.0);
    std::normal_distribution<double> noise(0, 0.01);
    std::vector<Eigen::Vector3d> world;
    for (int i = 0; i < 600; ++i) world.emplace_back(ux(rng), uy(rng), uz(rng));
    const PinholeCamera& c = sensor.camera;
    for (int k = 0; k < 30; ++k) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(-0.04 * k, 0, 0);  // T_cw of a camera at x = 0.04 k
      std::vector<cv::KeyPoint> keys;
      std::vector<float> depth;
      for (const auto& X : world) {
        const Eigen::Vector3d p = T * X;
        keys.emplace_back(static_cast<float>(c.fx * p.x() / p.z() + c.cx),
                          static_cast<float>(c.fy * p.y() / p.z() + c.cy), 31.f);
        depth.push_back(static_cast<float>(p.z()));
      }
      Frame f(k, k, keys, cv::Mat::zeros(static_cast<int>(keys.size()), 32, CV_8U), depth, &sensor);
      f.T_cw = T;
      true_poses.push_back(T);
      kfs.push_back(std::make_shared<KeyFrame>(map.nextKeyFrameId(), f));
      map.addKeyFrame(kfs.back());
    }
    kfs.front()->setAnchor(true);
    for (std::size_t i = 0; i < world.size(); ++i) {
      auto p = std::make_shared<MapPoint>(map.nextMapPointId(), world[i], kfs.front().get());
      for (auto& kf : kfs) {
        p->addObservation(kf.get(), i);
        kf->addMapPoint(p, i);
      }
      map.addMapPoint(p);
      points.push_back(p);
    }
    for (std::size_t k = 1; k < kfs.size(); ++k) {
      kfs[k]->setParent(kfs[k - 1].get());
      kfs[k - 1]->addChild(kfs[k].get());
    }
    for (auto& kf : kfs) kf->updateConnections();
    for (std::size_t k = 1; k < kfs.size(); ++k) {
      Eigen::Isometry3d T = kfs[k]->pose();
      T.translation() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      kfs[k]->setPose(T);
    }
    for (auto& p : points) p->setPosition(p->position() + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }

  std::vector<Eigen::Isometry3d> poses() const {
    std::vector<Eigen::Isometry3d> v;
    for (const auto& kf : kfs) v.push_back(kf->pose());
    return v;
  }
  std::vector<Eigen::Vector3d> positions() const {
    std::vector<Eigen::Vector3d> v;
    for (const auto& p : points) v.push_back(p->position());
    return v;
  }
  double poseError() const {  // mean translation error of the keyframes against the truth
    double sum = 0;
    for (std::size_t k = 0; k < kfs.size(); ++k)
      sum += (kfs[k]->pose().translation() - true_poses[k].translation()).norm();
    return sum / kfs.size();
  }
};

bool samePoses(const std::vector<Eigen::Isometry3d>& a, const std::vector<Eigen::Isometry3d>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                    [](const Eigen::Isometry3d& x, const Eigen::Isometry3d& y) { return x.matrix() == y.matrix(); });
}

// The map with local mapping inline and the global BA on its own thread, as the threaded system runs it.
struct ThreadedRig : DisturbedMap {
  LocalMapper mapper{map, MappingSettings{}, false};
  GlobalBundleAdjuster gba{map, mapper, LoopSettings{}, true};
};

}  // namespace

TEST(GlobalBundleAdjuster, StoppedWhileRunningOnItsThreadItWritesNothing) {
  ThreadedRig m;
  GlobalBundleAdjuster& gba = m.gba;
  const auto poses = m.poses();
  const auto positions = m.positions();
  gba.start(1);
  EXPECT_TRUE(gba.running());
  gba.stop();  // as a new loop correction does before it moves the map
  EXPECT_FALSE(gba.running());
  EXPECT_EQ(gba.stats().aborted, 1u);
  EXPECT_EQ(gba.stats().runs, 0u);
  EXPECT_TRUE(samePoses(m.poses(), poses)) << "an aborted global BA moved keyframes";
  EXPECT_EQ(m.positions(), positions) << "an aborted global BA moved points";
}

TEST(GlobalBundleAdjuster, ANewCorrectionAbortsTheRunningOneAndTheNewOneMerges) {
  ThreadedRig m;
  GlobalBundleAdjuster& gba = m.gba;
  const double error_before = m.poseError();
  const auto positions = m.positions();
  gba.start(1);
  gba.start(2);  // the second loop's correction: the first global BA is aborted, then the second one starts
  gba.wait();
  const auto s = gba.stats();
  EXPECT_EQ(s.aborted, 1u);
  EXPECT_EQ(s.runs, 1u);
  EXPECT_GT(s.ms, 0.0);
  std::printf("keyframe error %.2f mm before, %.2f mm after the global BA (%.0f ms)\n", 1000 * error_before,
              1000 * m.poseError(), s.ms);
  EXPECT_LT(m.poseError(), 0.2 * error_before) << "the finished global BA was not merged";
  EXPECT_NE(m.positions(), positions);
  EXPECT_TRUE(m.kfs.front()->pose().isApprox(m.true_poses.front())) << "the anchor moved";
}
