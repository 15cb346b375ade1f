#pragma once
// A benchmark suite of `ilslam bench`: sequences (sim presets rendered on demand, or TUM-layout folders) x methods
// (sets of `ilslam run` options) x runs. Built-in suites and methods, and suite files (YAML, docs/benchmarks.md).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ilslam::bench {

struct SequenceSpec {
  std::string name;            // in tables and folder names
  std::filesystem::path path;  // a TUM-layout folder; empty: rendered from the sim preset
  std::string sim_preset;
  double seconds = 30;
  std::uint64_t seed = 1;
  std::optional<std::uint64_t> scene_seed;  // empty: the sim's default
  // Extra `ilslam run` options for this sequence's cells (e.g. --kidnap 24:5: several trials of one rendering).
  std::vector<std::string> run_args;
  // The folder a sim sequence is rendered into, below the data folder (the same options give the same name, so
  // a rendered sequence is reused by every suite that names it).
  std::string renderedName() const;
};

struct MethodSpec {
  std::string name;
  std::vector<std::string> args;  // `ilslam run` options; "{sequence}" stands for the sequence folder
};

struct Suite {
  std::string name;
  std::vector<SequenceSpec> sequences;
  std::vector<MethodSpec> methods;
  int runs = 1;
  bool deterministic = true;   // false: threaded, as users run it
  std::size_t max_frames = 0;  // the first N frames of each sequence (0: all)
};

// orbslam3 (ORB-SLAM3-like: --no-dynamic --lines never), o3l (--no-dynamic --lines always), never, always,
// aware (ours, the defaults), paper (--preset paper), oracle (aware with the sim's own person boxes), no-loop
// (aware without loop closing).
const std::vector<std::string>& builtInMethodNames();
MethodSpec builtInMethod(const std::string& name);  // throws std::invalid_argument naming the known ones
// paper (the README's tables), quick (two short sequences, a smoke test), validation (the held-back harder sim,
// docs/sim.md), dynamic (removal with the detector against the sim's boxes), backend (loops, kidnaps, new maps
// and merging, with and without loop closing), false_loops (every preset with people and no revisit, seeds 1-10),
// kidnap (relocalisation trials: gaps cut at run time from three renderings of the loop around the office).
const std::vector<std::string>& builtInSuiteNames();
Suite builtInSuite(const std::string& name);  // throws std::invalid_argument naming the known ones
// A suite file; bad content is an InputError naming the file, the line and what was expected.
Suite loadSuite(const std::filesystem::path& file);

}  // namespace ilslam::bench
