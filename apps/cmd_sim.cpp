// `ilslam sim`: render a synthetic dynamic RGB-D sequence in TUM layout with exact ground truth.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "io/camera.hpp"
#include "io/tum_dataset.hpp"
#include "progress.hpp"
#include "shared_paths.hpp"
#include "sim/sequence.hpp"

namespace ilslam::cli {
namespace {

// RGB | depth (colour-mapped, black = no measurement) | people mask, side by side, of one rgb frame.
void writePreview(const std::filesystem::path& dataset, const std::filesystem::path& file) {
  DatasetOptions options;
  options.associations = dataset / "associations.txt";
  const auto ds = TumDataset::open(dataset, options);
  const std::size_t k = ds.size() / 2;
  const RgbdFrame f = ds.load(k);
  cv::Mat depth8, depth_vis;
  f.depth.convertTo(depth8, CV_8U, 255.0 / 4.5);
  cv::applyColorMap(depth8, depth_vis, cv::COLORMAP_JET);
  depth_vis.setTo(cv::Scalar(0, 0, 0), f.depth == 0);
  cv::Mat mask = cv::imread((dataset / "masks" / ds.record(k).rgb.filename()).string(), cv::IMREAD_UNCHANGED);
  cv::Mat mask_vis(f.rgb.size(), CV_8UC3, cv::Scalar(40, 40, 40));
  const cv::Scalar colours[] = {{0, 200, 255}, {255, 120, 0}, {0, 255, 0}, {255, 0, 255}};
  for (int id = 1; id <= 8; ++id) mask_vis.setTo(colours[(id - 1) % 4], mask == id);
  cv::Mat row;
  cv::hconcat(std::vector<cv::Mat>{f.rgb, depth_vis, mask_vis}, row);
  if (!cv::imwrite(file.string(), row)) throw std::runtime_error(file.string() + ": cannot write the preview");
}

}  // namespace

void addSimCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim", "Render a synthetic dynamic RGB-D sequence (TUM layout, exact ground truth)");
  struct Args {
    sim::SimOptions o;
    std::string preset, out, camera = "fr3", settings, preview, trajectory, clock, images, seg_model;
    bool no_noise = false, no_depth_noise = false, no_rgb_noise = false, no_blur = false, no_jitter = false;
  };
  auto a = std::make_shared<Args>();
  const std::string presets = [] {
    std::string s;
    for (const auto& n : sim::presetNames()) s += (s.empty() ? "" : ", ") + n;
    return s;
  }();
  cmd->add_option("--out", a->out, "output folder (created)")->required();
  cmd->add_option("--preset", a->preset, "named preset: " + presets);
  auto* scene_opt = cmd->add_option("--scene", a->o.scene, "office or lowtex")->capture_default_str();
  auto* actors_opt = cmd->add_option("--actors", a->o.actors.behaviour, "walking, sitting or none")->capture_default_str();
  cmd->add_option("--people", a->o.actors.kind, "articulated, billboard (photo cut-outs) or mixed")
      ->capture_default_str();
  cmd->add_option("--count", a->o.actors.count, "number of people")->capture_default_str();
  auto* motion_opt = cmd->add_option("--motion", a->o.motion, "xyz, rpy, halfsphere or static")->capture_default_str();
  cmd->add_option("--trajectory", a->trajectory, "follow this TUM trajectory (moved to the preset's start pose)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--clock", a->clock, "take rgb/depth stamps from this associations file")->check(CLI::ExistingFile);
  cmd->add_option("--seconds", a->o.seconds, "length of the sequence")->capture_default_str();
  cmd->add_option("--seed", a->o.seed, "seed of people, paths, jitter and noise")->capture_default_str();
  cmd->add_option("--scene-seed", a->o.scene_seed, "seed of the room's textures")->capture_default_str();
  cmd->add_option("--camera", a->camera, "camera preset fr1, fr2 or fr3 (intrinsics; images are undistorted)")
      ->capture_default_str();
  cmd->add_option("--settings", a->settings, "camera settings YAML instead of --camera")->check(CLI::ExistingFile);
  cmd->add_flag("--no-noise", a->no_noise, "exact renders: no sensor effects, no hand-held jitter, no frame drops");
  cmd->add_flag("--no-depth-noise", a->no_depth_noise, "exact depth (no noise, holes or range limits)");
  cmd->add_flag("--no-rgb-noise", a->no_rgb_noise, "exact colour (no noise, blur, drift or vignetting)");
  cmd->add_flag("--no-blur", a->no_blur, "no motion blur");
  cmd->add_flag("--no-jitter", a->no_jitter, "no hand-held camera shake");
  cmd->add_option("--exposure", a->o.rgb_sensor.exposure_s, "exposure time for motion blur (s)")->capture_default_str();
  cmd->add_option("--images", a->images, "photos to cut billboard people from (default: SHARED/images)");
  cmd->add_option("--seg-model", a->seg_model,
                  "YOLOv8-seg ONNX model for the cut-outs (default: SHARED/models/yolov8n-seg_deq_fp32_640.onnx)");
  cmd->add_option("--threads", a->o.threads, "worker threads (0: all cores)")->capture_default_str();
  cmd->add_option("--preview", a->preview, "also write RGB | depth | mask of the middle frame to this PNG");

  cmd->callback([a, scene_opt, actors_opt, motion_opt] {
    sim::SimOptions o = a->o;
    if (!a->preset.empty()) {
      // A preset sets scene, behaviour and motion; options given explicitly still win.
      sim::applyPreset(a->preset, o);
      if (scene_opt->count()) o.scene = a->o.scene;
      if (actors_opt->count()) o.actors.behaviour = a->o.actors.behaviour;
      if (motion_opt->count()) o.motion = a->o.motion;
    }
    o.camera = a->settings.empty() ? tumCameraPreset(a->camera) : loadCameraSettings(a->settings);
    o.trajectory = a->trajectory;
    o.clock = a->clock;
    const auto shared = defaultSharedDir();
    o.person_images = a->images.empty() ? shared / "images" : std::filesystem::path(a->images);
    o.seg_model = a->seg_model.empty() ? shared / "models" / "yolov8n-seg_deq_fp32_640.onnx"
                                       : std::filesystem::path(a->seg_model);
    if (a->no_noise || a->no_depth_noise) o.depth_sensor.enabled = false;
    if (a->no_noise || a->no_rgb_noise) o.rgb_sensor.enabled = false;
    if (a->no_blur) o.rgb_sensor.exposure_s = 0;
    if (a->no_noise || a->no_jitter) o.jitter = {0.0, 0.0};
    if (a->no_noise) o.frame_drop_prob = 0, o.clock_jitter_s = 0;

    ProgressBar bar("sim");
    const auto r = sim::renderSequence(o, a->out, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
    bar.finish();
    for (const auto& n : r.notes) spdlog::warn("{}", n);
    std::printf("%zu rgb + %zu depth frames, %zu ground-truth poses in %s (%.1f s, %.1f frame pairs/s); people "
                "cover %.1f %% of the image on average, %.1f %% at most; %d billboard people\n",
                r.rgb_frames, r.depth_frames, r.groundtruth_poses, a->out.c_str(), r.seconds_taken,
                r.rgb_frames / r.seconds_taken, 100 * r.mean_coverage, 100 * r.max_coverage, r.billboards);
    if (!a->preview.empty()) writePreview(a->out, a->preview);
  });
}

}  // namespace ilslam::cli
