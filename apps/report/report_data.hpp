#pragma once
// Reads an `ilslam run` output folder into the JSON the report page draws: stats, the per-frame log, the
// feature-aware modes, the trajectory aligned to the ground truth as ATE aligns it, ATE and RPE over time, the map
// (decimated to max_points) with keyframe poses, and a few annotated frames as JPEG data URLs.
#include <filesystem>
#include <nlohmann/json.hpp>

namespace ilslam::cli {

struct ReportDataOptions {
  std::size_t max_points = 100000;  // map points shown in the 3D view (evenly decimated beyond)
  std::size_t max_frames = 6;       // annotated frames from OUT/frames/
  int jpeg_quality = 85;            // the frames are re-encoded: a PNG of a 640x480 frame is ~0.5 MB
};

// Throws InputError when RUN_DIR has no stats.json or a file in it is malformed.
nlohmann::json loadRunForReport(const std::filesystem::path& run_dir, const ReportDataOptions& options = {});

}  // namespace ilslam::cli
