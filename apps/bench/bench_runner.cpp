#include "bench/bench_runner.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "io/atomic_file.hpp"
#include "sim/sequence.hpp"

extern char** environ;

namespace ilslam::bench {
namespace fs = std::filesystem;

std::string folderName(const std::string& name) {
  std::string f = name;
  for (char& c : f)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') c = '_';
  return f;
}

std::vector<std::string> cellArguments(const Suite& suite, const fs::path& sequence, const MethodSpec& method,
                                       const fs::path& cell_dir, const std::vector<std::string>& sequence_args) {
  std::vector<std::string> a = {"run",
                                "--dataset",
                                sequence.string(),
                                "--out",
                                cell_dir.string(),
                                "--max-frames",
                                std::to_string(suite.max_frames)};
  if (suite.deterministic) a.push_back("--deterministic");
  a.insert(a.end(), sequence_args.begin(), sequence_args.end());
  for (std::string arg : method.args) {
    for (std::size_t at; (at = arg.find("{sequence}")) != std::string::npos;)
      arg.replace(at, std::string("{sequence}").size(), sequence.string());
    a.push_back(std::move(arg));
  }
  return a;
}

namespace {

nlohmann::json readJson(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nullptr;  // a run that died while writing: not complete
  }
}

bool completeStats(const nlohmann::json& stats) {
  return stats.is_object() && stats.contains("frames") && !stats.value("partial", true);
}

std::string lastLine(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

// The generator version a rendered sequence's meta.json records (0: none, or no readable meta.json).
int renderedGeneratorVersion(const fs::path& dir) {
  std::ifstream in(dir / "meta.json");
  const nlohmann::json meta = nlohmann::json::parse(in, nullptr, false);
  if (!meta.is_object()) return 0;
  const auto v = meta.find("generator_version");
  return v != meta.end() && v->is_number_integer() ? v->get<int>() : 0;
}

// Renders a sim sequence unless a complete one of this generator is there; into NAME.partial first, so that an
// interrupted render is never taken for a sequence.
void renderIfMissing(const SequenceSpec& spec, const fs::path& dir, const BenchOptions& o) {
  if (renderedGeneratorVersion(dir) == sim::kGeneratorVersion) return;
  sim::SimOptions so;
  sim::applyPreset(spec.sim_preset, so);
  so.seconds = spec.seconds;
  so.seed = spec.seed;
  if (spec.scene_seed) so.scene_seed = *spec.scene_seed;
  if (so.motion == "synthetic") so.motion = so.synthetic_motion;
  so.tum_reference = o.shared_dir / "tum_reference";
  so.person_images = o.shared_dir / "images";
  so.seg_model = o.shared_dir / "models" / "yolov8n-seg_deq_fp32_640.onnx";
  const fs::path partial = dir.string() + ".partial";
  fs::remove_all(partial);
  if (o.report) o.report(fmt::format("rendering {} into {}", spec.name, dir.string()));
  sim::renderSequence(so, partial);
  fs::remove_all(dir);
  fs::rename(partial, dir);
}

// Runs `program args...` with stdout and stderr into `log`; returns the exit status (128 + N for signal N).
// A stop request interrupts the child (SIGINT: it writes what it has and marks the run partial).
int runProcess(const fs::path& program, const std::vector<std::string>& args, const fs::path& log,
               const std::function<bool()>& stop_requested) {
  std::vector<std::string> storage = {program.string()};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error(fmt::format("{}: cannot start: {}", program.string(), std::strerror(rc)));
  bool interrupted = false;
  int status = 0;
  while (true) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) return 1;
    if (!interrupted && stop_requested && stop_requested()) {
      kill(pid, SIGINT);
      interrupted = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1;
}

}  // namespace

bool cellComplete(const fs::path& cell_dir, const std::vector<std::string>& args) {
  const nlohmann::json cell = readJson(cell_dir / "cell.json");
  if (!cell.is_object() || cell.value("args", nlohmann::json()) != nlohmann::json(args)) return false;
  return completeStats(readJson(cell_dir / "stats.json"));
}

BenchResult runSuite(const Suite& suite, const BenchOptions& o) {
  if (suite.sequences.empty() || suite.methods.empty() || suite.runs < 1)
    throw std::invalid_argument(fmt::format("suite '{}': no sequences, methods or runs", suite.name));
  std::vector<fs::path> folders;
  for (const auto& s : suite.sequences) {
    if (!s.path.empty()) {
      if (!fs::is_directory(s.path))
        throw std::invalid_argument(fmt::format("sequence '{}': {} is not a folder", s.name, s.path.string()));
      folders.push_back(s.path);
    } else {
      folders.push_back(o.data_dir / s.renderedName());
    }
  }
  // Rendering uses every core itself: one sequence at a time, before the cells.
  for (std::size_t i = 0; i < suite.sequences.size(); ++i) {
    if (o.stop_requested && o.stop_requested()) return {{}, 0, 0, 0, true};
    if (suite.sequences[i].path.empty()) renderIfMissing(suite.sequences[i], folders[i], o);
  }
  BenchResult result;
  struct Pending {
    std::size_t cell;
    std::vector<std::string> args;
  };
  std::vector<Pending> pending;
  for (std::size_t si = 0; si < suite.sequences.size(); ++si)
    for (const auto& m : suite.methods)
      for (int r = 1; r <= suite.runs; ++r) {
        CellResult c;
        c.sequence = suite.sequences[si].name;
        c.method = m.name;
        c.run = r;
        c.dir = o.out_dir / "cells" / folderName(c.sequence) / folderName(m.name) / fmt::format("run{}", r);
        auto args = cellArguments(suite, folders[si], m, c.dir, suite.sequences[si].run_args);
        if (cellComplete(c.dir, args)) {
          c.ok = c.reused = true;
          c.stats = readJson(c.dir / "stats.json");
          ++result.reused;
        } else {
          pending.push_back({result.cells.size(), std::move(args)});
        }
        result.cells.push_back(std::move(c));
      }
  if (o.report)
    o.report(fmt::format("suite {}: {} cells, {} complete from earlier runs, {} to run, {} at a time", suite.name,
                         result.cells.size(), result.reused, pending.size(), std::max(1, o.jobs)));
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mutex;  // result counters and reports
  auto worker = [&] {
    for (std::size_t k; (k = next++) < pending.size();) {
      if (o.stop_requested && o.stop_requested()) {
        std::lock_guard<std::mutex> lock(mutex);
        result.interrupted = true;
        return;
      }
      CellResult& c = result.cells[pending[k].cell];
      fs::create_directories(c.dir);
      fs::remove(c.dir / "cell.json");
      const fs::path log = c.dir.string() + ".log";
      const auto t0 = std::chrono::steady_clock::now();
      const int status = runProcess(o.program, pending[k].args, log, o.stop_requested);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      c.stats = readJson(c.dir / "stats.json");
      c.ok = status == 0 && completeStats(c.stats);
      if (c.ok) {
        writeFileAtomically(c.dir / "cell.json", nlohmann::json{{"args", pending[k].args}}.dump(2) + "\n");
      } else {
        const bool stopped = o.stop_requested && o.stop_requested();
        c.error = stopped ? std::string("interrupted") : fmt::format("exit status {}: {}", status, lastLine(log));
        c.stats = nullptr;
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++result.ran;
      if (!c.ok && c.error != "interrupted") ++result.failed;
      if (o.report) {
        std::string what = c.error;
        if (c.ok) {
          const auto& st = c.stats;
          what = st.contains("ate") ? fmt::format("ATE {:.1f} mm", 1000 * st["ate"].value("rmse", 0.0))
                                    : "no ground truth";
          what += fmt::format(", {} of {} frames tracked", st.value("frames_tracked", 0), st.value("frames", 0));
        }
        o.report(fmt::format("[{}/{}] {} / {} / run {}: {} ({:.0f} s)", ++done, pending.size(), c.sequence, c.method,
                             c.run, what, s));
      }
    }
  };
  std::vector<std::thread> workers;
  for (int j = 0; j < std::max(1, o.jobs); ++j) workers.emplace_back(worker);
  for (auto& w : workers) w.join();
  if (o.stop_requested && o.stop_requested() && result.ran + result.reused < result.cells.size())
    result.interrupted = true;
  return result;
}

}  // namespace ilslam::bench
