#pragma once
// How right each place match of the back end was: the relative pose that verification measured between the two
// keyframes against their true relative pose. Sequences that revisit a place (the real fr3 paths go back and forth)
// close loops that are right; a false loop is one whose measured relative pose is wrong.
#include <optional>
#include <vector>

#include "ilslam/types.hpp"

namespace ilslam {

struct PlaceMatchError {
  double translation_m = 0, rotation_deg = 0;
  // Beyond either bound the match put the current keyframe at a place it was not: a false loop or a wrong merge.
  static constexpr double kMaxTranslationM = 0.05, kMaxRotationDeg = 3.0;
  bool wrong() const { return translation_m > kMaxTranslationM || rotation_deg > kMaxRotationDeg; }
};

// Per match, its error against `ground_truth` (camera-to-world poses, any order; within 20 ms of both keyframes'
// stamps), or none where the ground truth has no pose there.
std::vector<std::optional<PlaceMatchError>> placeMatchErrors(const std::vector<PlaceMatch>& matches,
                                                             const Trajectory& ground_truth);

}  // namespace ilslam
