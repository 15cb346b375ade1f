#pragma once
// A visual vocabulary for 256-bit ORB descriptors, as DBoW2 (Galvez-Lopez & Tardos 2012) builds and uses it: a tree
// of k-means clusterings (k branches, L levels; k-means++ seeding, k-majority bitwise centres, Hamming distance) whose
// leaves are the words, IDF word weights, TF-IDF bag-of-words vectors compared by the L1 score, and a direct index
// (keypoints grouped by the tree node above their word) for matching two views.
//
// It is trained on our own descriptors (steered BRIEF with our own pattern, docs/slam.md), so vocabularies of other
// systems (ORB-SLAM's ORBvoc.txt) do not fit it. File format and figures: docs/vocabulary.md.
#include <array>
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "loop/bow_vector.hpp"

namespace ilslam {

using BinaryDescriptor = std::array<std::uint8_t, 32>;

// Hamming distance of two 256-bit descriptors.
int hammingDistance(const BinaryDescriptor& a, const BinaryDescriptor& b);

// The k-majority centre of binary descriptors: each bit is 1 where at least half of them have it set (DBoW2's
// rule; a tie gives 1). An empty set gives all zeros.
BinaryDescriptor kMajorityCentre(const std::vector<const BinaryDescriptor*>& members);

struct VocabularyTrainingSettings {
  int branching = 10;        // k
  int levels = 5;            // L: words are at most L levels below the root
  std::uint64_t seed = 1;    // k-means++ seeding; each node draws from its own stream, derived from this and its id
  int max_iterations = 100;  // k-means rounds per node (it usually converges much earlier)
};

struct VocabularyInfo {
  int branching = 0, levels = 0;
  std::size_t nodes = 0, words = 0;  // nodes include the root
  std::uint64_t training_images = 0, training_descriptors = 0;
};

class Vocabulary {
 public:
  // An empty vocabulary (no words): transform() gives empty vectors.
  Vocabulary() = default;

  // Trains on the descriptors of a set of images: one N x 32 CV_8U matrix per image (the IDF weights count images).
  // Deterministic: the same inputs and settings give the same vocabulary (and file), byte for byte.
  // Throws std::invalid_argument for bad settings or descriptors that are not N x 32 CV_8U.
  static Vocabulary train(const std::vector<cv::Mat>& descriptors_per_image, const VocabularyTrainingSettings& s);

  // Binary file (format in docs/vocabulary.md). load() throws InputError ("FILE: what") for a missing, truncated,
  // corrupt or wrong-version file; save() writes through FILE.tmp and a rename, and throws std::runtime_error naming
  // the file when it cannot be written.
  static Vocabulary load(const std::filesystem::path& file);
  void save(const std::filesystem::path& file) const;

  VocabularyInfo info() const;
  bool empty() const { return word_nodes_.empty(); }
  std::size_t wordCount() const { return word_nodes_.size(); }
  int branching() const { return branching_; }
  int levels() const { return levels_; }

  // The word of one descriptor (greedy descent: at each level the nearest child) and the node above it at
  // `node_level` (0 = root; a word shallower than that level is its own node). Requires a non-empty vocabulary.
  WordId word(const BinaryDescriptor& d, NodeId* node_at_level = nullptr, int node_level = 0) const;
  double wordWeight(WordId w) const { return word_weights_[w]; }

  // The TF-IDF vector of an image's descriptors (N x 32 CV_8U) and its direct index at `node_level` (ORB-SLAM uses
  // the level 4 above the words of a 6-level tree, i.e. level 2). Words of weight 0 (seen in every training image)
  // are left out of both, as DBoW2 does.
  void transform(const cv::Mat& descriptors, BowVector& bow, FeatureVector& features, int node_level) const;
  BowVector transform(const cv::Mat& descriptors) const;

  // DBoW2's L1 score of two L1-normalised vectors: 1 - |a - b|_1 / 2, in [0, 1] (1 for equal vectors).
  static double score(const BowVector& a, const BowVector& b);

  bool operator==(const Vocabulary& o) const;

 private:
  static constexpr std::uint32_t kNoParent = 0xffffffffu;
  // Derived tables (children, levels, words) from parents_; throws std::runtime_error if they are inconsistent.
  void index();

  int branching_ = 0, levels_ = 0;
  std::uint64_t training_images_ = 0, training_descriptors_ = 0;
  // Nodes in creation order; the children of a node are consecutive. Node 0 is the root.
  std::vector<std::uint32_t> parents_;
  std::vector<BinaryDescriptor> centres_;
  std::vector<double> word_weights_;  // per word (words are the leaves, numbered in node order)
  // Derived by index():
  std::vector<std::uint32_t> first_child_, child_count_, node_level_, node_word_;
  std::vector<NodeId> word_nodes_;

  friend class VocabularyTrainer;
};

}  // namespace ilslam
