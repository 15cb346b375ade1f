#include "sim/sequence.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "io/association.hpp"
#include "io/errors.hpp"
#include "io/text_table.hpp"
#include "io/trajectory_io.hpp"
#include "sim/cutouts.hpp"
#include "sim/photo_textures.hpp"
#include "sim/random.hpp"
#include "sim/renderer.hpp"
#include "sim/scene.hpp"

namespace ilslam::sim {
namespace fs = std::filesystem;

namespace {

// Stamps are rounded to microseconds, the precision of the TUM files, so that what is written is what was rendered.
double roundStamp(double t) { return std::round(t * 1e6) / 1e6; }

struct Clock {
  std::vector<double> rgb, depth;  // absolute stamps
};

Clock syntheticClock(const SimOptions& o) {
  Clock c;
  const int n = static_cast<int>(std::floor(o.seconds * o.rgb_rate_hz));
  for (int k = 0; k < n; ++k) {
    const double nominal = o.start_stamp + k / o.rgb_rate_hz;
    if (k > 0 && uniform01(hash3(o.seed, 0xC10C, 2 * k)) < o.frame_drop_prob) continue;
    const double jr = o.clock_jitter_s * normal01(hash3(o.seed, 0xC10D, 2 * k));
    c.rgb.push_back(roundStamp(nominal + jr));
  }
  for (int k = 0; k < n; ++k) {
    const double nominal = o.start_stamp + k / o.rgb_rate_hz + o.depth_offset_s;
    if (k > 0 && uniform01(hash3(o.seed, 0xC10C, 2 * k + 1)) < o.frame_drop_prob) continue;
    const double jd = o.clock_jitter_s * normal01(hash3(o.seed, 0xC10D, 2 * k + 1));
    c.depth.push_back(roundStamp(nominal + jd));
  }
  // Jitter must not reorder frames.
  for (auto* v : {&c.rgb, &c.depth}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  return c;
}

Clock fileClock(const fs::path& file, double seconds) {
  Clock c;
  for (const auto& row : readTextTable(file)) {
    if (row.fields.size() < 4) throw InputError(file, row.line, "expected 't_rgb rgb/x.png t_depth depth/y.png'");
    c.rgb.push_back(parseNumber(file, row.line, row.fields[0], "the rgb time stamp"));
    c.depth.push_back(parseNumber(file, row.line, row.fields[2], "the depth time stamp"));
    // A NaN or infinite stamp would make the sequence's length non-finite (people's walks, frame counts).
    if (!std::isfinite(c.rgb.back()) || !std::isfinite(c.depth.back()))
      throw InputError(file, row.line, "time stamps must be finite numbers");
  }
  if (c.rgb.empty()) throw InputError(file, 0, "no stamps listed");
  std::sort(c.rgb.begin(), c.rgb.end());
  std::sort(c.depth.begin(), c.depth.end());
  const double end = c.rgb.front() + seconds;
  c.rgb.erase(std::upper_bound(c.rgb.begin(), c.rgb.end(), end), c.rgb.end());
  c.depth.erase(std::upper_bound(c.depth.begin(), c.depth.end(), end + 0.02), c.depth.end());
  return c;
}

struct RgbFrameResult {
  std::vector<std::pair<int, cv::Rect>> boxes;  // actor id, box
  std::vector<double> coverage;                 // per actor id - 1
};

void writeText(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(locate(tmp, 0, "cannot open for writing"));
    out << text;
    if (!out) throw std::runtime_error(locate(tmp, 0, "write failed"));
  }
  fs::rename(tmp, file);
}

void writePng(const fs::path& file, const cv::Mat& img) {
  if (!cv::imwrite(file.string(), img, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw std::runtime_error(locate(file, 0, "cannot write image"));
}

std::string stampName(double t) { return fmt::format("{:.6f}.png", t); }

nlohmann::ordered_json kidnapsJson(const std::vector<Kidnap>& kidnaps) {
  nlohmann::ordered_json j = nlohmann::json::array();
  for (const auto& k : kidnaps) j.push_back({{"start_s", k.start_s}, {"duration_s", k.duration_s}});
  return j;
}

nlohmann::ordered_json settingsJson(const SimOptions& o) {
  const auto& d = o.depth_sensor;
  const auto& r = o.rgb_sensor;
  return {{"scene", o.scene},
          {"scene_seed", o.scene_seed},
          {"actors", {{"behaviour", o.actors.behaviour}, {"kind", o.actors.kind}, {"count", o.actors.count}}},
          {"motion", o.trajectory.empty() ? o.motion : "trajectory"},
          {"trajectory", o.trajectory.string()},
          {"clock", o.clock.string()},
          {"trajectory_in_world", o.trajectory_in_world},
          {"kidnaps", kidnapsJson(o.kidnaps)},
          {"seconds", o.seconds},
          {"seed", o.seed},
          {"camera",
           {{"name", o.camera.name},
            {"width", o.camera.width},
            {"height", o.camera.height},
            {"fx", o.camera.fx},
            {"fy", o.camera.fy},
            {"cx", o.camera.cx},
            {"cy", o.camera.cy},
            {"depth_factor", o.camera.depth_factor}}},
          {"clock_model",
           {{"rgb_rate_hz", o.rgb_rate_hz},
            {"jitter_s", o.clock_jitter_s},
            {"depth_offset_s", o.depth_offset_s},
            {"frame_drop_prob", o.frame_drop_prob},
            {"groundtruth_rate_hz", o.groundtruth_rate_hz}}},
          {"hand_jitter", {{"translation_m", o.jitter.translation_m}, {"rotation_deg", o.jitter.rotation_deg}}},
          {"depth_sensor",
           {{"enabled", d.enabled},
            {"min_depth", d.min_depth},
            {"max_depth", d.max_depth},
            {"baseline_m", d.baseline_m},
            {"ir_focal_px", d.ir_focal_px},
            {"disparity_sigma_px", d.disparity_sigma_px},
            {"quantise", d.quantise},
            {"subpixel_steps", d.subpixel_steps},
            {"edge_jump", d.edge_jump},
            {"edge_hole_prob", d.edge_hole_prob},
            {"dropout_prob", d.dropout_prob},
            {"dropout_radius", d.dropout_radius}}},
          {"effects",
           {{"people", o.actors.kind},
            {"photo_variety", o.actors.photo.variety},
            {"photo_body", o.actors.photo.body},
            {"realistic_walks", o.actors.walk.realistic},
            {"people_at_start", o.actors.walk.start_in_view},
            {"close_prob", o.actors.walk.close_prob},
            {"first_close", o.actors.walk.first_close_s >= 0},
            {"close_distance_m", {o.actors.walk.close_min_m, o.actors.walk.close_max_m}},
            {"keep_from_camera_m", o.actors.walk.keep_from_camera_m},
            {"projector_shadow", d.projector_shadow},
            {"fattening_px", d.fattening_px},
            {"ir_dropout", d.ir_dropout},
            {"photo_textures", o.photo_textures},
            {"actor_blur", o.actor_blur},
            {"tum_clock", o.tum_clock}}},
          {"rgb_sensor",
           {{"enabled", r.enabled},
            {"read_noise", r.read_noise},
            {"shot_noise", r.shot_noise},
            {"exposure_s", r.exposure_s},
            {"blur_samples", r.blur_samples},
            {"drift_amplitude", r.drift_amplitude},
            {"drift_period_s", r.drift_period_s},
            {"vignetting", r.vignetting}}}};
}

// tum:NAME motions and real clocks resolved to files of tum_reference (fr3_walking_xyz: the ground truth of
// rgbd_dataset_freiburg3_walking_xyz and associations/fr3_walking_xyz.txt); what is missing falls back to the
// synthetic motion, with a note.
SimOptions resolveRealPaths(const SimOptions& in, std::vector<std::string>& notes) {
  SimOptions o = in;
  auto recording = [](const std::string& name) {  // fr3_walking_xyz -> rgbd_dataset_freiburg3_walking_xyz
    return name.size() > 4 && name.rfind("fr", 0) == 0 ? "rgbd_dataset_freiburg" + name.substr(2, 1) + name.substr(3)
                                                       : name;
  };
  std::error_code ec;
  if (o.motion.rfind("tum:", 0) == 0) {
    const std::string name = o.motion.substr(4);
    const fs::path gt = o.tum_reference / recording(name) / "groundtruth.txt";
    const fs::path assoc = o.tum_reference / "associations" / (name + ".txt");
    if (!o.tum_reference.empty() && fs::is_regular_file(gt, ec)) {
      if (o.trajectory.empty()) o.trajectory = gt;
      if (o.clock.empty() && fs::is_regular_file(assoc, ec)) o.clock = assoc;
    } else {
      notes.push_back("real camera path " + name + " not found under '" + o.tum_reference.string() +
                      "': synthetic motion " + o.synthetic_motion);
      o.motion = o.synthetic_motion;
    }
  }
  if (!o.tum_clock.empty() && o.clock.empty()) {
    const fs::path assoc = o.tum_reference / "associations" / (o.tum_clock + ".txt");
    if (!o.tum_reference.empty() && fs::is_regular_file(assoc, ec)) o.clock = assoc;
    else notes.push_back("real clock " + o.tum_clock + " not found: synthetic clock");
  }
  if (o.motion.rfind("tum:", 0) == 0) o.motion = o.synthetic_motion;  // the trajectory drives the camera
  return o;
}

// Coverage statistics of the people, by their masks and by their boxes (what a detector reports; the issue's
// "boxes cover 60 % of the image"): frames over 60 %, the longest such stretch, the first frame.
void summariseCoverage(const std::vector<double>& stamps, const std::vector<RgbFrameResult>& frames,
                       const cv::Size& image, SimResult& r) {
  std::size_t over = 0;
  double run_start = -1, box_run_start = -1;
  cv::Mat boxes(image, CV_8U);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    double c = 0;
    for (double v : frames[k].coverage) c += v;
    boxes.setTo(0);
    for (const auto& [id, box] : frames[k].boxes) boxes(box).setTo(1);
    const double b = static_cast<double>(cv::countNonZero(boxes)) / image.area();
    r.max_box_coverage = std::max(r.max_box_coverage, b);
    if (k == 0) r.first_frame_coverage = c;
    if (c >= 0.6) {
      ++over;
      if (run_start < 0) run_start = stamps[k];
      r.longest_over_60_s = std::max(r.longest_over_60_s, stamps[k] - run_start);
    } else {
      run_start = -1;
    }
    if (b >= 0.6) {
      if (box_run_start < 0) box_run_start = stamps[k];
      r.longest_box_over_60_s = std::max(r.longest_box_over_60_s, stamps[k] - box_run_start);
    } else {
      box_run_start = -1;
    }
  }
  r.share_frames_over_60 = frames.empty() ? 0.0 : static_cast<double>(over) / frames.size();
}

// Removes the frames of each gap from the clock (stamps since the first rgb frame in [start, end)) and records
// what was cut; every gap must leave a frame between its end and the next gap (or the sequence's end).
std::vector<SimResult::Gap> cutKidnaps(const std::vector<Kidnap>& kidnaps, Clock& clock) {
  std::vector<SimResult::Gap> gaps;
  if (kidnaps.empty() || clock.rgb.empty()) return gaps;
  const double t0 = clock.rgb.front();
  for (std::size_t i = 0; i < kidnaps.size(); ++i) {
    const Kidnap& k = kidnaps[i];
    SimResult::Gap g;
    g.kidnap = k;
    auto inside = [&](double s) { return s - t0 >= k.start_s && s - t0 < k.end_s(); };
    // Pairs (an rgb frame and its depth partner within 20 ms) go together: a pair is cut when either stamp lies in
    // the gap, so that the frames either side keep their partners.
    auto partner = [](const std::vector<double>& v, double s) -> std::optional<double> {
      const auto it = std::lower_bound(v.begin(), v.end(), s);
      std::optional<double> best;
      if (it != v.end()) best = *it;
      if (it != v.begin() && (!best || s - *(it - 1) < *best - s)) best = *(it - 1);
      if (best && std::abs(*best - s) > 0.02) best.reset();
      return best;
    };
    std::vector<double> cut_rgb;
    for (double s : clock.rgb) {
      const auto d = partner(clock.depth, s);
      if (inside(s) || (d && inside(*d))) cut_rgb.push_back(s);
    }
    auto rgbCut = [&](double s) { return std::binary_search(cut_rgb.begin(), cut_rgb.end(), s); };
    const auto n_depth = clock.depth.size();
    std::erase_if(clock.depth, [&](double s) {
      const auto r = partner(clock.rgb, s);
      return inside(s) || (r && rgbCut(*r));
    });
    g.depth_removed = n_depth - clock.depth.size();
    const auto n_rgb = clock.rgb.size();
    std::erase_if(clock.rgb, rgbCut);
    g.rgb_removed = n_rgb - clock.rgb.size();
    const auto after = std::lower_bound(clock.rgb.begin(), clock.rgb.end(), t0 + k.end_s());
    const double next = i + 1 < kidnaps.size() ? kidnaps[i + 1].start_s : std::numeric_limits<double>::infinity();
    if (after == clock.rgb.end() || *after - t0 >= next)
      throw std::invalid_argument(fmt::format(
          "kidnap {}: no frame is left between its end ({:.6g} s) and {}", kidnapText(k), k.end_s(),
          std::isfinite(next) ? fmt::format("the next gap ({:.6g} s)", next) : std::string("the end of the sequence")));
    if (after == clock.rgb.begin())  // a gap within a frame pair of the start (its depth partner cut the first frame)
      throw std::invalid_argument(fmt::format("kidnap {}: no frame is left before the gap", kidnapText(k)));
    g.first_stamp_after = *after;
    g.last_stamp_before = *(after - 1);
    gaps.push_back(g);
  }
  return gaps;
}

}  // namespace

std::string kidnapText(const Kidnap& k) { return fmt::format("{}:{}", k.start_s, k.duration_s); }

void validateKidnaps(std::vector<Kidnap>& kidnaps, double seconds) {
  for (const auto& k : kidnaps) {
    if (!std::isfinite(k.start_s) || !std::isfinite(k.duration_s))
      throw std::invalid_argument(
          fmt::format("kidnap {}: START and DURATION must be finite numbers of seconds", kidnapText(k)));
    if (k.start_s <= 0)
      throw std::invalid_argument(
          fmt::format("kidnap {}: START must be > 0 s (seconds since the first frame; frames must come before the gap)",
                      kidnapText(k)));
    if (k.duration_s <= 0) throw std::invalid_argument(fmt::format("kidnap {}: DURATION must be > 0 s", kidnapText(k)));
  }
  std::sort(kidnaps.begin(), kidnaps.end(), [](const Kidnap& a, const Kidnap& b) { return a.start_s < b.start_s; });
  for (std::size_t i = 1; i < kidnaps.size(); ++i)
    if (kidnaps[i].start_s <= kidnaps[i - 1].end_s())
      throw std::invalid_argument(
          fmt::format("kidnaps {} and {} overlap (or touch): give separate gaps, with frames "
                      "between them, or one longer gap",
                      kidnapText(kidnaps[i - 1]), kidnapText(kidnaps[i])));
  if (!kidnaps.empty() && kidnaps.back().end_s() >= seconds)
    throw std::invalid_argument(
        fmt::format("kidnap {}: the gap ends at {:.6g} s, not before the end of the "
                    "sequence ({:.6g} s): no frames would follow it (give a longer --seconds)",
                    kidnapText(kidnaps.back()), kidnaps.back().end_s(), seconds));
}

std::vector<Kidnap> parseKidnaps(const std::string& text) {
  std::vector<Kidnap> kidnaps;
  if (text.find_first_not_of(" \t") == std::string::npos) return kidnaps;  // none
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    start = end + 1;
    if (item.find_first_not_of(" \t") == std::string::npos) {
      if (end == text.size() && !kidnaps.empty()) break;  // a trailing comma
      throw std::invalid_argument(
          fmt::format("--kidnap '{}': an empty item (expected START:DURATION, e.g. 22:6)", text));
    }
    const std::size_t colon = item.find(':');
    auto number = [&](const std::string& s, double& v) {
      std::size_t used = 0;
      try {
        v = std::stod(s, &used);
      } catch (const std::exception&) {
        return false;
      }
      return s.find_first_not_of(" \t", used) == std::string::npos;
    };
    Kidnap k;
    if (colon == std::string::npos || !number(item.substr(0, colon), k.start_s) ||
        !number(item.substr(colon + 1), k.duration_s))
      throw std::invalid_argument(fmt::format(
          "--kidnap '{}': expected START:DURATION in seconds (e.g. 22:6 or 22:6,34:7), got '{}'", text, item));
    kidnaps.push_back(k);
  }
  validateKidnaps(kidnaps, std::numeric_limits<double>::infinity());
  return kidnaps;
}

SimResult renderSequence(const SimOptions& options, const fs::path& out, const ProgressCallback& progress) {
  const auto started = std::chrono::steady_clock::now();
  if (!(options.seconds > 0)) throw std::invalid_argument("seconds must be positive");
  if (!(options.rgb_rate_hz > 0) || !(options.groundtruth_rate_hz > 0))
    throw std::invalid_argument("rates must be positive");
  options.camera.validate();
  SimResult result;
  const SimOptions o = resolveRealPaths(options, result.notes);

  PhotoLibrary photos;
  if (o.photo_textures) {
    photos = PhotoLibrary::load(o.texture_dirs.empty() ? PhotoLibrary::defaultDirs() : o.texture_dirs);
    if (photos.empty()) result.notes.push_back("no photo textures found (install opencv-doc): procedural textures");
  }
  result.photos_used = photos.size();
  const Scene scene = makeScene(o.scene, o.scene_seed, &photos);
  const Eigen::Isometry3d start = lookAt(scene.camera_position, scene.look_at);

  // Camera path and clocks.
  std::unique_ptr<CameraMotion> motion;
  double seconds = o.seconds;
  double motion_time_offset = 0;  // camera time = stamp - first rgb stamp + this
  Clock clock;
  if (!o.trajectory.empty()) {
    const Trajectory tr = readTrajectory(o.trajectory);
    if (tr.size() < 2) throw InputError(o.trajectory, 0, "the camera trajectory needs at least 2 poses");
    motion = makeTrajectoryMotion(tr, o.trajectory_in_world ? tr.front().isometry() : start);
    const double span = tr.back().timestamp - tr.front().timestamp;
    if (!o.clock.empty()) {
      clock = fileClock(o.clock, std::numeric_limits<double>::infinity());
      // A real clock of the same recording shares the trajectory's time base: keep the two aligned, using only
      // the stamps inside the trajectory's span.
      const bool overlaps = clock.rgb.back() >= tr.front().timestamp && clock.rgb.front() <= tr.back().timestamp;
      if (overlaps) {
        auto outside = [&](double s) { return s < tr.front().timestamp || s > tr.back().timestamp; };
        clock.rgb.erase(std::remove_if(clock.rgb.begin(), clock.rgb.end(), outside), clock.rgb.end());
        clock.depth.erase(std::remove_if(clock.depth.begin(), clock.depth.end(), outside), clock.depth.end());
        if (!clock.rgb.empty()) motion_time_offset = clock.rgb.front() - tr.front().timestamp;
      }
      if (!clock.rgb.empty()) {
        const double end = clock.rgb.front() + seconds;
        auto late = [&](double s) { return s > end; };
        clock.rgb.erase(std::remove_if(clock.rgb.begin(), clock.rgb.end(), late), clock.rgb.end());
        clock.depth.erase(std::remove_if(clock.depth.begin(), clock.depth.end(), late), clock.depth.end());
      }
    } else {
      SimOptions limited = o;
      limited.seconds = std::min(seconds, span);
      clock = syntheticClock(limited);
    }
    if (clock.rgb.empty()) throw InputError(o.clock, 0, "no stamp of the clock lies within the trajectory");
    seconds = std::min(seconds, span - motion_time_offset);
    auto beyond = [&](double s) { return s - clock.rgb.front() + motion_time_offset > span; };
    clock.rgb.erase(std::remove_if(clock.rgb.begin(), clock.rgb.end(), beyond), clock.rgb.end());
    clock.depth.erase(std::remove_if(clock.depth.begin(), clock.depth.end(), beyond), clock.depth.end());
  } else {
    // The turn stands where the scene says and starts facing +y (the far wall).
    const bool turn = o.motion == "turn";
    const Eigen::Vector3d from = turn ? scene.turn_position : scene.camera_position;
    const Eigen::Vector3d to =
        turn ? Eigen::Vector3d(scene.turn_position + Eigen::Vector3d(0, 1, -0.1)) : scene.look_at;
    motion = makeCameraMotion(o.motion, from, to, o.jitter, o.seed);
    clock = o.clock.empty() ? syntheticClock(o) : fileClock(o.clock, seconds);
  }
  if (clock.rgb.empty() || clock.depth.empty()) throw std::invalid_argument("the sequence has no frames");
  std::vector<Kidnap> kidnaps = o.kidnaps;
  validateKidnaps(kidnaps, seconds);
  result.gaps = cutKidnaps(kidnaps, clock);
  const double t0 = clock.rgb.front();
  auto camTime = [&](double stamp) { return stamp - t0 + motion_time_offset; };

  // People.
  std::vector<PersonCutout> cutouts;
  if (o.actors.behaviour == "walking" && o.actors.kind != "articulated" && o.actors.count > 0) {
    std::error_code ec;
    if (!o.person_images.empty() && !o.seg_model.empty() && fs::is_directory(o.person_images, ec) &&
        fs::is_regular_file(o.seg_model, ec)) {
      cutouts = findPersonCutouts(o.person_images, o.seg_model, o.cutout_min_height, o.cutout_max_count);
      if (cutouts.empty()) result.notes.push_back("no whole person found in " + o.person_images.string());
    } else {
      result.notes.push_back("person photos or segmentation model not found (" + o.person_images.string() + ", " +
                             o.seg_model.string() + "): all people are articulated figures");
    }
  }
  const auto actors = makeActors(scene, o.actors, camTime(t0), seconds + 1.0, o.seed, cutouts, &result.billboards);

  fs::create_directories(out / "rgb");
  fs::create_directories(out / "depth");
  fs::create_directories(out / "masks");

  auto quadsAt = [&](double t, const Eigen::Vector3d& viewer) {
    std::vector<Quad> quads = scene.quads;
    for (const auto& a : actors) a->emit(t, viewer, quads);
    return quads;
  };

  const std::size_t n_rgb = clock.rgb.size(), n_depth = clock.depth.size(), total = n_rgb + n_depth;
  std::vector<RgbFrameResult> rgb_results(n_rgb);
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(tbb::info::default_concurrency());
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  tbb::parallel_for(std::size_t(0), total, [&](std::size_t task) {
    if (task < n_rgb) {
      const double stamp = clock.rgb[task], t = camTime(stamp);
      const Eigen::Isometry3d T = motion->pose(t);
      const auto quads = quadsAt(t, T.translation());
      const RenderOutput r = render(quads, scene.lights, scene.ambient, T, o.camera);
      const double half = 0.5 * o.rgb_sensor.exposure_s;
      ActorMotion people;
      if (o.actor_blur) {
        people.actor = r.actor;
        people.to_start.assign(actors.size() + 1, Eigen::Vector3d::Zero());
        people.to_end = people.to_start;
        for (const auto& a : actors)
          if (a->id() < static_cast<int>(people.to_start.size())) {
            people.to_start[a->id()] = a->displacement(t, -half);
            people.to_end[a->id()] = a->displacement(t, half);
          }
      }
      const cv::Mat img = rgbSensor(r.colour, r.depth, o.camera, T, motion->pose(t - half), motion->pose(t + half), t,
                                    o.rgb_sensor, hash3(o.seed, 0x46B, task), o.actor_blur ? &people : nullptr);
      writePng(out / "rgb" / stampName(stamp), img);
      writePng(out / "masks" / stampName(stamp), r.actor);
      RgbFrameResult& res = rgb_results[task];
      for (const auto& a : actors) {
        const cv::Mat m = r.actor == a->id();
        const int count = cv::countNonZero(m);
        res.coverage.push_back(static_cast<double>(count) / (r.actor.rows * r.actor.cols));
        if (count >= 20) res.boxes.emplace_back(a->id(), cv::boundingRect(m));
      }
    } else {
      const std::size_t k = task - n_rgb;
      const double stamp = clock.depth[k], t = camTime(stamp);
      const Eigen::Isometry3d T = motion->pose(t);
      const auto quads = quadsAt(t, T.translation());
      RenderOptions ro;
      ro.shade = false;
      const RenderOutput r = render(quads, scene.lights, scene.ambient, T, o.camera, ro);
      writePng(out / "depth" / stampName(stamp),
               depthSensor(r.depth, r.ir, o.depth_sensor, o.camera.depth_factor, hash3(o.seed, 0xDE9, k)));
    }
    const std::size_t d = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(d, total);
    }
  });

  // Index files in TUM layout.
  const std::string source = fmt::format("ilslam sim: scene {} actors {} motion {} seed {}", o.scene,
                                         o.actors.behaviour, o.trajectory.empty() ? o.motion : "trajectory", o.seed);
  std::string rgb_txt = "# color images\n# file: '" + source + "'\n# timestamp filename\n";
  std::string depth_txt = "# depth maps\n# file: '" + source + "'\n# timestamp filename\n";
  for (double s : clock.rgb) rgb_txt += fmt::format("{:.6f} rgb/{}\n", s, stampName(s));
  for (double s : clock.depth) depth_txt += fmt::format("{:.6f} depth/{}\n", s, stampName(s));
  writeText(out / "rgb.txt", rgb_txt);
  writeText(out / "depth.txt", depth_txt);

  std::string assoc;
  for (auto [i, j] : associateStamps(clock.rgb, clock.depth))
    assoc += fmt::format("{:.6f} rgb/{} {:.6f} depth/{}\n", clock.rgb[i], stampName(clock.rgb[i]), clock.depth[j],
                         stampName(clock.depth[j]));
  writeText(out / "associations.txt", assoc);

  std::string det =
      "# oracle detections from the renderer: one line per visible person per rgb frame\n"
      "# timestamp class_name score x1 y1 x2 y2 (pixels; the box covers x1 <= x < x2, y1 <= y < y2)\n";
  nlohmann::ordered_json frames = nlohmann::json::array();
  double coverage_sum = 0;
  for (std::size_t k = 0; k < n_rgb; ++k) {
    for (const auto& [id, box] : rgb_results[k].boxes)
      det += fmt::format("{:.6f} person 1.0 {} {} {} {}\n", clock.rgb[k], box.x, box.y, box.x + box.width,
                         box.y + box.height);
    double total_cov = 0;
    for (double c : rgb_results[k].coverage) total_cov += c;
    coverage_sum += total_cov;
    result.max_coverage = std::max(result.max_coverage, total_cov);
    frames.push_back({{"timestamp", fmt::format("{:.6f}", clock.rgb[k])}, {"coverage", rgb_results[k].coverage}});
  }
  writeText(out / "detections.txt", det);
  result.mean_coverage = coverage_sum / n_rgb;
  summariseCoverage(clock.rgb, rgb_results, cv::Size(o.camera.width, o.camera.height), result);

  // Ground truth at 100 Hz over the whole sequence.
  Trajectory gt;
  const double first = std::min(clock.rgb.front(), clock.depth.front()) - 0.05;
  const double last = std::max(clock.rgb.back(), clock.depth.back()) + 0.05;
  for (double s = first; s <= last; s += 1.0 / o.groundtruth_rate_hz) {
    const double stamp = roundStamp(s);
    gt.push_back(StampedPose::fromIsometry(stamp, motion->pose(camTime(stamp))));
  }
  writeTrajectory(out / "groundtruth.txt", gt,
                  "ground truth trajectory\nfile: '" + source + "'\ncamera-to-world pose of the RGB optical frame");

  nlohmann::ordered_json meta{{"generator", "ilslam sim"},
                              {"generator_version", kGeneratorVersion},
                              {"settings", settingsJson(o)},
                              {"rgb_frames", n_rgb},
                              {"depth_frames", n_depth},
                              {"kidnaps", nlohmann::json::array()},
                              {"billboard_people", result.billboards},
                              {"person_sources", nlohmann::json::array()},
                              {"mean_people_coverage", result.mean_coverage},
                              {"max_people_coverage", result.max_coverage},
                              {"share_frames_people_over_60", result.share_frames_over_60},
                              {"longest_people_over_60_s", result.longest_over_60_s},
                              {"first_frame_people_coverage", result.first_frame_coverage},
                              {"max_people_box_coverage", result.max_box_coverage},
                              {"longest_people_boxes_over_60_s", result.longest_box_over_60_s},
                              {"photo_textures", photos.names()},
                              {"notes", result.notes},
                              {"frames", frames}};
  for (const auto& c : cutouts) meta["person_sources"].push_back(c.source);
  // Where each gap is, as times since the first rgb frame and as stamps: the camera "comes back" (reappears
  // elsewhere) at first_stamp_after, the moment a relocalisation or a new map can start.
  for (const auto& g : result.gaps) {
    const Eigen::Isometry3d before = motion->pose(camTime(g.last_stamp_before));
    const Eigen::Isometry3d after = motion->pose(camTime(g.first_stamp_after));
    auto angleDeg = [](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
      return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / M_PI;
    };
    // The earlier frame (from the start) most like the first one after the gap: least metres + radians apart.
    double best = std::numeric_limits<double>::infinity(), best_stamp = 0, best_m = 0, best_deg = 0;
    for (double s : clock.rgb) {
      if (s >= t0 + g.kidnap.start_s) break;
      const Eigen::Isometry3d T = motion->pose(camTime(s));
      const double m = (T.translation() - after.translation()).norm(), deg = angleDeg(T, after);
      if (m + deg * M_PI / 180 < best) best = m + deg * M_PI / 180, best_stamp = s, best_m = m, best_deg = deg;
    }
    meta["kidnaps"].push_back({{"start_s", g.kidnap.start_s},
                               {"duration_s", g.kidnap.duration_s},
                               {"end_s", g.kidnap.end_s()},
                               {"start_stamp", roundStamp(t0 + g.kidnap.start_s)},
                               {"end_stamp", roundStamp(t0 + g.kidnap.end_s())},
                               {"last_stamp_before", g.last_stamp_before},
                               {"first_stamp_after", g.first_stamp_after},
                               {"rgb_frames_removed", g.rgb_removed},
                               {"depth_frames_removed", g.depth_removed},
                               {"jump_m", (after.translation() - before.translation()).norm()},
                               {"jump_deg", angleDeg(before, after)},
                               {"nearest_earlier_stamp", best_stamp},
                               {"nearest_earlier_m", best_m},
                               {"nearest_earlier_deg", best_deg}});
  }
  writeText(out / "meta.json", meta.dump(1) + "\n");

  result.rgb_frames = n_rgb;
  result.depth_frames = n_depth;
  result.groundtruth_poses = gt.size();
  result.seconds_taken = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace ilslam::sim
