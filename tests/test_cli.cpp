// The `ilslam` program as a user runs it: exit codes, output formats, error messages.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "helpers/temp_dir.hpp"
#include "io/association.hpp"

using namespace ilslam;

namespace {
std::string cli() { return std::string(ILSLAM_CLI); }
}  // namespace

TEST(Cli, EvalAteJsonHasExactlyTheDocumentedKeys) {
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  const auto root = shared / "tum_reference";
  std::string out;
  ASSERT_EQ(
      test::runCommand(cli() + " eval ate " + (root / "rgbd_dataset_freiburg1_xyz/groundtruth.txt").string() + " " +
                           (root / "published/fr1_xyz__rgbdslam__CameraTrajectory.txt").string() + " --json",
                       out),
      0);
  const auto j = nlohmann::json::parse(out);
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>{"max", "mean", "median", "min", "pairs", "rmse", "std"}));
  EXPECT_EQ(j["pairs"].get<int>(), 786);
  EXPECT_NEAR(j["rmse"].get<double>(), 0.013473, 1e-6);
}

TEST(Cli, EvalRpeJsonAndPlot) {
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  const auto root = shared / "tum_reference";
  test::TempDir dir;
  const auto svg = dir.path() / "rpe.svg";
  std::string out;
  ASSERT_EQ(test::runCommand(cli() + " eval rpe " + (root / "rgbd_dataset_freiburg2_desk/groundtruth.txt").string() +
                                 " " + (root / "published/fr2_desk__ORB-SLAM__CameraTrajectory.txt").string() +
                                 " --json --plot " + svg.string(),
                             out),
            0);
  const auto j = nlohmann::json::parse(out);
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>{"pairs", "rot_mean", "rot_rmse", "trans_mean", "trans_median", "trans_rmse",
                                            "trans_std"}));
  EXPECT_EQ(j["pairs"].get<int>(), 1998);
  std::ifstream in(svg);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("<polyline"), std::string::npos);
}

TEST(Cli, EvalAteTableAndPlot) {
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  const auto root = shared / "tum_reference";
  test::TempDir dir;
  std::string out;
  const auto svg = dir.path() / "ate.svg";
  ASSERT_EQ(
      test::runCommand(cli() + " eval ate " + (root / "rgbd_dataset_freiburg3_walking_xyz/groundtruth.txt").string() +
                           " " + (root / "published/walking_xyz__ORB-SLAM__KeyFrameTrajectory.txt").string() +
                           " --plot " + svg.string(),
                       out),
      0);
  EXPECT_NE(out.find("95 pose pairs"), std::string::npos) << out;
  EXPECT_NE(out.find("rmse       0.197323 m"), std::string::npos) << out;
  EXPECT_TRUE(std::filesystem::exists(svg));
}

TEST(Cli, AssociatePrintsAssociatePyLines) {
  test::TempDir dir;
  const auto rgb = dir.write("rgb.txt", "# rgb\n1.000000 rgb/1.png\n1.033000 rgb/2.png\n2.0 rgb/3.png\n");
  const auto depth = dir.write("depth.txt", "# depth\n1.004000 depth/1.png\n1.040000 depth/2.png\n");
  std::string out;
  ASSERT_EQ(test::runCommand(cli() + " associate " + rgb.string() + " " + depth.string(), out), 0);
  EXPECT_EQ(out, "1.000000 rgb/1.png 1.004000 depth/1.png\n1.033000 rgb/2.png 1.040000 depth/2.png\n");
}

TEST(Cli, BadInputGivesAnErrorNamingTheFileAndLine) {
  test::TempDir dir;
  const auto gt = dir.write("gt.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n3 0 0 0 0 0 0 1\n");
  const auto bad = dir.write("est.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n");
  std::string out;
  EXPECT_EQ(test::runCommand(cli() + " eval ate " + gt.string() + " " + bad.string(), out, true), 1);
  EXPECT_NE(out.find("est.txt:2: expected 8 values"), std::string::npos) << out;
  EXPECT_NE(test::runCommand(cli() + " eval ate " + gt.string() + " /nonexistent/est.txt", out, true), 0);
  EXPECT_NE(out.find("/nonexistent/est.txt"), std::string::npos) << out;
  EXPECT_NE(test::runCommand(cli() + " eval rpe " + gt.string() + " " + gt.string() + " --delta-unit km", out, true),
            0);
  EXPECT_NE(test::runCommand(cli() + " frobnicate", out, true), 0);
}

TEST(Cli, SimRejectsBadArgumentsWithAClearMessage) {
  test::TempDir dir;
  std::string out;
  EXPECT_EQ(test::runCommand(cli() + " sim --preset walking_sideways --out " + (dir.path() / "a").string(), out, true),
            1);
  EXPECT_NE(out.find("unknown preset 'walking_sideways' (known: walking_xyz"), std::string::npos) << out;
  EXPECT_EQ(test::runCommand(cli() + " sim --seconds 0 --out " + (dir.path() / "b").string(), out, true), 1);
  EXPECT_NE(out.find("seconds must be positive"), std::string::npos) << out;
  EXPECT_NE(test::runCommand(cli() + " sim --preset walking_xyz", out, true), 0);  // --out is required
  EXPECT_NE(out.find("--out"), std::string::npos) << out;
}

TEST(Cli, SimCloseDistanceSetsTheStandsAndTheDistancePeopleKeep) {
  if (test::sharedDir().empty()) GTEST_SKIP() << "../shared not found (person photos)";
  test::TempDir dir;
  std::string out;
  auto effects = [&](const std::string& name, const std::string& args) {
    const auto seq = dir.path() / name;
    EXPECT_EQ(test::runCommand(cli() + " sim --preset close_walkers --seconds 0.1 --out " + seq.string() + args, out),
              0)
        << out;
    std::ifstream in(seq / "meta.json");
    return nlohmann::json::parse(in)["settings"]["effects"];
  };
  const auto preset = effects("preset", ""), near = effects("near", " --close-distance 0.45");
  EXPECT_DOUBLE_EQ(preset["close_distance_m"][0].get<double>(), 0.8);  // the harder presets: in the sensor's range
  EXPECT_DOUBLE_EQ(preset["close_distance_m"][1].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(preset["keep_from_camera_m"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(near["close_distance_m"][0].get<double>(), 0.45);
  EXPECT_NEAR(near["close_distance_m"][1].get<double>(), 0.65, 1e-12);
  EXPECT_DOUBLE_EQ(near["keep_from_camera_m"].get<double>(), 0.45);
  EXPECT_EQ(
      test::runCommand(
          cli() + " sim --preset close_walkers --close-distance 0.1 --out " + (dir.path() / "bad").string(), out, true),
      1);
}

TEST(Cli, SimRendersAPresetWithPreview) {
  test::TempDir dir;
  std::string out;
  const auto seq = dir.path() / "seq";
  ASSERT_EQ(test::runCommand(cli() + " sim --preset static_xyz --seconds 0.2 --out " + seq.string() + " --preview " +
                                 (dir.path() / "p.png").string(),
                             out),
            0)
      << out;
  EXPECT_NE(out.find("rgb +"), std::string::npos) << out;
  EXPECT_TRUE(std::filesystem::exists(seq / "associations.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "p.png"));
}

TEST(Cli, RunWritesResultsAndSkipsUnreadableFrames) {
  test::TempDir dir;
  std::string out;
  const auto seq = dir.path() / "seq";
  ASSERT_EQ(test::runCommand(cli() + " sim --preset static_xyz --seconds 1.0 --out " + seq.string(), out), 0) << out;
  // Damage one image, as real recordings sometimes are.
  std::ifstream list(seq / "rgb.txt");
  std::string line, victim;
  for (int k = 0; std::getline(list, line); ++k)
    if (k == 12) victim = line.substr(line.find(' ') + 1);
  test::TempDir unused;
  std::ofstream(seq / victim, std::ios::trunc) << "not a png";
  const auto res = dir.path() / "res";
  ASSERT_EQ(test::runCommand(cli() + " run --dataset " + seq.string() + " --out " + res.string() + " --deterministic",
                             out, true),
            0)
      << out;
  EXPECT_NE(out.find("skipping frame"), std::string::npos) << out;
  EXPECT_NE(out.find("ATE RMSE"), std::string::npos) << out;
  for (const char* f : {"CameraTrajectory.txt", "KeyFrameTrajectory.txt", "stats.json", "settings.yaml"})
    EXPECT_TRUE(std::filesystem::exists(res / f)) << f;
  std::ifstream in(res / "stats.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* key : {"frames", "frames_tracked", "lost_events", "keyframes", "map_points", "peak_memory_mb"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* stage : {"extraction", "tracking", "frame"}) {
    EXPECT_TRUE(j["time_ms"][stage].contains("median")) << stage;
    EXPECT_TRUE(j["time_ms"][stage].contains("mean")) << stage;
  }
  EXPECT_EQ(j["frames_skipped"].get<int>(), 1);
  EXPECT_GE(j["frames_tracked"].get<int>(), j["frames"].get<int>() - 1);
  // With ground truth every loop and merge is judged (none here: a short run without a revisit), the counts in the
  // keys `ilslam bench` reads.
  EXPECT_EQ(j["loop"]["loop_errors"].size(), j["loop"]["loops_closed"].get<std::size_t>());
  EXPECT_EQ(j["loop"]["false_loops"].get<int>(), 0);
  EXPECT_EQ(j["atlas"]["merge_errors"].size(), j["atlas"]["maps_merged"].get<std::size_t>());
  EXPECT_EQ(j["atlas"]["wrong_merges"].get<int>(), 0);
  // The settings written can be read back as settings.
  ASSERT_EQ(
      test::runCommand(cli() + " run --dataset " + seq.string() + " --settings " + (res / "settings.yaml").string() +
                           " --out " + (dir.path() / "res2").string() + " --max-frames 5",
                       out, true),
      0)
      << out;
  EXPECT_NE(test::runCommand(cli() + " run --dataset " + (dir.path() / "nowhere").string(), out, true), 0);
  // --kidnap leaves a stretch out (0.4-0.6 s: about 6 frames at 30 Hz) and says how tracking came back after it.
  const auto cut = dir.path() / "cut";
  ASSERT_EQ(test::runCommand(cli() + " run --dataset " + seq.string() + " --out " + cut.string() +
                                 " --deterministic --kidnap 0.4:0.2",
                             out, true),
            0)
      << out;
  EXPECT_NE(out.find("kidnap 0.4:0.2: "), std::string::npos) << out;
  std::ifstream cut_in(cut / "stats.json");
  const auto c = nlohmann::json::parse(cut_in);
  EXPECT_GE(c["frames_cut"].get<int>(), 5);
  EXPECT_LE(c["frames_cut"].get<int>(), 7);
  EXPECT_EQ(c["frames"].get<int>() + c["frames_cut"].get<int>() + c["frames_skipped"].get<int>(),
            j["frames"].get<int>() + j["frames_skipped"].get<int>());
  ASSERT_EQ(c["kidnaps"].size(), 1u);
  EXPECT_EQ(c["kidnaps"][0]["start_s"].get<double>(), 0.4);
  EXPECT_TRUE(c["kidnaps"][0]["first_stamp_after"].is_number());
  for (const char* bad : {"0.4", "0.4:-1", "0:1", "nan:1"}) {
    EXPECT_EQ(test::runCommand(cli() + " run --dataset " + seq.string() + " --out " + cut.string() + " --kidnap " + bad,
                               out, true),
              1)
        << bad;
    EXPECT_NE(out.find("error: "), std::string::npos) << bad << ": " << out;
    EXPECT_NE(out.find("kidnap"), std::string::npos) << bad << ": " << out;
  }
}

TEST(Cli, RunWritesModesPicturesAndLineStatsAndCalibrateAwareWritesSettings) {
  test::TempDir dir;
  std::string out;
  const auto seq = dir.path() / "seq";
  ASSERT_EQ(test::runCommand(cli() + " sim --preset lowtex_walking --seconds 1.0 --out " + seq.string(), out), 0)
      << out;
  const auto res = dir.path() / "res";
  ASSERT_EQ(test::runCommand(cli() + " run --dataset " + seq.string() + " --out " + res.string() +
                                 " --deterministic --lines always --save-frames 10 --detections " +
                                 (seq / "detections.txt").string(),
                             out, true),
            0)
      << out;
  // modes.txt: a header, then `timestamp Q mode` for every frame.
  std::ifstream modes(res / "modes.txt");
  std::string line;
  std::getline(modes, line);
  EXPECT_EQ(line.rfind("#", 0), 0u) << line;
  int n = 0;
  while (std::getline(modes, line)) {
    std::istringstream ss(line);
    double t = 0, q = -1;
    std::string mode, extra;
    ASSERT_TRUE(static_cast<bool>(ss >> t >> q >> mode)) << line;
    EXPECT_FALSE(ss >> extra) << line;
    EXPECT_GT(t, 1e9);
    EXPECT_GE(q, 0.0);
    EXPECT_EQ(mode, "point_line");  // --lines always
    ++n;
  }
  std::ifstream in(res / "stats.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(n, j["frames"].get<int>());
  EXPECT_DOUBLE_EQ(j["lines"]["point_line_share"].get<double>(), 1.0);
  EXPECT_EQ(j["lines"]["use"].get<std::string>(), "always");
  EXPECT_GT(j["lines"]["extracted_per_point_line_frame"].get<double>(), 5.0);
  EXPECT_GT(j["lines"]["map_lines"].get<int>(), 0);
  int pictures = 0;
  for (const auto& e : std::filesystem::directory_iterator(res / "frames")) pictures += e.path().extension() == ".png";
  EXPECT_EQ(pictures, (n + 9) / 10);
  // calibrate-aware on the same sequence: the minima, written as a lines: map that loads as settings.
  const auto cal = dir.path() / "aware.yaml";
  ASSERT_EQ(test::runCommand(cli() + " calibrate-aware --dataset " + seq.string() + " --detections " +
                                 (seq / "detections.txt").string() + " --out " + cal.string(),
                             out, true),
            0)
      << out;
  std::ifstream cf(cal);
  const std::string text((std::istreambuf_iterator<char>(cf)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("lines:\n  c_base: "), std::string::npos) << text;
  EXPECT_NE(text.find("\n  threshold: "), std::string::npos) << text;
  EXPECT_NE(test::runCommand(cli() + " run --dataset " + seq.string() + " --lines sometimes", out, true), 0);
  EXPECT_NE(out.find("never"), std::string::npos) << out;
}

TEST(Cli, CalibrateAwareOverSeveralDatasetsCalibratesOnAllTheirFrames) {
  // The paper calibrates c_base and th over several stable sequences (fr3/sitting_static, Bonn synchronous 1 and 2):
  // one calibration over all their frames, so c_base is the smaller of the two sequences' own and the threshold is
  // taken with it. Textured office and plain walls: different keypoint counts per cell.
  test::TempDir dir;
  std::string out;
  const auto office = dir.path() / "office", lowtex = dir.path() / "lowtex";
  ASSERT_EQ(test::runCommand(
                cli() + " sim --scene office --actors none --motion xyz --seconds 0.4 --out " + office.string(), out),
            0)
      << out;
  ASSERT_EQ(test::runCommand(
                cli() + " sim --scene lowtex --actors none --motion xyz --seconds 0.4 --out " + lowtex.string(), out),
            0)
      << out;
  const auto settings = dir.path() / "points.yaml";
  std::ofstream(settings) << "camera:\n  fx: 535.4\n  fy: 539.2\n  cx: 320.1\n  cy: 247.6\n  depth_factor: 5000\n"
                          << "dynamic:\n  enabled: false\n";  // the sim's fr3 camera; nothing moves: no detector
  struct Calibration {
    double c_base = 0, threshold = 0;
    int frames = 0;
  };
  auto calibrate = [&](const std::string& datasets) {
    Calibration c;
    const auto file = dir.path() / "aware.yaml";
    EXPECT_EQ(test::runCommand(cli() + " calibrate-aware " + datasets + " --settings " + settings.string() + " --out " +
                                   file.string(),
                               out, true),
              0)
        << out;
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("#", 0) == 0) c.frames = std::stoi(line.substr(line.find('(') + 1));
      if (line.find("c_base:") != std::string::npos) c.c_base = std::stod(line.substr(line.find(':') + 1));
      if (line.find("threshold:") != std::string::npos) c.threshold = std::stod(line.substr(line.find(':') + 1));
    }
    return c;
  };
  const Calibration a = calibrate("--dataset " + office.string()), b = calibrate("--dataset " + lowtex.string()),
                    both = calibrate("--dataset " + office.string() + " --dataset " + lowtex.string());
  ASSERT_GT(a.frames, 0);
  ASSERT_GT(b.frames, 0);
  EXPECT_EQ(both.frames, a.frames + b.frames);
  ASSERT_NE(a.c_base, b.c_base) << "the scenes should differ in keypoints per cell";
  EXPECT_NEAR(both.c_base, std::min(a.c_base, b.c_base), 1e-3);
  // The threshold is the smallest Q with the common c_base: no higher than that of the sequence that set c_base
  // (the other sequence's frames score higher with a smaller c_base than with their own).
  const Calibration& setter = a.c_base < b.c_base ? a : b;
  EXPECT_LE(both.threshold, setter.threshold + 1e-4);
  // Detections belong to one dataset.
  EXPECT_EQ(test::runCommand(cli() + " calibrate-aware --dataset " + office.string() + " --dataset " + lowtex.string() +
                                 " --detections " + (office / "detections.txt").string(),
                             out, true),
            1);
  EXPECT_NE(out.find("one dataset"), std::string::npos) << out;
}

TEST(Cli, DetectWritesDetectionsThatRunReadsAndReportsFoundReferenceObjects) {
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  test::TempDir dir;
  std::string out;
  const auto seq = dir.path() / "seq";
  // Photo billboards only: people the real detector recognises.
  ASSERT_EQ(test::runCommand(
                cli() + " sim --preset walking_static --people billboard --seconds 0.5 --out " + seq.string(), out),
            0)
      << out;
  const auto dets = dir.path() / "yolo.txt";
  ASSERT_EQ(test::runCommand(cli() + " detect --dataset " + seq.string() + " --out " + dets.string() + " --reference " +
                                 (seq / "detections.txt").string(),
                             out, true),
            0)
      << out;
  const auto at = out.find("reference objects found (IoU >= 0.5): ");
  ASSERT_NE(at, std::string::npos) << out;
  int found = 0, total = 0;
  ASSERT_EQ(std::sscanf(out.c_str() + at, "reference objects found (IoU >= 0.5): %d of %d", &found, &total), 2) << out;
  EXPECT_GT(total, 0);
  EXPECT_GE(found, total / 2) << out;
  EXPECT_FALSE(std::filesystem::exists(dets.string() + ".part"));
  // The file is what `run --detections` reads.
  ASSERT_EQ(test::runCommand(cli() + " run --dataset " + seq.string() + " --out " + (dir.path() / "res").string() +
                                 " --lines never --detections " + dets.string(),
                             out, true),
            0)
      << out;
  // A model that is not there: an error naming it, nothing written.
  EXPECT_EQ(test::runCommand(cli() + " detect --dataset " + seq.string() + " --out " + (dir.path() / "x.txt").string() +
                                 " --model " + (dir.path() / "none.onnx").string(),
                             out, true),
            1);
  EXPECT_NE(out.find("none.onnx"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.txt"));
}
