#pragma once
// A tracked image: its keypoints (undistorted), descriptors, depth per keypoint, the map points matched to them,
// and a grid for finding keypoints near an image position.
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "aware/feature_quality.hpp"
#include "feature/line_extractor.hpp"
#include "loop/bow_vector.hpp"
#include "map/camera_model.hpp"

namespace ilslam {

class MapPoint;
class MapLine;
class KeyFrame;
class OrbExtractor;

// Keypoints binned into 64 x 48 image cells, to find those near a position quickly.
class FeatureGrid {
 public:
  static constexpr int kCols = 64, kRows = 48;
  void build(const std::vector<cv::KeyPoint>& keys, const SensorModel& sensor);
  // Indices of keypoints within radius r of (x, y), with octave in [min_level, max_level] (-1: any).
  std::vector<std::size_t> query(const std::vector<cv::KeyPoint>& keys, double x, double y, double r,
                                 int min_level = -1, int max_level = -1) const;

 private:
  const SensorModel* sensor_ = nullptr;
  std::vector<std::vector<std::size_t>> cells_;
};

class Frame {
 public:
  // Extracts features from a grey image and looks their depth up (depth: CV_32F metres, 0 = none). Keypoints where
  // `exclude` (CV_8U, same size; may be empty) is non-zero are dropped before anything else sees them.
  Frame(std::uint64_t id, double timestamp, const cv::Mat& gray, const cv::Mat& depth, const cv::Mat& exclude,
        const OrbExtractor& extractor, const SensorModel* sensor);
  // From keypoints already extracted (raw image positions): those with keep[i] == 0 are dropped.
  Frame(std::uint64_t id, double timestamp, const std::vector<cv::KeyPoint>& raw, const cv::Mat& raw_descriptors,
        const std::vector<char>& keep, const cv::Mat& depth, const SensorModel* sensor);

  // A frame from given (undistorted) keypoints, descriptors and depths: for synthetic scenes and tests.
  Frame(std::uint64_t id, double timestamp, std::vector<cv::KeyPoint> keys, cv::Mat descriptors,
        std::vector<float> depth, const SensorModel* sensor);

  std::uint64_t id;
  double timestamp;
  const SensorModel* sensor;
  std::vector<cv::KeyPoint> keys;                 // undistorted positions
  cv::Mat descriptors;                            // N x 32
  std::vector<float> depth;                       // metres, <= 0 where unknown
  std::vector<float> u_right;                     // virtual right coordinate, < 0 where unknown
  std::vector<std::shared_ptr<MapPoint>> points;  // matched map points (null where none)
  std::vector<char> outlier;
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();
  std::shared_ptr<KeyFrame> reference;  // the keyframe this frame was tracked against
  int excluded = 0;                     // keypoints dropped by the exclusion mask
  cv::Mat depth_image;                  // CV_32F metres, for checks against the map (shallow copy)
  cv::Mat dynamic_mask;                 // CV_8U, non-zero in dynamic regions (may be empty)
  std::vector<cv::Vec3b> colours;       // BGR at each keypoint (empty: no colour image, e.g. synthetic frames)
  // With keyframe_image_step > 0 a keyframe made from this frame keeps its colour, depth and dynamic mask at
  // 1/step of the size, for the dense map export (colour_image: BGR, shallow copy).
  cv::Mat colour_image;
  int keyframe_image_step = 0;
  // The feature-aware decision travels with the frame: in Point-Line mode `lines` holds the static LSD segments.
  FeatureMode mode = FeatureMode::Point;
  double quality = 0;  // Q of Eq. 1
  std::vector<LineFeature> lines;
  std::vector<std::shared_ptr<MapLine>> line_matches;  // per line, null where none
  std::vector<char> line_outlier;
  // Bag of words and direct index (empty until a vocabulary computes them: for keyframes and relocalisation).
  BowVector bow;
  FeatureVector bow_features;
  void setLines(std::vector<LineFeature> l);

  std::size_t size() const { return keys.size(); }
  // Indices of keypoints within radius r of (x, y), with octave in [min_level, max_level] (-1: any).
  std::vector<std::size_t> featuresInArea(double x, double y, double r, int min_level = -1, int max_level = -1) const {
    return grid.query(keys, x, y, r, min_level, max_level);
  }
  FeatureGrid grid;
  // Camera-frame point of keypoint i from its depth (requires depth[i] > 0).
  Eigen::Vector3d unprojectCamera(std::size_t i) const;
  Eigen::Vector3d cameraCentre() const { return T_cw.inverse().translation(); }

 private:
  void init(const std::vector<cv::KeyPoint>& raw, const cv::Mat& raw_descriptors, const std::vector<char>& keep);
};

}  // namespace ilslam
