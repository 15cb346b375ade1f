#include "settings/method_presets.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <stdexcept>

namespace ilslam {
namespace {

// Section III of the paper: YOLOv8 boxes of the previous frame remove every point and line (3 of 5 samples)
// inside them; then the epipolar check with F from the remaining matches removes points farther than 1 px from
// their epipolar lines (DS-SLAM's threshold) and lines with 3 samples beyond it; LSD lines, matched by length,
// angle and response, in tracking and local BA with endpoint residuals. Nothing else removes or adds.
void paperMethod(SystemSettings& s) {
  DynamicSettings& d = s.dynamic;
  d.enabled = true;
  d.use_masks = false;  // boxes, not instance masks
  d.box_margin_px = 0;
  d.box_depth_margin_m = 0;  // whole boxes: no refinement by depth
  d.hold_frames = 0;         // no detections held over missed frames
  d.reextract_below = 0;     // no second extraction outside the boxes
  d.epipolar = true;
  d.epipolar_threshold_px = 1.0;
  d.epipolar_noise_factor = 0;     // a fixed threshold
  d.min_motion_px = 0;             // F in every frame, however small the motion ...
  d.homography_ratio = 0;          // ... and never a homography in its place
  d.max_removed_share = 1.0;       // the check's result is always taken
  d.reprojection = false;          // no RGB-D reprojection check
  d.moving_region_min_points = 0;  // no moving regions found by the checks
  d.moving_region_epipolar = false;
  s.detector.asynchronous = false;
  s.detector.previous_frame = true;
  s.line_epipolar.min_samples = 3;
  s.line_epipolar.max_line_angle_deg = 0;  // every line by its samples' epipolar distances
  s.lines.half_resolution = false;         // LSD on the full image
  s.line_optimisation.kind = LineResidualKind::Endpoints;
}

}  // namespace

const std::vector<std::string>& methodPresetNames() {
  static const std::vector<std::string> names = {"default", "paper"};
  return names;
}

void applyMethodPreset(SystemSettings& s, const std::string& name) {
  if (name == "default") return;  // the settings as given
  if (name == "paper") {
    paperMethod(s);
  } else {
    throw std::invalid_argument(
        fmt::format("unknown preset '{}': expected one of {}", name, fmt::join(methodPresetNames(), ", ")));
  }
}

}  // namespace ilslam
