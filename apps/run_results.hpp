#pragma once
// What a run writes into its results folder (RunOptions::out): trajectories, stats.json, modes.txt, settings.yaml,
// frames.csv, the map files and exports, a copy of the ground truth.
#include "run_inputs.hpp"
#include "run_metrics.hpp"

namespace ilslam::cli {

// Creates the folder (and frames/, masks/ when they are asked for) and removes the files a run writes, so that a
// run that fails or is killed never leaves an earlier run's files looking like its own.
void prepareResultsFolder(const RunOptions& o);
void writeResults(const RunOptions& o, const SystemSettings& settings, const RunInputs& in, const RunSummary& s,
                  const System& system, const Trajectory& camera, const FrameLog& frame_log);

}  // namespace ilslam::cli
