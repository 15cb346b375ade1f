#pragma once
// Textures for the synthetic scenes: an RGB image with a mip-map pyramid, sampled with trilinear filtering and
// wrap-around addressing, so that surfaces look the same from every view (no aliasing shimmer that would make
// ORB features unstable), plus the procedural generators that make them.
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace ilslam::sim {

class Texture {
 public:
  // image: CV_8UC3 (BGR), any size (levels are halved down to 1 pixel); alpha: optional CV_8UC1 of the same size
  // (cut-outs: pixels with alpha < 128 are holes).
  Texture(const cv::Mat& image, double metres_u, double metres_v, const cv::Mat& alpha = cv::Mat());

  // Colour (BGR, 0..1) at texture coordinates in metres along the quad's edges, for a pixel footprint of
  // `footprint_m` metres on the surface.
  cv::Vec3f sample(double u_m, double v_m, double footprint_m) const;
  // Whether the cut-out covers the point (always true without alpha). s, t in [0, 1] over the quad.
  bool opaque(double s, double t) const;
  bool hasAlpha() const { return !alpha_.empty(); }
  double metresU() const { return metres_u_; }
  double metresV() const { return metres_v_; }
  // Repeat across the quad (false: stretched once over it, for posters, screens and cut-outs).
  bool tiled = true;

 private:
  cv::Vec3f sampleLevel(int level, double x, double y) const;
  std::vector<cv::Mat> levels_;  // CV_32FC3, 0..1
  cv::Mat alpha_;
  double metres_u_, metres_v_;
};

using TexturePtr = std::shared_ptr<const Texture>;

// Procedural images (CV_8UC3), deterministic from the seed. All tile seamlessly.
namespace textures {
cv::Mat fractalNoise(int size, std::uint64_t seed, cv::Vec3f dark, cv::Vec3f light, int base_period, int octaves,
                     double persistence);
cv::Mat wood(int size, std::uint64_t seed, cv::Vec3f dark, cv::Vec3f light);
cv::Mat fabric(int size, std::uint64_t seed, cv::Vec3f colour);
cv::Mat carpet(int size, std::uint64_t seed, cv::Vec3f colour);
cv::Mat paint(int size, std::uint64_t seed, cv::Vec3f colour, double amplitude);  // near-plain wall paint
cv::Mat ceilingTiles(int size, std::uint64_t seed);
cv::Mat textPage(int width, int height, std::uint64_t seed, cv::Vec3f paper, cv::Vec3f ink, double font_scale);
cv::Mat poster(int width, int height, std::uint64_t seed);
cv::Mat screen(int width, int height, std::uint64_t seed);
cv::Mat bookSpines(int width, int height, std::uint64_t seed);
cv::Mat keyboard(int width, int height);
cv::Mat cardboard(int size, std::uint64_t seed);
cv::Mat face(int size, std::uint64_t seed, cv::Vec3f skin);
}  // namespace textures

}  // namespace ilslam::sim
