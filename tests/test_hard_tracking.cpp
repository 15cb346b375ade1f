// End to end on the harder sim of issue 17 (photographed people, Kinect effects, real TUM paths), with the sim's own
// boxes as the detections: a walker filling most of the view, people in view from the first frame, and a static
// office where removal must take (almost) nothing. Seed 2 / scene seed 2 unless said (the tuning split,
// docs/generalisation.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <map>

#include "dynamic/detections_file.hpp"
#include "eval/ate.hpp"
#include "helpers/sim_boxes.hpp"
#include "helpers/temp_dir.hpp"
#include "io/trajectory_io.hpp"
#include "io/tum_dataset.hpp"
#include "sim/sequence.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

bool haveShared() { return !test::sharedDir().empty() && fs::exists(test::sharedDir() / "models"); }

void renderHard(const std::string& preset, double seconds, const fs::path& dir, unsigned seed = 2, int people = -1) {
  sim::SimOptions o;
  sim::applyPreset(preset, o);
  o.seconds = seconds;
  o.seed = seed;
  o.scene_seed = seed;
  if (people >= 0) o.actors.count = people;
  const auto shared = test::sharedDir();
  o.person_images = shared / "images";
  o.seg_model = shared / "models" / "yolov8n-seg_deq_fp32_640.onnx";
  o.tum_reference = shared / "tum_reference";
  sim::renderSequence(o, dir);
}

struct Tracked {
  std::size_t frames = 0, posed = 0, lost_events = 0;
  double ate = 0, worst_second = 0, median_second = 0;
  long long keypoints = 0, removed = 0;
};

// Deterministic run with the sim's boxes and the shipped vocabulary; ATE over the run and its mean error per second of
// the sequence.
Tracked track(const fs::path& seq) {
  const auto ds = TumDataset::open(seq);
  const auto detections = DetectionsFile::read(seq / "detections.txt");
  SystemSettings settings;
  settings.deterministic = true;
  settings.vocabulary = fs::path(ILSLAM_SOURCE_DIR) / "vocab" / "ilslam_orb_vocab.bin";  // as `ilslam run`
  System system(settings);
  Tracked t;
  test::trackSequenceWithSimBoxes(system, ds, detections, [&](const TrackOutput& out) {
    t.keypoints += out.keypoints;  // all extracted, removed ones included
    t.removed += out.removed_by_regions + out.removed_by_epipolar + out.removed_by_reprojection;
  });
  t.frames = ds.size();
  t.posed = system.cameraTrajectory().size();
  t.lost_events = system.stats().lost_events;
  const AteResult a = computeAte(readTrajectory(seq / "groundtruth.txt"), system.cameraTrajectory());
  t.ate = a.stats.rmse;
  std::map<int, std::pair<double, int>> per_second;
  for (std::size_t i = 0; i < a.errors.size(); ++i) {
    auto& [sum, n] = per_second[static_cast<int>(a.stamps[i] - a.stamps.front())];
    sum += a.errors[i];
    ++n;
  }
  std::vector<double> means;
  for (const auto& [s, v] : per_second) means.push_back(v.first / v.second);
  t.worst_second = *std::max_element(means.begin(), means.end());
  std::nth_element(means.begin(), means.begin() + means.size() / 2, means.end());
  t.median_second = means[means.size() / 2];
  return t;
}

}  // namespace

TEST(HardTracking, ACloseWalkerFillingTheViewLeavesNoFrameWithoutAPose) {
  if (!haveShared()) GTEST_SKIP() << "../shared (photos of people, the -seg model, TUM paths) not found";
  test::TempDir dir;
  renderHard("close_walkers", 8.0, dir.path());  // boxes over 60 % of the image for about a second
  const Tracked t = track(dir.path());
  std::printf(
      "close_walkers 8 s: %zu of %zu frames posed, %zu lost events, ATE %.1f mm, seconds: median %.1f mm, "
      "worst %.1f mm\n",
      t.posed, t.frames, t.lost_events, 1e3 * t.ate, 1e3 * t.median_second, 1e3 * t.worst_second);
  EXPECT_EQ(t.posed, t.frames - 1);  // all but the first: the map starts on the second frame
  EXPECT_EQ(t.lost_events, 0u);
  EXPECT_LT(t.ate, 0.007);                         // measured 6.3 mm (generator version 3; 5.5 on 2, 4.9 on 1)
  EXPECT_LT(t.worst_second, 3 * t.median_second);  // no stretch that drifts away (issue 17's bar)
}

TEST(HardTracking, PeopleInViewFromTheFirstFrameStayOutOfTheMap) {
  if (!haveShared()) GTEST_SKIP() << "../shared (photos of people, the -seg model, TUM paths) not found";
  test::TempDir dir;
  renderHard("people_at_start", 6.0, dir.path());  // three walkers, a third of the first frame
  const Tracked t = track(dir.path());
  std::printf(
      "people_at_start 6 s: %zu of %zu frames posed, %zu lost events, ATE %.1f mm, seconds: median %.1f mm, "
      "worst %.1f mm\n",
      t.posed, t.frames, t.lost_events, 1e3 * t.ate, 1e3 * t.median_second, 1e3 * t.worst_second);
  EXPECT_EQ(t.posed, t.frames - 1);
  // The walkers hide most of the room for the first second; when they leave (frame 44) the view is one the map
  // never saw, relocalisation has nothing to find, and a new map starts there (one lost event, every frame posed).
  EXPECT_LE(t.lost_events, 1u);
  // Measured 14.9 mm on generator version 3 (18.0 mm on 2, 12.7 mm on 1, where the people stood nearest).
  EXPECT_LT(t.ate, 0.021);
  EXPECT_LT(t.worst_second, 3 * t.median_second);
}

TEST(HardTracking, AStaticOfficeLosesUnderTwoPercentOfItsKeypointsToRemoval) {
  if (!haveShared()) GTEST_SKIP() << "../shared (photo textures, TUM paths) not found";
  test::TempDir dir;
  renderHard("static_office_fr1", 5.0, dir.path());  // no people: every removed keypoint is a false removal
  const Tracked t = track(dir.path());
  const double share = static_cast<double>(t.removed) / static_cast<double>(t.keypoints);
  std::printf("static_office_fr1 5 s: %.2f %% of keypoints removed (%lld of %lld), ATE %.1f mm\n", 100 * share,
              t.removed, t.keypoints, 1e3 * t.ate);
  EXPECT_LT(share, 0.02);  // measured 0.54 %
  EXPECT_EQ(t.posed, t.frames - 1);
  EXPECT_LT(t.ate, 0.005);  // measured 3.5 mm
}

TEST(HardTracking, ARoomHalfHiddenAtTheStartStillGivesTheCamerasTranslation) {
  if (!haveShared()) GTEST_SKIP() << "../shared (photo textures, TUM paths) not found";
  // The people_at_start room and path without people, and a box over the middle 55 % of the first 20 frames, as the
  // walkers' boxes are there: the map starts on the image's edges (ceiling tiles, a dark monitor without depth).
  // Mismatched keypoints without depth used to triangulate a few centimetres in front of the camera and held its
  // translation near zero for seconds (51 mm after 3 s; the lab's path moves 0.16 m meanwhile).
  test::TempDir dir;
  renderHard("people_at_start", 3.0, dir.path(), 1, 0);
  const auto ds = TumDataset::open(dir.path());
  {
    std::ofstream boxes(dir.path() / "detections.txt");
    for (std::size_t i = 0; i < 20; ++i)
      boxes << std::fixed << std::setprecision(6) << ds.record(i).rgb_stamp << " person 1.0 110 0 460 480\n";
  }
  const Tracked t = track(dir.path());
  std::printf("lab, people_at_start's path, boxes over the first 20 frames: %zu of %zu posed, ATE %.1f mm\n", t.posed,
              t.frames, 1e3 * t.ate);
  EXPECT_EQ(t.posed, t.frames - 1);
  EXPECT_LT(t.ate, 0.008);  // measured 3.6 mm (51 mm with near triangulations)
}
