// The one declaration of every user setting. Add a field to a settings struct: declare it here (or list it in
// fieldsNotUserSettable with the reason); tests/test_settings.cpp fails until you do, and docs/configuration.md is
// checked against the table generated from these lines.
#include <fmt/format.h>

#include "feature/line_extractor.hpp"
#include "settings/setting_kinds.hpp"

namespace ilslam::settings {
namespace {

std::vector<Setting> declare() {
  constexpr long long kMany = 100000;  // upper bound of counts that only a typo would exceed
  std::vector<Setting> t = {
      // camera: PinholeCamera. The intrinsics are required in our layout (the ORB-SLAM layout has its own keys).
      text("camera", "name", ILSLAM_FIELD(camera.name), "text", "camera name, shown in logs and stats"),
      integer("camera", "width", ILSLAM_FIELD(camera.width), 1, 65535, "px", "image width"),
      integer("camera", "height", ILSLAM_FIELD(camera.height), 1, 65535, "px", "image height"),
      real("camera", "fx", ILSLAM_FIELD(camera.fx), aboveZero(1e5), "px", "focal length in x"),
      real("camera", "fy", ILSLAM_FIELD(camera.fy), aboveZero(1e5), "px", "focal length in y"),
      real("camera", "cx", ILSLAM_FIELD(camera.cx), closed(-1e5, 1e5), "px", "principal point x"),
      real("camera", "cy", ILSLAM_FIELD(camera.cy), closed(-1e5, 1e5), "px", "principal point y"),
      real("camera", "k1", ILSLAM_FIELD(camera.distortion[0]), closed(-100, 100), "", "radial distortion k1 (OpenCV)"),
      real("camera", "k2", ILSLAM_FIELD(camera.distortion[1]), closed(-100, 100), "", "radial distortion k2"),
      real("camera", "p1", ILSLAM_FIELD(camera.distortion[2]), closed(-100, 100), "", "tangential distortion p1"),
      real("camera", "p2", ILSLAM_FIELD(camera.distortion[3]), closed(-100, 100), "", "tangential distortion p2"),
      real("camera", "k3", ILSLAM_FIELD(camera.distortion[4]), closed(-100, 100), "", "radial distortion k3"),
      real("camera", "depth_factor", ILSLAM_FIELD(camera.depth_factor), aboveZero(1e6), "1/m",
           "depth PNG value per metre (TUM: 5000)"),
      boolean("camera", "rgb_order", ILSLAM_FIELD(camera.rgb_order),
              "colour frames arrive in RGB order and are swapped to BGR on input (ORB-SLAM's Camera.RGB: 1)"),
      // orb: OrbSettings
      integer("orb", "features", ILSLAM_FIELD(orb.features), 100, kMany, "", "ORB features per frame"),
      real("orb", "scale_factor", ILSLAM_FIELD(orb.scale_factor), {1, 4, true, false}, "",
           "scale between pyramid levels"),
      integer("orb", "levels", ILSLAM_FIELD(orb.levels), 1, 20, "", "pyramid levels"),
      integer("orb", "fast_threshold", ILSLAM_FIELD(orb.fast_threshold), 1, 255, "grey levels", "FAST threshold"),
      integer("orb", "fast_min_threshold", ILSLAM_FIELD(orb.fast_min_threshold), 1, 255, "grey levels",
              "FAST threshold where a cell has no corner at the first one"),
      // tracking: TrackingSettings
      integer("tracking", "min_init_keypoints", ILSLAM_FIELD(tracking.min_init_keypoints), 1, kMany, "",
              "keypoints a frame needs to start the map"),
      integer("tracking", "min_init_depth_keypoints", ILSLAM_FIELD(tracking.min_init_depth_keypoints), 1, kMany, "",
              "of them with valid depth"),
      integer("tracking", "max_frames_between_keyframes", ILSLAM_FIELD(tracking.max_frames_between_keyframes), 1, kMany,
              "frames", "a keyframe at least this often (when tracking has lost enough points)"),
      integer("tracking", "min_local_map_inliers", ILSLAM_FIELD(tracking.min_local_map_inliers), 1, kMany, "",
              "inliers for tracking to count as successful (50 right after relocalising)"),
      real("tracking", "local_map_radius", ILSLAM_FIELD(tracking.local_map_radius), aboveZero(100), "",
           "search radius factor for local map points (times the level's scale)"),
      integer("tracking", "relocalisation_candidates", ILSLAM_FIELD(tracking.relocalisation_candidates), 1, 10000, "",
              "keyframes tried when relocalising without a vocabulary (brute force)"),
      integer("tracking", "relocalisation_best_single", ILSLAM_FIELD(tracking.relocalisation_best_single), 0, 1000,
              "keyframes", "relocalisation also tries this many keyframes with the best bag-of-words scores alone"),
      integer("tracking", "close_points_created", ILSLAM_FIELD(tracking.close_points_created), 0, kMany, "",
              "a new keyframe makes at least this many depth points (nearest first)"),
      integer("tracking", "max_queued_keyframes", ILSLAM_FIELD(tracking.max_queued_keyframes), 0, 1000, "keyframes",
              "threaded mapping: tracking waits after a keyframe while more than this many wait for local mapping"),
      integer("tracking", "weak_min_inliers", ILSLAM_FIELD(tracking.weak_min_inliers), 1, kMany, "",
              "weak tracking keeps the frame's own pose with at least this many inliers, else the motion model's"),
      integer("tracking", "weak_max_frames", ILSLAM_FIELD(tracking.weak_max_frames), 0, kMany, "frames",
              "weak tracking lasts at most this many frames in a row, then tracking is lost (0: no weak state)"),
      integer(
          "tracking", "weak_max_blind_frames", ILSLAM_FIELD(tracking.weak_max_blind_frames), 0, kMany, "frames",
          "... and goes on through up to this many blind frames (fewer keypoints than min_local_map_inliers) besides"),
      integer("tracking", "far_points_below_inliers", ILSLAM_FIELD(tracking.far_points_below_inliers), 0, kMany, "",
              "while the last frame tracked fewer map points, its keypoints without depth are matched as points at "
              "infinity (rotation only; 0: never)"),
      integer("tracking", "good_with_far_inliers", ILSLAM_FIELD(tracking.good_with_far_inliers), 0, kMany, "",
              "a frame with weak_min_inliers map points and this many far points among its inliers tracks well; "
              "with fewer map points it keeps the far points' rotation, weak (0: far points never count)"),
      integer("tracking", "velocity_frames", ILSLAM_FIELD(tracking.velocity_frames), 1, 30, "frames",
              "poses predicted by weak tracking go on with the mean motion between consecutive measured poses over "
              "this many frames (1: the last motion)"),
      real("tracking", "max_jump_m", ILSLAM_FIELD(tracking.max_jump_m), closed(0, 100), "m",
           "a pose further than this (times the square root of the frames since a measured one) from the motion "
           "model's prediction (without a velocity: the last pose) is not taken: the frame is weak (0: never)"),
      real("tracking", "max_jump_deg", ILSLAM_FIELD(tracking.max_jump_deg), closed(0, 180), "deg",
           "... or turned further than this from it"),
      real("tracking", "predicted_velocity_decay_s", ILSLAM_FIELD(tracking.predicted_velocity_decay_s), closed(0, 3600),
           "s", "while poses are predicted, the motion model's velocity decays with this time constant (0: constant)"),
      real("tracking", "relocalise_after_gap_s", ILSLAM_FIELD(tracking.relocalise_after_gap_s), closed(0, 3600), "s",
           "a frame this much later than the last tracked one relocalises first, without the motion model (0: never)"),
      boolean("tracking", "new_map_on_loss", ILSLAM_FIELD(tracking.new_map_on_loss),
              "lost and not relocalised: start a new map of the atlas at the last pose (loop closing merges it)"),
      integer("tracking", "new_map_after_unmapped_frames", ILSLAM_FIELD(tracking.new_map_after_unmapped_frames), 0,
              kMany, "frames",
              "a new map also after this many frames in a row that could start one but neither track nor relocalise"),
      boolean("tracking", "localization_only", ILSLAM_FIELD(tracking.localization_only),
              "track against the loaded map (load_map) without changing it: no keyframes, points or new maps "
              "(--localization-only)"),
      // mapping: MappingSettings
      integer("mapping", "ba_window", ILSLAM_FIELD(mapping.ba_window), 1, 1000, "keyframes",
              "covisible keyframes optimised in local BA"),
      integer("mapping", "triangulation_neighbours", ILSLAM_FIELD(mapping.triangulation_neighbours), 1, 1000,
              "keyframes", "neighbours used to triangulate new points"),
      real("mapping", "min_triangulated_depth_m", ILSLAM_FIELD(mapping.min_triangulated_depth_m), closed(0, 100), "m",
           "points triangulated from keypoints without depth nearer than this are not made (mismatches; 0: any)"),
      real("mapping", "redundancy", ILSLAM_FIELD(mapping.redundancy), aboveZero(1), "",
           "a keyframe whose points are this share seen by 3 others is culled"),
      boolean("mapping", "complete_each_keyframe", ILSLAM_FIELD(mapping.complete_each_keyframe),
              "threaded: fuse, local BA and cull for every keyframe even when the next one waits (no skipping, no "
              "abort)"),
      // loop: LoopSettings (docs/slam.md "Loop closing")
      boolean("loop", "enabled", ILSLAM_FIELD(loop.enabled),
              "loop closing: detection by bag of words, SE(3) verification, pose graph, global BA (needs the "
              "vocabulary)"),
      integer("loop", "min_keyframes", ILSLAM_FIELD(loop.min_keyframes), 1, kMany, "keyframes",
              "no loop before the map has this many keyframes, nor within this many keyframes of the last loop"),
      integer("loop", "consistency", ILSLAM_FIELD(loop.consistency), 0, 100, "keyframes",
              "a candidate must be covisibility-consistent over this many consecutive keyframes (ORB-SLAM2: 3)"),
      real("loop", "max_dynamic_fraction", ILSLAM_FIELD(loop.max_dynamic_fraction), closed(0, 1), "",
           "keyframes with more of the frame dynamic (removed keypoints or mask area) make no loop"),
      integer("loop", "min_bow_matches", ILSLAM_FIELD(loop.min_bow_matches), 3, kMany, "",
              "bag-of-words matches between the two keyframes before RANSAC"),
      integer("loop", "ransac_iterations", ILSLAM_FIELD(loop.ransac_iterations), 1, kMany, "",
              "SE(3) RANSAC iterations (3-point Umeyama fits)"),
      real("loop", "ransac_threshold", ILSLAM_FIELD(loop.ransac_threshold), aboveZero(1), "m per m of depth",
           "3D inlier distance, times the point's depth (at least 0.5 m)"),
      integer("loop", "min_inliers", ILSLAM_FIELD(loop.min_inliers), 3, kMany, "", "SE(3) RANSAC inliers"),
      integer("loop", "min_projection_matches", ILSLAM_FIELD(loop.min_projection_matches), 3, kMany, "",
              "inlier matches after guided matching by projection and refinement"),
      real("loop", "max_drift_m", ILSLAM_FIELD(loop.max_drift_m), closed(0, 100), "m",
           "a loop in one map moves the current keyframe by at most this plus max_drift_share x the path between"),
      real("loop", "max_drift_share", ILSLAM_FIELD(loop.max_drift_share), closed(0, 10), "",
           "drift allowed per metre of camera path between the loop's keyframes (0: no such check)"),
      boolean("loop", "global_ba", ILSLAM_FIELD(loop.global_ba),
              "global bundle adjustment (points only) on its own thread after each loop"),
      boolean("loop", "global_ba_lines", ILSLAM_FIELD(loop.global_ba_lines),
              "map lines as global BA parameters too: not the paper's method, the baseline that measures what "
              "leaving them out saves"),
      integer("loop", "essential_min_weight", ILSLAM_FIELD(loop.essential_min_weight), 1, kMany, "points",
              "covisibility edges of the essential graph share at least this many points"),
      integer("loop", "pose_graph_iterations", ILSLAM_FIELD(loop.pose_graph_iterations), 1, 1000, "",
              "Levenberg-Marquardt iterations of the pose graph"),
      // rgbd: SystemSettings
      real("rgbd", "virtual_baseline_m", ILSLAM_FIELD(virtual_baseline_m), aboveZero(10), "m",
           "bf = fx x this: depth as a virtual right-image coordinate and a disparity bf / z"),
      real("rgbd", "disparity_sigma_px", ILSLAM_FIELD(disparity_sigma_px), closed(0, 100), "px",
           "sigma of the disparity residual, with depth_relative_error (0 and 0: ORB-SLAM's u_right residual)"),
      real("rgbd", "depth_relative_error", ILSLAM_FIELD(depth_relative_error), closed(0, 1), "",
           "relative depth error in the disparity sigma sqrt(s^2 + (e bf / z)^2)"),
      real("rgbd", "depth_threshold_m", ILSLAM_FIELD(depth_threshold_m), aboveZero(1000), "m",
           "points are created from depth up to this distance"),
      // dynamic: DynamicSettings
      boolean("dynamic", "enabled", ILSLAM_FIELD(dynamic.enabled), "dynamic-object removal (false: ORB-SLAM3-like)"),
      classList("dynamic", "classes", ILSLAM_FIELD(dynamic.classes), "the COCO classes that move"),
      real("dynamic", "min_score", ILSLAM_FIELD(dynamic.min_score), closed(0, 1), "",
           "detections used from this score"),
      boolean("dynamic", "use_masks", ILSLAM_FIELD(dynamic.use_masks), "instance masks instead of boxes"),
      real("dynamic", "box_margin_px", ILSLAM_FIELD(dynamic.box_margin_px), closed(0, 1000), "px",
           "boxes grown by this much (asynchronous detection adds detector.async_margin_px)"),
      real("dynamic", "box_depth_margin_m", ILSLAM_FIELD(dynamic.box_depth_margin_m), closed(0, 100), "m",
           "box pixels deeper than the object by more than this are static (0: whole boxes, as the paper)"),
      integer("dynamic", "box_depth_edge_px", ILSLAM_FIELD(dynamic.box_depth_edge_px), 0, 1000, "px",
              "... except this close to the object's silhouette"),
      integer("dynamic", "hold_frames", ILSLAM_FIELD(dynamic.hold_frames), 0, 10000, "frames",
              "a missed detection is kept this many frames, moved with the flow"),
      real("dynamic", "hold_grow_px", ILSLAM_FIELD(dynamic.hold_grow_px), closed(0, 1000), "px",
           "a held detection grows this much per frame"),
      integer("dynamic", "reextract_below", ILSLAM_FIELD(dynamic.reextract_below), 0, kMany, "",
              "fewer keypoints outside the regions: extract again with the regions excluded (0: never)"),
      boolean("dynamic", "epipolar", ILSLAM_FIELD(dynamic.epipolar), "the epipolar check (step 2)"),
      real("dynamic", "epipolar_threshold_px", ILSLAM_FIELD(dynamic.epipolar_threshold_px), aboveZero(100), "px",
           "distance to the epipolar line beyond which a keypoint is dynamic"),
      real("dynamic", "epipolar_noise_factor", ILSLAM_FIELD(dynamic.epipolar_noise_factor), closed(0, 100), "",
           "the epipolar threshold is at least this many robust sigmas of the static points' distances (0: fixed)"),
      integer("dynamic", "min_flow_matches", ILSLAM_FIELD(dynamic.min_flow_matches), 8, kMany, "",
              "fewer static flow matches: no geometric check for the frame"),
      real("dynamic", "min_motion_px", ILSLAM_FIELD(dynamic.min_motion_px), closed(0, 1000), "px",
           "median flow below this: the camera barely moved (flow threshold instead of F)"),
      real("dynamic", "still_flow_threshold_px", ILSLAM_FIELD(dynamic.still_flow_threshold_px), aboveZero(1000), "px",
           "... then points (and line samples) moving more than this are dynamic"),
      real("dynamic", "homography_ratio", ILSLAM_FIELD(dynamic.homography_ratio), closed(0, 1), "",
           "a homography explaining this share of F's inliers: its transfer instead of F (rotation, plane; 0: F only)"),
      real("dynamic", "max_removed_share", ILSLAM_FIELD(dynamic.max_removed_share), aboveZero(1), "",
           "a model flagging more than this share of keypoints is not trusted"),
      boolean("dynamic", "reprojection", ILSLAM_FIELD(dynamic.reprojection),
              "the RGB-D reprojection check (step 2b, camera motion by PnP)"),
      real("dynamic", "reprojection_threshold_px", ILSLAM_FIELD(dynamic.reprojection_threshold_px), aboveZero(100),
           "px", "reprojection error beyond which a keypoint is dynamic"),
      boolean("dynamic", "depth_edge_both_sides", ILSLAM_FIELD(dynamic.depth_edge_both_sides),
              "a keypoint on a depth edge is removed only when neither depth there explains its motion"),
      real("dynamic", "prior_gate_px", ILSLAM_FIELD(dynamic.prior_gate_px), closed(0, 1000), "px",
           "keypoints within this gate of the last camera motion refine it (0: RANSAC only)"),
      real("dynamic", "prior_min_share", ILSLAM_FIELD(dynamic.prior_min_share), closed(0, 1), "",
           "the prior is taken when this share of keypoints agrees with it"),
      integer("dynamic", "moving_region_min_points", ILSLAM_FIELD(dynamic.moving_region_min_points), 0, kMany, "",
              "removed keypoints lying together and moving alike make a held region of class moving (0: none)"),
      boolean("dynamic", "moving_region_epipolar", ILSLAM_FIELD(dynamic.moving_region_epipolar),
              "keypoints the epipolar check removed join those groups"),
      real("dynamic", "moving_region_min_conditioning", ILSLAM_FIELD(dynamic.moving_region_min_conditioning),
           closed(0, 1), "", "only keypoints with flow this well conditioned are grouped (0: all)"),
      real("dynamic", "moving_region_link_px", ILSLAM_FIELD(dynamic.moving_region_link_px), aboveZero(10000), "px",
           "keypoints closer than this, moving alike, are linked into a group"),
      real("dynamic", "moving_region_margin_px", ILSLAM_FIELD(dynamic.moving_region_margin_px), closed(0, 1000), "px",
           "a group's box grown by this"),
      real("dynamic", "region_release_share", ILSLAM_FIELD(dynamic.region_release_share), closed(0, 1), "",
           "a held moving region is released when at most this share of its keypoints are off the camera motion"),
      // detector: DetectorSettings
      text("detector", "model", ILSLAM_FIELD(detector.model), "path", "YOLOv8 ONNX file (empty: no detector)"),
      choice(
          "detector", "backend", ILSLAM_FIELD(detector.backend), {"auto", "onnxruntime", "opencv"},
          [](const std::string& w) { return w; }, [](const std::string& v) { return v; },
          "inference backend (auto: ONNX Runtime when built, else OpenCV DNN)"),
      integer(
          "detector", "input_size", ILSLAM_FIELD(detector.input_size), 0, 4096, "px",
          "network input size (0: from the file name, _320 / _640)",
          [](long long v) { return v == 0 || (v >= 32 && v % 32 == 0); }, "0 or a multiple of 32 up to 4096"),
      real("detector", "confidence", ILSLAM_FIELD(detector.confidence), closed(0, 1), "", "minimum class score"),
      real("detector", "nms_iou", ILSLAM_FIELD(detector.nms_iou), closed(0, 1), "", "non-maximum suppression IoU"),
      integer("detector", "threads", ILSLAM_FIELD(detector.threads), 1, 256, "", "inference threads (ONNX Runtime)"),
      boolean("detector", "asynchronous", ILSLAM_FIELD(detector.asynchronous),
              "never wait for the detector: use the latest finished detections"),
      real("detector", "async_margin_px", ILSLAM_FIELD(detector.async_margin_px), closed(0, 1000), "px",
           "asynchronous: older boxes grown by this"),
      boolean("detector", "previous_frame", ILSLAM_FIELD(detector.previous_frame),
              "each frame is cleaned with the previous frame's detections (the paper's scheme; deterministic)"),
      // lines: the feature-aware switch (LineUse, FeatureQualitySettings), LineSettings, LineOptimisation and
      // LineEpipolarSettings
      choice(
          "lines", "use", ILSLAM_FIELD(line_use), {"never", "always", "aware"}, parseLineUse,
          [](LineUse u) { return toString(u); }, "lines never, in every frame, or where Q < threshold"),
      real("lines", "c_base", ILSLAM_FIELD(quality.c_base), aboveZero(1e6), "keypoints",
           "Eq. 1's base count per cell (from calibrate-aware)"),
      real("lines", "threshold", ILSLAM_FIELD(quality.threshold), closed(0, 1000), "",
           "Eq. 2's threshold on Q (from calibrate-aware)"),
      integer("lines", "sub_grid", ILSLAM_FIELD(quality.sub_grid), 1, 64, "",
              "sigma_i over this many x this many bins of a cell"),
      real("lines", "min_length_px", ILSLAM_FIELD(lines.min_length_px), closed(0, 10000), "px",
           "shorter LSD segments are dropped"),
      integer("lines", "max_lines", ILSLAM_FIELD(lines.max_lines), 0, kMany, "", "segments kept, longest first"),
      boolean("lines", "half_resolution", ILSLAM_FIELD(lines.half_resolution), "LSD on a half-size image"),
      real("lines", "fit_tolerance", ILSLAM_FIELD(lines.fit_tolerance), aboveZero(1), "",
           "3D line fit: a sample is an inlier within this distance times its depth"),
      real("lines", "weight_length", ILSLAM_FIELD(lines.weight_length), closed(0, 100), "",
           "line descriptor distance: weight of the length term"),
      real("lines", "weight_angle", ILSLAM_FIELD(lines.weight_angle), closed(0, 100), "", "... of the angle term"),
      real("lines", "weight_response", ILSLAM_FIELD(lines.weight_response), closed(0, 100), "",
           "... of the response term"),
      real("lines", "max_angle_diff_deg", ILSLAM_FIELD(lines.max_angle_diff_deg), aboveZero(180), "deg",
           "the angle term is normalised by this; beyond it no match"),
      real("lines", "match_threshold", ILSLAM_FIELD(lines.match_threshold), aboveZero(100), "",
           "line match acceptance (descriptor distance)"),
      real("lines", "ratio", ILSLAM_FIELD(lines.ratio), aboveZero(1), "", "best / second best ratio test"),
      real("lines", "window_px", ILSLAM_FIELD(lines.window_px), aboveZero(1000), "px",
           "search window around the predicted line"),
      integer("lines", "keyframe_after_frames", ILSLAM_FIELD(lines.keyframe_after_frames), 0, kMany, "frames",
              "a frame short of map lines asks for a keyframe once Point-Line mode lasted this long"),
      choice(
          "lines", "residual", ILSLAM_FIELD(line_optimisation.kind), {"line", "endpoints"}, parseLineResidualKind,
          [](LineResidualKind k) { return toString(k); },
          "endpoints to the observed infinite line, or endpoint to endpoint (the paper's form)"),
      real("lines", "sigma_px", ILSLAM_FIELD(line_optimisation.sigma_px), aboveZero(100), "px",
           "image noise of a line in the optimisations"),
      integer("lines", "epipolar_min_samples", ILSLAM_FIELD(line_epipolar.min_samples), 1, LineFeature::kSamples, "",
              "samples (of 5) beyond the threshold, or in a region, that make a line dynamic"),
      real("lines", "epipolar_max_line_angle_deg", ILSLAM_FIELD(line_epipolar.max_line_angle_deg), closed(0, 90), "deg",
           "lines closer than this to their epipolar lines are judged by flow instead"),
      // top level
      boolean("", "deterministic", ILSLAM_FIELD(deterministic),
              "local mapping inline after each frame: the same input gives the same output (--deterministic)"),
      text("", "vocabulary", ILSLAM_FIELD(vocabulary), "path",
           "bag-of-words vocabulary for relocalisation (docs/vocabulary.md; empty or missing: brute-force matching)"),
      text("", "load_map", ILSLAM_FIELD(load_map), "path",
           "a map file to start from (ilslam run --load-map; docs/slam.md \"Map files\"); empty: a new map"),
  };
  for (const char* k : {"fx", "fy", "cx", "cy"})
    for (auto& s : t)
      if (s.info.section == "camera" && s.info.key == k) s.info.required = true;
  for (auto& s : t) {
    if (s.info.required) s.info.default_text = "required";
    if (s.info.name() == "camera.name") s.info.default_text = "the file's name";
  }
  return t;
}

}  // namespace

const std::vector<Setting>& table() {
  static const std::vector<Setting> t = declare();
  return t;
}

const Setting* findSetting(const std::string& section, const std::string& key) {
  for (const auto& s : table())
    if (s.info.section == section && s.info.key == key) return &s;
  return nullptr;
}

}  // namespace ilslam::settings

namespace ilslam {

const std::vector<SettingInfo>& settingsTable() {
  static const std::vector<SettingInfo> infos = [] {
    std::vector<SettingInfo> v;
    for (const auto& s : settings::table()) v.push_back(s.info);
    return v;
  }();
  return infos;
}

const std::vector<FixedField>& fieldsNotUserSettable() {
  static const std::vector<FixedField> fixed = {
      {"collect_removal_details",
       "set by `ilslam run` when it needs the per-keypoint details (--save-frames, a masks/ folder); an output "
       "switch, not a behaviour"},
      {"keyframe_image_step",
       "set by `ilslam run --export-dense` (keyframes keep small images only when an export needs them); an output "
       "switch, not a behaviour"},
      {"mapping.lines", "System copies lines.* into it, so that mapping and tracking match lines alike"},
      {"mapping.line_optimisation", "System copies lines.residual and lines.sigma_px into it"},
      {"loop.line_optimisation", "System copies lines.residual and lines.sigma_px into it"},
  };
  return fixed;
}

}  // namespace ilslam
