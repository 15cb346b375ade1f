// YOLOv8 on OpenCV DNN, on real photographs of people (../shared/images/README.md lists what it finds there).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "dynamic/yolo_v8.hpp"
#include "helpers/temp_dir.hpp"

using namespace ilslam;

namespace {
float bestIou(const std::vector<Detection>& dets, const cv::Rect2f& box) {
  float best = 0;
  for (const auto& d : dets)
    if (d.class_name == "person") best = std::max(best, iou(d.box, box));
  return best;
}
}  // namespace

TEST(YoloV8, FindsTheListedPeopleInRealPhotos) {
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  YoloSettings s;
  s.model = shared / "models/yolov8n_deq_fp32_640.onnx";
  YoloV8Detector det(s);
  EXPECT_EQ(det.inputSize(), 640);
  EXPECT_FALSE(det.segmentation());
  const auto b1 = det.detect(cv::imread((shared / "images/basketball1.png").string()));
  EXPECT_GE(bestIou(b1, {34, 79, 129, 397}), 0.7f);
  EXPECT_GE(bestIou(b1, {434, 21, 205, 443}), 0.7f);
  const auto vt = det.detect(cv::imread((shared / "images/vtest_200.png").string()));
  EXPECT_EQ(std::count_if(vt.begin(), vt.end(), [](const Detection& d) { return d.class_name == "person"; }), 7);
  const auto messi = det.detect(cv::imread((shared / "images/messi5.jpg").string()));
  EXPECT_TRUE(
      std::any_of(messi.begin(), messi.end(), [](const Detection& d) { return d.class_name == "sports ball"; }));
}

TEST(YoloV8, SegmentationMasksCoverThePersonInsideItsBox) {
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  YoloSettings s;
  s.model = shared / "models/yolov8n-seg_deq_fp32_320.onnx";
  s.classes = {0};
  YoloV8Detector det(s);
  EXPECT_EQ(det.inputSize(), 320);
  EXPECT_TRUE(det.segmentation());
  const cv::Mat img = cv::imread((shared / "images/basketball1.png").string());
  const auto dets = det.detect(img);
  ASSERT_GE(dets.size(), 2u);
  for (const auto& d : dets) {
    ASSERT_EQ(d.mask.size(), img.size());
    const cv::Rect box(cv::Point(static_cast<int>(std::floor(d.box.x)), static_cast<int>(std::floor(d.box.y))),
                       cv::Point(static_cast<int>(std::ceil(d.box.br().x)), static_cast<int>(std::ceil(d.box.br().y))));
    const double inside = cv::countNonZero(d.mask(box & cv::Rect(0, 0, img.cols, img.rows)));
    EXPECT_EQ(inside, cv::countNonZero(d.mask));  // nothing outside the box
    EXPECT_GT(inside / box.area(), 0.25);         // a person fills a good part of its box
    EXPECT_LT(inside / box.area(), 0.95);         // but not all of it: background survives
  }
}

TEST(YoloV8, MissingOrBrokenModelIsAClearError) {
  test::TempDir dir;
  YoloSettings s;
  s.model = dir.path() / "none.onnx";
  try {
    YoloV8Detector d(s);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("none.onnx: detector model not found"), std::string::npos);
  }
  s.model = dir.write("broken.onnx", "not a model");
  EXPECT_THROW(YoloV8Detector{s}, std::runtime_error);
}

TEST(YoloV8, BothBackendsGiveTheSameDetections) {
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  if (!onnxRuntimeAvailable()) GTEST_SKIP() << "built without ONNX Runtime";
  const cv::Mat img = cv::imread((shared / "images/vtest_200.png").string());
  YoloSettings s;
  s.model = shared / "models/yolov8n_deq_fp32_320.onnx";
  s.backend = "opencv";
  const auto a = YoloV8Detector(s).detect(img);
  s.backend = "onnxruntime";
  YoloV8Detector ort(s);
  EXPECT_STREQ(ort.backendName(), "onnxruntime");
  const auto b = ort.detect(img);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].class_id, b[k].class_id);
    EXPECT_NEAR(a[k].score, b[k].score, 0.01);
    EXPECT_GT(iou(a[k].box, b[k].box), 0.98);
  }
  s.backend = "tensorflow";
  EXPECT_THROW(YoloV8Detector{s}, std::runtime_error);
}
