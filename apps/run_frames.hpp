#pragma once
// The frame loop of a run: the frames given to the system (kidnap cuts left out), each loaded and its detection
// started ahead on another thread, tracked, recorded; polled for a stop between frames.
#include <vector>

#include "run_inputs.hpp"
#include "run_metrics.hpp"

namespace ilslam::cli {

struct FrameLoopResult {
  FrameRecords records;
  bool partial = false;               // stopped by RunOptions::stop_requested
  std::size_t skipped = 0;            // unreadable frames
  std::size_t cut = 0;                // left out by RunOptions::kidnaps
  std::vector<double> fed_stamps;     // the stamps of the frames given to the system
  double wall_s = 0, sequence_s = 0;  // the loop's time (the system shut down too); the frames' span
};

// Runs `system` over the dataset and shuts it down. Throws InputError when no frame could be read.
FrameLoopResult runFrames(const RunOptions& o, const RunSetup& setup, const RunInputs& in, System& system);

}  // namespace ilslam::cli
