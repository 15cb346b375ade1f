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

#include "dynamic/detection.hpp"

namespace ilslam {

struct YoloSettings {
  std::filesystem::path model;
  int input_size = 0;             // 0: read from the model file name (_320 / _640), else 640
  float confidence = 0.25f;
  float nms_iou = 0.45f;
  std::set<int> classes;          // COCO ids to keep; empty keeps all
};

class YoloV8Detector {
 public:
  // Throws std::runtime_error naming the file for a missing or unloadable model.
  explicit YoloV8Detector(const YoloSettings& settings);
  std::vector<Detection> detect(const cv::Mat& bgr);
  bool segmentation() const { return segmentation_; }
  int inputSize() const { return input_size_; }

 private:
  YoloSettings settings_;
  cv::dnn::Net net_;
  int input_size_;
  bool segmentation_ = false;
  std::vector<std::string> output_names_;
};

// Letterbox geometry shared by every YOLO backend: scale and padding from image to model input.
struct Letterbox {
  float scale;
  int pad_x, pad_y;
};
Letterbox letterbox(const cv::Mat& bgr, int size, cv::Mat& out_rgb_float);

}  // namespace ilslam
