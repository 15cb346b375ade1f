#pragma once
// Values the system reports (tracking state, the feature-aware score, removal outcome, mapping and loop statistics,
// map file information), shared by the public API and the modules that produce them.
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "ilslam/pose.hpp"
#include "ilslam/settings.hpp"

namespace ilslam {

enum class FeatureMode { Point, PointLine };
const char* toString(FeatureMode m);

struct FeatureQuality {
  static constexpr int kG = FeatureQualitySettings::kCells * FeatureQualitySettings::kCells;
  double score = 0;                // Q with the settings' c_base
  std::array<int, kG> counts{};    // c_i, row-major cells
  std::array<double, kG> sigma{};  // sigma_i (0 for an empty cell)
  double meanCount() const;
  // Q of these counts and spreads with another c_base (calibration recomputes it).
  double scoreWith(double c_base) const;
};

enum class EpipolarOutcome { Checked, NoPreviousFrame, TooFewMatches, NoMotion, Degenerate, Untrusted };
const char* toString(EpipolarOutcome o);

// Weak: the frame has a pose, but from few inliers or the motion model alone (recently lost, as ORB-SLAM3 says).
enum class TrackingState { NotInitialized, Ok, Weak, Lost };
const char* toString(TrackingState s);

struct MappingStats {
  std::size_t keyframes_processed = 0, points_created = 0, points_culled = 0, points_fused = 0;
  std::size_t keyframes_culled = 0, ba_runs = 0, ba_aborted = 0;
  std::size_t points_culled_dynamic = 0;  // points tracking saw on moving objects (MapPoint::onMovingObject)
  std::size_t lines_created = 0, lines_culled = 0, line_matches_added = 0;
};

// A verified place match of the back end (a loop, or a merge of two maps): the two keyframes' stamps and the pose of
// the current keyframe in the matched keyframe's camera frame as the verification measured it, so that a run with
// ground truth can tell a right match from a false one (eval/place_match_error.hpp).
struct PlaceMatch {
  double stamp = 0, matched_stamp = 0;
  Eigen::Isometry3d current_in_matched = Eigen::Isometry3d::Identity();
};

struct LoopStats {
  std::size_t candidates = 0;  // consistent candidates that went to geometric verification
  std::size_t rejected = 0;    // of them, rejected by it
  std::size_t loops_closed = 0;
  std::size_t maps_merged = 0;  // verified matches between two maps of the atlas: the newer one merged
  std::vector<PlaceMatch> merges;
  std::size_t global_ba_runs = 0, global_ba_aborted = 0;
  double global_ba_ms = 0;  // total wall time of the finished global BAs (optimisation and merge)
  std::vector<PlaceMatch> loops;
};

// What a map depends on; written into the header, compared on load.
struct MapFileHeader {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};
  double bf = 0;
  int orb_levels = 0;
  double orb_scale_factor = 0;
  std::uint64_t vocabulary_words = 0;        // 0: made without a vocabulary (keyframes have no bag of words)
  std::uint64_t vocabulary_fingerprint = 0;  // vocabularyFingerprint() of it
};

struct MapFileInfo {
  std::filesystem::path file;
  std::uint64_t bytes = 0;
  std::size_t keyframes = 0, keyframes_culled = 0, points = 0, lines = 0;  // keyframes: active ones
  double ms = 0;  // the whole save or load (System's: with the keyframe database)
  MapFileHeader header;
};

}  // namespace ilslam
