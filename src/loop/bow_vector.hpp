#pragma once
// The two views of an image in a vocabulary (DBoW2's BowVector and FeatureVector). Only types here, so that frames
// and keyframes can carry them without depending on the vocabulary itself.
#include <cstdint>
#include <map>
#include <vector>

namespace ilslam {

using WordId = std::uint32_t;
using NodeId = std::uint32_t;

// Word id -> TF-IDF weight, L1-normalised (the weights of an image sum to 1).
using BowVector = std::map<WordId, double>;

// Node id at the direct-index level -> indices of the keypoints whose descriptors fall below that node (ascending).
// Two views' keypoints under the same node are the candidates for matching them (ORB-SLAM's searchByBoW).
using FeatureVector = std::map<NodeId, std::vector<std::uint32_t>>;

// The tree level (0 = root) of the direct index that frames and keyframes carry: ORB-SLAM's (4 levels above the
// words of its 6-level, k = 10 tree), about 100 nodes, so a keypoint is compared with ~1 % of the other view's.
constexpr int kDirectIndexLevel = 2;

}  // namespace ilslam
