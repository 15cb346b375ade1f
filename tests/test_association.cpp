#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <tuple>

#include "helpers/temp_dir.hpp"
#include "io/association.hpp"

using namespace ilslam;

namespace {

// associate.py, line for line: every pair in the window, sorted by (diff, a, b), taken greedily.
std::vector<std::pair<double, double>> referenceAssociate(std::vector<double> first, std::vector<double> second,
                                                          double offset, double max_difference) {
  std::vector<std::tuple<double, double, double>> potential;
  for (double a : first)
    for (double b : second)
      if (std::abs(a - (b + offset)) < max_difference) potential.emplace_back(std::abs(a - (b + offset)), a, b);
  std::sort(potential.begin(), potential.end());
  std::vector<std::pair<double, double>> matches;
  for (auto [diff, a, b] : potential) {
    auto ia = std::find(first.begin(), first.end(), a);
    auto ib = std::find(second.begin(), second.end(), b);
    if (ia != first.end() && ib != second.end()) {
      first.erase(ia);
      second.erase(ib);
      matches.emplace_back(a, b);
    }
  }
  std::sort(matches.begin(), matches.end());
  return matches;
}

std::vector<std::pair<double, double>> ours(const std::vector<double>& a, const std::vector<double>& b, double offset,
                                            double max_difference) {
  std::vector<std::pair<double, double>> out;
  for (auto [i, j] : associateStamps(a, b, {max_difference, offset})) out.emplace_back(a[i], b[j]);
  return out;
}

}  // namespace

TEST(Association, GreedyTakesClosestPairFirstNotFileOrder) {
  // Going through rgb.txt in order would pair 1.000 with 1.006 (its nearest); the greedy rule first takes the
  // globally closest pair (1.010, 1.006, |dt| = 0.004), leaving 1.000 without a partner.
  const std::vector<double> rgb{1.000, 1.010}, depth{1.006, 1.050};
  const auto m = ours(rgb, depth, 0.0, 0.02);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_DOUBLE_EQ(m[0].first, 1.010);
  EXPECT_DOUBLE_EQ(m[0].second, 1.006);
  EXPECT_EQ(m, referenceAssociate(rgb, depth, 0.0, 0.02));
}

TEST(Association, WindowIsStrictAndEachStampUsedOnce) {
  // A difference of exactly max_difference is not a match (associate.py uses <).
  EXPECT_TRUE(ours({1.0}, {1.5}, 0.0, 0.5).empty());
  EXPECT_EQ(ours({1.0}, {1.49}, 0.0, 0.5).size(), 1u);
  // Two rgb stamps competing for one depth stamp: only the closer one gets it.
  const auto m = ours({1.00, 1.01}, {1.008}, 0.0, 0.02);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_DOUBLE_EQ(m[0].first, 1.01);
}

TEST(Association, OffsetIsAddedToSecondList) {
  const auto m = ours({10.0}, {9.0}, 1.0, 0.02);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_TRUE(ours({10.0}, {9.0}, 0.0, 0.02).empty());
}

TEST(Association, MatchesAssociatePyOnRandomClocksWithTies) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<double> a, b;
    std::uniform_real_distribution<double> jitter(-0.012, 0.012);
    // 30 Hz clocks with jitter, dropped frames and values on a 1 ms grid so that ties in |dt| happen.
    for (int k = 0; k < 120; ++k) {
      if (rng() % 7) a.push_back(std::round((1000.0 + k / 30.0 + jitter(rng)) * 1000) / 1000);
      if (rng() % 5) b.push_back(std::round((1000.0 + k / 30.0 + jitter(rng)) * 1000) / 1000);
    }
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    std::sort(b.begin(), b.end());
    b.erase(std::unique(b.begin(), b.end()), b.end());
    std::shuffle(b.begin(), b.end(), rng);  // input order must not matter
    const double offset = trial % 3 == 0 ? 0.004 : 0.0;
    EXPECT_EQ(ours(a, b, offset, 0.02), referenceAssociate(a, b, offset, 0.02)) << "trial " << trial;
  }
}

TEST(Association, ReadStampedListParsesTumLayoutAndKeepsLastOfRepeatedStamps) {
  test::TempDir dir;
  const auto f = dir.write("rgb.txt",
                           "# color images\n# file: 'x.bag'\n# timestamp filename\n"
                           "1305031102.175304 rgb/1305031102.175304.png\n"
                           "1305031102.211214\trgb/a.png\r\n"
                           "\n"
                           "1305031102.175304,rgb/again.png\n");
  Warnings w;
  const auto list = readStampedList(f, &w);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_DOUBLE_EQ(list[0].stamp, 1305031102.175304);
  EXPECT_EQ(list[0].values[0], "rgb/again.png");  // dictionary semantics: later line wins, first position kept
  EXPECT_EQ(list[1].values[0], "rgb/a.png");
  EXPECT_EQ(list[0].line, 7);
  EXPECT_TRUE(w.contains("rgb.txt:7:"));
  EXPECT_TRUE(w.contains("repeats line 4"));
}

TEST(Association, ReadStampedListRejectsBadStampWithFileAndLine) {
  test::TempDir dir;
  const auto f = dir.write("depth.txt", "# header\n1.0 depth/a.png\nabc depth/b.png\n");
  try {
    readStampedList(f);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("depth.txt:3: expected a number for the time stamp, found 'abc'"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(readStampedList(dir.path() / "missing.txt"), InputError);
}

TEST(Association, FormatsLikeAssociatePy) {
  const std::vector<StampedEntry> rgb{{1.5, {"rgb/1.png"}, 1}}, depth{{1.51, {"depth/1.png"}, 1}};
  const auto lines = formatAssociations(rgb, depth, {0.02, 0.0});
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "1.500000 rgb/1.png 1.510000 depth/1.png");
  // associate.py prints b - offset
  const auto shifted = formatAssociations(rgb, {{1.41, {"depth/1.png"}, 1}}, {0.02, 0.1});
  ASSERT_EQ(shifted.size(), 1u);
  EXPECT_EQ(shifted[0], "1.500000 rgb/1.png 1.310000 depth/1.png");
  EXPECT_EQ(formatAssociations(rgb, depth, {0.02, 0.0}, true)[0], "1.500000 rgb/1.png");
}

TEST(Association, ReproducesRealTumAssociations) {
  // The real fr3 association files pair real camera clocks; re-associating their two columns must give them back.
  const auto shared = test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared not found";
  for (const char* name : {"fr3_walking_xyz.txt", "fr3_sitting_static.txt"}) {
    const auto file = shared / "tum_reference/associations" / name;
    std::ifstream in(file);
    ASSERT_TRUE(in) << file;
    std::vector<double> a, b;
    double ta, tb;
    std::string pa, pb;
    while (in >> ta >> pa >> tb >> pb) {
      a.push_back(ta);
      b.push_back(tb);
    }
    ASSERT_GT(a.size(), 600u);
    const auto m = associateStamps(a, b);
    ASSERT_EQ(m.size(), a.size()) << name;
    for (std::size_t k = 0; k < m.size(); ++k) {
      EXPECT_EQ(m[k].first, k);
      EXPECT_EQ(m[k].second, k);
    }
  }
}
