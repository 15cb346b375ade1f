#include "run_results.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "io/atomic_file.hpp"
#include "io/trajectory_io.hpp"

namespace ilslam::cli {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

// Every result file goes through a temporary file and a rename: never seen half-written (e.g. after Ctrl-C).
void writeFile(const fs::path& p, const std::string& text) { writeFileAtomically(p, text); }

void writeModes(const fs::path& p, const std::vector<FrameModeRecord>& modes) {
  std::string text = "# ilslam feature-aware decision per frame: timestamp Q mode (point | point_line)\n";
  for (const auto& m : modes) text += fmt::format("{:.6f} {:.4f} {}\n", m.timestamp, m.quality.score, toString(m.mode));
  writeFile(p, text);
}

Json timingJson(const Timing& t) { return Json{{"median", t.median}, {"mean", t.mean}}; }

double share(std::size_t a, std::size_t b) { return b ? static_cast<double>(a) / b : 0.0; }

// stats.json "kidnaps": per gap, when tracking came back (seconds after the first frame past the gap; null: not).
Json kidnapsJson(const std::vector<GapRecovery>& gaps) {
  auto value = [](const std::optional<double>& v) { return v ? Json(*v) : Json(); };
  Json a = Json::array();
  for (const auto& g : gaps)
    a.push_back({{"start_s", g.gap.start_s},
                 {"duration_s", g.gap.duration_s},
                 {"first_stamp_after", value(g.first_stamp_after)},
                 {"relocalised_after_s", value(g.relocalised_after_s)},
                 {"relocalisation_error_m", value(g.relocalisation_error_m)},
                 {"new_map_after_s", value(g.new_map_after_s)}});
  return a;
}

// The stamps of each place match (current keyframe, matched keyframe).
Json matchStampsJson(const std::vector<PlaceMatch>& matches) {
  Json a = Json::array();
  for (const auto& m : matches) a.push_back({m.stamp, m.matched_stamp});
  return a;
}

// Per place match, its error against the ground truth (null without a true pose at either stamp), and how many
// were wrong (PlaceMatchError::wrong): "false_loops" / "wrong_merges". Empty without ground truth.
void addMatchErrors(Json& j, const char* errors_key, const char* wrong_key,
                    const std::vector<std::optional<PlaceMatchError>>& errors, bool judged) {
  if (!judged) return;
  Json a = Json::array();
  int wrong = 0;
  for (const auto& e : errors) {
    if (!e) {
      a.push_back(nullptr);
      continue;
    }
    a.push_back({{"translation_m", e->translation_m}, {"rotation_deg", e->rotation_deg}, {"wrong", e->wrong()}});
    wrong += e->wrong();
  }
  j[errors_key] = a;
  j[wrong_key] = wrong;
}

Json dynamicJson(const SystemSettings& settings, const RunSummary& s) {
  Json j{{"enabled", settings.dynamic.enabled},
         {"detector", s.detector_source},
         {"asynchronous", settings.detector.asynchronous},
         {"detector_ms", timingJson(s.detector)},
         {"removed_per_frame_regions", s.mean_removed_step1},
         {"moving_regions_released", s.moving_regions_released},
         {"removed_per_frame_epipolar", s.mean_removed_step2},
         {"removed_per_frame_reprojection", s.mean_removed_step2b},
         {"epipolar_outcomes", s.epipolar_outcomes},
         {"map_points_culled_dynamic", s.stats.dynamic_points_culled}};
  if (s.removal) {
    const auto& q = *s.removal;
    j["removal_quality"] = {
        {"keypoints", q.keypoints},
        {"dynamic_keypoints", q.dynamic},
        {"recall", share(q.dynamic_removed, q.dynamic)},
        {"false_removal_share_regions", share(q.removed_step1_static, q.removed_step1)},
        {"false_removal_share_epipolar", share(q.removed_step2_static, q.removed_step2)},
        {"static_removed_share", share(q.removed_step1_static + q.removed_step2_static, q.keypoints - q.dynamic)}};
  }
  return j;
}

Json linesJson(const SystemSettings& settings, const RunSummary& s) {
  const auto& st = s.stats;
  const double frames = std::max<std::size_t>(1, s.modes.size());
  Json j{{"use", s.line_use},
         {"c_base", settings.quality.c_base},
         {"threshold", settings.quality.threshold},
         {"point_line_frames", s.point_line_frames},
         {"point_line_share", s.point_line_frames / frames},
         {"time_ms_per_frame", s.lines_ms_per_frame},
         {"time_ms_point_line_frame", timingJson(s.lines_ms_point_line)},
         {"extracted_per_point_line_frame", s.lines_per_pl_frame},
         {"removed_regions_per_point_line_frame", s.lines_removed_regions_per_pl_frame},
         {"removed_epipolar_per_point_line_frame", s.lines_removed_epipolar_per_pl_frame},
         {"with_3d_per_point_line_frame", s.lines_3d_per_pl_frame},
         {"inliers_per_point_line_frame", s.line_inliers_per_pl_frame},
         {"map_lines", st.map_lines},
         {"lines_created", st.mapping.lines_created},
         {"lines_culled", st.mapping.lines_culled},
         {"line_matches_added_in_mapping", st.mapping.line_matches_added}};
  if (s.line_removal) {
    const auto& q = *s.line_removal;
    j["removal_quality"] = {{"lines", q.lines},
                            {"dynamic_lines", q.dynamic},
                            {"recall", share(q.dynamic_removed, q.dynamic)},
                            {"false_removal_share_epipolar", share(q.removed_epipolar_static, q.removed_epipolar)}};
  }
  return j;
}

Json mapFileJson(const SystemSettings& settings, const RunSummary& s) {
  auto entry = [](const MapFileInfo& m, const char* ms_key) {
    return Json{{"file", m.file.string()},  {"bytes", m.bytes},   {ms_key, m.ms},
                {"keyframes", m.keyframes}, {"points", m.points}, {"lines", m.lines}};
  };
  Json j{{"localization_only", settings.tracking.localization_only}};
  if (s.map_loaded) j["loaded"] = entry(*s.map_loaded, "load_ms");
  if (s.map_saved) j["saved"] = entry(*s.map_saved, "save_ms");
  return j;
}

Json ateJson(const AteResult& a) { return {{"pairs", a.stats.count}, {"rmse", a.stats.rmse}, {"std", a.stats.std}}; }

Json statsJson(const RunOptions& o, const SystemSettings& settings, const RunInputs& in, const RunSummary& s) {
  const auto& st = s.stats;
  Json j{{"dataset", o.dataset.string()},
         {"partial", s.partial},
         {"frames", st.frames},
         {"frames_tracked", st.frames_tracked},
         {"frames_weak", st.frames_weak},
         {"weak_events", st.weak_events},
         {"frames_skipped", s.skipped_frames},
         {"lost_events", st.lost_events},
         {"relocalisations", st.relocalisations},
         {"relocalisation_stamps", st.relocalisation_stamps},
         {"frames_cut", s.frames_cut},
         {"kidnaps", kidnapsJson(s.kidnaps)},
         {"keyframes", st.keyframes},
         {"map_points", st.map_points},
         {"time_ms",
          {{"extraction", timingJson(s.extraction)},
           {"tracking", timingJson(s.tracking)},
           {"extraction_plus_tracking", timingJson(s.extraction_tracking)},
           {"frame", timingJson(s.frame)}}},
         {"wall_s", s.wall_s},
         {"sequence_s", s.sequence_s},
         {"peak_memory_mb", s.peak_memory_mb},
         {"mapping",
          {{"keyframes_processed", st.mapping.keyframes_processed},
           {"points_created", st.mapping.points_created},
           {"points_culled", st.mapping.points_culled},
           {"points_fused", st.mapping.points_fused},
           {"keyframes_culled", st.mapping.keyframes_culled},
           {"local_ba_runs", st.mapping.ba_runs},
           {"local_ba_aborted", st.mapping.ba_aborted}}},
         {"loop",
          {{"enabled", settings.loop.enabled},
           {"candidates", st.loop.candidates},
           {"rejected", st.loop.rejected},
           {"loops_closed", st.loop.loops_closed},
           {"loop_keyframe_stamps", matchStampsJson(st.loop.loops)},
           {"global_ba_runs", st.loop.global_ba_runs},
           {"global_ba_aborted", st.loop.global_ba_aborted},
           {"global_ba_ms", st.loop.global_ba_ms}}},
         {"atlas",
          {{"maps", st.maps},
           {"maps_started", st.maps_started},
           {"maps_merged", st.loop.maps_merged},
           {"merge_keyframe_stamps", matchStampsJson(st.loop.merges)},
           {"longest_map", s.longest_map},
           {"longest_map_frames", s.longest_map_frames}}},
         {"deterministic", o.deterministic},
         {"preset", o.preset},
         {"dynamic", dynamicJson(settings, s)},
         {"lines", linesJson(settings, s)}};
  addMatchErrors(j["loop"], "loop_errors", "false_loops", s.loop_errors, in.ground_truth.has_value());
  addMatchErrors(j["atlas"], "merge_errors", "wrong_merges", s.merge_errors, in.ground_truth.has_value());
  if (in.ground_truth)
    j["ground_truth"] = {{"file", in.dataset.groundTruth()->string()},
                         {"format", in.ground_truth_bonn ? "bonn" : "tum"},
                         {"converted_to_camera", in.ground_truth_bonn}};
  if (s.map_loaded || s.map_saved) j["map_file"] = mapFileJson(settings, s);
  if (s.ate) j["ate"] = ateJson(*s.ate);
  if (s.ate_longest_map) j["ate_longest_map"] = ateJson(*s.ate_longest_map);
  if (s.rpe)
    j["rpe"] = {{"pairs", s.rpe->translation.count},
                {"trans_rmse", s.rpe->translation.rmse},
                {"trans_std", s.rpe->translation.std},
                {"rot_rmse", s.rpe->rotation_deg.rmse}};
  return j;
}

}  // namespace

void prepareResultsFolder(const RunOptions& o) {
  if (o.out.empty()) return;
  fs::create_directories(o.out);
  std::error_code ec;
  for (const char* name : {"CameraTrajectory.txt", "KeyFrameTrajectory.txt", "stats.json", "modes.txt", "settings.yaml",
                           "frames.csv", "map.ply", "groundtruth.txt", "report.html"})
    fs::remove(o.out / name, ec);
  if (fs::is_directory(o.out / "frames", ec))
    for (const auto& e : fs::directory_iterator(o.out / "frames", ec))
      if (e.path().extension() == ".png") fs::remove(e.path(), ec);
  if (o.save_frames > 0) fs::create_directories(o.out / "frames");
  if (o.save_masks) fs::create_directories(o.out / "masks");
}

void writeResults(const RunOptions& o, const SystemSettings& settings, const RunInputs& in, const RunSummary& s,
                  const System& system, const Trajectory& camera, const FrameLog& frame_log) {
  writeTrajectory(o.out / "CameraTrajectory.txt", camera,
                  "ilslam CameraTrajectory: every tracked frame, camera-to-world");
  writeTrajectory(o.out / "KeyFrameTrajectory.txt", system.keyFrameTrajectory(), "ilslam KeyFrameTrajectory");
  writeFile(o.out / "settings.yaml", settings.toYaml());
  writeModes(o.out / "modes.txt", s.modes);
  frame_log.write(o.out / "frames.csv");
  writeMapFiles(system.mapSnapshot(), o.out, o.export_map, o.export_dense, o.dense_voxel_m, settings.depth_threshold_m);
  if (in.ground_truth) copyGroundTruth(*in.dataset.groundTruth(), o.out);
  writeFile(o.out / "stats.json", statsJson(o, settings, in, s).dump(2) + "\n");
}

}  // namespace ilslam::cli
