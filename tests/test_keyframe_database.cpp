// The keyframe database (src/loop/keyframe_database): ORB-SLAM's candidate rules on keyframes with made-up bags of
// words, erasure, loop candidates, concurrent use; and relocalisation by bag of words in the whole system, from a
// view far from the first keyframe's.
#include <gtest/gtest.h>

#include <algorithm>
#include <thread>

#include "helpers/sensor.hpp"
#include "helpers/temp_dir.hpp"
#include "ilslam/system.hpp"
#include "io/tum_dataset.hpp"
#include "loop/keyframe_database.hpp"
#include "sim/sequence.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

const SensorModel& sensor() {
  static const SensorModel s = test::fr3Sensor();
  return s;
}

// Words [first, first + n) with equal weights summing to 1 (plus `extra` words of other ids, same weight).
BowVector words(WordId first, int n, int extra = 0) {
  BowVector b;
  const double w = 1.0 / (n + extra);
  for (int k = 0; k < n; ++k) b[first + k] = w;
  for (int k = 0; k < extra; ++k) b[1000 + first * 10 + k] = w;
  return b;
}

KeyFramePtr keyframe(std::uint64_t id, const BowVector& bow) {
  Frame f(id, 0.0, {cv::KeyPoint(100, 100, 31)}, cv::Mat(1, 32, CV_8U, cv::Scalar(0)), {1.0f}, &sensor());
  f.bow = bow;
  return std::make_shared<KeyFrame>(id, f);
}

void connect(const KeyFramePtr& a, const KeyFramePtr& b, int weight) {
  a->addConnection(b.get(), weight);
  b->addConnection(a.get(), weight);
}

std::vector<std::uint64_t> ids(const std::vector<KeyFramePtr>& kfs) {
  std::vector<std::uint64_t> out;
  for (const auto& k : kfs) out.push_back(k->id);
  return out;
}

}  // namespace

TEST(KeyFrameDatabase, OnlyKeyframesWithNearlyTheMostSharedWordsAreScored) {
  KeyFrameDatabase db;
  const BowVector query = words(0, 10);
  db.add(keyframe(1, words(0, 10)));    // 10 shared words, score 1
  db.add(keyframe(2, words(0, 9, 1)));  // 9 shared (> 0.8 x 10), score 0.9
  db.add(keyframe(3, words(0, 8, 2)));  // 8 shared: not more than 0.8 x 10, left out although its score is 0.8
  db.add(keyframe(4, words(100, 10)));  // nothing shared
  EXPECT_EQ(db.size(), 4u);
  EXPECT_EQ(ids(db.relocalisationCandidates(query)), (std::vector<std::uint64_t>{1, 2}));
  EXPECT_TRUE(db.relocalisationCandidates(words(500, 5)).empty());
}

TEST(KeyFrameDatabase, CovisibleScoresAccumulateAndTheBestOfEachGroupStandsForIt) {
  KeyFrameDatabase db;
  const BowVector query = words(0, 10);
  auto k1 = keyframe(1, words(0, 9, 1));  // 0.9
  auto k2 = keyframe(2, words(0, 10));    // 1.0, covisible with k1: both groups sum 1.9, k2 is their best
  auto k3 = keyframe(3, words(0, 10));    // 1.0 alone: below 0.75 x 1.9, dropped despite the top single score
  auto k4 = keyframe(4, words(0, 9, 1));  // 0.9 alone: dropped
  connect(k1, k2, 40);
  for (const auto& k : {k1, k2, k3, k4}) db.add(k);
  EXPECT_EQ(ids(db.relocalisationCandidates(query)), (std::vector<std::uint64_t>{2}));
  // Without the link every keyframe is its own group and the best single scores win.
  KeyFrameDatabase flat;
  for (std::uint64_t id : {1, 2, 3, 4}) flat.add(keyframe(id, id == 2 || id == 3 ? words(0, 10) : words(0, 9, 1)));
  EXPECT_EQ(ids(flat.relocalisationCandidates(query)), (std::vector<std::uint64_t>{2, 3, 1, 4}));
}

TEST(KeyFrameDatabase, TheBestSingleScoresJoinTheGroupsSoASparselyMappedPlaceIsTried) {
  // A look-alike place mapped by a chain of covisible keyframes wins every group vote; the one keyframe that shows
  // the queried place best (k9, score 1) is no group's best and only comes in as a best single score.
  KeyFrameDatabase db;
  const BowVector query = words(0, 10);
  std::vector<KeyFramePtr> chain;
  chain.push_back(keyframe(1, words(0, 9, 1)));  // 0.9: the best of every group of the chain
  for (std::uint64_t id = 2; id <= 6; ++id) chain.push_back(keyframe(id, words(0, 9, 2)));  // lower
  for (std::size_t a = 0; a < chain.size(); ++a)
    for (std::size_t b = a + 1; b < chain.size(); ++b) connect(chain[a], chain[b], 30);
  auto alone = keyframe(9, words(0, 10));      // 1.0, no covisible keyframe: group sum 1 against more than 4
  auto weaker = keyframe(10, words(0, 9, 1));  // 0.9 alone
  for (const auto& k : chain) db.add(k);
  db.add(alone);
  db.add(weaker);
  EXPECT_EQ(ids(db.relocalisationCandidates(query)), (std::vector<std::uint64_t>{1}));
  EXPECT_EQ(ids(db.relocalisationCandidates(query, 1)), (std::vector<std::uint64_t>{1, 9}));
  const auto more = ids(db.relocalisationCandidates(query, 3));
  ASSERT_EQ(more.size(), 4u);
  EXPECT_EQ(more[0], 1u);
  EXPECT_EQ(more[1], 9u);   // the best single score first,
  EXPECT_EQ(more[2], 10u);  // then the next best alone,
  EXPECT_GE(more[3], 2u);   // then a chain keyframe that was not a group's best
  EXPECT_LE(more[3], 6u);
}

TEST(KeyFrameDatabase, ErasedAndBadKeyframesAreNoCandidates) {
  KeyFrameDatabase db;
  auto k1 = keyframe(1, words(0, 10)), k2 = keyframe(2, words(0, 10));
  db.add(k1);
  db.add(k1);  // twice: once
  db.add(k2);
  db.add(keyframe(3, BowVector{}));  // no bag of words: not indexed
  EXPECT_EQ(db.size(), 2u);
  db.erase(k1.get());
  EXPECT_FALSE(db.contains(k1.get()));
  EXPECT_EQ(ids(db.relocalisationCandidates(words(0, 10))), (std::vector<std::uint64_t>{2}));
  k2->setBad();
  EXPECT_TRUE(db.relocalisationCandidates(words(0, 10)).empty());
  db.clear();
  EXPECT_EQ(db.size(), 0u);
}

TEST(KeyFrameDatabase, LoopCandidatesExcludeConnectedKeyframesAndLowScores) {
  KeyFrameDatabase db;
  auto query = keyframe(1, words(0, 10));
  auto neighbour = keyframe(2, words(0, 10));  // covisible with the query: a neighbour, not a loop
  auto loop = keyframe(3, words(0, 10));
  auto weak = keyframe(4, words(0, 9, 1));  // 0.9 < min score
  connect(query, neighbour, 100);
  for (const auto& k : {query, neighbour, loop, weak}) db.add(k);
  EXPECT_EQ(ids(db.loopCandidates(*query, 0.95)), (std::vector<std::uint64_t>{3}));
  EXPECT_EQ(ids(db.loopCandidates(*query, 0.5)), (std::vector<std::uint64_t>{3, 4}));
}

TEST(KeyFrameDatabase, ConcurrentAddsErasesAndQueriesAreSafe) {
  KeyFrameDatabase db;
  std::vector<KeyFramePtr> kfs;
  for (std::uint64_t id = 1; id <= 200; ++id) kfs.push_back(keyframe(id, words(static_cast<WordId>(id % 20), 10)));
  std::thread writer([&] {
    for (int round = 0; round < 5; ++round)
      for (const auto& k : kfs) {
        db.add(k);
        if (k->id % 3 == 0) db.erase(k.get());
      }
  });
  std::size_t found = 0;
  for (int q = 0; q < 300; ++q) found += db.relocalisationCandidates(words(static_cast<WordId>(q % 20), 10)).size();
  writer.join();
  EXPECT_EQ(db.size(), 200u - 66u);
  EXPECT_GT(found + db.relocalisationCandidates(words(0, 10)).size(), 0u);
}

// The whole system maps 4 s of the half-sphere path (the camera swings 60 degrees around the room), is made to lose
// track, and is shown the view at 3.75 s, far from the first keyframe's. The brute-force fallback is given no
// candidates, so only the bag-of-words path can relocalise: without a vocabulary the system stays lost, with the
// shipped one the database finds the keyframes of that view and the pose is the one the frame had while mapping.
TEST(BowRelocalisation, FindsAViewFarFromTheFirstKeyframe) {
  const fs::path vocabulary = fs::path(ILSLAM_SOURCE_DIR) / "vocab" / "ilslam_orb_vocab.bin";
  ASSERT_TRUE(fs::is_regular_file(vocabulary)) << vocabulary;
  test::TempDir dir;
  sim::SimOptions o;
  sim::applyPreset("static_halfsphere", o);
  o.seconds = 4.0;
  sim::renderSequence(o, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const std::size_t query = static_cast<std::size_t>(3.75 * 30);
  ASSERT_LT(query, ds.size());

  auto run = [&](bool with_vocabulary, Eigen::Isometry3d& mapped, Eigen::Isometry3d& relocalised) {
    SystemSettings settings;
    settings.deterministic = true;
    settings.tracking.relocalisation_candidates = 0;  // no brute-force fallback
    if (with_vocabulary) settings.vocabulary = vocabulary;
    System system(settings);
    double t = 0;
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const RgbdFrame f = ds.load(i);
      const TrackOutput out = system.track(f.rgb, f.depth, f.timestamp);
      if (i == query) mapped = out.T_wc;
      t = f.timestamp;
    }
    const RgbdFrame q = ds.load(query);
    // Black for longer than weak tracking lasts through blind frames: lost.
    const int black = settings.tracking.weak_max_blind_frames + settings.tracking.weak_max_frames + 2;
    for (int k = 1; k <= black; ++k) system.track(cv::Mat(q.rgb.size(), CV_8UC3, cv::Scalar(0)), q.depth, t + 0.03 * k);
    EXPECT_EQ(system.stats().lost_events, 1);
    const TrackOutput out = system.track(q.rgb, q.depth, t + 0.03 * (black + 1));
    relocalised = out.T_wc;
    return out.state == TrackingState::Ok && system.stats().relocalisations == 1;
  };
  Eigen::Isometry3d mapped, relocalised;
  EXPECT_FALSE(run(false, mapped, relocalised)) << "relocalised without a vocabulary and without candidates";
  ASSERT_TRUE(run(true, mapped, relocalised));
  EXPECT_GT(mapped.translation().norm(), 0.3) << "the view should be far from the first keyframe's (the origin)";
  const double dt = (mapped.translation() - relocalised.translation()).norm();
  const double dr = rotationAngle(mapped.linear().transpose() * relocalised.linear()) * 180 / M_PI;
  std::printf("relocalised 3.75 s view: %.1f mm, %.2f deg from its pose while mapping\n", 1000 * dt, dr);
  EXPECT_LT(dt, 0.02);
  EXPECT_LT(dr, 1.0);
}
