#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "helpers/temp_dir.hpp"
#include "io/tum_dataset.hpp"

using namespace ilslam;

namespace {

const char* kRgbHeader = "# color images\n# file: 'test.bag'\n# timestamp filename\n";
const char* kDepthHeader = "# depth maps\n# file: 'test.bag'\n# timestamp filename\n";

// A small sequence in TUM layout: n frames of 32x24 images, depth stamps 5 ms after the rgb stamps.
void writeSequence(const test::TempDir& dir, int n) {
  std::string rgb = kRgbHeader, depth = kDepthHeader;
  for (int k = 0; k < n; ++k) {
    const double t = 100.0 + k / 30.0;
    const std::string rn = cv::format("rgb/%.6f.png", t), dn = cv::format("depth/%.6f.png", t + 0.005);
    rgb += cv::format("%.6f %s\n", t, rn.c_str());
    depth += cv::format("%.6f %s\n", t + 0.005, dn.c_str());
    std::filesystem::create_directories(dir.path() / "rgb");
    std::filesystem::create_directories(dir.path() / "depth");
    cv::Mat colour(24, 32, CV_8UC3, cv::Scalar(10 * k, 20, 30));
    cv::imwrite((dir.path() / rn).string(), colour);
    cv::Mat d(24, 32, CV_16UC1, cv::Scalar(5000 + k));
    d.at<uint16_t>(0, 0) = 0;  // a missing measurement
    cv::imwrite((dir.path() / dn).string(), d);
  }
  dir.write("rgb.txt", rgb);
  dir.write("depth.txt", depth);
}

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TumDataset, OpensAndLoadsFramesLazily) {
  test::TempDir dir;
  writeSequence(dir, 5);
  const auto ds = TumDataset::open(dir.path());
  ASSERT_EQ(ds.size(), 5u);
  EXPECT_TRUE(ds.warnings().empty());
  EXPECT_NEAR(ds.record(2).depth_stamp - ds.record(2).rgb_stamp, 0.005, 1e-9);
  const RgbdFrame f = ds.load(3);
  EXPECT_EQ(f.rgb.type(), CV_8UC3);
  EXPECT_EQ(f.depth.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(f.depth.at<float>(5, 5), 5003.0f / 5000.0f);
  EXPECT_EQ(f.depth.at<float>(0, 0), 0.0f);
  EXPECT_EQ(f.rgb.at<cv::Vec3b>(1, 1)[0], 30);
  EXPECT_DOUBLE_EQ(f.timestamp, ds.record(3).rgb_stamp);
  EXPECT_FALSE(ds.groundTruth().has_value());
}

TEST(TumDataset, IndexDoesNotReadImagesAndMissingImageIsReportedAtLoad) {
  test::TempDir dir;
  writeSequence(dir, 3);
  const auto ds = TumDataset::open(dir.path());
  std::filesystem::remove(dir.path() / ds.record(1).rgb);
  EXPECT_NO_THROW(ds.load(0));
  const std::string msg = errorOf([&] { ds.load(1); });
  EXPECT_NE(msg.find(ds.record(1).rgb.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("not found"), std::string::npos) << msg;
}

TEST(TumDataset, MissingFolderAndListsAreErrorsNamingThePath) {
  test::TempDir dir;
  EXPECT_NE(errorOf([&] { TumDataset::open(dir.path() / "nope"); }).find("dataset folder not found"),
            std::string::npos);
  dir.write("depth.txt", kDepthHeader);
  const std::string msg = errorOf([&] { TumDataset::open(dir.path()); });
  EXPECT_NE(msg.find("rgb.txt: file not found"), std::string::npos) << msg;
}

TEST(TumDataset, MalformedLineNamesFileAndLine) {
  test::TempDir dir;
  writeSequence(dir, 3);
  dir.write("depth.txt", std::string(kDepthHeader) + "100.005 depth/a.png\n1O0.04 depth/b.png\n");
  const std::string msg = errorOf([&] { TumDataset::open(dir.path()); });
  EXPECT_NE(msg.find("depth.txt:5: expected a number for the time stamp, found '1O0.04'"), std::string::npos) << msg;
}

TEST(TumDataset, WrongImageTypesAndEmptyFilesAreClearErrors) {
  test::TempDir dir;
  writeSequence(dir, 3);
  const auto ds = TumDataset::open(dir.path());
  // 8-bit depth (a common mistake: a depth map saved as a picture)
  cv::imwrite((dir.path() / ds.record(0).depth).string(), cv::Mat(24, 32, CV_8UC1, cv::Scalar(7)));
  std::string msg = errorOf([&] { ds.load(0); });
  EXPECT_NE(msg.find("expected a 16-bit single-channel depth PNG, found 8-bit"), std::string::npos) << msg;
  // 16-bit colour image
  cv::imwrite((dir.path() / ds.record(1).rgb).string(), cv::Mat(24, 32, CV_16UC3, cv::Scalar(7, 7, 7)));
  msg = errorOf([&] { ds.load(1); });
  EXPECT_NE(msg.find("expected an 8-bit colour image"), std::string::npos) << msg;
  // empty file
  dir.write(ds.record(2).rgb.string(), "");
  msg = errorOf([&] { ds.load(2); });
  EXPECT_NE(msg.find("cannot decode rgb image"), std::string::npos) << msg;
}

TEST(TumDataset, SizeMismatchBetweenRgbAndDepthIsAnError) {
  test::TempDir dir;
  writeSequence(dir, 2);
  const auto ds = TumDataset::open(dir.path());
  cv::imwrite((dir.path() / ds.record(0).depth).string(), cv::Mat(12, 16, CV_16UC1, cv::Scalar(7)));
  EXPECT_NE(errorOf([&] { ds.load(0); }).find("depth image is 16x12"), std::string::npos);
}

TEST(TumDataset, NonIncreasingStampsWarnAndAreSorted) {
  test::TempDir dir;
  writeSequence(dir, 3);
  dir.write("rgb.txt", std::string(kRgbHeader) +
                           "100.066667 rgb/100.066667.png\n100.000000 rgb/100.000000.png\n"
                           "100.033333 rgb/100.033333.png\n");
  const auto ds = TumDataset::open(dir.path());
  ASSERT_EQ(ds.size(), 3u);
  EXPECT_LT(ds.record(0).rgb_stamp, ds.record(1).rgb_stamp);
  EXPECT_LT(ds.record(1).rgb_stamp, ds.record(2).rgb_stamp);
  EXPECT_TRUE(ds.warnings().contains("rgb.txt:5: time stamp 100.000000 is not after"));
}

TEST(TumDataset, RgbWithoutDepthPartnerWarnsAndNoneAtAllIsAnError) {
  test::TempDir dir;
  writeSequence(dir, 3);
  dir.write("rgb.txt", std::string(kRgbHeader) +
                           "100.000000 rgb/100.000000.png\n100.033333 rgb/100.033333.png\n"
                           "100.066667 rgb/100.066667.png\n200.0 rgb/late.png\n");
  const auto ds = TumDataset::open(dir.path());
  EXPECT_EQ(ds.size(), 3u);
  EXPECT_TRUE(ds.warnings().contains("rgb.txt:7: 1 of 4 rgb images have no depth image")) << ds.warnings().all()[0];

  dir.write("rgb.txt", std::string(kRgbHeader) + "300.0 rgb/x.png\n");
  const std::string msg = errorOf([&] { TumDataset::open(dir.path()); });
  EXPECT_NE(msg.find("no rgb image has a depth image within 0.02 s"), std::string::npos) << msg;
}

TEST(TumDataset, UsesAnAssociationsFileWhenGiven) {
  test::TempDir dir;
  writeSequence(dir, 3);
  const auto ds = TumDataset::open(dir.path());
  std::string text = "# t_rgb rgb t_depth depth\n";
  for (std::size_t k = 0; k < 2; ++k)
    text += cv::format("%.6f %s %.6f %s\n", ds.record(k).rgb_stamp, ds.record(k).rgb.c_str(), ds.record(k).depth_stamp,
                       ds.record(k).depth.c_str());
  dir.write("associations.txt", text);
  DatasetOptions opt;
  opt.associations = "associations.txt";
  const auto assoc = TumDataset::open(dir.path(), opt);
  ASSERT_EQ(assoc.size(), 2u);
  EXPECT_NO_THROW(assoc.load(1));

  dir.write("bad_assoc.txt", "1.0 rgb/a.png 1.0\n");
  opt.associations = dir.path() / "bad_assoc.txt";
  EXPECT_NE(errorOf([&] { TumDataset::open(dir.path(), opt); }).find("bad_assoc.txt:1: expected 't_rgb rgb/x.png"),
            std::string::npos);
}

TEST(TumDataset, DepthFactorIsApplied) {
  test::TempDir dir;
  writeSequence(dir, 1);
  DatasetOptions opt;
  opt.depth_factor = 1000.0;
  EXPECT_FLOAT_EQ(TumDataset::open(dir.path(), opt).load(0).depth.at<float>(3, 3), 5.0f);
}
