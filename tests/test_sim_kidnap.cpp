// Test data for the back end (issue 19): kidnapped cameras (`ilslam sim --kidnap`, presets kidnap_static /
// kidnap_walking) and the real fr2/desk path around the desk scene (preset loop_desk).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eval/kidnap_recovery.hpp"
#include "feature/orb_extractor.hpp"
#include "helpers/temp_dir.hpp"
#include "io/text_table.hpp"
#include "io/trajectory_io.hpp"
#include "io/tum_dataset.hpp"
#include "sim/camera_motion.hpp"
#include "sim/scene.hpp"
#include "sim/sequence.hpp"

using namespace ilslam;
using namespace ilslam::sim;
namespace fs = std::filesystem;

namespace {

std::vector<double> stamps(const fs::path& index) {
  std::vector<double> v;
  for (const auto& row : readTextTable(index)) v.push_back(std::stod(row.fields.at(0)));
  return v;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

double angleDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / M_PI;
}

// Runs `ilslam ARGS` and returns its first `error:` line ("" when there is none); status in `status`.
std::string errorLine(const std::string& args, int& status) {
  std::string out;
  status = test::runCommand(std::string(ILSLAM_CLI) + " " + args, out, true);
  const auto at = out.find("error: ");
  return at == std::string::npos ? "" : out.substr(at, out.find('\n', at) - at);
}

}  // namespace

TEST(SimKidnap, GapHasNoFramesAndTheCameraMovesOnMeanwhile) {
  SimOptions o;
  applyPreset("static_xyz", o);
  o.seconds = 1.0;
  o.frame_drop_prob = 0;
  o.clock_jitter_s = 0;
  o.rgb_sensor.enabled = false;  // exact renders: the same pose gives the same image
  o.depth_sensor.enabled = false;
  test::TempDir full, cut;
  renderSequence(o, full.path());
  o.kidnaps = parseKidnaps("0.31:0.4");  // not on a frame time: frames 10..21 (t = 0.333..0.7)
  const SimResult r = renderSequence(o, cut.path());

  const auto all = stamps(full.path() / "rgb.txt"), kept = stamps(cut.path() / "rgb.txt");
  const auto depth = stamps(cut.path() / "depth.txt");
  const double t0 = all.front();
  ASSERT_EQ(all.size(), 30u);
  EXPECT_EQ(kept.size(), 18u);
  EXPECT_EQ(r.rgb_frames, kept.size());
  for (double s : kept) EXPECT_FALSE(s - t0 >= 0.31 && s - t0 < 0.71) << s - t0;
  for (double s : depth) EXPECT_FALSE(s - t0 >= 0.31 && s - t0 < 0.71) << s - t0;
  EXPECT_EQ(depth.size(), 18u);
  // Exact TUM layout: the reader opens it, every rgb frame has its depth partner and loads.
  const auto ds = TumDataset::open(cut.path());
  EXPECT_EQ(ds.size(), 18u);
  EXPECT_EQ(ds.load(9).rgb.size(), cv::Size(640, 480));
  const std::string rgb_txt = test::readFile(cut.path() / "rgb.txt");
  EXPECT_EQ(rgb_txt.rfind("# color images\n# file: '", 0), 0u);
  // Ground truth at 100 Hz for every remaining frame (and through the gap): the same file as without the gap.
  const Trajectory gt = readTrajectory(cut.path() / "groundtruth.txt");
  EXPECT_EQ(test::readFile(cut.path() / "groundtruth.txt"), test::readFile(full.path() / "groundtruth.txt"));
  for (double s : kept) {
    const auto near = std::lower_bound(gt.begin(), gt.end(), s - 0.0051,
                                       [](const StampedPose& p, double t) { return p.timestamp < t; });
    ASSERT_NE(near, gt.end());
    EXPECT_LE(std::abs(near->timestamp - s), 0.0051) << s;
  }
  // The camera moved on during the gap: the first frame after it is the frame of the same stamp without the gap.
  const double after = r.gaps.at(0).first_stamp_after;
  EXPECT_NEAR(after - t0, 22.0 / 30, 1e-5);
  const std::string name = fmt::format("{:.6f}.png", after);
  EXPECT_EQ(test::readFile(cut.path() / "rgb" / name), test::readFile(full.path() / "rgb" / name));
  // meta.json lists the gap: times, stamps, what was cut, the jump.
  const auto meta = readJson(cut.path() / "meta.json");
  ASSERT_EQ(meta["kidnaps"].size(), 1u);
  const auto& k = meta["kidnaps"][0];
  EXPECT_DOUBLE_EQ(k["start_s"].get<double>(), 0.31);
  EXPECT_DOUBLE_EQ(k["end_s"].get<double>(), 0.71);
  EXPECT_DOUBLE_EQ(k["first_stamp_after"].get<double>(), after);
  EXPECT_DOUBLE_EQ(k["last_stamp_before"].get<double>(), r.gaps[0].last_stamp_before);
  EXPECT_EQ(k["rgb_frames_removed"].get<int>(), 12);
  EXPECT_EQ(k["depth_frames_removed"].get<int>(), 12);
  EXPECT_GT(k["jump_m"].get<double>(), 0.01);
  EXPECT_EQ(meta["settings"]["kidnaps"].size(), 1u);
  EXPECT_EQ(readJson(full.path() / "meta.json")["kidnaps"].size(), 0u);
}

TEST(SimKidnap, BadValuesAreClearErrors) {
  const std::pair<const char*, const char*> bad[] = {{"abc", "expected START:DURATION"},
                                                     {"5", "expected START:DURATION"},
                                                     {"5:x", "expected START:DURATION"},
                                                     {"5:2:1", "expected START:DURATION"},
                                                     {"-1:2", "START must be > 0"},
                                                     {"0:2", "START must be > 0"},
                                                     {"1:0", "DURATION must be > 0"},
                                                     {"1:-2", "DURATION must be > 0"},
                                                     {"nan:1", "finite"},
                                                     {"1:inf", "finite"},
                                                     {"1:2,2.5:1", "overlap"},
                                                     {"4:1,1:2,2.5:1", "overlap"},
                                                     {"1:2,3:1", "overlap"},
                                                     {"1:2,,5:1", "empty item"}};
  for (const auto& [text, needle] : bad) {
    try {
      parseKidnaps(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << text << ": " << e.what();
    }
  }
  EXPECT_EQ(parseKidnaps("").size(), 0u);
  const auto two = parseKidnaps("34:7, 22:6");  // sorted
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].start_s, 22);
  std::vector<Kidnap> late = {{5, 2}};
  EXPECT_THROW(validateKidnaps(late, 6.5), std::invalid_argument);
  EXPECT_NO_THROW(validateKidnaps(late, 7.5));

  // Through the command line: status 1 and one `error:` line, before anything is rendered.
  test::TempDir dir;
  const std::string out = " --out '" + (dir.path() / "seq").string() + "'";
  int status = 0;
  std::string line = errorLine("sim --preset static_xyz --seconds 3 --kidnap 2:2" + out, status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(line.find("kidnap 2:2"), std::string::npos) << line;
  EXPECT_NE(line.find("end of the sequence (3 s)"), std::string::npos) << line;
  line = errorLine("sim --preset static_xyz --seconds 3 --kidnap=-1:2" + out, status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(line.find("START must be > 0"), std::string::npos) << line;
  line = errorLine("sim --preset static_xyz --seconds 3 --kidnap 1:1 --kidnap 1.5:0.2" + out, status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(line.find("overlap"), std::string::npos) << line;
  line = errorLine("sim --preset static_xyz --seconds 3 --kidnap 1:nan" + out, status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(line.find("finite"), std::string::npos) << line;
  line = errorLine("sim --preset static_xyz --seconds 3 --kidnap 0.001:1" + out, status);  // cuts frame 0's pair
  EXPECT_EQ(status, 1);
  EXPECT_NE(line.find("no frame is left before the gap"), std::string::npos) << line;
  // The preset's gaps need the preset's length.
  line = errorLine("sim --preset kidnap_static --seconds 30" + out, status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(line.find("kidnap 34:7"), std::string::npos) << line;
  EXPECT_FALSE(fs::exists(dir.path() / "seq" / "rgb.txt"));
}

TEST(SimKidnap, PresetsComeBackToPlacesSeenBeforeTheGap) {
  for (const char* preset : {"kidnap_static", "kidnap_walking"}) {
    SimOptions o;
    applyPreset(preset, o);
    ASSERT_GE(o.kidnaps.size(), 1u) << preset;
    ASSERT_LE(o.kidnaps.size(), 3u) << preset;
    EXPECT_EQ(o.motion, "loop");
    EXPECT_NO_THROW(validateKidnaps(o.kidnaps, o.seconds)) << preset;
    const Scene scene = makeScene(o.scene, o.scene_seed);
    const auto motion = makeCameraMotion(o.motion, scene.camera_position, scene.look_at, o.jitter, o.seed);
    for (const auto& k : o.kidnaps) {
      const Eigen::Isometry3d before = motion->pose(k.start_s), after = motion->pose(k.end_s());
      // A kidnap, not a stutter: the view turns by far more than a tracker follows between two frames...
      EXPECT_GT(angleDeg(before, after), 60) << preset << " " << kidnapText(k);
      // ... into a place the camera saw before the gap (some earlier frame within 5 cm and 5 deg).
      double best_m = 1e9, best_deg = 1e9;
      for (double t = 0; t < k.start_s; t += 1.0 / 30) {
        const Eigen::Isometry3d T = motion->pose(t);
        const double m = (T.translation() - after.translation()).norm(), deg = angleDeg(T, after);
        if (m + deg / 57.3 < best_m + best_deg / 57.3) best_m = m, best_deg = deg;
      }
      EXPECT_LT(best_m, 0.05) << preset << " " << kidnapText(k);
      EXPECT_LT(best_deg, 5) << preset << " " << kidnapText(k);
    }
  }
}

TEST(SimDesk, LoopDeskFollowsTheRealPathThroughATexturedScene) {
  const fs::path reference = test::sharedDir() / "tum_reference";
  const fs::path real_gt = reference / "rgbd_dataset_freiburg2_desk" / "groundtruth.txt";
  if (test::sharedDir().empty() || !fs::exists(real_gt)) GTEST_SKIP() << "no fr2/desk ground truth in ../shared";
  SimOptions o;
  applyPreset("loop_desk", o);
  EXPECT_EQ(o.scene, "desk");
  EXPECT_GE(o.seconds, 60);
  EXPECT_LE(o.seconds, 100);
  o.tum_reference = reference;
  // Frames at 0, 15, ... 90 s only (3 each): the gaps between them are cut out, which the kidnap option allows.
  o.seconds = 90.1;
  o.kidnaps.clear();
  for (int k = 0; k < 6; ++k) o.kidnaps.push_back({15.0 * k + 0.1, 14.9});
  test::TempDir dir;
  const SimResult r = renderSequence(o, dir.path());
  EXPECT_TRUE(r.notes.empty() || r.notes.front().find("real camera path") == std::string::npos);
  EXPECT_LE(r.rgb_frames, 24u);
  // The real path in the frame of its own ground truth: the written ground truth is the real one.
  const Trajectory real = readTrajectory(real_gt), written = readTrajectory(dir.path() / "groundtruth.txt");
  const auto ds = TumDataset::open(dir.path());
  for (double t : {1.0, 47.0, 89.0}) {  // camera time t: t after the first frame, t after the real path's start
    const Eigen::Isometry3d a = interpolate(real, real.front().timestamp + t);
    const Eigen::Isometry3d w = interpolate(written, ds.record(0).rgb_stamp + t);
    EXPECT_LT((a.translation() - w.translation()).norm(), 1e-3) << t;
    EXPECT_LT(angleDeg(a, w), 0.1) << t;
  }
  const auto meta = readJson(dir.path() / "meta.json");
  EXPECT_NEAR(meta["settings"]["camera"]["fx"].get<double>(), 520.9, 0.1);  // fr2 intrinsics
  // Every sampled view along the path is textured scene: many ORB corners, most of the image with depth.
  const OrbExtractor orb;
  std::string figures;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const RgbdFrame f = ds.load(i);
    cv::Mat gray;
    cv::cvtColor(f.rgb, gray, cv::COLOR_BGR2GRAY);
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    orb.extract(gray, kps, desc);
    const int upper =
        static_cast<int>(std::count_if(kps.begin(), kps.end(), [](const cv::KeyPoint& k) { return k.pt.y < 240; }));
    // Corners found at the extractor's first FAST threshold (20), not with the lowered one of plain cells.
    const int strong =
        static_cast<int>(std::count_if(kps.begin(), kps.end(), [](const cv::KeyPoint& k) { return k.response >= 20; }));
    const double with_depth = static_cast<double>(cv::countNonZero(f.depth > 0)) / f.depth.total();
    figures += fmt::format("t={:.1f}: {} keypoints ({} upper half, {} with FAST score >= 20), depth {:.0f} %\n",
                           f.timestamp - ds.record(0).rgb_stamp, kps.size(), upper, strong, 100 * with_depth);
    EXPECT_GT(kps.size(), 500u) << f.timestamp;
    EXPECT_GT(upper, 150) << f.timestamp;
    EXPECT_GT(strong, 300) << f.timestamp;
    EXPECT_GT(with_depth, 0.6) << f.timestamp;
  }
  std::printf("%s", figures.c_str());
}

// The recovery of each gap counts from the first frame given after it, and only what happens before the next gap
// belongs to it; the error of a relocalised frame is that of the estimated motion since the last frame before the
// gap, so a relocalisation onto a copy of the place shows its offset whatever the global alignment.
TEST(KidnapRecovery, DelayCountsFromTheFirstFramePastTheGapUntilTheNextGap) {
  const double t0 = 100.0;
  std::vector<double> frames;
  for (int k = 0; k < 300; ++k) frames.push_back(t0 + k * 0.1);  // 30 s at 10 Hz
  const std::vector<FrameGap> gaps = {{20, 3}, {5, 2}};          // given out of order
  EXPECT_TRUE(insideGap(gaps, t0, t0 + 5.0));
  EXPECT_FALSE(insideGap(gaps, t0, t0 + 7.0));  // [start, end)
  std::erase_if(frames, [&](double s) { return insideGap(gaps, t0, s); });
  // The truth walks along x at 0.1 m/s; the estimate is the truth in another frame (rotated, shifted), except the
  // frame relocalised at 23.5 s, put 0.25 m off along the estimate's own y.
  const Eigen::Isometry3d frame = Eigen::Translation3d(1, 2, 3) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ());
  Trajectory truth, estimate;
  for (double s : frames) {
    const Eigen::Isometry3d T(Eigen::Translation3d(0.1 * (s - t0), 0, 0));
    truth.push_back(StampedPose::fromIsometry(s + 0.004, T));  // stamps of another clock, within 20 ms
    Eigen::Isometry3d E = frame * T;
    if (std::abs(s - (t0 + 23.5)) < 1e-6) E.translation() += frame.linear() * Eigen::Vector3d(0, 0.25, 0);
    estimate.push_back(StampedPose::fromIsometry(s, E));
  }
  // Gap 5:2 relocalises 0.3 s after frame 7.0; gap 20:3 starts a new map at 23.2 and relocalises at 23.5 (after a
  // relocalisation at 12 s that belongs to neither gap).
  const auto r = gapRecoveries(gaps, t0, frames, {t0 + 7.3, t0 + 12.0, t0 + 23.5}, {t0 + 23.2}, estimate, truth);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].gap.start_s, 5);
  ASSERT_TRUE(r[0].first_stamp_after && r[0].relocalised_after_s && r[0].relocalisation_error_m);
  EXPECT_NEAR(*r[0].first_stamp_after, t0 + 7.0, 1e-9);
  EXPECT_NEAR(*r[0].relocalised_after_s, 0.3, 1e-9);
  EXPECT_NEAR(*r[0].relocalisation_error_m, 0.0, 1e-9);
  EXPECT_FALSE(r[0].new_map_after_s);
  ASSERT_TRUE(r[1].relocalised_after_s && r[1].new_map_after_s && r[1].relocalisation_error_m);
  EXPECT_NEAR(*r[1].relocalised_after_s, 0.5, 1e-9);
  EXPECT_NEAR(*r[1].new_map_after_s, 0.2, 1e-9);
  EXPECT_NEAR(*r[1].relocalisation_error_m, 0.25, 1e-9);
  // No relocalisation after the second gap: none; without ground truth no error.
  const auto none = gapRecoveries(gaps, t0, frames, {t0 + 7.3}, {}, estimate, {});
  EXPECT_FALSE(none[1].relocalised_after_s);
  EXPECT_FALSE(none[0].relocalisation_error_m);
  // A gap at the very end has no frame after it.
  const auto end = gapRecoveries({{29.5, 1}}, t0, frames, {}, {}, {}, {});
  EXPECT_FALSE(end[0].first_stamp_after);
}
