#pragma once
// YOLOv8 (detection and instance segmentation) from an ONNX file, run with OpenCV DNN: letterbox to the model's
// square input (centred, pad 114), RGB in [0, 1]; output rows (cx, cy, w, h, 80 class scores[, 32 mask
// coefficients]); class-wise NMS; masks = sigmoid(coefficients . prototypes) cropped to the box.
#include <filesystem>
#include <memory>
#include <opencv2/dnn.hpp>
#include <set>
#include <string>
#include <vector>

#include "ilslam/detection.hpp"

namespace ilslam {

// Runs the network: image blob (1x3xSxS float) in, raw output tensors out.
class InferenceBackend {
 public:
  virtual ~InferenceBackend() = default;
  virtual std::vector<cv::Mat> run(const cv::Mat& blob) = 0;
  virtual const char* name() const = 0;
};

// "opencv" (always built) or "onnxruntime" (when the build found it); "auto" picks ONNX Runtime when available.
// Throws std::runtime_error naming the model file when it cannot be loaded, or for an unknown/unavailable backend.
std::unique_ptr<InferenceBackend> makeInferenceBackend(const std::string& backend, const std::filesystem::path& model,
                                                       int threads);
bool onnxRuntimeAvailable();

struct YoloSettings {
  std::string backend = "auto";
  int threads = 1;  // inference threads
  std::filesystem::path model;
  int input_size = 0;  // 0: read from the model file name (_320 / _640), else 640
  float confidence = 0.25f;
  float nms_iou = 0.45f;
  std::set<int> classes;  // COCO ids to keep; empty keeps all
};

class YoloV8Detector {
 public:
  // Throws std::runtime_error naming the file for a missing or unloadable model.
  explicit YoloV8Detector(const YoloSettings& settings);
  std::vector<Detection> detect(const cv::Mat& bgr);
  bool segmentation() const { return segmentation_; }
  int inputSize() const { return input_size_; }
  const char* backendName() const { return backend_->name(); }

 private:
  YoloSettings settings_;
  std::unique_ptr<InferenceBackend> backend_;
  int input_size_;
  bool segmentation_ = false;
};

// Letterbox geometry shared by every YOLO backend: scale and padding from image to model input.
struct Letterbox {
  float scale;
  int pad_x, pad_y;
};
Letterbox letterbox(const cv::Mat& bgr, int size, cv::Mat& out_rgb_float);

}  // namespace ilslam
