#pragma once
// Texture sets from real photographs (Debian packages: opencv-doc's sample photos, wallpaper packages under
// /usr/share/backgrounds; docs/sim.md lists sources and licences): posters, the fine detail of walls, floors and
// desks, and the distant view through windows. When no photo is found the scenes keep their procedural textures.
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace ilslam::sim {

class PhotoLibrary {
 public:
  // The photos of these folders (.jpg/.png, sorted by name; in opencv-doc's folder only the photographs of the
  // allow-list, not its logos, charts or text), downscaled to at most 1024 px. Unreadable files are skipped.
  static PhotoLibrary load(const std::vector<std::filesystem::path>& dirs);
  // Where the Debian packages put them: /usr/share/doc/opencv-doc/examples/data, /usr/share/backgrounds.
  static std::vector<std::filesystem::path> defaultDirs();

  bool empty() const { return photos_.empty(); }
  std::size_t size() const { return photos_.size(); }
  const std::vector<std::string>& names() const { return names_; }

  // A crop of one photo with the given aspect (width / height), resized to width x height: posters, pictures.
  cv::Mat poster(int width, int height, std::uint64_t seed) const;
  // A distant outdoor view (buildings, streets, landscapes where the library has them), for windows.
  cv::Mat view(int width, int height, std::uint64_t seed) const;
  // `base` (a tiling procedural texture) with the fine detail (high frequencies) of a photo crop laid over it at
  // `amount` of the grey range: real texture statistics for walls, floors, desks. Keeps `base` tileable only
  // approximately (the detail is mirrored at the borders).
  cv::Mat detail(const cv::Mat& base, std::uint64_t seed, double amount) const;

 private:
  const cv::Mat& pick(std::uint64_t seed, bool prefer_views) const;
  std::vector<cv::Mat> photos_;
  std::vector<std::string> names_;
  std::vector<bool> is_view_;
};

}  // namespace ilslam::sim
