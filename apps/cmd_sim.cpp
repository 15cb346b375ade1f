// `ilslam sim`: render a synthetic dynamic RGB-D sequence in TUM layout with exact ground truth.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <functional>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "ilslam/camera.hpp"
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
    bool hard = false;
    std::vector<std::string> textures;
    std::string tum_reference;
    std::vector<std::string> kidnaps;
    bool no_kidnap = false;
  };
  auto a = std::make_shared<Args>();
  const std::string presets = [] {
    std::string s;
    for (const auto& n : sim::presetNames()) s += (s.empty() ? "" : ", ") + n;
    return s;
  }();
  cmd->add_option("--out", a->out, "output folder (created)")->required();
  cmd->add_option("--preset", a->preset, "named preset: " + presets);
  auto* scene_opt =
      cmd->add_option("--scene", a->o.scene, "office, lowtex, lab, corridor or desk")->capture_default_str();
  auto* actors_opt =
      cmd->add_option("--actors", a->o.actors.behaviour, "walking, sitting or none")->capture_default_str();
  auto* people_opt = cmd->add_option("--people", a->o.actors.kind,
                                     "articulated, billboard (photo cut-outs), mixed or photo (photo people with "
                                     "bodies: slabs, legs, turning)")
                         ->capture_default_str();
  auto* count_opt = cmd->add_option("--count", a->o.actors.count, "number of people")->capture_default_str();
  auto* motion_opt = cmd->add_option("--motion", a->o.motion,
                                     "xyz, rpy, halfsphere, static, turn, loop, tum:NAME (a real TUM path, e.g. "
                                     "tum:fr3_walking_xyz) or synthetic (the preset's synthetic path)")
                         ->capture_default_str();
  cmd->add_option("--trajectory", a->trajectory, "follow this TUM trajectory (moved to the preset's start pose)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--clock", a->clock, "take rgb/depth stamps from this associations file")->check(CLI::ExistingFile);
  auto* seconds_opt = cmd->add_option("--seconds", a->o.seconds, "length of the sequence")->capture_default_str();
  cmd->add_option("--seed", a->o.seed, "seed of people, paths, jitter and noise")->capture_default_str();
  cmd->add_option("--scene-seed", a->o.scene_seed, "seed of the room's textures")->capture_default_str();
  auto* camera_opt =
      cmd->add_option("--camera", a->camera,
                      "camera preset fr1, fr2 or fr3 (intrinsics; images are undistorted; default: the preset's, fr3)")
          ->capture_default_str();
  auto* kidnap_opt = cmd->add_option(
      "--kidnap", a->kidnaps,
      "cut out the frames of START:DURATION (seconds since the first frame; repeat or list: 22:6,34:7): the camera "
      "moves on meanwhile and reappears elsewhere (replaces the preset's gaps)");
  cmd->add_flag("--no-kidnap", a->no_kidnap, "no gaps, not even the preset's")->excludes(kidnap_opt);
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
  // The effects of the harder presets (docs/sim.md, table of effects): each can be switched on or off.
  auto& w = a->o.actors.walk;
  auto& ph = a->o.actors.photo;
  auto& ds = a->o.depth_sensor;
  using Set = std::function<void(sim::SimOptions&, const sim::SimOptions&)>;
  std::vector<std::pair<CLI::Option*, Set>> effects = {
      {cmd->add_flag("--people-at-start,!--no-people-at-start", w.start_in_view, "walkers in view in the first frame"),
       [](auto& o, const auto& g) { o.actors.walk.start_in_view = g.actors.walk.start_in_view; }},
      {cmd->add_flag("--realistic-walks,!--classic-walks", w.realistic, "1.0-1.5 m/s walks with stops and turns"),
       [](auto& o, const auto& g) { o.actors.walk.realistic = g.actors.walk.realistic; }},
      {cmd->add_option("--close-walkers", w.close_prob, "probability that a walk comes up close to the camera"),
       [](auto& o, const auto& g) { o.actors.walk.close_prob = g.actors.walk.close_prob; }},
      {cmd->add_option("--close-distance", w.close_min_m,
                       "close stands M to M + 0.2 m from the camera (body's middle plane), people keep M (harder "
                       "presets: 0.8; under 0.6 the torso leaves the depth sensor's range)")
           ->check(CLI::Range(0.2, 5.0)),
       [](auto& o, const auto& g) {
         o.actors.walk.close_min_m = g.actors.walk.close_min_m;
         o.actors.walk.close_max_m = g.actors.walk.close_min_m + 0.2;
         o.actors.walk.keep_from_camera_m = g.actors.walk.close_min_m;
       }},
      {cmd->add_flag("--photo-variety,!--no-photo-variety", ph.variety, "flipped, recoloured, rescaled photo people"),
       [](auto& o, const auto& g) { o.actors.photo.variety = g.actors.photo.variety; }},
      {cmd->add_flag("--photo-body,!--flat-people", ph.body,
                     "photo people as curved slabs with swinging legs, turning"),
       [](auto& o, const auto& g) { o.actors.photo.body = g.actors.photo.body; }},
      {cmd->add_flag("--projector-shadow,!--no-projector-shadow", ds.projector_shadow, "Kinect shadow bands"),
       [](auto& o, const auto& g) { o.depth_sensor.projector_shadow = g.depth_sensor.projector_shadow; }},
      {cmd->add_option("--edge-fattening", ds.fattening_px, "foreground fattening / flying pixels (px, 0: off)"),
       [](auto& o, const auto& g) { o.depth_sensor.fattening_px = g.depth_sensor.fattening_px; }},
      {cmd->add_flag("--ir-dropout,!--no-ir-dropout", ds.ir_dropout, "no depth on dark, shiny and glass surfaces"),
       [](auto& o, const auto& g) { o.depth_sensor.ir_dropout = g.depth_sensor.ir_dropout; }},
      {cmd->add_flag("--photo-textures,!--no-photo-textures", a->o.photo_textures,
                     "posters, views, detail from photos"),
       [](auto& o, const auto& g) { o.photo_textures = g.photo_textures; }},
      {cmd->add_flag("--actor-blur,!--no-actor-blur", a->o.actor_blur, "motion blur along the people's own motion"),
       [](auto& o, const auto& g) { o.actor_blur = g.actor_blur; }},
      {cmd->add_flag(
           "--trajectory-world,!--trajectory-at-start", a->o.trajectory_in_world,
           "use the trajectory's poses as they are (the scene's world frame; loop_desk) instead of moving its "
           "first pose to the scene's start"),
       [](auto& o, const auto& g) { o.trajectory_in_world = g.trajectory_in_world; }},
      {people_opt, [](auto& o, const auto& g) { o.actors.kind = g.actors.kind; }},
      {count_opt, [](auto& o, const auto& g) { o.actors.count = g.actors.count; }},
      {seconds_opt, [](auto& o, const auto& g) { o.seconds = g.seconds; }},
  };
  auto* hard_opt = cmd->add_flag("--hard-effects,!--no-hard-effects", a->hard,
                                 "every effect of the harder presets on (or off), before the switches above");
  cmd->add_option("--textures", a->textures,
                  "folders of photos for textures (default: opencv-doc's samples, /usr/share/backgrounds)");
  cmd->add_option("--tum-reference", a->tum_reference, "real TUM paths and clocks (default: SHARED/tum_reference)");

  cmd->callback([a, scene_opt, actors_opt, motion_opt, hard_opt, effects, camera_opt, kidnap_opt] {
    sim::SimOptions o = a->o;
    if (!a->preset.empty()) {
      // A preset sets scene, people, motion (and the effects of the harder ones); options given explicitly win.
      sim::applyPreset(a->preset, o);
      if (scene_opt->count()) o.scene = a->o.scene;
      if (actors_opt->count()) o.actors.behaviour = a->o.actors.behaviour;
      if (motion_opt->count()) o.motion = a->o.motion;
    }
    if (hard_opt->count()) sim::setHardEffects(o, a->hard);
    for (const auto& [option, set] : effects)
      if (option->count()) set(o, a->o);
    if (o.motion == "synthetic") o.motion = o.synthetic_motion;
    o.tum_reference =
        a->tum_reference.empty() ? defaultSharedDir() / "tum_reference" : std::filesystem::path(a->tum_reference);
    for (const auto& t : a->textures) o.texture_dirs.emplace_back(t);
    // Without --camera or --settings the preset's intrinsics (fr2 for loop_desk; fr3 otherwise) stay.
    if (!a->settings.empty()) o.camera = loadCameraSettings(a->settings);
    else if (camera_opt->count()) o.camera = tumCameraPreset(a->camera);
    if (a->no_kidnap) o.kidnaps.clear();
    if (kidnap_opt->count()) {
      o.kidnaps.clear();
      for (const auto& k : a->kidnaps)
        for (const auto& gap : sim::parseKidnaps(k)) o.kidnaps.push_back(gap);
      sim::validateKidnaps(o.kidnaps, std::numeric_limits<double>::infinity());  // overlaps across --kidnap options
    }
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
    std::printf(
        "%zu rgb + %zu depth frames, %zu ground-truth poses in %s (%.1f s, %.1f frame pairs/s); people "
        "cover %.1f %% of the image on average, %.1f %% at most (>= 60 %% in %.1f %% of the frames, "
        "longest %.2f s; %.1f %% in the first frame; boxes up to %.1f %%, over 60 %% for %.2f s); %d photo "
        "people; %zu photo textures\n",
        r.rgb_frames, r.depth_frames, r.groundtruth_poses, a->out.c_str(), r.seconds_taken,
        r.rgb_frames / r.seconds_taken, 100 * r.mean_coverage, 100 * r.max_coverage, 100 * r.share_frames_over_60,
        r.longest_over_60_s, 100 * r.first_frame_coverage, 100 * r.max_box_coverage, r.longest_box_over_60_s,
        r.billboards, r.photos_used);
    for (const auto& g : r.gaps)
      std::printf("kidnap %s: %zu rgb and %zu depth frames cut after %.6f; the camera comes back at %.6f\n",
                  sim::kidnapText(g.kidnap).c_str(), g.rgb_removed, g.depth_removed, g.last_stamp_before,
                  g.first_stamp_after);
    if (!a->preview.empty()) writePreview(a->out, a->preview);
  });
}

}  // namespace ilslam::cli
