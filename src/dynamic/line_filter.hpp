#pragma once
// Dynamic removal of line features (paper Sec. II-C), by their five samples (S, Q1, M, Q2, E):
// step 1 removes a line when 3 or more samples fall inside a dynamic region; step 2 when 3 or more samples are
// farther than the epipolar threshold from their epipolar lines, using the model the point check estimated.
//
// Correspondence of samples: each sample is followed into the previous frame by the same LK optical flow as the
// points (with its forward-backward check), not by position along a matched segment, so that a static line whose
// LSD endpoints differ between frames keeps consistent samples. Flow along an edge is poorly determined in the
// edge's own direction (the aperture problem), and a slide along the line moves a sample off its epipolar line
// by slide * |sin| of the angle between the two: a sample is only judged where its line is within 30 degrees of
// the epipolar line's direction (there the slide barely matters, and only there can the check see motion across
// the line at all). Samples that cannot be judged do not count for or against the line.
#include <opencv2/core.hpp>
#include <vector>

#include "dynamic/dynamic_filter.hpp"
#include "feature/line_extractor.hpp"
#include "ilslam/settings.hpp"

namespace ilslam {

enum class LineRemoval : uint8_t { Kept = 0, Region = 1, Epipolar = 2 };  // Epipolar: either geometric check

// Samples of the line inside the mask (CV_8U, non-zero = dynamic).
int samplesInMask(const LineFeature& line, const cv::Mat& mask);

// Step 2 for lines: `flow` follows the lines' samples (line-major, 5 per line) into the previous frame; `model`
// is the points' epipolar result. Sets removal[i] = Epipolar for lines found dynamic (only where still Kept).
// Returns the number removed.
int epipolarCheckLines(const std::vector<LineFeature>& lines, const FlowTracks& flow, const EpipolarResult& model,
                       const DynamicSettings& dynamic, const LineEpipolarSettings& settings,
                       std::vector<LineRemoval>& removal);

// Step 2b for lines: each sample lifted at its flowed position with the previous depth and moved by the motion
// the points' reprojection check found; the error is measured across the line (along it is the flow's aperture
// slide). Samples without flow or depth count neither way. Sets removal[i] = Epipolar; returns the number removed.
int reprojectionCheckLines(const std::vector<LineFeature>& lines, const FlowTracks& flow, const cv::Mat& prev_depth,
                           const cv::Mat& K, const cv::Mat& dist, const ReprojectionResult& result,
                           const DynamicSettings& dynamic, const LineEpipolarSettings& settings,
                           std::vector<LineRemoval>& removal);

// Sample positions, line-major, for trackToPreviousFrame.
std::vector<cv::Point2f> lineSamplePoints(const std::vector<LineFeature>& lines);

}  // namespace ilslam
