#include "loop/global_bundle_adjuster.hpp"

#include <spdlog/spdlog.h>

#include "core/stopwatch.hpp"
#include "optimize/bundle_adjustment.hpp"

namespace ilslam {

KeyFrame* anchorOf(KeyFrame* preferred, const Observations& obs, const KeyFramePoses& poses) {
  if (preferred && poses.count(preferred)) return preferred;
  for (const auto& [k, idx] : obs)
    if (poses.count(k)) return k;
  return nullptr;
}

GlobalBundleAdjuster::GlobalBundleAdjuster(Map& map, LocalMapper& mapper, const LoopSettings& settings, bool threaded)
    : map_(map), mapper_(mapper), settings_(settings), threaded_(threaded) {}

GlobalBundleAdjuster::~GlobalBundleAdjuster() { stop(); }

void GlobalBundleAdjuster::start(std::uint64_t loop_kf_id) {
  stop();
  abort_ = false;
  running_ = true;
  if (threaded_) thread_ = std::thread([this, loop_kf_id] { run(loop_kf_id); });
  else run(loop_kf_id);
}

void GlobalBundleAdjuster::stop() {
  if (!thread_.joinable()) return;
  abort_ = true;
  thread_.join();
}

void GlobalBundleAdjuster::wait() {
  if (thread_.joinable()) thread_.join();
}

GlobalBundleAdjuster::Stats GlobalBundleAdjuster::stats() const {
  std::lock_guard<std::mutex> l(stats_mutex_);
  return stats_;
}

void GlobalBundleAdjuster::run(std::uint64_t loop_kf_id) {
  const auto t0 = std::chrono::steady_clock::now();
  // Points only (the paper): no map line is a parameter, unless the measurement baseline asks for them.
  const BundleProblem problem = buildGlobalProblem(map_, settings_.global_ba_lines, settings_.line_optimisation);
  BundleOutput out;
  const BundleResult r = runBundleAdjustment(problem, map_, &abort_, &out);
  bool merged = false;
  if (!r.aborted && !abort_) {
    mapper_.pause();
    if (!abort_) {
      std::lock_guard<std::mutex> lock(map_.updateMutex());
      // Keyframes made meanwhile were not in the BA: they follow their parent through the spanning tree.
      KeyFramePoses gba = out.poses, before;
      for (const auto& f : map_.keyFrames()) {
        if (f->parent()) continue;
        std::vector<KeyFrame*> stack{f.get()};
        while (!stack.empty()) {
          KeyFrame* k = stack.back();
          stack.pop_back();
          for (KeyFrame* c : k->children()) {
            if (c->isBad()) continue;
            if (!gba.count(c) && gba.count(k)) gba[c] = c->pose() * k->poseInverse() * gba[k];
            stack.push_back(c);
          }
        }
      }
      KeyFrame* newest = nullptr;
      for (auto& [k, T] : gba) {
        if (k->isBad()) continue;
        before[k] = k->pose();
        k->setPose(T);
        newest = k;
      }
      for (const auto& p : map_.mapPoints()) {
        if (p->isBad()) continue;
        if (auto it = out.positions.find(p.get()); it != out.positions.end()) {
          p->setPosition(it->second);
        } else {
          KeyFrame* a = anchorOf(p->reference(), p->observations(), before);
          if (!a) continue;
          p->setPosition(gba[a].inverse() * before[a] * p->position());
        }
        p->updateNormalAndDepth();
      }
      std::map<std::uint64_t, KeyFrame*> by_id;
      for (const auto& [k, T] : before) by_id[k->id] = k;
      for (const auto& l : map_.mapLines()) {  // lines are no BA parameters: they move with their keyframe
        if (l->isBad()) continue;
        if (auto it = out.line_endpoints.find(l.get()); it != out.line_endpoints.end()) {
          l->setEndpoints(it->second.first, it->second.second);
          continue;
        }
        KeyFrame* a = anchorOf(by_id.count(l->first_keyframe_id) ? by_id[l->first_keyframe_id] : nullptr,
                               l->observations(), before);
        if (!a) continue;
        const Eigen::Isometry3d move = gba[a].inverse() * before[a];
        l->setEndpoints(move * l->start(), move * l->end());
      }
      if (newest) {
        const Eigen::Isometry3d b = before[newest], n = gba[newest];
        for (const auto& q : mapper_.queuedKeyFrames()) {
          const Eigen::Isometry3d T_q = q->pose(), T_q_new = T_q * b.inverse() * n;
          const Eigen::Isometry3d move = T_q_new.inverse() * T_q;
          for (const auto& p : q->validMapPoints())
            if (p->reference() == q.get() && !out.positions.count(p.get())) p->setPosition(move * p->position());
          q->setPose(T_q_new);
        }
      }
      merged = true;
    }
    mapper_.resume();
  }
  {
    std::lock_guard<std::mutex> l(stats_mutex_);
    if (merged) {
      ++stats_.runs;
      stats_.ms += msSince(t0);
    } else {
      ++stats_.aborted;
    }
  }
  spdlog::debug("global BA after loop at keyframe {}: {} ({:.0f} ms)", loop_kf_id, merged ? "merged" : "aborted",
                msSince(t0));
  running_ = false;
}

}  // namespace ilslam
