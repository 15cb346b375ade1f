#include "io/tum_dataset.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/text_table.hpp"

namespace ilslam {
namespace fs = std::filesystem;

namespace {

// Reports stamps that do not increase in file order (the list is then used in time order, as the TUM tools do).
void checkIncreasing(const fs::path& file, const std::vector<StampedEntry>& list, Warnings& warnings) {
  int reported = 0, total = 0;
  for (std::size_t k = 1; k < list.size(); ++k) {
    if (list[k].stamp > list[k - 1].stamp) continue;
    ++total;
    if (reported++ < 3)
      warnings.add(file, list[k].line,
                   fmt::format("time stamp {:.6f} is not after the previous line's {:.6f}; frames are used in time "
                               "order",
                               list[k].stamp, list[k - 1].stamp));
  }
  if (total > 3) warnings.add(file, 0, fmt::format("{} non-increasing time stamps in all", total));
}

std::vector<StampedEntry> readImageList(const fs::path& file, Warnings& warnings) {
  auto list = readStampedList(file, &warnings);
  checkIncreasing(file, list, warnings);
  std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.stamp < b.stamp; });
  return list;
}

std::vector<FrameRecord> readAssociationsFile(const fs::path& file, Warnings& warnings) {
  std::vector<FrameRecord> frames;
  for (const auto& row : readTextTable(file)) {
    if (row.fields.size() < 4)
      throw InputError(
          file, row.line,
          fmt::format("expected 't_rgb rgb/x.png t_depth depth/y.png', found {} field(s)", row.fields.size()));
    FrameRecord r;
    r.rgb_stamp = parseNumber(file, row.line, row.fields[0], "the rgb time stamp");
    r.rgb = row.fields[1];
    r.depth_stamp = parseNumber(file, row.line, row.fields[2], "the depth time stamp");
    r.depth = row.fields[3];
    r.line = row.line;
    if (!std::isfinite(r.rgb_stamp) || !std::isfinite(r.depth_stamp))
      throw InputError(file, row.line, "time stamps must be finite numbers");
    if (!frames.empty() && r.rgb_stamp <= frames.back().rgb_stamp)
      warnings.add(file, row.line, "rgb time stamp is not after the previous line's; frames are used in time order");
    frames.push_back(std::move(r));
  }
  std::stable_sort(frames.begin(), frames.end(),
                   [](const FrameRecord& a, const FrameRecord& b) { return a.rgb_stamp < b.rgb_stamp; });
  return frames;
}

}  // namespace

TumDataset TumDataset::open(const fs::path& folder, const DatasetOptions& options) {
  std::error_code ec;
  if (!fs::exists(folder, ec)) throw InputError(folder, 0, "dataset folder not found");
  if (!fs::is_directory(folder, ec)) throw InputError(folder, 0, "expected a dataset folder, found a file");
  if (!(options.depth_factor > 0)) throw InputError(folder, 0, "depth factor must be positive");

  TumDataset ds;
  ds.folder_ = folder;
  ds.options_ = options;
  if (!options.associations.empty()) {
    const fs::path file = options.associations.is_absolute() || fs::exists(options.associations)
                              ? options.associations
                              : folder / options.associations;
    ds.frames_ = readAssociationsFile(file, ds.warnings_);
    if (ds.frames_.empty()) throw InputError(file, 0, "no frames listed");
    return ds;
  }

  const fs::path rgb_file = folder / "rgb.txt", depth_file = folder / "depth.txt";
  const auto rgb = readImageList(rgb_file, ds.warnings_);
  const auto depth = readImageList(depth_file, ds.warnings_);
  if (rgb.empty()) throw InputError(rgb_file, 0, "no images listed");
  if (depth.empty()) throw InputError(depth_file, 0, "no images listed");

  std::vector<double> a, b;
  for (const auto& e : rgb) a.push_back(e.stamp);
  for (const auto& e : depth) b.push_back(e.stamp);
  const auto matches = associateStamps(a, b, options.association);
  if (matches.empty())
    throw InputError(rgb_file, 0,
                     fmt::format("no rgb image has a depth image within {} s (depth.txt spans {:.6f}..{:.6f}, rgb.txt "
                                 "{:.6f}..{:.6f}); check the files or raise the maximum difference",
                                 options.association.max_difference, b.front(), b.back(), a.front(), a.back()));
  std::vector<char> matched(rgb.size(), 0);
  for (auto [i, j] : matches) {
    matched[i] = 1;
    ds.frames_.push_back({rgb[i].stamp, rgb[i].values[0], depth[j].stamp, depth[j].values[0], rgb[i].line});
  }
  const auto unmatched = std::count(matched.begin(), matched.end(), 0);
  if (unmatched > 0) {
    const auto first = std::find(matched.begin(), matched.end(), 0) - matched.begin();
    ds.warnings_.add(rgb_file, rgb[first].line,
                     fmt::format("{} of {} rgb images have no depth image within {} s and are skipped (this is the "
                                 "first)",
                                 unmatched, rgb.size(), options.association.max_difference));
  }
  return ds;
}

std::optional<fs::path> TumDataset::groundTruth() const {
  const fs::path p = folder_ / "groundtruth.txt";
  std::error_code ec;
  if (fs::is_regular_file(p, ec)) return p;
  return std::nullopt;
}

cv::Mat readRgbImage(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file, 0, "rgb image not found");
  cv::Mat img = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (img.empty()) throw InputError(file, 0, "cannot decode rgb image (empty or not an image)");
  if (img.depth() != CV_8U)
    throw InputError(file, 0, fmt::format("expected an 8-bit colour image, found {}-byte samples", img.elemSize1()));
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  else if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  else if (img.channels() != 3)
    throw InputError(file, 0, fmt::format("expected 1, 3 or 4 channels, found {}", img.channels()));
  return img;
}

cv::Mat readDepthImage(const fs::path& file, double depth_factor) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file, 0, "depth image not found");
  cv::Mat raw = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (raw.empty()) throw InputError(file, 0, "cannot decode depth image (empty or not an image)");
  if (raw.type() != CV_16UC1)
    throw InputError(file, 0,
                     fmt::format("expected a 16-bit single-channel depth PNG, found {}-bit with {} channel(s)",
                                 8 * raw.elemSize1(), raw.channels()));
  cv::Mat depth;
  raw.convertTo(depth, CV_32F, 1.0 / depth_factor);  // 0 stays 0: no measurement
  return depth;
}

RgbdFrame TumDataset::load(std::size_t i) const {
  const FrameRecord& r = frames_.at(i);
  RgbdFrame f;
  f.index = i;
  f.timestamp = r.rgb_stamp;
  f.depth_timestamp = r.depth_stamp;
  f.rgb = readRgbImage(folder_ / r.rgb);
  f.depth = readDepthImage(folder_ / r.depth, options_.depth_factor);
  if (f.rgb.size() != f.depth.size())
    throw InputError(folder_ / r.depth, 0,
                     fmt::format("depth image is {}x{} but its rgb image {} is {}x{}", f.depth.cols, f.depth.rows,
                                 r.rgb.string(), f.rgb.cols, f.rgb.rows));
  if (!options_.image_size.empty() && f.rgb.size() != options_.image_size)
    throw InputError(folder_ / r.rgb, 0,
                     fmt::format("image is {}x{} but the camera's images are {}x{}", f.rgb.cols, f.rgb.rows,
                                 options_.image_size.width, options_.image_size.height));
  return f;
}

}  // namespace ilslam
