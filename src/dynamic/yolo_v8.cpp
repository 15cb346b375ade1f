#include "dynamic/yolo_v8.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include <fmt/format.h>

namespace ilslam {

Letterbox letterbox(const cv::Mat& bgr, int size, cv::Mat& blob) {
  const float scale = std::min(static_cast<float>(size) / bgr.cols, static_cast<float>(size) / bgr.rows);
  const int w = static_cast<int>(std::round(bgr.cols * scale)), h = static_cast<int>(std::round(bgr.rows * scale));
  const int px = (size - w) / 2, py = (size - h) / 2;
  cv::Mat canvas(size, size, CV_8UC3, cv::Scalar(114, 114, 114)), resized;
  cv::resize(bgr, resized, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  resized.copyTo(canvas(cv::Rect(px, py, w, h)));
  blob = cv::dnn::blobFromImage(canvas, 1.0 / 255.0, cv::Size(), cv::Scalar(), /*swapRB=*/true, false, CV_32F);
  return {scale, px, py};
}

namespace {

class OpenCvBackend : public InferenceBackend {
 public:
  OpenCvBackend(const std::filesystem::path& model, int threads) {
    try {
      net_ = cv::dnn::readNetFromONNX(model.string());
    } catch (const cv::Exception& e) {
      throw std::runtime_error(model.string() + ": cannot load the ONNX model (" + e.msg + ")");
    }
    if (net_.empty()) throw std::runtime_error(model.string() + ": cannot load the ONNX model");
    names_ = net_.getUnconnectedOutLayersNames();
    (void)threads;  // OpenCV DNN uses OpenCV's own thread pool
  }
  std::vector<cv::Mat> run(const cv::Mat& blob) override {
    net_.setInput(blob);
    std::vector<cv::Mat> outs;
    net_.forward(outs, names_);
    return outs;
  }
  const char* name() const override { return "opencv"; }

 private:
  cv::dnn::Net net_;
  std::vector<std::string> names_;
};

}  // namespace

std::unique_ptr<InferenceBackend> makeOnnxRuntimeBackend(const std::filesystem::path& model, int threads);

bool onnxRuntimeAvailable() {
#ifdef ILSLAM_HAVE_ONNXRUNTIME
  return true;
#else
  return false;
#endif
}

std::unique_ptr<InferenceBackend> makeInferenceBackend(const std::string& backend, const std::filesystem::path& model,
                                                       int threads) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model, ec))
    throw std::runtime_error(model.string() + ": detector model not found");
  if (backend == "opencv" || (backend == "auto" && !onnxRuntimeAvailable()))
    return std::make_unique<OpenCvBackend>(model, threads);
  if (backend == "onnxruntime" || backend == "auto") {
    if (!onnxRuntimeAvailable())
      throw std::runtime_error("the onnxruntime backend was not built (scripts/setup.sh fetches ONNX Runtime)");
    return makeOnnxRuntimeBackend(model, threads);
  }
  throw std::runtime_error("unknown detector backend '" + backend + "' (expected auto, opencv or onnxruntime)");
}

namespace {

std::string shapeOf(const cv::Mat& m) {
  std::string s;
  for (int d = 0; d < m.dims; ++d) {
    if (d) s += 'x';
    s += std::to_string(m.size[d]);
  }
  return s.empty() ? "empty" : s;
}

}  // namespace

YoloV8Detector::YoloV8Detector(const YoloSettings& s) : settings_(s) {
  // Checked here because the libraries' own reports (an NMS assertion, ONNX Runtime's shape text) name no setting.
  const std::string model = s.model.string();
  if (!(s.confidence >= 0.f && s.confidence <= 1.f))
    throw std::invalid_argument(fmt::format("detector confidence must be in [0, 1], got {}", s.confidence));
  if (!(s.nms_iou >= 0.f && s.nms_iou <= 1.f))
    throw std::invalid_argument(fmt::format("detector nms_iou must be in [0, 1], got {}", s.nms_iou));
  if (s.threads < 1 || s.threads > 256)
    throw std::invalid_argument(fmt::format("detector threads must be in 1..256, got {}", s.threads));
  if (s.input_size != 0 && (s.input_size < 32 || s.input_size > 4096 || s.input_size % 32 != 0))
    throw std::invalid_argument(fmt::format(
        "detector input_size must be 0 (from the file name) or a multiple of 32 (YOLOv8's stride) in 32..4096, got {}",
        s.input_size));
  backend_ = makeInferenceBackend(s.backend, s.model, s.threads);
  input_size_ = s.input_size;
  const std::string name = s.model.filename().string();
  if (input_size_ == 0) input_size_ = name.find("320") != std::string::npos ? 320 : 640;
  segmentation_ = name.find("seg") != std::string::npos;
  // One inference on a grey image: a model that is not a YOLOv8 of this input size fails now, with the model's
  // name, instead of in the middle of a run (and the first, slow inference is not counted in the run's timing).
  try {
    detect(cv::Mat(input_size_, input_size_, CV_8UC3, cv::Scalar(114, 114, 114)));
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}: the model does not run as a YOLOv8 detector at input size {}: {}", model,
                                         input_size_, e.what()));
  }
}

std::vector<Detection> YoloV8Detector::detect(const cv::Mat& bgr) {
  if (bgr.empty()) return {};
  cv::Mat blob;
  const Letterbox lb = letterbox(bgr, input_size_, blob);
  std::vector<cv::Mat> outs;
  try {
    outs = backend_->run(blob);
  } catch (const cv::Exception& e) {  // OpenCV DNN's message is a multi-line assertion dump: keep its reason
    throw std::runtime_error(settings_.model.string() + ": inference failed (" + e.err + ")");
  }
  // Find the detection head (1 x C x N) and, for segmentation, the prototypes (1 x 32 x P x P).
  cv::Mat head, protos;
  for (auto& o : outs) (o.dims == 3 ? head : protos) = o;
  if (head.empty() || head.type() != CV_32F)
    throw std::runtime_error(settings_.model.string() + ": unexpected model outputs (no 3-dimensional float head)");
  const int channels = head.size[1], n = head.size[2];
  const int mask_dims = !protos.empty() && protos.dims == 4 ? protos.size[1] : 0;
  const int num_classes = channels - 4 - mask_dims;
  // YOLOv8's head is 1 x (4 + classes [+ 32 mask coefficients]) x candidates, candidates outnumbering values; other
  // families (YOLOv5, YOLOX: candidates x values) would be read as thousands of classes, past the class names.
  const int known_classes = static_cast<int>(cocoClassNames().size());
  if (head.size[0] != 1 || num_classes < 1 || num_classes > known_classes || n < channels ||
      (!protos.empty() && (protos.dims != 4 || protos.size[2] != protos.size[3])))
    throw std::runtime_error(fmt::format(
        "{}: output {} is not a YOLOv8 head (expected 1 x (4 + classes [+ 32]) x candidates with 1..{} COCO classes; "
        "YOLOv5/YOLOX layouts are not supported)",
        settings_.model.string(), shapeOf(head), known_classes));
  cv::Mat rows(channels, n, CV_32F, head.ptr<float>());  // one column per candidate

  std::vector<cv::Rect2d> boxes;
  std::vector<float> scores;
  std::vector<int> classes, index;
  for (int i = 0; i < n; ++i) {
    int best = -1;
    float best_score = settings_.confidence;
    for (int c = 0; c < num_classes; ++c) {
      const float v = rows.at<float>(4 + c, i);
      if (v > best_score && (settings_.classes.empty() || settings_.classes.count(c))) best = c, best_score = v;
    }
    if (best < 0) continue;
    const float cx = rows.at<float>(0, i), cy = rows.at<float>(1, i), w = rows.at<float>(2, i),
                h = rows.at<float>(3, i);
    boxes.emplace_back(cx - w / 2, cy - h / 2, w, h);
    scores.push_back(best_score);
    classes.push_back(best);
    index.push_back(i);
  }
  // Class-wise NMS: offset boxes by class so that different classes never suppress each other.
  std::vector<cv::Rect2d> shifted = boxes;
  for (std::size_t k = 0; k < shifted.size(); ++k) shifted[k].x += classes[k] * 4096.0;
  std::vector<int> keep;
  cv::dnn::NMSBoxes(shifted, scores, settings_.confidence, settings_.nms_iou, keep);

  std::vector<Detection> dets;
  const cv::Rect2f image_rect(0, 0, static_cast<float>(bgr.cols), static_cast<float>(bgr.rows));
  for (int k : keep) {
    Detection d;
    d.class_id = classes[k];
    d.class_name = cocoClassNames()[d.class_id];
    d.score = scores[k];
    const cv::Rect2d& b = boxes[k];
    d.box = cv::Rect2f(static_cast<float>((b.x - lb.pad_x) / lb.scale), static_cast<float>((b.y - lb.pad_y) / lb.scale),
                       static_cast<float>(b.width / lb.scale), static_cast<float>(b.height / lb.scale)) &
            image_rect;
    if (mask_dims > 0) {
      const int P = protos.size[2];
      cv::Mat coeff(1, mask_dims, CV_32F);
      for (int m = 0; m < mask_dims; ++m) coeff.at<float>(0, m) = rows.at<float>(4 + num_classes + m, index[k]);
      cv::Mat proto(mask_dims, P * P, CV_32F, protos.ptr<float>());
      cv::Mat product = coeff * proto;
      cv::Mat logits = product.reshape(1, P), prob;
      cv::exp(-logits, prob);
      prob = 1.0 / (1.0 + prob);
      cv::Mat up;
      cv::resize(prob, up, cv::Size(input_size_, input_size_), 0, 0, cv::INTER_LINEAR);
      const cv::Rect content(lb.pad_x, lb.pad_y, static_cast<int>(std::round(bgr.cols * lb.scale)),
                             static_cast<int>(std::round(bgr.rows * lb.scale)));
      cv::Mat full;
      cv::resize(up(content & cv::Rect(0, 0, input_size_, input_size_)), full, bgr.size(), 0, 0, cv::INTER_LINEAR);
      cv::Mat inside(bgr.size(), CV_8U, cv::Scalar(0));
      const cv::Rect box_px =
          cv::Rect(cv::Point(static_cast<int>(std::floor(d.box.x)), static_cast<int>(std::floor(d.box.y))),
                   cv::Point(static_cast<int>(std::ceil(d.box.br().x)), static_cast<int>(std::ceil(d.box.br().y)))) &
          cv::Rect(0, 0, bgr.cols, bgr.rows);
      cv::Mat binary = full > 0.5f;
      binary(box_px).copyTo(inside(box_px));
      d.mask = inside;
    }
    dets.push_back(std::move(d));
  }
  std::sort(dets.begin(), dets.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  return dets;
}

}  // namespace ilslam
