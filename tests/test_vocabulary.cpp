// The bag-of-words vocabulary (src/loop/vocabulary): k-majority centres, the tree, IDF weights, transform and score on
// rendered images, the direct index, the binary file (round trip, damaged files) and reproducible training.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "feature/orb_extractor.hpp"
#include "helpers/temp_dir.hpp"
#include "io/errors.hpp"
#include "io/tum_dataset.hpp"
#include "loop/vocabulary.hpp"
#include "sim/sequence.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

bool bitOf(const BinaryDescriptor& d, int bit) { return (d[bit / 8] >> (7 - bit % 8)) & 1; }

BinaryDescriptor randomDescriptor(std::mt19937& rng) {
  BinaryDescriptor d;
  for (auto& b : d) b = static_cast<std::uint8_t>(rng() & 0xff);
  return d;
}

cv::Mat toMat(const std::vector<BinaryDescriptor>& ds) {
  cv::Mat m(static_cast<int>(ds.size()), 32, CV_8U);
  for (int r = 0; r < m.rows; ++r) std::memcpy(m.ptr(r), ds[r].data(), 32);
  return m;
}

// `n` descriptors within a few bits of `centre`.
std::vector<BinaryDescriptor> around(const BinaryDescriptor& centre, int n, std::mt19937& rng) {
  std::vector<BinaryDescriptor> out;
  for (int i = 0; i < n; ++i) {
    BinaryDescriptor d = centre;
    for (int flip = 0; flip < 3; ++flip) {
      const int bit = static_cast<int>(rng() % 256);
      d[bit / 8] ^= static_cast<std::uint8_t>(1 << (7 - bit % 8));
    }
    out.push_back(d);
  }
  return out;
}

std::vector<cv::Mat> randomImages(int images, int per_image, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<cv::Mat> out;
  for (int i = 0; i < images; ++i) {
    std::vector<BinaryDescriptor> ds;
    for (int k = 0; k < per_image; ++k) ds.push_back(randomDescriptor(rng));
    out.push_back(toMat(ds));
  }
  return out;
}

std::vector<std::uint8_t> fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// The file's checksum (FNV-1a 64 of everything before it), for damage that must be found by the structure checks.
void resealChecksum(std::vector<std::uint8_t>& b) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i + 8 < b.size(); ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  for (int k = 0; k < 8; ++k) b[b.size() - 8 + k] = static_cast<std::uint8_t>(h >> (8 * k));
}

// ORB descriptors of rendered views: the office (scene seed 1) from its start and from 0.5 s further along the
// half-sphere path (about 12 degrees around the room's centre), the start view of the other scene (lowtex: plain
// walls, doors, shelves), and training images from an office with other textures (seed 5). (Offices of other seeds
// are no "different scene": same layout, same kinds of procedural texture, and about the same words.)
struct RenderedViews {
  cv::Mat a_start, a_moved, b_start;
  std::vector<cv::Mat> training;
};

std::vector<cv::Mat> renderDescriptors(const std::string& scene, std::uint64_t scene_seed, double seconds,
                                       std::size_t step) {
  test::TempDir dir;
  sim::SimOptions o;
  sim::applyPreset("static_halfsphere", o);
  o.scene = scene;
  o.scene_seed = scene_seed;
  o.seconds = seconds;
  sim::renderSequence(o, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const OrbExtractor orb;
  std::vector<cv::Mat> out;
  for (std::size_t i = 0; i < ds.size(); i += step) {
    cv::Mat gray;
    cv::cvtColor(ds.load(i).rgb, gray, cv::COLOR_BGR2GRAY);
    std::vector<cv::KeyPoint> keys;
    cv::Mat d;
    orb.extract(gray, keys, d);
    out.push_back(d);
  }
  return out;
}

const RenderedViews& views() {
  static const RenderedViews v = [] {
    RenderedViews r;
    const auto a = renderDescriptors("office", 1, 0.6, 15);  // frames 0 and 15 (a dropped frame may shift it by one)
    r.a_start = a.at(0);
    r.a_moved = a.at(1);
    r.b_start = renderDescriptors("lowtex", 2, 0.05, 1).front();
    r.training = renderDescriptors("office", 5, 2.0, 2);
    return r;
  }();
  return v;
}

const Vocabulary& renderedVocabulary() {
  static const Vocabulary v = Vocabulary::train(views().training, {10, 4, 1, 100});
  return v;
}

}  // namespace

TEST(Vocabulary, KMajorityCentreSetsTheBitsHeldByAtLeastHalf) {
  BinaryDescriptor ones{}, low{}, zeros{};
  ones[0] = 0xff;
  low[0] = 0x0f;
  const BinaryDescriptor c = kMajorityCentre({&ones, &low, &zeros});
  for (int bit = 0; bit < 4; ++bit) EXPECT_FALSE(bitOf(c, bit)) << bit;  // 1 of 3
  for (int bit = 4; bit < 8; ++bit) EXPECT_TRUE(bitOf(c, bit)) << bit;   // 2 of 3
  for (int bit = 8; bit < 256; ++bit) EXPECT_FALSE(bitOf(c, bit)) << bit;
  const BinaryDescriptor tie = kMajorityCentre({&ones, &zeros});
  EXPECT_EQ(tie[0], 0xff);  // a tie sets the bit, as DBoW2
  EXPECT_EQ(kMajorityCentre({}), BinaryDescriptor{});
  // The k-majority minimises the summed Hamming distance: no single bit flip improves it.
  std::mt19937 rng(3);
  std::vector<BinaryDescriptor> set;
  for (int i = 0; i < 15; ++i) set.push_back(randomDescriptor(rng));
  std::vector<const BinaryDescriptor*> ptrs;
  for (const auto& d : set) ptrs.push_back(&d);
  const BinaryDescriptor best = kMajorityCentre(ptrs);
  auto cost = [&](const BinaryDescriptor& centre) {
    int s = 0;
    for (const auto& d : set) s += hammingDistance(centre, d);
    return s;
  };
  for (int bit = 0; bit < 256; ++bit) {
    BinaryDescriptor flipped = best;
    flipped[bit / 8] ^= static_cast<std::uint8_t>(1 << (7 - bit % 8));
    EXPECT_GT(cost(flipped), cost(best)) << bit;  // 15 members: never a tie
  }
}

TEST(Vocabulary, TrainingBuildsATreeOfAtMostKBranchesAndLLevels) {
  const auto images = randomImages(10, 200, 7);
  const Vocabulary v = Vocabulary::train(images, {5, 3, 1, 100});
  const auto info = v.info();
  EXPECT_EQ(info.branching, 5);
  EXPECT_EQ(info.levels, 3);
  EXPECT_GT(info.words, 25u);  // 2000 random descriptors fill most of the 125 leaves
  EXPECT_LE(info.words, 125u);
  EXPECT_LE(info.nodes, 1u + 5 + 25 + 125);
  EXPECT_EQ(info.training_images, 10u);
  EXPECT_EQ(info.training_descriptors, 2000u);
  std::set<WordId> used;
  for (const auto& m : images)
    for (int r = 0; r < m.rows; ++r) {
      BinaryDescriptor d;
      std::memcpy(d.data(), m.ptr(r), 32);
      const WordId w = v.word(d);
      ASSERT_LT(w, v.wordCount());
      used.insert(w);
    }
  EXPECT_GT(used.size(), info.words / 2);
  EXPECT_THROW(Vocabulary::train(images, {1, 3, 1, 100}), std::invalid_argument);
  EXPECT_THROW(Vocabulary::train({cv::Mat(5, 16, CV_8U)}, {5, 3, 1, 100}), std::invalid_argument);
}

TEST(Vocabulary, IdfMakesAWordOfEveryImageWorthNothing) {
  // Two clusters far apart: X in every image, Y in half of them. With k = 2, L = 1 each is one word.
  std::mt19937 rng(11);
  BinaryDescriptor x{}, y;
  y.fill(0xff);
  std::vector<cv::Mat> images;
  for (int i = 0; i < 8; ++i) {
    auto ds = around(x, 20, rng);
    if (i % 2 == 0)
      for (const auto& d : around(y, 20, rng)) ds.push_back(d);
    images.push_back(toMat(ds));
  }
  const Vocabulary v = Vocabulary::train(images, {2, 1, 1, 100});
  ASSERT_EQ(v.wordCount(), 2u);
  EXPECT_NEAR(v.wordWeight(v.word(x)), 0.0, 1e-12);
  EXPECT_NEAR(v.wordWeight(v.word(y)), std::log(2.0), 1e-12);
  const BowVector bow = v.transform(images[0]);
  ASSERT_EQ(bow.size(), 1u);  // X's features are left out, Y's weights normalised to 1
  EXPECT_EQ(bow.begin()->first, v.word(y));
  EXPECT_NEAR(bow.begin()->second, 1.0, 1e-12);
}

TEST(Vocabulary, ScoreIsOneMinusHalfTheL1Distance) {
  const BowVector a = {{1, 0.5}, {2, 0.5}}, b = {{2, 0.5}, {3, 0.5}}, c = {{7, 1.0}};
  EXPECT_NEAR(Vocabulary::score(a, a), 1.0, 1e-12);
  EXPECT_NEAR(Vocabulary::score(a, b), 0.5, 1e-12);
  EXPECT_NEAR(Vocabulary::score(b, a), 0.5, 1e-12);
  EXPECT_NEAR(Vocabulary::score(a, c), 0.0, 1e-12);
  const BowVector d = {{1, 0.2}, {2, 0.3}, {5, 0.5}};
  // |a - d|_1 = 0.3 + 0.2 + 0.5 = 1.0
  EXPECT_NEAR(Vocabulary::score(a, d), 0.5, 1e-12);
}

TEST(Vocabulary, SameViewScoresOneAMovedViewMoreThanAnotherRoom) {
  const Vocabulary& v = renderedVocabulary();
  const BowVector a = v.transform(views().a_start), moved = v.transform(views().a_moved),
                  other = v.transform(views().b_start);
  double sum = 0;
  for (const auto& [w, value] : a) sum += value;
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_NEAR(Vocabulary::score(a, a), 1.0, 1e-9);
  const double s_moved = Vocabulary::score(a, moved), s_other = Vocabulary::score(a, other);
  std::printf("L1 score: moved view %.3f, other room %.3f (%zu words)\n", s_moved, s_other, v.wordCount());
  EXPECT_GT(s_moved, 1.5 * s_other);
  EXPECT_LT(s_moved, 0.9);  // a view 12 degrees around the room is not the same image
}

TEST(Vocabulary, DirectIndexGroupsKeypointsUnderTheirNodeAtTheLevel) {
  const Vocabulary& v = renderedVocabulary();
  const cv::Mat& d = views().a_start;
  BowVector bow;
  FeatureVector features;
  v.transform(d, bow, features, 2);
  std::size_t indexed = 0;
  std::set<NodeId> nodes;
  for (const auto& [node, indices] : features) {
    nodes.insert(node);
    for (std::uint32_t i : indices) {
      BinaryDescriptor x;
      std::memcpy(x.data(), d.ptr(static_cast<int>(i)), 32);
      NodeId at_level = 0;
      v.word(x, &at_level, 2);
      EXPECT_EQ(at_level, node);
      ++indexed;
    }
  }
  EXPECT_GT(indexed, static_cast<std::size_t>(0.9 * d.rows));  // all but the keypoints of zero-weight words
  EXPECT_LE(indexed, static_cast<std::size_t>(d.rows));
  EXPECT_GT(nodes.size(), 10u);  // level 2 of k = 10 has up to 100 nodes
  FeatureVector at_root;
  v.transform(d, bow, at_root, 0);
  EXPECT_EQ(at_root.size(), 1u);
}

TEST(Vocabulary, SaveAndLoadRoundTripBitExact) {
  test::TempDir dir;
  const Vocabulary& v = renderedVocabulary();
  v.save(dir.path() / "v.bin");
  const Vocabulary back = Vocabulary::load(dir.path() / "v.bin");
  EXPECT_TRUE(back == v);
  back.save(dir.path() / "again.bin");
  EXPECT_EQ(fileBytes(dir.path() / "v.bin"), fileBytes(dir.path() / "again.bin"));
  EXPECT_EQ(back.transform(views().a_moved), v.transform(views().a_moved));
}

TEST(Vocabulary, TruncatedCorruptOrWrongVersionFilesAreErrorsNotCrashes) {
  test::TempDir dir;
  const fs::path good = dir.path() / "good.bin", bad = dir.path() / "bad.bin";
  Vocabulary::train(randomImages(4, 300, 2), {4, 3, 1, 100}).save(good);
  const auto bytes = fileBytes(good);
  auto errorOf = [&](const std::vector<std::uint8_t>& b) -> std::string {
    writeBytes(bad, b);
    try {
      Vocabulary::load(bad);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  auto contains = [](const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; };
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, std::size_t{20}, bytes.size() / 2, bytes.size() - 1}) {
    const std::string e = errorOf({bytes.begin(), bytes.begin() + static_cast<long>(cut)});
    EXPECT_TRUE(contains(e, bad.string())) << cut << ": " << e;
    EXPECT_TRUE(cut < 8 ? contains(e, "magic") : contains(e, "truncated")) << cut << ": " << e;
  }
  auto longer = bytes;
  longer.push_back(0);
  EXPECT_TRUE(contains(errorOf(longer), "unexpected bytes")) << errorOf(longer);
  auto version = bytes;
  version[8] = 2;
  EXPECT_TRUE(contains(errorOf(version), "version 2")) << errorOf(version);
  // Any flipped byte after the header is caught by the checksum.
  std::mt19937 rng(9);
  for (int k = 0; k < 50; ++k) {
    auto flipped = bytes;
    flipped[48 + rng() % (bytes.size() - 56)] ^= 0x10;
    EXPECT_TRUE(contains(errorOf(flipped), "checksum")) << errorOf(flipped);
  }
  // A broken tree with a valid checksum: a node whose parent comes after it.
  auto tree = bytes;
  tree[48 + 36] = 0x7f;  // node 1's parent
  resealChecksum(tree);
  EXPECT_TRUE(contains(errorOf(tree), "corrupt tree")) << errorOf(tree);
  // ORB-SLAM's text vocabulary is not ours.
  EXPECT_TRUE(contains(errorOf({'1', '0', ' ', '6', ' ', ' ', '0', ' ', '0', '\n'}), "ORBvoc.txt"));
  EXPECT_THROW(Vocabulary::load(dir.path() / "missing.bin"), InputError);
  EXPECT_NO_THROW(Vocabulary::load(good));
}

TEST(Vocabulary, TrainingIsReproducibleAndTheSeedMatters) {
  test::TempDir dir;
  const auto images = randomImages(6, 400, 4);
  Vocabulary::train(images, {6, 3, 1, 100}).save(dir.path() / "a.bin");
  Vocabulary::train(images, {6, 3, 1, 100}).save(dir.path() / "b.bin");
  Vocabulary::train(images, {6, 3, 2, 100}).save(dir.path() / "c.bin");
  EXPECT_EQ(fileBytes(dir.path() / "a.bin"), fileBytes(dir.path() / "b.bin"));
  EXPECT_NE(fileBytes(dir.path() / "a.bin"), fileBytes(dir.path() / "c.bin"));
}

TEST(Vocabulary, ShippedVocabularyLoadsWithItsDocumentedShape) {
  const fs::path file = fs::path(ILSLAM_SOURCE_DIR) / "vocab" / "ilslam_orb_vocab.bin";
  ASSERT_TRUE(fs::is_regular_file(file)) << file;
  const Vocabulary v = Vocabulary::load(file);
  EXPECT_EQ(v.branching(), 10);  // docs/vocabulary.md
  EXPECT_GE(v.levels(), 5);
  EXPECT_GT(v.wordCount(), 10000u);
  // Our own rendered view gives a vector with many words and a score of 1 with itself.
  const BowVector a = v.transform(views().a_start);
  EXPECT_GT(a.size(), 300u);
  EXPECT_NEAR(Vocabulary::score(a, a), 1.0, 1e-9);
  const double s_moved = Vocabulary::score(a, v.transform(views().a_moved)),
               s_other = Vocabulary::score(a, v.transform(views().b_start));
  std::printf("shipped vocabulary, L1 score: moved view %.3f, other room %.3f\n", s_moved, s_other);
  EXPECT_GT(s_moved, 1.5 * s_other);
}
