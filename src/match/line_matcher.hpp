#pragma once
// Line matching (paper Sec. II-B): map lines projected with a predicted pose are matched to a frame's or a
// keyframe's LSD lines inside a spatial window, by the descriptor distance of (length, angle, response) with a
// threshold and a ratio test, one to one.
#include <Eigen/Geometry>
#include <vector>

#include "feature/line_extractor.hpp"
#include "map/camera_model.hpp"
#include "map/frame.hpp"
#include "map/map_line.hpp"

namespace ilslam {

struct LineProjection {
  cv::Point2f s, e;
  float length = 0, angle = 0;
};
// Both endpoints in front of the camera and the midpoint inside the image.
bool projectLine(const Eigen::Vector3d& Pw_s, const Eigen::Vector3d& Pw_e, const Eigen::Isometry3d& T_cw,
                 const SensorModel& s, LineProjection& out);

// For every observed line, the index into `candidates` of its match (-1: none). Observed lines with taken[i] != 0
// are skipped. `window_px` is the largest perpendicular distance between the projected and the observed line.
std::vector<int> matchLinesByProjection(const std::vector<LineFeature>& observed, const std::vector<char>& taken,
                                        const Eigen::Isometry3d& T_cw, const SensorModel& sensor,
                                        const std::vector<MapLinePtr>& candidates, const LineSettings& settings,
                                        double window_px);
// The same into a frame: fills f.line_matches where still empty; returns the number of new matches.
int matchLinesByProjection(Frame& f, const std::vector<MapLinePtr>& candidates, const LineSettings& settings,
                           double window_px);

// Line to line between two images without 3D (the descriptor comparison bench): for each line of `a` the index
// of its match in `b` (-1: none), midpoints within `window_px`. With `lbd` (N x 32 binary LBD descriptors for
// a and b) the Hamming distance decides instead of our descriptor.
std::vector<int> matchLinesInWindow(const std::vector<LineFeature>& a, const std::vector<LineFeature>& b,
                                    const LineSettings& settings, double window_px, const cv::Mat* lbd_a = nullptr,
                                    const cv::Mat* lbd_b = nullptr);

// Perpendicular distance of point p from the infinite line through a and b.
double distanceToLine(const cv::Point2f& p, const cv::Point2f& a, const cv::Point2f& b);

}  // namespace ilslam
