#pragma once
// What `ilslam run` writes beside its trajectories for the report and for other tools: the per-frame log
// (OUT/frames.csv), the map as a PLY file (OUT/map.ply, and --export-map), a dense coloured cloud from the
// keyframes without their dynamic regions (--export-dense), and each frame's dynamic mask (--save-masks).
#include <filesystem>
#include <string>
#include <vector>

#include "ilslam/system.hpp"
#include "report/ply.hpp"

namespace ilslam::cli {

// One row per tracked frame: timestamp, state, keyframe, mode, q, keypoints, removed_regions, removed_epipolar,
// removed_reprojection, inliers, line_inliers, far_inliers, lines, extraction_ms, tracking_ms, mapping_ms, detector_ms,
// lines_ms, frame_ms.
class FrameLog {
 public:
  static const char* header();
  void add(double timestamp, const TrackOutput& out, double frame_ms);
  void write(const std::filesystem::path& file) const;  // throws std::runtime_error
  std::size_t size() const { return rows_.size(); }

 private:
  std::vector<std::string> rows_;
};

// The map as PLY vertices: the map points (their colour), then both endpoints of each map line (orange), then the
// keyframe positions (red); the edges are the map lines. Comments record `map_points N`, `map_lines L`,
// `keyframes K`.
PlyCloud mapCloud(const MapSnapshot& map);

// Every keyframe's kept depth back-projected (pixels of its dynamic mask and beyond max_depth_m left out), in
// world coordinates, averaged per voxel of voxel_m (position and colour). Needs SystemSettings::
// keyframe_image_step > 0 during the run; throws std::invalid_argument when no keyframe kept its images.
PlyCloud denseCloud(const MapSnapshot& map, double voxel_m, double max_depth_m);

// OUT/masks/NAME.png: the dynamic mask (255 = dynamic) of a frame, named like its rgb image.
void saveDynamicMask(const std::filesystem::path& file, const cv::Mat& mask, const cv::Size& size);

// OUT/map.ply always (the report's 3D view), the same to export_map and a dense cloud to export_dense when those
// are given. max_depth_m bounds the dense cloud's depth (the sensor's reliable range).
void writeMapFiles(const MapSnapshot& map, const std::filesystem::path& out_dir,
                   const std::filesystem::path& export_map, const std::filesystem::path& export_dense, double voxel_m,
                   double max_depth_m);
// A copy of the sequence's ground truth in OUT, so that the report can be made from the run folder alone.
void copyGroundTruth(const std::filesystem::path& ground_truth, const std::filesystem::path& out_dir);

}  // namespace ilslam::cli
