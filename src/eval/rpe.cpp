#include "eval/rpe.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

#include "eval/statistics.hpp"

namespace ilslam {

DeltaUnit parseDeltaUnit(const std::string& unit) {
  if (unit == "s") return DeltaUnit::Seconds;
  if (unit == "f") return DeltaUnit::Frames;
  if (unit == "m") return DeltaUnit::Metres;
  if (unit == "rad") return DeltaUnit::Radians;
  if (unit == "deg") return DeltaUnit::Degrees;
  throw std::invalid_argument("unknown delta unit '" + unit + "' (expected s, f, m, rad or deg)");
}

namespace {

// find_closest_index of evaluate_rpe.py, kept to the letter: a bisection that remembers the closest value seen,
// which is not always the globally closest one; matching the tool means matching this.
std::size_t findClosestIndex(const std::vector<double>& L, double t) {
  std::size_t beginning = 0, end = L.size(), best = 0;
  double difference = std::abs(L[0] - t);
  while (beginning < end) {
    const std::size_t middle = (end + beginning) / 2;
    if (std::abs(L[middle] - t) < difference) {
      difference = std::abs(L[middle] - t);
      best = middle;
    }
    if (t == L[middle]) return middle;
    if (L[middle] < t) beginning = middle + 1;
    else end = middle;
  }
  return best;
}

// ominus(a, b) = a^-1 b.
Eigen::Isometry3d ominus(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return a.inverse() * b; }

std::vector<double> indexAlong(const std::vector<Eigen::Isometry3d>& poses, const std::vector<double>& stamps,
                               DeltaUnit unit) {
  std::vector<double> index(poses.size(), 0.0);
  switch (unit) {
    case DeltaUnit::Seconds: return stamps;
    case DeltaUnit::Frames: std::iota(index.begin(), index.end(), 0.0); return index;
    default: break;
  }
  double sum = 0;
  for (std::size_t k = 0; k + 1 < poses.size(); ++k) {
    const Eigen::Isometry3d motion = ominus(poses[k + 1], poses[k]);
    if (unit == DeltaUnit::Metres) sum += motion.translation().norm();
    else sum += rotationAngle(motion.linear()) * (unit == DeltaUnit::Degrees ? 180.0 / M_PI : 1.0);
    index[k + 1] = sum;
  }
  return index;
}

}  // namespace

RpeResult computeRpe(const Trajectory& ground_truth, const Trajectory& estimate, const RpeOptions& options) {
  if (ground_truth.size() < 2 || estimate.size() < 2)
    throw std::invalid_argument("RPE needs at least 2 poses in each trajectory");
  auto sorted = [](const Trajectory& t) {
    Trajectory s = t;
    std::stable_sort(s.begin(), s.end(), [](const auto& x, const auto& y) { return x.timestamp < y.timestamp; });
    return s;
  };
  const Trajectory gt = sorted(ground_truth), est = sorted(estimate);
  std::vector<double> gt_stamps, est_stamps;
  std::vector<Eigen::Isometry3d> gt_T, est_T;
  for (const auto& p : gt) {
    gt_stamps.push_back(p.timestamp);
    gt_T.push_back(p.isometry());
  }
  for (const auto& p : est) {
    est_stamps.push_back(p.timestamp);
    est_T.push_back(p.isometry());
  }

  // The tool's overlap check: how many distinct estimate stamps map back onto themselves through the ground truth.
  std::set<std::size_t> returned;
  for (double t : est_stamps) {
    const double t_gt = gt_stamps[findClosestIndex(gt_stamps, t + options.offset)];
    returned.insert(findClosestIndex(est_stamps, t_gt - options.offset));
  }
  if (returned.size() < 2)
    throw std::invalid_argument(
        "too few overlapping time stamps between ground truth and estimate; are these the "
        "right files?");

  const std::vector<double> index = indexAlong(est_T, est_stamps, options.unit);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const std::size_t j = findClosestIndex(index, index[i] + options.delta);
    if (j != est.size() - 1) pairs.emplace_back(i, j);
  }
  if (options.max_pairs != 0 && pairs.size() > options.max_pairs) {
    std::mt19937_64 rng(options.seed);
    for (std::size_t k = 0; k < options.max_pairs; ++k) {
      std::uniform_int_distribution<std::size_t> pick(k, pairs.size() - 1);
      std::swap(pairs[k], pairs[pick(rng)]);
    }
    pairs.resize(options.max_pairs);
    std::sort(pairs.begin(), pairs.end());
  }

  std::vector<double> intervals;
  for (std::size_t k = 1; k < gt_stamps.size(); ++k) intervals.push_back(gt_stamps[k] - gt_stamps[k - 1]);
  const double gt_max_time_difference = 2.0 * summarize(intervals).median;

  RpeResult r;
  std::vector<double> trans, rot_deg;
  for (auto [i, j] : pairs) {
    const std::size_t g0 = findClosestIndex(gt_stamps, est_stamps[i] + options.offset);
    const std::size_t g1 = findClosestIndex(gt_stamps, est_stamps[j] + options.offset);
    if (std::abs(gt_stamps[g0] - (est_stamps[i] + options.offset)) > gt_max_time_difference ||
        std::abs(gt_stamps[g1] - (est_stamps[j] + options.offset)) > gt_max_time_difference)
      continue;
    Eigen::Isometry3d est_rel = ominus(est_T[j], est_T[i]);
    est_rel.translation() *= options.scale;
    const Eigen::Isometry3d error = ominus(est_rel, ominus(gt_T[g1], gt_T[g0]));
    const RpePair p{est_stamps[i],
                    est_stamps[j],
                    gt_stamps[g0],
                    gt_stamps[g1],
                    error.translation().norm(),
                    rotationAngle(error.linear())};
    r.pairs.push_back(p);
    trans.push_back(p.translation);
    rot_deg.push_back(p.rotation * 180.0 / M_PI);
  }
  if (r.pairs.size() < 2)
    throw std::invalid_argument(
        fmt::format("found only {} matching pose pairs; check the files and the delta", r.pairs.size()));
  r.translation = summarize(trans);
  r.rotation_deg = summarize(rot_deg);
  return r;
}

}  // namespace ilslam
