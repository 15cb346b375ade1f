#pragma once
// Runs a suite: renders its sim sequences (once, into the data folder), then every cell (sequence x method x run)
// as its own `ilslam run` process, `jobs` at a time, each into OUT/cells/SEQUENCE/METHOD/runN with its log.
// Resumable: a cell whose folder holds a complete run (stats.json not partial) of the same arguments is not
// run again, so an interrupted or extended suite reruns only what is missing.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/suite.hpp"

namespace ilslam::bench {

struct BenchOptions {
  std::filesystem::path program;                   // the `ilslam` program that runs each cell
  std::filesystem::path data_dir;                  // sim sequences are rendered here
  std::filesystem::path out_dir;                   // cells/, cells.csv, summary.csv, tables.md
  std::filesystem::path shared_dir;                // models, person photos and TUM paths for rendering
  int jobs = 1;                                    // cells run at once
  std::function<bool()> stop_requested;            // polled: stops launching cells and interrupts running ones
  std::function<void(const std::string&)> report;  // one line per event (rendered, cell done, failed)
};

struct CellResult {
  std::string sequence, method;
  int run = 0;  // 1..runs
  std::filesystem::path dir;
  bool ok = false, reused = false;  // reused: complete from an earlier invocation
  std::string error;                // a failed cell: its exit status and the last line of its log
  nlohmann::json stats;             // the run's stats.json
};

struct BenchResult {
  std::vector<CellResult> cells;  // in suite order: sequence, method, run
  std::size_t ran = 0, reused = 0, failed = 0;
  bool interrupted = false;  // some cells were not run (stop requested)
};

// The folder name used for a sequence or method name ("fr3/w/xyz" -> "fr3_w_xyz").
std::string folderName(const std::string& name);
// The `ilslam run` arguments of one cell (without the program): the sequence's own options, then the method's,
// "{sequence}" replaced by the sequence folder.
std::vector<std::string> cellArguments(const Suite& suite, const std::filesystem::path& sequence,
                                       const MethodSpec& method, const std::filesystem::path& cell_dir,
                                       const std::vector<std::string>& sequence_args = {});
// True when `cell_dir` holds a complete run of exactly these arguments.
bool cellComplete(const std::filesystem::path& cell_dir, const std::vector<std::string>& args);

BenchResult runSuite(const Suite& suite, const BenchOptions& options);

}  // namespace ilslam::bench
