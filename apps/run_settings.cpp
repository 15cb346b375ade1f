#include "run_settings.hpp"

#include "io/sim_meta.hpp"
#include "settings/method_presets.hpp"
#include "shared_paths.hpp"

namespace ilslam::cli {
namespace fs = std::filesystem;

SystemSettings settingsFor(const RunOptions& o) {
  if (!o.settings.empty()) return SystemSettings::load(o.settings);
  SystemSettings s;
  std::string cam = o.camera;
  if (cam == "auto") {
    const fs::path meta = o.dataset / "meta.json";
    std::error_code ec;
    if (fs::exists(meta, ec)) {
      // A meta.json that does not parse is an error, not a silent fall-back to other intrinsics.
      if (auto camera = readSimMetaCamera(meta)) {
        s.camera = *camera;
        return s;
      }
    }
    // The camera the folder names (TUM freiburg1/2/3, Bonn rgbd_bonn_*), else fr3 with a warning.
    s.camera = cameraForFolder(o.dataset);
    return s;
  }
  s.camera = tumCameraPreset(cam);
  return s;
}

namespace {

// Where the detections come from: none (--no-dynamic), a file, or the detector model (--model, the settings',
// else the shared one when it is there).
void chooseDetector(const RunOptions& o, RunSetup& r) {
  SystemSettings& settings = r.settings;
  if (o.no_dynamic) {
    settings.dynamic.enabled = false;
    r.detector_source = "none";
    return;
  }
  if (o.no_epipolar) settings.dynamic.epipolar = false;
  if (o.segmentation) settings.dynamic.use_masks = true;
  if (o.asynchronous) settings.detector.asynchronous = true;
  if (!o.backend.empty()) settings.detector.backend = o.backend;
  if (!o.detections.empty()) {
    r.detections = o.detections;
    settings.detector.model.clear();
    r.detector_source = "file";
    return;
  }
  if (!o.model.empty()) settings.detector.model = o.model;
  if (settings.detector.model.empty()) {
    const fs::path fallback = defaultSharedDir() / "models" /
                              (o.segmentation ? "yolov8n-seg_deq_fp32_320.onnx" : "yolov8n_deq_fp32_320.onnx");
    std::error_code ec;
    if (fs::is_regular_file(fallback, ec)) settings.detector.model = fallback;
    else r.model_not_found = fallback;
  }
  r.detector_source = settings.detector.model.empty() ? "none" : fs::path(settings.detector.model).filename().string();
}

}  // namespace

RunSetup applyRunOptions(SystemSettings settings, const RunOptions& o) {
  RunSetup r;
  r.settings = std::move(settings);
  SystemSettings& s = r.settings;
  applyMethodPreset(s, o.preset);               // before the flags: --lines, --no-dynamic ... change a preset too
  if (o.deterministic) s.deterministic = true;  // the flag adds to the file's `deterministic:`
  if (!o.lines.empty()) s.line_use = parseLineUse(o.lines);
  // The shipped vocabulary unless the settings name one (System warns and falls back if it is missing).
  if (s.vocabulary.empty()) s.vocabulary = defaultVocabularyFile();
  if (o.no_vocabulary) s.vocabulary.clear();
  if (o.loop) s.loop.enabled = true;
  if (o.no_loop) s.loop.enabled = false;
  if (!o.load_map.empty()) s.load_map = o.load_map;
  if (o.localization_only) s.tracking.localization_only = true;  // System refuses it without a map
  chooseDetector(o, r);
  std::error_code ec;
  if (fs::is_directory(o.dataset / "masks", ec) && s.dynamic.enabled) r.masks = o.dataset / "masks";
  s.collect_removal_details = !r.masks.empty() || o.save_frames > 0 || o.save_masks;
  if (!o.export_dense.empty()) s.keyframe_image_step = 4;  // 160x120 per keyframe: ~150 KB
  return r;
}

RunSetup resolveRun(const RunOptions& o) { return applyRunOptions(settingsFor(o), o); }

}  // namespace ilslam::cli
