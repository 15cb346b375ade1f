// YOLOv8n forward + pre/post-processing time per frame on a real photo, per backend, input size and threads; and the
// dynamic-region mask made from a frame's boxes, whole or refined by depth.
// Run: build/bin/bench_detector (needs ../shared/models and ../shared/images, or ILSLAM_SHARED_DIR).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dynamic/dynamic_filter.hpp"
#include "dynamic/yolo_v8.hpp"

using namespace ilslam;

namespace {

std::filesystem::path shared() {
  if (const char* e = std::getenv("ILSLAM_SHARED_DIR")) return e;
  return std::filesystem::path(ILSLAM_SHARED_DIR);
}

void BM_Yolo(benchmark::State& state, const std::string& backend, const std::string& model) {
  if (backend == "onnxruntime" && !onnxRuntimeAvailable()) {
    state.SkipWithError("built without ONNX Runtime");
    return;
  }
  cv::Mat img = cv::imread((shared() / "images/vtest_200.png").string());
  if (img.empty()) {
    state.SkipWithError("shared images not found");
    return;
  }
  cv::resize(img, img, cv::Size(640, 480));  // the camera's size
  YoloSettings s;
  s.model = shared() / "models" / model;
  s.backend = backend;
  s.threads = static_cast<int>(state.range(0));
  YoloV8Detector det(s);
  for (auto _ : state) benchmark::DoNotOptimize(det.detect(img).size());
}

// Two people (upright ellipses at 1.5 and 2 m, in 250 x 450 and 150 x 300 boxes) in front of a wall at 3.5 m.
void BM_RegionMask(benchmark::State& state) {
  cv::Mat depth(480, 640, CV_32F, cv::Scalar(3.5f));
  cv::ellipse(depth, {200, 240}, {80, 200}, 0, 0, 360, cv::Scalar(1.5f), -1);
  cv::ellipse(depth, {500, 200}, {50, 130}, 0, 0, 360, cv::Scalar(2.0f), -1);
  const std::vector<Detection> dets{{0, "person", 0.9f, cv::Rect2f(75, 20, 250, 450), cv::Mat()},
                                    {0, "person", 0.8f, cv::Rect2f(425, 50, 150, 300), cv::Mat()}};
  DynamicSettings s;
  const cv::Mat no_depth;
  const bool by_depth = state.range(0) != 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(dynamicRegionMask(dets, depth.size(), s, by_depth ? depth : no_depth).data);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Yolo, ort_320, std::string("onnxruntime"), std::string("yolov8n_deq_fp32_320.onnx"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Yolo, ort_640, std::string("onnxruntime"), std::string("yolov8n_deq_fp32_640.onnx"))
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Yolo, opencv_320, std::string("opencv"), std::string("yolov8n_deq_fp32_320.onnx"))
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Yolo, ort_seg_320, std::string("onnxruntime"), std::string("yolov8n-seg_deq_fp32_320.onnx"))
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

BENCHMARK(BM_RegionMask)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
