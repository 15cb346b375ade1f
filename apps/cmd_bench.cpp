// `ilslam bench`: a suite of sequences x methods x runs, each run as its own `ilslam run`; Markdown and CSV tables
// shaped like the paper's (docs/benchmarks.md).
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <set>

#include "bench/bench_runner.hpp"
#include "bench/bench_tables.hpp"
#include "bench/suite.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "io/atomic_file.hpp"
#include "run_settings.hpp"
#include "shared_paths.hpp"

namespace ilslam::cli {
namespace fs = std::filesystem;

namespace {

fs::path thisProgram() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the ilslam program (/proc/self/exe) to run the cells");
  return p;
}

fs::path defaultDataDir() {
  if (const char* d = std::getenv("ILSLAM_BENCH_DATA")) return d;
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  return (xdg ? fs::path(xdg) / "ilslam" : fs::path(home ? home : ".") / ".cache/ilslam") / "bench";
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> v;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = std::min(s.find(',', start), s.size());
    if (end > start) v.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return v;
}

// The `ilslam run` options of a cell that decide its detector ("--name value" or "--name=value").
RunOptions detectorOptions(const std::vector<std::string>& args) {
  RunOptions o;
  for (std::size_t k = 0; k < args.size(); ++k) {
    std::string name = args[k];
    std::optional<std::string> value;
    if (const auto eq = name.find('='); name.starts_with("--") && eq != std::string::npos)
      value = name.substr(eq + 1), name.resize(eq);
    auto take = [&] { return value ? *value : k + 1 < args.size() ? args[++k] : std::string(); };
    if (name == "--dataset") o.dataset = take();
    else if (name == "--settings") o.settings = take();
    else if (name == "--preset") o.preset = take();
    else if (name == "--detections") o.detections = take();
    else if (name == "--model") o.model = take();
    else if (name == "--no-dynamic") o.no_dynamic = true;
    else if (name == "--segmentation") o.segmentation = true;
  }
  return o;
}

// A method that removes dynamic points with the detector goes on without it when no model is given and the shared
// one is not found (`ilslam run` only warns): its tables would compare it as if it had the detector. Refused here,
// before anything is rendered or run.
void requireDetectorModels(const bench::Suite& suite, const fs::path& data_dir) {
  std::set<std::vector<std::string>> checked;
  for (const auto& seq : suite.sequences)
    for (const auto& method : suite.methods) {
      const fs::path folder = seq.path.empty() ? data_dir / seq.renderedName() : seq.path;
      const RunOptions o = detectorOptions(bench::cellArguments(suite, folder, method, {}, seq.run_args));
      const std::vector<std::string> key = {
          o.settings, o.preset, o.detections, o.model, o.no_dynamic ? "1" : "0", o.segmentation ? "1" : "0"};
      if (!checked.insert(key).second) continue;
      std::error_code ec;
      // A settings file that is not there yet (in a sequence still to be rendered) is left to its cells.
      const bool load = !o.settings.empty() && fs::is_regular_file(o.settings, ec);
      const RunSetup setup = applyRunOptions(load ? SystemSettings::load(o.settings) : SystemSettings(), o);
      if (setup.settings.dynamic.enabled && !setup.model_not_found.empty())
        throw std::runtime_error(fmt::format(
            "method '{}' removes dynamic points with the detector, but it gives no model and {} is not there: put "
            "the model there, set ILSLAM_SHARED_DIR to a folder whose models/ has it, or give the method --model "
            "FILE (or --detections FILE, or --no-dynamic to run it without dynamic removal)",
            method.name, setup.model_not_found.string()));
    }
}

}  // namespace

void addBenchCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("bench", "Run a benchmark suite (sequences x methods x runs) and write the paper's tables");
  struct Args {
    std::string suite, methods, sequences, data, out;
    std::vector<std::string> datasets;
    int runs = 0, jobs = 1;
    bool threaded = false, deterministic = false;
    long long max_frames = -1;
    double seconds = 0;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--suite", a->suite,
                  "paper (default), quick, validation, dynamic, backend, false_loops, or a suite file (YAML, "
                  "docs/benchmarks.md)");
  cmd->add_option("--dataset", a->datasets, "TUM-layout folders to add (alone: the paper suite's methods on them)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--methods", a->methods,
                  "comma-separated methods instead of the suite's: its own names or orbslam3, o3l, never, always, "
                  "aware, paper, oracle, no-loop");
  cmd->add_option("--sequences", a->sequences, "comma-separated sequence names: only these of the suite");
  cmd->add_option("--runs", a->runs, "runs per cell (default: the suite's)")->check(CLI::Range(1, 1000));
  auto* threaded = cmd->add_flag("--threaded", a->threaded, "threaded runs, as users run them");
  cmd->add_flag("--deterministic", a->deterministic, "local mapping inline (every run alike)")->excludes(threaded);
  cmd->add_option("--max-frames", a->max_frames, "the first N frames of each sequence (0: all; default: the suite's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seconds", a->seconds, "length of the sim sequences (default: the suite's)")
      ->check(CLI::Range(0.5, 3600.0));
  cmd->add_option("--jobs", a->jobs, "cells run at once (timings are only comparable at --jobs 1)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--data", a->data, "where sim sequences are rendered, once (default ~/.cache/ilslam/bench)");
  cmd->add_option("--out", a->out, "results folder (default: bench-results/SUITE); rerun to resume");
  cmd->callback([a] {
    bench::Suite suite;
    if (a->suite.empty() && !a->datasets.empty()) {
      suite = bench::builtInSuite("paper");
      suite.name = "datasets";
      suite.sequences.clear();
      suite.max_frames = 0;
    } else if (a->suite.size() > 5 && (a->suite.ends_with(".yaml") || a->suite.ends_with(".yml"))) {
      suite = bench::loadSuite(a->suite);
    } else {
      suite = bench::builtInSuite(a->suite.empty() ? "paper" : a->suite);
    }
    for (const auto& d : a->datasets) {
      bench::SequenceSpec s;
      s.path = d;
      s.name = fs::path(d).lexically_normal().filename().string();
      if (s.name.empty()) s.name = fs::path(d).lexically_normal().parent_path().filename().string();
      suite.sequences.push_back(s);
    }
    if (!a->sequences.empty()) {
      const auto wanted = splitList(a->sequences);
      for (const auto& w : wanted)
        if (std::none_of(suite.sequences.begin(), suite.sequences.end(), [&](const auto& s) { return s.name == w; }))
          throw std::invalid_argument(fmt::format("--sequences: suite {} has no sequence '{}'", suite.name, w));
      std::erase_if(suite.sequences, [&](const bench::SequenceSpec& s) {
        return std::find(wanted.begin(), wanted.end(), s.name) == wanted.end();
      });
    }
    if (!a->methods.empty()) {
      std::vector<bench::MethodSpec> chosen;
      for (const auto& name : splitList(a->methods)) {
        const auto own = std::find_if(suite.methods.begin(), suite.methods.end(),
                                      [&](const bench::MethodSpec& m) { return m.name == name; });
        chosen.push_back(own != suite.methods.end() ? *own : bench::builtInMethod(name));
      }
      suite.methods = chosen;
    }
    if (a->runs > 0) suite.runs = a->runs;
    if (a->threaded) suite.deterministic = false;
    if (a->deterministic) suite.deterministic = true;
    if (a->max_frames >= 0) suite.max_frames = static_cast<std::size_t>(a->max_frames);
    if (a->seconds > 0)
      for (auto& s : suite.sequences)
        if (s.path.empty()) s.seconds = a->seconds;

    bench::BenchOptions o;
    o.program = thisProgram();
    o.data_dir = a->data.empty() ? defaultDataDir() : fs::path(a->data);
    requireDetectorModels(suite, o.data_dir);
    o.out_dir = a->out.empty() ? fs::path("bench-results") / bench::folderName(suite.name) : fs::path(a->out);
    o.shared_dir = defaultSharedDir();
    o.jobs = a->jobs;
    const InterruptGuard interrupt;
    o.stop_requested = [] { return InterruptGuard::requested() != 0; };
    o.report = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    const bench::BenchResult r = bench::runSuite(suite, o);
    const std::string tables = bench::markdownTables(suite, r);
    writeFileAtomically(o.out_dir / "tables.md", tables);
    writeFileAtomically(o.out_dir / "cells.csv", bench::cellsCsv(r));
    writeFileAtomically(o.out_dir / "summary.csv", bench::summaryCsv(suite, r));
    std::printf("%s", tables.c_str());
    std::fprintf(stderr,
                 "%zu cells run, %zu complete from earlier runs, %zu failed; tables in %s (tables.md, "
                 "summary.csv, cells.csv)\n",
                 r.ran, r.reused, r.failed, o.out_dir.c_str());
    if (r.interrupted) {
      std::fprintf(stderr, "interrupted: run the same command again to finish the missing cells\n");
      throw CLI::RuntimeError(128 + InterruptGuard::requested());
    }
    if (r.failed)
      throw std::runtime_error(fmt::format("{} of {} cells failed: see their logs (cells/SEQUENCE/METHOD/runN.log)",
                                           r.failed, r.cells.size()));
  });
}

}  // namespace ilslam::cli
