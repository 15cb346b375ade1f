#pragma once
// A whole synthetic RGB-D sequence in exact TUM layout: rgb/, depth/, rgb.txt, depth.txt, groundtruth.txt,
// associations.txt, plus masks/ (actor id per pixel), detections.txt (oracle boxes) and meta.json.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "io/camera.hpp"
#include "sim/actors.hpp"
#include "sim/camera_motion.hpp"
#include "sim/sensor.hpp"

namespace ilslam::sim {

struct SimOptions {
  std::string scene = "office";      // office | lowtex
  std::uint64_t scene_seed = 1;      // the room's textures and layout details
  ActorOptions actors;               // behaviour walking | sitting | none, kind, count
  std::string motion = "xyz";        // xyz | rpy | halfsphere | static
  std::filesystem::path trajectory;  // follow this TUM trajectory instead of the preset
  std::filesystem::path clock;       // take rgb/depth stamps from this associations file
  double seconds = 30.0;
  std::uint64_t seed = 1;            // people, paths, jitter, noise
  PinholeCamera camera = tumCameraPreset("fr3");
  double rgb_rate_hz = 30.0;
  double clock_jitter_s = 0.0015;    // std of each stamp around the nominal 30 Hz grid
  double depth_offset_s = 0.004;     // depth stamps follow rgb stamps by this much (plus jitter)
  double frame_drop_prob = 0.005;    // each rgb or depth frame is missing with this probability
  double groundtruth_rate_hz = 100.0;
  double start_stamp = 1600000000.0; // the first rgb stamp (TUM stamps are Unix time)
  JitterOptions jitter;
  DepthSensorOptions depth_sensor;
  RgbSensorOptions rgb_sensor;
  // Billboard people: photos and the segmentation model that cuts them out (not needed for articulated people).
  std::filesystem::path person_images;
  std::filesystem::path seg_model;
  int threads = 0;                   // 0: all cores
};

// Named presets (walking_xyz, sitting_xyz, walking_rpy, ...): sets scene, behaviour and motion. Throws
// std::invalid_argument listing the known names.
void applyPreset(const std::string& name, SimOptions& options);
std::vector<std::string> presetNames();

struct SimResult {
  std::size_t rgb_frames = 0, depth_frames = 0, groundtruth_poses = 0;
  int billboards = 0;
  double mean_coverage = 0, max_coverage = 0;  // share of the image covered by people
  double seconds_taken = 0;
  std::vector<std::string> notes;  // e.g. why no billboards were used
};

using ProgressCallback = std::function<void(std::size_t done, std::size_t total)>;

// Renders the sequence into `out` (created; existing files of the same names are replaced). Deterministic: the
// same options give byte-identical files. Throws std::invalid_argument / InputError for bad options or inputs.
SimResult renderSequence(const SimOptions& options, const std::filesystem::path& out,
                         const ProgressCallback& progress = {});

}  // namespace ilslam::sim
