#include "loop/keyframe_database.hpp"

#include <algorithm>
#include <iterator>
#include <set>

#include "loop/vocabulary.hpp"

namespace ilslam {

void KeyFrameDatabase::add(const KeyFramePtr& kf) {
  if (!kf || kf->bow.empty()) return;
  std::lock_guard<std::mutex> l(mutex_);
  if (!keyframes_.emplace(kf->id, kf).second) return;
  for (const auto& [word, weight] : kf->bow) inverted_[word].push_back(kf);
}

void KeyFrameDatabase::erase(const KeyFrame* kf) {
  if (!kf) return;
  std::lock_guard<std::mutex> l(mutex_);
  auto it = keyframes_.find(kf->id);
  if (it == keyframes_.end() || it->second.get() != kf) return;
  keyframes_.erase(it);
  for (const auto& [word, weight] : kf->bow) {
    auto list = inverted_.find(word);
    if (list == inverted_.end()) continue;
    auto& v = list->second;
    v.erase(std::remove_if(v.begin(), v.end(), [&](const KeyFramePtr& k) { return k.get() == kf; }), v.end());
    if (v.empty()) inverted_.erase(list);
  }
}

void KeyFrameDatabase::clear() {
  std::lock_guard<std::mutex> l(mutex_);
  inverted_.clear();
  keyframes_.clear();
}

std::size_t KeyFrameDatabase::size() const {
  std::lock_guard<std::mutex> l(mutex_);
  return keyframes_.size();
}

bool KeyFrameDatabase::contains(const KeyFrame* kf) const {
  std::lock_guard<std::mutex> l(mutex_);
  auto it = keyframes_.find(kf->id);
  return it != keyframes_.end() && it->second.get() == kf;
}

std::map<KeyFrame*, std::pair<int, KeyFramePtr>, KeyFrameIdLess> KeyFrameDatabase::sharingWords(
    const BowVector& bow, const std::vector<KeyFrame*>& excluded) const {
  const std::set<const KeyFrame*> skip(excluded.begin(), excluded.end());
  std::map<KeyFrame*, std::pair<int, KeyFramePtr>, KeyFrameIdLess> shared;
  for (const auto& [word, weight] : bow) {
    auto list = inverted_.find(word);
    if (list == inverted_.end()) continue;
    for (const KeyFramePtr& kf : list->second) {
      if (skip.count(kf.get())) continue;
      auto& entry = shared[kf.get()];
      if (!entry.second) entry.second = kf;
      ++entry.first;
    }
  }
  for (auto it = shared.begin(); it != shared.end();) it = it->first->isBad() ? shared.erase(it) : std::next(it);
  return shared;
}

KeyFrameDatabase::Scores KeyFrameDatabase::scoreFrequentSharers(const BowVector& bow,
                                                                const std::vector<KeyFrame*>& excluded) const {
  const auto shared = sharingWords(bow, excluded);
  int most = 0;
  for (const auto& [kf, entry] : shared) most = std::max(most, entry.first);
  const double min_common = 0.8 * most;
  Scores scored;
  for (const auto& [kf, entry] : shared)
    if (entry.first > min_common) scored[kf] = {Vocabulary::score(bow, kf->bow), entry.second};
  return scored;
}

std::vector<KeyFramePtr> KeyFrameDatabase::bestOfGroups(const Scores& scored, const std::vector<KeyFrame*>& starters) {
  struct Group {
    double sum;
    KeyFramePtr best;
  };
  std::vector<Group> groups;
  double best_sum = 0;
  for (KeyFrame* start : starters) {
    const auto& [score, ptr] = scored.at(start);
    Group g{score, ptr};
    double best_score = score;
    for (KeyFrame* n : start->bestCovisible(10)) {
      auto it = scored.find(n);
      if (it == scored.end()) continue;
      g.sum += it->second.first;
      if (it->second.first > best_score) best_score = it->second.first, g.best = it->second.second;
    }
    best_sum = std::max(best_sum, g.sum);
    groups.push_back(std::move(g));
  }
  // Best sum first; equal sums by keyframe id, so that the order never depends on pointers.
  std::stable_sort(groups.begin(), groups.end(), [](const Group& a, const Group& b) { return a.sum > b.sum; });
  std::vector<KeyFramePtr> out;
  std::set<const KeyFrame*> taken;
  for (const Group& g : groups)
    if (g.sum > 0.75 * best_sum && taken.insert(g.best.get()).second) out.push_back(g.best);
  return out;
}

std::vector<KeyFramePtr> KeyFrameDatabase::relocalisationCandidates(const BowVector& bow, int best_single) const {
  std::lock_guard<std::mutex> l(mutex_);
  const Scores scored = scoreFrequentSharers(bow, {});
  std::vector<KeyFrame*> starters;
  for (const auto& [kf, entry] : scored) starters.push_back(kf);
  std::vector<KeyFramePtr> out = bestOfGroups(scored, starters);
  if (best_single <= 0) return out;
  std::vector<std::pair<double, KeyFramePtr>> singles;  // in id order, so equal scores keep a fixed order
  for (const auto& [kf, entry] : scored) {
    const KeyFrame* candidate = kf;  // a lambda may not name a structured binding before C++20
    if (std::none_of(out.begin(), out.end(), [candidate](const KeyFramePtr& c) { return c.get() == candidate; }))
      singles.push_back(entry);
  }
  const std::size_t n = std::min<std::size_t>(singles.size(), static_cast<std::size_t>(best_single));
  std::partial_sort(singles.begin(), singles.begin() + static_cast<std::ptrdiff_t>(n), singles.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t k = 0; k < n; ++k) out.push_back(singles[k].second);
  return out;
}

std::vector<KeyFramePtr> KeyFrameDatabase::loopCandidates(const KeyFrame& query, double min_score) const {
  std::vector<KeyFrame*> excluded = query.covisible();
  excluded.push_back(const_cast<KeyFrame*>(&query));
  std::lock_guard<std::mutex> l(mutex_);
  const Scores scored = scoreFrequentSharers(query.bow, excluded);
  std::vector<KeyFrame*> starters;
  for (const auto& [kf, entry] : scored)
    if (entry.first >= min_score) starters.push_back(kf);
  return bestOfGroups(scored, starters);
}

}  // namespace ilslam
