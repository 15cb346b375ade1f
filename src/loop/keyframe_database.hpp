#pragma once
// The keyframe database: an inverted file (word -> keyframes whose bag of words contains it) for finding the
// keyframes that look like a frame (relocalisation) or like another keyframe (loop detection), with ORB-SLAM's
// candidate rules. Thread-safe: tracking queries it while local mapping removes culled keyframes.
#include <map>
#include <mutex>
#include <vector>

#include "loop/bow_vector.hpp"
#include "map/keyframe.hpp"

namespace ilslam {

class KeyFrameDatabase {
 public:
  // Indexes a keyframe by its bag of words (a keyframe without one is ignored). Adding twice is a no-op.
  void add(const KeyFramePtr& kf);
  void erase(const KeyFrame* kf);
  void clear();
  std::size_t size() const;  // keyframes held
  bool contains(const KeyFrame* kf) const;

  // Keyframes that may show what a frame with this bag of words shows, best first (ORB-SLAM's rules): those sharing
  // words with it; of them, those with more than 0.8 x the most shared words are scored; each scored keyframe's
  // score is summed with those of its 10 best covisible keyframes that were scored too, and the best-scoring keyframe
  // of that group stands for it; groups with more than 0.75 x the best sum are kept. Bad keyframes are skipped.
  // Then, not in ORB-SLAM: the `best_single` scored keyframes with the highest scores of their own that are not
  // candidates yet, best first. Group sums favour places mapped with many keyframes, so a place seen once by a sparse
  // keyframe loses to a look-alike that many keyframes share (the second turn of a loop after a loop closure densified
  // it); the keyframe that really shows the place still scores best alone.
  std::vector<KeyFramePtr> relocalisationCandidates(const BowVector& bow, int best_single = 0) const;

  // The same for a keyframe, for loop detection: its covisible keyframes and itself are excluded, and only keyframes
  // scoring at least min_score (usually the lowest score of the keyframe against its own neighbours) start a group.
  std::vector<KeyFramePtr> loopCandidates(const KeyFrame& kf, double min_score) const;

 private:
  using Scores = std::map<KeyFrame*, std::pair<double, KeyFramePtr>, KeyFrameIdLess>;
  // Keyframes sharing words with `bow` (except `excluded`) with how many words they share.
  std::map<KeyFrame*, std::pair<int, KeyFramePtr>, KeyFrameIdLess> sharingWords(
      const BowVector& bow, const std::vector<KeyFrame*>& excluded) const;
  // The 0.8 x most-common-words filter, then scores of those left.
  Scores scoreFrequentSharers(const BowVector& bow, const std::vector<KeyFrame*>& excluded) const;
  // Groups of each starter with its 10 best covisible scored keyframes; the best keyframe of each group with a sum
  // above 0.75 x the best sum, best sum first.
  static std::vector<KeyFramePtr> bestOfGroups(const Scores& scored, const std::vector<KeyFrame*>& starters);

  mutable std::mutex mutex_;
  std::map<WordId, std::vector<KeyFramePtr>> inverted_;
  std::map<std::uint64_t, KeyFramePtr> keyframes_;  // by id
};

}  // namespace ilslam
