#pragma once
// The tables of `ilslam bench`: every cell as CSV, per sequence and method the median and spread over runs (CSV),
// and Markdown shaped like the paper's Table I (ORB-SLAM3 against ours, with the improvement) and Table II (O3L,
// always-on lines, feature-aware lines), next to an overview of accuracy, lines and time.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/bench_runner.hpp"
#include "bench/suite.hpp"

namespace ilslam::bench {

// One run's figures (from its stats.json); NaN where the run has no such figure (no ground truth).
struct CellFigures {
  double tracked_share = 0, ate_rmse = 0, ate_std = 0, rpe_rmse = 0, rpe_std = 0, rpe_rot_deg = 0;
  double point_line_share = 0, ms_per_frame = 0, lines_ms = 0, fps = 0;
  int lost_events = 0;
  // The back end: loop.loops_closed, loop.candidates, loop.rejected, atlas.maps, atlas.merges (or
  // atlas.maps_merged), relocalisations, and of the loops and merges those the ground truth calls wrong
  // (loop.false_loops, atlas.wrong_merges) (NaN when stats.json has no such entry, e.g. atlas.* of a build without
  // the Atlas, or the judgements of a run without ground truth).
  double loops_closed = 0, loop_candidates = 0, loop_rejected = 0, maps = 0, merges = 0, relocalisations = 0;
  double false_loops = 0, wrong_merges = 0;
};
CellFigures figuresOf(const nlohmann::json& stats);

// Median (the mean of the middle two for an even count), min and max of the finite values; n = 0: none.
struct Spread {
  double median = 0, min = 0, max = 0;
  int n = 0;
};
Spread spreadOf(std::vector<double> values);

// (base - ours) / base in percent: the paper's improvement of ours over a baseline.
double improvementPercent(double base, double ours);

std::string cellsCsv(const BenchResult& result);
std::string summaryCsv(const Suite& suite, const BenchResult& result);
std::string markdownTables(const Suite& suite, const BenchResult& result);

}  // namespace ilslam::bench
