// Holding up on data nobody tuned to (issue 17): the geometric checks must not remove static keypoints because a
// camera is noisier or a keypoint sits on a depth edge, and tracking keeps a pose when people fill the view.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "dynamic/dynamic_filter.hpp"

using namespace ilslam;

namespace {

// Static points of a room seen from two camera poses 5 cm apart (with a small yaw), flow positions with Gaussian
// noise of `noise_px` (blur and image noise of a real camera), and 40 points of a walker stepping 3 cm downwards,
// across the epipolar lines.
struct NoisyFlow {
  std::vector<cv::KeyPoint> kps;
  FlowTracks flow;
  std::vector<char> on_walker;
};

cv::Point2f project(const cv::Vec3d& X) {
  return {static_cast<float>(525 * X[0] / X[2] + 319.5), static_cast<float>(525 * X[1] / X[2] + 239.5)};
}

NoisyFlow makeNoisyFlow(double noise_px) {
  NoisyFlow v;
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(0, 0.8 * CV_PI / 180.0, 0), R);
  const cv::Vec3d t(-0.05, 0.0, 0.01);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-1.6, 1.6), uy(-1.1, 1.1), uz(1.2, 4.5);
  std::normal_distribution<double> noise(0.0, noise_px);
  while (v.kps.size() < 540) {
    const bool walker = v.kps.size() < 40;
    const cv::Vec3d X =
        walker ? cv::Vec3d(0.3 * ux(rng) / 1.6, 0.5 * uy(rng) / 1.1, 2.0) : cv::Vec3d(ux(rng), uy(rng), uz(rng));
    const cv::Point2f p = project(X);
    const cv::Point2f c = project(R * (walker ? X + cv::Vec3d(0, 0.03, 0) : X) + t) +
                          cv::Point2f(static_cast<float>(noise(rng)), static_cast<float>(noise(rng)));
    if (p.x < 8 || p.y < 8 || p.x > 631 || p.y > 471 || c.x < 8 || c.y < 8 || c.x > 631 || c.y > 471) continue;
    v.kps.emplace_back(c, 7.f);
    v.flow.prev.push_back(p);
    v.flow.valid.push_back(1);
    v.on_walker.push_back(walker);
  }
  return v;
}

std::pair<double, double> removedShares(const NoisyFlow& v, const std::vector<char>& keep) {
  int on = 0, off = 0, walkers = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    walkers += v.on_walker[i];
    if (!keep[i]) (v.on_walker[i] ? on : off)++;
  }
  return {static_cast<double>(on) / walkers, static_cast<double>(off) / (keep.size() - walkers)};
}

}  // namespace

TEST(Generalisation, EpipolarThresholdFollowsTheCamerasNoiseSoStaticPointsStay) {
  const NoisyFlow v = makeNoisyFlow(0.7);
  DynamicSettings fixed;
  fixed.epipolar_noise_factor = 0;  // the paper's fixed 1 px
  std::vector<char> keep(v.kps.size(), 1);
  const EpipolarResult rf = epipolarCheck(v.flow, cv::Mat(), v.kps, keep, fixed);
  ASSERT_EQ(rf.outcome, EpipolarOutcome::Checked);
  const auto [walker_fixed, static_fixed] = removedShares(v, keep);
  keep.assign(v.kps.size(), 1);
  const EpipolarResult ra = epipolarCheck(v.flow, cv::Mat(), v.kps, keep, DynamicSettings{});
  ASSERT_EQ(ra.outcome, EpipolarOutcome::Checked);
  const auto [walker_adaptive, static_adaptive] = removedShares(v, keep);
  std::printf("noise 0.7 px: fixed 1 px removes %.1f %% static, %.0f %% walker; adaptive (%.2f px) %.1f %%, %.0f %%\n",
              100 * static_fixed, 100 * walker_fixed, ra.threshold_px, 100 * static_adaptive, 100 * walker_adaptive);
  EXPECT_GT(static_fixed, 0.1) << "the scene is not noisy enough to show the problem";
  EXPECT_LT(static_adaptive, 0.02);
  EXPECT_GT(walker_adaptive, 0.8);
  // On a clean camera the threshold stays the paper's.
  const NoisyFlow clean = makeNoisyFlow(0.1);
  keep.assign(clean.kps.size(), 1);
  EXPECT_DOUBLE_EQ(epipolarCheck(clean.flow, cv::Mat(), clean.kps, keep, DynamicSettings{}).threshold_px, 1.0);
}

TEST(Generalisation, AStaticCornerBesideADepthEdgeIsJudgedAtTheFartherDepthToo) {
  // Static corners at 1.5-4.5 m; 40 of them on a far wall (3.5 m) just beside a near cabinet's edge (1.2 m), so
  // that their 3 x 3 depths straddle the edge; 20 silhouette corners of a walker (1 m, the far wall beside them)
  // that moves 6 cm on its own. The camera moves 5 cm sideways.
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1);
  cv::Mat prev_depth(480, 640, CV_32F, cv::Scalar(0));
  cv::Mat taken(480, 640, CV_8U, cv::Scalar(0));
  const cv::Vec3d t(-0.05, 0, 0.01);
  std::vector<cv::KeyPoint> kps;
  FlowTracks flow;
  std::vector<char> kind;  // 0 plain static, 1 static beside an edge, 2 walker silhouette
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(30, 610), uy(30, 450), uz(1.5, 4.5);
  while (kps.size() < 400) {
    const int k = kps.size() < 40 ? 1 : (kps.size() < 60 ? 2 : 0);
    const cv::Point2f p(static_cast<float>(ux(rng)), static_cast<float>(uy(rng)));
    const cv::Rect patch(cvRound(p.x) - 1, cvRound(p.y) - 1, 3, 3);
    if (cv::countNonZero(taken(patch + cv::Size(6, 6) - cv::Point(3, 3))) > 0) continue;
    taken(patch).setTo(255);
    const double z = k == 0 ? uz(rng) : (k == 1 ? 3.5 : 1.0);
    prev_depth(patch).setTo(static_cast<float>(z));
    if (k == 1) prev_depth(cv::Rect(patch.x + 2, patch.y, 1, 3)).setTo(1.2f);  // the cabinet's edge
    if (k == 2) prev_depth(cv::Rect(patch.x + 2, patch.y, 1, 3)).setTo(3.5f);  // the wall beside the walker
    const cv::Vec3d X((p.x - 319.5) * z / 525, (p.y - 239.5) * z / 525, z);
    kps.emplace_back(project(X + t + (k == 2 ? cv::Vec3d(0.06, 0, 0) : cv::Vec3d(0, 0, 0))), 7.f);
    flow.prev.push_back(p);
    flow.valid.push_back(1);
    kind.push_back(static_cast<char>(k));
  }
  auto run = [&](bool both_sides, int& edge_removed, int& walker_removed) {
    DynamicSettings s;
    s.depth_edge_both_sides = both_sides;
    std::vector<char> keep(kps.size(), 1);
    const ReprojectionResult r = reprojectionCheck(flow, prev_depth, cv::Mat(), K, cv::Mat(), kps, keep, s);
    ASSERT_TRUE(r.checked);
    edge_removed = walker_removed = 0;
    for (std::size_t i = 0; i < kps.size(); ++i) {
      edge_removed += kind[i] == 1 && !keep[i];
      walker_removed += kind[i] == 2 && !keep[i];
    }
  };
  int edge_near_only = 0, walker_near_only = 0, edge_both = 0, walker_both = 0;
  run(false, edge_near_only, walker_near_only);
  run(true, edge_both, walker_both);
  EXPECT_GE(edge_near_only, 35) << "with the nearer depth alone the wall corners look like movers";
  EXPECT_LE(edge_both, 2);
  EXPECT_GE(walker_both, 18);  // of 20: neither depth explains the walker's own motion
}
