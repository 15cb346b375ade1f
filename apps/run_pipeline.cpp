#include "run_pipeline.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <future>
#include <map>
#include <nlohmann/json.hpp>

#include "dynamic/detections_file.hpp"
#include "dynamic/line_filter.hpp"
#include "eval/bonn_groundtruth.hpp"
#include "io/atomic_file.hpp"
#include "io/sim_meta.hpp"
#include "io/trajectory_io.hpp"
#include "settings/method_presets.hpp"
#include "shared_paths.hpp"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include "io/tum_dataset.hpp"
#include "frame_picture.hpp"
#include "progress.hpp"
#include "report/run_outputs.hpp"

namespace ilslam::cli {
namespace fs = std::filesystem;

namespace {

Timing timingOf(std::vector<double> v) {
  Timing t;
  if (v.empty()) return t;
  double sum = 0;
  for (double x : v) sum += x;
  t.mean = sum / v.size();
  std::sort(v.begin(), v.end());
  t.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  return t;
}

double peakMemoryMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // kilobytes on Linux
}

// Every result file goes through a temporary file and a rename: never seen half-written (e.g. after Ctrl-C).
void writeFile(const fs::path& p, const std::string& text) { writeFileAtomically(p, text); }

void writeModes(const fs::path& p, const std::vector<FrameModeRecord>& modes) {
  std::string text = "# ilslam feature-aware decision per frame: timestamp Q mode (point | point_line)\n";
  for (const auto& m : modes) text += fmt::format("{:.6f} {:.4f} {}\n", m.timestamp, m.quality.score, toString(m.mode));
  writeFile(p, text);
}

// The files a run writes into its results folder. Removed when a run starts, so that a run that fails or is
// killed never leaves an earlier run's files looking like its own.
void removeEarlierResults(const fs::path& out) {
  std::error_code ec;
  for (const char* name : {"CameraTrajectory.txt", "KeyFrameTrajectory.txt", "stats.json", "modes.txt", "settings.yaml",
                           "frames.csv", "map.ply", "groundtruth.txt", "report.html"})
    fs::remove(out / name, ec);
  if (fs::is_directory(out / "frames", ec))
    for (const auto& e : fs::directory_iterator(out / "frames", ec))
      if (e.path().extension() == ".png") fs::remove(e.path(), ec);
}

void addLineRemovalQuality(const TrackOutput& out, const cv::Mat& gt_mask, LineRemovalQuality& q) {
  for (std::size_t k = 0; k < out.line_segments.size(); ++k) {
    LineFeature l;
    l.raw_samples = segmentSamples(out.line_segments[k].first, out.line_segments[k].second);
    const bool dynamic = samplesInMask(l, gt_mask) >= 3;
    const LineFate status = out.line_status[k];
    const bool by_epipolar = status == LineFate::Geometric;
    ++q.lines;
    q.dynamic += dynamic;
    q.dynamic_removed += dynamic && (by_epipolar || status == LineFate::InRegion);
    if (by_epipolar) ++q.removed_epipolar, q.removed_epipolar_static += !dynamic;
  }
}

}  // namespace

SystemSettings settingsFor(const RunOptions& o) {
  if (!o.settings.empty()) return SystemSettings::load(o.settings);
  SystemSettings s;
  std::string cam = o.camera;
  if (cam == "auto") {
    const fs::path meta = o.dataset / "meta.json";
    std::error_code ec;
    if (fs::exists(meta, ec)) {
      // A meta.json that does not parse is an error, not a silent fall-back to other intrinsics.
      if (auto camera = readSimMetaCamera(meta)) {
        s.camera = *camera;
        return s;
      }
    }
    // The camera the folder names (TUM freiburg1/2/3, Bonn rgbd_bonn_*), else fr3 with a warning.
    s.camera = cameraForFolder(o.dataset);
    return s;
  }
  s.camera = tumCameraPreset(cam);
  return s;
}

namespace {

// stats.json "kidnaps": per gap, when tracking came back (seconds after the first frame past the gap; null: not).
nlohmann::ordered_json kidnapsJson(const std::vector<GapRecovery>& gaps) {
  auto value = [](const std::optional<double>& v) { return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(); };
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& g : gaps)
    a.push_back({{"start_s", g.gap.start_s},
                 {"duration_s", g.gap.duration_s},
                 {"first_stamp_after", value(g.first_stamp_after)},
                 {"relocalised_after_s", value(g.relocalised_after_s)},
                 {"relocalisation_error_m", value(g.relocalisation_error_m)},
                 {"new_map_after_s", value(g.new_map_after_s)}});
  return a;
}

}  // namespace

RunSummary runDataset(const RunOptions& o) {
  SystemSettings settings = settingsFor(o);
  applyMethodPreset(settings, o.preset);  // before the flags: --lines, --no-dynamic ... change a preset too
  if (o.deterministic) settings.deterministic = true;  // the flag adds to the file's `deterministic:`
  if (!o.lines.empty()) settings.line_use = parseLineUse(o.lines);
  // The shipped vocabulary unless the settings name one (System warns and falls back if it is missing).
  if (settings.vocabulary.empty()) settings.vocabulary = defaultVocabularyFile();
  if (o.no_vocabulary) settings.vocabulary.clear();
  if (o.loop) settings.loop.enabled = true;
  if (o.no_loop) settings.loop.enabled = false;
  if (!o.load_map.empty()) settings.load_map = o.load_map;
  if (o.localization_only) settings.tracking.localization_only = true;  // System refuses it without a map
  RunSummary summary;
  std::optional<DetectionsFile> detections;
  if (o.no_dynamic) {
    settings.dynamic.enabled = false;
    summary.detector_source = "none";
  } else {
    if (o.no_epipolar) settings.dynamic.epipolar = false;
    if (o.segmentation) settings.dynamic.use_masks = true;
    if (o.asynchronous) settings.detector.asynchronous = true;
    if (!o.backend.empty()) settings.detector.backend = o.backend;
    if (!o.detections.empty()) {
      detections = DetectionsFile::read(o.detections);
      settings.detector.model.clear();
      summary.detector_source = "file";
    } else {
      if (!o.model.empty()) settings.detector.model = o.model;
      if (settings.detector.model.empty()) {
        const fs::path fallback = defaultSharedDir() / "models" /
                                  (o.segmentation ? "yolov8n-seg_deq_fp32_320.onnx" : "yolov8n_deq_fp32_320.onnx");
        std::error_code ec;
        if (fs::is_regular_file(fallback, ec)) settings.detector.model = fallback;
        else spdlog::warn("no detector model given or found ({}): only the epipolar check removes dynamic points",
                          fallback.string());
      }
    }
  }
  DatasetOptions dopt;
  dopt.associations = o.associations;
  dopt.depth_factor = settings.camera.depth_factor;
  dopt.image_size = cv::Size(settings.camera.width, settings.camera.height);  // a wrong size names its image
  const TumDataset ds = TumDataset::open(o.dataset, dopt);
  // The ground truth is read before the run, so that a malformed file is reported before minutes of tracking.
  std::optional<Trajectory> ground_truth;
  // A Bonn RGB-D Dynamic sequence (the folder, or the camera, says so; never a sim sequence, whose ground truth is
  // the camera's) has marker poses: turned into camera poses here, for ATE and RPE only (written nowhere).
  bool gt_bonn = false;
  if (auto gt_file = ds.groundTruth()) {
    ground_truth = readTrajectory(*gt_file);
    std::error_code mec;
    gt_bonn = !fs::exists(o.dataset / "meta.json", mec) &&
              (cameraPresetForFolder(o.dataset) == "bonn" || settings.camera.name == "bonn");
    if (gt_bonn) {
      *ground_truth = bonnGroundTruthToCamera(*ground_truth);
      spdlog::info("ground truth: Bonn RGB-D Dynamic marker poses, converted to camera poses for the evaluation");
    }
  }

  summary.camera_name = settings.camera.name;
  const fs::path masks_dir = o.dataset / "masks";
  std::error_code mec;
  const bool have_masks = fs::is_directory(masks_dir, mec) && settings.dynamic.enabled;
  settings.collect_removal_details = have_masks || o.save_frames > 0 || o.save_masks;
  if (!o.export_dense.empty()) settings.keyframe_image_step = 4;  // 160x120 per keyframe: ~150 KB
  summary.line_use = toString(settings.line_use);
  LineRemovalQuality line_quality;
  std::vector<double> lines_ms_pl;
  double lines_ms_sum = 0, lines_sum = 0, lines_3d_sum = 0, line_inliers_sum = 0, lines_rr = 0, lines_re = 0;
  System system(settings);
  summary.map_loaded = system.loadedMap();
  // Everything is checked now (settings, dataset index, ground truth, detector): the run starts.
  if (!o.out.empty()) {
    fs::create_directories(o.out);
    removeEarlierResults(o.out);
  }
  if (o.save_frames > 0 && !o.out.empty()) fs::create_directories(o.out / "frames");
  if (o.save_masks && !o.out.empty()) fs::create_directories(o.out / "masks");
  FrameLog frame_log;  // OUT/frames.csv, for the report
  if (summary.detector_source.empty())
    summary.detector_source = settings.detector.model.empty() ? "none" : fs::path(settings.detector.model).filename().string();
  std::vector<double> detector_ms;
  double removed1 = 0, removed2 = 0, removed3 = 0;
  RemovalQuality quality;
  std::vector<double> extraction, tracking, extraction_tracking, frame_ms;
  const std::size_t n = o.max_frames ? std::min(o.max_frames, ds.size()) : ds.size();
  // The gaps to evaluate: cut here (--kidnap), or already cut by the sim (meta.json); the frames given to the system.
  std::vector<FrameGap> gaps = o.kidnaps;
  if (gaps.empty() && fs::exists(o.dataset / "meta.json", mec))
    for (const auto& [start, duration] : readSimMetaKidnaps(o.dataset / "meta.json")) gaps.push_back({start, duration});
  std::vector<std::size_t> fed;
  std::vector<double> fed_stamps;
  for (std::size_t i = 0; i < n; ++i) {
    if (!o.kidnaps.empty() && insideGap(o.kidnaps, ds.record(0).rgb_stamp, ds.record(i).rgb_stamp)) {
      ++summary.frames_cut;
      continue;
    }
    fed.push_back(i);
    fed_stamps.push_back(ds.record(i).rgb_stamp);
  }
  ProgressBar bar("run");
  spdlog::info("tracking {} frames of {}", n, o.dataset.string());
  const auto start = std::chrono::steady_clock::now();
  // Image decoding overlaps with tracking: the next frame is loaded on another thread meanwhile, and its detection
  // starts as soon as it is decoded (while the current frame is still being tracked).
  const bool prefetch = !detections;
  const bool rgb_order = settings.camera.rgb_order;  // frames in RGB order (ORB-SLAM's Camera.RGB: 1): to BGR
  auto load = [&ds, &system, prefetch, rgb_order](std::size_t i) {
    return std::async(std::launch::async, [&ds, &system, prefetch, rgb_order, i] {
      RgbdFrame f = ds.load(i);
      if (rgb_order) cv::cvtColor(f.rgb, f.rgb, cv::COLOR_RGB2BGR);
      if (prefetch) system.prefetchDetection(f.rgb, f.timestamp);
      return f;
    });
  };
  std::future<RgbdFrame> next = fed.empty() ? std::future<RgbdFrame>() : load(fed[0]);
  std::string first_skip;
  std::size_t reached = n;  // frames gone through (fewer when interrupted)
  for (std::size_t k = 0; k < fed.size(); ++k) {
    const std::size_t i = fed[k];
    // Polled between frames: an interrupted run stops here, joins its threads and writes what it has tracked.
    if (o.stop_requested && o.stop_requested()) {
      summary.partial = true;
      reached = i;
      break;
    }
    RgbdFrame f;
    try {
      f = next.get();
      if (k + 1 < fed.size()) next = load(fed[k + 1]);
    } catch (const InputError& e) {
      if (k + 1 < fed.size()) next = load(fed[k + 1]);
      // Real recordings have unreadable frames now and then: skip them, keep going.
      spdlog::warn("skipping frame {}: {}", i, e.what());
      if (first_skip.empty()) first_skip = e.what();
      ++summary.skipped_frames;
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Detection> file_dets;
    FrameInput input;
    if (detections) {
      file_dets = detections->at(f.timestamp);
      input.detections = &file_dets;
    }
    const TrackOutput out = system.track(f.rgb, f.depth, f.timestamp, input);
    summary.modes.push_back({f.timestamp, out.quality, out.mode});
    lines_ms_sum += out.lines_ms;
    if (out.mode == FeatureMode::PointLine) {
      ++summary.point_line_frames;
      lines_ms_pl.push_back(out.lines_ms);
      lines_sum += out.lines_extracted;
      lines_3d_sum += out.lines_with_3d;
      line_inliers_sum += out.line_inliers;
      lines_rr += out.lines_removed_by_regions;
      lines_re += out.lines_removed_by_epipolar;
    }
    if (o.save_frames > 0 && !o.out.empty() && i % o.save_frames == 0)
      saveFramePicture(o.out / "frames" / fmt::format("{:06d}_{}.png", i, toString(out.mode)), f.rgb, out,
                       settings.quality.threshold);
    if (out.detection_ran) detector_ms.push_back(out.detector_ms);
    removed1 += out.removed_by_regions;
    summary.moving_regions_released += out.regions_released;
    removed2 += out.removed_by_epipolar;
    removed3 += out.removed_by_reprojection;
    if (settings.dynamic.enabled) summary.epipolar_outcomes[toString(out.epipolar)]++;
    if (have_masks && !out.raw_points.empty()) {
      const cv::Mat m = cv::imread((masks_dir / ds.record(i).rgb.filename()).string(), cv::IMREAD_UNCHANGED);
      if (!m.empty()) addLineRemovalQuality(out, m, line_quality);
      if (!m.empty())  // points
        for (std::size_t k = 0; k < out.raw_points.size(); ++k) {
          const int x = std::clamp(cvRound(out.raw_points[k].x), 0, m.cols - 1),
                    y = std::clamp(cvRound(out.raw_points[k].y), 0, m.rows - 1);
          const bool dynamic = m.at<uint8_t>(y, x) != 0;
          ++quality.keypoints;
          quality.dynamic += dynamic;
          quality.dynamic_removed += dynamic && out.removal[k] != KeypointFate::Kept;
          if (out.removal[k] == KeypointFate::InRegion) ++quality.removed_step1, quality.removed_step1_static += !dynamic;
          if (out.removal[k] == KeypointFate::Geometric) ++quality.removed_step2, quality.removed_step2_static += !dynamic;
        }
    }
    frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    frame_log.add(f.timestamp, out, frame_ms.back());
    if (o.save_masks && !o.out.empty())
      saveDynamicMask(o.out / "masks" / ds.record(i).rgb.filename(), out.dynamic_mask, f.rgb.size());
    extraction.push_back(out.extraction_ms);
    tracking.push_back(out.tracking_ms);
    extraction_tracking.push_back(out.extraction_ms + out.tracking_ms);
    if (o.progress) bar.update(i + 1, n);
  }
  if (o.progress) bar.finish();
  if (next.valid()) next.wait();  // the frame loading ahead (and its prefetch) ends before the threads are joined
  system.shutdown();
  if (!summary.partial && !fed.empty() && summary.skipped_frames == fed.size())
    throw InputError(o.dataset, 0,
                     fmt::format("none of the {} frames could be read; the first: {}", fed.size(), first_skip));
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.sequence_s = reached > 1 ? ds.record(reached - 1).rgb_stamp - ds.record(0).rgb_stamp : 0;
  summary.stats = system.stats();
  // The map after the run, an interrupted one too (the threads are joined: nothing changes it any more).
  if (!o.save_map.empty()) summary.map_saved = system.saveMap(o.save_map);
  summary.extraction = timingOf(extraction);
  summary.tracking = timingOf(tracking);
  summary.extraction_tracking = timingOf(extraction_tracking);
  summary.frame = timingOf(frame_ms);
  summary.peak_memory_mb = peakMemoryMb();
  summary.detector = timingOf(detector_ms);
  const double tracked_frames = std::max<std::size_t>(1, frame_ms.size());
  summary.mean_removed_step1 = removed1 / tracked_frames;
  summary.mean_removed_step2 = removed2 / tracked_frames;
  summary.mean_removed_step2b = removed3 / tracked_frames;
  if (have_masks) summary.removal = quality;
  if (have_masks && line_quality.lines > 0) summary.line_removal = line_quality;
  {
    const double frames = std::max<std::size_t>(1, summary.modes.size()), pl = std::max<std::size_t>(1, summary.point_line_frames);
    summary.lines_ms_per_frame = lines_ms_sum / frames;
    summary.lines_ms_point_line = timingOf(lines_ms_pl);
    summary.lines_per_pl_frame = lines_sum / pl;
    summary.lines_3d_per_pl_frame = lines_3d_sum / pl;
    summary.line_inliers_per_pl_frame = line_inliers_sum / pl;
    summary.lines_removed_regions_per_pl_frame = lines_rr / pl;
    summary.lines_removed_epipolar_per_pl_frame = lines_re / pl;
  }

  const Trajectory camera = system.cameraTrajectory();
  Trajectory longest;  // the frames of the atlas map with the most frames
  {
    const std::vector<int> maps = system.cameraTrajectoryMaps();
    std::map<int, std::size_t> frames_of;
    for (int m : maps) ++frames_of[m];
    for (const auto& [m, count] : frames_of)
      if (count > summary.longest_map_frames) summary.longest_map = m, summary.longest_map_frames = count;
    for (std::size_t k = 0; k < camera.size() && k < maps.size(); ++k)
      if (maps[k] == summary.longest_map) longest.push_back(camera[k]);
  }
  if (ground_truth && camera.size() >= 3) {
    try {
      summary.ate = computeAte(*ground_truth, camera);
      summary.rpe = computeRpe(*ground_truth, camera);
      if (longest.size() >= 3 && longest.size() < camera.size()) summary.ate_longest_map = computeAte(*ground_truth, longest);
    } catch (const std::invalid_argument& e) {
      spdlog::warn("evaluation against {} failed: {}", ds.groundTruth()->string(), e.what());
    }
  }
  if (!gaps.empty() && ds.size() > 0)
    summary.kidnaps = gapRecoveries(gaps, ds.record(0).rgb_stamp, fed_stamps, summary.stats.relocalisation_stamps,
                                    summary.stats.map_start_stamps, camera, ground_truth ? *ground_truth : Trajectory{});
  if (o.out.empty()) return summary;

  writeTrajectory(o.out / "CameraTrajectory.txt", camera, "ilslam CameraTrajectory: every tracked frame, camera-to-world");
  writeTrajectory(o.out / "KeyFrameTrajectory.txt", system.keyFrameTrajectory(), "ilslam KeyFrameTrajectory");
  writeFile(o.out / "settings.yaml", settings.toYaml());
  writeModes(o.out / "modes.txt", summary.modes);
  frame_log.write(o.out / "frames.csv");
  writeMapFiles(system.mapSnapshot(), o.out, o.export_map, o.export_dense, o.dense_voxel_m, settings.depth_threshold_m);
  if (ground_truth) copyGroundTruth(*ds.groundTruth(), o.out);
  const auto& st = summary.stats;
  auto timing = [](const Timing& t) { return nlohmann::ordered_json{{"median", t.median}, {"mean", t.mean}}; };
  nlohmann::ordered_json j{{"dataset", o.dataset.string()},
                           {"partial", summary.partial},
                           {"frames", st.frames},
                           {"frames_tracked", st.frames_tracked},
                           {"frames_weak", st.frames_weak},
                           {"weak_events", st.weak_events},
                           {"frames_skipped", summary.skipped_frames},
                           {"lost_events", st.lost_events},
                           {"relocalisations", st.relocalisations},
                           {"relocalisation_stamps", st.relocalisation_stamps},
                           {"frames_cut", summary.frames_cut},
                           {"kidnaps", kidnapsJson(summary.kidnaps)},
                           {"keyframes", st.keyframes},
                           {"map_points", st.map_points},
                           {"time_ms", {{"extraction", timing(summary.extraction)},
                                        {"tracking", timing(summary.tracking)},
                                        {"extraction_plus_tracking", timing(summary.extraction_tracking)},
                                        {"frame", timing(summary.frame)}}},
                           {"wall_s", summary.wall_s},
                           {"sequence_s", summary.sequence_s},
                           {"peak_memory_mb", summary.peak_memory_mb},
                           {"mapping", {{"keyframes_processed", st.mapping.keyframes_processed},
                                        {"points_created", st.mapping.points_created},
                                        {"points_culled", st.mapping.points_culled},
                                        {"points_fused", st.mapping.points_fused},
                                        {"keyframes_culled", st.mapping.keyframes_culled},
                                        {"local_ba_runs", st.mapping.ba_runs},
                                        {"local_ba_aborted", st.mapping.ba_aborted}}},
                           {"loop", {{"enabled", settings.loop.enabled},
                                     {"candidates", st.loop.candidates},
                                     {"rejected", st.loop.rejected},
                                     {"loops_closed", st.loop.loops_closed},
                                     {"loop_keyframe_stamps", st.loop.loops},
                                     {"global_ba_runs", st.loop.global_ba_runs},
                                     {"global_ba_aborted", st.loop.global_ba_aborted},
                                     {"global_ba_ms", st.loop.global_ba_ms}}},
                           {"atlas", {{"maps", st.maps},
                                      {"maps_started", st.maps_started},
                                      {"maps_merged", st.loop.maps_merged},
                                      {"merge_keyframe_stamps", st.loop.merges},
                                      {"longest_map", summary.longest_map},
                                      {"longest_map_frames", summary.longest_map_frames}}},
                           {"deterministic", o.deterministic},
                           {"preset", o.preset},
                           {"dynamic", {{"enabled", settings.dynamic.enabled},
                                        {"detector", summary.detector_source},
                                        {"asynchronous", settings.detector.asynchronous},
                                        {"detector_ms", timing(summary.detector)},
                                        {"removed_per_frame_regions", summary.mean_removed_step1},
                                        {"moving_regions_released", summary.moving_regions_released},
                                        {"removed_per_frame_epipolar", summary.mean_removed_step2},
                                        {"removed_per_frame_reprojection", summary.mean_removed_step2b},
                                        {"epipolar_outcomes", summary.epipolar_outcomes},
                                        {"map_points_culled_dynamic", st.dynamic_points_culled}}}};
  if (summary.removal) {
    const auto& q = *summary.removal;
    auto share = [](std::size_t a, std::size_t b) { return b ? static_cast<double>(a) / b : 0.0; };
    j["dynamic"]["removal_quality"] = {{"keypoints", q.keypoints},
                                       {"dynamic_keypoints", q.dynamic},
                                       {"recall", share(q.dynamic_removed, q.dynamic)},
                                       {"false_removal_share_regions", share(q.removed_step1_static, q.removed_step1)},
                                       {"false_removal_share_epipolar", share(q.removed_step2_static, q.removed_step2)},
                                       {"static_removed_share", share(q.removed_step1_static + q.removed_step2_static,
                                                                      q.keypoints - q.dynamic)}};
  }
  {
    const double frames = std::max<std::size_t>(1, summary.modes.size());
    nlohmann::ordered_json lj{{"use", summary.line_use},
                              {"c_base", settings.quality.c_base},
                              {"threshold", settings.quality.threshold},
                              {"point_line_frames", summary.point_line_frames},
                              {"point_line_share", summary.point_line_frames / frames},
                              {"time_ms_per_frame", summary.lines_ms_per_frame},
                              {"time_ms_point_line_frame", timing(summary.lines_ms_point_line)},
                              {"extracted_per_point_line_frame", summary.lines_per_pl_frame},
                              {"removed_regions_per_point_line_frame", summary.lines_removed_regions_per_pl_frame},
                              {"removed_epipolar_per_point_line_frame", summary.lines_removed_epipolar_per_pl_frame},
                              {"with_3d_per_point_line_frame", summary.lines_3d_per_pl_frame},
                              {"inliers_per_point_line_frame", summary.line_inliers_per_pl_frame},
                              {"map_lines", st.map_lines},
                              {"lines_created", st.mapping.lines_created},
                              {"lines_culled", st.mapping.lines_culled},
                              {"line_matches_added_in_mapping", st.mapping.line_matches_added}};
    if (summary.line_removal) {
      const auto& q = *summary.line_removal;
      auto share = [](std::size_t a, std::size_t b) { return b ? static_cast<double>(a) / b : 0.0; };
      lj["removal_quality"] = {{"lines", q.lines},
                               {"dynamic_lines", q.dynamic},
                               {"recall", share(q.dynamic_removed, q.dynamic)},
                               {"false_removal_share_epipolar", share(q.removed_epipolar_static, q.removed_epipolar)}};
    }
    j["lines"] = lj;
  }
  if (ground_truth)
    j["ground_truth"] = {{"file", ds.groundTruth()->string()},
                         {"format", gt_bonn ? "bonn" : "tum"},
                         {"converted_to_camera", gt_bonn}};
  if (summary.map_loaded || summary.map_saved) {
    auto entry = [](const MapFileInfo& m, const char* ms_key) {
      return nlohmann::ordered_json{{"file", m.file.string()}, {"bytes", m.bytes},        {ms_key, m.ms},
                                    {"keyframes", m.keyframes}, {"points", m.points}, {"lines", m.lines}};
    };
    nlohmann::ordered_json mj{{"localization_only", settings.tracking.localization_only}};
    if (summary.map_loaded) mj["loaded"] = entry(*summary.map_loaded, "load_ms");
    if (summary.map_saved) mj["saved"] = entry(*summary.map_saved, "save_ms");
    j["map_file"] = mj;
  }
  if (summary.ate)
    j["ate"] = {{"pairs", summary.ate->stats.count}, {"rmse", summary.ate->stats.rmse}, {"std", summary.ate->stats.std}};
  if (summary.ate_longest_map)
    j["ate_longest_map"] = {{"pairs", summary.ate_longest_map->stats.count},
                            {"rmse", summary.ate_longest_map->stats.rmse},
                            {"std", summary.ate_longest_map->stats.std}};
  if (summary.rpe)
    j["rpe"] = {{"pairs", summary.rpe->translation.count}, {"trans_rmse", summary.rpe->translation.rmse},
                {"trans_std", summary.rpe->translation.std}, {"rot_rmse", summary.rpe->rotation_deg.rmse}};
  writeFile(o.out / "stats.json", j.dump(2) + "\n");
  return summary;
}

void printSummary(const RunSummary& s) {
  const auto& st = s.stats;
  std::printf("frames %zu, tracked %zu (%.1f %%; weak %zu), lost events %d, weak events %d, relocalisations %d, "
              "keyframes %zu, map points %zu\n",
              st.frames, st.frames_tracked, st.frames ? 100.0 * st.frames_tracked / st.frames : 0.0, st.frames_weak,
              st.lost_events, st.weak_events, st.relocalisations, st.keyframes, st.map_points);
  if (st.maps_started > 0)
    std::printf("atlas: %d maps started after losses, %zu merged, %d maps now; the longest has %zu frames\n",
                st.maps_started, st.loop.maps_merged, st.maps, s.longest_map_frames);
  for (const auto& g : s.kidnaps) {
    std::string how = "no frame after it";
    if (g.relocalised_after_s)
      how = fmt::format("relocalised {:.2f} s after the camera came back", *g.relocalised_after_s) +
            (g.relocalisation_error_m ? fmt::format(" ({:.0f} mm from the truth)", 1000 * *g.relocalisation_error_m) : "");
    else if (g.new_map_after_s) how = fmt::format("not relocalised; a new map {:.2f} s after it came back", *g.new_map_after_s);
    else if (g.first_stamp_after) how = "not relocalised";
    std::printf("kidnap %g:%g: %s\n", g.gap.start_s, g.gap.duration_s, how.c_str());
  }
  if (s.map_loaded)
    std::printf("map loaded from %s: %zu keyframes, %zu points, %.1f MB in %.0f ms\n", s.map_loaded->file.c_str(),
                s.map_loaded->keyframes, s.map_loaded->points, s.map_loaded->bytes / 1e6, s.map_loaded->ms);
  if (s.map_saved)
    std::printf("map saved to %s: %zu keyframes, %zu points, %.1f MB in %.0f ms\n", s.map_saved->file.c_str(),
                s.map_saved->keyframes, s.map_saved->points, s.map_saved->bytes / 1e6, s.map_saved->ms);
  std::printf("time per frame: extraction %.1f ms, tracking %.1f ms, both %.1f ms, whole frame %.1f ms (medians); %.1f s "
              "for a %.1f s sequence (%.2fx real time); peak memory %.0f MB\n",
              s.extraction.median, s.tracking.median, s.extraction_tracking.median, s.frame.median, s.wall_s, s.sequence_s,
              s.wall_s > 0 ? s.sequence_s / s.wall_s : 0.0, s.peak_memory_mb);
  if (s.removal && s.removal->dynamic > 0)
    std::printf("dynamic removal (%s): %.1f %% of keypoints on people removed; removed per frame %.1f by regions, "
                "%.1f by the epipolar check, %.1f by the reprojection check\n",
                s.detector_source.c_str(), 100.0 * s.removal->dynamic_removed / s.removal->dynamic,
                s.mean_removed_step1, s.mean_removed_step2, s.mean_removed_step2b);
  if (!s.modes.empty())
    std::printf("lines (%s): Point-Line mode in %.1f %% of frames; lines %.2f ms per frame on average\n",
                s.line_use.c_str(), 100.0 * s.point_line_frames / s.modes.size(), s.lines_ms_per_frame);
  if (s.ate) std::printf("ATE RMSE %.4f m (S.D. %.4f, %zu poses)\n", s.ate->stats.rmse, s.ate->stats.std, s.ate->stats.count);
  if (s.rpe)
    std::printf("RPE trans RMSE %.4f m (S.D. %.4f), rot RMSE %.3f deg\n", s.rpe->translation.rmse, s.rpe->translation.std,
                s.rpe->rotation_deg.rmse);
}

}  // namespace ilslam::cli
