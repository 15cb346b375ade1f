// `ilslam calibrate-aware --dataset DIR`: sets the feature-aware mechanism's c_base and th from a stable sequence
// (paper Sec. II-A: fr3/sitting_static, Bonn synchronous; here also the sim's sitting/static presets), with the
// dynamic removal that runs before the score, and writes them as a `lines:` settings map.
#include <fmt/format.h>

#include <fstream>

#include "aware/feature_quality.hpp"
#include "commands.hpp"
#include "run_pipeline.hpp"

namespace ilslam::cli {

void addCalibrateAwareCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("calibrate-aware", "Set the feature-aware c_base and threshold from a stable sequence");
  auto o = std::make_shared<RunOptions>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("--dataset", o->dataset, "a stable sequence folder (little motion of people)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--camera", o->camera, "auto, fr1, fr2, fr3 or bonn")->capture_default_str();
  cmd->add_option("--settings", o->settings, "settings YAML (camera, dynamic removal)")->check(CLI::ExistingFile);
  cmd->add_option("--associations", o->associations, "associations file");
  cmd->add_option("--detections", o->detections, "precomputed detections instead of the detector")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", o->model, "YOLOv8 ONNX detector");
  cmd->add_option("--max-frames", o->max_frames, "use only the first N frames (0: all)");
  cmd->add_option("--out", *out, "write the `lines:` settings here (YAML) as well as printing them");
  cmd->callback([o, out] {
    o->lines = "never";  // the score is computed in every frame; no lines needed to calibrate it
    const RunSummary s = runDataset(*o);
    std::vector<FeatureQuality> frames;
    for (const auto& m : s.modes) frames.push_back(m.quality);
    const AwareCalibration c = calibrateFeatureQuality(frames);
    const std::string yaml = fmt::format(
        "# ilslam calibrate-aware --dataset {} ({} frames; median mean count per cell {:.1f}, median Q {:.3f})\n"
        "lines:\n  c_base: {:.3f}\n  threshold: {:.4f}\n",
        o->dataset.string(), c.frames, c.median_mean_count, c.median_score, c.c_base, c.threshold);
    std::printf("%s", yaml.c_str());
    if (!out->empty()) {
      std::ofstream f(*out);
      f << yaml;
      if (!f) throw std::runtime_error(*out + ": cannot write");
      std::printf("written to %s\n", out->c_str());
    }
  });
}

}  // namespace ilslam::cli
