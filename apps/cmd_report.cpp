// `ilslam report RUN_DIR [RUN_DIR ...] [--out report.html]`: one self-contained HTML page of a run (or several
// compared): trajectory against ground truth, errors, Q and modes, timing, removal, frames and the 3D map.
#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "report/report_page.hpp"

namespace ilslam::cli {

void addReportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "Write a self-contained HTML report of one run, or compare several");
  auto runs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto options = std::make_shared<ReportDataOptions>();
  cmd->add_option("runs", *runs, "output folders of `ilslam run` (several: compared on one page)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", *out, "HTML file (default: RUN_DIR/report.html for one run, report.html for several)");
  cmd->add_option("--max-points", options->max_points,
                  "map points in the 3D view, all runs together (decimated beyond)")
      ->capture_default_str();
  cmd->add_option("--max-frames", options->max_frames, "annotated frames shown per run (from RUN_DIR/frames/)")
      ->capture_default_str();
  cmd->callback([runs, out, options] {
    std::vector<std::filesystem::path> dirs(runs->begin(), runs->end());
    const std::filesystem::path file = !out->empty()      ? std::filesystem::path(*out)
                                       : dirs.size() == 1 ? dirs[0] / "report.html"
                                                          : std::filesystem::path("report.html");
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t bytes = writeReport(dirs, file, *options);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("report %s (%.2f MB, %zu run%s, written in %.2f s)\n", file.c_str(), bytes / 1e6, dirs.size(),
                dirs.size() == 1 ? "" : "s", s);
  });
}

}  // namespace ilslam::cli
