#pragma once
// Every setting of the ilslam system, as plain values: SystemSettings and its parts (ORB extraction, tracking,
// local mapping, loop closing, dynamic removal, the detector, the feature-aware score and lines). Files load and save
// them through SystemSettings::load / toYaml; docs/configuration.md lists every key with its default and range.
#include <cstddef>
#include <filesystem>
#include <set>
#include <string>

#include "ilslam/camera.hpp"

namespace ilslam {

struct OrbSettings {
  int features = 1000;
  double scale_factor = 1.2;
  int levels = 8;
  int fast_threshold = 20;
  int fast_min_threshold = 7;
};

struct LineSettings {
  double min_length_px = 40.0;  // shorter segments are dropped (full-resolution pixels)
  bool half_resolution = true;  // LSD on a half-size image (4-5x faster; see docs/lines.md)
  int max_lines = 120;          // longest first
  // 3D fit: a sample is an inlier within this relative distance of the line (times its depth).
  double fit_tolerance = 0.03;
  // Descriptor distance: weighted normalised differences of length, angle and response.
  double weight_length = 0.3, weight_angle = 0.4, weight_response = 0.3;
  double max_angle_diff_deg = 20.0;  // the angle term is normalised by this; beyond it no match
  double match_threshold = 0.45;
  double ratio = 0.85;      // best / second best
  double window_px = 15.0;  // search window around the predicted line
  // A keyframe is made for lines (too few map lines tracked, many new ones) only once Point-Line mode has lasted
  // this many frames: a short dip of the score below the threshold then leaves no extra keyframe behind.
  int keyframe_after_frames = 6;
};

enum class LineResidualKind { Endpoints, InfiniteLine };
const char* toString(LineResidualKind k);
LineResidualKind parseLineResidualKind(const std::string& s);  // "endpoints" | "line"

// How lines enter the optimisations.
struct LineOptimisation {
  LineResidualKind kind = LineResidualKind::InfiniteLine;
  double sigma_px = 2.0;  // image noise of an LSD line in full-resolution pixels (LSD runs at half resolution)
};

// How line features are used: never (points only), always (every frame: the continuous multi-feature methods,
// "O3L"), aware (IL-SLAM: only in frames whose score Q is below the threshold).
enum class LineUse { Never, Always, Aware };
const char* toString(LineUse u);
LineUse parseLineUse(const std::string& s);  // throws std::invalid_argument naming the accepted values

struct FeatureQualitySettings {
  static constexpr int kCells = 3;  // G = 3 x 3
  int sub_grid = 4;                 // sigma_i from a 4 x 4 sub-grid inside each cell
  // Calibrated with `ilslam calibrate-aware` (docs/lines.md gives the command that produced these).
  double c_base = 107.556;
  double threshold = 1.4919;
};

struct DynamicSettings {
  bool enabled = true;
  std::set<std::string> classes{"person"};  // COCO names treated as dynamic
  float min_score = 0.25f;
  bool use_masks = false;      // instance masks instead of boxes, when the detections carry them
  double box_margin_px = 0.0;  // grow boxes by this much (async detection uses older boxes)
  // A box is a rectangle, the object is not: with depth, box pixels clearly behind the object (deeper than the
  // median depth of the box's centre by more than box_depth_margin_m) are not part of the region, except within
  // box_depth_edge_px of the object's silhouette (0: whole boxes, as the paper).
  double box_depth_margin_m = 0.5;
  int box_depth_edge_px = 10;
  // A dynamic detection missed in later frames is kept this many frames, moved with the flow inside it and grown
  // by hold_grow_px per frame (detection_memory.hpp); 0: only the current frame's detections count.
  int hold_frames = 10;
  double hold_grow_px = 3.0;
  // When fewer keypoints than this survive the dynamic regions, features are extracted again with the regions
  // excluded, so that the whole budget goes to the static part of the image (0: never).
  int reextract_below = 500;
  bool epipolar = true;
  double epipolar_threshold_px = 1.0;  // DS-SLAM's threshold, as the paper
  // ... raised to this many robust standard deviations of the static points' own distances (0: fixed, as the
  // paper): blur and noise spread static points beyond 1 px on some cameras and scenes.
  double epipolar_noise_factor = 3.0;
  int min_flow_matches = 20;             // fewer static matches: no epipolar check for the frame
  double min_motion_px = 0.5;            // median flow below this: the camera barely moved
  double still_flow_threshold_px = 2.0;  // ... then points moving more than this are dynamic
  double homography_ratio = 0.9;   // H explains >= 90 % of F's inliers: rotation, plane, little parallax (0: F only)
  double max_removed_share = 0.5;  // a model that flags more than this share is not trusted
  // Step 2b, RGB-D only: keypoints lifted to 3D with the previous frame's depth, the camera motion between the
  // frames by PnP RANSAC on them, and those reprojecting farther than the threshold removed. Unlike the epipolar
  // distance it sees motion along the epipolar lines too (a person walking the way the camera moves).
  bool reprojection = true;
  double reprojection_threshold_px = 2.0;
  // A keypoint on a depth edge (its 3 x 3 depths differ by more than 5 %) is removed only when neither the nearer
  // nor the farther depth there explains its motion, and does not estimate the motion (false: nearer depth only).
  bool depth_edge_both_sides = true;
  // With a predicted motion (the last frame-to-frame motion of the camera): keypoints within prior_gate_px of it
  // refine it; taken when at least prior_min_share of the keypoints agree, else RANSAC on all (gate 0: no prior).
  double prior_gate_px = 8.0;
  double prior_min_share = 0.3;
  // Keypoints the reprojection check removed that lie together and move alike are one moving object the detector
  // missed: their box becomes a dynamic region of class "moving" (this frame, then held like a detection), so that
  // its slower parts and its lines go too. A group needs this many keypoints (0: no such regions).
  int moving_region_min_points = 8;
  // Keypoints the epipolar check removed join the groups too (their motion measured against the reprojection
  // check's camera motion): a person crossing the epipolar lines loses its corners to the epipolar check.
  bool moving_region_epipolar = true;
  // Only keypoints whose flow is well conditioned in both directions (flowConditioning at least this; 0: all)
  // are grouped: on an edge the flow slides along it, and a static edge then looks like a group moving alike.
  double moving_region_min_conditioning = 0.2;
  double moving_region_link_px = 60.0;  // keypoints closer than this, with similar motion, are linked
  double moving_region_margin_px = 8.0;
  // A held moving region is released when at most this share of its keypoints are off the camera's motion in a
  // later frame (0: never released, held for hold_frames).
  double region_release_share = 0.3;
};

struct LineEpipolarSettings {
  int min_samples = 3;  // samples beyond the threshold that make a line dynamic
  double max_line_angle_deg = 30.0;
};

struct TrackingSettings {
  int min_init_keypoints = 500;  // keypoints needed to start the map
  int min_init_depth_keypoints = 150;
  int max_frames_between_keyframes = 30;
  int min_local_map_inliers = 30;  // tracking succeeds with at least this many inliers (50 after relocalising)
  // Below that, shortly after good tracking, tracking is weak: the frame keeps its own pose with at least
  // weak_min_inliers inliers, else the motion model's, for at most weak_max_frames frames (1 s at 30 Hz) in a row.
  int weak_min_inliers = 12;
  int weak_max_frames = 30;
  // A blind frame (fewer keypoints than min_local_map_inliers: a person right in front of the lens, a covered or
  // black image) neither confirms nor contradicts the prediction: weak tracking goes on through blind frames for up
  // to weak_max_blind_frames in a row, without using up weak_max_frames.
  int weak_max_blind_frames = 90;
  // Keypoints without depth (a view through a window, a wall beyond the sensor's range) give no map points until
  // local mapping triangulates them, which a turn in place never does. While the last frame tracked fewer map points
  // than this, its keypoints without depth become temporary points at infinity: matched in the next frame they
  // measure its rotation (translation stays the map points' and the motion model's). 0: never.
  int far_points_below_inliers = 100;
  // A frame that far points hold in rotation needs fewer map points than min_local_map_inliers for its translation:
  // with at least weak_min_inliers inliers (map points and lines) and this many far points among them it
  // tracks well (makes keyframes, and so new map points, instead of using up weak tracking while the camera turns
  // towards a window). A weak frame with fewer map points keeps the rotation this many far points measure, at the
  // predicted position, and does not use up weak tracking. 0: far points never count.
  int good_with_far_inliers = 100;
  // A hand-held camera cannot leave its constant-velocity prediction (without a velocity yet: its last pose) by much
  // within one frame: a pose that does (by more than max_jump_m or max_jump_deg, times the square root of the frames
  // since the last measured pose) was pulled by points on something moving, e.g. a person filling the view whose
  // edges passed the checks. The frame is weak and keeps the prediction. 0: never.
  double max_jump_m = 0.05;
  double max_jump_deg = 3.0;
  // The poses that weak tracking predicts without a measurement of their own go on with the mean motion between
  // consecutive measured poses over this many frames, not the last one: facing a flat wall (turning and sliding
  // look alike) two poses can each be centimetres off, and their difference run the predictions away at metres per
  // second. The motion model's search, and the bound on jumps, use the last motion.
  int velocity_frames = 5;
  // While poses are predicted (weak tracking without a pose of its own), the motion model's velocity decays with this
  // time constant: over a long blind stretch the camera's motion is unknown, and a constant velocity carried on for
  // seconds runs far off (a hand-held camera turns and stops). 0: constant velocity.
  double predicted_velocity_decay_s = 1.0;
  // A frame this much later than the last tracked one (dropped frames, a covered camera, a kidnap) may show the camera
  // anywhere: no motion model, and relocalisation goes first, as in weak tracking. 0: never (the default, chosen on
  // the kidnap trials: 0.5 s fixed one trial and broke two, docs/slam.md "Kidnapped camera").
  double relocalise_after_gap_s = 0.0;
  double local_map_radius = 3.0;               // search radius factor for local map points (ORB-SLAM uses 3 for RGB-D)
  std::size_t relocalisation_candidates = 40;  // without a vocabulary: keyframes matched by brute force
  // With a vocabulary: besides the bag-of-words groups' best keyframes, this many keyframes with the best scores of
  // their own (a place seen by one sparse keyframe loses the group vote to look-alikes that many keyframes share).
  // 1: measured in docs/vocabulary.md (5 relocalised onto a look-alike that 1 never tried).
  int relocalisation_best_single = 1;
  int close_points_created = 100;  // at least this many depth points per new keyframe
  // Threaded mode: tracking waits after a new keyframe while more than this many wait for local mapping, so that
  // accuracy does not depend on the machine's speed (a slow machine would otherwise skip keyframes and BA).
  std::size_t max_queued_keyframes = 1;
  // Lost (weak tracking ran out and relocalisation failed): start a new map of the atlas from the current frame, at
  // the last known pose, and keep tracking; loop closing merges it into an older map when it recognises a place.
  bool new_map_on_loss = true;
  // ... and at once, without waiting for weak tracking to run out, after this many frames in a row that could start a
  // map yet neither track nor relocalise (0: only when lost)
  int new_map_after_unmapped_frames = 5;
  // Localisation only (a loaded map, System's load_map): tracking never makes keyframes, map points or new maps, and
  // asks local mapping for nothing; lost frames relocalise in the map.
  bool localization_only = false;
};

struct MappingSettings {
  std::size_t triangulation_neighbours = 10;
  // Points triangulated from keypoints without depth nearer than this (m) are not created: nearer than an RGB-D
  // sensor's range such a point is almost always a mismatch (docs/generalisation.md, "Triangulated points nearer
  // than the sensor's range").
  double min_triangulated_depth_m = 0.5;
  std::size_t ba_window = 20;
  double redundancy = 0.9;  // a keyframe whose points are 90 % seen by 3 other keyframes is culled
  // Threaded mode: finish every keyframe (fusion, local BA, keyframe culling) even when the next one is waiting,
  // instead of skipping those steps and aborting the BA as ORB-SLAM does: each keyframe is mapped as a
  // --deterministic run maps it (tracking waits through its back-pressure, tracking.max_queued_keyframes). Off: not
  // more accurate on the tuning split, and 19 % slower (docs/generalisation.md, "Threaded runs on the tuning split").
  bool complete_each_keyframe = false;
  LineSettings lines;  // matching of map lines into new keyframes
  LineOptimisation line_optimisation;
};

struct LoopSettings {
  bool enabled = true;     // needs a vocabulary; measured in docs/slam.md "Loop closing"
  int min_keyframes = 10;  // no loop before the map has this many keyframes, nor within this many of the last
  int consistency = 3;     // consecutive keyframes whose candidate groups must be covisibility-consistent
  double max_dynamic_fraction = 0.4;  // keyframes more dynamic than this (KeyFrame::dynamic_fraction) make no loops
  int min_bow_matches = 20;           // bag-of-words matches between the two keyframes before RANSAC
  int ransac_iterations = 300;
  double ransac_threshold = 0.01;   // 3D inlier distance per metre of depth (0.01: 1 cm at 1 m, 3 cm at 3 m)
  int min_inliers = 20;             // RANSAC inliers
  int min_projection_matches = 40;  // matches after guided matching by projection (ORB-SLAM's 40)
  // A loop within one map may move the current keyframe by at most max_drift_m + max_drift_share x the camera path
  // between the two keyframes: more is a look-alike place, not drift (0 share: no such check, as ORB-SLAM).
  double max_drift_m = 0.05;
  double max_drift_share = 0.05;
  bool global_ba = true;  // global BA (points only) after the pose graph
  // Map lines as global BA parameters too. Not the paper's method (lines never take part in global BA): the baseline
  // that measures what leaving them out saves (docs/slam.md). Uses line_optimisation, which System copies from lines.*.
  bool global_ba_lines = false;
  LineOptimisation line_optimisation;
  int essential_min_weight = 100;  // covisibility edges of the essential graph
  int pose_graph_iterations = 20;
};

struct DetectorSettings {
  std::filesystem::path model;   // YOLOv8 ONNX file; empty: no detector (detections may still come per frame)
  std::string backend = "auto";  // auto | onnxruntime | opencv
  int input_size = 0;            // 0: from the file name (_320 / _640)
  float confidence = 0.25f;
  float nms_iou = 0.45f;
  int threads = 1;
  // Asynchronous: never wait; use the latest finished detections (of an earlier frame), boxes grown by a margin.
  bool asynchronous = false;
  double async_margin_px = 20.0;
  // Each frame's detections are applied to the next frame (the paper's "previous detection results").
  bool previous_frame = false;
};

struct SystemSettings {
  PinholeCamera camera = tumCameraPreset("fr3");
  OrbSettings orb;
  TrackingSettings tracking;
  MappingSettings mapping;
  LoopSettings loop;                 // loop closing (needs the vocabulary); docs/slam.md "Loop closing"
  double virtual_baseline_m = 0.08;  // bf = fx * this (ORB-SLAM's TUM settings use bf = 40 at fx = 517)
  // The depth residual: disparity bf / z with sigma sqrt(disparity_sigma_px^2 + (depth_relative_error bf / z)^2)
  // (0: ORB-SLAM's u_right residual at the keypoint's sigma). Kinect v1 disparity noise is ~0.07 px at bf = 40;
  // 0.1 px and 0.5 % leave room for registration and calibration errors of real sensors. Measured in docs/slam.md.
  double disparity_sigma_px = 0.1;
  double depth_relative_error = 0.005;
  double depth_threshold_m = 3.0;  // points farther than this are not created from depth
  bool deterministic = false;      // local mapping inline after each frame: the same input gives the same output
  // Bag-of-words vocabulary (docs/vocabulary.md) for relocalisation; empty or missing: relocalisation matches
  // descriptors against tracking.relocalisation_candidates keyframes instead (with a warning). `ilslam run` defaults
  // to the shipped vocabulary/ilslam_orb_vocab.bin.
  std::filesystem::path vocabulary;
  // A map file (System::saveMap, docs/slam.md "Map files") to start from: the first frames relocalise in it, and
  // mapping goes on into it (tracking.localization_only: tracking only, the map stays as loaded). Needs the
  // vocabulary; a map made with another camera, pyramid or vocabulary is refused (InputError).
  std::filesystem::path load_map;
  DynamicSettings dynamic;  // removal of keypoints on moving objects (enabled = false: ORB-SLAM3-like)
  DetectorSettings detector;
  bool collect_removal_details = false;  // fill TrackOutput::raw_points / removal / lines (evaluation, pictures)
  int keyframe_image_step = 0;  // > 0: keyframes keep colour, depth and mask at 1/step size (MapSnapshot, dense export)
  // Feature-aware line assistance: the score Q decides per frame (aware), or lines never / always.
  LineUse line_use = LineUse::Aware;
  FeatureQualitySettings quality;
  LineSettings lines;
  LineOptimisation line_optimisation;
  LineEpipolarSettings line_epipolar;

  // Reads the `camera:` map (or ORB-SLAM keys) plus optional `orb:`, `tracking:`, `mapping:`, `rgbd:`, `dynamic:`,
  // `detector:` and `lines:` maps.
  static SystemSettings load(const std::filesystem::path& file);
  std::string toYaml() const;
};

}  // namespace ilslam
