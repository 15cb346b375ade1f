#pragma once
// A whole synthetic RGB-D sequence in exact TUM layout: rgb/, depth/, rgb.txt, depth.txt, groundtruth.txt,
// associations.txt, plus masks/ (actor id per pixel), detections.txt (oracle boxes) and meta.json.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ilslam/camera.hpp"
#include "sim/actors.hpp"
#include "sim/camera_motion.hpp"
#include "sim/sensor.hpp"

namespace ilslam::sim {

// A stretch cut out of a sequence ("kidnapping" the camera): no rgb or depth frame in [start_s, start_s +
// duration_s), seconds since the first rgb frame. The camera keeps moving along its path during the gap, so the
// first frame after it shows the camera somewhere else (ground truth is written for the gap too).
struct Kidnap {
  double start_s = 0, duration_s = 0;
  double end_s() const { return start_s + duration_s; }
};

// "START:DURATION" or a comma-separated list of them ("22:6,34:7"), seconds. Throws std::invalid_argument naming
// the bad item: not two numbers, not finite, START <= 0, DURATION <= 0, or gaps that overlap or touch.
std::vector<Kidnap> parseKidnaps(const std::string& text);
// The checks of parseKidnaps on a list (sorted by start first), and that every gap ends before `seconds` (the
// sequence's length), so that frames follow it. Throws std::invalid_argument.
void validateKidnaps(std::vector<Kidnap>& kidnaps, double seconds);
std::string kidnapText(const Kidnap& k);  // "22:6"

struct SimOptions {
  std::string scene = "office";  // office | lowtex | lab | corridor | desk
  std::uint64_t scene_seed = 1;  // the room's textures and layout details
  ActorOptions actors;           // behaviour walking | sitting | none, kind, count
  // xyz | rpy | halfsphere | static | turn (facing each wall in turn, from Scene::turn_position) | tum:NAME (the
  // real TUM path NAME, e.g. tum:fr3_walking_xyz, from tum_reference, with its real clock where there is one)
  std::string motion = "xyz";
  std::string synthetic_motion = "xyz";  // what `--motion synthetic` gives, and tum:NAME when NAME is not found
  std::filesystem::path tum_reference;   // ../shared/tum_reference: real paths and clocks for tum:NAME, tum_clock
  std::string tum_clock;                 // take the real rgb/depth stamps of this fr3 recording (e.g. fr3_walking_rpy)
  std::filesystem::path trajectory;      // follow this TUM trajectory instead of the preset
  std::filesystem::path clock;           // take rgb/depth stamps from this associations file
  // Use the trajectory's poses as they are, in the scene's world frame (the "desk" scene is built in the frame of
  // the fr2/desk ground truth), instead of moving its first pose to the scene's start pose.
  bool trajectory_in_world = false;
  std::vector<Kidnap> kidnaps;  // gaps without frames (relocalisation tests), in seconds from the first frame
  double seconds = 30.0;
  std::uint64_t seed = 1;  // people, paths, jitter, noise
  PinholeCamera camera = tumCameraPreset("fr3");
  double rgb_rate_hz = 30.0;
  double clock_jitter_s = 0.0015;  // std of each stamp around the nominal 30 Hz grid
  double depth_offset_s = 0.004;   // depth stamps follow rgb stamps by this much (plus jitter)
  double frame_drop_prob = 0.005;  // each rgb or depth frame is missing with this probability
  double groundtruth_rate_hz = 100.0;
  double start_stamp = 1600000000.0;  // the first rgb stamp (TUM stamps are Unix time)
  JitterOptions jitter;
  DepthSensorOptions depth_sensor;
  RgbSensorOptions rgb_sensor;
  // Billboard people: photos and the segmentation model that cuts them out (not needed for articulated people).
  std::filesystem::path person_images;
  std::filesystem::path seg_model;
  int cutout_min_height = 200;       // smallest person (pixels) taken from a photo
  std::size_t cutout_max_count = 6;  // at most this many cut-outs
  // Photo textures (posters, window views, surface detail) from these folders; empty: PhotoLibrary::defaultDirs().
  bool photo_textures = false;
  std::vector<std::filesystem::path> texture_dirs;
  bool actor_blur = false;  // motion blur also follows the people's own motion
  int threads = 0;          // 0: all cores
};

// Named presets (walking_xyz, sitting_xyz, walking_rpy, ... and the harder ones of presets.cpp, e.g.
// walking_xyz_hard, close_walkers): sets scene, people and motion (and, for the harder ones, their effects and
// seconds). Throws std::invalid_argument listing the known names.
void applyPreset(const std::string& name, SimOptions& options);
std::vector<std::string> presetNames();
// Switches on every effect of the harder presets (photo people with bodies and variety, realistic walks, Kinect
// shadows / fattening / IR dropout, photo textures, people's motion blur); `on = false` switches them off.
void setHardEffects(SimOptions& options, bool on);

struct SimResult {
  std::size_t rgb_frames = 0, depth_frames = 0, groundtruth_poses = 0;
  int billboards = 0;
  double mean_coverage = 0, max_coverage = 0;  // share of the image covered by people
  double share_frames_over_60 = 0;             // share of rgb frames where people cover >= 60 % of the image
  double longest_over_60_s = 0;                // longest stretch of such frames (seconds, first to last stamp)
  double first_frame_coverage = 0;             // people's coverage of the first rgb frame
  double max_box_coverage = 0;                 // the union of the people's boxes, as a share of the image: the largest
  double longest_box_over_60_s = 0;            // and the longest stretch with boxes over 60 %
  std::size_t photos_used = 0;                 // photo textures in the scene's library
  struct Gap {                                 // what each kidnap cut out (meta.json "kidnaps" has the same)
    Kidnap kidnap;
    double last_stamp_before = 0, first_stamp_after = 0;  // rgb stamps either side of the gap
    std::size_t rgb_removed = 0, depth_removed = 0;
  };
  std::vector<Gap> gaps;
  double seconds_taken = 0;
  std::vector<std::string> notes;  // e.g. why no billboards were used
};

using ProgressCallback = std::function<void(std::size_t done, std::size_t total)>;

// Written to meta.json as "generator_version"; raised whenever the same options render different files, so that
// sequences rendered by an older generator (e.g. `ilslam bench`'s cache) are rendered again.
// 2: the harder presets' close stands at 0.55-0.75 m (were 0.36-0.52), walkers keep 0.55 m from the camera's
// true position.
// 3: close stands at 0.8-1.0 m and walkers keep 0.8 m (at 0.55 m the torso came below the depth sensor's range and
// filled the image).
constexpr int kGeneratorVersion = 3;

// Renders the sequence into `out` (created; existing files of the same names are replaced). Deterministic: the
// same options give byte-identical files. Throws std::invalid_argument / InputError for bad options or inputs.
SimResult renderSequence(const SimOptions& options, const std::filesystem::path& out,
                         const ProgressCallback& progress = {});

}  // namespace ilslam::sim
