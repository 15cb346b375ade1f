// YOLOv8n forward + pre/post-processing time per frame on a real photo, per backend, input size and threads.
// Run: build/bin/bench_detector (needs ../shared/models and ../shared/images, or ILSLAM_SHARED_DIR).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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

}  // namespace

BENCHMARK_CAPTURE(BM_Yolo, ort_320, std::string("onnxruntime"), std::string("yolov8n_deq_fp32_320.onnx"))
    ->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Yolo, ort_640, std::string("onnxruntime"), std::string("yolov8n_deq_fp32_640.onnx"))
    ->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Yolo, opencv_320, std::string("opencv"), std::string("yolov8n_deq_fp32_320.onnx"))
    ->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Yolo, ort_seg_320, std::string("onnxruntime"), std::string("yolov8n-seg_deq_fp32_320.onnx"))
    ->Arg(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
