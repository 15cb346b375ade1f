// Bad input found by trying it (issue 18): each test is one input that crashed the program, made it succeed
// silently, or made it print a library's raw message. The program must exit with status 1 and one `error:` line
// that names the file (and line, or key) at fault. Also: interruption (SIGINT / SIGTERM during `run`) and stress of
// the System API (start/track/shutdown cycles, odd frames).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "dynamic/yolo_v8.hpp"
#include "feature/orb_extractor.hpp"
#include "helpers/temp_dir.hpp"
#include "ilslam/system.hpp"
#include "io/association.hpp"
#include "io/atomic_file.hpp"
#include "io/trajectory_io.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

std::string cli() { return std::string(ILSLAM_CLI); }

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Runs the command with stderr merged; returns the status.
int run(const std::string& args, std::string& out) { return test::runCommand(cli() + " " + args, out, true); }

// The failure every bad input must give: status 1 and an `error:` line containing each of `needles`.
::testing::AssertionResult failsWith(const std::string& args, std::initializer_list<std::string> needles) {
  std::string out;
  const int status = run(args, out);
  if (status != 1)
    return ::testing::AssertionFailure() << "status " << status << " (expected 1) for: " << args << "\n" << out;
  const auto at = out.find("error: ");
  if (at == std::string::npos) return ::testing::AssertionFailure() << "no 'error: ' line for: " << args << "\n" << out;
  const std::string line = out.substr(at, out.find('\n', at) - at);
  for (const auto& n : needles)
    if (line.find(n) == std::string::npos)
      return ::testing::AssertionFailure()
             << "the error line lacks '" << n << "': " << line << "\n(for: " << args << ")";
  return ::testing::AssertionSuccess();
}

// A textured random image: enough FAST corners for tracking to start.
cv::Mat texture(cv::Size size, unsigned seed) {
  cv::Mat small(size.height / 8, size.width / 8, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(small, cv::RNG::UNIFORM, 0, 256);
  cv::Mat img;
  cv::resize(small, img, size, 0, 0, cv::INTER_NEAREST);
  return img;
}

// A TUM-layout folder of `frames` frames of 640x480 (fr3's size), written by OpenCV; rgb/depth images as given.
struct Frames {
  int rgb_type = CV_8UC3, depth_type = CV_16UC1;
  cv::Size rgb_size{640, 480}, depth_size{640, 480};
};
fs::path writeSequence(const test::TempDir& dir, const std::string& name, int frames, const Frames& how = {}) {
  const fs::path seq = dir.path() / name;
  fs::create_directories(seq / "rgb");
  fs::create_directories(seq / "depth");
  std::ofstream rgb(seq / "rgb.txt"), depth(seq / "depth.txt");
  for (int i = 0; i < frames; ++i) {
    const double t = 1000.0 + i / 30.0;
    const std::string file = std::to_string(i) + ".png";
    cv::Mat img = texture(how.rgb_size, i + 1);
    if (how.rgb_type == CV_16UC3) img.convertTo(img, CV_16UC3, 256.0);
    cv::imwrite((seq / "rgb" / file).string(), img);
    cv::Mat d(how.depth_size, how.depth_type, cv::Scalar(how.depth_type == CV_16UC1 ? 7500 : 150));
    cv::imwrite((seq / "depth" / file).string(), d);
    rgb << std::fixed << t << " rgb/" << file << "\n";
    depth << std::fixed << t << " depth/" << file << "\n";
  }
  return seq;
}

// A rendered sim sequence shared by the tests that need trackable frames (rendered once per test program).
const fs::path& simSequence() {
  static test::TempDir dir;
  static const fs::path seq = [] {
    const fs::path p = dir.path() / "sim";
    std::string out;
    if (test::runCommand(cli() + " sim --preset static_xyz --seconds 3 --out " + q(p), out, true) != 0)
      throw std::runtime_error("sim failed: " + out);
    return p;
  }();
  return seq;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// Crashes

TEST(BadInput, SimClockWithNanOrInfStampIsAnErrorNotACrash) {
  test::TempDir dir;
  for (const char* stamp : {"nan", "inf"}) {
    const auto clock =
        dir.write(std::string("clock_") + stamp + ".txt",
                  std::string("1.0 rgb/a.png 1.0 depth/a.png\n") + stamp + " rgb/b.png 1.1 depth/b.png\n");
    EXPECT_TRUE(
        failsWith("sim --preset walking_xyz --seconds 0.2 --clock " + q(clock) + " --out " + q(dir.path() / stamp),
                  {clock.filename().string() + ":2:", "finite"}));
  }
}

TEST(BadInput, NonYoloV8ModelIsAClearErrorWithEitherBackend) {
  // YOLOX's head is candidates x 85: read as YOLOv8 it has 3545 "classes", and an empty class filter read class
  // names past the 80 COCO ones. Through OpenCV it gave garbage boxes with status 0.
  const auto yolox = test::sharedModel("yolox_nano_416.onnx");
  if (yolox.empty()) GTEST_SKIP() << "shared yolox model not found";
  test::TempDir dir;
  const auto seq = writeSequence(dir, "seq", 2);
  std::vector<std::string> backends{"opencv"};
  if (onnxRuntimeAvailable()) backends.push_back("onnxruntime");
  for (const auto& backend : backends)
    EXPECT_TRUE(failsWith("detect --dataset " + q(seq) + " --out " + q(dir.path() / "d.txt") + " --model " + q(yolox) +
                              " --detector-backend " + backend,
                          {"yolox_nano_416.onnx", "YOLOv8"}))
        << backend;
  EXPECT_FALSE(fs::exists(dir.path() / "d.txt"));
  // The library, with no class filter (every class): an exception, not a read past the class names.
  YoloSettings y;
  y.model = yolox;
  y.backend = "opencv";
  EXPECT_THROW(YoloV8Detector{y}, std::runtime_error);
}

// ---------------------------------------------------------------------------------------------------------------
// Silent success

TEST(BadInput, SequenceWhoseEveryFrameIsUnreadableFails) {
  test::TempDir dir;
  struct Case {
    const char* name;
    Frames how;
  };
  Frames depth8, rgb16, mismatch, wrong_camera;
  depth8.depth_type = CV_8UC1;
  rgb16.rgb_type = CV_16UC3;
  mismatch.depth_size = {320, 240};
  wrong_camera.rgb_size = wrong_camera.depth_size = {320, 240};  // fr3 is 640x480
  for (const Case& c :
       {Case{"depth8", depth8}, Case{"rgb16", rgb16}, Case{"mismatch", mismatch}, Case{"wrong_camera", wrong_camera}}) {
    const auto seq = writeSequence(dir, c.name, 3, c.how);
    EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(seq) + " --out " + q(dir.path() / "res"),
                          {"none of the 3 frames could be read", "/0.png"}))
        << c.name;
  }
  const auto missing = writeSequence(dir, "missing", 3);
  fs::remove_all(missing / "rgb");
  EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(missing) + " --out " + q(dir.path() / "res"),
                        {"none of the 3 frames could be read", "not found"}));
}

TEST(BadInput, ImageOfTheWrongSizeNamesTheImage) {
  test::TempDir dir;
  Frames small;
  small.rgb_size = small.depth_size = {320, 240};
  const auto seq = writeSequence(dir, "seq", 2, small);
  std::string out;
  EXPECT_EQ(run("run --no-dynamic --dataset " + q(seq) + " --out " + q(dir.path() / "res"), out), 1);
  EXPECT_NE(out.find("rgb/0.png: image is 320x240 but the camera's images are 640x480"), std::string::npos) << out;
}

TEST(BadInput, AssociationsWithNanOrInfStampsAreAnErrorWithFileAndLine) {
  test::TempDir dir;
  const auto seq = writeSequence(dir, "seq", 2);
  for (const char* stamp : {"nan", "-inf"}) {
    const auto assoc =
        dir.write(std::string("assoc_") + stamp + ".txt", std::string("1000.0 rgb/0.png 1000.0 depth/0.png\n") +
                                                              "1000.1 rgb/1.png " + stamp + " depth/1.png\n");
    EXPECT_TRUE(failsWith(
        "run --no-dynamic --dataset " + q(seq) + " --associations " + q(assoc) + " --out " + q(dir.path() / "res"),
        {assoc.filename().string() + ":2:", "finite"}));
  }
}

TEST(BadInput, EmptyOutFolderIsAnError) {
  test::TempDir dir;
  const auto seq = writeSequence(dir, "seq", 2);
  EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(seq) + " --out ''", {"--out"}));
  EXPECT_TRUE(failsWith("detect --dataset " + q(seq) + " --out ''", {"--out"}));
}

TEST(BadInput, NegativeMaxFramesIsAnErrorNotAllFrames) {
  test::TempDir dir;
  const auto seq = writeSequence(dir, "seq", 2);
  EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(seq) + " --max-frames -1 --out " + q(dir.path() / "r"),
                        {"--max-frames"}));
  EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(seq) + " --save-frames -2 --out " + q(dir.path() / "r"),
                        {"--save-frames"}));
  EXPECT_FALSE(fs::exists(dir.path() / "r" / "stats.json"));
}

TEST(BadInput, EvalWithHugeCoordinatesIsAnErrorNotInfRmse) {
  test::TempDir dir;
  std::string gt, est;
  for (int i = 0; i < 10; ++i) {
    gt += std::to_string(i) + " " + std::to_string(1e200 * (i + 1)) + " 0 0 0 0 0 1\n";
    est += std::to_string(i) + " 0 " + std::to_string(-1e200 * (i + 1)) + " 0 0 0 0 1\n";
  }
  const auto g = dir.write("gt.txt", gt), e = dir.write("est.txt", est);
  EXPECT_TRUE(failsWith("eval ate " + q(g) + " " + q(e), {"est.txt", "not finite"}));
  EXPECT_TRUE(failsWith("eval rpe " + q(g) + " " + q(e) + " --delta 1 --delta-unit f", {"est.txt", "not finite"}));
}

TEST(BadInput, MetaJsonThatDoesNotParseIsAnErrorNamingIt) {
  test::TempDir dir;
  const auto seq = writeSequence(dir, "seq", 2);
  dir.write("seq/meta.json", "{\n  \"settings\": {\"camera\": \n");
  EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(seq) + " --out " + q(dir.path() / "r"),
                        {"meta.json:", "not valid JSON"}));
  // A value of the wrong type (nlohmann's type_error before) and a width beyond int (-2147483648 before).
  dir.write("seq/meta.json", R"({"settings": {"camera": {"width": "640"}}})");
  EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(seq) + " --out " + q(dir.path() / "r"),
                        {"meta.json", "settings.camera.width"}));
  dir.write("seq/meta.json", R"({"settings": {"camera": {"width": 1e12}}})");
  EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(seq) + " --out " + q(dir.path() / "r"),
                        {"meta.json", "settings.camera.width"}));
  // A number beyond double: nlohmann's out_of_range.406 escaped as a foreign exception (found by fuzz_meta_json).
  dir.write("seq/meta.json", R"({"generator": 5227460565e722222232222222222})");
  EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(seq) + " --out " + q(dir.path() / "r"),
                        {"meta.json", "not valid JSON", "number overflow"}));
}

// ---------------------------------------------------------------------------------------------------------------
// Raw library messages

TEST(BadInput, CommandLineErrorsAreErrorLinesWithStatus1) {
  // CLI11 printed its own text and exited with 104..114.
  EXPECT_TRUE(failsWith("frobnicate", {}));
  EXPECT_TRUE(failsWith("run", {"--dataset"}));
  EXPECT_TRUE(failsWith("eval ate only_one_file.txt", {}));
  test::TempDir dir;
  const auto a = dir.write("a.txt", "1.0 rgb/1.png\n"), b = dir.write("b.txt", "1.0 depth/1.png\n");
  EXPECT_TRUE(failsWith("associate " + q(a) + " " + q(b) + " --max-difference abc", {"--max-difference"}));
  EXPECT_TRUE(failsWith("eval rpe a b --delta-unit km", {}));
  std::string out;
  EXPECT_EQ(run("--help", out), 0) << out;
  EXPECT_NE(out.find("Subcommands"), std::string::npos) << out;
  EXPECT_EQ(run("run --help", out), 0) << out;
  EXPECT_EQ(run("--version", out), 0) << out;
}

TEST(BadInput, OrbExtractorRejectsBadSettingsWithItsOwnMessage) {
  // Before: OpenCV assertions from cv::resize (a pyramid level of 0 pixels) or a division by log(inf).
  auto message = [](OrbSettings s) {
    try {
      OrbExtractor e(s);
    } catch (const std::invalid_argument& ex) {
      return std::string(ex.what());
    }
    return std::string("no exception");
  };
  OrbSettings s;
  s.levels = 100;
  EXPECT_NE(message(s).find("orb: levels"), std::string::npos) << message(s);
  s = {};
  s.scale_factor = INFINITY;
  EXPECT_NE(message(s).find("orb: scale_factor"), std::string::npos) << message(s);
  s = {};
  s.scale_factor = NAN;
  EXPECT_NE(message(s).find("orb: scale_factor"), std::string::npos) << message(s);
  s = {};
  s.fast_threshold = -1;
  EXPECT_NE(message(s).find("orb: fast_threshold"), std::string::npos) << message(s);
  // The most levels allowed on the smallest images: coarse levels are left empty instead of resized to nothing.
  s = {};
  s.levels = 32;
  OrbExtractor e(s);
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc, gray;
  cv::cvtColor(texture({64, 48}, 3), gray, cv::COLOR_BGR2GRAY);
  EXPECT_NO_THROW(e.extract(gray, kps, desc));
}

TEST(BadInput, DetectorRejectsBadSettingsWithItsOwnMessage) {
  // Before: an NMS assertion for a negative confidence, ONNX Runtime's shape text for input size 33.
  const auto model = test::sharedModel("yolov8n_deq_fp32_320.onnx");
  if (model.empty()) GTEST_SKIP() << "shared model not found";
  auto message = [&](YoloSettings y) {
    y.model = model;
    try {
      YoloV8Detector d(y);
    } catch (const std::exception& ex) {
      return std::string(ex.what());
    }
    return std::string("no exception");
  };
  YoloSettings y;
  y.confidence = -0.5f;
  EXPECT_NE(message(y).find("confidence"), std::string::npos) << message(y);
  y = {};
  y.input_size = 33;
  EXPECT_NE(message(y).find("input_size"), std::string::npos) << message(y);
  y = {};
  y.nms_iou = NAN;
  EXPECT_NE(message(y).find("nms_iou"), std::string::npos) << message(y);
  // A size the model was not exported for: the model's name and the size, whichever backend refuses it.
  y = {};
  y.input_size = 640;
  y.backend = onnxRuntimeAvailable() ? "onnxruntime" : "opencv";
  const std::string m = message(y);
  if (m != "no exception") {
    EXPECT_NE(m.find("yolov8n_deq_fp32_320.onnx"), std::string::npos) << m;
  }
}

// Settings values: SystemSettings::load is being rewritten into the settings module (issue 18, "one declaration
// per setting"); these tests state what it must do and fail until it does: status 1, an `error:` line naming the
// settings file and the key.
class BadSettings : public ::testing::Test {
 protected:
  ::testing::AssertionResult rejects(const std::string& yaml, const std::string& key) {
    const auto file = dir_.write("bad.yaml", "camera:\n  fx: 535.4\n  fy: 539.2\n  cx: 320.1\n  cy: 247.6\n" + yaml);
    return failsWith("run --dataset " + q(simSequence()) + " --settings " + q(file) + " --max-frames 2 --out " +
                         q(dir_.path() / "res"),
                     {"bad.yaml", key});
  }
  test::TempDir dir_;
};

TEST_F(BadSettings, OrbLevels100) { EXPECT_TRUE(rejects("orb:\n  levels: 100\n", "orb.levels")); }
TEST_F(BadSettings, OrbScaleFactorInf) { EXPECT_TRUE(rejects("orb:\n  scale_factor: .inf\n", "orb.scale_factor")); }
TEST_F(BadSettings, NegativeDetectorConfidence) {
  EXPECT_TRUE(rejects("detector:\n  confidence: -0.5\n", "detector.confidence"));
}
TEST_F(BadSettings, DetectorInputSize33) {
  EXPECT_TRUE(rejects("detector:\n  input_size: 33\n", "detector.input_size"));
}
TEST_F(BadSettings, CameraWidth1e12) { EXPECT_TRUE(rejects("  width: 1e12\n", "camera.width")); }
TEST_F(BadSettings, NanValue) {
  EXPECT_TRUE(rejects("rgbd:\n  virtual_baseline_m: .nan\n", "rgbd.virtual_baseline_m"));
}
TEST_F(BadSettings, TypoKey) { EXPECT_TRUE(rejects("orb:\n  featurs: 500\n", "orb.featurs")); }
TEST_F(BadSettings, YamlTypeErrorOfAnOrbSlamKey) {
  EXPECT_TRUE(rejects("ORBextractor.nLevels: eight\n", "ORBextractor.nLevels"));
}
TEST_F(BadSettings, CameraNameThatIsAMap) { EXPECT_TRUE(rejects("  name: {a: 1}\n", "camera.name")); }
TEST_F(BadSettings, ScalarClassesMeanThatOneClassOrAnError) {
  // `classes: person` iterated as a sequence was empty, i.e. "every class". Either reading is fine but that one.
  const auto file = dir_.write("classes.yaml",
                               "camera:\n  fx: 535.4\n  fy: 539.2\n  cx: 320.1\n  cy: 247.6\n"
                               "dynamic:\n  classes: person\n");
  std::string out;
  const int status = run("run --no-dynamic --dataset " + q(simSequence()) + " --settings " + q(file) +
                             " --max-frames 2 --out " + q(dir_.path() / "res"),
                         out);
  if (status == 0) {
    const std::string written = readAll(dir_.path() / "res" / "settings.yaml");
    EXPECT_NE(written.find("classes: [\"person\"]"), std::string::npos) << written;
  } else {
    EXPECT_EQ(status, 1) << out;
    EXPECT_NE(out.find("error: "), std::string::npos) << out;
    EXPECT_NE(out.find("dynamic.classes"), std::string::npos) << out;
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Output and resources

TEST(BadInput, MalformedGroundTruthIsReportedBeforeTheRun) {
  test::TempDir dir;
  // Every frame unreadable too: if the ground truth were read after the run, that would be the error reported.
  Frames depth8;
  depth8.depth_type = CV_8UC1;
  const auto seq = writeSequence(dir, "seq", 3, depth8);
  dir.write("seq/groundtruth.txt", "# gt\n1000.0 0 0 0 0 0 0 1\n1000.1 0 0\n");
  std::string out;
  EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(seq) + " --out " + q(dir.path() / "res"),
                        {"groundtruth.txt:3:", "expected 8 values"}));
  run("run --no-dynamic --dataset " + q(seq) + " --out " + q(dir.path() / "res"), out);
  EXPECT_EQ(out.find("skipping frame"), std::string::npos) << out;
}

TEST(BadInput, EarlierResultsDoNotStayLookingCurrent) {
  test::TempDir dir;
  const auto res = dir.path() / "res";
  for (const char* f : {"CameraTrajectory.txt", "KeyFrameTrajectory.txt", "stats.json", "modes.txt", "settings.yaml",
                        "frames/000000_point.png"})
    dir.write("res/" + std::string(f), "from an earlier run\n");
  dir.write("res/notes.txt", "the user's own file\n");
  Frames rgb16;
  rgb16.rgb_type = CV_16UC3;
  const auto seq = writeSequence(dir, "seq", 3, rgb16);
  EXPECT_TRUE(failsWith("run --no-dynamic --dataset " + q(seq) + " --out " + q(res), {"none of the 3 frames"}));
  for (const char* f : {"CameraTrajectory.txt", "KeyFrameTrajectory.txt", "stats.json", "modes.txt", "settings.yaml",
                        "frames/000000_point.png"})
    EXPECT_FALSE(fs::exists(res / f)) << f;
  EXPECT_TRUE(fs::exists(res / "notes.txt"));
}

TEST(BadInput, FilesAreReplacedThroughATemporaryFile) {
  test::TempDir dir;
  const auto file = dir.path() / "out" / "stats.json";
  writeFileAtomically(file, "first\n");
  writeFileAtomically(file, "second\n");
  EXPECT_EQ(readAll(file), "second\n");
  // A target that cannot be replaced (a folder): an error naming it, the temporary file gone.
  fs::create_directories(dir.path() / "out" / "busy");
  dir.write("out/busy/x", "x");
  EXPECT_THROW(writeFileAtomically(dir.path() / "out" / "busy", "text"), std::runtime_error);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path() / "out")) files += e.is_regular_file();
  EXPECT_EQ(files, 1) << "a temporary file was left";
  // Trajectories go the same way.
  writeTrajectory(dir.path() / "out" / "t.txt", {StampedPose::fromIsometry(1.0, Eigen::Isometry3d::Identity())}, "c");
  EXPECT_EQ(readTrajectory(dir.path() / "out" / "t.txt").size(), 1u);
}

TEST(BadInput, AssociateWithAHugeMaxDifferenceIsNotQuadratic) {
  // 3 GB in 30 s on 200k stamps before: every pair within the window was a candidate.
  test::TempDir dir;
  std::string a, b;
  for (int i = 0; i < 100000; ++i) {
    a += std::to_string(1000.0 + i / 30.0) + " rgb/" + std::to_string(i) + ".png\n";
    b += std::to_string(1000.01 + i / 30.0) + " depth/" + std::to_string(i) + ".png\n";
  }
  const auto fa = dir.write("a.txt", a), fb = dir.write("b.txt", b);
  const auto t0 = std::chrono::steady_clock::now();
  std::string out;
  ASSERT_EQ(test::runCommand(
                "timeout 120 " + cli() + " associate " + q(fa) + " " + q(fb) + " --max-difference 1e9 | wc -l", out),
            0);
  EXPECT_EQ(std::stoi(out), 100000);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60.0);
}

TEST(BadInput, AssociationMatchesTheAllPairsRuleForAnyMaxDifference) {
  // The neighbour heap must give associate.py's greedy result: all pairs sorted by (|dt|, a, b), taken in order.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    std::uniform_int_distribution<int> count(0, 30), tick(0, 60);
    std::set<double> sa, sb;
    const int na = count(rng), nb = count(rng);
    for (int k = 0; k < na; ++k) sa.insert(tick(rng) * 0.01);  // a coarse grid: many equal differences (ties)
    for (int k = 0; k < nb; ++k) sb.insert(tick(rng) * 0.01);
    std::vector<double> a(sa.begin(), sa.end()), b(sb.begin(), sb.end());
    std::shuffle(a.begin(), a.end(), rng);
    std::shuffle(b.begin(), b.end(), rng);
    const double max_difference = trial % 3 == 0 ? 1e9 : trial % 3 == 1 ? 0.025 : 0.1;
    const double offset = trial % 5 == 0 ? 0.01 : 0.0;
    std::vector<std::tuple<double, double, double, std::size_t, std::size_t>> all;
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t j = 0; j < b.size(); ++j) {
        const double d = std::abs(a[i] - (b[j] + offset));
        if (d < max_difference) all.emplace_back(d, a[i], b[j], i, j);
      }
    std::sort(all.begin(), all.end());
    std::vector<char> ua(a.size(), 0), ub(b.size(), 0);
    std::vector<std::pair<double, double>> expected, got;
    for (auto [d, x, y, i, j] : all)
      if (!ua[i] && !ub[j]) ua[i] = ub[j] = 1, expected.emplace_back(x, y);
    std::sort(expected.begin(), expected.end());
    for (auto [i, j] : associateStamps(a, b, {max_difference, offset})) got.emplace_back(a[i], b[j]);
    ASSERT_EQ(got, expected) << "trial " << trial;
  }
}

TEST(BadInput, AssociateRefusesEndlessAndBinaryFiles) {
  test::TempDir dir;
  const auto b = dir.write("b.txt", "1.0 depth/1.png\n");
  std::string out;
  // /dev/zero never ends and has no line end: it was read until memory ran out.
  const int status = test::runCommand("timeout 30 " + cli() + " associate /dev/zero " + q(b), out, true);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("error: /dev/zero: expected a regular file"), std::string::npos) << out;
  const auto binary = dir.write("long.txt", std::string(200000, 'x'));
  EXPECT_TRUE(failsWith("associate " + q(binary) + " " + q(b), {"long.txt:1:", "longer than"}));
}

TEST(BadInput, DetectThreadsAreBounded) {
  test::TempDir dir;
  const auto seq = writeSequence(dir, "seq", 1);
  for (const char* n : {"0", "-3", "100000"})
    EXPECT_TRUE(failsWith("detect --dataset " + q(seq) + " --out " + q(dir.path() / "d.txt") + " --threads " + n,
                          {"--threads"}))
        << n;
}

TEST(BadInput, FailingDetectionSourcesAreClearErrors) {
  test::TempDir dir;
  const auto seq = writeSequence(dir, "seq", 2);
  const auto dets = dir.write("dets.txt", "1000.0 person 0.9 1 2 30 40\n1000.03 person 0.9 1 2\n");
  EXPECT_TRUE(failsWith("run --dataset " + q(seq) + " --detections " + q(dets) + " --out " + q(dir.path() / "r"),
                        {"dets.txt:2:"}));
  const auto junk = dir.write("junk.onnx", "this is not a model");
  EXPECT_TRUE(
      failsWith("run --dataset " + q(seq) + " --model " + q(junk) + " --out " + q(dir.path() / "r"), {"junk.onnx"}));
}

// ---------------------------------------------------------------------------------------------------------------
// Interruption: SIGINT / SIGTERM stop `run` between frames; the threads are joined and what was tracked so far is
// written, marked partial.

namespace {

struct Interrupted {
  int status = -1;      // exit status, -1 when it did not exit normally
  int term_signal = 0;  // the signal that killed it, 0 when it exited
  double stop_s = 1e9;  // from the signal to the exit
  std::string log;
};

Interrupted interruptRun(const fs::path& seq, const fs::path& res, int signal) {
  Interrupted r;
  const fs::path log = res.string() + ".log";
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(ILSLAM_CLI, ILSLAM_CLI, "run", "--dataset", seq.c_str(), "--out", res.c_str(), "--detections",
          (seq / "detections.txt").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until it tracks (its "tracking N frames" line), then a little longer so that there is something to write.
  const auto started = std::chrono::steady_clock::now();
  while (readAll(log).find("tracking ") == std::string::npos &&
         std::chrono::steady_clock::now() - started < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  kill(pid, signal);
  const auto sent = std::chrono::steady_clock::now();
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - sent > std::chrono::seconds(60)) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  if (WIFEXITED(status)) r.status = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
  r.log = readAll(log);
  return r;
}

}  // namespace

TEST(Interruption, SigintOrSigtermStopsARunWithinASecondAndWritesPartialResults) {
  const fs::path& seq = simSequence();
  test::TempDir dir;
  for (int signal : {SIGINT, SIGTERM}) {
    const fs::path res = dir.path() / (signal == SIGINT ? "int" : "term");
    const Interrupted r = interruptRun(seq, res, signal);
    EXPECT_EQ(r.term_signal, 0) << "killed by the signal instead of stopping:\n" << r.log;
    EXPECT_EQ(r.status, 128 + signal) << r.log;
    // A second of budget for the frame in flight and joining the mapping thread; sanitizer builds are slower.
    const char* slow = std::getenv("ILSLAM_SLOW_BUILD");
    EXPECT_LT(r.stop_s, slow ? 5.0 : 1.0) << r.log;
    EXPECT_NE(r.log.find("interrupted by"), std::string::npos) << r.log;
    ASSERT_TRUE(fs::exists(res / "stats.json")) << r.log;
    const auto j = nlohmann::json::parse(readAll(res / "stats.json"));
    EXPECT_TRUE(j["partial"].get<bool>());
    const auto listed = readStampedList(seq / "rgb.txt").size();
    EXPECT_GT(j["frames"].get<std::size_t>(), 0u);
    EXPECT_LT(j["frames"].get<std::size_t>(), listed) << "the run was not stopped early";
    // The trajectory of what was tracked, whole (it parses) and as long as the frames tracked.
    const Trajectory camera = readTrajectory(res / "CameraTrajectory.txt");
    EXPECT_GT(camera.size(), 0u);
    EXPECT_EQ(camera.size(), j["frames_tracked"].get<std::size_t>());
    for (const char* f : {"KeyFrameTrajectory.txt", "modes.txt", "settings.yaml"})
      EXPECT_TRUE(fs::exists(res / f)) << f;
    for (const auto& e : fs::directory_iterator(res))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();
  }
}

TEST(Interruption, AnUninterruptedRunIsNotPartial) {
  const fs::path& seq = simSequence();
  test::TempDir dir;
  std::string out;
  ASSERT_EQ(run("run --dataset " + q(seq) + " --out " + q(dir.path() / "r") + " --max-frames 10 --detections " +
                    q(seq / "detections.txt"),
                out),
            0)
      << out;
  const auto j = nlohmann::json::parse(readAll(dir.path() / "r" / "stats.json"));
  EXPECT_FALSE(j["partial"].get<bool>());
}

// ---------------------------------------------------------------------------------------------------------------
// Stress of the System API

namespace {

SystemSettings smallCamera() {
  SystemSettings s;
  s.camera.name = "small";
  s.camera.width = 160;
  s.camera.height = 120;
  s.camera.fx = s.camera.fy = 130;
  s.camera.cx = 80;
  s.camera.cy = 60;
  s.camera.distortion = {0, 0, 0, 0, 0};
  s.orb.features = 300;
  s.detector.model.clear();  // no detector: the geometric checks still run
  return s;
}

// The same textured wall seen from a camera sliding sideways: trackable frames.
cv::Mat wallImage(int frame) {
  static const cv::Mat wall = texture({480, 120}, 11);
  return wall(cv::Rect(100 + 2 * frame, 0, 160, 120)).clone();
}

bool finitePose(const Eigen::Isometry3d& T) { return T.matrix().allFinite(); }

}  // namespace

TEST(Stress, HundredStartTrackShutdownCyclesNeitherHangNorThrow) {
  // Run on another thread so that a hang fails the test (after a generous minute) instead of blocking the suite.
  auto cycles = std::async(std::launch::async, [] {
    const cv::Mat depth(120, 160, CV_32F, cv::Scalar(1.5));
    for (int cycle = 0; cycle < 100; ++cycle) {
      SystemSettings s = smallCamera();
      s.deterministic = cycle % 2 == 0;  // both the inline mapper and the mapping thread
      s.line_use = cycle % 3 == 0 ? LineUse::Always : LineUse::Aware;
      System system(s);
      for (int f = 0; f < 4; ++f) {
        const TrackOutput out = system.track(wallImage(f), depth, 1.0 + f / 30.0);
        if (!finitePose(out.T_wc)) throw std::runtime_error("non-finite pose");
      }
      if (cycle % 4 == 1) continue;  // the destructor must shut down as well as shutdown() does
      system.shutdown();
      system.shutdown();  // idempotent
      (void)system.cameraTrajectory();
    }
  });
  ASSERT_EQ(cycles.wait_for(std::chrono::seconds(120)), std::future_status::ready) << "hang";
  EXPECT_NO_THROW(cycles.get());
}

TEST(Stress, OddFramesAreTrackedOrRejectedWithoutCrashing) {
  SystemSettings s = smallCamera();
  System system(s);
  const cv::Mat depth(120, 160, CV_32F, cv::Scalar(1.5)), no_depth(120, 160, CV_32F, cv::Scalar(0));
  const cv::Mat black(120, 160, CV_8UC3, cv::Scalar(0, 0, 0)), white(120, 160, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat nan_depth = depth.clone();
  nan_depth(cv::Rect(0, 0, 80, 60)).setTo(std::numeric_limits<float>::quiet_NaN());
  struct Step {
    cv::Mat bgr, depth;
    double t;
  };
  const std::vector<Step> steps{{wallImage(0), depth, 1.00},     {wallImage(1), depth, 1.033},
                                {black, depth, 1.066},           {white, depth, 1.10},
                                {wallImage(2), no_depth, 1.133}, {wallImage(3), depth, 1.133},  // repeated
                                {wallImage(4), depth, 1.05},                                    // earlier than the last
                                {wallImage(5), nan_depth, 1.20}, {wallImage(6), depth, 1.233},
                                {black, no_depth, 1.266},        {wallImage(7), depth, 1.30}};
  for (std::size_t k = 0; k < steps.size(); ++k) {
    TrackOutput out;
    EXPECT_NO_THROW(out = system.track(steps[k].bgr, steps[k].depth, steps[k].t)) << "step " << k;
    EXPECT_TRUE(finitePose(out.T_wc)) << "step " << k;
  }
  // A frame the API refuses (depth of another size) leaves the system usable.
  EXPECT_THROW(system.track(wallImage(8), cv::Mat(60, 80, CV_32F, cv::Scalar(1.0)), 1.4), std::invalid_argument);
  EXPECT_NO_THROW(system.track(wallImage(8), depth, 1.433));
  system.shutdown();
  for (const auto& p : system.cameraTrajectory()) {
    EXPECT_TRUE(std::isfinite(p.timestamp));
    EXPECT_TRUE(p.translation.allFinite());
  }
}
