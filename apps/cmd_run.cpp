// `ilslam run --dataset DIR`: run the SLAM system on a TUM-layout sequence; `ilslam demo`: the first thing to try.
#include <spdlog/spdlog.h>

#include <cstdlib>

#include "commands.hpp"
#include "progress.hpp"
#include "run_pipeline.hpp"
#include "shared_paths.hpp"
#include "sim/sequence.hpp"

namespace ilslam::cli {

void addRunCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Run SLAM on a TUM RGB-D sequence folder (real or from `ilslam sim`)");
  auto o = std::make_shared<RunOptions>();
  auto out = std::make_shared<std::string>("results");
  cmd->add_option("--dataset", o->dataset, "sequence folder (rgb.txt, depth.txt, ...)")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--camera", o->camera, "auto, fr1, fr2 or fr3")->capture_default_str();
  cmd->add_option("--settings", o->settings, "settings YAML (camera and system); overrides --camera")->check(CLI::ExistingFile);
  cmd->add_option("--associations", o->associations, "associations file instead of associating rgb.txt/depth.txt");
  cmd->add_option("--out", *out, "results folder")->capture_default_str();
  cmd->add_flag("--deterministic", o->deterministic, "local mapping inline: the same input gives the same trajectory");
  cmd->add_option("--max-frames", o->max_frames, "stop after this many frames (0: all)");
  cmd->add_flag("--no-dynamic", o->no_dynamic, "no dynamic-object removal (the ORB-SLAM3-like baseline)");
  cmd->add_option("--detections", o->detections, "precomputed detections (timestamp class score x1 y1 x2 y2)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", o->model, "YOLOv8 ONNX detector (default: SHARED/models/yolov8n_deq_fp32_320.onnx)");
  cmd->add_option("--detector-backend", o->backend, "auto, onnxruntime or opencv");
  cmd->add_flag("--async-detection", o->asynchronous, "never wait for the detector: use the latest finished boxes");
  cmd->add_flag("--segmentation", o->segmentation, "use instance masks (a -seg model) instead of boxes");
  cmd->add_flag("--no-epipolar", o->no_epipolar, "skip the geometric checks (step 2: epipolar and reprojection)");
  cmd->add_option("--lines", o->lines, "line features: never, always or aware (default: settings, else aware)")
      ->check(CLI::IsMember({"never", "always", "aware"}));
  cmd->add_option("--save-frames", o->save_frames, "draw every N-th frame (points, boxes, lines, score) into OUT/frames");
  cmd->callback([o, out] {
    o->out = *out;
    const RunSummary s = runDataset(*o);
    printSummary(s);
    std::printf("results in %s\n", o->out.c_str());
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
    std::printf("running SLAM on %s\n", seq.c_str());
    printSummary(runDataset(o));
    std::printf("trajectories and stats in %s\n", o.out.c_str());
  });
}

}  // namespace ilslam::cli
