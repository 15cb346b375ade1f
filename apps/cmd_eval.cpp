// `ilslam eval ate|rpe GROUND_TRUTH ESTIMATE`: trajectory accuracy as the TUM benchmark tools compute it.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "eval/ate.hpp"
#include "eval/bonn_groundtruth.hpp"
#include "eval/plot_svg.hpp"
#include "eval/rpe.hpp"
#include "io/trajectory_io.hpp"

namespace ilslam::cli {
namespace {

struct Files {
  std::string ground_truth, estimate, plot;
  std::string gt_format = "tum";  // tum | bonn (marker poses of the Bonn RGB-D Dynamic Dataset)
  bool json = false;
};

void addFiles(CLI::App* cmd, Files& f) {
  cmd->add_option("ground_truth", f.ground_truth, "ground-truth trajectory (TUM format)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("estimate", f.estimate, "estimated trajectory (TUM format)")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", f.json, "print one JSON object instead of a table");
  cmd->add_option("--plot", f.plot, "write an SVG figure to this file");
  cmd->add_option("--gt-format", f.gt_format,
                  "tum: the ground truth holds camera poses; bonn: marker poses of the Bonn RGB-D Dynamic Dataset, "
                  "turned into camera poses (in memory) before the evaluation")
      ->capture_default_str()
      ->check(CLI::IsMember({"tum", "bonn"}));
}

// The ground truth as camera poses.
Trajectory readGroundTruth(const Files& f) {
  const Trajectory gt = readTrajectory(f.ground_truth);
  return f.gt_format == "bonn" ? bonnGroundTruthToCamera(gt) : gt;
}

// Coordinates near the limits of a double square to inf and the statistics become inf or NaN: an error, since a
// table of NaN with exit status 0 reads as a result.
void requireFinite(const ErrorStatistics& s, const std::string& estimate, const char* what) {
  for (double v : {s.rmse, s.mean, s.median, s.std, s.min, s.max})
    if (!std::isfinite(v))
      throw std::runtime_error(estimate + ": the " + what +
                               " statistics are not finite (coordinates too large for the computation?)");
}

void printRow(const char* name, double value, const char* unit) {
  std::printf("  %-8s %10.6f %s\n", name, value, unit);
}

void printStats(const ErrorStatistics& s, const char* unit) {
  printRow("rmse", s.rmse, unit);
  printRow("mean", s.mean, unit);
  printRow("median", s.median, unit);
  printRow("std", s.std, unit);
  printRow("min", s.min, unit);
  printRow("max", s.max, unit);
}

}  // namespace

void addEvalCommand(CLI::App& app) {
  auto* eval = app.add_subcommand("eval", "Evaluate a trajectory against ground truth (ATE or RPE)");
  eval->require_subcommand(1);

  auto* ate_cmd = eval->add_subcommand("ate", "Absolute trajectory error (as TUM evaluate_ate.py)");
  auto ate_files = std::make_shared<Files>();
  auto ate_opts = std::make_shared<AteOptions>();
  addFiles(ate_cmd, *ate_files);
  ate_cmd->add_option("--max-difference", ate_opts->max_difference, "maximum stamp difference for a match (s)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  ate_cmd->add_option("--offset", ate_opts->offset, "time offset added to the estimate's stamps (s)")
      ->capture_default_str();
  ate_cmd->add_option("--scale", ate_opts->scale, "scale applied to the estimate's positions")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  ate_cmd->add_flag("--sim3", ate_opts->sim3, "align with a similarity transform (Umeyama, estimates scale)");
  ate_cmd->callback([ate_files, ate_opts] {
    const Trajectory gt = readGroundTruth(*ate_files);
    const Trajectory est = readTrajectory(ate_files->estimate);
    const AteResult r = computeAte(gt, est, *ate_opts);
    requireFinite(r.stats, ate_files->estimate, "ATE");
    if (!ate_files->plot.empty())
      writeAtePlotSvg(ate_files->plot, r, std::filesystem::path(ate_files->estimate).stem());
    if (ate_files->json) {
      nlohmann::ordered_json j{{"pairs", r.stats.count},   {"rmse", r.stats.rmse}, {"mean", r.stats.mean},
                               {"median", r.stats.median}, {"std", r.stats.std},   {"min", r.stats.min},
                               {"max", r.stats.max}};
      std::printf("%s\n", j.dump().c_str());
      return;
    }
    const std::string how = ate_opts->sim3 ? "Sim(3) alignment, scale " + std::to_string(r.alignment.scale)
                                           : std::string("SE(3) alignment");
    std::printf("ATE (%s), %zu pose pairs\n", how.c_str(), r.stats.count);
    printStats(r.stats, "m");
  });

  auto* rpe_cmd = eval->add_subcommand("rpe", "Relative pose error (as TUM evaluate_rpe.py --fixed_delta)");
  auto rpe_files = std::make_shared<Files>();
  auto rpe_opts = std::make_shared<RpeOptions>();
  auto unit = std::make_shared<std::string>("s");
  addFiles(rpe_cmd, *rpe_files);
  rpe_cmd->add_option("--delta", rpe_opts->delta, "fixed delta between the poses of a pair")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  rpe_cmd->add_option("--delta-unit", *unit, "unit of delta: s (seconds), f (frames), m (metres), rad or deg")
      ->capture_default_str()
      ->check(CLI::IsMember({"s", "f", "m", "rad", "deg"}));
  rpe_cmd->add_option("--offset", rpe_opts->offset, "time offset added to the estimate's stamps (s)")
      ->capture_default_str();
  rpe_cmd->add_option("--scale", rpe_opts->scale, "scale applied to the estimate's relative translations")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  rpe_cmd
      ->add_option("--max-pairs", rpe_opts->max_pairs,
                   "keep a fixed-seed random sample of this many pairs when there are more (0: all)")
      ->capture_default_str();
  rpe_cmd->callback([rpe_files, rpe_opts, unit] {
    rpe_opts->unit = parseDeltaUnit(*unit);
    const Trajectory gt = readGroundTruth(*rpe_files);
    const Trajectory est = readTrajectory(rpe_files->estimate);
    const RpeResult r = computeRpe(gt, est, *rpe_opts);
    requireFinite(r.translation, rpe_files->estimate, "translational RPE");
    requireFinite(r.rotation_deg, rpe_files->estimate, "rotational RPE");
    if (!rpe_files->plot.empty())
      writeRpePlotSvg(rpe_files->plot, r, std::filesystem::path(rpe_files->estimate).stem());
    if (rpe_files->json) {
      nlohmann::ordered_json j{{"pairs", r.translation.count},     {"trans_rmse", r.translation.rmse},
                               {"trans_mean", r.translation.mean}, {"trans_median", r.translation.median},
                               {"trans_std", r.translation.std},   {"rot_rmse", r.rotation_deg.rmse},
                               {"rot_mean", r.rotation_deg.mean}};
      std::printf("%s\n", j.dump().c_str());
      return;
    }
    std::printf("RPE (delta %g %s), %zu pose pairs\ntranslational error\n", rpe_opts->delta, unit->c_str(),
                r.translation.count);
    printStats(r.translation, "m");
    std::printf("rotational error\n");
    printStats(r.rotation_deg, "deg");
  });
}

}  // namespace ilslam::cli
