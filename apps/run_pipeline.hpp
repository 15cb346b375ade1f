#pragma once
// Running the SLAM system over a TUM-layout sequence folder and writing the results: shared by `ilslam run`,
// `ilslam demo` and the benchmarks.
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "eval/ate.hpp"
#include "eval/kidnap_recovery.hpp"
#include "eval/place_match_error.hpp"
#include "eval/rpe.hpp"
#include "ilslam/system.hpp"

namespace ilslam::cli {

struct RunOptions {
  std::filesystem::path dataset;
  std::filesystem::path associations;  // optional
  std::filesystem::path out;           // results folder (created); empty: write nothing
  std::string camera = "auto";         // auto | fr1 | fr2 | fr3 | bonn
  std::filesystem::path settings;      // YAML; overrides camera
  std::string preset = "default";      // a method preset (settings/method_presets.hpp), applied over the settings
  bool deterministic = false;
  std::size_t max_frames = 0;  // 0: all
  // Frames not given to the system (seconds since the first frame): the camera is "kidnapped" and reappears
  // elsewhere (docs/slam.md). Without: the gaps the sim cut, from the dataset's meta.json, are evaluated.
  std::vector<FrameGap> kidnaps;
  bool progress = true;
  // Dynamic removal: --no-dynamic turns it off; detections from a file, else the detector model (from --model,
  // the settings, or the shared models folder).
  bool no_dynamic = false;
  std::filesystem::path detections;
  std::filesystem::path model;
  std::string backend;  // empty: settings / auto
  bool asynchronous = false, segmentation = false, no_epipolar = false;
  bool no_loop = false, loop = false;  // loop closing off / on whatever the settings say
  bool no_vocabulary = false;          // no bag of words: brute-force relocalisation, no loop closing
  std::string lines;                   // never | always | aware; empty: the settings' (default aware)
  std::size_t save_frames = 0;         // every N-th frame drawn into OUT/frames/ (0: none)
  // The map as PLY (OUT/map.ply is always written), a dense cloud from the keyframes, every frame's dynamic mask.
  std::filesystem::path export_map, export_dense;
  double dense_voxel_m = 0.01;
  bool save_masks = false;  // OUT/masks/NAME.png, named like the rgb image
  // Map files (docs/slam.md "Map files"): written after the run (an interrupted one too); a map to start from, and
  // tracking only against it (needs load_map).
  std::filesystem::path save_map, load_map;
  bool localization_only = false;
  // Polled before each frame: true stops the run there (threads joined, results written, marked partial).
  std::function<bool()> stop_requested;
};

struct Timing {
  double median = 0, mean = 0;
};

// Removal of keypoints on people, against the sim's masks (recall and false removals per step).
struct RemovalQuality {
  std::size_t keypoints = 0, dynamic = 0, dynamic_removed = 0;
  std::size_t removed_step1 = 0, removed_step1_static = 0, removed_step2 = 0, removed_step2_static = 0;
};

// Removal of lines against the sim's masks: a line is on a person when 3 of its 5 samples are.
struct LineRemovalQuality {
  std::size_t lines = 0, dynamic = 0, dynamic_removed = 0, removed_epipolar = 0, removed_epipolar_static = 0;
};

struct FrameModeRecord {
  double timestamp = 0;
  FeatureQuality quality;
  FeatureMode mode = FeatureMode::Point;
};

struct RunSummary {
  bool partial = false;  // stopped by RunOptions::stop_requested before the last frame
  SystemStats stats;
  std::size_t skipped_frames = 0;
  std::size_t frames_cut = 0;        // left out by RunOptions::kidnaps
  std::vector<GapRecovery> kidnaps;  // per gap (RunOptions::kidnaps or the sim's), how tracking came back
  // With ground truth: per loop closed and per merge (stats.loop.loops / merges), how wrong its measured relative
  // pose was.
  std::vector<std::optional<PlaceMatchError>> loop_errors, merge_errors;
  Timing extraction, tracking, extraction_tracking, frame;
  double wall_s = 0, sequence_s = 0, peak_memory_mb = 0;
  Timing detector;
  double mean_removed_step1 = 0, mean_removed_step2 = 0, mean_removed_step2b = 0;  // regions, epipolar, reprojection
  std::size_t moving_regions_released = 0;  // held moving regions found static later (DynamicSettings)
  std::map<std::string, std::size_t> epipolar_outcomes;
  std::optional<RemovalQuality> removal;
  std::string detector_source;  // "none", "file", "onnxruntime", "opencv"
  std::optional<AteResult> ate;
  std::optional<MapFileInfo> map_loaded, map_saved;  // RunOptions::load_map / save_map
  // With several maps in the atlas: ATE over the frames of the map with the most frames (as ORB-SLAM3's evaluations
  // report it), beside `ate` over every frame with a pose.
  std::optional<AteResult> ate_longest_map;
  int longest_map = 0;
  std::size_t longest_map_frames = 0;
  std::optional<RpeResult> rpe;
  std::string camera_name;
  // Feature-aware lines.
  std::string line_use;
  std::vector<FrameModeRecord> modes;
  std::size_t point_line_frames = 0;
  double lines_ms_per_frame = 0;  // mean over all frames
  Timing lines_ms_point_line;     // over Point-Line frames
  double lines_per_pl_frame = 0, lines_3d_per_pl_frame = 0, line_inliers_per_pl_frame = 0;
  double lines_removed_regions_per_pl_frame = 0, lines_removed_epipolar_per_pl_frame = 0;
  std::optional<LineRemovalQuality> line_removal;
};

// The camera for a dataset: the settings file, an explicit preset, or (auto) the sim's meta.json, a TUM folder
// name (freiburg1/2/3) or a Bonn RGB-D Dynamic one (rgbd_bonn), else fr3 with a warning.
SystemSettings settingsFor(const RunOptions& o);
RunSummary runDataset(const RunOptions& o);
// One line per figure, for terminals.
void printSummary(const RunSummary& s);

}  // namespace ilslam::cli
