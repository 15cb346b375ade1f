#include "loop/vocabulary.hpp"

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstring>
#include <deque>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

namespace ilslam {

int hammingDistance(const BinaryDescriptor& a, const BinaryDescriptor& b) {
  int d = 0;
  for (int k = 0; k < 32; k += 8) {
    std::uint64_t x, y;
    std::memcpy(&x, a.data() + k, 8);
    std::memcpy(&y, b.data() + k, 8);
    d += std::popcount(x ^ y);
  }
  return d;
}

BinaryDescriptor kMajorityCentre(const std::vector<const BinaryDescriptor*>& members) {
  BinaryDescriptor centre{};
  if (members.empty()) return centre;
  std::array<std::size_t, 256> ones{};
  for (const BinaryDescriptor* m : members)
    for (int bit = 0; bit < 256; ++bit) ones[bit] += ((*m)[bit / 8] >> (7 - bit % 8)) & 1;
  for (int bit = 0; bit < 256; ++bit)
    if (2 * ones[bit] >= members.size()) centre[bit / 8] |= static_cast<std::uint8_t>(1 << (7 - bit % 8));
  return centre;
}

namespace {

BinaryDescriptor descriptorRow(const cv::Mat& m, int row) {
  BinaryDescriptor d;
  std::memcpy(d.data(), m.ptr(row), 32);
  return d;
}

void checkDescriptors(const cv::Mat& m) {
  if (!m.empty() && (m.cols != 32 || m.type() != CV_8UC1))
    throw std::invalid_argument("vocabulary: descriptors must be N x 32 CV_8U (256-bit ORB), got " +
                                std::to_string(m.rows) + " x " + std::to_string(m.cols) + " of type " +
                                std::to_string(m.type()));
}

// SplitMix64: turns (seed, node id) into the seed of a node's own random stream, so that a node's clustering does
// not depend on the order in which nodes are processed.
std::uint64_t mixSeed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

struct Clustering {
  std::vector<BinaryDescriptor> centres;
  std::vector<std::vector<std::uint32_t>> members;  // per centre, indices into the training descriptors
};

}  // namespace

// Builds the tree breadth first: every node's children are created together, so they are consecutive.
class VocabularyTrainer {
 public:
  VocabularyTrainer(const std::vector<BinaryDescriptor>& all, const VocabularyTrainingSettings& s) : all_(all), s_(s) {}

  void build(Vocabulary& v) {
    v.branching_ = s_.branching;
    v.levels_ = s_.levels;
    v.parents_ = {Vocabulary::kNoParent};
    v.centres_ = {BinaryDescriptor{}};
    struct Pending {
      NodeId node;
      int level;
      std::vector<std::uint32_t> members;
    };
    std::deque<Pending> queue;
    std::vector<std::uint32_t> everything(all_.size());
    for (std::uint32_t i = 0; i < everything.size(); ++i) everything[i] = i;
    queue.push_back({0, 0, std::move(everything)});
    while (!queue.empty()) {
      Pending p = std::move(queue.front());
      queue.pop_front();
      if (p.level >= s_.levels || p.members.size() <= 1) continue;
      Clustering c = cluster(p.members, p.node);
      if (c.centres.size() <= 1) continue;  // all members equal: nothing to split
      for (std::size_t k = 0; k < c.centres.size(); ++k) {
        const auto id = static_cast<NodeId>(v.parents_.size());
        v.parents_.push_back(p.node);
        v.centres_.push_back(c.centres[k]);
        queue.push_back({id, p.level + 1, std::move(c.members[k])});
      }
    }
  }

 private:
  Clustering cluster(const std::vector<std::uint32_t>& members, NodeId node) const {
    const std::size_t k = static_cast<std::size_t>(s_.branching);
    if (members.size() <= k) return oneClusterPerDistinctDescriptor(members);
    std::mt19937_64 rng(mixSeed(s_.seed ^ mixSeed(node)));
    std::vector<BinaryDescriptor> centres = seedKMeansPlusPlus(members, rng);
    std::vector<int> assignment(members.size(), -1);
    Clustering out;
    for (int iteration = 0; iteration < s_.max_iterations; ++iteration) {
      bool changed = false;
      out.members.assign(centres.size(), {});
      for (std::size_t i = 0; i < members.size(); ++i) {
        const int nearest = nearestCentre(all_[members[i]], centres);
        changed = changed || nearest != assignment[i];
        assignment[i] = nearest;
        out.members[nearest].push_back(members[i]);
      }
      if (!changed) break;
      for (std::size_t c = 0; c < centres.size(); ++c) {
        if (out.members[c].empty()) continue;  // keeps its centre; dropped below if it stays empty
        std::vector<const BinaryDescriptor*> m;
        m.reserve(out.members[c].size());
        for (std::uint32_t i : out.members[c]) m.push_back(&all_[i]);
        centres[c] = kMajorityCentre(m);
      }
    }
    // The centres that produced the final assignment (they equal the k-majority of their members at convergence).
    Clustering kept;
    for (std::size_t c = 0; c < centres.size(); ++c) {
      if (out.members[c].empty()) continue;
      kept.centres.push_back(centres[c]);
      kept.members.push_back(std::move(out.members[c]));
    }
    return kept;
  }

  Clustering oneClusterPerDistinctDescriptor(const std::vector<std::uint32_t>& members) const {
    Clustering c;
    for (std::uint32_t i : members) {
      std::size_t j = 0;
      while (j < c.centres.size() && c.centres[j] != all_[i]) ++j;
      if (j == c.centres.size()) {
        c.centres.push_back(all_[i]);
        c.members.emplace_back();
      }
      c.members[j].push_back(i);
    }
    return c;
  }

  // k-means++ (Arthur & Vassilvitskii 2007): each next centre is a member drawn with probability proportional to
  // its squared distance to the nearest centre so far. Integer arithmetic only, so the draw is the same everywhere.
  std::vector<BinaryDescriptor> seedKMeansPlusPlus(const std::vector<std::uint32_t>& members,
                                                   std::mt19937_64& rng) const {
    std::vector<BinaryDescriptor> centres{all_[members[rng() % members.size()]]};
    std::vector<std::uint64_t> d2(members.size());
    for (std::size_t i = 0; i < members.size(); ++i) {
      const std::uint64_t d = hammingDistance(all_[members[i]], centres[0]);
      d2[i] = d * d;
    }
    while (centres.size() < static_cast<std::size_t>(s_.branching)) {
      std::uint64_t total = 0;
      for (std::uint64_t d : d2) total += d;
      if (total == 0) break;  // fewer distinct descriptors than branches
      const std::uint64_t cut = rng() % total;
      std::uint64_t cumulative = 0;
      std::size_t pick = 0;
      while (cumulative + d2[pick] <= cut) cumulative += d2[pick++];
      centres.push_back(all_[members[pick]]);
      for (std::size_t i = 0; i < members.size(); ++i) {
        const std::uint64_t d = hammingDistance(all_[members[i]], centres.back());
        d2[i] = std::min(d2[i], d * d);
      }
    }
    return centres;
  }

  static int nearestCentre(const BinaryDescriptor& d, const std::vector<BinaryDescriptor>& centres) {
    int best = 0, best_distance = INT_MAX;
    for (std::size_t c = 0; c < centres.size(); ++c) {
      const int dist = hammingDistance(d, centres[c]);
      if (dist < best_distance) best_distance = dist, best = static_cast<int>(c);
    }
    return best;
  }

  const std::vector<BinaryDescriptor>& all_;
  const VocabularyTrainingSettings& s_;
};

Vocabulary Vocabulary::train(const std::vector<cv::Mat>& images, const VocabularyTrainingSettings& s) {
  if (s.branching < 2 || s.branching > 64 || s.levels < 1 || s.levels > 12 || s.max_iterations < 1)
    throw std::invalid_argument("vocabulary: branching must be in [2, 64], levels in [1, 12], max_iterations >= 1");
  std::vector<BinaryDescriptor> all;
  std::uint64_t used_images = 0;
  for (const cv::Mat& m : images) {
    checkDescriptors(m);
    for (int r = 0; r < m.rows; ++r) all.push_back(descriptorRow(m, r));
    used_images += m.rows > 0;
  }
  if (all.size() >= kNoParent) throw std::invalid_argument("vocabulary: too many training descriptors");
  Vocabulary v;
  VocabularyTrainer(all, s).build(v);
  v.training_images_ = used_images;
  v.training_descriptors_ = all.size();
  v.word_weights_.clear();
  v.index();
  if (v.empty()) throw std::invalid_argument("vocabulary: training needs at least two different descriptors");
  // IDF: log(N / n_i) with n_i the training images in which word i occurs, found by the same descent as transform().
  // A word no training image reaches (its cluster's members descend elsewhere) counts as seen once: rare, so
  // informative (DBoW2 gives it 0, which would ignore such features).
  std::vector<std::uint64_t> images_with(v.wordCount(), 0);
  v.word_weights_.assign(v.wordCount(), 0.0);
  for (const cv::Mat& m : images) {
    std::set<WordId> seen;
    for (int r = 0; r < m.rows; ++r) seen.insert(v.word(descriptorRow(m, r)));
    for (WordId w : seen) ++images_with[w];
  }
  for (std::size_t w = 0; w < v.wordCount(); ++w)
    v.word_weights_[w] =
        std::log(static_cast<double>(used_images) / static_cast<double>(std::max<std::uint64_t>(1, images_with[w])));
  return v;
}

void Vocabulary::index() {
  const std::size_t n = parents_.size();
  if (n == 0 || parents_[0] != kNoParent || centres_.size() != n) throw std::runtime_error("the tree has no root");
  first_child_.assign(n, 0);
  child_count_.assign(n, 0);
  node_level_.assign(n, 0);
  node_word_.assign(n, kNoParent);
  for (std::size_t i = 1; i < n; ++i) {
    const std::uint32_t p = parents_[i];
    if (p >= i) throw std::runtime_error("node " + std::to_string(i) + " has a parent created after it");
    if (child_count_[p] == 0) first_child_[p] = static_cast<std::uint32_t>(i);
    else if (first_child_[p] + child_count_[p] != i)
      throw std::runtime_error("the children of node " + std::to_string(p) + " are not consecutive");
    if (++child_count_[p] > static_cast<std::uint32_t>(branching_))
      throw std::runtime_error("node " + std::to_string(p) + " has more than k children");
    node_level_[i] = node_level_[p] + 1;
    if (node_level_[i] > static_cast<std::uint32_t>(levels_))
      throw std::runtime_error("node " + std::to_string(i) + " is deeper than L");
  }
  word_nodes_.clear();
  for (std::size_t i = 1; i < n; ++i)
    if (child_count_[i] == 0) {
      node_word_[i] = static_cast<WordId>(word_nodes_.size());
      word_nodes_.push_back(static_cast<NodeId>(i));
    }
}

VocabularyInfo Vocabulary::info() const {
  return {branching_, levels_, parents_.size(), word_nodes_.size(), training_images_, training_descriptors_};
}

WordId Vocabulary::word(const BinaryDescriptor& d, NodeId* node_at_level, int node_level) const {
  NodeId current = 0, at_level = 0;
  while (child_count_[current] > 0) {
    NodeId best = first_child_[current];
    int best_distance = INT_MAX;
    for (NodeId c = first_child_[current]; c < first_child_[current] + child_count_[current]; ++c) {
      const int dist = hammingDistance(d, centres_[c]);
      if (dist < best_distance) best_distance = dist, best = c;
    }
    current = best;
    if (node_level_[current] <= static_cast<std::uint32_t>(std::max(0, node_level))) at_level = current;
  }
  if (node_at_level) *node_at_level = at_level;
  return node_word_[current];
}

void Vocabulary::transform(const cv::Mat& descriptors, BowVector& bow, FeatureVector& features, int node_level) const {
  bow.clear();
  features.clear();
  checkDescriptors(descriptors);
  if (empty()) return;
  for (int r = 0; r < descriptors.rows; ++r) {
    NodeId node = 0;
    const WordId w = word(descriptorRow(descriptors, r), &node, node_level);
    const double weight = word_weights_[w];
    if (weight <= 0) continue;
    bow[w] += weight;
    features[node].push_back(static_cast<std::uint32_t>(r));
  }
  double sum = 0;
  for (const auto& [w, value] : bow) sum += value;
  if (sum > 0)
    for (auto& [w, value] : bow) value /= sum;
}

BowVector Vocabulary::transform(const cv::Mat& descriptors) const {
  BowVector bow;
  FeatureVector unused;
  transform(descriptors, bow, unused, 0);
  return bow;
}

double Vocabulary::score(const BowVector& a, const BowVector& b) {
  double s = 0;
  auto i = a.begin();
  auto j = b.begin();
  while (i != a.end() && j != b.end()) {
    if (i->first < j->first) ++i;
    else if (j->first < i->first) ++j;
    else {
      s += std::abs(i->second) + std::abs(j->second) - std::abs(i->second - j->second);
      ++i, ++j;
    }
  }
  return 0.5 * s;
}

bool Vocabulary::operator==(const Vocabulary& o) const {
  return branching_ == o.branching_ && levels_ == o.levels_ && training_images_ == o.training_images_ &&
         training_descriptors_ == o.training_descriptors_ && parents_ == o.parents_ && centres_ == o.centres_ &&
         word_weights_ == o.word_weights_;
}

}  // namespace ilslam
