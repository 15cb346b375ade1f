#include "eval/kidnap_recovery.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "eval/pose_lookup.hpp"

namespace ilslam {

bool insideGap(const std::vector<FrameGap>& gaps, double first_stamp, double stamp) {
  const double t = stamp - first_stamp;
  return std::any_of(gaps.begin(), gaps.end(), [t](const FrameGap& g) { return t >= g.start_s && t < g.end_s(); });
}

std::vector<GapRecovery> gapRecoveries(const std::vector<FrameGap>& gaps, double first_stamp,
                                       const std::vector<double>& frame_stamps,
                                       const std::vector<double>& relocalisation_stamps,
                                       const std::vector<double>& map_start_stamps, const Trajectory& estimate_in,
                                       const Trajectory& ground_truth_in) {
  const Trajectory estimate = sortedByStamp(estimate_in), ground_truth = sortedByStamp(ground_truth_in);
  std::vector<FrameGap> sorted = gaps;
  std::sort(sorted.begin(), sorted.end(), [](const FrameGap& a, const FrameGap& b) { return a.start_s < b.start_s; });
  // The first stamp of `stamps` in [from, to).
  auto firstIn = [](const std::vector<double>& stamps, double from, double to) -> std::optional<double> {
    std::optional<double> best;
    for (double s : stamps)
      if (s >= from && s < to && (!best || s < *best)) best = s;
    return best;
  };
  std::vector<GapRecovery> out;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    GapRecovery r;
    r.gap = sorted[i];
    const double next =
        i + 1 < sorted.size() ? first_stamp + sorted[i + 1].start_s : std::numeric_limits<double>::infinity();
    r.first_stamp_after = firstIn(frame_stamps, first_stamp + r.gap.end_s(), next);
    if (r.first_stamp_after) {
      const double back = *r.first_stamp_after;
      if (const auto s = firstIn(relocalisation_stamps, back, next)) {
        r.relocalised_after_s = *s - back;
        // The last frame before the gap (the frames are ascending).
        const auto before = std::lower_bound(frame_stamps.begin(), frame_stamps.end(), first_stamp + r.gap.start_s);
        if (before != frame_stamps.begin()) {
          const double b = *(before - 1);
          const auto eb = poseNear(estimate, b), er = poseNear(estimate, *s), gb = poseNear(ground_truth, b),
                     gr = poseNear(ground_truth, *s);
          if (eb && er && gb && gr)
            r.relocalisation_error_m =
                ((eb->inverse() * *er).translation() - (gb->inverse() * *gr).translation()).norm();
        }
      }
      if (const auto s = firstIn(map_start_stamps, back, next)) r.new_map_after_s = *s - back;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace ilslam
