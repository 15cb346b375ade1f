#pragma once
// How a run recovered from each gap of a kidnapped sequence (frames cut out, so that the camera reappears
// elsewhere): when, after the first frame past the gap, tracking relocalised into a map it had (issue 19: within 1 s
// in >= 95 % of trials), or started a new map instead, and how far the relocalised pose was from the truth.
#include <optional>
#include <vector>

#include "ilslam/pose.hpp"

namespace ilslam {

struct FrameGap {
  double start_s = 0, duration_s = 0;  // seconds since the first frame: no frame in [start_s, start_s + duration_s)
  double end_s() const { return start_s + duration_s; }
};

struct GapRecovery {
  FrameGap gap;
  std::optional<double> first_stamp_after;    // the first frame past the gap (none: the sequence ended)
  std::optional<double> relocalised_after_s;  // the first relocalisation before the next gap, from that frame
  std::optional<double> new_map_after_s;      // the first new map started there, likewise
  // How wrong the relocalised pose is: the error of the estimated motion from the last frame before the gap to the
  // relocalised frame against the true motion (metres). Local, so a relocalisation to the right place counts as
  // right however the rest of the run drifted, and one to a copy of the place (repeated texture) shows its offset.
  std::optional<double> relocalisation_error_m;
};

// `frame_stamps`: the stamps of the frames the run was given, ascending; `first_stamp`: the sequence's first frame
// (gaps count from it); `estimate` and `ground_truth` (may be empty) give the relocalisation error (poses within
// 20 ms of the frames' stamps).
std::vector<GapRecovery> gapRecoveries(const std::vector<FrameGap>& gaps, double first_stamp,
                                       const std::vector<double>& frame_stamps,
                                       const std::vector<double>& relocalisation_stamps,
                                       const std::vector<double>& map_start_stamps, const Trajectory& estimate,
                                       const Trajectory& ground_truth);

// True when `stamp` lies in one of the gaps.
bool insideGap(const std::vector<FrameGap>& gaps, double first_stamp, double stamp);

}  // namespace ilslam
