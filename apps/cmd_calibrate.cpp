// `ilslam calibrate-aware --dataset DIR [--dataset DIR ...]`: sets the feature-aware mechanism's c_base and th
// from stable sequences (paper Sec. II-A: fr3/sitting_static and Bonn synchronous 1 and 2, one calibration over
// all of them; here also the sim's sitting and static scenes), with the dynamic removal that runs before the
// score, and writes them as a `lines:` settings map.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "aware/feature_quality.hpp"
#include "commands.hpp"
#include "run_pipeline.hpp"

namespace ilslam::cli {

void addCalibrateAwareCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("calibrate-aware", "Set the feature-aware c_base and threshold from a stable sequence");
  auto o = std::make_shared<RunOptions>();
  auto datasets = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("--dataset", *datasets,
                  "stable sequence folders (little motion of people); several: one calibration over all their frames")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--camera", o->camera, "auto, fr1, fr2, fr3 or bonn")->capture_default_str();
  cmd->add_option("--settings", o->settings, "settings YAML (camera, dynamic removal)")->check(CLI::ExistingFile);
  cmd->add_option("--associations", o->associations, "associations file (one dataset only)");
  cmd->add_option("--detections", o->detections, "precomputed detections instead of the detector (one dataset only)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", o->model, "YOLOv8 ONNX detector");
  cmd->add_option("--max-frames", o->max_frames, "use only the first N frames of each dataset (0: all)");
  cmd->add_option("--out", *out, "write the `lines:` settings here (YAML) as well as printing them");
  cmd->callback([o, datasets, out] {
    if (datasets->size() > 1 && (!o->associations.empty() || !o->detections.empty()))
      throw std::invalid_argument("--associations and --detections belong to one dataset: give a single --dataset");
    o->lines = "never";  // the score is computed in every frame; no lines needed to calibrate it
    std::vector<FeatureQuality> frames;
    for (const auto& d : *datasets) {
      o->dataset = d;
      const RunSummary s = runDataset(*o);
      for (const auto& m : s.modes) frames.push_back(m.quality);
    }
    const AwareCalibration c = calibrateFeatureQuality(frames);
    const std::string yaml = fmt::format(
        "# ilslam calibrate-aware --dataset {} ({} frames; median mean count per cell {:.1f}, median Q {:.3f})\n"
        "lines:\n  c_base: {:.3f}\n  threshold: {:.4f}\n",
        fmt::join(*datasets, " "), c.frames, c.median_mean_count, c.median_score, c.c_base, c.threshold);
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
