#pragma once
// An object detection in image pixels, from a detector or a detections file.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace ilslam {

struct Detection {
  int class_id = -1;       // COCO index (0 = person); -1 when only the name is known
  std::string class_name;  // COCO name, e.g. "person"
  float score = 0.f;
  cv::Rect2f box;  // x, y, width, height in pixels of the input image
  cv::Mat mask;    // optional CV_8U, input image size, 255 inside the instance (segmentation models)
};

// The 80 COCO class names in the order of YOLO models' outputs.
const std::vector<std::string>& cocoClassNames();
// Index of a COCO class name, or -1.
int cocoClassIndex(const std::string& name);

// Intersection over union of two boxes.
float iou(const cv::Rect2f& a, const cv::Rect2f& b);

// The box grown by m pixels on every side.
inline cv::Rect2f grown(const cv::Rect2f& b, float m) { return {b.x - m, b.y - m, b.width + 2 * m, b.height + 2 * m}; }

}  // namespace ilslam
