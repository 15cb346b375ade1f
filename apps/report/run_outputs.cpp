#include "report/run_outputs.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <unordered_map>

namespace ilslam::cli {
namespace fs = std::filesystem;

const char* FrameLog::header() {
  return "timestamp,state,keyframe,mode,q,keypoints,removed_regions,removed_epipolar,removed_reprojection,inliers,"
         "line_inliers,far_inliers,lines,extraction_ms,tracking_ms,mapping_ms,detector_ms,lines_ms,frame_ms";
}

void FrameLog::add(double timestamp, const TrackOutput& o, double frame_ms) {
  rows_.push_back(fmt::format(
      "{:.6f},{},{},{},{:.4f},{},{},{},{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f}", timestamp,
      toString(o.state), o.keyframe ? 1 : 0, toString(o.mode), o.quality.score, o.keypoints, o.removed_by_regions,
      o.removed_by_epipolar, o.removed_by_reprojection, o.inliers, o.line_inliers, o.far_inliers, o.lines_extracted,
      o.extraction_ms, o.tracking_ms, o.mapping_ms, o.detection_ran ? o.detector_ms : 0.0, o.lines_ms, frame_ms));
}

void FrameLog::write(const fs::path& file) const {
  std::ofstream out(file);
  out << header() << "\n";
  for (const auto& r : rows_) out << r << "\n";
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
}

namespace {
PlyVertex vertexOf(const Eigen::Vector3d& p, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), r, g, b};
}
}  // namespace

PlyCloud mapCloud(const MapSnapshot& map) {
  PlyCloud c;
  c.comments = {
      "ilslam map: vertices are the map points, then the two endpoints of each map line, then the "
      "keyframe positions; edges are the map lines",
      fmt::format("map_points {}", map.points.size()), fmt::format("map_lines {}", map.lines.size()),
      fmt::format("keyframes {}", map.keyframes.size())};
  c.vertices.reserve(map.points.size() + 2 * map.lines.size() + map.keyframes.size());
  for (const auto& p : map.points) c.vertices.push_back(vertexOf(p.position, p.bgr[2], p.bgr[1], p.bgr[0]));
  const auto first_line_vertex = static_cast<std::int32_t>(c.vertices.size());
  for (std::size_t i = 0; i < map.lines.size(); ++i) {
    c.vertices.push_back(vertexOf(map.lines[i].start, 255, 140, 0));
    c.vertices.push_back(vertexOf(map.lines[i].end, 255, 140, 0));
    const auto v = first_line_vertex + 2 * static_cast<std::int32_t>(i);
    c.edges.push_back({v, v + 1});
  }
  for (const auto& kf : map.keyframes) c.vertices.push_back(vertexOf(kf.T_wc.translation(), 255, 0, 0));
  return c;
}

PlyCloud denseCloud(const MapSnapshot& map, double voxel_m, double max_depth_m) {
  if (voxel_m <= 0) throw std::invalid_argument("dense cloud: the voxel size must be > 0");
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d colour = Eigen::Vector3d::Zero();  // BGR sum
    int n = 0;
  };
  // Voxels keyed by their integer coordinates packed into 64 bits (21 bits each: +-10 km at 1 cm).
  auto key = [voxel_m](const Eigen::Vector3d& p) {
    const auto q = [&](double v) { return static_cast<std::uint64_t>(std::floor(v / voxel_m) + (1 << 20)) & 0x1FFFFF; };
    return (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
  };
  std::unordered_map<std::uint64_t, Cell> cells;
  std::vector<std::uint64_t> order;  // first-seen order: the same input gives the same file
  cv::Mat rays;                      // per kept pixel, the undistorted normalised ray (x, y) of its centre
  int step = 0, used = 0;
  for (const auto& kf : map.keyframes) {
    if (kf.image_step <= 0 || kf.depth.empty() || kf.bgr.empty()) continue;
    if (rays.empty() || step != kf.image_step) {
      step = kf.image_step;
      std::vector<cv::Point2f> pixels;
      for (int y = 0; y < kf.depth.rows; ++y)
        for (int x = 0; x < kf.depth.cols; ++x) pixels.emplace_back((x + 0.5f) * step - 0.5f, (y + 0.5f) * step - 0.5f);
      std::vector<cv::Point2f> normalised;
      // Depth is registered to the raw (distorted) colour image: undistort each pixel into a ray.
      cv::undistortPoints(pixels, normalised, map.camera.cameraMatrix(), map.camera.distortionCoeffs());
      rays = cv::Mat(normalised, true).reshape(2, kf.depth.rows);
    }
    ++used;
    for (int y = 0; y < kf.depth.rows; ++y)
      for (int x = 0; x < kf.depth.cols; ++x) {
        const float z = kf.depth.at<float>(y, x);
        if (!(z > 0) || z > max_depth_m || (!kf.mask.empty() && kf.mask.at<uchar>(y, x))) continue;
        const cv::Vec2f r = rays.at<cv::Vec2f>(y, x);
        const Eigen::Vector3d pw = kf.T_wc * Eigen::Vector3d(r[0] * z, r[1] * z, z);
        const std::uint64_t k = key(pw);
        auto [it, inserted] = cells.try_emplace(k);
        if (inserted) order.push_back(k);
        const cv::Vec3b c = kf.bgr.at<cv::Vec3b>(y, x);
        it->second.sum += pw;
        it->second.colour += Eigen::Vector3d(c[0], c[1], c[2]);
        ++it->second.n;
      }
  }
  if (used == 0)
    throw std::invalid_argument("dense cloud: no keyframe kept its images (run with keyframe_image_step > 0)");
  PlyCloud cloud;
  cloud.comments = {"ilslam dense cloud: keyframe depth without dynamic regions, averaged per voxel",
                    fmt::format("keyframes {}", used), fmt::format("voxel_mm {}", std::lround(voxel_m * 1000))};
  cloud.vertices.reserve(order.size());
  for (const std::uint64_t k : order) {
    const Cell& c = cells.at(k);
    const Eigen::Vector3d p = c.sum / c.n, bgr = c.colour / c.n;
    cloud.vertices.push_back(vertexOf(p, static_cast<std::uint8_t>(std::lround(bgr[2])),
                                      static_cast<std::uint8_t>(std::lround(bgr[1])),
                                      static_cast<std::uint8_t>(std::lround(bgr[0]))));
  }
  return cloud;
}

void writeMapFiles(const MapSnapshot& map, const fs::path& out_dir, const fs::path& export_map,
                   const fs::path& export_dense, double voxel_m, double max_depth_m) {
  const PlyCloud cloud = mapCloud(map);
  writePly(out_dir / "map.ply", cloud, true);
  if (!export_map.empty()) writePly(export_map, cloud, true);
  if (!export_dense.empty()) writePly(export_dense, denseCloud(map, voxel_m, max_depth_m), false);
}

void copyGroundTruth(const fs::path& ground_truth, const fs::path& out_dir) {
  const fs::path target = out_dir / "groundtruth.txt";
  std::error_code ec;
  if (fs::exists(target, ec) && fs::equivalent(ground_truth, target, ec)) return;  // a run inside the sequence folder
  fs::copy_file(ground_truth, target, fs::copy_options::overwrite_existing);
}

void saveDynamicMask(const fs::path& file, const cv::Mat& mask, const cv::Size& size) {
  cv::Mat out = mask.empty() ? cv::Mat::zeros(size, CV_8U) : (mask != 0);
  if (!cv::imwrite(file.string(), out)) throw std::runtime_error(file.string() + ": cannot write the mask");
}

}  // namespace ilslam::cli
