#pragma once
// A TUM RGB-D sequence folder: rgb.txt, depth.txt (or an associations file), images by relative path,
// optionally groundtruth.txt. Only the index is read up front; images are loaded one frame at a time.
#include <cstddef>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/association.hpp"
#include "io/errors.hpp"

namespace ilslam {

struct DatasetOptions {
  std::filesystem::path associations;  // "t_rgb rgb/x.png t_depth depth/y.png" file; empty: associate lists
  AssociationOptions association;      // used when no associations file is given
  double depth_factor = 5000.0;        // depth PNG value per metre
  cv::Size image_size;                 // the camera's; load() rejects other sizes (empty: any size)
};

// One associated rgb/depth pair of the index.
struct FrameRecord {
  double rgb_stamp = 0.0;
  std::filesystem::path rgb;  // relative to the sequence folder, as written in the list
  double depth_stamp = 0.0;
  std::filesystem::path depth;
  int line = 0;  // line in rgb.txt (or in the associations file) this frame came from
};

struct RgbdFrame {
  std::size_t index = 0;
  double timestamp = 0.0;  // the RGB stamp: trajectories are written at these
  double depth_timestamp = 0.0;
  cv::Mat rgb;    // CV_8UC3, BGR
  cv::Mat depth;  // CV_32FC1, metres; 0 where the sensor gave no measurement
};

class TumDataset {
 public:
  // Reads and checks the index. Throws InputError for a missing folder or list, malformed lines, or a sequence
  // in which no rgb image has a depth partner. Lesser problems (repeated or non-increasing stamps, rgb images
  // without a depth partner) are warnings.
  static TumDataset open(const std::filesystem::path& folder, const DatasetOptions& options = {});

  std::size_t size() const { return frames_.size(); }
  const FrameRecord& record(std::size_t i) const { return frames_.at(i); }
  const std::vector<FrameRecord>& records() const { return frames_; }
  const std::filesystem::path& folder() const { return folder_; }
  const Warnings& warnings() const { return warnings_; }
  // groundtruth.txt of the folder, if there is one.
  std::optional<std::filesystem::path> groundTruth() const;

  // Loads frame i. Throws InputError naming the image for a missing, unreadable, empty or wrongly typed image
  // (the RGB image must be 8-bit with 1, 3 or 4 channels; the depth image 16-bit single channel, of the RGB
  // image's size; both of options.image_size when it is set).
  RgbdFrame load(std::size_t i) const;

 private:
  std::filesystem::path folder_;
  DatasetOptions options_;
  std::vector<FrameRecord> frames_;
  Warnings warnings_;
};

// The image readers that TumDataset::load uses, for any caller with a path.
cv::Mat readRgbImage(const std::filesystem::path& file);                         // CV_8UC3 BGR
cv::Mat readDepthImage(const std::filesystem::path& file, double depth_factor);  // CV_32FC1 metres

}  // namespace ilslam
