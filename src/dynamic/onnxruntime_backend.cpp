// The ONNX Runtime inference backend (built only when scripts/setup.sh fetched ONNX Runtime).
#include <stdexcept>

#include "dynamic/yolo_v8.hpp"

#ifdef ILSLAM_HAVE_ONNXRUNTIME
#include <onnxruntime_cxx_api.h>

namespace ilslam {
namespace {

class OnnxRuntimeBackend : public InferenceBackend {
 public:
  OnnxRuntimeBackend(const std::filesystem::path& model, int threads) : env_(ORT_LOGGING_LEVEL_ERROR, "ilslam") {
    Ort::SessionOptions options;
    options.SetIntraOpNumThreads(std::max(1, threads));
    options.SetInterOpNumThreads(1);
    options.SetGraphOptimizationLevel(GraphOptimizationLevel::ORT_ENABLE_ALL);
    try {
      session_ = std::make_unique<Ort::Session>(env_, model.c_str(), options);
    } catch (const Ort::Exception& e) {
      throw std::runtime_error(model.string() + ": cannot load the ONNX model (" + e.what() + ")");
    }
    Ort::AllocatorWithDefaultOptions alloc;
    input_name_ = session_->GetInputNameAllocated(0, alloc).get();
    for (std::size_t i = 0; i < session_->GetOutputCount(); ++i)
      output_names_.push_back(session_->GetOutputNameAllocated(i, alloc).get());
  }

  std::vector<cv::Mat> run(const cv::Mat& blob) override {
    const std::array<int64_t, 4> shape{blob.size[0], blob.size[1], blob.size[2], blob.size[3]};
    Ort::MemoryInfo mem = Ort::MemoryInfo::CreateCpu(OrtArenaAllocator, OrtMemTypeDefault);
    Ort::Value input = Ort::Value::CreateTensor<float>(mem, const_cast<float*>(blob.ptr<float>()), blob.total(),
                                                       shape.data(), shape.size());
    const char* in_names[] = {input_name_.c_str()};
    std::vector<const char*> out_names;
    for (const auto& n : output_names_) out_names.push_back(n.c_str());
    auto outputs = session_->Run(Ort::RunOptions{nullptr}, in_names, &input, 1, out_names.data(), out_names.size());
    std::vector<cv::Mat> mats;
    for (auto& o : outputs) {
      const auto dims64 = o.GetTensorTypeAndShapeInfo().GetShape();
      std::vector<int> dims(dims64.begin(), dims64.end());
      cv::Mat m(static_cast<int>(dims.size()), dims.data(), CV_32F, o.GetTensorMutableData<float>());
      mats.push_back(m.clone());  // the tensor's memory goes with `outputs`
    }
    return mats;
  }
  const char* name() const override { return "onnxruntime"; }

 private:
  Ort::Env env_;
  std::unique_ptr<Ort::Session> session_;
  std::string input_name_;
  std::vector<std::string> output_names_;
};

}  // namespace

std::unique_ptr<InferenceBackend> makeOnnxRuntimeBackend(const std::filesystem::path& model, int threads) {
  return std::make_unique<OnnxRuntimeBackend>(model, threads);
}

}  // namespace ilslam
#else
namespace ilslam {
std::unique_ptr<InferenceBackend> makeOnnxRuntimeBackend(const std::filesystem::path&, int) {
  throw std::runtime_error("the onnxruntime backend was not built");
}
}  // namespace ilslam
#endif
