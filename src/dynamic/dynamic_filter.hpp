#pragma once
// Removal of keypoints on moving objects (the paper's "most aggressive" strategy, Sec. II-C):
// step 1 drops every keypoint inside a detected dynamic object (box, or mask when a segmentation model gives one);
// step 2 checks the rest against the epipolar geometry of the previous frame (DS-SLAM): keypoints tracked back by
// pyramidal LK optical flow, a fundamental matrix by RANSAC from matches outside dynamic regions, and keypoints
// farther than a threshold from their epipolar line removed. Degenerate geometry is detected and handled.
#include <algorithm>
#include <opencv2/core.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "ilslam/detection.hpp"
#include "ilslam/types.hpp"

namespace ilslam {

// Class name of the regions found by the geometric checks (DynamicSettings::moving_region_min_points).
inline const std::string kMovingClass = "moving";

// A detection of a dynamic class at or above the score.
inline bool isDynamic(const Detection& d, const DynamicSettings& s) {
  return d.score >= s.min_score && (s.classes.count(d.class_name) > 0 || d.class_name == kMovingClass);
}

// Whether the mask (CV_8U, non-zero = dynamic) is set at the pixel nearest to p (clamped into the image).
inline bool inMask(const cv::Mat& mask, cv::Point2f p) {
  const int x = std::clamp(cvRound(p.x), 0, mask.cols - 1), y = std::clamp(cvRound(p.y), 0, mask.rows - 1);
  return mask.at<uint8_t>(y, x) != 0;
}

// Mask (CV_8U, 255 = dynamic) of the detections of dynamic classes above the score. With `depth` (CV_32F metres,
// 0 = none, the image's size) boxes lose the pixels clearly behind their object (box_depth_margin_m).
cv::Mat dynamicRegionMask(const std::vector<Detection>& detections, cv::Size size, const DynamicSettings& settings,
                          const cv::Mat& depth = cv::Mat());

// The object's depth in a box: the median measured depth of the box's centre (the middle third of its width, the
// rows from 15 % to 60 % of its height: the torso of a standing or sitting person, above a desk in front of them).
// 0 when too little of it is measured.
float objectDepth(const cv::Mat& depth, const cv::Rect& box);

struct EpipolarResult {
  EpipolarOutcome outcome = EpipolarOutcome::NoPreviousFrame;
  int matches = 0;  // static flow matches used for the model
  int removed = 0;
  double threshold_px = 0;  // the distance beyond which keypoints were removed (after the noise adaptation)
  // The model the check used (Checked: F with x_cur^T F x_prev = 0; Degenerate: H with x_cur ~ H x_prev), for
  // checking line samples with the same geometry.
  cv::Matx33d F = cv::Matx33d::zeros(), H = cv::Matx33d::zeros();
};

// Every keypoint followed back into the previous frame (pyramidal LK with a forward-backward check). Computed
// apart from the check so that it can run while the detector is still busy with the frame.
struct FlowTracks {
  std::vector<cv::Point2f> prev;  // position in the previous frame
  std::vector<char> valid;        // tracked and consistent
  bool empty() const { return prev.empty(); }
};
FlowTracks trackToPreviousFrame(const cv::Mat& prev_gray, const cv::Mat& gray,
                                const std::vector<cv::KeyPoint>& keypoints);
FlowTracks trackToPreviousFrame(const cv::Mat& prev_gray, const cv::Mat& gray, const std::vector<cv::Point2f>& points);

// Step 2 on the keypoints still kept (keep[i] != 0); sets keep[i] = 0 for those found dynamic. `flow` from
// trackToPreviousFrame (empty: no previous frame).
EpipolarResult epipolarCheck(const FlowTracks& flow, const cv::Mat& prev_mask,
                             const std::vector<cv::KeyPoint>& keypoints, std::vector<char>& keep,
                             const DynamicSettings& settings);
// Both steps at once.
EpipolarResult epipolarCheck(const cv::Mat& prev_gray, const cv::Mat& prev_mask, const cv::Mat& gray,
                             const std::vector<cv::KeyPoint>& keypoints, std::vector<char>& keep,
                             const DynamicSettings& settings);

// A camera motion from the previous frame to the current one: X_cur = R(rvec) X_prev + tvec.
struct RigidMotion {
  cv::Vec3d rvec, tvec;
};

struct ReprojectionResult {
  bool checked = false;  // a trusted motion was found and the points were judged
  int matches = 0;       // static keypoints with flow and depth used for the motion
  int inliers = 0;
  int removed = 0;
  RigidMotion motion;  // the camera's motion, when checked
  // Each removed keypoint's position and its motion beyond the camera's (observed - predicted), when checked;
  // with `removed_before`, also the earlier removed ones that are off the motion.
  std::vector<cv::Point2f> removed_points, removed_motion;
};

// A 3 x 3 neighbourhood whose farthest depth exceeds the nearest by this factor straddles a depth edge.
inline constexpr float kDepthEdgeRatio = 1.05f;
// Previous-frame pixels (raw) lifted to 3D with the nearest measured depth of their 3 x 3 neighbourhood
// (`prev_depth`, CV_32F metres; K and dist as below); lifted[k] = 0 where nothing is measured (X[k] undefined).
// With X_far, a pixel on a depth edge (kDepthEdgeRatio) also gets the farthest depth there, and lifted[k] = 2.
std::vector<char> liftPrevious(const cv::Mat& prev_depth, const std::vector<cv::Point2f>& prev, const cv::Mat& K,
                               const cv::Mat& dist, std::vector<cv::Point3f>& X,
                               std::vector<cv::Point3f>* X_far = nullptr);

// Step 2b on the keypoints still kept: `prev_depth` (CV_32F metres, 0 = none) of the previous frame; K (3x3) and
// dist (empty, or OpenCV's distortion coefficients) of the camera, keypoints and flow in raw image pixels; `prior`
// the predicted motion, if any. Keypoints without a measured depth or untracked count neither way.
// `removed_before` (empty, or one flag per keypoint): keypoints an earlier check (the epipolar one) removed; they
// neither estimate the motion nor count as removed here, but those off the motion are reported in removed_points
// with the others, so that movingRegions sees all of a moving object's keypoints.
ReprojectionResult reprojectionCheck(const FlowTracks& flow, const cv::Mat& prev_depth, const cv::Mat& prev_mask,
                                     const cv::Mat& K, const cv::Mat& dist, const std::vector<cv::KeyPoint>& keypoints,
                                     std::vector<char>& keep, const DynamicSettings& settings,
                                     const std::optional<RigidMotion>& prior = std::nullopt,
                                     const std::vector<char>& removed_before = {});

// Whether each region's keypoints move with the camera, by the motion of a checked reprojection result: at least
// `moving_region_min_points` of its keypoints judged (flow and depth, as in the check) and at most
// `region_release_share` of them off the motion. consistent[i] (one per keypoint): judged and on the motion.
// A held "moving" region that moves with the camera was a false one (blur or noise made static keypoints look
// alike off the motion once): it is released and its keypoints come back.
std::vector<char> regionsMovingWithCamera(const std::vector<Detection>& regions, const FlowTracks& flow,
                                          const cv::Mat& prev_depth, const cv::Mat& K, const cv::Mat& dist,
                                          const std::vector<cv::KeyPoint>& keypoints, const ReprojectionResult& camera,
                                          const DynamicSettings& settings, std::vector<char>& consistent);

// Ratio of the smaller to the larger eigenvalue of the gradient structure tensor of `gray` (CV_8U) over the
// (2 half + 1)^2 window around p, the window of the optical flow: near 0 on a straight edge, where Lucas-Kanade
// cannot see motion along the edge (the aperture problem), near 1 on a corner or in 2D texture.
double flowConditioning(const cv::Mat& gray, cv::Point2f p, int half = 7);

// Groups of removed keypoints that lie together (moving_region_link_px) and move alike (motions within 2 px or
// half their size) with at least moving_region_min_points members, as boxes of class kMovingClass (grown by
// moving_region_margin_px).
// With `gray` (CV_8U, the current frame), keypoints whose flow is ill-conditioned (flowConditioning below
// moving_region_min_conditioning: on an edge) are left out of the groups.
std::vector<Detection> movingRegions(const ReprojectionResult& result, const DynamicSettings& settings,
                                     const cv::Mat& gray = cv::Mat());

}  // namespace ilslam
