#include "eval/ate.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "io/association.hpp"

namespace ilslam {

AteResult computeAte(const Trajectory& ground_truth, const Trajectory& estimate, const AteOptions& options) {
  std::vector<double> a, b;
  a.reserve(ground_truth.size());
  b.reserve(estimate.size());
  for (const auto& p : ground_truth) a.push_back(p.timestamp);
  for (const auto& p : estimate) b.push_back(p.timestamp);
  const auto matches = associateStamps(a, b, {options.max_difference, options.offset});
  if (matches.size() < 3)
    throw std::invalid_argument(fmt::format(
        "only {} pose pairs match within {} s (ground truth has {} poses, estimate {}); are these the right files, "
        "and is the offset right?",
        matches.size(), options.max_difference, ground_truth.size(), estimate.size()));

  AteResult r;
  std::vector<Eigen::Vector3d> est;
  est.reserve(matches.size());
  for (auto [i, j] : matches) {
    r.stamps.push_back(a[i]);
    r.gt.push_back(ground_truth[i].translation);
    est.push_back(estimate[j].translation * options.scale);
  }
  r.alignment = alignPoints(est, r.gt, options.sim3);
  r.aligned.reserve(est.size());
  r.errors.reserve(est.size());
  for (std::size_t k = 0; k < est.size(); ++k) {
    r.aligned.push_back(r.alignment.apply(est[k]));
    r.errors.push_back((r.aligned.back() - r.gt[k]).norm());
  }
  r.stats = summarize(r.errors);
  return r;
}

}  // namespace ilslam
