#pragma once
// A run's options resolved into the settings it runs with and where its detections come from, before any input
// is read (settingsFor, in run_pipeline.hpp, gives the dataset's camera).
#include <filesystem>
#include <string>

#include "run_pipeline.hpp"

namespace ilslam::cli {

struct RunSetup {
  SystemSettings settings;
  std::string detector_source;       // stats.json dynamic.detector: none, file or the model's file name
  std::filesystem::path detections;  // detector_source "file": the detections file
  // Dynamic removal without --model, --detections or a model in the settings: the shared model looked for and
  // not found (the run goes on without the detector).
  std::filesystem::path model_not_found;
  std::filesystem::path masks;  // the sim's masks of people, to score the removal (empty: none)
};

// The options over `settings` (the dataset's): the method preset, then the flags (they change a preset too), then
// the detector. Reads nothing but the folders it checks for.
RunSetup applyRunOptions(SystemSettings settings, const RunOptions& o);
// applyRunOptions over settingsFor(o).
RunSetup resolveRun(const RunOptions& o);

}  // namespace ilslam::cli
