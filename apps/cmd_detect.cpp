// `ilslam detect --dataset DIR --out FILE`: runs the YOLOv8 detector on every rgb image of a sequence and writes
// the detections in the format `ilslam run --detections` reads (`timestamp class score x1 y1 x2 y2`), so that
// ablations can reuse one detector pass; with `--reference FILE` (e.g. the sim's oracle boxes) it also reports
// how many reference objects were found (IoU >= 0.5, one detection per object).
#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <thread>

#include "commands.hpp"
#include "dynamic/detections_file.hpp"
#include "dynamic/yolo_v8.hpp"
#include "io/association.hpp"
#include "io/tum_dataset.hpp"
#include "progress.hpp"
#include "shared_paths.hpp"

namespace ilslam::cli {
namespace fs = std::filesystem;

namespace {

struct DetectOptions {
  fs::path dataset, out, model, reference;
  std::string backend = "auto";
  float confidence = 0.25f;
  std::vector<std::string> classes{"person"};
  int threads = 2;
};

// Reference objects found: each reference box is matched to the best unused detection of its frame.
struct Found {
  std::size_t reference = 0, found = 0, detections = 0, unmatched = 0;
};

void countFound(const std::vector<Detection>& ref, const std::vector<Detection>& dets, Found& f) {
  std::vector<bool> used(dets.size(), false);
  for (const auto& r : ref) {
    ++f.reference;
    int best = -1;
    float best_iou = 0.5f;
    for (std::size_t k = 0; k < dets.size(); ++k) {
      const float overlap = used[k] ? 0.f : iou(r.box, dets[k].box);
      if (overlap >= best_iou) best_iou = overlap, best = static_cast<int>(k);
    }
    if (best >= 0) used[best] = true, ++f.found;
  }
  f.detections += dets.size();
  for (bool u : used) f.unmatched += !u;
}

void runDetect(const DetectOptions& o) {
  YoloSettings y;
  y.model = o.model.empty() ? defaultSharedDir() / "models" / "yolov8n_deq_fp32_320.onnx" : o.model;
  y.backend = o.backend;
  y.confidence = o.confidence;
  y.threads = o.threads;
  for (const auto& c : o.classes) {
    const int id = cocoClassIndex(c);
    if (id < 0) throw std::invalid_argument("--classes: '" + c + "' is not a COCO class name");
    y.classes.insert(id);
  }
  YoloV8Detector detector(y);
  const auto list = readStampedList(o.dataset / "rgb.txt");  // warnings go to the log
  std::optional<DetectionsFile> reference;
  if (!o.reference.empty()) reference = DetectionsFile::read(o.reference);

  // Written to a temporary name and renamed at the end, so an interrupted run never leaves a truncated file.
  const fs::path tmp = fs::path(o.out.string() + ".part");
  std::ofstream f(tmp);
  if (!f) throw std::runtime_error(tmp.string() + ": cannot write");
  f << fmt::format("# ilslam detect: {} ({}), confidence {}\n# timestamp class_name score x1 y1 x2 y2\n",
                   fs::path(y.model).filename().string(), detector.backendName(), o.confidence);
  Found found;
  ProgressBar bar("detect");
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i].values.empty()) continue;
    const cv::Mat bgr = readRgbImage(o.dataset / list[i].values[0]);
    const auto dets = detector.detect(bgr);
    for (const auto& d : dets)
      f << fmt::format("{:.6f} {} {:.3f} {:.1f} {:.1f} {:.1f} {:.1f}\n", list[i].stamp, d.class_name, d.score, d.box.x,
                       d.box.y, d.box.x + d.box.width, d.box.y + d.box.height);
    if (reference) countFound(reference->at(list[i].stamp), dets, found);
    bar.update(i + 1, list.size());
  }
  bar.finish();
  f.close();
  if (!f) throw std::runtime_error(tmp.string() + ": write failed");
  fs::rename(tmp, o.out);
  std::printf("%zu frames, detections in %s\n", list.size(), o.out.c_str());
  if (reference)
    std::printf("reference objects found (IoU >= 0.5): %zu of %zu (%.1f %%); detections matching none: %zu of %zu\n",
                found.found, found.reference, 100.0 * found.found / std::max<std::size_t>(1, found.reference),
                found.unmatched, found.detections);
}

}  // namespace

void addDetectCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("detect", "Run the YOLOv8 detector on a sequence's rgb images; write a detections file");
  auto o = std::make_shared<DetectOptions>();
  cmd->add_option("--dataset", o->dataset, "sequence folder (rgb.txt)")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o->out, "detections file to write")->required();
  cmd->add_option("--model", o->model, "YOLOv8 ONNX detector (default: SHARED/models/yolov8n_deq_fp32_320.onnx)");
  cmd->add_option("--detector-backend", o->backend, "auto, onnxruntime or opencv")->capture_default_str();
  cmd->add_option("--confidence", o->confidence, "minimum class score")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--classes", o->classes, "COCO class names to keep")->capture_default_str();
  // More inference threads than cores only adds contention (and an unbounded count exhausts the thread limit).
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  cmd->add_option("--threads", o->threads, "inference threads (1..number of cores)")
      ->capture_default_str()
      ->check(CLI::Range(1, cores));
  cmd->add_option("--reference", o->reference, "detections to compare with (e.g. the sim's detections.txt)")
      ->check(CLI::ExistingFile);
  cmd->callback([o] {
    if (o->out.empty()) throw std::invalid_argument("--out: the detections file name must not be empty");
    runDetect(*o);
  });
}

}  // namespace ilslam::cli
