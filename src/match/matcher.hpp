#pragma once
// Matching of ORB keypoints to map points and to each other: by projection (with the predicted pose), by
// descriptor (reference keyframe, relocalisation), for triangulation between keyframes, and fusion of duplicates.
#include <Eigen/Core>
#include <vector>

#include "map/frame.hpp"
#include "map/keyframe.hpp"

namespace ilslam {

constexpr int kMatchThresholdHigh = 100, kMatchThresholdLow = 50;

// Where a map point projects in a frame, if it is in the frustum (in front, inside the image, within its scale
// range, seen at less than 60 degrees from its mean viewing direction).
struct Projection {
  double u = 0, v = 0, u_right = 0;
  int level = 0;
  double view_cos = 0;
};
bool projectInFrustum(const MapPoint& p, const Eigen::Isometry3d& T_cw, const SensorModel& s, Projection& out,
                      double min_view_cos = 0.5);

// Last frame's matched points into the current frame, around where they project with cur.T_cw (radius th *
// level scale). Returns the number of new matches.
int matchByProjection(Frame& cur, const Frame& last, double th);
// Local map points into the frame; `th` scales the search radius (1 normally, larger after relocalisation).
int matchByProjection(Frame& f, const std::vector<MapPointPtr>& points, double th);
// A keyframe's points into a frame by projection with a given pose (relocalisation refinement); skips points
// already matched. Returns new matches.
int matchByProjection(Frame& f, const KeyFrame& kf, const std::vector<char>& already, double th, int max_dist);
// Every map point of the keyframe against every keypoint of the frame by descriptor: nearest with a ratio test.
int matchByDescriptor(const KeyFrame& kf, Frame& f, double ratio, std::vector<MapPointPtr>& matches);
// Unmatched keypoint pairs of two keyframes consistent with their epipolar geometry, for triangulation.
std::vector<std::pair<std::size_t, std::size_t>> matchForTriangulation(const KeyFrame& a, const KeyFrame& b);
// Projects points into the keyframe and fuses: a keypoint with no point gets the observation, one with another
// point keeps whichever has more observations. Returns the number of fused points.
int fuse(KeyFrame& kf, const std::vector<MapPointPtr>& points, double th);

// ORB-SLAM's rotation consistency check: matches between two views of a rigid scene rotate their keypoints by
// about the same angle; of `matched` (frame keypoint, angle difference in degrees) only those in the three most
// common of 30 angle bins keep their point in `points` (the 2nd and 3rd bins only with a tenth of the first's).
void keepConsistentRotations(std::vector<std::pair<std::size_t, float>>& matched, std::vector<MapPointPtr>& points);

}  // namespace ilslam
