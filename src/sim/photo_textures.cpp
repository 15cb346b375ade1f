#include "sim/photo_textures.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "sim/random.hpp"

namespace ilslam::sim {
namespace fs = std::filesystem;

namespace {

// opencv-doc's samples/data also holds logos, calibration charts, text and synthetic images: only these are
// photographs of scenes and objects (Apache-2.0 / BSD-3-Clause, as the rest of OpenCV).
const std::set<std::string> kOpenCvPhotos = {
    "aero1.jpg",        "aero3.jpg",        "aloeL.jpg",     "apple.jpg",  "baboon.jpg",       "board.jpg",
    "box_in_scene.png", "building.jpg",     "butterfly.jpg", "fruits.jpg", "graf1.png",        "graf3.png",
    "home.jpg",         "leuvenA.jpg",      "leuvenB.jpg",   "orange.jpg", "rubberwhale1.png", "smarties.png",
    "squirrel_cls.jpg", "starry_night.jpg", "stuff.jpg",     "blox.jpg",   "HappyFish.jpg"};
// Outdoor views for windows.
const std::set<std::string> kViews = {"aero1.jpg", "aero3.jpg", "building.jpg", "leuvenA.jpg", "leuvenB.jpg"};

bool isImage(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

cv::Mat cropTo(const cv::Mat& img, int width, int height, std::uint64_t seed) {
  const double aspect = static_cast<double>(width) / height;
  int w = img.cols, h = static_cast<int>(img.cols / aspect);
  if (h > img.rows) h = img.rows, w = static_cast<int>(img.rows * aspect);
  // A random part of 60-100 % of the largest crop, so that one photo gives several posters.
  const double scale = 0.6 + 0.4 * uniform01(hash3(seed, 0xC209, 0));
  w = std::max(8, static_cast<int>(w * scale)), h = std::max(8, static_cast<int>(h * scale));
  const int x = static_cast<int>(uniform01(hash3(seed, 0xC209, 1)) * (img.cols - w + 1));
  const int y = static_cast<int>(uniform01(hash3(seed, 0xC209, 2)) * (img.rows - h + 1));
  cv::Mat out;
  cv::resize(img(cv::Rect(x, y, w, h)), out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace

std::vector<fs::path> PhotoLibrary::defaultDirs() {
  return {"/usr/share/doc/opencv-doc/examples/data", "/usr/share/backgrounds"};
}

PhotoLibrary PhotoLibrary::load(const std::vector<fs::path>& dirs) {
  // Decoding a few dozen photos takes seconds: keep what was loaded for the process (tests render many times).
  static std::mutex mutex;
  static std::map<std::vector<fs::path>, PhotoLibrary> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(dirs);
  if (it != cache.end()) return it->second;
  PhotoLibrary lib;
  for (const auto& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    const bool opencv = dir.filename() == "data" && dir.string().find("opencv") != std::string::npos;
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(dir, ec))
      if (e.is_regular_file() && isImage(e.path()) && (!opencv || kOpenCvPhotos.count(e.path().filename().string())))
        files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      // Large wallpapers (several megapixels) decode at half size: they are downscaled below anyway.
      const bool large = fs::file_size(f, ec) > 400000;
      cv::Mat img = cv::imread(f.string(), large ? cv::IMREAD_REDUCED_COLOR_2 : cv::IMREAD_COLOR);
      if (img.empty() || img.cols < 64 || img.rows < 64) continue;
      const double s = 1024.0 / std::max(img.cols, img.rows);
      if (s < 1) cv::resize(img, img, cv::Size(), s, s, cv::INTER_AREA);
      lib.photos_.push_back(img);
      lib.names_.push_back(f.string());
      lib.is_view_.push_back(kViews.count(f.filename().string()) > 0);
    }
  }
  cache.emplace(dirs, lib);
  return lib;
}

const cv::Mat& PhotoLibrary::pick(std::uint64_t seed, bool prefer_views) const {
  std::vector<std::size_t> candidates;
  for (std::size_t k = 0; k < photos_.size(); ++k)
    if (!prefer_views || is_view_[k]) candidates.push_back(k);
  if (candidates.empty())
    for (std::size_t k = 0; k < photos_.size(); ++k) candidates.push_back(k);
  const auto i = static_cast<std::size_t>(uniform01(hash3(seed, 0x9107, 0)) * candidates.size());
  return photos_[candidates[std::min(i, candidates.size() - 1)]];
}

cv::Mat PhotoLibrary::poster(int width, int height, std::uint64_t seed) const {
  return cropTo(pick(seed, false), width, height, seed);
}

cv::Mat PhotoLibrary::view(int width, int height, std::uint64_t seed) const {
  cv::Mat v = cropTo(pick(seed, true), width, height, seed);
  v.convertTo(v, -1, 1.1, 20);  // daylight outside is brighter than the room
  return v;
}

cv::Mat PhotoLibrary::detail(const cv::Mat& base, std::uint64_t seed, double amount) const {
  cv::Mat grey, f, low;
  cv::cvtColor(cropTo(pick(seed, false), base.cols, base.rows, seed), grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(f, low, cv::Size(0, 0), std::max(2.0, base.cols / 48.0), 0, cv::BORDER_REFLECT);
  cv::Mat high = f - low;  // the photo's fine structure around zero
  cv::Mat b;
  base.convertTo(b, CV_32FC3, 1.0 / 255.0);
  std::vector<cv::Mat> ch;
  cv::split(b, ch);
  for (auto& c : ch) c = c.mul(1.0 + amount * 4.0 * high);
  cv::merge(ch, b);
  cv::Mat out;
  b.convertTo(out, CV_8UC3, 255.0);
  return out;
}

}  // namespace ilslam::sim
