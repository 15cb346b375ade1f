// `ilslam run --dataset DIR`: run the SLAM system on a TUM-layout sequence; `ilslam demo`: the first thing to try.
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <limits>

#include "commands.hpp"
#include "interrupt.hpp"
#include "progress.hpp"
#include "report/report_page.hpp"
#include "run_pipeline.hpp"
#include "settings/method_presets.hpp"
#include "shared_paths.hpp"
#include "sim/sequence.hpp"

namespace ilslam::cli {

void addRunCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Run SLAM on a TUM RGB-D sequence folder (real or from `ilslam sim`)");
  auto o = std::make_shared<RunOptions>();
  auto out = std::make_shared<std::string>("results");
  cmd->add_option("--dataset", o->dataset, "sequence folder (rgb.txt, depth.txt, ...)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--camera", o->camera, "auto, fr1, fr2, fr3 or bonn")->capture_default_str();
  cmd->add_option("--settings", o->settings, "settings YAML (camera and system); overrides --camera")
      ->check(CLI::ExistingFile);
  cmd->add_option("--preset", o->preset, "method: default (ilslam's) or paper (IL-SLAM as the paper writes it)")
      ->capture_default_str()
      ->check(CLI::IsMember(methodPresetNames()));
  cmd->add_option("--associations", o->associations, "associations file instead of associating rgb.txt/depth.txt");
  cmd->add_option("--out", *out, "results folder")->capture_default_str();
  cmd->add_flag("--deterministic", o->deterministic, "local mapping inline: the same input gives the same trajectory");
  // CLI11 would otherwise read -1 into the unsigned count as "all frames" (and NonNegativeNumber's message prints
  // DBL_MAX in full).
  const CLI::Validator count(
      [](std::string& v) {
        return !v.empty() && v.size() < 19 && v.find_first_not_of("0123456789") == std::string::npos
                   ? std::string()
                   : "expected a count (0, 1, 2, ...), got '" + v + "'";
      },
      "COUNT");
  cmd->add_option("--max-frames", o->max_frames, "stop after this many frames (0: all)")->check(count);
  cmd->add_flag("--no-dynamic", o->no_dynamic, "no dynamic-object removal (the ORB-SLAM3-like baseline)");
  cmd->add_option("--detections", o->detections, "precomputed detections (timestamp class score x1 y1 x2 y2)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", o->model, "YOLOv8 ONNX detector (default: SHARED/models/yolov8n_deq_fp32_320.onnx)");
  cmd->add_option("--detector-backend", o->backend, "auto, onnxruntime or opencv");
  cmd->add_flag("--async-detection", o->asynchronous, "never wait for the detector: use the latest finished boxes");
  cmd->add_flag("--segmentation", o->segmentation, "use instance masks (a -seg model) instead of boxes");
  cmd->add_flag("--no-epipolar", o->no_epipolar, "skip the geometric checks (step 2: epipolar and reprojection)");
  cmd->add_flag("--no-loop", o->no_loop, "loop closing off (settings loop.enabled: false)");
  cmd->add_flag("--loop", o->loop, "loop closing on (settings loop.enabled: true)");
  cmd->add_flag("--no-vocabulary", o->no_vocabulary,
                "no bag of words: relocalise by matching against a sample of keyframes, no loop closing");
  auto kidnaps = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--kidnap", *kidnaps,
                  "leave out the frames of START:DURATION (seconds since the first frame; repeat or list: 22:6,34:7): "
                  "the camera reappears elsewhere; stats.json says when tracking came back");
  cmd->add_option("--lines", o->lines, "line features: never, always or aware (default: settings, else aware)")
      ->check(CLI::IsMember({"never", "always", "aware"}));
  cmd->add_option("--save-frames", o->save_frames,
                  "draw every N-th frame (points, boxes, lines, score) into OUT/frames")
      ->check(count);
  auto report = std::make_shared<bool>(false);
  cmd->add_flag("--report", *report, "write OUT/report.html at the end (as `ilslam report OUT`)");
  cmd->add_option("--export-map", o->export_map, "the map as PLY: coloured points, lines as edges, keyframe positions");
  cmd->add_option("--export-dense", o->export_dense,
                  "a dense coloured PLY cloud from the keyframes' depth, people removed");
  cmd->add_option("--dense-voxel", o->dense_voxel_m, "voxel size of the dense cloud in metres")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--save-masks", o->save_masks, "write each frame's dynamic mask to OUT/masks/ (named like rgb/)");
  cmd->add_option("--save-map", o->save_map,
                  "write the map to FILE after the run, an interrupted one too (docs/slam.md)");
  auto* load_map = cmd->add_option("--load-map", o->load_map,
                                   "start from a saved map: relocalise in it, then go on mapping into it");
  cmd->add_flag("--localization-only", o->localization_only,
                "with --load-map: track against the loaded map without changing it (no keyframes, no points)")
      ->needs(load_map);
  cmd->callback([o, out, report, kidnaps] {
    // An empty --out would mean "write nothing" to runDataset: a run whose results go nowhere is a mistake.
    if (out->empty()) throw std::invalid_argument("--out: the results folder must not be empty");
    std::vector<sim::Kidnap> gaps;
    for (const auto& k : *kidnaps)
      for (const auto& gap : sim::parseKidnaps(k)) gaps.push_back(gap);
    sim::validateKidnaps(gaps, std::numeric_limits<double>::infinity());  // overlaps across --kidnap options
    for (const auto& g : gaps) o->kidnaps.push_back({g.start_s, g.duration_s});
    o->out = *out;
    const InterruptGuard interrupt;
    o->stop_requested = [] { return InterruptGuard::requested() != 0; };
    const RunSummary s = runDataset(*o);
    printSummary(s);
    std::printf("results in %s\n", o->out.c_str());
    if (*report) {
      const std::size_t bytes = writeReport({o->out}, o->out / "report.html");
      std::printf("report %s (%.2f MB)\n", (o->out / "report.html").c_str(), bytes / 1e6);
    }
    if (s.partial) {
      const int signal = InterruptGuard::requested();
      std::fprintf(stderr,
                   "interrupted by %s after %zu frames: the results so far are in %s (stats.json: "
                   "\"partial\": true)\n",
                   signalName(signal), s.stats.frames + s.skipped_frames, o->out.c_str());
      throw CLI::RuntimeError(128 + signal);  // the shell's convention for "ended by this signal"
    }
  });
}

void addDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "Render a short synthetic walking sequence (once), run SLAM on it, report");
  auto seconds = std::make_shared<double>(10.0);
  auto cache = std::make_shared<std::string>();
  cmd->add_option("--seconds", *seconds, "length of the demo sequence")->capture_default_str();
  cmd->add_option("--cache", *cache, "where the rendered sequence is kept (default ~/.cache/ilslam)");
  cmd->callback([seconds, cache] {
    std::filesystem::path dir = *cache;
    if (dir.empty()) {
      const char* xdg = std::getenv("XDG_CACHE_HOME");
      const char* home = std::getenv("HOME");
      dir = xdg ? std::filesystem::path(xdg) / "ilslam" : std::filesystem::path(home ? home : ".") / ".cache/ilslam";
    }
    const auto seq = dir / fmt::format("walking_xyz_seed1_{}s", *seconds);
    if (!std::filesystem::exists(seq / "meta.json")) {
      std::printf("rendering the demo sequence into %s (once)\n", seq.c_str());
      sim::SimOptions so;
      sim::applyPreset("walking_xyz", so);
      so.seconds = *seconds;
      const auto shared = defaultSharedDir();
      so.person_images = shared / "images";
      so.seg_model = shared / "models" / "yolov8n-seg_deq_fp32_640.onnx";
      ProgressBar bar("sim");
      sim::renderSequence(so, seq, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
      bar.finish();
    }
    RunOptions o;
    o.dataset = seq;
    o.out = seq / "results";
    const InterruptGuard interrupt;
    o.stop_requested = [] { return InterruptGuard::requested() != 0; };
    std::printf("running SLAM on %s\n", seq.c_str());
    const RunSummary s = runDataset(o);
    printSummary(s);
    std::printf("trajectories and stats in %s\n", o.out.c_str());
    if (s.partial) throw CLI::RuntimeError(128 + InterruptGuard::requested());
  });
}

}  // namespace ilslam::cli
