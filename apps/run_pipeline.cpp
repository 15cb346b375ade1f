// runDataset in five steps, one file each: the options resolved (run_settings), the inputs read (run_inputs), the
// frame loop (run_frames), the figures (run_metrics) and the results written (run_results).
#include "run_pipeline.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "run_frames.hpp"
#include "run_inputs.hpp"
#include "run_metrics.hpp"
#include "run_results.hpp"
#include "run_settings.hpp"

namespace ilslam::cli {

RunSummary runDataset(const RunOptions& o) {
  const RunSetup setup = resolveRun(o);
  if (!setup.model_not_found.empty())
    spdlog::warn("no detector model given or found ({}): only the epipolar check removes dynamic points",
                 setup.model_not_found.string());
  const SystemSettings& settings = setup.settings;
  const RunInputs in = readInputs(o, setup);
  RunSummary summary;
  summary.detector_source = setup.detector_source;
  summary.camera_name = settings.camera.name;
  summary.line_use = toString(settings.line_use);
  System system(settings);
  summary.map_loaded = system.loadedMap();
  // Everything is checked now (settings, dataset index, ground truth, detector): the run starts.
  prepareResultsFolder(o);
  const FrameLoopResult run = runFrames(o, setup, in, system);
  summary.partial = run.partial;
  summary.skipped_frames = run.skipped;
  summary.frames_cut = run.cut;
  summary.wall_s = run.wall_s;
  summary.sequence_s = run.sequence_s;
  summary.stats = system.stats();
  // The map after the run, an interrupted one too (the threads are joined: nothing changes it any more).
  if (!o.save_map.empty()) summary.map_saved = system.saveMap(o.save_map);
  summariseFrames(run.records, !setup.masks.empty(), summary);
  const Trajectory camera = system.cameraTrajectory();
  evaluateTrajectory(camera, system.cameraTrajectoryMaps(), in, run.fed_stamps, summary);
  if (!o.out.empty()) writeResults(o, settings, in, summary, system, camera, run.records.log);
  return summary;
}

void printSummary(const RunSummary& s) {
  const auto& st = s.stats;
  std::printf(
      "frames %zu, tracked %zu (%.1f %%; weak %zu), lost events %d, weak events %d, relocalisations %d, "
      "keyframes %zu, map points %zu\n",
      st.frames, st.frames_tracked, st.frames ? 100.0 * st.frames_tracked / st.frames : 0.0, st.frames_weak,
      st.lost_events, st.weak_events, st.relocalisations, st.keyframes, st.map_points);
  if (st.maps_started > 0)
    std::printf("atlas: %d maps started after losses, %zu merged, %d maps now; the longest has %zu frames\n",
                st.maps_started, st.loop.maps_merged, st.maps, s.longest_map_frames);
  auto printMatches = [](const char* what, const std::vector<PlaceMatch>& matches,
                         const std::vector<std::optional<PlaceMatchError>>& errors) {
    for (std::size_t k = 0; k < matches.size(); ++k) {
      const auto* e = k < errors.size() && errors[k] ? &*errors[k] : nullptr;
      const std::string judged = e ? fmt::format(": {:.0f} mm, {:.1f} deg from the true relative pose{}",
                                                 1000 * e->translation_m, e->rotation_deg, e->wrong() ? " (wrong)" : "")
                                   : std::string();
      std::printf("%s: t %.2f s with t %.2f s%s\n", what, matches[k].stamp, matches[k].matched_stamp, judged.c_str());
    }
  };
  printMatches("loop closed", st.loop.loops, s.loop_errors);
  printMatches("maps merged", st.loop.merges, s.merge_errors);
  for (const auto& g : s.kidnaps) {
    std::string how = "no frame after it";
    if (g.relocalised_after_s)
      how = fmt::format("relocalised {:.2f} s after the camera came back", *g.relocalised_after_s) +
            (g.relocalisation_error_m ? fmt::format(" ({:.0f} mm from the truth)", 1000 * *g.relocalisation_error_m)
                                      : "");
    else if (g.new_map_after_s)
      how = fmt::format("not relocalised; a new map {:.2f} s after it came back", *g.new_map_after_s);
    else if (g.first_stamp_after) how = "not relocalised";
    std::printf("kidnap %g:%g: %s\n", g.gap.start_s, g.gap.duration_s, how.c_str());
  }
  if (s.map_loaded)
    std::printf("map loaded from %s: %zu keyframes, %zu points, %.1f MB in %.0f ms\n", s.map_loaded->file.c_str(),
                s.map_loaded->keyframes, s.map_loaded->points, s.map_loaded->bytes / 1e6, s.map_loaded->ms);
  if (s.map_saved)
    std::printf("map saved to %s: %zu keyframes, %zu points, %.1f MB in %.0f ms\n", s.map_saved->file.c_str(),
                s.map_saved->keyframes, s.map_saved->points, s.map_saved->bytes / 1e6, s.map_saved->ms);
  std::printf(
      "time per frame: extraction %.1f ms, tracking %.1f ms, both %.1f ms, whole frame %.1f ms (medians); "
      "%.1f s for a %.1f s sequence (%.2fx real time); peak memory %.0f MB\n",
      s.extraction.median, s.tracking.median, s.extraction_tracking.median, s.frame.median, s.wall_s, s.sequence_s,
      s.wall_s > 0 ? s.sequence_s / s.wall_s : 0.0, s.peak_memory_mb);
  if (s.removal && s.removal->dynamic > 0)
    std::printf(
        "dynamic removal (%s): %.1f %% of keypoints on people removed; removed per frame %.1f by regions, "
        "%.1f by the epipolar check, %.1f by the reprojection check\n",
        s.detector_source.c_str(), 100.0 * s.removal->dynamic_removed / s.removal->dynamic, s.mean_removed_step1,
        s.mean_removed_step2, s.mean_removed_step2b);
  if (!s.modes.empty())
    std::printf("lines (%s): Point-Line mode in %.1f %% of frames; lines %.2f ms per frame on average\n",
                s.line_use.c_str(), 100.0 * s.point_line_frames / s.modes.size(), s.lines_ms_per_frame);
  if (s.ate)
    std::printf("ATE RMSE %.4f m (S.D. %.4f, %zu poses)\n", s.ate->stats.rmse, s.ate->stats.std, s.ate->stats.count);
  if (s.rpe)
    std::printf("RPE trans RMSE %.4f m (S.D. %.4f), rot RMSE %.3f deg\n", s.rpe->translation.rmse,
                s.rpe->translation.std, s.rpe->rotation_deg.rmse);
}

}  // namespace ilslam::cli
