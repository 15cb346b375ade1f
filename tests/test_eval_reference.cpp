// The official TUM tools' figures on real ground truth and published trajectories (../shared/tum_reference/
// EXPECTED.tsv) must be reproduced to 1e-6 m and 1e-5 deg.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "eval/ate.hpp"
#include "eval/rpe.hpp"
#include "helpers/temp_dir.hpp"
#include "io/trajectory_io.hpp"

using namespace ilslam;

TEST(EvalReference, ReproducesEveryRowOfTheOfficialTools) {
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  const auto root = shared / "tum_reference";
  std::ifstream in(root / "EXPECTED.tsv");
  ASSERT_TRUE(in);
  std::string line;
  int rows = 0;
  // The table prints 6 decimals, so it is itself exact only to 5e-7.
  const double tol_m = 1e-6, tol_deg = 1e-5;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string gt_file, est_file;
    std::size_t ate_pairs, rpe_pairs;
    double ate[6], rpe[6];
    ss >> gt_file >> est_file >> ate_pairs;
    for (double& v : ate) ss >> v;
    ss >> rpe_pairs;
    for (double& v : rpe) ss >> v;
    ASSERT_FALSE(ss.fail()) << line;
    SCOPED_TRACE(est_file);

    const Trajectory gt = readTrajectory(root / gt_file);
    const Trajectory est = readTrajectory(root / est_file);
    const AteResult a = computeAte(gt, est);
    EXPECT_EQ(a.stats.count, ate_pairs);
    EXPECT_NEAR(a.stats.rmse, ate[0], tol_m);
    EXPECT_NEAR(a.stats.mean, ate[1], tol_m);
    EXPECT_NEAR(a.stats.median, ate[2], tol_m);
    EXPECT_NEAR(a.stats.std, ate[3], tol_m);
    EXPECT_NEAR(a.stats.min, ate[4], tol_m);
    EXPECT_NEAR(a.stats.max, ate[5], tol_m);

    const RpeResult r = computeRpe(gt, est);  // defaults: --fixed_delta --delta 1 --delta_unit s
    EXPECT_EQ(r.translation.count, rpe_pairs);
    EXPECT_NEAR(r.translation.rmse, rpe[0], tol_m);
    EXPECT_NEAR(r.translation.mean, rpe[1], tol_m);
    EXPECT_NEAR(r.translation.median, rpe[2], tol_m);
    EXPECT_NEAR(r.translation.std, rpe[3], tol_m);
    EXPECT_NEAR(r.rotation_deg.rmse, rpe[4], tol_deg);
    EXPECT_NEAR(r.rotation_deg.mean, rpe[5], tol_deg);
    ++rows;
  }
  EXPECT_EQ(rows, 6);
}
