#include <gtest/gtest.h>

#include "helpers/temp_dir.hpp"
#include "io/trajectory_io.hpp"

using namespace ilslam;

TEST(TrajectoryIo, WriteThenReadRoundTrips) {
  test::TempDir dir;
  Trajectory t;
  for (int k = 0; k < 5; ++k) {
    StampedPose p;
    p.timestamp = 1341846313.592026 + k * 0.033;
    p.translation = {0.1 * k, -0.2 * k, 1.5};
    p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d(1, 2, 3).normalized()));
    t.push_back(p);
  }
  const auto f = dir.path() / "out" / "CameraTrajectory.txt";
  writeTrajectory(f, t, "test");
  EXPECT_FALSE(std::filesystem::exists(f.string() + ".tmp"));
  Warnings w;
  const auto back = readTrajectory(f, &w);
  EXPECT_TRUE(w.empty());
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_NEAR(back[k].timestamp, t[k].timestamp, 1e-6);
    EXPECT_TRUE(back[k].translation.isApprox(t[k].translation, 1e-9));
    EXPECT_NEAR(back[k].rotation.angularDistance(t[k].rotation), 0.0, 1e-8);
  }
}

TEST(TrajectoryIo, ReadsTumVariantsAndReportsProblems) {
  test::TempDir dir;
  const auto f = dir.write("est.txt",
                           "# comment\n"
                           "2.0 1 0 0 0 0 0 1\n"
                           "1.0,0,0,0,0,0,0,1\n"    // comma separated, out of order
                           "3.0 nan 0 0 0 0 0 1\n"  // NaN: skipped
                           "4.0 1 1 1 0 0 0 0\n"    // zero quaternion: skipped
                           "5.0 1 1 1 0 0 0 2\n"    // non-unit quaternion: normalised
                           "2.0 7 0 0 0 0 0 1\n");  // repeated stamp: later line wins
  Warnings w;
  const auto t = readTrajectory(f, &w);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t[0].timestamp, 1.0);
  EXPECT_DOUBLE_EQ(t[1].timestamp, 2.0);
  EXPECT_DOUBLE_EQ(t[1].translation.x(), 7.0);
  EXPECT_NEAR(t[2].rotation.norm(), 1.0, 1e-12);
  EXPECT_TRUE(w.contains("est.txt:3: time stamp 1.000000 is before"));
  EXPECT_TRUE(w.contains("est.txt:4: line has NaN"));
  EXPECT_TRUE(w.contains("est.txt:5: quaternion is all zero"));
  EXPECT_TRUE(w.contains("est.txt:6: quaternion has norm 2.000000"));
  EXPECT_TRUE(w.contains("est.txt:7: time stamp 2.000000 repeats line 2"));
}

TEST(TrajectoryIo, MalformedLinesAreErrorsWithLine) {
  test::TempDir dir;
  auto errorOf = [&](const std::string& text) -> std::string {
    try {
      readTrajectory(dir.write("t.txt", text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(errorOf("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n").find("t.txt:2: expected 8 values"), std::string::npos);
  EXPECT_NE(errorOf("1 0 0 0 0 0 0 1\n2 0 0 x 0 0 0 1\n").find("t.txt:2: expected a number for tz, found 'x'"),
            std::string::npos);
  EXPECT_TRUE(readTrajectory(dir.write("empty.txt", "# nothing\n")).empty());
}

TEST(TrajectoryIo, ReadsRealTumGroundTruth) {
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  Warnings w;
  const auto t = readTrajectory(shared / "tum_reference/rgbd_dataset_freiburg1_xyz/groundtruth.txt", &w);
  EXPECT_EQ(t.size(), 3000u);
  EXPECT_DOUBLE_EQ(t.front().timestamp, 1305031098.6659);
  EXPECT_DOUBLE_EQ(t.front().translation.z(), 1.6380);
}

TEST(TrajectoryIo, WriteFailureIsAnErrorAndKeepsExistingFile) {
  test::TempDir dir;
  const auto f = dir.write("keep.txt", "1 0 0 0 0 0 0 1\n");
  // A folder where the temporary file should go makes the write fail; the existing file must be untouched.
  std::filesystem::create_directory(f.string() + ".tmp");
  EXPECT_THROW(writeTrajectory(f, {StampedPose{}}), std::exception);
  EXPECT_EQ(readTrajectory(f).size(), 1u);
}
