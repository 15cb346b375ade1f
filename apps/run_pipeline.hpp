#pragma once
// Running the SLAM system over a TUM-layout sequence folder and writing the results: shared by `ilslam run`,
// `ilslam demo` and the benchmarks.
#include <filesystem>
#include <optional>
#include <string>

#include "eval/ate.hpp"
#include "eval/rpe.hpp"
#include "ilslam/system.hpp"

namespace ilslam::cli {

struct RunOptions {
  std::filesystem::path dataset;
  std::filesystem::path associations;  // optional
  std::filesystem::path out;           // results folder (created); empty: write nothing
  std::string camera = "auto";         // auto | fr1 | fr2 | fr3
  std::filesystem::path settings;      // YAML; overrides camera
  bool deterministic = false;
  std::size_t max_frames = 0;          // 0: all
  bool progress = true;
};

struct Timing {
  double median = 0, mean = 0;
};

struct RunSummary {
  SystemStats stats;
  std::size_t skipped_frames = 0;
  Timing extraction, tracking, frame;
  double wall_s = 0, sequence_s = 0, peak_memory_mb = 0;
  std::optional<AteResult> ate;
  std::optional<RpeResult> rpe;
  std::string camera_name;
};

// The camera for a dataset: the settings file, an explicit preset, or (auto) the sim's meta.json, a TUM folder
// name (freiburg1/2/3), else fr3.
SystemSettings settingsFor(const RunOptions& o);
RunSummary runDataset(const RunOptions& o);
// One line per figure, for terminals.
void printSummary(const RunSummary& s);

}  // namespace ilslam::cli
